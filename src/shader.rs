//! Shader sources as the GPU sees them, and as the user wrote them.
//!
//! A fragment shader is the program's prelude (`shaders/prelude.wgsl`: the contract),
//! then the user's file with every `#include "path.wgsl"` expanded in place, then a
//! short epilogue that calls the user's `main_image`. [`ComposedShader`] keeps a line map
//! from that composition back to each file, so that a naga error anywhere is reported at
//! the file, line and column the user's editor shows. Validation happens here, with naga,
//! before wgpu ever sees the source; the renderer swaps a pipeline in only when this
//! succeeds.
//!
//! Includes resolve relative to the including file. Each file is included at most once
//! (later includes of it are skipped, like `#pragma once`), a cycle is an error at the
//! include that closes it, and so is a missing file.

use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};

use crate::dialect::Dialect;
use crate::location::Location;

/// The contract every fragment shader is written against.
pub const PRELUDE_WGSL: &str = include_str!("../shaders/prelude.wgsl");

/// The built-in ray tracer, `shaders/raytrace.wgsl`.
pub const RAYTRACE_WGSL: &str = include_str!("../shaders/raytrace.wgsl");

/// The built-in ray tracer's intersection routines, `#include`d by [`RAYTRACE_WGSL`].
pub const INTERSECT_WGSL: &str = include_str!("../shaders/intersect.wgsl");

/// The built-in ray tracer's planes, quadrics and tori, `#include`d by [`RAYTRACE_WGSL`].
pub const SHAPES_WGSL: &str = include_str!("../shaders/shapes.wgsl");

/// The built-in ray tracer's root finders for the scene's own implicit functions,
/// `#include`d by [`RAYTRACE_WGSL`].
pub const IMPLICITS_WGSL: &str = include_str!("../shaders/implicits.wgsl");

/// The stand-in for the scene's own implicit functions, `#include`d by
/// [`RAYTRACE_WGSL`]; the renderer puts the scene's in its place
/// (src/shader/scene_functions.rs).
pub const SCENE_FUNCTIONS_WGSL: &str = include_str!("../shaders/scene_functions.wgsl");

/// The ray inspector's log, `#include`d by [`RAYTRACE_WGSL`] (src/inspect/).
pub const INSPECT_WGSL: &str = include_str!("../shaders/inspect.wgsl");

/// The files the built-in ray tracer includes, by name, embedded.
pub const BUILTIN_INCLUDES: [(&str, &str); 5] = [
    ("intersect.wgsl", INTERSECT_WGSL),
    ("shapes.wgsl", SHAPES_WGSL),
    ("implicits.wgsl", IMPLICITS_WGSL),
    (scene_functions::STAND_IN, SCENE_FUNCTIONS_WGSL),
    ("inspect.wgsl", INSPECT_WGSL),
];

/// The built-in shader's files, embedded: its includes are [`BUILTIN_INCLUDES`], any
/// other name the main file given (the built-in tracer, or a variant of it in tests).
pub struct BuiltinFiles<'a>(pub &'a str);

impl SourceFiles for BuiltinFiles<'_> {
    fn read(&self, path: &Path) -> std::io::Result<String> {
        for (name, text) in BUILTIN_INCLUDES {
            if path.file_name().is_some_and(|n| n == name) {
                return Ok(text.to_string());
            }
        }
        Ok(self.0.to_string())
    }
}

/// The largest shader file read, the main file and each include alike (4 MiB): far more
/// than any shader, small enough that a wrong path cannot exhaust memory.
pub const MAX_SHADER_FILE_BYTES: u64 = 4 << 20;

/// Where the built-in shaders are in the source tree: the viewer loads and watches them
/// from here when they exist, so that editing `shaders/raytrace.wgsl` reloads.
pub const SHADER_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/shaders");

/// Appended after the user's shader: the fragment entry point calls `main_image`.
const EPILOGUE_WGSL: &str = "
@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return main_image(position.xy);
}
";

/// Where a line of the composed source came from.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Origin {
    /// A line of the prelude or the epilogue (1-based).
    Program { name: &'static str, line: usize },
    /// A line of `files[file]` (1-based); `columns`, when the line was rewritten (GLSL),
    /// maps each byte of the composed line to the byte of the user's line it came from.
    File { file: usize, line: usize, columns: Option<Vec<usize>> },
}

