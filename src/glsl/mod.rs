//! GLSL shaders as GLSL Sandbox and Shadertoy run them, through naga's GLSL front end.
//!
//! The composed source is a header (`shaders/glsl/common.glsl`, then the site's inputs,
//! `shaders/glsl/sandbox.glsl` or `shaders/glsl/shadertoy.glsl`), the user's lines
//! rewritten one for one ([`rewrite`]), and an entry point that sets the inputs up, runs
//! the moved file-scope initialisers in order and calls the user's `main` or
//! `mainImage`. [`crate::shader::ComposedShader`] keeps the map from each composed line
//! back to the user's line and column.
//!
//! The pipeline stores the image with GL's rows, bottom-up: `gl_FragCoord` (top-left in
//! Vulkan) then counts from the bottom of the picture as on the sites, and so do
//! `dFdy`, back-buffer reads and the mouse; the image is flipped once where it is shown
//! or read back. Its target is 8-bit RGBA without sRGB encoding: the sites' colours are
//! display values, stored as written ([`crate::pipeline::DISPLAY_ENCODED_FORMAT`]).

pub mod naga_gaps;
pub mod rewrite;

use std::ops::Range;

use crate::dialect::Dialect;
pub use rewrite::{Line, RewriteError, Rewritten, rewrite};

/// The header every GLSL shader gets: the frame block and the back buffer.
pub const COMMON_GLSL: &str = include_str!("../../shaders/glsl/common.glsl");
/// GLSL Sandbox's inputs.
pub const SANDBOX_GLSL: &str = include_str!("../../shaders/glsl/sandbox.glsl");
/// The channels of a shader of one file: the back buffer and three black units.
pub const BACK_BUFFER_GLSL: &str = include_str!("../../shaders/glsl/back_buffer.glsl");
/// Shadertoy's inputs.
pub const SHADERTOY_GLSL: &str = include_str!("../../shaders/glsl/shadertoy.glsl");

/// One line of a composed GLSL shader.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Piece {
    /// A line of the program's own (header or entry point): its file's name and line.
    Program { name: &'static str, line: usize, text: String },
    /// A line from the user's file.
    User(Line),
    /// A line from the shader's Common code (Shadertoy's Common tab), before the pass's.
    Common(Line),
}

/// Which of a pass's texts a rewrite error is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    Pass,
    Common,
}

/// The composed lines of `text`, a shader in `dialect` (GLSL Sandbox or Shadertoy).
pub fn compose(text: &str, dialect: Dialect) -> Result<Vec<Piece>, RewriteError> {
    compose_pass(None, text, dialect, None).map_err(|(_, e)| e)
}

/// The name in messages of a multipass pass's channel header.
pub const CHANNEL_HEADER: &str = "channel header";

/// The composed lines of a pass whose shader has `common` code: Common's lines, then
/// the pass's own (`text`), each rewritten on its own; Common's moved initialisers run
/// first. `channels` is the pass's channel header (src/multipass/channels.rs), or
/// `None` for a shader of one file's (shaders/glsl/back_buffer.glsl). An error says
/// which text it is in.
pub fn compose_pass(
    common: Option<&str>,
    text: &str,
    dialect: Dialect,
    channels: Option<&str>,
) -> Result<Vec<Piece>, (Part, RewriteError)> {
    let common = common.map(|c| rewrite(c, dialect)).transpose().map_err(|e| (Part::Common, e))?;
    let rewritten = rewrite(text, dialect).map_err(|e| (Part::Pass, e))?;
    let mut pieces = Vec::new();
    let program = |name: &'static str, source: &str, pieces: &mut Vec<Piece>| {
        for (k, line) in source.lines().enumerate() {
            pieces.push(Piece::Program { name, line: k + 1, text: line.to_string() });
        }
    };
    let header = crate::builtin_shaders::text;
    program("shaders/glsl/common.glsl", &header("glsl/common.glsl", COMMON_GLSL), &mut pieces);
    match channels {
        Some(channels) => program(CHANNEL_HEADER, channels, &mut pieces),
        None => program(
            "shaders/glsl/back_buffer.glsl",
            &header("glsl/back_buffer.glsl", BACK_BUFFER_GLSL),
            &mut pieces,
        ),
    }
    match dialect {
        Dialect::Shadertoy => program(
            "shaders/glsl/shadertoy.glsl",
            &header("glsl/shadertoy.glsl", SHADERTOY_GLSL),
            &mut pieces,
        ),
        _ => program("shaders/glsl/sandbox.glsl", &header("glsl/sandbox.glsl", SANDBOX_GLSL), &mut pieces),
    }
    let (common_lines, common_moved) = common.map_or((Vec::new(), Vec::new()), |c| (c.lines, c.moved));
    pieces.extend(common_lines.into_iter().map(Piece::Common));
    pieces.extend(rewritten.lines.into_iter().map(Piece::User));
    program("entry point", "void rs_globals() {", &mut pieces);
    pieces.extend(common_moved.into_iter().map(Piece::Common));
    pieces.extend(rewritten.moved.into_iter().map(Piece::User));
    let entry = match dialect {
        Dialect::Shadertoy => ENTRY_SHADERTOY,
        _ => ENTRY_SANDBOX,
    };
    program("entry point", entry, &mut pieces);
    Ok(pieces)
}

const ENTRY_SANDBOX: &str = "}
void main() {
    rs_setup();
    rs_globals();
    rs_FragColor = vec4(0.0, 0.0, 0.0, 1.0);
    rs_user_main();
}";

