//! Unit tests of `src/shader.rs`.

use super::*;
use std::collections::HashMap;

struct Memory(HashMap<PathBuf, String>);

impl SourceFiles for Memory {
    fn read(&self, path: &Path) -> std::io::Result<String> {
        self.0
            .get(&normalize(path))
            .cloned()
            .ok_or_else(|| std::io::Error::from(std::io::ErrorKind::NotFound))
    }
}

fn files(entries: &[(&str, &str)]) -> Memory {
    Memory(entries.iter().map(|(p, t)| (normalize(Path::new(p)), t.to_string())).collect())
}

const MAIN: &str = "fn main_image(pixel: vec2<f32>) -> vec4<f32> {\n    return vec4<f32>(tint(), 1.0);\n}\n";

/// `/s/main.wgsl` alone: [`MAIN`] with a `tint` of `value` in every channel.
fn one_main(value: f32) -> Memory {
    files(&[("/s/main.wgsl", &format!("fn tint() -> vec3<f32> {{ return vec3<f32>({value:?}); }}\n{MAIN}"))])
}

#[test]
fn includes_resolve_relative_to_the_including_file() {
    let fs = files(&[
        (
            "/s/main.wgsl",
            "#include \"lib/colors.wgsl\"\n// after\nfn main_image(pixel: vec2<f32>) -> vec4<f32> { return vec4<f32>(tint(), 1.0); }\n",
        ),
        ("/s/lib/colors.wgsl", "#include \"base.wgsl\"\nfn tint() -> vec3<f32> { return base(); }\n"),
        ("/s/lib/base.wgsl", "fn base() -> vec3<f32> { return vec3<f32>(1.0); }\n"),
    ]);
    let shader = ComposedShader::compose(Path::new("/s/main.wgsl"), &fs).unwrap();
    assert_eq!(shader.files.len(), 3);
    assert_eq!(shader.files[2], PathBuf::from("/s/lib/base.wgsl"));
    let user = shader.user_source();
    assert!(user.find("fn base").unwrap() < user.find("fn tint").unwrap());
    assert!(user.find("fn tint").unwrap() < user.find("// after").unwrap());
    shader.validate().unwrap();
}

#[test]
fn each_file_is_included_once() {
    let fs = files(&[
        ("/s/main.wgsl", &format!("#include \"a.wgsl\"\n#include \"a.wgsl\"\n{MAIN}")),
        ("/s/a.wgsl", "fn tint() -> vec3<f32> { return vec3<f32>(0.5); }\n"),
    ]);
    let shader = ComposedShader::compose(Path::new("/s/main.wgsl"), &fs).unwrap();
    assert_eq!(shader.user_source().matches("fn tint").count(), 1);
    shader.validate().unwrap();
}

#[test]
fn include_cycle_names_the_including_file_and_line() {
    let fs = files(&[
        ("/s/main.wgsl", &format!("#include \"a.wgsl\"\n{MAIN}")),
        ("/s/a.wgsl", "// a\n  #include \"b.wgsl\"\n"),
        ("/s/b.wgsl", "#include \"a.wgsl\"\n"),
    ]);
    let e = ComposedShader::compose(Path::new("/s/main.wgsl"), &fs).unwrap_err();
    let at = e.location().unwrap();
    assert_eq!((at.file.as_str(), at.line, at.column), ("/s/b.wgsl", 1, 11), "{e}");
    assert!(e.to_string().contains("cycle"), "{e}");
}

#[test]
fn missing_include_names_the_including_file_and_line() {
    let fs = files(&[("/s/main.wgsl", &format!("// x\n#include \"nope.wgsl\"\n{MAIN}"))]);
    let e = ComposedShader::compose(Path::new("/s/main.wgsl"), &fs).unwrap_err();
    let at = e.location().unwrap();
    assert_eq!((at.file.as_str(), at.line, at.column, at.width), ("/s/main.wgsl", 2, 11, 9), "{e}");
    assert!(e.to_string().contains("nope.wgsl"), "{e}");
}

/// A main file and an include written to a temporary directory, read through [`Disk`].
fn on_disk(include: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let main = dir.path().join("main.wgsl");
    std::fs::write(&main, format!("// x\n#include \"{include}\"\n{MAIN}")).unwrap();
    (dir, main)
}

