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

/// The built-in shader's files, embedded: `intersect.wgsl` is [`INTERSECT_WGSL`], any
/// other name the main file given (the built-in tracer, or a variant of it in tests).
pub struct BuiltinFiles<'a>(pub &'a str);

impl SourceFiles for BuiltinFiles<'_> {
    fn read(&self, path: &Path) -> std::io::Result<String> {
        if path.file_name().is_some_and(|n| n == "intersect.wgsl") {
            return Ok(INTERSECT_WGSL.to_string());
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
}

impl ShaderError {
    /// Where the error is, when it is inside a file.
    pub fn location(&self) -> Option<&Location> {
        match self {
            ShaderError::Read { .. } | ShaderError::Unplaced { .. } => None,
            ShaderError::Invalid { location, .. } => Some(location),
        }
    }

    /// Whether the error is a missing main file (which may reappear: an editor saving).
    pub fn is_missing_file(&self) -> bool {
        matches!(self, ShaderError::Read { error, .. } if error.kind() == std::io::ErrorKind::NotFound)
    }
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

/// A directory with a `raytrace.wgsl` (and the `intersect.wgsl` it includes) to use as
/// the built-in shader instead of the embedded copy, and optionally a `prelude.wgsl` to
/// compose every shader with instead of [`PRELUDE_WGSL`]. For the WGSL mutation run
/// (`.ci/mutate-wgsl`), which changes the shaders and reruns the tests without a
/// rebuild; nothing else sets it.
pub const BUILTIN_SHADERS_ENV: &str = "RAYSANDBOX_BUILTIN_SHADERS";

/// The prelude shaders are composed with: [`PRELUDE_WGSL`], or the `prelude.wgsl` of
/// [`BUILTIN_SHADERS_ENV`]'s directory when it has one.
fn prelude() -> std::borrow::Cow<'static, str> {
    std::env::var_os(BUILTIN_SHADERS_ENV)
        .and_then(|dir| std::fs::read_to_string(Path::new(&dir).join("prelude.wgsl")).ok())
        .map_or(std::borrow::Cow::Borrowed(PRELUDE_WGSL), std::borrow::Cow::Owned)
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
        let mut composed = ComposedShader {
            source: String::new(),
            files: Vec::new(),
            names: Vec::new(),
            lines: Vec::new(),
            user_source: String::new(),
            originals: Vec::new(),
            dialect,
        };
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

    /// A GLSL shader: the site's header, the user's lines rewritten one for one, the
    /// entry point (src/glsl/mod.rs). GLSL has no includes.
    fn compose_glsl(&mut self, main: &Path, name: &str, text: &str) -> Result<(), ShaderError> {
        self.files.push(main.to_path_buf());
        self.names.push(name.to_string());
        self.originals.push(text.lines().map(str::to_string).collect());
        let pieces = crate::glsl::compose(text, self.dialect).map_err(|e| ShaderError::Invalid {
            location: Box::new(Location {
                file: name.to_string(),
                ..Location::from_span(name, text, e.span)
            }),
            message: e.message,
        })?;
        for piece in pieces {
            match piece {
                crate::glsl::Piece::Program { name, line, text } => {
                    self.push_line(&text, Origin::Program { name, line });
                }
                crate::glsl::Piece::User(line) => {
                    self.push_line(
                        &line.text,
                        Origin::File { file: 0, line: line.origin + 1, columns: line.columns },
                    );
                }
            }
        }
        self.user_source = text.to_string();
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
        let code: String = crate::glsl::scan::code_only(&self.user_source)
            .lines()
            .filter(|line| !line.trim_start().starts_with("uniform "))
            .collect::<Vec<_>>()
            .join("\n");
        inputs.iter().any(|name| crate::glsl::scan::has_identifier(&code, name))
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
    pub fn validate(&self) -> Result<(naga::Module, naga::valid::ModuleInfo), ShaderError> {
        let module = if self.dialect.is_glsl() {
            crate::glsl::parse(&self.source).map_err(|(span, message)| self.glsl_error_at(span, message))?
        } else {
            self.parse_wgsl()?
        };
        self.validate_module(module)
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
        let message = message.replace("rs_user_main", "main").replace("rs_FragColor", "gl_FragColor");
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

#[cfg(test)]
mod tests {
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

    const MAIN: &str =
        "fn main_image(pixel: vec2<f32>) -> vec4<f32> {\n    return vec4<f32>(tint(), 1.0);\n}\n";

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
        let gone =
            ComposedShader::compose(Path::new("/nonexistent/raysandbox/main.wgsl"), &Disk).unwrap_err();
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
        let fs = files(&[(
            "/s/main.wgsl",
            &format!("fn tint() -> vec3<f32> {{ return vec3<f32>(1.0); }}\n{MAIN}"),
        )]);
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
        assert_eq!(
            (e.location().unwrap().file.as_str(), e.location().unwrap().line),
            ("/s/art.frag", 3),
            "{e}"
        );
    }

    #[test]
    fn the_content_hash_tells_shaders_apart() {
        let one = files(&[(
            "/s/main.wgsl",
            &format!("fn tint() -> vec3<f32> {{ return vec3<f32>(1.0); }}\n{MAIN}"),
        )]);
        let two = files(&[(
            "/s/main.wgsl",
            &format!("fn tint() -> vec3<f32> {{ return vec3<f32>(0.5); }}\n{MAIN}"),
        )]);
        let hash =
            |fs: &Memory| ComposedShader::compose(Path::new("/s/main.wgsl"), fs).unwrap().content_hash();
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
        assert!(!animated("/s/a.frag", &sandbox("1.0")), "declared, not read: the uniforms are blanked");
        let shadertoy =
            |body: &str| format!("void mainImage(out vec4 c, in vec2 p) {{\n    c = vec4({body});\n}}\n");
        assert!(animated("/s/a.glsl", &shadertoy("float(iFrame)")));
        assert!(!animated("/s/a.glsl", &shadertoy("p.x")));
    }
}
