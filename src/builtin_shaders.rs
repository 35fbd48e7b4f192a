//! The built-in shaders' text: the copies embedded in the binary, or, for the WGSL
//! mutation run (`.ci/mutate-wgsl`), the files of a directory that run changes between
//! test runs without a rebuild. Nothing else sets [`BUILTIN_SHADERS_ENV`].

use std::borrow::Cow;
use std::path::Path;

/// A directory holding copies of the built-in shaders, under their names below
/// `shaders/`: a `raytrace.wgsl` (and the `intersect.wgsl` it includes) to use as the
/// built-in ray tracer, and optionally `prelude.wgsl`, `blit.wgsl` and
/// `glsl/common.glsl`, `glsl/back_buffer.glsl`, `glsl/sandbox.glsl`, `glsl/shadertoy.glsl`.
pub const BUILTIN_SHADERS_ENV: &str = "RAYSANDBOX_BUILTIN_SHADERS";

/// The built-in shader `name` (its path below `shaders/`): `embedded`, or the file of
/// that name in [`BUILTIN_SHADERS_ENV`]'s directory when the variable is set and the
/// directory has it.
pub fn text(name: &str, embedded: &'static str) -> Cow<'static, str> {
    std::env::var_os(BUILTIN_SHADERS_ENV)
        .and_then(|dir| std::fs::read_to_string(Path::new(&dir).join(name)).ok())
        .map_or(Cow::Borrowed(embedded), Cow::Owned)
}
