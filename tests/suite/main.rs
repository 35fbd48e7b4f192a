//! raysandbox's integration tests, one binary with a module per area.
//!
//! GPU tests run on whatever adapter `Gpu::headless` finds (lavapipe in CI). Without an
//! adapter they are skipped locally, but fail when `CI` is set.

mod common;

/// Progressive accumulation in its f32 target: convergence, and the mean it holds.
mod accumulation;
/// `auto`: thresholds against the sweeps, the documented picks, the switch as the camera
/// moves, explicit choices winning.
mod auto;
/// The BVH against brute force: same hits, degenerate inputs, the extremes, 100k
/// triangles from an OBJ, the tree kept across reloads.
mod bvh;
/// Paths, `path:symbol`s and links cited in docs and comments exist.
mod citations;
/// The CLI binary, run as a user would.
mod cli;
/// Numerical stability at the extremes, per accuracy variant.
mod extremes;
/// GLSL Sandbox and Shadertoy shaders: the sites' conventions pixel by pixel, goldens,
/// located errors, `--dialect`.
mod glsl;
/// Renders of every example scene against checked-in golden PNGs.
mod golden;
/// The GPU renderer against the f64 CPU reference.
mod gpu_vs_reference;
/// Planes, quadrics and tori: every form against the reference, and where the textbook
/// forms fail (a far torus, a paraboloid's axis).
mod implicit;
/// The scene's own implicit functions against the reference's interpretation of them.
mod implicit_functions;
/// The ray inspector: the GPU's tree of a pixel against f64's, Cramer's crack and the
/// far sphere's lecture form, the debug pipeline's image, `inspect --json`.
mod inspect;
/// The thin-lens camera: circle of confusion, the focus plane, aperture → 0, GPU vs
/// reference, a far camera.
mod lens;
/// OBJ meshes in scene files: placement, colours, located errors.
mod meshes;
/// Multipass shaders: buffers frame by frame, pass order, channels' filter, wrap, vflip,
/// cubemaps, the keyboard, resize, missing files, `render`.
mod multipass;
/// Shaders as people bring them: naga 30's gaps rewritten, byte-order marks, GLSL
/// Sandbox's dialect rule, naga's SPIR-V panic as an error.
mod real_shaders;
/// `raysandbox record`: frames at their times, back buffers and passes carried over, the
/// GIF's frames, nothing written for a broken shader, Ctrl+C.
mod record;
/// Scene-file errors: each class names file, line and column.
mod scene_files;
/// The Rust twins of the WGSL structs against the shader, reflected with naga.
mod shader_layout;
/// User shaders on the GPU: example shaders, broken shaders keep the old pipeline.
mod shaders;
/// `raysandbox snapshot`: goldens, bless, tolerances, JUnit, the examples' cases.
mod snapshot;
/// Scene-specialised pipelines: the same image as the generic one, and the cache.
mod specialise;
/// The code's layers and circles against docs/architecture.md.
mod structure;
/// The interactive viewer under Xvfb: layout, orbit, screenshot key, shader reload,
/// accumulation, selection, keys, clean exit.
mod viewer;
/// `auto` and the error view in the real viewer: the sphere form switches as the camera
/// dollies away; the error view's numbers are `compare`'s.
mod viewer_accuracy;
/// The window's frame cost against paired offscreen renders (`bench viewer`).
mod viewer_bench;
/// The in-window editor: compile as you type, errors, undo, saving, conflicts, quitting.
mod viewer_editor;
/// Panel edits through the real widgets: a material edit and a shader parameter
/// surviving reloads.
mod viewer_edits;
/// GLSL shaders in the viewer: orientation, reload, GLSL Sandbox's surface, iMouse.
mod viewer_glsl;
/// The viewer's ray inspector: I, a click, the window and the rays drawn.
mod viewer_inspect;
/// Multipass shaders in the viewer: frame N against headless, the keyboard channel
/// under xdotool, each pass reloading on its own.
mod viewer_multipass;
/// The viewer's camera path (K, L) and record control (V).
mod viewer_record;
/// The viewer against what nobody here wrote: naga's panics, kill -9 with unsaved text,
/// the editor's keyboard and layout, a quiet start.
mod viewer_robust;
/// Scene reloads in the viewer: saves followed, errors, knobs kept, OBJ models, the
/// grace for a deleted file, the tree kept or built.
mod viewer_scene;
/// Whitted ray tracing: mirrors, glass, Fresnel, the depth cutoff, and their extremes.
mod whitted;
/// The viewer tests' harness: Xvfb, xdotool, screenshots and the event stream.
mod xvfb;