/// A shader ready for naga and wgpu, with the map back to its files.
#[derive(Clone, Debug)]
pub struct ComposedShader {
    /// Prelude + expanded user source + epilogue.
    pub source: String,
    /// Every file read, the main one first: what a watcher must watch.
    pub files: Vec<PathBuf>,
    /// The name errors use for each file (as the user gave the main one, includes
    /// relative to it).
    names: Vec<String>,
    /// One entry per line of `source`.
    lines: Vec<Origin>,
    /// The user's part alone (no prelude), for questions such as "does it use time".
    user_source: String,
    /// The user's lines as written (GLSL's are rewritten in `source`), per file.
    originals: Vec<Vec<String>>,
    /// The language the user wrote it in.
    pub dialect: Dialect,
}

/// Why a shader cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ShaderError {
    /// The main shader file could not be read. The message includes the cause, so
    /// `error` is not also exposed as [`std::error::Error::source`] (a chain would print
    /// it twice).
    #[error("{}: cannot read shader: {error}", path.display())]
    Read {
        /// The path.
        path: PathBuf,
        /// What the OS said, or why the file is not read (see [`crate::files`]).
        error: std::io::Error,
    },
    /// An include, parse or validation error at a place in one of the files.
    #[error("{}", location.render(message))]
    Invalid {
        /// Where, in the user's file.
        location: Box<Location>,
        /// What is wrong.
        message: String,
    },
    /// An error naga reports without a position (some constant-evaluation errors of
    /// GLSL): the file, and no invented place in it.
    #[error("{file}: {message} (naga gives no position for this error)")]
    Unplaced {
        /// The main file's name.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// A dependency panicked on this shader (src/guard.rs): no place in the file, and a
    /// bug to report upstream.
    #[error("{file}: {error}")]
    Internal {
        /// The main file's name.
        file: String,
        /// What panicked, while doing what.
        error: crate::guard::InternalError,
    },
}

impl ShaderError {
    /// Where the error is, when it is inside a file.
    pub fn location(&self) -> Option<&Location> {
        match self {
            ShaderError::Read { .. } | ShaderError::Unplaced { .. } | ShaderError::Internal { .. } => None,
            ShaderError::Invalid { location, .. } => Some(location),
        }
    }

    /// Whether the error is a missing main file (which may reappear: an editor saving).
    pub fn is_missing_file(&self) -> bool {
        matches!(self, ShaderError::Read { error, .. } if error.kind() == std::io::ErrorKind::NotFound)
    }
}

/// One text of a Shadertoy pass ([`ComposedShader::compose_pass`]): its name in
/// messages, its file when it has one (what a watcher watches), and the text.
#[derive(Clone, Copy, Debug)]
pub struct PassText<'a> {
    pub name: &'a str,
    pub path: Option<&'a Path>,
    pub text: &'a str,
}

/// Reads files for [`ComposedShader::compose`]: the disk, or a fixed set in tests.
pub trait SourceFiles {
    /// The text of `path`.
    fn read(&self, path: &Path) -> std::io::Result<String>;
}

/// Reads from the file system.
pub struct Disk;

impl SourceFiles for Disk {
    /// Regular files of at most [`MAX_SHADER_FILE_BYTES`] only (see [`crate::files`]).
    fn read(&self, path: &Path) -> std::io::Result<String> {
        crate::files::read_text(path, MAX_SHADER_FILE_BYTES)
    }
}

/// An `#include` line: `#include "path"`, optionally followed by a `//` comment.
fn parse_include(line: &str) -> Option<Result<(usize, &str), usize>> {
    let trimmed = line.trim_start();
    let rest = trimmed.strip_prefix("#include")?;
    let indent = line.len() - trimmed.len();
    let after = rest.trim_start();
    let quote_at = indent + "#include".len() + (rest.len() - after.len());
    let Some(inner) = after.strip_prefix('"') else {
        return Some(Err(quote_at));
    };
    let Some(end) = inner.find('"') else {
        return Some(Err(quote_at));
    };
    let tail = inner[end + 1..].trim();
    if !(tail.is_empty() || tail.starts_with("//")) {
        return Some(Err(quote_at + end + 2));
    }
    Some(Ok((quote_at + 1, &inner[..end])))
}

