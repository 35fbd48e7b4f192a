//! `[[implicits]]` (docs/design.md §17.6; the file struct is in `file.rs`) validated
//! into [`Shape`]s: the box, the Lipschitz bound and the function, each error located at
//! its value, an error inside the WGSL file at its own line and column.

use std::sync::Arc;

use glam::DVec3;
use toml::Spanned;

use super::file::{ImplicitFile, MaterialTable, Validator};
use super::implicit::{ImplicitFunction, find_function, read_function_file};
use super::shapes::{Shape, ShapeKind};
use super::*;

/// The name of the function an entry that names none uses.
pub const DEFAULT_FUNCTION: &str = "f";

impl Validator<'_> {
    pub(super) fn implicit(
        &mut self,
        implicit: &Spanned<ImplicitFile>,
        table: &mut MaterialTable,
    ) -> Result<Shape, SceneError> {
        let i = implicit.get_ref();
        let min = self.point(&i.min, "implicit box min")?;
        let max = self.point(&i.max, "implicit box max")?;
        if !min.cmplt(max).all() {
            return Err(self.error(
                i.max.span(),
                SceneErrorKind::ShapeFields(format!(
                    "an implicit's box must have max above min on every axis: min {min}, max {max}"
                )),
            ));
        }
        let lipschitz = i.lipschitz.as_ref().map(|l| self.positive(l, "Lipschitz bound")).transpose()?;
        let function = self.function(&i.file, i.function.as_ref())?;
        let material = self.material(&i.color, &i.material, table)?;
        Ok(Shape {
            kind: ShapeKind::Implicit { function, half: 0.5 * (max - min), lipschitz },
            center: 0.5 * (min + max),
            axes: [DVec3::X, DVec3::Y, DVec3::Z],
            material,
        })
    }

    /// The index of the entry's function in the scene's list: its file read once however
    /// many entries name it.
    fn function(
        &mut self,
        file: &Spanned<String>,
        name: Option<&Spanned<String>>,
    ) -> Result<u32, SceneError> {
        let path = self.directory.join(file.get_ref());
        let known = self.function_files.iter().find(|f| f.path == path).cloned();
        let file_read = match known {
            Some(read) => read,
            None => {
                let read = read_function_file(&path)
                    .map_err(|e| self.error(file.span(), SceneErrorKind::Function(e)))?;
                let read = Arc::new(read);
                self.function_files.push(read.clone());
                read
            }
        };
        let (name, span) = match name {
            Some(n) => (n.get_ref().clone(), n.span()),
            None => (DEFAULT_FUNCTION.to_string(), file.span()),
        };
        find_function(&file_read, &name).map_err(|m| self.error(span, SceneErrorKind::FunctionName(m)))?;
        let function = ImplicitFunction { file: file_read, name };
        let index = match self.functions.iter().position(|f| *f == function) {
            Some(index) => index,
            None => {
                self.functions.push(function);
                self.functions.len() - 1
            }
        };
        Ok(index as u32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scene in a temporary directory with `functions.wgsl` holding `wgsl`, and one
    /// `[[implicits]]` entry with the extra keys `keys`.
    fn load(wgsl: &str, keys: &str) -> Result<Scene, SceneError> {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("functions.wgsl"), wgsl).unwrap();
        let scene = format!(
            "[camera]\nfrom = [0.0, 0.0, 5.0]\nto = [0.0, 0.0, 0.0]\n\
             [[implicits]]\nfile = \"functions.wgsl\"\nmin = [-1.0, -1.0, -1.0]\nmax = [1.0, 1.0, 1.0]\n{keys}"
        );
        let path = dir.path().join("scene.toml");
        std::fs::write(&path, &scene).unwrap();
        Scene::load(&path)
    }

    const BALL: &str = "\u{feff}// a ball\r\nfn f(p: vec3<f32>) -> f32 {\r\n    return length(p) - 0.5;\r\n}\r\n\
                        fn g(p: vec3<f32>) -> f32 { return p.x; }\n";

    #[test]
    fn an_implicit_loads_with_its_box_bound_and_function() {
        let scene = load(BALL, "lipschitz = 1.0\n").unwrap();
        let ShapeKind::Implicit { function, half, lipschitz } = scene.shapes[0].kind else { panic!() };
        assert_eq!((function, half, lipschitz), (0, DVec3::ONE, Some(1.0)));
        assert_eq!(scene.functions[0].name, "f");
        assert!(scene.functions[0].file.path.ends_with("functions.wgsl"));
        let named = load(BALL, "function = \"g\"\n").unwrap();
        assert_eq!(named.functions[0].name, "g");
    }

    #[test]
    fn every_mistake_is_located() {
        // A syntax error is at its own line and column of the WGSL file (after a BOM and CRLF).
        let broken = "fn f(p: vec3<f32>) -> f32 {\r\n    return lenght(p) - 0.5;\r\n}\r\n";
        let message = load(broken, "").unwrap_err().to_string();
        assert!(message.contains("functions.wgsl:2:12"), "{message}");
        let missing = load(BALL, "function = \"blob\"\n").unwrap_err().to_string();
        assert!(missing.contains("no function `blob`") && missing.contains("f, g"), "{missing}");
        let signature = load("fn f(p: vec2<f32>) -> f32 { return p.x; }", "").unwrap_err().to_string();
        assert!(signature.contains("must be `fn f(p: vec3<f32>) -> f32`"), "{signature}");
        let resource =
            load("@group(0) @binding(0) var<uniform> u: f32;\nfn f(p: vec3<f32>) -> f32 { return u; }", "");
        assert!(resource.unwrap_err().to_string().contains("`u` is a resource"));
        let entry = load("@fragment fn main() {}\nfn f(p: vec3<f32>) -> f32 { return 1.0; }", "");
        assert!(entry.unwrap_err().to_string().contains("entry point"));
        let bound = load(BALL, "lipschitz = -2.0\n").unwrap_err().to_string();
        assert!(bound.contains("Lipschitz"), "{bound}");
    }

    #[test]
    fn a_box_inside_out_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("f.wgsl"), BALL).unwrap();
        let path = dir.path().join("s.toml");
        std::fs::write(
            &path,
            "[camera]\nfrom = [0.0, 0.0, 5.0]\nto = [0.0, 0.0, 0.0]\n\
             [[implicits]]\nfile = \"f.wgsl\"\nmin = [0.0, 0.0, 0.0]\nmax = [1.0, 0.0, 1.0]\n",
        )
        .unwrap();
        let message = Scene::load(&path).unwrap_err().to_string();
        assert!(message.contains("max above min"), "{message}");
        let gone = dir.path().join("t.toml");
        std::fs::write(&gone, "[camera]\nfrom = [0.0, 0.0, 5.0]\nto = [0.0, 0.0, 0.0]\n[[implicits]]\nfile = \"none.wgsl\"\nmin = [0.0, 0.0, 0.0]\nmax = [1.0, 1.0, 1.0]\n").unwrap();
        assert!(Scene::load(&gone).unwrap_err().to_string().contains("cannot read implicit function file"));
    }
}
