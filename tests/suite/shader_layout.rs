use std::mem::{offset_of, size_of};

use naga::Literal::{Bool, F32, U32};
use raysandbox::accuracy::{Accuracy, Fresnel, MAX_DEPTH, OffsetMethod, SphereForm, TriangleForm};
use raysandbox::features::Features;
use raysandbox::reference;
use raysandbox::renderer::{
    FrameUniforms, GpuLight, GpuMaterial, GpuSphere, GpuTriangle, LIGHT_DIRECTIONAL, LIGHT_POINT, Output,
    pipeline_constants,
};
use raysandbox::scene::MaterialKind;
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
            ("aperture", offset_of!(FrameUniforms, aperture)),
            ("focus", offset_of!(FrameUniforms, focus)),
            ("date", offset_of!(FrameUniforms, date)),
            ("surface", offset_of!(FrameUniforms, surface)),
            ("clicks", offset_of!(FrameUniforms, clicks)),
            ("time_delta", offset_of!(FrameUniforms, time_delta)),
            ("shape_count", offset_of!(FrameUniforms, shape_count)),
            ("free_shape_first", offset_of!(FrameUniforms, free_shape_first)),
            ("free_shape_count", offset_of!(FrameUniforms, free_shape_count)),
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
        &[
            ("color", offset_of!(GpuMaterial, color)),
            ("kind", offset_of!(GpuMaterial, kind)),
            ("checker_color", offset_of!(GpuMaterial, checker_color)),
            ("checker_size", offset_of!(GpuMaterial, checker_size)),
            ("emission", offset_of!(GpuMaterial, emission)),
            ("ior", offset_of!(GpuMaterial, ior)),
            ("specular", offset_of!(GpuMaterial, specular)),
            ("shininess", offset_of!(GpuMaterial, shininess)),
            ("_padding0", offset_of!(GpuMaterial, _padding)),
            ("_padding1", offset_of!(GpuMaterial, _padding) + 4),
        ],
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
    use raysandbox::gpu_scene::{GpuBvhNode, GpuShape};
    assert_layout(
        &m,
        "Shape",
        size_of::<GpuShape>(),
        &[
            ("center", offset_of!(GpuShape, center)),
            ("kind", offset_of!(GpuShape, kind)),
            ("axis_x", offset_of!(GpuShape, axis_x)),
            ("material", offset_of!(GpuShape, material)),
            ("axis_y", offset_of!(GpuShape, axis_y)),
            ("bound", offset_of!(GpuShape, bound)),
            ("axis_z", offset_of!(GpuShape, axis_z)),
            ("_padding0", offset_of!(GpuShape, _padding0)),
            ("p0", offset_of!(GpuShape, p0)),
            ("p1", offset_of!(GpuShape, p1)),
            ("p2", offset_of!(GpuShape, p2)),
            ("clip_min", offset_of!(GpuShape, clip_min)),
            ("_padding1", offset_of!(GpuShape, _padding1)),
            ("clip_max", offset_of!(GpuShape, clip_max)),
            ("_padding2", offset_of!(GpuShape, _padding2)),
        ],
    );
    assert_layout(
        &m,
        "BvhNode",
        size_of::<GpuBvhNode>(),
        &[
            ("min", offset_of!(GpuBvhNode, min)),
            ("left_or_first", offset_of!(GpuBvhNode, left_or_first)),
            ("max", offset_of!(GpuBvhNode, max)),
            ("count", offset_of!(GpuBvhNode, count)),
        ],
    );
}

/// The value of a global expression of the shader, following named constants to their
/// values (naga evaluates a `const`'s initialiser to a literal).
fn literal(module: &naga::Module, expression: naga::Handle<naga::Expression>) -> naga::Literal {
    match module.global_expressions[expression] {
        naga::Expression::Literal(literal) => literal,
        naga::Expression::Constant(constant) => literal(module, module.constants[constant].init),
        ref other => panic!("not a constant value: {other:?}"),
    }
}

