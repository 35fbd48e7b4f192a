//! The line-preserving rewrite from a site's GLSL (ES 1.0 style, as GLSL Sandbox and
//! Shadertoy accept it) to the Vulkan GLSL 450 that naga's front end parses. Every user
//! line stays one line, in order, so that naga's positions map back to the user's line;
//! each changed line keeps a byte map back to the user's columns. The rules, each with
//! its reason (naga 30 as measured here):
//!
//! - `#version`, `#extension` lines are blanked (the header says `#version 450`);
//!   `#endif NAME` loses the `NAME` (naga rejects it).
//! - `precision ...;` statements and the `lowp`/`mediump`/`highp` qualifiers are blanked
//!   (naga rejects them).
//! - The site's uniforms (`uniform float time;` ...) are blanked: the header declares
//!   them, filled from the frame block. Any `uniform sampler2D NAME;` becomes
//!   `const int NAME = 0;` (texture unit 0: the back buffer, as on the site); an unknown
//!   uniform or varying is an error at its name.
//! - `gl_FragColor` becomes `rs_FragColor` (declared `layout(location = 0) out`), and an
//!   `out vec4 NAME;` (GLSL 3 style) is blanked with `NAME` renamed to it.
//! - `texture2D(`, `texture(`, `texture2DLod(`, `textureLod(`, `texelFetch(`,
//!   `textureSize(` call the header's `rs_` functions, which take a texture unit
//!   (naga parses `texture2D(` as a type constructor and has no combined samplers).
//! - `main` becomes `rs_user_main`: the header's entry point sets the inputs up first.
//! - `const in` parameters lose the `const` (naga does not parse it).
//! - A division by a zero literal (`1.0/0.0`, an infinity) divides by `rs_zero`, a
//!   variable that is 0 (naga rejects infinite constants); a `const` declaration around it
//!   loses its `const`.
//! - File-scope declarations whose initialiser is not `const` are split: the declaration
//!   stays, the assignment moves into the entry point, in order (naga accepts such
//!   initialisers but reads them as 0).
//! - The rules for naga's front-end gaps, in src/glsl/naga_gaps.rs: declarators after
//!   an array split off, unsized arrays sized from their initialisers, literal
//!   arguments outside a built-in's domain hidden from constant evaluation,
//!   single-argument matrix constructors and built-ins naga lacks calling the header.

use std::ops::Range;

use crate::dialect::Dialect;
use crate::glsl_scan::{Kind, Token, tokens};

/// One rewritten line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Line {
    pub text: String,
    /// The user's line it came from (0-based).
    pub origin: usize,
    /// For each byte of `text`, the byte of the user's line it came from; `None` when
    /// the line is unchanged.
    pub columns: Option<Vec<usize>>,
}

/// The user's source, rewritten.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Rewritten {
    /// One per user line, in order.
    pub lines: Vec<Line>,
    /// The moved initialisers (`name = expression;`), in order, for the entry point.
    pub moved: Vec<Line>,
}

/// A construct the rewrite refuses, at a byte range of the user's source.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RewriteError {
    pub span: Range<usize>,
    pub message: String,
}

/// A replacement of the bytes `start..end` of the source.
#[derive(Clone, Debug)]
struct Edit {
    start: usize,
    end: usize,
    /// `None`: blank the range (spaces, newlines kept).
    text: Option<String>,
}

impl From<super::naga_gaps::Insert> for Edit {
    fn from(insert: super::naga_gaps::Insert) -> Edit {
        Edit { start: insert.start, end: insert.end, text: Some(insert.text) }
    }
}

/// A moved initialiser: `name` gets the expression at `expr`.
struct Move {
    name: String,
    expr: Range<usize>,
}

