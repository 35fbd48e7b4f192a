//! raysandbox: a desktop shader sandbox for ray tracing in WGSL.
//!
//! The modules, by layer from the bottom (docs/architecture.md has the rules, the way
//! from a scene file to pixels, and where to add things; `tests/suite/structure.rs`
//! checks the layers):
//!
//! - foundations: [`accuracy`] (the knob table; [`knob_kind`] the kinds of value its
//!   rows name, `knob_table` the macro it is written with), [`builtin_shaders`] (embedded,
//!   or a directory's for the mutation runs), [`camera`], [`compare`] (image
//!   differences), [`files`] (reading users' files), [`guard`] (panics in dependencies
//!   as errors), [`location`] (located errors), [`out_arguments`] (an IR pass for
//!   naga), [`site`] (GLSL Sandbox's and Shadertoy's inputs), [`stats`];
//! - descriptions, no GPU: [`scene`] (the model and the TOML format), [`bvh`],
//!   [`auto`] and [`loader`] (knobs decided per scene), [`features`], [`check`],
//!   [`fixtures`], [`frame`] (`FrameParams`, `Output`, `RenderError`), [`gpu_scene`]
//!   (the shader's data layout), [`shader`] (composition and validation), [`dialect`],
//!   [`glsl`] (its lexer is [`glsl_scan`], below it and [`dialect`]), [`params`],
//!   [`error_view`];
//! - [`reference`]: the f64 CPU copy of the shader, the yardstick for accuracy;
//! - the GPU path: [`pipeline`], [`scene_buffers`], [`renderer`] (the one render path,
//!   [`renderer::Renderer::render`]), [`gpu`] (adapters, offscreen targets, readback);
//! - tools: [`accumulation`], [`multipass`] (Shadertoy's passes and channels on the
//!   GPU), [`snapshot`] (headless renders and screenshot tests), [`record`] (frame
//!   sequences offline: PNGs, GIF, a pipe), [`inspect`] (one pixel's rays, GPU beside
//!   f64), [`bench`].

//! # Example
//!
//! Render the built-in scene with the CPU reference (the GPU path is the same call
//! shape: [`renderer::Renderer::new`], then [`gpu::render_image`]):
//!
//! ```
//! use raysandbox::{frame::FrameParams, loader, reference};
//!
//! let scene = loader::builtin();
//! let frame = FrameParams::new(&scene.camera, [64, 36]).expect("the built-in camera is valid");
//! let image = reference::render(&scene, &frame).to_rgba8();
//! assert_eq!(image.dimensions(), (64, 36));
//! ```

pub mod accumulation;
pub mod accuracy;
pub mod auto;
pub mod bench;
pub mod builtin_shaders;
pub mod bvh;
pub mod camera;
pub mod check;
pub mod compare;
pub mod dead_code;
pub mod dialect;
pub mod error_view;
pub mod features;
pub mod files;
pub mod fixtures;
pub mod fixtures_implicit;
pub mod frame;
pub mod glsl;
pub mod glsl_scan;
pub mod gpu;
pub mod gpu_scene;
pub mod guard;
pub mod inspect;
pub mod keyboard;
pub mod knob_kind;
mod knob_table;
pub mod loader;
pub mod location;
pub mod multipass;
pub mod out_arguments;
pub mod params;
pub mod passes;
pub mod pipeline;
pub mod record;
pub mod reference;
pub mod renderer;
pub mod scene;
pub mod scene_buffers;
pub mod shader;
pub mod site;
pub mod snapshot;
pub mod stats;