/// The value of the WGSL `const` `name` of the built-in shader (prelude included).
fn wgsl_const(module: &naga::Module, name: &str) -> naga::Literal {
    let (_, constant) = module
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no `const {name}` in the built-in shader"));
    literal(module, constant.init)
}

/// Every number written both in Rust and in WGSL has the same value on both sides: the
/// reference's epsilons and offsets (rounded to the shader's f32), and the numbering of
/// outputs, accuracy variants and light kinds.
#[test]
fn constants_written_in_rust_and_wgsl_agree() {
    let m = module();
    let floats = [
        ("NO_HIT", reference::NO_HIT),
        ("SHADOW_EPSILON", reference::SHADOW_EPSILON),
        ("MOLLER_TRUMBORE_EPSILON", reference::MOLLER_TRUMBORE_EPSILON),
        ("OFFSET_ORIGIN", reference::OFFSET_ORIGIN),
        ("OFFSET_FLOAT_SCALE", reference::OFFSET_FLOAT_SCALE),
        ("OFFSET_INT_SCALE", reference::OFFSET_INT_SCALE),
        ("CHECKER_NUDGE", reference::CHECKER_NUDGE),
        ("MIN_DIRECTION_COMPONENT", reference::MIN_DIRECTION_COMPONENT),
    ];
    for (name, rust) in floats {
        assert_eq!(wgsl_const(&m, name), F32(rust as f32), "{name}: WGSL (left) vs Rust (right)");
    }
    assert_eq!(wgsl_const(&m, "NO_HIT"), F32(reference::kernels_f32::NO_HIT), "the f32 CPU mode's NO_HIT");
    // The watertight test's error bound is in units of f32's machine epsilon.
    assert_eq!(wgsl_const(&m, "F32_EPSILON"), F32(f32::EPSILON));
    // The box test's rounding allowance is 1 + 2 gamma(3) (Ize 2013), as in the f32 mode.
    let gamma3 = 3.0 * 0.5 * f32::EPSILON / (1.0 - 3.0 * 0.5 * f32::EPSILON);
    assert_eq!(wgsl_const(&m, "BOX_ROBUST"), F32(reference::BOX_ROBUST_F32));
    assert!(reference::BOX_ROBUST_F32 >= 1.0 + 2.0 * gamma3, "{}", reference::BOX_ROBUST_F32);
    assert_eq!(wgsl_const(&m, "BOX_MISS"), F32(reference::BOX_MISS_F32));
    let integers = [
        ("OUTPUT_SHADED", Output::Shaded as u32),
        ("OUTPUT_HIT_MASK", Output::HitMask as u32),
        ("OUTPUT_DISTANCE", Output::Distance as u32),
        ("OUTPUT_NON_FINITE", Output::NonFinite as u32),
        ("OUTPUT_INSPECT", Output::Inspect as u32),
        ("SPHERE_LECTURE", SphereForm::Lecture as u32),
        ("SPHERE_STABLE", SphereForm::Stable as u32),
        ("TRIANGLE_CRAMER", TriangleForm::Cramer as u32),
        ("TRIANGLE_MOLLER_TRUMBORE", TriangleForm::MollerTrumbore as u32),
        ("TRIANGLE_WATERTIGHT", TriangleForm::Watertight as u32),
        ("OFFSET_FIXED", OffsetMethod::Fixed as u32),
        ("OFFSET_SCALE_AWARE", OffsetMethod::ScaleAware as u32),
        ("FRESNEL_SCHLICK", Fresnel::Schlick as u32),
        ("FRESNEL_EXACT", Fresnel::Exact as u32),
        ("MAX_DEPTH", MAX_DEPTH),
        ("MATERIAL_DIFFUSE", MaterialKind::Diffuse as u32),
        ("MATERIAL_MIRROR", MaterialKind::Mirror as u32),
        ("MATERIAL_GLASS", MaterialKind::Glass as u32),
        ("LIGHT_POINT", LIGHT_POINT),
        ("LIGHT_DIRECTIONAL", LIGHT_DIRECTIONAL),
        ("ACCEL_NONE", raysandbox::accuracy::Accel::None as u32),
        ("ACCEL_BVH", raysandbox::accuracy::Accel::Bvh as u32),
        ("BVH_TRIANGLE_BIT", raysandbox::bvh::TRIANGLE_BIT),
        ("BVH_SHAPE_BIT", raysandbox::bvh::SHAPE_BIT),
        ("BVH_STACK_SIZE", raysandbox::bvh::MAX_TREE_DEPTH),
        ("PCG_MULTIPLIER", reference::PCG_MULTIPLIER),
        ("PCG_INCREMENT", reference::PCG_INCREMENT),
        ("PCG_OUTPUT_MULTIPLIER", reference::PCG_OUTPUT_MULTIPLIER),
        ("JITTER_Y_SEED", reference::JITTER_Y_SEED),
        ("LENS_X_SEED", reference::LENS_X_SEED),
        ("LENS_Y_SEED", reference::LENS_Y_SEED),
        ("LENS_SHIFT_SEED", reference::LENS_SHIFT_SEED),
        ("SHAPE_PLANE", raysandbox::gpu_scene::SHAPE_PLANE),
        ("SHAPE_QUADRIC", raysandbox::gpu_scene::SHAPE_QUADRIC),
        ("SHAPE_TORUS", raysandbox::gpu_scene::SHAPE_TORUS),
        ("SHAPE_IMPLICIT", raysandbox::gpu_scene::SHAPE_IMPLICIT),
        ("IMPLICIT_SPHERE_TRACE", raysandbox::accuracy::ImplicitMethod::SphereTrace as u32),
        ("IMPLICIT_OVER_RELAXED", raysandbox::accuracy::ImplicitMethod::OverRelaxed as u32),
        ("IMPLICIT_BISECTION", raysandbox::accuracy::ImplicitMethod::Bisection as u32),
        ("IMPLICIT_REGULA_FALSI", raysandbox::accuracy::ImplicitMethod::RegulaFalsi as u32),
        ("GRADIENT_FIXED", raysandbox::accuracy::GradientStep::Fixed as u32),
        ("GRADIENT_SCALE_AWARE", raysandbox::accuracy::GradientStep::ScaleAware as u32),
        ("QUADRIC_LECTURE", raysandbox::accuracy::QuadricForm::Lecture as u32),
        ("QUADRIC_STABLE", raysandbox::accuracy::QuadricForm::Stable as u32),
        ("TORUS_CLOSED", raysandbox::accuracy::TorusForm::Closed as u32),
        ("TORUS_POLISHED", raysandbox::accuracy::TorusForm::Polished as u32),
        ("TORUS_BRACKETED", raysandbox::accuracy::TorusForm::Bracketed as u32),
        ("MAX_ROOT_STEPS", reference::shapes_f64::MAX_ROOT_STEPS),
        ("POLISH_STEPS", reference::shapes_f64::POLISH_STEPS),
    ];
    for (name, rust) in integers {
        assert_eq!(wgsl_const(&m, name), U32(rust), "{name}: WGSL (left) vs Rust (right)");
    }
}

