//! The scene model and its TOML file format.
//!
//! [`Scene`] is what the renderers consume: a camera, a background, materials, spheres,
//! triangles (meshes are flattened into triangles on load) and lights, all in f64 so the
//! reference renderer sees exactly what the file says; the GPU gets an f32 copy.
//!
//! The file format is parsed with `serde` into private `*File` structs that keep the
//! byte span of every value ([`toml::Spanned`]), then validated into the model. Every
//! error, from TOML syntax to an out-of-range mesh index, becomes a [`SceneError`] that
//! names the file, line and column and shows the offending line, like a compiler would.
//! No input makes this module panic.

use std::path::{Path, PathBuf};

use glam::DVec3;

use crate::accuracy::Accuracy;
use crate::camera::{Camera, CameraError, Film, Lens};
pub use crate::location::Location;

/// The built-in scene: `examples/scenes/whitted.toml`, the lecture's Whitted image,
/// embedded so the binary needs no files next to it.
pub const DEFAULT_SCENE_SOURCE: &str = include_str!("../../examples/scenes/whitted.toml");

/// The name the built-in scene has in messages.
pub const DEFAULT_SCENE_NAME: &str = "<built-in whitted.toml>";

/// `examples/scenes/default.toml`, the diffuse scene (three spheres on a floor, no
/// mirrors or glass) that the accuracy benchmarks and several tests measure on.
pub const DIFFUSE_SCENE_SOURCE: &str = include_str!("../../examples/scenes/default.toml");

/// The largest scene file read (16 MiB): room for meshes of a few hundred thousand
/// triangles, small enough that a wrong path cannot exhaust memory.
pub const MAX_SCENE_FILE_BYTES: u64 = 16 << 20;

/// Colour of an object that gives neither `color` nor `material`.
pub const DEFAULT_COLOR: DVec3 = DVec3::new(0.8, 0.8, 0.8);

/// Everything the renderers need to draw an image, apart from its resolution.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The camera and its film.
    pub camera: Camera,
    /// A path for the camera (`[[camera.keys]]`, times increasing): `record` and
    /// `render --time` put the camera on it ([`crate::camera::keys::camera_at`]). Empty:
    /// the camera stays put.
    pub camera_keys: Vec<crate::camera::keys::CameraKey>,
    /// The accuracy knobs (`[render]` table): intersection forms and ray offsets.
    pub accuracy: Accuracy,
    /// Linear RGB of rays that hit nothing.
    pub background: DVec3,
    /// Linear RGB light that reaches every surface unshadowed, multiplied by its colour.
    pub ambient: DVec3,
    /// Materials, referenced by index from spheres and triangles.
    pub materials: Vec<Material>,
    /// Analytic spheres.
    pub spheres: Vec<Sphere>,
    /// Triangles, including those of every mesh in the file.
    pub triangles: Vec<Triangle>,
    /// Planes, quadrics and tori (`[[planes]]`, `[[quadrics]]`, `[[tori]]`), in that order.
    pub shapes: Vec<Shape>,
    /// Light sources.
    pub lights: Vec<Light>,
    /// The OBJ models the file's meshes were read from, which the viewer watches with
    /// the file.
    pub models: Vec<PathBuf>,
    /// The functions of the `[[implicits]]` shapes, by [`ShapeKind::Implicit`]'s
    /// `function`; their files are watched with the scene file too.
    pub functions: Vec<implicit::ImplicitFunction>,
    /// The knobs of `accuracy` that follow `auto` (src/auto.rs): decided for the scene
    /// and the view rather than given. None for a scene built in code.
    pub auto: crate::accuracy::AutoKnobs,
}

/// A surface material (docs/design.md §7): what a hit shades with locally and which
/// secondary rays it spawns.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// The `[materials.NAME]` it was defined as; `None` for an object's own `color`.
    pub name: Option<String>,
    /// What the surface does with light.
    pub kind: MaterialKind,
    /// Linear RGB: the albedo of a diffuse surface, the tint of a mirror or of glass.
    pub color: DVec3,
    /// A procedural 3D checker that alternates `color` with its own colour.
    pub checker: Option<Checker>,
    /// Weight of the Blinn-Phong highlight of each light (0: none).
    pub specular: f64,
    /// Exponent of the Blinn-Phong highlight.
    pub shininess: f64,
    /// Linear RGB light the surface emits towards every ray that hits it.
    pub emission: DVec3,
    /// Index of refraction inside glass (outside is 1); unused by other kinds.
    pub ior: f64,
}