fn include_error(main: &Path) -> ShaderError {
    let Err(e) = ComposedShader::compose(main, &Disk) else { panic!("the include was read") };
    let at = e.location().unwrap_or_else(|| panic!("not located: {e}"));
    assert_eq!((at.file.clone(), at.line, at.column), (main.display().to_string(), 2, 11), "{e}");
    e
}

/// `/dev/zero` never ends: including it is an error at the include, at once, instead of
/// a read that fills memory.
#[cfg(unix)]
#[test]
fn including_a_device_is_an_error_at_the_include() {
    let (_dir, main) = on_disk("/dev/zero");
    let e = include_error(&main);
    assert!(e.to_string().contains("cannot include `/dev/zero`: not a regular file"), "{e}");
}

#[test]
fn including_a_directory_is_an_error_at_the_include() {
    let (dir, main) = on_disk("lib");
    std::fs::create_dir(dir.path().join("lib")).unwrap();
    let e = include_error(&main);
    assert!(e.to_string().contains("is a directory"), "{e}");
}

#[test]
fn an_include_over_the_size_limit_is_an_error_at_the_include() {
    let (dir, main) = on_disk("big.wgsl");
    // Sparse: the size is what counts, no 4 MiB are written.
    let big = std::fs::File::create(dir.path().join("big.wgsl")).unwrap();
    big.set_len(MAX_SHADER_FILE_BYTES + 1).unwrap();
    let e = include_error(&main);
    assert!(e.to_string().contains("4 MiB"), "{e}");
}

#[cfg(unix)]
#[test]
fn a_main_shader_that_is_a_device_is_a_read_error() {
    let e = ComposedShader::compose(Path::new("/dev/zero"), &Disk).unwrap_err();
    assert!(matches!(e, ShaderError::Read { .. }), "{e}");
    assert!(e.to_string().contains("not a regular file"), "{e}");
}

#[cfg(unix)]
#[test]
fn only_a_vanished_main_file_counts_as_missing() {
    let gone = ComposedShader::compose(Path::new("/nonexistent/raysandbox/main.wgsl"), &Disk).unwrap_err();
    assert!(gone.is_missing_file(), "{gone}");
    let device = ComposedShader::compose(Path::new("/dev/zero"), &Disk).unwrap_err();
    assert!(!device.is_missing_file(), "{device}");
    let fs = files(&[("/s/main.wgsl", "fn other() {}\n")]);
    let invalid = ComposedShader::compose(Path::new("/s/main.wgsl"), &fs).unwrap_err();
    assert!(!invalid.is_missing_file(), "{invalid}");
}

#[test]
fn include_paths_and_errors_are_placed_at_their_columns() {
    assert_eq!(parse_include("#include   \"a.wgsl\""), Some(Ok((12, "a.wgsl"))));
    assert_eq!(parse_include("  #include \"b/c.wgsl\"  // why"), Some(Ok((12, "b/c.wgsl"))));
    assert_eq!(parse_include("#include    nope"), Some(Err(12)), "no quote: at the path");
    assert_eq!(parse_include("#include \"open"), Some(Err(9)), "unterminated: at the quote");
    assert_eq!(
        parse_include("#include \"a.wgsl\" x"),
        Some(Err(17)),
        "trailing text: just after the closing quote"
    );
    assert_eq!(parse_include("let x = 1;"), None);
}

#[test]
fn malformed_include_is_an_error() {
    let fs = files(&[("/s/main.wgsl", &format!("#include nope.wgsl\n{MAIN}"))]);
    let e = ComposedShader::compose(Path::new("/s/main.wgsl"), &fs).unwrap_err();
    assert_eq!(e.location().unwrap().line, 1, "{e}");
}

#[test]
fn missing_main_image_is_an_error_in_the_users_file() {
    let fs = files(&[("/s/main.wgsl", "fn other() {}\n")]);
    let e = ComposedShader::compose(Path::new("/s/main.wgsl"), &fs).unwrap_err();
    assert_eq!(e.location().unwrap().file, "/s/main.wgsl");
    assert!(e.to_string().contains("main_image"));
}