/// The uniforms each site declares for its shaders, with their types.
fn site_uniform(dialect: Dialect, name: &str) -> Option<&'static str> {
    let known: &[(&str, &str)] = match dialect {
        Dialect::GlslSandbox => {
            &[("time", "float"), ("mouse", "vec2"), ("resolution", "vec2"), ("surfaceSize", "vec2")]
        }
        Dialect::Shadertoy => &[
            ("iTime", "float"),
            ("iTimeDelta", "float"),
            ("iFrame", "int"),
            ("iFrameRate", "float"),
            ("iResolution", "vec3"),
            ("iMouse", "vec4"),
            ("iDate", "vec4"),
            ("iSampleRate", "float"),
            ("iChannelResolution", "vec3"),
            ("iChannelTime", "float"),
            ("iChannel0", "sampler2D"),
            ("iChannel1", "sampler2D"),
            ("iChannel2", "sampler2D"),
            ("iChannel3", "sampler2D"),
        ],
        Dialect::Wgsl => &[],
    };
    known.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// Calls renamed to the header's functions, which take a texture unit.
const TEXTURE_CALLS: [(&str, &str); 8] = [
    ("texture2D", "rs_texture"),
    ("texture", "rs_texture"),
    ("texture2DLod", "rs_textureLod"),
    ("textureLod", "rs_textureLod"),
    ("texelFetch", "rs_texelFetch"),
    ("textureSize", "rs_textureSize"),
    ("textureGrad", "rs_textureGrad"),
    ("textureCube", "rs_texture"),
];

/// Texture functions no channel here answers (their forms with offsets, projection,
/// gathers and queries): refused at the call, by name, rather than left to fail on
/// their unit argument inside naga.
const UNSUPPORTED_TEXTURE_CALLS: [&str; 10] = [
    "textureOffset",
    "textureLodOffset",
    "textureGradOffset",
    "texelFetchOffset",
    "textureProj",
    "textureProjLod",
    "textureProjGrad",
    "textureGather",
    "textureQueryLod",
    "textureQueryLevels",
];

/// Sampler types, which naga's GLSL front end has only as constructors: a parameter of
/// one takes the texture unit instead (`vec4 blur(sampler2D s, vec2 uv)` is called with
/// `iChannel0`, a unit).
const SAMPLER_TYPES: [&str; 3] = ["sampler2D", "samplerCube", "sampler3D"];

const PRECISIONS: [&str; 3] = ["lowp", "mediump", "highp"];

/// Rewrites `text`, a shader in `dialect` (GLSL Sandbox or Shadertoy).
pub fn rewrite(text: &str, dialect: Dialect) -> Result<Rewritten, RewriteError> {
    let toks = tokens(text);
    let mut edits: Vec<Edit> = Vec::new();
    let mut moves: Vec<Move> = Vec::new();
    // Names renamed to `rs_FragColor` (GLSL 3 style outputs).
    let mut outputs: Vec<String> = Vec::new();
    let mut depth = 0usize;
    // Index of the first token of the current statement, and of its `const` when it
    // starts with one.
    let mut statement = 0usize;
    let mut statement_const: Option<usize> = None;
    let mut i = 0;
    while i < toks.len() {
        let t = toks[i];
        let next = toks.get(i + 1).copied();
        let word = t.text(text);
        match t.kind {
            Kind::Directive => {
                directive(text, t, &mut edits);
                statement = i + 1;
                statement_const = None;
            }
            Kind::Punct if word == "{" => {
                depth += 1;
                statement = i + 1;
                statement_const = None;
            }
            Kind::Punct if word == "}" => {
                depth = depth.saturating_sub(1);
                statement = i + 1;
                statement_const = None;
            }
            Kind::Punct if word == ";" => {
                let mut inserts = Vec::new();
                super::naga_gaps::declaration(text, &toks[statement..=i], &mut inserts);
                edits.extend(inserts.into_iter().map(Edit::from));
                if depth == 0 {
                    file_scope_statement(
                        text,
                        &toks[statement..=i],
                        dialect,
                        &mut edits,
                        &mut moves,
                        &mut outputs,
                    )?;
                }
                statement = i + 1;
                statement_const = None;
            }
            Kind::Punct if word == "/" => {
                if let Some(n) = next.filter(|n| n.kind == Kind::Number && is_zero(n.text(text))) {
                    edits.push(Edit { start: n.start, end: n.end, text: Some("rs_zero".into()) });
                    if let Some(c) = statement_const.take() {
                        edits.push(blank(toks[c]));
                    }
                    i += 2;
                    continue;
                }
            }
            Kind::Ident => {
                if i == statement && word == "const" {
                    statement_const = Some(i);
                }
                if word == "precision" && i == statement {
                    let end = toks[i..]
                        .iter()
                        .position(|t| t.is_punct(text, ';'))
                        .map_or(toks.len() - 1, |k| i + k);
                    edits.push(Edit { start: t.start, end: toks[end].end, text: None });
                    i = end + 1;
                    statement = i;
                    continue;
                }
                if let Some(insert) = super::naga_gaps::out_of_domain_call(text, &toks, i) {
                    edits.push(Edit::from(insert));
                    if let Some(c) = statement_const.take() {
                        edits.push(blank(toks[c]));
                    }
                }
                unsupported_call(text, t, next)?;
                if word == "const" && next.is_some_and(|n| n.is_ident(text, "in")) {
                    edits.push(blank(t));
                } else if let Some(renamed) = rename(text, &toks, i) {
                    edits.push(Edit { start: t.start, end: t.end, text: renamed });
                }
            }
            _ => {}
        }
        i += 1;
    }
    // GLSL 3 style outputs: every use of the name writes the header's output.
    if !outputs.is_empty() {
        for t in toks.iter().filter(|t| t.kind == Kind::Ident && outputs.iter().any(|o| o == t.text(text))) {
            edits.push(Edit { start: t.start, end: t.end, text: Some("rs_FragColor".into()) });
        }
    }
    Ok(assemble(text, edits, &moves))
}

