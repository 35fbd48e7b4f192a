//! Which language a shader file is written in: WGSL against the prelude, or GLSL as
//! GLSL Sandbox or Shadertoy run it. The file's extension decides between WGSL and
//! GLSL; a GLSL file's own text decides between the two sites, and `--dialect` overrides
//! both.

use std::path::Path;

/// A shader dialect.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Dialect {
    /// WGSL that defines `fn main_image(pixel: vec2<f32>) -> vec4<f32>` (shaders/prelude.wgsl).
    Wgsl,
    /// GLSL Sandbox: `void main()` writing `gl_FragColor`, with `time`, `mouse`,
    /// `resolution`, a `sampler2D` back buffer and `surfacePosition`.
    #[value(name = "glslsandbox")]
    GlslSandbox,
    /// Shadertoy's Image pass: `void mainImage(out vec4 fragColor, in vec2 fragCoord)`
    /// with `iTime`, `iResolution`, `iMouse`, `iFrame`, `iDate`, `iChannel0..3`.
    Shadertoy,
}

impl Dialect {
    /// Whether the dialect is GLSL (either site).
    pub fn is_glsl(self) -> bool {
        self != Dialect::Wgsl
    }

    /// The dialect of `path` with contents `text`: `.wgsl` (or any extension but
    /// `.frag`/`.glsl`) is WGSL. A GLSL file is GLSL Sandbox when it defines `main`,
    /// whatever else it defines, as GLSL Sandbox runs every file by its `main` (Shadertoy
    /// ports posted there define `mainImage` and a `main` that calls it); without `main`,
    /// one that defines `mainImage` is Shadertoy, and one that writes `gl_FragColor`
    /// (from a `main` the scan did not see, in a macro say) is GLSL Sandbox. `Err` says
    /// why a GLSL file is neither.
    pub fn detect(path: &Path, text: &str) -> Result<Dialect, String> {
        let glsl = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("frag") || e.eq_ignore_ascii_case("glsl"));
        if !glsl {
            return Ok(Dialect::Wgsl);
        }
        let code = crate::glsl_scan::code_only(text);
        let defines = |name: &str| crate::glsl_scan::defines_function(&code, name);
        if defines("main") {
            Ok(Dialect::GlslSandbox)
        } else if defines("mainImage") {
            Ok(Dialect::Shadertoy)
        } else if crate::glsl_scan::has_identifier(&code, "gl_FragColor") {
            Ok(Dialect::GlslSandbox)
        } else {
            Err("neither `void main()` writing `gl_FragColor` (GLSL Sandbox) nor \
                 `void mainImage(out vec4 fragColor, in vec2 fragCoord)` (Shadertoy) is defined"
                .to_string())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn detect(name: &str, text: &str) -> Result<Dialect, String> {
        Dialect::detect(Path::new(name), text)
    }

    #[test]
    fn the_extension_decides_wgsl_against_glsl() {
        assert_eq!(detect("a.wgsl", "void main() { gl_FragColor = vec4(1.0); }"), Ok(Dialect::Wgsl));
        assert_eq!(detect("a.frag", "void main() { gl_FragColor = vec4(1.0); }"), Ok(Dialect::GlslSandbox));
        assert_eq!(detect("a.GLSL", "void main() { gl_FragColor = vec4(1.0); }"), Ok(Dialect::GlslSandbox));
    }

    #[test]
    fn a_glsl_file_tells_its_site() {
        let toy = "void mainImage(out vec4 fragColor, in vec2 fragCoord) { fragColor = vec4(1.0); }";
        assert_eq!(detect("a.glsl", toy), Ok(Dialect::Shadertoy));
        // `main` in a comment or as part of a longer name says nothing.
        let toy_with_words =
            format!("// void main() would be GLSL Sandbox\nfloat mainly(float x) {{ return x; }}\n{toy}");
        assert_eq!(detect("a.glsl", &toy_with_words), Ok(Dialect::Shadertoy));
        // gl_FragColor alone (main spelled with a space before the parenthesis).
        assert_eq!(
            detect("a.frag", "void main (void) { gl_FragColor = vec4(0.); }"),
            Ok(Dialect::GlslSandbox)
        );
    }

    /// `main` alone (a GLSL 3 style output, no `gl_FragColor`) is GLSL Sandbox too.
    #[test]
    fn main_without_gl_frag_color_is_glsl_sandbox() {
        assert_eq!(detect("a.frag", "out vec4 c;\nvoid main() { c = vec4(1.0); }"), Ok(Dialect::GlslSandbox));
    }

    #[test]
    fn both_sites_are_glsl() {
        assert!(!Dialect::Wgsl.is_glsl());
        assert!(Dialect::GlslSandbox.is_glsl() && Dialect::Shadertoy.is_glsl());
    }

    /// GLSL Sandbox's rule: a file with `main` runs by its `main`, `mainImage` beside it
    /// or not (how Shadertoy ports are posted there); only `mainImage` without `main` is
    /// Shadertoy, `gl_FragColor` in a `mainImage` file included.
    #[test]
    fn main_decides_even_beside_main_image() {
        let port = "void mainImage(out vec4 c, in vec2 p) { c = vec4(1.); }\nvoid main() { mainImage(gl_FragColor, gl_FragCoord.xy); }";
        assert_eq!(detect("a.frag", port), Ok(Dialect::GlslSandbox));
        let main_first = "void main() { mainImage(gl_FragColor, gl_FragCoord.xy); }\nvoid mainImage(out vec4 c, in vec2 p) { c = vec4(1.); }";
        assert_eq!(detect("a.glsl", main_first), Ok(Dialect::GlslSandbox));
        let toy_writing_frag_color = "void mainImage(out vec4 c, in vec2 p) { gl_FragColor = vec4(1.); }";
        assert_eq!(detect("a.glsl", toy_writing_frag_color), Ok(Dialect::Shadertoy));
    }

    #[test]
    fn an_empty_file_says_what_to_define() {
        let neither = "float f(float x) { return x; }";
        assert!(detect("a.frag", neither).unwrap_err().contains("mainImage"));
    }
}
