//! The interpreter against closed forms: every construct it covers, and a clear refusal
//! of what it does not.

use glam::DVec3;

use super::Interpreter;

fn module(source: &str) -> naga::Module {
    naga::front::wgsl::parse_str(source).unwrap_or_else(|e| panic!("{}", e.emit_to_string(source)))
}

fn at(source: &str, name: &str, p: DVec3) -> f64 {
    let m = module(source);
    Interpreter::new(&m, name).unwrap().value_at(p).unwrap()
}

#[test]
fn arithmetic_vectors_and_built_ins_are_f64() {
    let source = "fn f(p: vec3<f32>) -> f32 { return length(p) - 1.0; }\n\
                  fn g(p: vec3<f32>) -> f32 { let q = abs(p.xzy) * vec3<f32>(2.0); return max(q.x, q.y) + dot(q, p) / 3.0; }\n\
                  fn h(p: vec3<f32>) -> f32 { return clamp(p.x, -0.5, 0.5) + smoothstep(0.0, 1.0, p.y) + mix(1.0, 3.0, p.z) + select(1.0, 2.0, p.x > 0.0); }";
    let p = DVec3::new(0.1, -0.7, 0.3);
    // 0.1 is not an f32: the interpreter keeps f64's value of the literal's f32.
    assert_eq!(at(source, "f", DVec3::new(3.0, 4.0, 0.0)), 4.0);
    assert!((at(source, "f", p) - (p.length() - 1.0)).abs() < 1e-15);
    let q = DVec3::new(p.x.abs(), p.z.abs(), p.y.abs()) * 2.0;
    assert!((at(source, "g", p) - (q.x.max(q.y) + q.dot(p) / 3.0)).abs() < 1e-15);
    let t = 0.0f64;
    let smooth = t * t * (3.0 - 2.0 * t);
    let expected = 0.1 + smooth + (1.0 * (1.0 - 0.3) + 3.0 * 0.3) + 2.0;
    assert!((at(source, "h", p) - expected).abs() < 1e-7, "{}", at(source, "h", p));
}

#[test]
fn variables_loops_branches_switches_and_calls_run() {
    let source = "const N: i32 = 4;\n\
                  var<private> calls: u32 = 0u;\n\
                  fn ball(p: vec3<f32>, c: vec3<f32>, r: f32) -> f32 { calls += 1u; return length(p - c) - r; }\n\
                  fn f(p: vec3<f32>) -> f32 {\n\
                      var d = 1e9;\n\
                      var centres = array<vec3<f32>, 2>(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(-1.0, 0.0, 0.0));\n\
                      for (var i = 0; i < N; i++) {\n\
                          if i >= 2 { continue; }\n\
                          d = min(d, ball(p, centres[i], 0.5));\n\
                      }\n\
                      var k = 0.0;\n\
                      switch calls { case 2u: { k = 10.0; } default: { k = -1.0; } }\n\
                      var v = vec2<f32>(0.0);\n\
                      v.y = 3.0;\n\
                      loop { v.x += 1.0; if v.x >= 3.0 { break; } }\n\
                      return d + k + v.x * v.y;\n\
                  }";
    // Nearest centre (1, 0, 0) at distance 1: d = 0.5; two calls: k = 10; v = (3, 3).
    assert_eq!(at(source, "f", DVec3::new(2.0, 0.0, 0.0)), 0.5 + 10.0 + 9.0);
}

#[test]
fn matrices_rotate_points() {
    let source = "fn f(p: vec3<f32>) -> f32 {\n\
                      let c = cos(p.z); let s = sin(p.z);\n\
                      let m = mat3x3<f32>(vec3<f32>(c, s, 0.0), vec3<f32>(-s, c, 0.0), vec3<f32>(0.0, 0.0, 1.0));\n\
                      let q = m * p;\n\
                      return q.x + 10.0 * (p * m).y;\n\
                  }";
    // The angle from p: `cos(0.5)` naga folds into an f32 literal.
    let p = DVec3::new(1.0, 2.0, 0.5);
    let (c, s) = (0.5f64.cos(), 0.5f64.sin());
    let expected = (c * p.x - s * p.y) + 10.0 * (-s * p.x + c * p.y);
    assert!((at(source, "f", p) - expected).abs() < 1e-12);
}