/// The rewritten lines of `text` under `edits`, and the moved initialisers, each with
/// the edits inside it.
fn assemble(text: &str, mut edits: Vec<Edit>, moves: &[Move]) -> Rewritten {
    edits.sort_by_key(|e| (e.start, e.end));
    // A moved initialiser's blanking covers the edits inside it; those apply to the
    // moved copy instead.
    let main_edits = outermost(&edits);
    let (out, map) = apply(text, 0..text.len(), &main_edits);
    let lines = split_lines(text, &out, &map);
    let mut moved = Vec::new();
    for m in moves {
        let inner: Vec<Edit> = edits
            .iter()
            .filter(|e| e.start >= m.expr.start && e.end <= m.expr.end && e.text.is_some())
            .cloned()
            .collect();
        let (expr, expr_map) = apply(text, m.expr.clone(), &outermost(&inner));
        let prefix = format!("{} = ", m.name);
        let mut assignment = prefix.clone();
        assignment.push_str(&expr);
        assignment.push(';');
        let mut assignment_map = vec![m.expr.start; prefix.len()];
        assignment_map.extend(expr_map);
        assignment_map.push(m.expr.end.saturating_sub(1).max(m.expr.start));
        moved.extend(split_lines(text, &assignment, &assignment_map));
    }
    Rewritten { lines, moved }
}

/// The rule for a directive: blank `#version`/`#extension`, trim `#endif NAME`, and
/// rename inside `#define` bodies as in code.
fn directive(text: &str, t: Token, edits: &mut Vec<Edit>) {
    let body = t.text(text);
    let trimmed = body.trim_start_matches(['#', ' ', '\t']);
    let keyword: String = trimmed.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
    match keyword.as_str() {
        "version" | "extension" => edits.push(Edit { start: t.start, end: t.end, text: None }),
        "endif" => {
            let after = body.find("endif").map_or(body.len(), |k| k + "endif".len());
            if body[after..].trim().chars().next().is_some_and(|c| !c.is_whitespace())
                && !body[after..].trim().starts_with("//")
            {
                edits.push(Edit { start: t.start + after, end: t.end, text: None });
            }
        }
        "define" => {
            // The body's tokens, located in the whole text.
            let offset = t.start + body.find("define").map_or(0, |k| k + "define".len());
            let inner = tokens(&text[offset..t.end]);
            let absolute: Vec<Token> = inner
                .iter()
                .map(|x| Token { kind: x.kind, start: x.start + offset, end: x.end + offset })
                .collect();
            for k in 0..absolute.len() {
                if absolute[k].kind == Kind::Ident
                    && let Some(renamed) = rename(text, &absolute, k)
                {
                    edits.push(Edit { start: absolute[k].start, end: absolute[k].end, text: renamed });
                }
            }
        }
        _ => {}
    }
}