#[test]
fn parse_error_in_an_include_maps_to_that_file() {
    let fs = files(&[
        ("/s/main.wgsl", &format!("// one\n#include \"a.wgsl\"\n{MAIN}")),
        ("/s/a.wgsl", "fn tint() -> vec3<f32> {\n    let x = 1.0 +;\n    return vec3<f32>(x);\n}\n"),
    ]);
    let shader = ComposedShader::compose(Path::new("/s/main.wgsl"), &fs).unwrap();
    let e = shader.validate().unwrap_err();
    let at = e.location().unwrap();
    assert_eq!((at.file.as_str(), at.line), ("/s/a.wgsl", 2), "{e}");
    assert_eq!(at.source_line, "    let x = 1.0 +;");
    assert_eq!(at.column, 18, "{e}");
}

#[test]
fn validation_error_after_an_include_maps_to_the_main_file() {
    let fs = files(&[
        (
            "/s/main.wgsl",
            "#include \"a.wgsl\"\nfn main_image(pixel: vec2<f32>) -> vec4<f32> {\n    let c: vec3<f32> = tint();\n    return vec4<f32>(c + undefined_thing, 1.0);\n}\n",
        ),
        ("/s/a.wgsl", "fn tint() -> vec3<f32> {\n    return vec3<f32>(1.0);\n}\n"),
    ]);
    let shader = ComposedShader::compose(Path::new("/s/main.wgsl"), &fs).unwrap();
    let e = shader.validate().unwrap_err();
    let at = e.location().unwrap();
    assert_eq!((at.file.as_str(), at.line, at.column), ("/s/main.wgsl", 4, 26), "{e}");
    assert!(e.to_string().contains("undefined_thing"), "{e}");
}

#[test]
fn type_error_is_located() {
    let fs = files(&[(
        "/s/main.wgsl",
        "fn main_image(pixel: vec2<f32>) -> vec4<f32> {\n    let n: u32 = 1.5;\n    return vec4<f32>(1.0);\n}\n",
    )]);
    let e = ComposedShader::compose(Path::new("/s/main.wgsl"), &fs).unwrap().validate().unwrap_err();
    assert_eq!(e.location().unwrap().line, 2, "{e}");
}

#[test]
fn builtin_shader_validates_and_is_not_animated() {
    let shader = ComposedShader::builtin();
    shader.validate().unwrap();
    assert!(!shader.is_animated());
    assert_ne!(shader.content_hash(), 0);
}

/// The byte span of composed line `index` (0-based).
fn composed_line_span(shader: &ComposedShader, index: usize) -> std::ops::Range<usize> {
    let start: usize = shader.source.split_inclusive('\n').take(index).map(str::len).sum();
    start..start + 1
}

#[test]
fn prelude_and_epilogue_lines_are_located_in_them_one_based() {
    let fs = one_main(1.0);
    let shader = ComposedShader::compose(Path::new("/s/main.wgsl"), &fs).unwrap();
    let third = shader.locate(composed_line_span(&shader, 2));
    assert_eq!((third.file.as_str(), third.line), ("prelude.wgsl", 3));
    let last_line = shader.source.lines().count() - 1;
    let last = shader.locate(composed_line_span(&shader, last_line));
    assert_eq!((last.file.as_str(), last.line), ("epilogue", EPILOGUE_WGSL.lines().count()));
}

#[test]
fn a_repeated_include_keeps_the_line_of_the_include_it_replaces() {
    let fs = files(&[
        ("/s/main.wgsl", &format!("#include \"a.wgsl\"\n#include \"a.wgsl\"\n{MAIN}")),
        ("/s/a.wgsl", "fn tint() -> vec3<f32> {\n    return vec3<f32>(1.0);\n}\n"),
    ]);
    let shader = ComposedShader::compose(Path::new("/s/main.wgsl"), &fs).unwrap();
    // The first line the main file itself contributes is the blank one standing for
    // its second, repeated include.
    let index = shader.lines.iter().position(|o| matches!(o, Origin::File { file: 0, .. })).unwrap();
    let at = shader.locate(composed_line_span(&shader, index));
    assert_eq!((at.file.as_str(), at.line), ("/s/main.wgsl", 2));
}

