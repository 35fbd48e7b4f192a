//! raysandbox: a desktop shader sandbox for ray tracing in WGSL.
//!
//! Where things are:
//! - [`camera`]: the lecture's pinhole camera and its basis (docs/design.md §1);
//! - [`scene`]: the scene model and the TOML scene format, with located errors;
//! - `shaders/raytrace.wgsl`: the ray tracer that runs on the GPU (intersections,
//!   shading);
//! - [`renderer`]: the one render path, [`renderer::Renderer::render`], its layouts and
//!   pipelines;
//! - [`gpu_scene`]: the GPU twins of the scene and frame structs, and their buffers;
//! - [`gpu`]: adapter selection and offscreen rendering with readback;
//! - [`reference`]: the f64 CPU copy of the shader, the yardstick for accuracy;
//! - [`accumulation`]: progressive accumulation into an f32 target, headless;
//! - [`compare`]: image differences for tests and reports;
//! - [`files`]: reading the user's scene and shader files, bounded;
//! - [`fixtures`]: the scenes the tests and the benchmarks share;
//! - [`bench`]: the frame-time, accuracy and convergence benchmarks behind
//!   `raysandbox bench`;
//! - [`stats`]: the median and percentiles every benchmark reports.

//! # Example
//!
//! Render the built-in scene with the CPU reference (the GPU path is the same call
//! shape: [`renderer::Renderer::new`], then [`gpu::render_image`]):
//!
//! ```
//! use raysandbox::{reference, renderer::FrameParams, scene::Scene};
//!
//! let scene = raysandbox::loader::builtin();
//! let frame = FrameParams::new(&scene.camera, [64, 36]).expect("the built-in camera is valid");
//! let image = reference::render(&scene, &frame).to_rgba8();
//! assert_eq!(image.dimensions(), (64, 36));
//! ```

pub mod accumulation;
pub mod accuracy;
pub mod auto;
pub mod bench;
pub mod bvh;
pub mod camera;
pub mod check;
pub mod compare;
pub mod dialect;
pub mod error_view;
pub mod features;
pub mod files;
pub mod fixtures;
pub mod frame;
pub mod glsl;
pub mod gpu;
pub mod guard;
pub mod gpu_scene;
pub mod loader;
pub mod location;
pub mod out_arguments;
pub mod params;
pub mod pipeline;
pub mod reference;
pub mod renderer;
pub mod scene;
pub mod scene_buffers;
pub mod shader;
pub mod site;
pub mod snapshot;
pub mod stats;