/// Every pipeline constant the renderer sets is an `override` of the built-in shader
/// (a knob the shader lost would otherwise do nothing), and the shader's defaults are
/// the values for the shaded output and the default knobs.
#[test]
fn the_builtin_shader_declares_every_pipeline_constant() {
    let m = module();
    for (name, value) in pipeline_constants(Output::Shaded, Accuracy::default(), Features::ALL) {
        let (_, declared) = m
            .overrides
            .iter()
            .find(|(_, o)| o.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("the built-in shader has no `override {name}`"));
        let default = match declared.init.map(|init| literal(&m, init)) {
            Some(U32(v)) => f64::from(v),
            Some(Bool(b)) => f64::from(u8::from(b)),
            // The f32 knobs (ε, ω): the pipeline gets the f64 value rounded to f32.
            Some(naga::Literal::F32(v)) => {
                if v == value as f32 {
                    value
                } else {
                    f64::from(v)
                }
            }
            other => panic!("`override {name}` has default {other:?}, not a u32, f32 or bool"),
        };
        assert_eq!(default, value, "default of `override {name}`: WGSL (left) vs Rust (right)");
    }
}

/// The expressions that `expression` reads, for the kinds a float can flow through.
fn operands(expression: &naga::Expression) -> Vec<naga::Handle<naga::Expression>> {
    use naga::Expression as E;
    match *expression {
        E::Binary { left, right, .. } => vec![left, right],
        E::Unary { expr, .. } | E::As { expr, .. } | E::Splat { value: expr, .. } => vec![expr],
        E::Relational { argument, .. } => vec![argument],
        E::Select { condition, accept, reject } => vec![condition, accept, reject],
        E::Math { arg, arg1, arg2, arg3, .. } => {
            [Some(arg), arg1, arg2, arg3].into_iter().flatten().collect()
        }
        E::Compose { ref components, .. } => components.clone(),
        _ => vec![],
    }
}