#[test]
fn a_glsl_shader_is_composed_and_located_line_for_line() {
    let text = "uniform vec2 resolution;\n\nvoid main(void) {\n    vec2 marker = gl_FragCoord.xy / resolution;\n    gl_FragColor = vec4(marker, 0.0, 1.0);\n}\n";
    let fs = files(&[("/s/art.frag", text)]);
    let shader = ComposedShader::compose(Path::new("/s/art.frag"), &fs).unwrap();
    assert_eq!(shader.dialect, Dialect::GlslSandbox);
    assert_eq!(shader.user_source(), text);
    shader.validate().unwrap();
    let at = shader.source.find("vec2 marker").unwrap();
    let located = shader.locate(at..at + 4);
    assert_eq!((located.file.as_str(), located.line, located.column), ("/s/art.frag", 4, 5));
    // A span after a lengthened call maps back to the user's columns, width and all.
    let line = "    gl_FragColor = texture2D(back, marker) + vec4(marker, 0.0, 1.0);";
    let text = format!(
        "uniform sampler2D back;\nuniform vec2 resolution;\nvoid main(void) {{\n    vec2 marker = gl_FragCoord.xy / resolution;\n{line}\n}}\n"
    );
    let fs = files(&[("/s/art.frag", &text)]);
    let shader = ComposedShader::compose(Path::new("/s/art.frag"), &fs).unwrap();
    let at = shader.source.find("+ vec4(marker").unwrap() + 7;
    assert_ne!(
        at - shader.source[..at].rfind('\n').unwrap() - 1,
        line.find("+ vec4(marker").unwrap() + 7,
        "the line was rewritten"
    );
    let located = shader.locate(at..at + 6);
    assert_eq!(
        (located.file.as_str(), located.line, located.column, located.width),
        ("/s/art.frag", 5, line.find("+ vec4(marker").unwrap() + 8, 6)
    );
    let beyond = shader.locate(shader.source.len() + 10..shader.source.len() + 20);
    assert_eq!(
        (beyond.file.as_str(), beyond.line),
        ("/s/art.frag", 1),
        "past the end: the main file's start"
    );
    let broken =
        files(&[("/s/art.frag", "void main(void) {\n    gl_FragColor = vec4(1.0);\n    int x = ;\n}\n")]);
    let e = ComposedShader::compose(Path::new("/s/art.frag"), &broken).unwrap().validate().unwrap_err();
    assert_eq!((e.location().unwrap().file.as_str(), e.location().unwrap().line), ("/s/art.frag", 3), "{e}");
}

#[test]
fn the_content_hash_tells_shaders_apart() {
    let one = one_main(1.0);
    let two = one_main(0.5);
    let hash = |fs: &Memory| ComposedShader::compose(Path::new("/s/main.wgsl"), fs).unwrap().content_hash();
    assert_eq!(hash(&one), hash(&one));
    assert_ne!(hash(&one), hash(&two));
}

#[test]
fn a_parse_errors_label_is_added_once_and_only_when_it_says_more() {
    let parse_error = |body: &str| {
        let fs = files(&[("/s/main.wgsl", &format!("fn tint() -> vec3<f32> {{\n{body}\n}}\n{MAIN}"))]);
        let e = ComposedShader::compose(Path::new("/s/main.wgsl"), &fs).unwrap().validate().unwrap_err();
        match e {
            ShaderError::Invalid { message, .. } => message,
            other => panic!("{other}"),
        }
    };
    // naga's label "unknown identifier" says what its message does not.
    let unknown = parse_error("    return vec3<f32>(nowhere);");
    assert_eq!(unknown, "no definition in scope for identifier: `nowhere` (unknown identifier)");
    // Its label "expected expression" is already in the message.
    let expected = parse_error("    let x = 1.0 +;\n    return vec3<f32>(x);");
    assert_eq!(expected, "expected expression, found \";\"");
}