pub use crate::builtin_shaders::BUILTIN_SHADERS_ENV;

/// The prelude shaders are composed with: [`PRELUDE_WGSL`], or the `prelude.wgsl` of
/// [`BUILTIN_SHADERS_ENV`]'s directory when it has one.
fn prelude() -> std::borrow::Cow<'static, str> {
    crate::builtin_shaders::text("prelude.wgsl", PRELUDE_WGSL)
}

impl ComposedShader {
    /// The built-in ray tracer, from the copy compiled into the binary (or from
    /// [`BUILTIN_SHADERS_ENV`]'s directory when that is set).
    pub fn builtin() -> ComposedShader {
        if let Some(dir) = std::env::var_os(BUILTIN_SHADERS_ENV) {
            let main = Path::new(&dir).join("raytrace.wgsl");
            return ComposedShader::compose(&main, &Disk)
                .unwrap_or_else(|e| panic!("{BUILTIN_SHADERS_ENV}={}: {e}", main.display()));
        }
        ComposedShader::compose(Path::new("raytrace.wgsl"), &BuiltinFiles(RAYTRACE_WGSL))
            .expect("the built-in shader composes (its one include is embedded)")
    }

    /// Reads `main` and its includes through `files` and composes them with the
    /// prelude and epilogue, in the dialect [`Dialect::detect`] tells.
    pub fn compose(main: &Path, files: &dyn SourceFiles) -> Result<ComposedShader, ShaderError> {
        ComposedShader::compose_as(main, files, None)
    }

    /// [`ComposedShader::compose`] in `dialect` when given (`--dialect`), else the
    /// detected one.
    pub fn compose_as(
        main: &Path,
        files: &dyn SourceFiles,
        dialect: Option<Dialect>,
    ) -> Result<ComposedShader, ShaderError> {
        let text = files.read(main).map_err(|error| ShaderError::Read { path: main.to_path_buf(), error })?;
        let name = main.display().to_string();
        let first_line = text.lines().next().unwrap_or("").to_string();
        let at_start = |message: String| ShaderError::Invalid {
            location: Box::new(Location {
                file: name.clone(),
                line: 1,
                column: 1,
                source_line: first_line.clone(),
                width: 1,
            }),
            message,
        };
        let dialect = match dialect {
            Some(d) => d,
            None => Dialect::detect(main, &text).map_err(at_start)?,
        };
        let mut composed = ComposedShader::empty(dialect);
        if dialect.is_glsl() {
            composed.compose_glsl(main, &name, &text)?;
            return Ok(composed);
        }
        for (k, line) in prelude().lines().enumerate() {
            composed.push_line(line, Origin::Program { name: "prelude.wgsl", line: k + 1 });
        }
        let mut stack = Vec::new();
        composed.expand(main, &name, text, files, &mut stack)?;
        for (k, line) in EPILOGUE_WGSL.lines().enumerate() {
            composed.push_line(line, Origin::Program { name: "epilogue", line: k + 1 });
        }
        if !composed.user_source.contains("fn main_image") {
            return Err(at_start(
                "the shader must define `fn main_image(pixel: vec2<f32>) -> vec4<f32>` (see shaders/prelude.wgsl)"
                    .to_string(),
            ));
        }
        Ok(composed)
    }

    /// A Shadertoy pass of a shader with several tabs (src/passes/): `common`'s text,
    /// when the shader has a Common tab, before the pass's own, each line located in its
    /// own text. A text without a path (a JSON export's) is not watched. `channels` is
    /// the pass's channel header (src/multipass/channels.rs); `None` gives it a shader of
    /// one file's back buffer.
    pub fn compose_pass(
        pass: PassText<'_>,
        common: Option<PassText<'_>>,
        channels: Option<&str>,
    ) -> Result<ComposedShader, ShaderError> {
        let mut composed = ComposedShader::empty(Dialect::Shadertoy);
        composed.compose_glsl_parts(pass, common, channels)?;
        Ok(composed)
    }