/// transpose, determinant, refract and ldexp against closed forms: the transpose of a
/// rotation turns back, det of a scaled rotation is the scales' product, refraction at
/// normal incidence goes straight on and past the critical angle is zero.
#[test]
fn matrix_built_ins_refract_and_ldexp_are_closed_forms() {
    let source = "fn f(p: vec3<f32>) -> f32 {\n\
                      let c = cos(p.z); let s = sin(p.z);\n\
                      let m = mat3x3<f32>(vec3<f32>(c, s, 0.0), vec3<f32>(-s, c, 0.0), vec3<f32>(0.0, 0.0, 1.0));\n\
                      let back = transpose(m) * (m * p);\n\
                      let scaled = mat3x3<f32>(2.0 * m[0], 3.0 * m[1], 0.5 * m[2]);\n\
                      let m4 = mat4x4<f32>(vec4<f32>(2.0, 0.0, 0.0, 1.0), vec4<f32>(0.0, 1.0, 0.0, 0.0), vec4<f32>(0.0, 0.0, 1.0, 0.0), vec4<f32>(1.0, 0.0, 0.0, 1.0));\n\
                      let wide = transpose(mat2x3<f32>(1.0, 2.0, 3.0, 4.0, 5.0, 6.0));\n\
                      return back.x + 10.0 * determinant(scaled) + 100.0 * determinant(m4) + 1000.0 * wide[2].y;\n\
                  }\n\
                  fn g(p: vec3<f32>) -> f32 {\n\
                      let straight = refract(vec3<f32>(0.0, 0.0, -1.0), vec3<f32>(0.0, 0.0, 1.0), 0.5);\n\
                      let total = refract(normalize(vec3<f32>(1.0, 0.0, -0.1)), vec3<f32>(0.0, 0.0, 1.0), 1.5);\n\
                      return straight.z + 10.0 * length(total) + ldexp(p.x, 3);\n\
                  }";
    let p = DVec3::new(1.0, 2.0, 0.5);
    // back = p; det = 2 · 3 · 0.5 = 3; det(m4) = 2 - 1 = 1; wide's third column is (3, 6).
    let expected = 1.0 + 10.0 * 3.0 + 100.0 * 1.0 + 1000.0 * 6.0;
    assert!((at(source, "f", p) - expected).abs() < 1e-9, "{}", at(source, "f", p));
    // Straight on: z = -1; past the critical angle: 0; 1 · 2^3 = 8.
    assert!((at(source, "g", p) - (-1.0 + 0.0 + 8.0)).abs() < 1e-12, "{}", at(source, "g", p));
}

#[test]
fn integers_wrap_and_divide_as_wgsl_says() {
    let source = "fn f(p: vec3<f32>) -> f32 {\n\
                      let big = i32(p.x);\n\
                      let zero = i32(p.y);\n\
                      let wrapped = big * 4;\n\
                      return f32(wrapped) + f32(7 / zero) + f32(u32(p.z) >> 1u) + (-7.5 % 2.0);\n\
                  }";
    // 2^30 * 4 wraps to 0; 7 / 0 is 7; 5 >> 1 is 2; -7.5 % 2 is -1.5 (truncated).
    assert_eq!(at(source, "f", DVec3::new(1073741824.0, 0.0, 5.0)), 0.0 + 7.0 + 2.0 - 1.5);
}

#[test]
fn what_it_does_not_evaluate_is_refused_by_name() {
    let refused = |source: &str| {
        let m = module(source);
        Interpreter::new(&m, "f").err().expect("refused")
    };
    let bits = refused("fn f(p: vec3<f32>) -> f32 { return f32(countOneBits(u32(p.x))); }");
    assert!(bits.contains("countOneBits"), "{bits}");
    let called = refused(
        "fn helper(x: f32) -> f32 { return f32(reverseBits(u32(x))); }\n\
         fn f(p: vec3<f32>) -> f32 { return helper(p.x); }",
    );
    assert!(called.contains("`helper`") && called.contains("reverseBits"), "{called}");
    let missing = refused("fn g(p: vec3<f32>) -> f32 { return 1.0; }");
    assert!(missing.contains("no function `f`"), "{missing}");
}

#[test]
fn a_loop_that_never_ends_is_an_error_not_a_hang() {
    let source =
        "fn f(p: vec3<f32>) -> f32 { var x = p.x; loop { x += 1.0; if x < 0.0 { break; } } return x; }";
    let m = module(source);
    let error = Interpreter::new(&m, "f").unwrap().value_at(DVec3::ONE).unwrap_err();
    assert!(error.contains("more than"), "{error}");
}