/// The bounds `t_min` and `t_max` of every `intersect_*` function are only compared with
/// a distance, chosen between (`min`, `max`, `select`: they pick an operand, which
/// neither rounds nor overflows) or passed on, never computed with: they can be
/// `NO_HIT = 3e38`, and
/// `t_max * det` overflows f32 once |det| > 1.13, which a compiler that assumes finite
/// floats may fold or reorder (design.md §2.1; the watertight test had exactly that).
#[test]
fn intersection_bounds_are_only_compared() {
    use naga::BinaryOperator as B;
    let m = module();
    let mut checked = 0;
    for (_, function) in m.functions.iter() {
        let name = function.name.as_deref().unwrap_or_default();
        if !name.starts_with("intersect_") {
            continue;
        }
        let bounds: Vec<u32> = (0u32..)
            .zip(&function.arguments)
            .filter(|(_, a)| matches!(a.name.as_deref(), Some("t_min" | "t_max")))
            .map(|(i, _)| i)
            .collect();
        assert_eq!(bounds.len(), 2, "{name} takes t_min and t_max");
        checked += 1;
        let is_bound = |h: naga::Handle<naga::Expression>| matches!(function.expressions[h], naga::Expression::FunctionArgument(i) if bounds.contains(&i));
        for (_, expression) in function.expressions.iter() {
            let comparison = matches!(
                expression,
                naga::Expression::Binary {
                    op: B::Less | B::LessEqual | B::Greater | B::GreaterEqual | B::Equal | B::NotEqual,
                    ..
                } | naga::Expression::Math { fun: naga::MathFunction::Min | naga::MathFunction::Max, .. }
                    | naga::Expression::Select { .. }
            );
            if !comparison && operands(expression).into_iter().any(is_bound) {
                panic!("{name} computes with its t_min or t_max: {expression:?}");
            }
        }
    }
    assert_eq!(
        checked, 15,
        "intersect_sphere{{,_lecture,_stable}}, intersect_triangle{{,_cramer,...}}, intersect_shape, \
         intersect_plane, intersect_quadric_*, intersect_torus_*, intersect_implicit"
    );
}

/// `ray_tree_small` and `ray_tree_large` in shaders/raytrace.wgsl are one function written
/// twice (WGSL has no generics): apart from their names and their stack's size, the two
/// bodies must be the same text, so that a fix in one cannot miss the other.
#[test]
fn the_two_bounce_loops_are_the_same_but_for_their_stack() {
    let source = raysandbox::shader::RAYTRACE_WGSL;
    let body = |name: &str| -> String {
        let start = source.find(&format!("fn {name}(")).unwrap_or_else(|| panic!("no fn {name}"));
        let end = source[start..].find("\n}\n").map(|e| start + e).expect("function end");
        source[start..end].replacen(name, "ray_tree_N", 1)
    };
    let small = body("ray_tree_small").replace("array<Branch, SMALL_STACK>", "array<Branch, SIZE>");
    let large = body("ray_tree_large").replace("array<Branch, MAX_DEPTH>", "array<Branch, SIZE>");
    assert!(small.contains("array<Branch, SIZE>") && small.lines().count() > 20, "{small}");
    assert_eq!(small, large);
}