const ENTRY_SHADERTOY: &str = "}
void main() {
    rs_setup();
    rs_globals();
    vec4 rs_color = vec4(0.0, 0.0, 0.0, 1.0);
    mainImage(rs_color, gl_FragCoord.xy);
    rs_FragColor = rs_color;
}";

/// The name of the fragment entry point of a composed GLSL shader.
pub const ENTRY_POINT: &str = "main";

/// Parses composed GLSL with naga's front end. An error carries its byte span in
/// `source` when naga gives one. Callers guard it against naga's panics
/// ([`crate::shader::ComposedShader::validate`]).
pub fn parse(source: &str) -> Result<naga::Module, (Option<Range<usize>>, String)> {
    let options = naga::front::glsl::Options::from(naga::ShaderStage::Fragment);
    naga::front::glsl::Frontend::default().parse(&options, source).map_err(|errors| {
        match errors.errors.into_iter().next() {
            Some(error) => (error.meta.to_range(), error.kind.to_string()),
            None => (None, "naga's GLSL front end failed without saying why".to_string()),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The composed text of `pieces`.
    fn source_of(pieces: &[Piece]) -> String {
        pieces
            .iter()
            .map(|p| match p {
                Piece::Program { text, .. } => format!("{text}\n"),
                Piece::User(line) | Piece::Common(line) => format!("{}\n", line.text),
            })
            .collect()
    }

    /// The member offsets of a struct type named `name` in `module`.
    fn offsets(module: &naga::Module, name: &str) -> Vec<u32> {
        let ty = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no type {name}"));
        match &ty.1.inner {
            naga::TypeInner::Struct { members, .. } => members.iter().map(|m| m.offset).collect(),
            other => panic!("{name} is {other:?}"),
        }
    }

    /// shaders/glsl/common.glsl's frame block is shaders/prelude.wgsl's `Frame`, member
    /// for member at the same offsets: the GLSL header reads the same buffer.
    #[test]
    fn the_glsl_frame_block_matches_the_wgsl_frame() {
        let pieces = compose("void main() { gl_FragColor = vec4(time); }\n", Dialect::GlslSandbox).unwrap();
        let glsl = parse(&source_of(&pieces)).unwrap_or_else(|(_, e)| panic!("{e}"));
        let wgsl = naga::front::wgsl::parse_str(crate::shader::PRELUDE_WGSL).unwrap();
        let frame = offsets(&wgsl, "Frame");
        assert_eq!(offsets(&glsl, "RsFrame"), frame);
        assert_eq!(frame.len(), 27, "a new Frame member needs its twin in common.glsl");
    }

    /// The composed shader keeps the user's lines in order, between the header and the
    /// entry point, and both sites' headers parse.
    #[test]
    fn both_sites_compose_and_parse() {
        for (dialect, text) in [
            (Dialect::GlslSandbox, "uniform float time;\nvoid main() { gl_FragColor = vec4(time); }\n"),
            (Dialect::Shadertoy, "void mainImage(out vec4 c, in vec2 p) {\n    c = vec4(iTime); }\n"),
        ] {
            let pieces = compose(text, dialect).unwrap();
            let user: Vec<usize> = pieces
                .iter()
                .filter_map(|p| match p {
                    Piece::User(line) => Some(line.origin),
                    Piece::Program { .. } | Piece::Common(_) => None,
                })
                .collect();
            assert_eq!(user, [0, 1]);
            // The program's lines count from 1 in each of its files.
            assert_eq!(
                pieces[0],
                Piece::Program { name: "shaders/glsl/common.glsl", line: 1, text: "#version 450".into() }
            );
            let header_lines: Vec<usize> = pieces
                .iter()
                .filter_map(|p| match p {
                    Piece::Program { name: "shaders/glsl/common.glsl", line, .. } => Some(*line),
                    _ => None,
                })
                .collect();
            assert_eq!(header_lines, (1..=COMMON_GLSL.lines().count()).collect::<Vec<_>>());
            let module = parse(&source_of(&pieces)).unwrap_or_else(|(_, e)| panic!("{dialect:?}: {e}"));
            assert!(module.entry_points.iter().any(|e| e.name == ENTRY_POINT));
        }
    }

    /// Common's lines come before the pass's and its moved initialisers run first; both
    /// parse as one shader, the pass calling what Common defines.
    #[test]
    fn common_comes_before_the_pass_and_its_initialisers_run_first() {
        let common = "float k = iTime;\nfloat twice(float x) { return 2.0 * x; }\n";
        let pass = "float j = k;\nvoid mainImage(out vec4 c, in vec2 p) { c = vec4(twice(j)); }\n";
        let pieces = compose_pass(Some(common), pass, Dialect::Shadertoy, None).unwrap();
        let order: Vec<(char, usize)> = pieces
            .iter()
            .filter_map(|p| match p {
                Piece::Common(l) => Some(('c', l.origin)),
                Piece::User(l) => Some(('p', l.origin)),
                Piece::Program { .. } => None,
            })
            .collect();
        assert_eq!(
            order,
            [('c', 0), ('c', 1), ('p', 0), ('p', 1), ('c', 0), ('p', 0)],
            "lines, then the moves"
        );
        parse(&source_of(&pieces)).unwrap_or_else(|(_, e)| panic!("{e}"));
        let (part, _) =
            compose_pass(Some("uniform float audio;\n"), pass, Dialect::Shadertoy, None).unwrap_err();
        assert_eq!(part, Part::Common);
        let (part, _) =
            compose_pass(Some(common), "uniform float audio;\n", Dialect::Shadertoy, None).unwrap_err();
        assert_eq!(part, Part::Pass);
    }
}
