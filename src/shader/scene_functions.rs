//! The scene's own implicit functions spliced into the built-in ray tracer
//! (docs/design.md §17.6): the lines of its stand-in `shaders/scene_functions.wgsl`
//! taken out, and at the end (WGSL declares in any order) each of the scene's function
//! files, once, as a file of the composition (so that an error in it is at its own line
//! and column: a name it shares with the tracer is a redefinition there, after the
//! tracer's), then a generated `implicit_value` that calls function number `function`.
//! A shader that does not include the stand-in (a user's) is left as it is.

use super::{ComposedShader, Origin};
use crate::scene::implicit::ImplicitFunction;

/// The name of the stand-in, as the ray tracer includes it.
pub const STAND_IN: &str = "scene_functions.wgsl";

/// The generated dispatch's name in messages.
const DISPATCH: &str = "the scene's implicit dispatch";

/// `implicit_value(function, p)` calling `functions[function]`, 1 (no surface) for any
/// other number.
pub fn dispatch(functions: &[ImplicitFunction]) -> String {
    let mut text =
        String::from("fn implicit_value(function: u32, p: vec3<f32>) -> f32 {\n    switch function {\n");
    for (i, f) in functions.iter().enumerate() {
        text.push_str(&format!("        case {i}u: {{ return {}(p); }}\n", f.name));
    }
    text.push_str("        default: { return 1.0; }\n    }\n}\n");
    text
}

impl ComposedShader {
    /// This shader with `functions` in place of the stand-in's lines; itself when it has
    /// no stand-in or there are no functions.
    pub fn with_scene_functions(&self, functions: &[ImplicitFunction]) -> ComposedShader {
        let Some(stand_in) = self.files.iter().position(|f| f.file_name().is_some_and(|n| n == STAND_IN))
        else {
            return self.clone();
        };
        if functions.is_empty() {
            return self.clone();
        }
        let is_stand_in = |o: &Origin| matches!(o, Origin::File { file, .. } if *file == stand_in);
        let (Some(first), Some(last)) =
            (self.lines.iter().position(is_stand_in), self.lines.iter().rposition(is_stand_in))
        else {
            return self.clone();
        };
        let mut out = ComposedShader { source: String::new(), lines: Vec::new(), ..self.clone() };
        let old: Vec<&str> = self.source.split_terminator('\n').collect();
        for (line, origin) in old.iter().zip(&self.lines).take(first) {
            out.push_spliced(line, origin.clone());
        }
        for (line, origin) in old.iter().zip(&self.lines).skip(last + 1) {
            out.push_spliced(line, origin.clone());
        }
        let mut spliced: Vec<&std::path::Path> = Vec::new();
        for function in functions {
            if spliced.contains(&function.file.path.as_path()) {
                continue;
            }
            spliced.push(&function.file.path);
            let index = out.files.len();
            out.files.push(function.file.path.clone());
            out.names.push(function.file.name.clone());
            out.originals.push(function.file.text.lines().map(str::to_string).collect());
            for (k, line) in function.file.text.lines().enumerate() {
                out.push_spliced(line, Origin::File { file: index, line: k + 1, columns: None });
            }
        }
        for (k, line) in dispatch(functions).lines().enumerate() {
            out.push_spliced(line, Origin::Program { name: DISPATCH, line: k + 1 });
        }
        out
    }

    /// A line of the composition, its origin kept (the user's part is not changed).
    fn push_spliced(&mut self, line: &str, origin: Origin) {
        self.source.push_str(line);
        self.source.push('\n');
        self.lines.push(origin);
    }
}
