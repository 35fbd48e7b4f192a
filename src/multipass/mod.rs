//! Multipass shaders run: a [`Graph`] (src/passes/, from a manifest or Shadertoy's JSON)
//! read from disk and composed pass by pass, each GLSL pass with Common before its own
//! lines and its own channel header ([`channels`]); [`runner::PassGraph`] draws them on
//! the GPU every frame in Shadertoy's order. [`media`] loads the channels' image files;
//! [`mipmaps`] makes a buffer's mipmaps when a channel reads it with the `mipmap` filter.
//!
//! A pass may be WGSL (a `.wgsl` file): it is composed with shaders/prelude.wgsl, whose
//! `previous_frame` and `previous_sampler` are its channel 0; channels 1 to 3 it declares
//! itself at `@group(1) @binding(2k)` (texture) and `@binding(2k + 1)` (sampler)
//! (docs/glsl.md, "Multipass shaders").

pub mod channels;
pub mod media;
pub mod mipmaps;
pub mod runner;

use std::path::{Path, PathBuf};

use crate::frame::RenderError;
use crate::passes::manifest::ManifestError;
use crate::passes::shadertoy_json::JsonError;
use crate::passes::{Channel, Graph, PassKind, Source};
use crate::shader::{ComposedShader, Disk, PassText, ShaderError, SourceFiles};

/// Why a multipass shader cannot run.
#[derive(Debug, thiserror::Error)]
pub enum GraphError {
    #[error(transparent)]
    Manifest(#[from] ManifestError),
    #[error(transparent)]
    Json(#[from] JsonError),
    /// A pass, or the Common code it starts with, does not compose, validate or build.
    #[error("{}: {error}", kind.title())]
    Pass { kind: PassKind, error: RenderError },
}

impl GraphError {
    /// Where the error is, when it is in a file.
    pub fn location(&self) -> Option<&crate::location::Location> {
        match self {
            GraphError::Manifest(e) => e.location(),
            GraphError::Json(_) => None,
            GraphError::Pass { error: RenderError::Shader(error), .. } => error.location(),
            GraphError::Pass { .. } => None,
        }
    }
}

/// A multipass shader read from `path`: the graph, and what of it reads black or was
/// left out (one line each).
#[derive(Clone, Debug, PartialEq)]
pub struct Opened {
    pub graph: Graph,
    pub warnings: Vec<String>,
}

/// Whether `path` names a multipass shader rather than a shader of one file or a
/// scene: Shadertoy's JSON export (`.json`), or a TOML pass manifest (one with an
/// `[image]` table; a scene has none).
pub fn is_multipass(path: &Path) -> bool {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("json") => true,
        Some("toml") => crate::files::read_text(path, crate::passes::manifest::MAX_MANIFEST_BYTES)
            .is_ok_and(|source| crate::passes::manifest::is_manifest(&source)),
        _ => false,
    }
}

/// Reads the multipass shader at `path`: a JSON export or a manifest.
pub fn open(path: &Path) -> Result<Opened, GraphError> {
    let is_json = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let (graph, mut warnings) = if is_json {
        let export = crate::passes::shadertoy_json::load(path)?;
        (export.graph, export.warnings)
    } else {
        (crate::passes::manifest::load(path)?, Vec::new())
    };
    for (pass, channel, buffer) in graph.missing_buffers() {
        warnings.push(format!(
            "{} reads {} on iChannel{channel}, which the shader does not have: it reads black",
            pass.title(),
            buffer.title()
        ));
    }
    Ok(Opened { graph, warnings })
}

/// One pass composed: its shader and its channels.
#[derive(Clone, Debug)]
pub struct ComposedPass {
    pub kind: PassKind,
    pub shader: ComposedShader,
    pub channels: [Channel; 4],
}

/// A text of the graph: its name in messages, its file, its text.
#[derive(Clone, Debug)]
pub struct Text {
    pub name: String,
    pub path: Option<PathBuf>,
    pub text: String,
}

impl Text {
    /// Reads `source` (a file through `files`, or a JSON export's text).
    pub fn read(source: &Source, files: &dyn SourceFiles) -> std::io::Result<Text> {
        match source {
            Source::File(path) => Ok(Text {
                name: path.display().to_string(),
                path: Some(path.clone()),
                text: files.read(path)?,
            }),
            Source::Text { name, text } => Ok(Text { name: name.clone(), path: None, text: text.clone() }),
        }
    }

    fn pass_text(&self) -> PassText<'_> {
        PassText { name: &self.name, path: self.path.as_deref(), text: &self.text }
    }
}

/// The Common code of `graph`, read.
pub fn read_common(graph: &Graph, files: &dyn SourceFiles) -> Result<Option<Text>, ShaderError> {
    graph
        .common
        .as_ref()
        .map(|source| Text::read(source, files).map_err(|error| read_error(source, error)))
        .transpose()
}

fn read_error(source: &Source, error: std::io::Error) -> ShaderError {
    let path = match source {
        Source::File(path) => path.clone(),
        Source::Text { name, .. } => PathBuf::from(name),
    };
    ShaderError::Read { path, error }
}

/// Whether a pass's source is WGSL (a `.wgsl` file).
fn is_wgsl(source: &Source) -> bool {
    matches!(source, Source::File(path) if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("wgsl")))
}

/// Composes the pass `kind` of `graph` with `common` before it (GLSL only).
pub fn compose_pass(
    graph: &Graph,
    kind: PassKind,
    common: Option<&Text>,
    files: &dyn SourceFiles,
) -> Result<ComposedPass, GraphError> {
    let pass = graph.pass(kind).expect("the pass is in the graph");
    let fail = |error: ShaderError| GraphError::Pass { kind, error: error.into() };
    let shader = if is_wgsl(&pass.source) {
        let Source::File(path) = &pass.source else { unreachable!("a WGSL pass is a file") };
        ComposedShader::compose_as(path, files, Some(crate::dialect::Dialect::Wgsl)).map_err(fail)?
    } else {
        let text = Text::read(&pass.source, files).map_err(|e| fail(read_error(&pass.source, e)))?;
        let views = pass.channels.each_ref().map(|c| channels::View::of(&c.input));
        let header = channels::glsl_header(views);
        ComposedShader::compose_pass(text.pass_text(), common.map(Text::pass_text), Some(&header))
            .map_err(fail)?
    };
    Ok(ComposedPass { kind, shader, channels: pass.channels.clone() })
}

/// Every pass of `graph` composed from the disk, in the order they run.
pub fn compose(graph: &Graph) -> Result<Vec<ComposedPass>, GraphError> {
    compose_from(graph, &Disk)
}

/// [`compose`] reading the texts through `files` (the editor's unsaved text for one).
pub fn compose_from(graph: &Graph, files: &dyn SourceFiles) -> Result<Vec<ComposedPass>, GraphError> {
    let mut kinds: Vec<PassKind> = graph.passes.iter().map(|p| p.kind).collect();
    kinds.sort();
    let common = read_common(graph, files)
        .map_err(|error| GraphError::Pass { kind: kinds[0], error: error.into() })?;
    kinds.into_iter().map(|kind| compose_pass(graph, kind, common.as_ref(), files)).collect()
}

/// Composes and validates every pass with naga (no GPU): what `raysandbox check` says
/// of a multipass shader.
pub fn check(graph: &Graph) -> Result<Vec<ComposedPass>, GraphError> {
    let passes = compose(graph)?;
    for pass in &passes {
        pass.shader.validate().map_err(|error| GraphError::Pass { kind: pass.kind, error: error.into() })?;
    }
    Ok(passes)
}
