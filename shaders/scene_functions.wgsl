// The scene's own implicit functions (`[[implicits]]`, docs/design.md §17.6). This file
// is a stand-in: the renderer puts in its place the scene's WGSL files and a dispatch
// `implicit_value` that calls function number `function` at `p`
// (src/shader/scene_functions.rs). A scene without implicits draws with this one.
fn implicit_value(function: u32, p: vec3<f32>) -> f32 {
    return 1.0;
}
