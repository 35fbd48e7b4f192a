use std::mem::{offset_of, size_of};

use raysandbox::renderer::{FrameUniforms, GpuLight, GpuMaterial, GpuSphere, GpuTriangle};
use raysandbox::shader::ComposedShader;

/// The built-in shader (prelude + raytrace.wgsl) parses and validates with naga.
fn module() -> naga::Module {
    ComposedShader::builtin().validate().unwrap_or_else(|e| panic!("{e}")).0
}

/// Asserts that the WGSL struct `name` has exactly these members at these offsets and
/// this size.
fn assert_layout(module: &naga::Module, name: &str, size: usize, members: &[(&str, usize)]) {
    let ty = module
        .types
        .iter()
        .find(|(_, ty)| ty.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name} in the built-in shader"))
        .1;
    let naga::TypeInner::Struct { members: wgsl_members, span } = &ty.inner else {
        panic!("{name} is not a struct");
    };
    assert_eq!(*span as usize, size, "size of {name}: WGSL vs Rust");
    let wgsl: Vec<(String, usize)> =
        wgsl_members.iter().map(|m| (m.name.clone().unwrap_or_default(), m.offset as usize)).collect();
    let rust: Vec<(String, usize)> = members.iter().map(|(n, o)| (n.to_string(), *o)).collect();
    assert_eq!(wgsl, rust, "members of {name}: WGSL (left) vs Rust (right)");
}

#[test]
fn gpu_structs_match_the_shader() {
    let m = module();
    assert_layout(
        &m,
        "Frame",
        size_of::<FrameUniforms>(),
        &[
            ("eye", offset_of!(FrameUniforms, eye)),
            ("sphere_count", offset_of!(FrameUniforms, sphere_count)),
            ("u", offset_of!(FrameUniforms, u)),
            ("triangle_count", offset_of!(FrameUniforms, triangle_count)),
            ("v", offset_of!(FrameUniforms, v)),
            ("light_count", offset_of!(FrameUniforms, light_count)),
            ("w", offset_of!(FrameUniforms, w)),
            ("film_distance", offset_of!(FrameUniforms, film_distance)),
            ("background", offset_of!(FrameUniforms, background)),
            ("film_width", offset_of!(FrameUniforms, film_width)),
            ("ambient", offset_of!(FrameUniforms, ambient)),
            ("film_height", offset_of!(FrameUniforms, film_height)),
            ("resolution", offset_of!(FrameUniforms, resolution)),
            ("time", offset_of!(FrameUniforms, time)),
            ("frame_index", offset_of!(FrameUniforms, frame_index)),
            ("mouse", offset_of!(FrameUniforms, mouse)),
            ("mouse_buttons", offset_of!(FrameUniforms, mouse_buttons)),
            ("accumulated", offset_of!(FrameUniforms, accumulated)),
            ("_padding0", offset_of!(FrameUniforms, _padding)),
            ("_padding1", offset_of!(FrameUniforms, _padding) + 4),
        ],
    );
    assert_layout(
        &m,
        "Sphere",
        size_of::<GpuSphere>(),
        &[
            ("center", offset_of!(GpuSphere, center)),
            ("radius", offset_of!(GpuSphere, radius)),
            ("material", offset_of!(GpuSphere, material)),
            ("_padding0", offset_of!(GpuSphere, _padding)),
            ("_padding1", offset_of!(GpuSphere, _padding) + 4),
            ("_padding2", offset_of!(GpuSphere, _padding) + 8),
        ],
    );
    assert_layout(
        &m,
        "Triangle",
        size_of::<GpuTriangle>(),
        &[
            ("a", offset_of!(GpuTriangle, a)),
            ("material", offset_of!(GpuTriangle, material)),
            ("b", offset_of!(GpuTriangle, b)),
            ("_padding0", offset_of!(GpuTriangle, _padding0)),
            ("c", offset_of!(GpuTriangle, c)),
            ("_padding1", offset_of!(GpuTriangle, _padding1)),
            ("normal_a", offset_of!(GpuTriangle, normal_a)),
            ("_padding2", offset_of!(GpuTriangle, _padding2)),
            ("normal_b", offset_of!(GpuTriangle, normal_b)),
            ("_padding3", offset_of!(GpuTriangle, _padding3)),
            ("normal_c", offset_of!(GpuTriangle, normal_c)),
            ("_padding4", offset_of!(GpuTriangle, _padding4)),
        ],
    );
    assert_layout(
        &m,
        "Material",
        size_of::<GpuMaterial>(),
        &[("color", offset_of!(GpuMaterial, color)), ("_padding", offset_of!(GpuMaterial, _padding))],
    );
    assert_layout(
        &m,
        "Light",
        size_of::<GpuLight>(),
        &[
            ("vector", offset_of!(GpuLight, vector)),
            ("kind", offset_of!(GpuLight, kind)),
            ("radiance", offset_of!(GpuLight, radiance)),
            ("_padding", offset_of!(GpuLight, _padding)),
        ],
    );
}