/// The kind of a [`Material`]. The discriminants are the prelude's `MATERIAL_*`
/// constants (checked by tests/suite/shader_layout.rs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum MaterialKind {
    /// Lambert, with shadow rays to each light (and the optional highlight).
    #[default]
    Diffuse = 0,
    /// A perfect mirror: the reflected ray's colour times the tint.
    Mirror = 1,
    /// A dielectric: reflection and refraction weighted by Fresnel, total internal
    /// reflection, the tint at every interface.
    Glass = 2,
}

impl MaterialKind {
    /// Every kind, for the panel.
    pub const ALL: [MaterialKind; 3] = [MaterialKind::Diffuse, MaterialKind::Mirror, MaterialKind::Glass];

    /// The name the scene file uses (`type = "..."`).
    pub fn name(self) -> &'static str {
        match self {
            MaterialKind::Diffuse => "diffuse",
            MaterialKind::Mirror => "mirror",
            MaterialKind::Glass => "glass",
        }
    }
}

/// A procedural checker in world units: cube `floor(p / size)` with an even sum of
/// coordinates has the material's colour, an odd one this colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Checker {
    /// Linear RGB of the odd squares.
    pub color: DVec3,
    /// Edge of one square, world units, positive.
    pub size: f64,
}

/// The index of refraction of glass that gives none (crown glass).
pub const DEFAULT_IOR: f64 = 1.5;

/// The highlight exponent of a material that gives `specular` but no `shininess`.
pub const DEFAULT_SHININESS: f64 = 32.0;

impl Material {
    /// A plain diffuse material of albedo `color`, the shorthand `color = [...]`.
    pub fn diffuse(color: DVec3) -> Material {
        Material {
            name: None,
            kind: MaterialKind::Diffuse,
            color,
            checker: None,
            specular: 0.0,
            shininess: DEFAULT_SHININESS,
            emission: DVec3::ZERO,
            ior: DEFAULT_IOR,
        }
    }

    /// A perfect mirror of tint `color`.
    pub fn mirror(color: DVec3) -> Material {
        Material { kind: MaterialKind::Mirror, ..Material::diffuse(color) }
    }

    /// Clear glass of index `ior`, tint `color`.
    pub fn glass(ior: f64, color: DVec3) -> Material {
        Material { kind: MaterialKind::Glass, ior, ..Material::diffuse(color) }
    }
}

/// A sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub center: DVec3,
    /// Radius, positive.
    pub radius: f64,
    /// Index into [`Scene::materials`].
    pub material: u32,
}

/// A triangle with optional per-vertex shading normals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    /// Corners `a`, `b`, `c`; the geometric normal is `(b - a) × (c - a)`.
    pub vertices: [DVec3; 3],
    /// Unit shading normals at `a`, `b`, `c`, interpolated barycentrically; `None` shades
    /// with the geometric normal.
    pub normals: Option<[DVec3; 3]>,
    /// Index into [`Scene::materials`].
    pub material: u32,
}

/// A light source.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Where the light is.
    pub kind: LightKind,
    /// Linear RGB colour.
    pub color: DVec3,
    /// Scale of `color`. A point light's contribution falls off as `intensity / d²`.
    pub intensity: f64,
}

/// The geometry of a light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// A point light at a position.
    Point {
        /// Where the light is.
        position: DVec3,
    },
    /// A light infinitely far away, like the sun.
    Directional {
        /// Unit direction the light travels in (e.g. `[0, -1, 0]` shines straight down).
        direction: DVec3,
    },
}

