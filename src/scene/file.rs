//! The scene file as serde sees it (private `*File` structs that keep every value's
//! byte span) and the validation that turns it into the model of `mod.rs`, locating
//! every error at its value.

use std::collections::BTreeMap;
use std::ops::Range;

use glam::DVec3;
use serde::Deserialize;
use toml::Spanned;

use super::*;

// ---------------------------------------------------------------------------------------
// The file format, as serde sees it. Every number the validator may complain about is
// `Spanned`, so its error can point at it.

pub(super) type Vec3File = Spanned<[f64; 3]>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SceneFile {
    background: Option<Vec3File>,
    ambient: Option<Vec3File>,
    camera: Spanned<CameraFile>,
    film: Option<FilmFile>,
    render: Option<Accuracy>,
    #[serde(default)]
    materials: BTreeMap<String, MaterialFile>,
    #[serde(default)]
    spheres: Vec<Spanned<SphereFile>>,
    #[serde(default)]
    triangles: Vec<Spanned<TriangleFile>>,
    #[serde(default)]
    meshes: Vec<Spanned<MeshFile>>,
    #[serde(default)]
    lights: Vec<Spanned<LightFile>>,
    #[serde(default)]
    planes: Vec<Spanned<PlaneFile>>,
    #[serde(default)]
    quadrics: Vec<Spanned<QuadricFile>>,
    #[serde(default)]
    tori: Vec<Spanned<TorusFile>>,
    #[serde(default)]
    implicits: Vec<Spanned<ImplicitFile>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraFile {
    from: Vec3File,
    to: Vec3File,
    up: Option<Vec3File>,
    /// Lens radius; absent or 0 is the pinhole.
    aperture: Option<Spanned<f64>>,
    /// Distance to the plane in focus; absent focuses on `to`.
    focus: Option<Spanned<f64>>,
    /// `[[camera.keys]]`: the camera's path.
    #[serde(default)]
    keys: Vec<Spanned<KeyFile>>,
}

/// One `[[camera.keys]]`: what the camera is at `time`; a key that leaves a value out
/// keeps `[camera]`'s (and `[film]`'s distance).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct KeyFile {
    time: Spanned<f64>,
    from: Option<Vec3File>,
    to: Option<Vec3File>,
    up: Option<Vec3File>,
    /// The film's distance: a zoom.
    distance: Option<Spanned<f64>>,
    aperture: Option<Spanned<f64>>,
    focus: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FilmFile {
    width: Spanned<f64>,
    height: Spanned<f64>,
    distance: Spanned<f64>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum MaterialType {
    Diffuse,
    Mirror,
    Glass,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialFile {
    #[serde(rename = "type")]
    kind: Option<MaterialType>,
    /// Albedo or tint; absent: grey for diffuse, white for mirror and glass.
    color: Option<Vec3File>,
    checker: Option<CheckerFile>,
    specular: Option<Spanned<f64>>,
    shininess: Option<Spanned<f64>>,
    emission: Option<Vec3File>,
    ior: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CheckerFile {
    color: Vec3File,
    size: Spanned<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SphereFile {
    center: Vec3File,
    radius: Spanned<f64>,
    color: Option<Vec3File>,
    material: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TriangleFile {
    vertices: [Vec3File; 3],
    normals: Option<[Vec3File; 3]>,
    color: Option<Vec3File>,
    material: Option<Spanned<String>>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum LightType {
    Point,
    Directional,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightFile {
    #[serde(rename = "type")]
    kind: LightType,
    position: Option<Vec3File>,
    direction: Option<Vec3File>,
    color: Option<Vec3File>,
    intensity: Option<Spanned<f64>>,
}

// ---------------------------------------------------------------------------------------
// Validation: from the file structs to the model.

pub(super) struct Validator<'a> {
    pub(super) file: &'a str,
    pub(super) source: &'a str,
    /// What relative paths in the file (`obj = ...`) are relative to.
    pub(super) directory: &'a Path,
    /// The models read so far.
    pub(super) models: Vec<PathBuf>,
    /// The implicit functions' files read so far, each once.
    pub(super) function_files: Vec<std::sync::Arc<super::implicit::FunctionFile>>,
    /// The `[[implicits]]` entries' functions, in order.
    pub(super) functions: Vec<super::implicit::ImplicitFunction>,
}

/// Materials as they are resolved: named ones first, then one per plain `color`.
pub(super) struct MaterialTable {
    pub(super) materials: Vec<Material>,
    pub(super) names: BTreeMap<String, u32>,
    pub(super) default: Option<u32>,
}

impl Validator<'_> {
    pub(super) fn error(&self, span: Range<usize>, kind: SceneErrorKind) -> SceneError {
        SceneError::Invalid { location: Box::new(Location::from_span(self.file, self.source, span)), kind }
    }

    pub(super) fn scene(&mut self, file: SceneFile) -> Result<Scene, SceneError> {
        let camera = self.camera(&file.camera, file.film.as_ref())?;
        let camera_keys = self.camera_keys(&file.camera.get_ref().keys, &camera)?;
        let background = match &file.background {
            Some(c) => self.color(c, "background")?,
            None => DVec3::ZERO,
        };
        let ambient = match &file.ambient {
            Some(c) => self.color(c, "ambient")?,
            None => DVec3::ZERO,
        };

        let mut table = MaterialTable { materials: Vec::new(), names: BTreeMap::new(), default: None };
        for (name, material) in &file.materials {
            let material = Material { name: Some(name.clone()), ..self.named_material(material)? };
            table.names.insert(name.clone(), table.materials.len() as u32);
            table.materials.push(material);
        }

        let mut spheres = Vec::with_capacity(file.spheres.len());
        for sphere in &file.spheres {
            let s = sphere.get_ref();
            let center = self.point(&s.center, "sphere center")?;
            let radius = *s.radius.get_ref();
            if !radius.is_finite() {
                return Err(self.error(
                    s.radius.span(),
                    SceneErrorKind::NonFinite { what: "sphere radius", value: radius },
                ));
            }
            if radius <= 0.0 {
                return Err(self.error(s.radius.span(), SceneErrorKind::NonPositiveRadius(radius)));
            }
            self.f32_range(radius, s.radius.span(), "sphere radius")?;
            let material = self.material(&s.color, &s.material, &mut table)?;
            spheres.push(Sphere { center, radius, material });
        }

        let mut triangles = Vec::new();
        for triangle in &file.triangles {
            let t = triangle.get_ref();
            let mut vertices = [DVec3::ZERO; 3];
            for (slot, v) in vertices.iter_mut().zip(&t.vertices) {
                *slot = self.point(v, "triangle vertex")?;
            }
            let normals = match &t.normals {
                Some(ns) => {
                    let mut normals = [DVec3::ZERO; 3];
                    for (slot, n) in normals.iter_mut().zip(ns) {
                        *slot = self.normal(n)?;
                    }
                    Some(normals)
                }
                None => None,
            };
            let material = self.material(&t.color, &t.material, &mut table)?;
            triangles.push(Triangle { vertices, normals, material });
        }

        for mesh in &file.meshes {
            self.mesh(mesh, &mut table, &mut triangles)?;
        }

        let mut shapes = Vec::new();
        for plane in &file.planes {
            shapes.push(self.plane(plane, &mut table)?);
        }
        for quadric in &file.quadrics {
            shapes.push(self.quadric(quadric, &mut table)?);
        }
        for torus in &file.tori {
            shapes.push(self.torus(torus, &mut table)?);
        }
        for implicit in &file.implicits {
            shapes.push(self.implicit(implicit, &mut table)?);
        }

        let lights = file.lights.iter().map(|l| self.light(l)).collect::<Result<Vec<_>, _>>()?;
        // Each knob's value was checked where it stands (src/knob_kind.rs).
        let accuracy = file.render.unwrap_or_default();

        // The lens code is compiled in only for a camera that has an aperture.
        let accuracy = Accuracy { lens: !camera.lens.is_pinhole(), ..accuracy };
        Ok(Scene {
            camera_keys,
            camera,
            accuracy,
            background,
            ambient,
            materials: table.materials,
            spheres,
            triangles,
            shapes,
            lights,
            models: std::mem::take(&mut self.models),
            functions: std::mem::take(&mut self.functions),
            auto: crate::accuracy::AutoKnobs::NONE,
        })
    }

    fn camera(&self, camera: &Spanned<CameraFile>, film: Option<&FilmFile>) -> Result<Camera, SceneError> {
        let c = camera.get_ref();
        let film = match film {
            Some(f) => Film {
                width: self.positive(&f.width, "film width")?,
                height: self.positive(&f.height, "film height")?,
                distance: self.positive(&f.distance, "film distance")?,
            },
            None => Film::default(),
        };
        let up = match &c.up {
            Some(up) => self.point(up, "camera up")?,
            None => DVec3::Y,
        };
        let camera_model = Camera {
            from: self.point(&c.from, "camera from")?,
            to: self.point(&c.to, "camera to")?,
            up,
            film,
            lens: self.lens(c)?,
        };
        // A degenerate camera is a load-time error (see `camera.rs` for why), reported at
        // the field that makes it degenerate.
        match camera_model.basis() {
            Ok(_) => Ok(camera_model),
            Err(e) => {
                let span = match (&e, &c.up) {
                    (CameraError::ZeroUp | CameraError::UpParallelToView { .. }, Some(up)) => up.span(),
                    (CameraError::FromEqualsTo(_), _) => c.to.span(),
                    _ => camera.span(),
                };
                Err(self.error(span, SceneErrorKind::Camera(e)))
            }
        }
    }

    /// `[[camera.keys]]`: each key's camera (`[camera]`'s values where the key leaves
    /// one out), valid, at times that increase.
    fn camera_keys(
        &self,
        keys: &[Spanned<KeyFile>],
        camera: &Camera,
    ) -> Result<Vec<crate::camera::keys::CameraKey>, SceneError> {
        let mut out: Vec<crate::camera::keys::CameraKey> = Vec::with_capacity(keys.len());
        for key in keys {
            let k = key.get_ref();
            let time = self.finite(*k.time.get_ref(), k.time.span(), "camera key time")?;
            if let Some(previous) = out.last().map(|p| p.time)
                && time <= previous
            {
                return Err(self.error(k.time.span(), SceneErrorKind::KeyTime { time, previous }));
            }
            let point =
                |v: &Option<Vec3File>, what, default| v.as_ref().map_or(Ok(default), |v| self.point(v, what));
            let aperture = match &k.aperture {
                Some(a) => self.f32_range(
                    self.finite(*a.get_ref(), a.span(), "camera key aperture")?,
                    a.span(),
                    "camera key aperture",
                )?,
                None => camera.lens.aperture,
            };
            if aperture < 0.0 {
                let span = k.aperture.as_ref().map_or(key.span(), |a| a.span());
                return Err(self
                    .error(span, SceneErrorKind::Negative { what: "camera key aperture", value: aperture }));
            }
            let keyed = Camera {
                from: point(&k.from, "camera key from", camera.from)?,
                to: point(&k.to, "camera key to", camera.to)?,
                up: point(&k.up, "camera key up", camera.up)?,
                film: Film {
                    distance: k
                        .distance
                        .as_ref()
                        .map_or(Ok(camera.film.distance), |d| self.positive(d, "camera key distance"))?,
                    ..camera.film
                },
                lens: crate::camera::Lens {
                    aperture,
                    focus: k
                        .focus
                        .as_ref()
                        .map(|f| self.positive(f, "camera key focus"))
                        .transpose()?
                        .or(camera.lens.focus),
                },
            };
            if let Err(e) = keyed.basis() {
                return Err(self.error(key.span(), SceneErrorKind::Camera(e)));
            }
            out.push(crate::camera::keys::CameraKey { time, camera: keyed });
        }
        Ok(out)
    }

    /// The thin lens of `[camera]`: `aperture` zero or positive, `focus` positive, both
    /// finite and in f32 range.
    fn lens(&self, c: &CameraFile) -> Result<Lens, SceneError> {
        let aperture = match &c.aperture {
            Some(a) => {
                let value = self.finite(*a.get_ref(), a.span(), "camera aperture")?;
                if value < 0.0 {
                    return Err(
                        self.error(a.span(), SceneErrorKind::Negative { what: "camera aperture", value })
                    );
                }
                self.f32_range(value, a.span(), "camera aperture")?
            }
            None => 0.0,
        };
        let focus = c.focus.as_ref().map(|f| self.positive(f, "camera focus")).transpose()?;
        Ok(Lens { aperture, focus })
    }

    pub(super) fn finite(
        &self,
        value: f64,
        span: Range<usize>,
        what: &'static str,
    ) -> Result<f64, SceneError> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(self.error(span, SceneErrorKind::NonFinite { what, value }))
        }
    }

    pub(super) fn f32_range(
        &self,
        value: f64,
        span: Range<usize>,
        what: &'static str,
    ) -> Result<f64, SceneError> {
        // f32::MAX itself fits.
        if value.abs() <= f64::from(f32::MAX) {
            Ok(value)
        } else {
            Err(self.error(span, SceneErrorKind::OutOfRange { what, value }))
        }
    }

    /// A finite point or vector that fits the GPU's f32.
    pub(super) fn point(&self, v: &Vec3File, what: &'static str) -> Result<DVec3, SceneError> {
        for &x in v.get_ref() {
            self.finite(x, v.span(), what)?;
            self.f32_range(x, v.span(), what)?;
        }
        Ok(DVec3::from_array(*v.get_ref()))
    }

    /// A shading normal: normalised here; zero stays zero, which the shaders read as
    /// "use the geometric normal".
    pub(super) fn normal(&self, v: &Vec3File) -> Result<DVec3, SceneError> {
        Ok(self.point(v, "normal")?.normalize_or_zero())
    }

    pub(super) fn color(&self, v: &Vec3File, what: &'static str) -> Result<DVec3, SceneError> {
        let c = self.point(v, what)?;
        if let Some(&value) = v.get_ref().iter().find(|x| **x < 0.0) {
            return Err(self.error(v.span(), SceneErrorKind::NegativeColor { what, value }));
        }
        Ok(c)
    }

    pub(super) fn positive(&self, v: &Spanned<f64>, what: &'static str) -> Result<f64, SceneError> {
        let value = self.finite(*v.get_ref(), v.span(), what)?;
        if value <= 0.0 {
            return Err(self.error(v.span(), SceneErrorKind::NotPositive { what, value }));
        }
        self.f32_range(value, v.span(), what)
    }

    /// Resolves how an object names its material: a plain `color` (an anonymous diffuse
    /// material), a named `material`, or neither (the default grey).
    pub(super) fn material(
        &self,
        color: &Option<Vec3File>,
        material: &Option<Spanned<String>>,
        table: &mut MaterialTable,
    ) -> Result<u32, SceneError> {
        match (color, material) {
            (Some(_), Some(name)) => Err(self.error(name.span(), SceneErrorKind::ColorAndMaterial)),
            (Some(color), None) => {
                let color = self.color(color, "color")?;
                table.materials.push(Material::diffuse(color));
                Ok(table.materials.len() as u32 - 1)
            }
            (None, Some(name)) => table.names.get(name.get_ref()).copied().ok_or_else(|| {
                let defined: Vec<&str> = table.names.keys().map(String::as_str).collect();
                self.error(
                    name.span(),
                    SceneErrorKind::UnknownMaterial {
                        name: name.get_ref().clone(),
                        defined: if defined.is_empty() { "none".to_string() } else { defined.join(", ") },
                    },
                )
            }),
            (None, None) => Ok(*table.default.get_or_insert_with(|| {
                table.materials.push(Material::diffuse(DEFAULT_COLOR));
                table.materials.len() as u32 - 1
            })),
        }
    }

    /// A `[materials.NAME]` table: every value checked, every key that the type does not
    /// use refused (it would silently do nothing).
    fn named_material(&self, m: &MaterialFile) -> Result<Material, SceneError> {
        let kind = match m.kind.unwrap_or(MaterialType::Diffuse) {
            MaterialType::Diffuse => MaterialKind::Diffuse,
            MaterialType::Mirror => MaterialKind::Mirror,
            MaterialType::Glass => MaterialKind::Glass,
        };
        let color = match &m.color {
            Some(c) => self.color(c, "material color")?,
            None if kind == MaterialKind::Diffuse => DEFAULT_COLOR,
            None => DVec3::ONE,
        };
        let mut material = Material { kind, ..Material::diffuse(color) };
        if let Some(checker) = &m.checker {
            material.checker = Some(Checker {
                color: self.color(&checker.color, "checker color")?,
                size: self.positive(&checker.size, "checker size")?,
            });
        }
        if let Some(specular) = &m.specular {
            material.specular = self.non_negative(specular, "specular")?;
        }
        if let Some(shininess) = &m.shininess {
            material.shininess = self.non_negative(shininess, "shininess")?;
        }
        if let Some(emission) = &m.emission {
            material.emission = self.color(emission, "emission")?;
        }
        if let Some(ior) = &m.ior {
            if kind != MaterialKind::Glass {
                return Err(self.error(
                    ior.span(),
                    SceneErrorKind::KeyNotForKind { key: "ior", applies_to: "glass", kind: kind.name() },
                ));
            }
            material.ior = self.positive(ior, "ior")?;
        }
        Ok(material)
    }

    fn non_negative(&self, v: &Spanned<f64>, what: &'static str) -> Result<f64, SceneError> {
        let value = self.finite(*v.get_ref(), v.span(), what)?;
        if value < 0.0 {
            return Err(self.error(v.span(), SceneErrorKind::Negative { what, value }));
        }
        self.f32_range(value, v.span(), what)
    }

    fn light(&self, light: &Spanned<LightFile>) -> Result<Light, SceneError> {
        let l = light.get_ref();
        let kind = match (l.kind, &l.position, &l.direction) {
            (LightType::Point, Some(p), None) => {
                LightKind::Point { position: self.point(p, "light position")? }
            }
            (LightType::Directional, None, Some(d)) => {
                let direction = self.point(d, "light direction")?;
                if direction == DVec3::ZERO {
                    return Err(
                        self.error(d.span(), SceneErrorKind::LightFields("light direction must not be zero"))
                    );
                }
                LightKind::Directional { direction: direction.normalize() }
            }
            (LightType::Point, _, Some(d)) => {
                return Err(self.error(
                    d.span(),
                    SceneErrorKind::LightFields("a point light has a `position`, not a `direction`"),
                ));
            }
            (LightType::Point, None, None) => {
                return Err(
                    self.error(light.span(), SceneErrorKind::LightFields("a point light needs a `position`"))
                );
            }
            (LightType::Directional, Some(p), _) => {
                return Err(self.error(
                    p.span(),
                    SceneErrorKind::LightFields("a directional light has a `direction`, not a `position`"),
                ));
            }
            (LightType::Directional, None, None) => {
                return Err(self.error(
                    light.span(),
                    SceneErrorKind::LightFields("a directional light needs a `direction`"),
                ));
            }
        };
        let color = match &l.color {
            Some(c) => self.color(c, "light color")?,
            None => DVec3::ONE,
        };
        let intensity = match &l.intensity {
            Some(i) => {
                let value = self.finite(*i.get_ref(), i.span(), "light intensity")?;
                if value < 0.0 {
                    return Err(self
                        .error(i.span(), SceneErrorKind::NegativeColor { what: "light intensity", value }));
                }
                self.f32_range(value, i.span(), "light intensity")?
            }
            None => 1.0,
        };
        Ok(Light { kind, color, intensity })
    }
}

/// A `[[meshes]]` entry as written (validated into triangles by src/scene/mesh.rs).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MeshFile {
    #[serde(default)]
    pub(super) vertices: Vec<Vec3File>,
    #[serde(default)]
    pub(super) indices: Vec<[Spanned<i64>; 3]>,
    pub(super) normals: Option<Spanned<Vec<Vec3File>>>,
    /// An OBJ model, relative to the scene file.
    pub(super) obj: Option<Spanned<String>>,
    pub(super) translate: Option<Vec3File>,
    /// Degrees about x, then y, then z.
    pub(super) rotate: Option<Vec3File>,
    pub(super) scale: Option<Spanned<ScaleFile>>,
    pub(super) color: Option<Vec3File>,
    pub(super) material: Option<Spanned<String>>,
}

/// `scale = 2.0` or `scale = [1.0, 2.0, 1.0]`.
#[derive(Deserialize)]
#[serde(untagged)]
pub(super) enum ScaleFile {
    Uniform(f64),
    Axes([f64; 3]),
}

/// A `[[planes]]` entry.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PlaneFile {
    pub(super) point: Vec3File,
    pub(super) normal: Vec3File,
    /// A rectangle of these sides along the plane's own x and y axes.
    pub(super) size: Option<Spanned<[f64; 2]>>,
    /// A disc of this radius.
    pub(super) radius: Option<Spanned<f64>>,
    pub(super) color: Option<Vec3File>,
    pub(super) material: Option<Spanned<String>>,
}

/// The named shapes of `[[quadrics]] shape = ...`.
#[derive(Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(rename_all = "lowercase")]
pub(super) enum QuadricName {
    Ellipsoid,
    Cylinder,
    Cone,
    Paraboloid,
    Hyperboloid,
}

/// A `[[quadrics]]` entry: a named shape with its sizes, or the ten coefficients.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct QuadricFile {
    pub(super) shape: Option<Spanned<QuadricName>>,
    pub(super) coefficients: Option<Spanned<Vec<f64>>>,
    pub(super) center: Option<Vec3File>,
    pub(super) axis: Option<Vec3File>,
    pub(super) radii: Option<Vec3File>,
    pub(super) radius: Option<Spanned<f64>>,
    pub(super) top_radius: Option<Spanned<f64>>,
    pub(super) height: Option<Spanned<f64>>,
    pub(super) clip_min: Option<Vec3File>,
    pub(super) clip_max: Option<Vec3File>,
    pub(super) color: Option<Vec3File>,
    pub(super) material: Option<Spanned<String>>,
}

/// A `[[tori]]` entry.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct TorusFile {
    pub(super) center: Vec3File,
    pub(super) axis: Option<Vec3File>,
    pub(super) major: Spanned<f64>,
    pub(super) minor: Spanned<f64>,
    pub(super) color: Option<Vec3File>,
    pub(super) material: Option<Spanned<String>>,
}

/// An `[[implicits]]` entry.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ImplicitFile {
    /// The WGSL file, relative to the scene file.
    pub(super) file: Spanned<String>,
    /// The function's name in it; `f` when absent.
    pub(super) function: Option<Spanned<String>>,
    /// The box the surface lies in, in the world.
    pub(super) min: Vec3File,
    pub(super) max: Vec3File,
    /// A bound on |f(p) - f(q)| / |p - q|: what makes sphere tracing safe.
    pub(super) lipschitz: Option<Spanned<f64>>,
    pub(super) color: Option<Vec3File>,
    pub(super) material: Option<Spanned<String>>,
}