/// The refusal of a texture function no channel answers, if `t` calls one.
fn unsupported_call(text: &str, t: Token, next: Option<Token>) -> Result<(), RewriteError> {
    let word = t.text(text);
    if next.is_some_and(|n| n.is_punct(text, '(')) && UNSUPPORTED_TEXTURE_CALLS.contains(&word) {
        return Err(RewriteError {
            span: t.start..t.end,
            message: format!(
                "`{word}` is not supported on a channel here (texture, textureLod, textureGrad, \
                 texelFetch and textureSize are; docs/glsl.md, \"Multipass shaders\")"
            ),
        });
    }
    Ok(())
}

/// The rename of identifier `toks[i]`, if any: `Some(None)` blanks it.
fn rename(text: &str, toks: &[Token], i: usize) -> Option<Option<String>> {
    let word = toks[i].text(text);
    let called = toks.get(i + 1).is_some_and(|n| n.is_punct(text, '('));
    if PRECISIONS.contains(&word) {
        return Some(None);
    }
    if word == "gl_FragColor" {
        return Some(Some("rs_FragColor".into()));
    }
    if word == "main" {
        return Some(Some("rs_user_main".into()));
    }
    if !called && SAMPLER_TYPES.contains(&word) {
        return Some(Some("int".into()));
    }
    if called && let Some((_, to)) = TEXTURE_CALLS.iter().find(|(from, _)| *from == word) {
        return Some(Some((*to).into()));
    }
    if called && let Some(to) = super::naga_gaps::renamed_call(text, toks, i) {
        return Some(Some(to.into()));
    }
    None
}

/// The rules for a statement at file scope (`toks` ends with its `;`).
fn file_scope_statement(
    text: &str,
    toks: &[Token],
    dialect: Dialect,
    edits: &mut Vec<Edit>,
    moves: &mut Vec<Move>,
    outputs: &mut Vec<String>,
) -> Result<(), RewriteError> {
    let whole = Edit { start: toks[0].start, end: toks[toks.len() - 1].end, text: None };
    // A `layout(...)` qualifier says where, not what: the rules read what follows it
    // (`layout(location = 0) out vec4 fragColor;` is an output like any other).
    let toks = match toks.get(1) {
        Some(open) if toks[0].is_ident(text, "layout") && open.is_punct(text, '(') => {
            super::naga_gaps::matching(text, toks, 1).map_or(toks, |close| &toks[close + 1..])
        }
        _ => toks,
    };
    // Qualifiers that only say precision do not count.
    let words: Vec<&Token> = toks.iter().filter(|t| !PRECISIONS.contains(&t.text(text))).collect();
    let Some(first) = words.first() else {
        return Ok(());
    };
    let names = || declared_names(text, &words[2.min(words.len())..]);
    match first.text(text) {
        "uniform" => {
            let ty = words.get(1).map_or("", |t| t.text(text));
            let declared = names();
            if ty == "sampler2D" && dialect == Dialect::GlslSandbox {
                let consts: Vec<String> = declared.iter().map(|(n, _)| format!("{n} = 0")).collect();
                edits.push(Edit { text: Some(format!("const int {};", consts.join(", "))), ..whole });
                return Ok(());
            }
            for (name, span) in &declared {
                match site_uniform(dialect, name) {
                    Some(expected) if expected == ty => {}
                    // A channel may be a cubemap (src/multipass/).
                    Some("sampler2D") if ty == "samplerCube" => {}
                    Some(expected) => {
                        return Err(RewriteError {
                            span: span.clone(),
                            message: format!("`{name}` is a {expected} here, as on the site, not a {ty}"),
                        });
                    }
                    None => {
                        return Err(RewriteError {
                            span: span.clone(),
                            message: format!(
                                "`uniform {ty} {name}` is not an input {} gives shaders ({})",
                                site_name(dialect),
                                site_inputs(dialect)
                            ),
                        });
                    }
                }
            }
            edits.push(whole);
        }
        "varying" | "in" => {
            for (name, span) in names() {
                if !(dialect == Dialect::GlslSandbox && name == "surfacePosition") {
                    return Err(RewriteError {
                        span,
                        message: format!(
                            "nothing supplies the input `{name}`: {} gives fragment shaders {}",
                            site_name(dialect),
                            if dialect == Dialect::GlslSandbox {
                                "only `varying vec2 surfacePosition`"
                            } else {
                                "no inputs but fragCoord"
                            }
                        ),
                    });
                }
            }
            edits.push(whole);
        }
        "out" => {
            outputs.extend(names().into_iter().map(|(n, _)| n));
            edits.push(whole);
        }
        // Everything else is a declaration or nothing to do: a `struct`'s body ends at
        // its brace, so its `;` ends an empty statement, and a precision statement was
        // blanked where it started. `const` ones stay unless the division rule took
        // their `const` away.
        _ => declarations(text, toks, edits, moves),
    }
    Ok(())
}