/// What is wrong with a scene file.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SceneErrorKind {
    /// TOML syntax error, unknown key, missing field or wrong type: the parser's words.
    #[error("{0}")]
    Parse(String),
    /// A sphere radius that is zero or negative.
    #[error("sphere radius must be positive, got {0}")]
    NonPositiveRadius(f64),
    /// A NaN or infinite number.
    #[error("{what} must be finite, got {value}")]
    NonFinite {
        /// What the number is.
        what: &'static str,
        /// The number.
        value: f64,
    },
    /// A finite number too large for the GPU's f32.
    #[error("{what} {value} is beyond the f32 range the GPU computes in (|x| < 3.4e38)")]
    OutOfRange {
        /// What the number is.
        what: &'static str,
        /// The number.
        value: f64,
    },
    /// A negative colour component.
    #[error("{what} components must be zero or positive, got {value}")]
    NegativeColor {
        /// Which colour.
        what: &'static str,
        /// The component.
        value: f64,
    },
    /// A value that must be zero or positive is negative.
    #[error("{what} must be zero or positive, got {value}")]
    Negative {
        /// What the number is.
        what: &'static str,
        /// The number.
        value: f64,
    },
    /// A value that must be positive is not.
    #[error("{what} must be positive, got {value}")]
    NotPositive {
        /// What the number is.
        what: &'static str,
        /// The number.
        value: f64,
    },
    /// A mesh index that names no vertex.
    #[error("mesh index {index} is out of range: the mesh has {vertex_count} vertices (indices 0..={last})", last = *vertex_count as i64 - 1)]
    IndexOutOfRange {
        /// The index given.
        index: i64,
        /// How many vertices the mesh has.
        vertex_count: usize,
    },
    /// A mesh's `normals` list does not have one normal per vertex.
    #[error("mesh has {vertex_count} vertices but {normal_count} normals; give one normal per vertex")]
    NormalCountMismatch {
        /// Vertices in the mesh.
        vertex_count: usize,
        /// Normals given.
        normal_count: usize,
    },
    /// `material = "name"` names no `[materials.name]` table.
    #[error("unknown material `{name}`; defined materials: {defined}")]
    UnknownMaterial {
        /// The name used.
        name: String,
        /// The names defined, comma-separated.
        defined: String,
    },
    /// Both `color` and `material` given on one object.
    #[error("give either `color` or `material`, not both")]
    ColorAndMaterial,
    /// A material key that the material's type does not use (`ior` on a mirror).
    #[error("`{key}` applies to {applies_to} materials only; this one is {kind}")]
    KeyNotForKind {
        /// The key given.
        key: &'static str,
        /// The types that use it.
        applies_to: &'static str,
        /// The material's type.
        kind: &'static str,
    },
    /// A point light without `position`, a directional light without `direction`, or a
    /// light with the other kind's field.
    #[error("{0}")]
    LightFields(&'static str),
    /// The camera cannot form an image.
    #[error(transparent)]
    Camera(#[from] CameraError),
    /// A camera key's time is not after the key before it.
    #[error("camera key times must increase: {time} s is not after {previous} s")]
    KeyTime {
        /// This key's time.
        time: f64,
        /// The key before's.
        previous: f64,
    },
    /// The mesh's OBJ model cannot be read or parsed: the OBJ's own path and line.
    #[error(transparent)]
    Obj(#[from] obj::ObjError),
    /// A mesh with both `obj` and inline `vertices`/`indices`, or with neither.
    #[error("{0}")]
    MeshSource(&'static str),
    /// A plane, quadric or torus whose keys do not make a shape (a missing size, a key
    /// that does not apply, radii out of order).
    #[error("{0}")]
    ShapeFields(String),
    /// An implicit function's file cannot be read or used: its own file, line and column.
    #[error(transparent)]
    Function(#[from] implicit::FunctionError),
    /// The function an `[[implicits]]` entry names is not in its file, or has another
    /// signature.
    #[error("{0}")]
    FunctionName(String),
}

/// A scene file that cannot be used, and why.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read. The message includes the cause, so `error` is not
    /// also exposed as [`std::error::Error::source`] (a chain would print it twice).
    #[error("{}: cannot read scene file: {error}", path.display())]
    Read {
        /// The path given.
        path: PathBuf,
        /// What the OS said, or why the file is not read (see [`crate::files`]).
        error: std::io::Error,
    },
    /// The file was read but is not a valid scene.
    #[error("{}", location.render(kind))]
    Invalid {
        /// Where the problem is.
        location: Box<Location>,
        /// What the problem is.
        kind: SceneErrorKind,
    },
}

impl SceneError {
    /// Whether the file is not there (which, during an editor's save, it may be for a
    /// moment).
    pub fn is_missing_file(&self) -> bool {
        matches!(self, SceneError::Read { error, .. } if error.kind() == std::io::ErrorKind::NotFound)
    }

    /// Where the problem is, for errors inside the file.
    pub fn location(&self) -> Option<&Location> {
        match self {
            SceneError::Read { .. } => None,
            SceneError::Invalid { location, .. } => Some(location),
        }
    }

    /// What the problem is, for errors inside the file.
    pub fn kind(&self) -> Option<&SceneErrorKind> {
        match self {
            SceneError::Read { .. } => None,
            SceneError::Invalid { kind, .. } => Some(kind),
        }
    }
}

impl Scene {
    /// The diffuse example scene, `examples/scenes/default.toml`.
    pub fn diffuse() -> Scene {
        Scene::from_toml(DIFFUSE_SCENE_SOURCE, "<built-in default.toml>")
            .expect("the diffuse scene is valid (tested by `builtin_scene_parses`)")
    }

    /// The built-in default scene.
    pub fn builtin() -> Scene {
        Scene::from_toml(DEFAULT_SCENE_SOURCE, DEFAULT_SCENE_NAME)
            .expect("the built-in scene is valid (tested by `builtin_scene_parses`)")
    }

    /// Reads and validates a scene file: a regular file of at most
    /// [`MAX_SCENE_FILE_BYTES`].
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let source = crate::files::read_text(path, MAX_SCENE_FILE_BYTES)
            .map_err(|error| SceneError::Read { path: path.to_path_buf(), error })?;
        Scene::from_toml(&source, &path.display().to_string())
    }

    /// Parses and validates a scene from TOML text; `file` names it in error messages.
    pub fn from_toml(source: &str, file: &str) -> Result<Scene, SceneError> {
        let parsed: file::SceneFile = toml::from_str(source).map_err(|error| {
            let span = error.span().unwrap_or(0..0);
            SceneError::Invalid {
                location: Box::new(Location::from_span(file, source, span)),
                kind: SceneErrorKind::Parse(error.message().trim_end().to_string()),
            }
        })?;
        // Models are found next to the scene file; a name in <angle brackets> (the
        // built-in scenes) is no path, and its models are found in the working directory.
        let directory = match Path::new(file).parent() {
            Some(dir) if !file.starts_with('<') => dir,
            _ => Path::new(""),
        };
        let mut checker = file::Validator {
            file,
            source,
            directory,
            models: Vec::new(),
            function_files: Vec::new(),
            functions: Vec::new(),
        };
        let mut scene = checker.scene(parsed)?;
        // The knobs the file leaves open, as written: src/loader.rs decides them.
        scene.auto = crate::accuracy::AutoKnobs::of_file(source);
        Ok(scene)
    }

    /// The files the scene file read besides itself, which the viewer watches with it:
    /// its OBJ models and its implicit functions' WGSL files, each once.
    pub fn read_files(&self) -> Vec<PathBuf> {
        let mut files = self.models.clone();
        for function in &self.functions {
            if !files.contains(&function.file.path) {
                files.push(function.file.path.clone());
            }
        }
        files
    }

    /// `true` when the scene has no objects at all (it renders as its background).
    pub fn is_empty(&self) -> bool {
        self.spheres.is_empty() && self.triangles.is_empty() && self.shapes.is_empty()
    }
}

mod file;
mod write;
pub use write::{write_keys, write_view};
pub mod implicit;
mod implicit_file;
mod mesh;
pub mod obj;
mod shape_file;
pub mod shapes;

pub use shapes::{NamedQuadric, PlaneBound, Shape, ShapeKind};

/// The unit icosahedron subdivided `levels` times (20 * 4^levels triangles), projected
/// onto the unit sphere: a closed mesh for crack tests. Neighbouring faces share their
/// vertices bit for bit.
pub fn icosphere(levels: u32, material: u32) -> Vec<Triangle> {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let v = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .map(|p| DVec3::from_array(p).normalize());
    let faces = [
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let mut triangles: Vec<[DVec3; 3]> = faces.iter().map(|f| [v[f[0]], v[f[1]], v[f[2]]]).collect();
    for _ in 0..levels {
        triangles = triangles
            .iter()
            .flat_map(|&[a, b, c]| {
                // Both faces of an edge compute its midpoint from the same two endpoints;
                // IEEE addition is commutative, so they get the same vertex bit for bit
                // (halving the sum first would change nothing: `normalize` scales it).
                let mid = |p: DVec3, q: DVec3| (p + q).normalize();
                let (ab, bc, ca) = (mid(a, b), mid(b, c), mid(c, a));
                [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
            })
            .collect();
    }
    triangles.into_iter().map(|vertices| Triangle { vertices, normals: None, material }).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scene file's models are found next to it; a name in angle brackets is no path,
    /// even with a slash in it, and its models are found in the working directory.
    #[test]
    fn models_are_found_beside_the_file_but_a_bracketed_name_is_no_directory() {
        let source = "[camera]\nfrom = [0, 0, 5]\nto = [0, 0, 0]\n[[meshes]]\nobj = \"missing-model.obj\"\n";
        let message = |file: &str| Scene::from_toml(source, file).unwrap_err().to_string();
        let beside = message("some/dir/scene.toml");
        assert!(beside.contains("some/dir/missing-model.obj"), "{beside}");
        let bracketed = message("<built-in some/dir/scene.toml>");
        assert!(bracketed.contains("missing-model.obj") && !bracketed.contains("dir/missing"), "{bracketed}");
    }

    /// Only a file that is not there is missing: the viewer waits for it a moment (an
    /// editor's save by rename), and reports any other error at once.
    #[test]
    fn only_a_file_that_is_not_there_is_missing() {
        let dir = tempfile::tempdir().unwrap();
        let gone = Scene::load(&dir.path().join("gone.toml")).unwrap_err();
        assert!(gone.is_missing_file(), "{gone}");
        let invalid = Scene::from_toml("[camera\n", "bad.toml").unwrap_err();
        assert!(!invalid.is_missing_file(), "{invalid}");
        let a_directory = Scene::load(dir.path()).unwrap_err();
        assert!(!a_directory.is_missing_file(), "{a_directory}");
    }

    /// `[[camera.keys]]`: each key's camera with `[camera]`'s values where it leaves one
    /// out; times that do not increase and a key whose camera is degenerate are errors
    /// at their own line.
    #[test]
    fn camera_keys_are_read_with_the_cameras_defaults_and_located_errors() {
        let camera = "[camera]\nfrom = [0, 0, 5]\nto = [0, 0, 0]\naperture = 0.1\n";
        let keys =
            "[[camera.keys]]\ntime = 0.0\n[[camera.keys]]\ntime = 2.0\nfrom = [5, 0, 0]\ndistance = 2.0\n";
        let scene = Scene::from_toml(&format!("{camera}{keys}"), "k.toml").unwrap();
        let [a, b] = [scene.camera_keys[0], scene.camera_keys[1]];
        assert_eq!((a.time, a.camera), (0.0, scene.camera));
        assert_eq!((b.time, b.camera.from, b.camera.to), (2.0, DVec3::new(5.0, 0.0, 0.0), DVec3::ZERO));
        assert_eq!((b.camera.film.distance, b.camera.lens.aperture), (2.0, 0.1));
        let error =
            |keys: &str| Scene::from_toml(&format!("{camera}{keys}"), "k.toml").unwrap_err().to_string();
        let backwards = error("[[camera.keys]]\ntime = 3.0\n[[camera.keys]]\ntime = 1.0\n");
        assert!(
            backwards.starts_with("k.toml:8:8: camera key times must increase: 1 s is not after 3 s"),
            "{backwards}"
        );
        let degenerate = error("[[camera.keys]]\ntime = 1.0\nfrom = [0, 0, 0]\n");
        assert!(degenerate.starts_with("k.toml:5:1:") && degenerate.contains("from"), "{degenerate}");
        let unknown = error("[[camera.keys]]\ntime = 1.0\nzoom = 2.0\n");
        assert!(unknown.contains("zoom"), "{unknown}");
    }

    #[test]
    fn a_scene_without_spheres_or_triangles_is_empty() {
        let camera = "[camera]\nfrom = [0, 0, 5]\nto = [0, 0, 0]\n";
        let scene = |body: &str| Scene::from_toml(&format!("{camera}{body}"), "t.toml").unwrap();
        let light = "[[lights]]\ntype = \"directional\"\ndirection = [0, -1, 0]\n";
        assert!(scene(light).is_empty(), "a light is no object");
        assert!(!scene("[[spheres]]\ncenter = [0, 0, 0]\nradius = 1.0\n").is_empty());
        assert!(!scene("[[triangles]]\nvertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\n").is_empty());
    }

    #[test]
    fn builtin_scene_parses() {
        let scene = Scene::builtin();
        assert_eq!(scene.spheres.len(), 2, "the glass and the mirror");
        assert!(!scene.triangles.is_empty());
        assert_eq!(scene.lights.len(), 1);
        let diffuse = Scene::diffuse();
        assert!(diffuse.spheres.len() >= 3);
        assert!(diffuse.materials.iter().all(|m| m.kind == MaterialKind::Diffuse));
    }

    #[test]
    fn write_view_changes_only_the_view() {
        let source = "# my scene\nbackground = [0, 0, 0] # black\n\n[camera]\nfrom = [0, 0, 10]   # eye\nto = [0, 0, 0]\n\n[[spheres]]\ncenter = [1, 2, 3] # keep me\nradius = 1\n";
        let mut scene = Scene::from_toml(source, "s.toml").unwrap();
        scene.camera.from = DVec3::new(1.5, -2.0, 7.25);
        scene.camera.film.width = 2.0;
        let written = write_view(source, "s.toml", &scene.camera).unwrap();
        assert!(written.starts_with("# my scene\nbackground = [0, 0, 0] # black\n"), "{written}");
        assert!(written.contains("from = [1.5, -2.0, 7.25]   # eye"), "{written}");
        assert!(written.contains("center = [1, 2, 3] # keep me"), "{written}");
        assert!(written.contains("[film]"), "{written}");
        let reread = Scene::from_toml(&written, "s.toml").unwrap();
        assert_eq!(reread.camera, scene.camera, "these values need no rounding");
        assert_eq!(reread.spheres, scene.spheres);
    }

    #[test]
    fn write_view_writes_the_lens_only_when_there_is_one() {
        let source = "[camera]\nfrom = [0, 0, 10]\nto = [0, 0, 0]\n";
        let mut scene = Scene::from_toml(source, "s.toml").unwrap();
        assert!(!scene.accuracy.lens, "a pinhole compiles no lens code");
        let pinhole = write_view(source, "s.toml", &scene.camera).unwrap();
        assert!(!pinhole.contains("aperture") && !pinhole.contains("focus"), "{pinhole}");
        scene.camera.lens = Lens { aperture: 0.25, focus: Some(6.5) };
        let written = write_view(source, "s.toml", &scene.camera).unwrap();
        let reread = Scene::from_toml(&written, "s.toml").unwrap();
        assert_eq!(reread.camera, scene.camera, "{written}");
        assert!(reread.accuracy.lens);
        // Back to a pinhole focused on `to`: the keys follow instead of going stale.
        scene.camera.lens = Lens::default();
        let back =
            Scene::from_toml(&write_view(&written, "s.toml", &scene.camera).unwrap(), "s.toml").unwrap();
        assert_eq!(back.camera.lens, Lens::default());
        assert_eq!(back.camera.focus_distance(), 10.0);
    }

    #[test]
    fn write_view_rounds_to_seven_significant_digits() {
        let mut camera = Scene::builtin().camera;
        camera.from = DVec3::new(2.4716561325101267, -0.000123456789, 5.551430566063615e6);
        let written = write_view(DEFAULT_SCENE_SOURCE, "d.toml", &camera).unwrap();
        assert!(written.contains("from = [2.471656, -0.0001234568, 5551431.0]"), "{written}");
    }

    #[test]
    fn write_view_refuses_broken_toml() {
        let camera = Scene::builtin().camera;
        let e = write_view("[camera\nfrom = [", "bad.toml", &camera).unwrap_err();
        assert_eq!(e.location().unwrap().line, 1, "{e}");
    }

    #[test]
    fn the_icosphere_is_closed_outward_facing_and_on_the_unit_sphere() {
        use std::collections::HashMap;
        let mut previous = f64::NAN;
        for levels in 0..3u32 {
            let triangles = icosphere(levels, 7);
            assert_eq!(triangles.len(), 20 * 4usize.pow(levels));
            let mut edges: HashMap<[[u64; 3]; 2], u32> = HashMap::new();
            let mut shortest = f64::INFINITY;
            for t in &triangles {
                assert_eq!((t.material, t.normals), (7, None));
                let [a, b, c] = t.vertices;
                for p in t.vertices {
                    assert!((p.length() - 1.0).abs() < 1e-15, "{p:?}");
                }
                let centroid = (a + b + c) / 3.0;
                assert!((b - a).cross(c - a).dot(centroid) > 0.0, "counter-clockwise seen from outside");
                for (p, q) in [(a, b), (b, c), (c, a)] {
                    shortest = shortest.min((p - q).length());
                    let key = |v: DVec3| v.to_array().map(f64::to_bits);
                    let (p, q) = (key(p), key(q));
                    *edges.entry(if p < q { [p, q] } else { [q, p] }).or_default() += 1;
                }
            }
            assert!(
                edges.values().all(|&n| n == 2),
                "level {levels}: every edge shared bit for bit by two faces"
            );
            // Each level splits every edge in two (the projection lengthens the halves a little).
            if levels == 0 {
                assert!((shortest - 1.0515).abs() < 1e-4, "the icosahedron's edge: {shortest}");
            } else {
                assert!(
                    shortest > 0.45 * previous && shortest < 0.6 * previous,
                    "{shortest} after {previous}"
                );
            }
            previous = shortest;
        }
    }

    #[test]
    fn material_kinds_are_named_as_files_write_them_and_constructors_keep_their_values() {
        for kind in MaterialKind::ALL {
            let source = format!(
                "[camera]\nfrom = [0, 0, 5]\nto = [0, 0, 0]\n[materials.m]\ntype = \"{}\"\n\
                 [[spheres]]\ncenter = [0, 0, 0]\nradius = 1.0\nmaterial = \"m\"\n",
                kind.name()
            );
            let scene = Scene::from_toml(&source, "kinds.toml").unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(scene.materials[scene.spheres[0].material as usize].kind, kind);
        }
        let tint = DVec3::new(0.9, 0.8, 0.7);
        let glass = Material::glass(1.33, tint);
        assert_eq!((glass.kind, glass.ior, glass.color), (MaterialKind::Glass, 1.33, tint));
        let mirror = Material::mirror(tint);
        assert_eq!((mirror.kind, mirror.color, mirror.ior), (MaterialKind::Mirror, tint, DEFAULT_IOR));
        // Zero is a non-negative value: a highlight of strength 0 and exponent 0 parse.
        let zero = "[camera]\nfrom = [0, 0, 5]\nto = [0, 0, 0]\n[materials.m]\nspecular = 0.0\nshininess = 0.0\n\
                    [[spheres]]\ncenter = [0, 0, 0]\nradius = 1.0\nmaterial = \"m\"\n";
        let m = Scene::from_toml(zero, "zero.toml").unwrap_or_else(|e| panic!("{e}")).materials.remove(0);
        assert_eq!((m.specular, m.shininess), (0.0, 0.0));
        let diffuse = Material::diffuse(tint);
        assert_eq!(
            (diffuse.kind, diffuse.specular, diffuse.shininess),
            (MaterialKind::Diffuse, 0.0, DEFAULT_SHININESS)
        );
    }
}