    /// A shader of nothing yet, in `dialect`.
    fn empty(dialect: Dialect) -> ComposedShader {
        ComposedShader {
            source: String::new(),
            files: Vec::new(),
            names: Vec::new(),
            lines: Vec::new(),
            user_source: String::new(),
            originals: Vec::new(),
            dialect,
        }
    }

    /// A GLSL shader: the site's header, the user's lines rewritten one for one, the
    /// entry point (src/glsl/mod.rs). GLSL has no includes.
    fn compose_glsl(&mut self, main: &Path, name: &str, text: &str) -> Result<(), ShaderError> {
        self.compose_glsl_parts(PassText { name, path: Some(main), text }, None, None)
    }

    /// [`ComposedShader::compose_glsl`] with a pass's Common code: the pass is file 0,
    /// Common file 1.
    fn compose_glsl_parts(
        &mut self,
        pass: PassText<'_>,
        common: Option<PassText<'_>>,
        channels: Option<&str>,
    ) -> Result<(), ShaderError> {
        for part in std::iter::once(&pass).chain(common.as_ref()) {
            self.files.extend(part.path.map(Path::to_path_buf));
            self.names.push(part.name.to_string());
            self.originals.push(part.text.lines().map(str::to_string).collect());
        }
        let pieces =
            crate::glsl::compose_pass(common.as_ref().map(|c| c.text), pass.text, self.dialect, channels)
                .map_err(|(part, e)| {
                    let at = if part == crate::glsl::Part::Common {
                        common.as_ref().unwrap_or(&pass)
                    } else {
                        &pass
                    };
                    ShaderError::Invalid {
                        location: Box::new(Location::from_span(at.name, at.text, e.span)),
                        message: e.message,
                    }
                })?;
        for piece in pieces {
            let (file, line) = match piece {
                crate::glsl::Piece::Program { name, line, text } => {
                    self.push_line(&text, Origin::Program { name, line });
                    continue;
                }
                crate::glsl::Piece::User(line) => (0, line),
                crate::glsl::Piece::Common(line) => (1, line),
            };
            self.push_line(&line.text, Origin::File { file, line: line.origin + 1, columns: line.columns });
        }
        self.user_source = match &common {
            Some(common) => format!("{}\n{}", common.text, pass.text),
            None => pass.text.to_string(),
        };
        Ok(())
    }

    fn push_line(&mut self, line: &str, origin: Origin) {
        self.source.push_str(line);
        self.source.push('\n');
        if matches!(origin, Origin::File { .. }) {
            self.user_source.push_str(line);
            self.user_source.push('\n');
        }
        self.lines.push(origin);
    }

    fn expand(
        &mut self,
        path: &Path,
        name: &str,
        text: String,
        files: &dyn SourceFiles,
        stack: &mut Vec<PathBuf>,
    ) -> Result<(), ShaderError> {
        let key = normalize(path);
        let index = self.files.len();
        self.files.push(path.to_path_buf());
        self.names.push(name.to_string());
        self.originals.push(text.lines().map(str::to_string).collect());
        stack.push(key);
        for (k, line) in text.lines().enumerate() {
            let include_error = |column: usize, width: usize, message: String| ShaderError::Invalid {
                location: Box::new(Location {
                    file: name.to_string(),
                    line: k + 1,
                    column: line[..column.min(line.len())].chars().count() + 1,
                    source_line: line.to_string(),
                    width: width.max(1),
                }),
                message,
            };
            match parse_include(line) {
                None => self.push_line(line, Origin::File { file: index, line: k + 1, columns: None }),
                Some(Err(column)) => {
                    return Err(include_error(
                        column,
                        1,
                        "malformed include: write `#include \"file.wgsl\"`".to_string(),
                    ));
                }
                Some(Ok((column, relative))) => {
                    let target = path.parent().unwrap_or(Path::new("")).join(relative);
                    let target_key = normalize(&target);
                    let width = relative.chars().count();
                    if stack.contains(&target_key) {
                        return Err(include_error(
                            column,
                            width,
                            format!("`{relative}` is already being included: an include cycle"),
                        ));
                    }
                    if self.files.iter().any(|f| normalize(f) == target_key) {
                        // Included before: at most once, like `#pragma once`.
                        self.push_line("", Origin::File { file: index, line: k + 1, columns: None });
                        continue;
                    }
                    let included = files.read(&target).map_err(|e| {
                        include_error(column, width, format!("cannot include `{}`: {e}", target.display()))
                    })?;
                    let child_name = Path::new(name)
                        .parent()
                        .unwrap_or(Path::new(""))
                        .join(relative)
                        .display()
                        .to_string();
                    self.expand(&target, &child_name, included, files, stack)?;
                }
            }
        }
        stack.pop();
        Ok(())
    }