/// The names declared by the tokens after a declaration's type, with their spans.
fn declared_names(text: &str, rest: &[&Token]) -> Vec<(String, Range<usize>)> {
    let mut names = Vec::new();
    let mut expect_name = true;
    let mut nesting = 0i32;
    for t in rest {
        let w = t.text(text);
        match w {
            "(" | "[" => nesting += 1,
            ")" | "]" => nesting -= 1,
            "," if nesting == 0 => expect_name = true,
            _ if expect_name && t.kind == Kind::Ident && nesting == 0 => {
                names.push((w.to_string(), t.start..t.end));
                expect_name = false;
            }
            _ => {}
        }
    }
    names
}

/// A file-scope declaration `TYPE a = x, b, c = y;`: each initialiser moves into the
/// entry point (its `= x` blanked here). A `const` one stays, unless the division rule
/// took its `const` away (then `edits` blanks the `const` token).
fn declarations(text: &str, toks: &[Token], edits: &mut Vec<Edit>, moves: &mut Vec<Move>) {
    let is_const = toks.first().is_some_and(|t| t.is_ident(text, "const"));
    let const_blanked = is_const && edits.iter().any(|e| e.start == toks[0].start && e.text.is_none());
    if is_const && !const_blanked {
        return;
    }
    // A function prototype has a parenthesis before any `=`.
    let first_eq = toks.iter().position(|t| t.is_punct(text, '='));
    let first_paren = toks.iter().position(|t| t.is_punct(text, '('));
    let Some(first_eq) = first_eq else { return };
    if first_paren.is_some_and(|p| p < first_eq) {
        return;
    }
    // Split into declarators at top-level commas.
    let mut segments: Vec<Range<usize>> = Vec::new();
    let mut nesting = 0i32;
    let mut start = 0;
    for (k, t) in toks.iter().enumerate() {
        match t.text(text) {
            "(" | "[" | "{" => nesting += 1,
            ")" | "]" | "}" => nesting -= 1,
            "," | ";" if nesting == 0 => {
                segments.push(start..k);
                start = k + 1;
            }
            _ => {}
        }
    }
    for segment in segments {
        let seg = &toks[segment.clone()];
        let Some(eq) = seg.iter().position(|t| t.is_punct(text, '=')) else { continue };
        // The name: the last identifier before `=` outside an array specifier.
        let mut nesting = 0i32;
        let mut name = None;
        for t in &seg[..eq] {
            match t.text(text) {
                "[" => nesting += 1,
                "]" => nesting -= 1,
                _ if nesting == 0 && t.kind == Kind::Ident => name = Some(t.text(text).to_string()),
                _ => {}
            }
        }
        let (Some(name), Some(last)) = (name, seg.last()) else { continue };
        if eq + 1 >= seg.len() {
            continue;
        }
        let expr = seg[eq + 1].start..last.end;
        edits.push(Edit { start: seg[eq].start, end: last.end, text: None });
        moves.push(Move { name, expr });
    }
}

fn site_name(dialect: Dialect) -> &'static str {
    match dialect {
        Dialect::Shadertoy => "Shadertoy",
        _ => "GLSL Sandbox",
    }
}