#[test]
fn a_shader_reading_the_clock_or_mouse_is_animated() {
    let animated = |name: &str, text: &str| {
        let fs = files(&[(name, text)]);
        ComposedShader::compose(Path::new(name), &fs).unwrap().is_animated()
    };
    let wgsl = |body: &str| {
        format!("fn main_image(pixel: vec2<f32>) -> vec4<f32> {{\n    return vec4<f32>({body});\n}}\n")
    };
    assert!(animated("/s/a.wgsl", &wgsl("sin(frame.time)")));
    assert!(animated("/s/a.wgsl", &wgsl("frame.mouse.x")));
    assert!(!animated("/s/a.wgsl", &wgsl("pixel.x")));
    let sandbox = |body: &str| {
        format!(
            "uniform float time;\nuniform vec2 mouse;\nvoid main(void) {{\n    gl_FragColor = vec4({body});\n}}\n"
        )
    };
    assert!(animated("/s/a.frag", &sandbox("sin(time)")));
    assert!(!animated("/s/a.frag", &sandbox("1.0")), "declared, not read");
    let same_line = "uniform float time; float t() { return time; }\nvoid main(void) {\n    gl_FragColor = vec4(t());\n}\n";
    assert!(animated("/s/a.frag", same_line), "read after its declaration on the same line");
    let shadertoy =
        |body: &str| format!("void mainImage(out vec4 c, in vec2 p) {{\n    c = vec4({body});\n}}\n");
    assert!(animated("/s/a.glsl", &shadertoy("float(iFrame)")));
    assert!(!animated("/s/a.glsl", &shadertoy("p.x")));
}

#[test]
fn an_error_without_a_span_points_at_the_start_of_the_users_file() {
    let fs = one_main(1.0);
    let shader = ComposedShader::compose(Path::new("/s/main.wgsl"), &fs).unwrap();
    let e = shader.error_at(None, "somewhere".to_string());
    let at = e.location().unwrap();
    assert_eq!((at.file.as_str(), at.line, at.column), ("/s/main.wgsl", 1, 1), "{e}");
}

/// A pass with Common: both parse as one shader; a naga error in either is at its own
/// text's line and column, a rewrite error in Common too; a text without a file is not
/// watched.
#[test]
fn a_pass_with_common_locates_errors_in_the_text_they_are_in() {
    let common = "float twice(float x) {\n    return 2.0 * x;\n}\n";
    let pass = "void mainImage(out vec4 c, in vec2 p) {\n    c = vec4(twice(p.x));\n}\n";
    let text = |name, text| PassText { name, path: None, text };
    let shader = ComposedShader::compose_pass(
        PassText { name: "image.glsl", path: Some(Path::new("/s/image.glsl")), text: pass },
        Some(text("common.glsl", common)),
        None,
    )
    .unwrap();
    shader.validate().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(shader.files, [Path::new("/s/image.glsl")], "the Common text has no file to watch");
    assert_eq!(shader.dialect, Dialect::Shadertoy);
    let in_common = "float twice(float x) {\n    return 2.0 * y;\n}\n";
    let e =
        ComposedShader::compose_pass(text("image.glsl", pass), Some(text("common.glsl", in_common)), None)
            .unwrap()
            .validate()
            .unwrap_err();
    let at = e.location().unwrap_or_else(|| panic!("{e}"));
    assert_eq!((at.file.as_str(), at.line, at.column), ("common.glsl", 2, 18), "{e}");
    let in_pass = "void mainImage(out vec4 c, in vec2 p) {\n    c = vec4(twice(q.x));\n}\n";
    let e =
        ComposedShader::compose_pass(text("image.glsl", in_pass), Some(text("common.glsl", common)), None)
            .unwrap()
            .validate()
            .unwrap_err();
    let at = e.location().unwrap_or_else(|| panic!("{e}"));
    assert_eq!((at.file.as_str(), at.line, at.column), ("image.glsl", 2, 20), "{e}");
    let e = ComposedShader::compose_pass(
        text("image.glsl", pass),
        Some(text("common.glsl", "\nuniform float audio;\n")),
        None,
    )
    .unwrap_err();
    let at = e.location().unwrap();
    assert_eq!((at.file.as_str(), at.line, at.column), ("common.glsl", 2, 15), "{e}");
}
