//! Your own implicit surfaces (`[[implicits]]`, docs/design.md §17.6): a WGSL function
//! `fn name(p: vec3<f32>) -> f32`, zero on the surface, in a file the scene names.
//!
//! The file is read and checked with naga where the scene loads, so that an error in it
//! is located at its own file, line and column like any shader's, and the last good scene
//! keeps drawing. The GPU runs the file's text inside the built-in ray tracer
//! (src/shader/scene_functions.rs); the f64 reference interprets the module parsed here
//! (src/reference/wgsl_eval/).

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::location::Location;

/// A WGSL file of implicit functions, read and validated.
pub struct FunctionFile {
    /// Where it is: what the viewer watches.
    pub path: PathBuf,
    /// The name messages use (as the scene wrote it, joined to the scene's directory).
    pub name: String,
    /// The text, without a byte-order mark.
    pub text: String,
    /// The text parsed by naga.
    pub module: naga::Module,
}

impl fmt::Debug for FunctionFile {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("FunctionFile").field("path", &self.path).finish_non_exhaustive()
    }
}

impl PartialEq for FunctionFile {
    /// The same file with the same text (the module follows from the text).
    fn eq(&self, other: &FunctionFile) -> bool {
        self.path == other.path && self.text == other.text
    }
}

/// One `[[implicits]]` entry's function: its file and its name there.
#[derive(Clone, Debug, PartialEq)]
pub struct ImplicitFunction {
    /// The file, shared by every entry that names it.
    pub file: Arc<FunctionFile>,
    /// The function's name.
    pub name: String,
}

/// Why an implicit function's file cannot be used: where in it, when there is a place.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}", match location { Some(at) => at.render(message), None => format!("{file}: {message}") })]
pub struct FunctionError {
    /// The file's name.
    pub file: String,
    /// The place in it.
    pub location: Option<Box<Location>>,
    /// What is wrong.
    pub message: String,
}

/// The largest function file read (4 MiB, as a shader file: far more than any function,
/// small enough that a wrong path cannot exhaust memory).
pub const MAX_FUNCTION_FILE_BYTES: u64 = 4 << 20;

/// Reads and validates the function file at `path`.
pub fn read_function_file(path: &Path) -> Result<FunctionFile, FunctionError> {
    let name = path.display().to_string();
    let text = crate::files::read_text(path, MAX_FUNCTION_FILE_BYTES).map_err(|error| FunctionError {
        file: name.clone(),
        location: None,
        message: format!("cannot read implicit function file: {error}"),
    })?;
    function_file_from_text(path, &name, text)
}

/// [`read_function_file`] of a text already read (the tests, the editor).
pub fn function_file_from_text(path: &Path, name: &str, text: String) -> Result<FunctionFile, FunctionError> {
    let fail = |span: Option<std::ops::Range<usize>>, message: String| FunctionError {
        file: name.to_string(),
        location: span.map(|span| Box::new(Location::from_span(name, &text, span))),
        message,
    };
    let parsed = crate::guard::guarded("naga", "parsing an implicit function file", || {
        naga::front::wgsl::parse_str(&text)
    })
    .map_err(|error| fail(None, error.to_string()))?;
    let module = parsed.map_err(|error| {
        let mut message = error.message().to_string();
        let span = error.labels().next().and_then(|(span, label)| {
            if !label.is_empty() && !message.contains(label) {
                message = format!("{message} ({label})");
            }
            span.to_range()
        });
        fail(span, message)
    })?;
    let validated = crate::guard::guarded("naga", "validating an implicit function file", || {
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::default())
            .validate(&module)
    })
    .map_err(|error| fail(None, error.to_string()))?;
    if let Err(error) = validated {
        let span = error.spans().next().and_then(|(span, _)| span.to_range());
        return Err(fail(span, error.as_inner().to_string()));
    }
    only_functions_and_constants(&module).map_err(|(span, message)| fail(span, message))?;
    Ok(FunctionFile { path: path.to_path_buf(), name: name.to_string(), text, module })
}

/// The file is spliced into the ray tracer: it may not bring entry points or resources
/// of its own (they would clash with the tracer's bindings).
fn only_functions_and_constants(
    module: &naga::Module,
) -> Result<(), (Option<std::ops::Range<usize>>, String)> {
    if let Some(entry) = module.entry_points.first() {
        // naga keeps no span for an entry point: the message names it instead.
        return Err((
            None,
            format!(
                "`{}` is an entry point: an implicit function file holds functions and constants only",
                entry.name
            ),
        ));
    }
    for (handle, global) in module.global_variables.iter() {
        if global.binding.is_some() || global.space != naga::AddressSpace::Private {
            let span = module.global_variables.get_span(handle).to_range();
            let name = global.name.as_deref().unwrap_or("a global");
            return Err((
                span,
                format!(
                    "`{name}` is a resource: an implicit function file may declare `var<private>` \
                     globals only (it runs inside the ray tracer, whose bindings are its own)"
                ),
            ));
        }
    }
    Ok(())
}

/// The function `name` of `file`, if it is `fn name(p: vec3<f32>) -> f32`; else why not.
pub fn find_function<'m>(file: &'m FunctionFile, name: &str) -> Result<&'m naga::Function, String> {
    let module = &file.module;
    let Some((_, function)) = module.functions.iter().find(|(_, f)| f.name.as_deref() == Some(name)) else {
        let names: Vec<&str> = module.functions.iter().filter_map(|(_, f)| f.name.as_deref()).collect();
        return Err(format!(
            "{} has no function `{name}`; it defines: {}",
            file.name,
            if names.is_empty() { "none".to_string() } else { names.join(", ") }
        ));
    };
    let is = |ty: naga::Handle<naga::Type>, want: &naga::TypeInner| module.types[ty].inner == *want;
    let f32 = naga::TypeInner::Scalar(naga::Scalar::F32);
    let vec3 = naga::TypeInner::Vector { size: naga::VectorSize::Tri, scalar: naga::Scalar::F32 };
    let takes_a_point = function.arguments.len() == 1 && is(function.arguments[0].ty, &vec3);
    let returns_a_value = function.result.as_ref().is_some_and(|r| is(r.ty, &f32));
    if !(takes_a_point && returns_a_value) {
        return Err(format!(
            "`{name}` in {} must be `fn {name}(p: vec3<f32>) -> f32`: the surface is where it is 0",
            file.name
        ));
    }
    Ok(function)
}
