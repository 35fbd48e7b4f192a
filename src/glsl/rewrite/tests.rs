//! The rewrite's rules, each at its edges.

use super::*;

fn sandbox(text: &str) -> Rewritten {
    rewrite(text, Dialect::GlslSandbox).unwrap_or_else(|e| panic!("{e:?}"))
}

fn texts(r: &Rewritten) -> Vec<&str> {
    r.lines.iter().map(|l| l.text.as_str()).collect()
}

/// `text` with its runs of spaces as one: where blanking left spaces.
fn squash(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Whatever a rule does, the user's lines stay one for one.
#[test]
fn every_user_line_keeps_its_line() {
    let text = "#version 100\n#ifdef GL_ES\nprecision mediump float;\n#endif GL_ES\nuniform float time;\nvoid main() {\n  gl_FragColor = vec4(time);\n}\n";
    let r = sandbox(text);
    assert_eq!(r.lines.len(), text.lines().count());
    assert!(r.lines.iter().enumerate().all(|(k, l)| l.origin == k));
}

#[test]
fn version_extension_and_endif_names_are_dropped() {
    let r = sandbox("#version 100\n#extension GL_OES_standard_derivatives : enable\n#ifdef X\n#endif X\n");
    assert!(texts(&r)[0].trim().is_empty() && texts(&r)[1].trim().is_empty());
    assert_eq!(texts(&r)[2], "#ifdef X");
    assert_eq!(texts(&r)[3].trim_end(), "#endif");
}

#[test]
fn precision_statements_and_qualifiers_are_blanked_in_place() {
    let r = sandbox("precision highp float;\nuniform mediump vec2 resolution;\nlowp vec3 c;\n");
    assert!(texts(&r)[0].trim().is_empty());
    assert!(texts(&r)[1].trim().is_empty(), "a site uniform, blanked too");
    assert_eq!(texts(&r)[2], "     vec3 c;", "same columns");
}

#[test]
fn site_uniforms_go_and_samplers_become_texture_units() {
    let r = sandbox("uniform float time;\nuniform vec2 mouse, resolution;\nuniform sampler2D backBuffer;\n");
    assert!(texts(&r)[0].trim().is_empty() && texts(&r)[1].trim().is_empty());
    assert_eq!(texts(&r)[2], "const int backBuffer = 0;");
    let error = rewrite("uniform float audio;\n", Dialect::GlslSandbox).unwrap_err();
    assert_eq!(error.span, 14..19);
    let error = rewrite("uniform float iTime;\nuniform vec2 time;\n", Dialect::Shadertoy).unwrap_err();
    assert_eq!(
        &"uniform float iTime;\nuniform vec2 time;\n"[error.span], "time",
        "iTime is Shadertoy's, time is not"
    );
}

#[test]
fn varyings_outputs_and_the_entry_point_are_renamed() {
    let r = sandbox("varying vec2 surfacePosition;\nvoid main() { gl_FragColor = vec4(1.0); }\n");
    assert!(texts(&r)[0].trim().is_empty());
    assert_eq!(texts(&r)[1], "void rs_user_main() { rs_FragColor = vec4(1.0); }");
    let r = sandbox("out vec4 color;\nvoid main() { color = vec4(1.0); }\n");
    assert!(texts(&r)[0].trim().is_empty());
    assert_eq!(texts(&r)[1], "void rs_user_main() { rs_FragColor = vec4(1.0); }");
    assert!(rewrite("varying vec2 uv;\n", Dialect::GlslSandbox).is_err());
}

#[test]
fn texture_calls_take_a_unit_also_inside_defines() {
    let r = sandbox(
        "#define T(p) texture2D(b, p)\nvec4 f(vec2 p) { return texture2D(b, p) + texture(b, p) + texelFetch(b, ivec2(0), 0); }\n",
    );
    assert_eq!(texts(&r)[0], "#define T(p) rs_texture(b, p)");
    // Spaces between `#` and `define` are GLSL too.
    assert_eq!(texts(&sandbox("#  define T(p) texture2D(b, p)\n"))[0], "#  define T(p) rs_texture(b, p)");
    assert_eq!(
        texts(&r)[1],
        "vec4 f(vec2 p) { return rs_texture(b, p) + rs_texture(b, p) + rs_texelFetch(b, ivec2(0), 0); }"
    );
    // A variable named `texture` is not a call.
    assert_eq!(squash(texts(&sandbox("float texture = 1.0;\n"))[0]), "float texture ;");
}

#[test]
fn const_in_parameters_lose_const() {
    let r = sandbox("float f(const in float x) { return x; }\n");
    assert_eq!(texts(&r)[0], "float f(      in float x) { return x; }");
}

#[test]
fn divisions_by_zero_literals_divide_by_a_variable() {
    let r = sandbox("const float INF = 1.0 / 0.0;\nfloat g() { const float big = 1./0.; return big; }\n");
    // The file-scope one is no longer const, so its initialiser moves.
    assert_eq!(squash(texts(&r)[0]), "float INF ;");
    assert!(texts(&r)[0].starts_with("      float"), "`const` blanked in place");
    assert_eq!(r.moved.iter().map(|l| l.text.as_str()).collect::<Vec<_>>(), ["INF = 1.0 / rs_zero;"]);
    assert_eq!(texts(&r)[1], "float g() {       float big = 1./rs_zero; return big; }");
    // Not a zero, or an integer zero: untouched.
    assert_eq!(sandbox("float h = 1.0 / 0.5;\n").moved[0].text, "h = 1.0 / 0.5;");
    assert_eq!(texts(&sandbox("const int n = 1 / 0;\n"))[0], "const int n = 1 / 0;");
    // Zeros after other operators are no divisions.
    let zeros = "void g() { float a = 0.0; a = a * 0. - 0.0 + (0.0); }";
    assert_eq!(texts(&sandbox(&format!("{zeros}\n")))[0], zeros);
}

/// Non-constant file-scope initialisers move into the entry point, in order, each
/// declarator of a list alone; constants and function bodies stay.
#[test]
fn file_scope_initialisers_move_in_order() {
    let text = "float w = resolution.x;\nvec2 a = vec2(1.0, 2.0), b, c = a * 2.0;\nconst float K = 2.0;\nvoid f() { float local = w; }\nfloat arr[2] = float[2](w,\n  K);\n";
    let r = sandbox(text);
    assert_eq!(squash(texts(&r)[0]), "float w ;");
    assert_eq!(squash(texts(&r)[1]), "vec2 a , b, c ;");
    assert_eq!(texts(&r)[2], "const float K = 2.0;");
    assert_eq!(texts(&r)[3], "void f() { float local = w; }");
    assert_eq!(squash(texts(&r)[4]), "float arr[2]");
    assert_eq!(squash(texts(&r)[5]), ";");
    let moved: Vec<(&str, usize)> = r.moved.iter().map(|l| (l.text.as_str(), l.origin)).collect();
    assert_eq!(
        moved,
        [
            ("w = resolution.x;", 0),
            ("a = vec2(1.0, 2.0);", 1),
            ("c = a * 2.0;", 1),
            ("arr = float[2](w,", 4),
            ("  K);", 5),
        ]
    );
    // The moved text maps back to the user's columns: `resolution` is at 10.
    let columns = r.moved[0].columns.as_ref().unwrap();
    assert_eq!(columns[4], 10);
}

/// A changed line's map sends every byte back to the user's column.
#[test]
fn column_maps_point_into_the_users_line() {
    let text = "void f() { vec4 c = texture2D(b, uv) + bad; }\n";
    let r = sandbox(text);
    let line = &r.lines[0];
    let at = line.text.find("bad").unwrap();
    assert_eq!(line.columns.as_ref().unwrap()[at], text.find("bad").unwrap());
    assert_eq!(r.lines.len(), 1);
    assert!(sandbox("float x;\n").lines[0].columns.is_none(), "unchanged lines carry no map");
}

/// A directive ends a statement: what follows it starts one, so a site uniform, a
/// precision statement and a `const` after a directive line get their rules.
#[test]
fn statements_start_after_directives() {
    let r = sandbox(
        "#define A 1\nuniform float time;\n#ifdef GL_ES\nprecision highp float;\n#endif\nconst float I = 1.0 / 0.0;\n",
    );
    assert_eq!(texts(&r)[0], "#define A 1");
    assert!(texts(&r)[1].trim().is_empty() && texts(&r)[3].trim().is_empty(), "{:?}", texts(&r));
    assert_eq!(squash(texts(&r)[5]), "float I ;");
    assert_eq!(r.moved[0].text, "I = 1.0 / rs_zero;");
}

/// Only a statement's leading `const` loses its `const` to the division rule: a
/// statement that starts with its type keeps it.
#[test]
fn a_division_by_zero_blanks_only_a_leading_const() {
    let r = sandbox("void g() { float x = 1.0 / 0.0; vec2 v = vec2(1.) / 0.; }\n");
    assert_eq!(texts(&r)[0], "void g() { float x = 1.0 / rs_zero; vec2 v = vec2(1.) / rs_zero; }");
}

/// A `layout(...)` qualifier leaves the rule of what it qualifies: an output is
/// renamed, a sampler becomes a texture unit, a constant stays.
#[test]
fn layout_qualifiers_keep_their_declarations_rule() {
    let r = sandbox("layout(location = 0) out vec4 color;\nvoid main() { color = vec4(1.0); }\n");
    assert!(texts(&r)[0].trim().is_empty(), "{:?}", texts(&r));
    assert_eq!(texts(&r)[1], "void rs_user_main() { rs_FragColor = vec4(1.0); }");
    assert_eq!(texts(&sandbox("layout(binding = 0) uniform sampler2D b;\n"))[0], "const int b = 0;");
    let constant = "layout(constant_id = 0) const int N = 4;\n";
    assert_eq!(texts(&sandbox(constant))[0], constant.trim_end());
    assert!(sandbox(constant).moved.is_empty());
    assert_eq!(texts(&sandbox("layout(;\n"))[0], "layout(;", "unclosed: left to naga");
}

/// A precision statement the file ends in the middle of is blanked to its end.
#[test]
fn a_precision_statement_cut_off_at_the_end_is_blanked() {
    assert!(texts(&sandbox("precision highp float"))[0].trim().is_empty());
}

/// The names a declaration declares: each declarator's first identifier at the top
/// level, not those inside its brackets or its initialiser.
#[test]
fn declared_names_skip_array_sizes_and_initialisers() {
    let text = "a[f(1, b)], c = g(d, e), h";
    let toks = tokens(text);
    let refs: Vec<&Token> = toks.iter().collect();
    let names: Vec<String> = declared_names(text, &refs).into_iter().map(|(n, _)| n).collect();
    assert_eq!(names, ["a", "c", "h"]);
}

/// The moved initialiser's name is the declarator's, whatever brackets stand around
/// it; an empty initialiser and a statement with a parenthesis before its `=` (a
/// macro's declaration, say) are left as written.
#[test]
fn initialisers_move_under_their_declarators_name() {
    let moved = |text: &str| sandbox(text).moved.into_iter().map(|l| l.text).collect::<Vec<_>>();
    assert_eq!(moved("float a[2], b = w;\n"), ["b = w;"]);
    assert_eq!(moved("float arr[N] = float[N](w, w);\n"), ["arr = float[N](w, w);"]);
    assert_eq!(moved("float[N] arr = w;\n"), ["arr = w;"]);
    assert_eq!(moved("float a = ;\n"), Vec::<String>::new());
    assert_eq!(texts(&sandbox("float a = ;\n"))[0], "float a = ;");
    assert_eq!(moved("V(x) = w;\n"), Vec::<String>::new());
}

/// The refusals name the site and what it gives.
#[test]
fn texture_functions_without_a_channel_form_are_refused_at_the_call() {
    let e = rewrite(
        "vec4 f(vec2 uv) {\n    return textureOffset(iChannel0, uv, ivec2(1));\n}\n",
        Dialect::Shadertoy,
    )
    .unwrap_err();
    assert_eq!(e.span, 29..42);
    assert!(e.message.starts_with("`textureOffset` is not supported on a channel here"), "{}", e.message);
    // A variable of that name is not a call.
    assert!(rewrite("float textureGather = 1.0;\n", Dialect::Shadertoy).is_ok());
}

#[test]
fn sampler_parameters_take_the_unit() {
    let r = rewrite(
        "vec4 f(sampler2D s, in samplerCube c) { return texture(s, vec2(0)); }\n",
        Dialect::Shadertoy,
    )
    .unwrap();
    assert_eq!(texts(&r)[0], "vec4 f(int s, in int c) { return rs_texture(s, vec2(0)); }");
    let r = rewrite(
        "vec4 g(vec2 p) { return textureGrad(iChannel1, p, dFdx(p), dFdy(p)); }\n",
        Dialect::Shadertoy,
    )
    .unwrap();
    assert!(texts(&r)[0].contains("rs_textureGrad(iChannel1"), "{:?}", texts(&r));
}

#[test]
fn refusals_name_the_site_and_its_inputs() {
    let message = |text: &str, dialect| rewrite(text, dialect).unwrap_err().message;
    let sandbox_uniform = message("uniform float audio;\n", Dialect::GlslSandbox);
    assert_eq!(
        sandbox_uniform,
        "`uniform float audio` is not an input GLSL Sandbox gives shaders (time, mouse, resolution, surfaceSize and sampler2D back buffers)"
    );
    let shadertoy_uniform = message("uniform float audio;\n", Dialect::Shadertoy);
    assert!(
        shadertoy_uniform
            .starts_with("`uniform float audio` is not an input Shadertoy gives shaders (iTime, ")
            && shadertoy_uniform.ends_with("iChannelResolution, iChannelTime, iChannel0..3)"),
        "{shadertoy_uniform}"
    );
    assert_eq!(
        message("uniform vec2 time;\n", Dialect::GlslSandbox),
        "`time` is a float here, as on the site, not a vec2"
    );
    assert_eq!(
        message("varying vec2 uv;\n", Dialect::GlslSandbox),
        "nothing supplies the input `uv`: GLSL Sandbox gives fragment shaders only `varying vec2 surfacePosition`"
    );
    assert_eq!(
        message("in vec2 uv;\n", Dialect::Shadertoy),
        "nothing supplies the input `uv`: Shadertoy gives fragment shaders no inputs but fragCoord"
    );
}