fn site_inputs(dialect: Dialect) -> &'static str {
    match dialect {
        Dialect::Shadertoy => {
            "iTime, iTimeDelta, iFrame, iFrameRate, iResolution, iMouse, iDate, iSampleRate, iChannelResolution, iChannelTime, iChannel0..3"
        }
        _ => "time, mouse, resolution, surfaceSize and sampler2D back buffers",
    }
}

fn blank(t: Token) -> Edit {
    Edit { start: t.start, end: t.end, text: None }
}

/// Whether a number literal is a floating-point zero (`0.`, `0.0`, `.0`, `0.0f`, `0e0`);
/// an integer `0` divides integers, where no infinity is meant.
fn is_zero(literal: &str) -> bool {
    let float = literal.contains(['.', 'e', 'E']) || literal.ends_with(['f', 'F']);
    let digits = literal.trim_end_matches(['f', 'F']);
    float && !literal.starts_with("0x") && digits.parse::<f64>().is_ok_and(|v| v == 0.0)
}

/// The edits not inside an earlier blanking edit (sorted input, sorted output).
fn outermost(edits: &[Edit]) -> Vec<Edit> {
    let mut out: Vec<Edit> = Vec::new();
    for e in edits {
        if let Some(last) = out.last()
            && e.start < last.end
        {
            // Inside (or overlapping) the previous edit: the blanking one wins.
            if last.text.is_none() {
                continue;
            }
            if e.text.is_none() && e.start <= last.start {
                out.pop();
            } else {
                continue;
            }
        }
        out.push(e.clone());
    }
    out
}

/// `text[range]` with `edits` (sorted, inside `range`) applied, and for each byte of the
/// result the byte of `text` it came from.
fn apply(text: &str, range: Range<usize>, edits: &[Edit]) -> (String, Vec<usize>) {
    let mut out = String::with_capacity(range.len());
    let mut map = Vec::with_capacity(range.len());
    let mut at = range.start;
    for e in edits {
        out.push_str(&text[at..e.start]);
        map.extend(at..e.start);
        match &e.text {
            None => {
                for (k, c) in text[e.start..e.end].char_indices() {
                    if c == '\n' || c == '\r' {
                        out.push(c);
                    } else {
                        out.extend(std::iter::repeat_n(' ', c.len_utf8()));
                    }
                    map.extend(std::iter::repeat_n(e.start + k, c.len_utf8()));
                }
            }
            Some(replacement) => {
                out.push_str(replacement);
                map.extend(std::iter::repeat_n(e.start, replacement.len()));
            }
        }
        at = e.end;
    }
    out.push_str(&text[at..range.end]);
    map.extend(at..range.end);
    (out, map)
}

/// `out` split into lines, each with its origin line in `text` and its column map
/// (`None` where the line is the user's unchanged).
fn split_lines(text: &str, out: &str, map: &[usize]) -> Vec<Line> {
    let line_starts: Vec<usize> =
        std::iter::once(0).chain(text.match_indices('\n').map(|(k, _)| k + 1)).collect();
    let line_of = |byte: usize| line_starts.partition_point(|s| *s <= byte).saturating_sub(1);
    let mut lines = Vec::new();
    let mut start = 0;
    for piece in out.split('\n') {
        let end = start + piece.len();
        let origin_byte = map.get(start).or(map.last()).copied().unwrap_or(0);
        let origin = line_of(origin_byte);
        let origin_start = line_starts[origin];
        let origin_text = text[origin_start..].split('\n').next().unwrap_or("");
        let columns: Vec<usize> = map[start..end].iter().map(|b| b.saturating_sub(origin_start)).collect();
        let unchanged = piece == origin_text && columns.iter().enumerate().all(|(k, c)| k == *c);
        lines.push(Line {
            text: piece.to_string(),
            origin,
            columns: if unchanged { None } else { Some(columns) },
        });
        start = end + 1;
    }
    // A text ending in a newline has no line after it.
    if text.ends_with('\n') && lines.last().is_some_and(|l| l.text.is_empty()) && out.ends_with('\n') {
        lines.pop();
    }
    lines
}

#[cfg(test)]
mod tests;