    /// A hash of the composed source: equal hashes mean there is nothing to rebuild.
    pub fn content_hash(&self) -> u64 {
        let mut hasher = std::collections::hash_map::DefaultHasher::new();
        self.source.hash(&mut hasher);
        hasher.finish()
    }

    /// The user's part of the source (all files, includes expanded, no prelude).
    pub fn user_source(&self) -> &str {
        &self.user_source
    }

    /// Whether the shader reads the clock or the mouse (`frame.time`, `frame.mouse`), so
    /// that the viewer must keep drawing while the clock runs. A textual check of the
    /// user's part. (`frame.frame_index` and `previous_frame` alone do not count: the
    /// built-in ray tracer reads them for jitter and accumulation.)
    ///
    /// A GLSL shader is animated when it reads its site's clock, mouse, frame count or
    /// date, or its back buffer (feedback needs every frame); declaring the site's
    /// uniforms is not reading them.
    pub fn is_animated(&self) -> bool {
        let inputs: &[&str] = match self.dialect {
            Dialect::Wgsl => {
                return ["frame.time", "frame.mouse"].iter().any(|k| self.user_source.contains(k));
            }
            Dialect::GlslSandbox => &["time", "mouse", "texture2D", "texture", "texelFetch"],
            Dialect::Shadertoy => &["iTime", "iTimeDelta", "iFrame", "iMouse", "iDate", "iChannel0"],
        };
        // A declaration is not a read: GLSL Sandbox's template declares `time` and
        // `mouse` in shaders that never look at them, which then need no redraws.
        let code: String = crate::glsl_scan::code_only(&self.user_source)
            .lines()
            .map(|line| {
                if line.trim_start().starts_with("uniform ") {
                    line.split_once(';').map_or("", |(_, rest)| rest)
                } else {
                    line
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        inputs.iter().any(|name| crate::glsl_scan::has_identifier(&code, name))
    }

    /// Maps a byte span of the composed source to the user's file, line and column.
    pub fn locate(&self, span: std::ops::Range<usize>) -> Location {
        let start = span.start.min(self.source.len());
        let composed = Location::from_span("composed", &self.source, start..span.end.max(start));
        match self.lines.get(composed.line - 1) {
            Some(Origin::File { file, line, columns }) => {
                let original = self.originals[*file].get(line - 1).cloned().unwrap_or_default();
                let Some(columns) = columns else {
                    return Location { file: self.names[*file].clone(), line: *line, ..composed };
                };
                // Byte offsets within the composed line, mapped to the user's line.
                let line_start = self.source[..start].rfind('\n').map_or(0, |i| i + 1);
                let end = (span.end.max(start) - line_start).min(columns.len());
                let from = columns.get(start - line_start).or(columns.last()).copied().unwrap_or(0);
                let to = columns.get(end.saturating_sub(1)).copied().unwrap_or(from).max(from) + 1;
                let at = Location::from_span(
                    &self.names[*file],
                    &original,
                    from.min(original.len())..to.min(original.len()),
                );
                Location { line: *line, ..at }
            }
            Some(Origin::Program { name, line }) => {
                Location { file: name.to_string(), line: *line, ..composed }
            }
            None => Location { file: self.names[0].clone(), line: 1, ..composed },
        }
    }

    /// Parses and validates the composed source with naga; errors are located in the
    /// user's files.
    /// A panic inside naga is an error too ([`ShaderError::Internal`]), not a crash.
    pub fn validate(&self) -> Result<(naga::Module, naga::valid::ModuleInfo), ShaderError> {
        let mut module = if self.dialect.is_glsl() {
            let parsed = self.guarded("parsing the GLSL", || crate::glsl::parse(&self.source))?;
            parsed.map_err(|(span, message)| self.glsl_error_at(span, message))?
        } else {
            self.guarded("parsing the WGSL", || self.parse_wgsl())??
        };
        crate::out_arguments::copy_out_arguments(&mut module);
        self.guarded("validating the shader", || self.validate_module(module))?
    }

    /// `f`, with a panic inside it (naga's) as [`ShaderError::Internal`] while `stage`.
    pub(crate) fn guarded<T>(&self, stage: &'static str, f: impl FnOnce() -> T) -> Result<T, ShaderError> {
        crate::guard::guarded("naga", stage, f).map_err(|error| self.internal(error))
    }

    /// `error` as this shader's [`ShaderError::Internal`].
    pub(crate) fn internal(&self, error: crate::guard::InternalError) -> ShaderError {
        ShaderError::Internal { file: self.names.first().cloned().unwrap_or_default(), error }
    }

    fn parse_wgsl(&self) -> Result<naga::Module, ShaderError> {
        naga::front::wgsl::parse_str(&self.source).map_err(|error| {
            let mut message = error.message().to_string();
            let mut labels = error.labels();
            let span = labels.next().and_then(|(span, label)| {
                if !label.is_empty() && !message.contains(label) {
                    message = format!("{message} ({label})");
                }
                span.to_range()
            });
            self.error_at(span, message)
        })
    }

    fn validate_module(
        &self,
        module: naga::Module,
    ) -> Result<(naga::Module, naga::valid::ModuleInfo), ShaderError> {
        let info = naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::default(),
        )
        .validate(&module)
        .map_err(|error| {
            let mut message = error.as_inner().to_string();
            let mut source = std::error::Error::source(error.as_inner());
            while let Some(cause) = source {
                message = format!("{message}: {cause}");
                source = cause.source();
            }
            let span = error.spans().next().and_then(|(span, _)| span.to_range());
            if self.dialect.is_glsl() {
                self.glsl_error_at(span, message)
            } else {
                self.error_at(span, message)
            }
        })?;
        Ok((module, info))
    }

    /// A GLSL error: located in the user's file when naga gives a span, else unplaced.
    /// The rewrite's names are the user's again in the message.
    fn glsl_error_at(&self, span: Option<std::ops::Range<usize>>, message: String) -> ShaderError {
        let mut message = message.replace("rs_user_main", "main").replace("rs_FragColor", "gl_FragColor");
        // naga's GLSL errors are text (a semantic error's message): the one gap the
        // rewrite cannot close is recognised by its words, to say what to write instead.
        if let Some(hint) = crate::glsl::naga_gaps::composing_hint(&message) {
            message = format!("{message}: {hint}");
        }
        match span {
            Some(span) => ShaderError::Invalid { location: Box::new(self.locate(span)), message },
            None => ShaderError::Unplaced { file: self.names[0].clone(), message },
        }
    }

    /// An error at `span` of the composed source (the start of the user's file when
    /// there is none), located in the user's files.
    pub(crate) fn error_at(&self, span: Option<std::ops::Range<usize>>, message: String) -> ShaderError {
        let location = match span {
            Some(span) => self.locate(span),
            // No span: point at the start of the user's file.
            None => {
                let first = self.lines.iter().position(|o| matches!(o, Origin::File { .. })).unwrap_or(0);
                let offset: usize = self.source.lines().take(first).map(|l| l.len() + 1).sum();
                self.locate(offset..offset)
            }
        };
        ShaderError::Invalid { location: Box::new(location), message }
    }
}

/// A path made comparable: absolute and canonical where the file exists.
fn normalize(path: &Path) -> PathBuf {
    std::fs::canonicalize(path).unwrap_or_else(|_| {
        let mut out = PathBuf::new();
        for part in path.components() {
            match part {
                std::path::Component::ParentDir => {
                    out.pop();
                }
                std::path::Component::CurDir => {}
                other => out.push(other),
            }
        }
        out
    })
}

pub mod scene_functions;

#[cfg(test)]
mod tests;
