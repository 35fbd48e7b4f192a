//! What a scene uses, so that the pipeline built for it contains only that
//! (docs/design.md §10): the primitive kinds, the material features and the light kinds
//! present. Each is a pipeline-overridable `HAS_*` constant of shaders/raytrace.wgsl;
//! off, its code folds away when the pipeline is built.

use crate::accuracy::{
    Accuracy, Fresnel, GradientStep, ImplicitMethod, QuadricForm, SphereForm, TorusForm, TriangleForm,
};
use crate::knob_kind::{DEFAULT_EPSILON_DIGITS, DEFAULT_OMEGA_TENTHS, DEFAULT_STEPS};
use crate::scene::{LightKind, Material, MaterialKind, Scene, ShapeKind};

/// The features of a scene that the built-in ray tracer can leave out.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Features {
    /// Any sphere: the sphere intersection and its shading.
    pub spheres: bool,
    /// Any triangle: the triangle intersection, barycentric normals.
    pub triangles: bool,
    /// Any mirror material: reflected rays.
    pub mirrors: bool,
    /// Any glass material: refraction, Fresnel, total internal reflection.
    pub glass: bool,
    /// Any material with a checker.
    pub checker: bool,
    /// Any material with a Blinn-Phong highlight.
    pub highlights: bool,
    /// Any point light (falloff with distance).
    pub point_lights: bool,
    /// Any directional light.
    pub directional_lights: bool,
    /// Any plane.
    pub planes: bool,
    /// Any quadric: its forms' code.
    pub quadrics: bool,
    /// Any torus: the quartic solvers.
    pub tori: bool,
    /// Any of the scene's own implicit functions: their root finders.
    pub implicits: bool,
}

/// A feature's shader constant (none for mirrors: a mirror's reflection is code glass
/// uses too, and without either the bounce code goes with depth 0), its name in the
/// panel and in `check`, and its flag.
type Feature = (Option<&'static str>, &'static str, fn(&Features) -> bool);

/// Every feature.
const FEATURES: [Feature; 12] = [
    (Some("HAS_SPHERES"), "spheres", |f| f.spheres),
    (Some("HAS_TRIANGLES"), "triangles", |f| f.triangles),
    (None, "mirrors", |f| f.mirrors),
    (Some("HAS_GLASS"), "glass", |f| f.glass),
    (Some("HAS_CHECKER"), "checker", |f| f.checker),
    (Some("HAS_HIGHLIGHTS"), "highlights", |f| f.highlights),
    (Some("HAS_POINT_LIGHTS"), "point lights", |f| f.point_lights),
    (Some("HAS_DIRECTIONAL_LIGHTS"), "directional lights", |f| f.directional_lights),
    (Some("HAS_PLANES"), "planes", |f| f.planes),
    (Some("HAS_QUADRICS"), "quadrics", |f| f.quadrics),
    (Some("HAS_TORI"), "tori", |f| f.tori),
    (Some("HAS_IMPLICITS"), "implicits", |f| f.implicits),
];

impl Features {
    /// Everything compiled in: the generic pipeline, right for every scene.
    pub const ALL: Features = Features {
        spheres: true,
        triangles: true,
        mirrors: true,
        glass: true,
        checker: true,
        highlights: true,
        point_lights: true,
        directional_lights: true,
        planes: true,
        quadrics: true,
        tori: true,
        implicits: true,
    };

    /// What `scene` uses. Every material counts, used by an object or not: the viewer's
    /// material editor changes materials in place ([`Features::with_materials`]).
    pub fn of(scene: &Scene) -> Features {
        let lights = |pick: fn(&LightKind) -> bool| scene.lights.iter().any(|l| pick(&l.kind));
        let shapes = |pick: fn(&ShapeKind) -> bool| scene.shapes.iter().any(|s| pick(&s.kind));
        Features {
            spheres: !scene.spheres.is_empty(),
            triangles: !scene.triangles.is_empty(),
            planes: shapes(|k| matches!(k, ShapeKind::Plane { .. })),
            quadrics: shapes(|k| matches!(k, ShapeKind::Quadric { .. })),
            tori: shapes(|k| matches!(k, ShapeKind::Torus { .. })),
            implicits: shapes(|k| matches!(k, ShapeKind::Implicit { .. })),
            point_lights: lights(|k| matches!(k, LightKind::Point { .. })),
            directional_lights: lights(|k| matches!(k, LightKind::Directional { .. })),
            ..Features::ALL
        }
        .with_materials(&scene.materials)
    }

    /// These features with the material ones of `materials`.
    pub fn with_materials(self, materials: &[Material]) -> Features {
        let any = |pick: fn(&Material) -> bool| materials.iter().any(pick);
        Features {
            mirrors: any(|m| m.kind == MaterialKind::Mirror),
            glass: any(|m| m.kind == MaterialKind::Glass),
            checker: any(|m| m.checker.is_some()),
            highlights: any(|m| m.specular > 0.0),
            ..self
        }
    }

    /// Whether a ray can bounce (a mirror or glass): without, the bounce code is out.
    pub fn reflective(&self) -> bool {
        self.mirrors || self.glass
    }

    /// The `HAS_*` override constants of shaders/raytrace.wgsl, 1 for a feature present.
    pub fn constants(&self) -> impl Iterator<Item = (&'static str, f64)> + '_ {
        FEATURES
            .iter()
            .filter_map(move |(constant, _, get)| Some(((*constant)?, f64::from(u8::from(get(self))))))
    }

    /// The names of the features present, in a fixed order.
    pub fn names(&self) -> Vec<&'static str> {
        FEATURES.iter().filter(|(_, _, get)| get(self)).map(|(_, name, _)| *name).collect()
    }

    /// What a pipeline for these features, built with `built` ([`Features::built_accuracy`]),
    /// contains, as the panel and `raysandbox check` show it: "spheres, point lights; BVH;
    /// no bounces (no mirrors or glass)".
    pub fn describe(&self, built: Accuracy) -> String {
        let mut parts = self.names();
        if parts.is_empty() {
            parts.push("no objects");
        }
        let accel = match built.accel {
            crate::accuracy::Accel::Bvh => "BVH",
            crate::accuracy::Accel::None => "brute force",
        };
        let depth = if self.reflective() {
            format!("depth {}", built.depth)
        } else {
            "no bounces (no mirrors or glass)".to_string()
        };
        format!("{}; {accel}; {depth}", parts.join(", "))
    }

    /// The knobs a pipeline for these features is built with: `accuracy` with every knob
    /// that changes nothing here set to its default, so that two requests that draw the
    /// same image share one pipeline. Depth 0 without mirrors or glass (its image is the
    /// same at every depth, and at depth 0 the bounce loop folds away: 1.5x faster on
    /// lavapipe for the diffuse default scene, docs/design.md §7.1); the Fresnel knob
    /// only with glass; the sphere and triangle forms only where there are spheres and
    /// triangles, the quadric and torus forms where there are quadrics and tori, the
    /// implicit root finder, its steps and its gradient step where there are implicits.
    pub fn built_accuracy(&self, accuracy: Accuracy) -> Accuracy {
        Accuracy {
            depth: if self.reflective() { accuracy.depth } else { 0 },
            fresnel: if self.glass { accuracy.fresnel } else { Fresnel::default() },
            sphere: if self.spheres { accuracy.sphere } else { SphereForm::default() },
            triangle: if self.triangles { accuracy.triangle } else { TriangleForm::default() },
            quadric: if self.quadrics { accuracy.quadric } else { QuadricForm::default() },
            torus: if self.tori { accuracy.torus } else { TorusForm::default() },
            implicit: if self.implicits { accuracy.implicit } else { ImplicitMethod::default() },
            steps: if self.implicits { accuracy.steps } else { DEFAULT_STEPS },
            gradient: if self.implicits { accuracy.gradient } else { GradientStep::default() },
            epsilon: if self.implicits { accuracy.epsilon } else { DEFAULT_EPSILON_DIGITS },
            omega: if self.implicits { accuracy.omega } else { DEFAULT_OMEGA_TENTHS },
            ..accuracy
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_diffuse_scene_has_spheres_a_mesh_and_a_point_light_only() {
        let features = Features::of(&crate::loader::diffuse());
        assert_eq!(features.names(), ["spheres", "triangles", "point lights"]);
        assert!(!features.reflective());
        assert_eq!(features.constants().filter(|(_, on)| *on == 1.0).count(), 3);
        assert_eq!(Features::ALL.constants().count(), FEATURES.len() - 1, "mirrors have no constant");
        let showcase = Features::of(&crate::loader::builtin());
        assert!(showcase.mirrors && showcase.glass && showcase.checker);
    }

    #[test]
    fn knobs_that_change_nothing_share_one_pipeline() {
        let spheres_only = Features { triangles: false, mirrors: false, glass: false, ..Features::ALL };
        let a = Accuracy {
            triangle: TriangleForm::Watertight,
            depth: 7,
            fresnel: Fresnel::Exact,
            ..Accuracy::default()
        };
        assert_eq!(spheres_only.built_accuracy(a), spheres_only.built_accuracy(Accuracy::default()));
        assert_ne!(Features::ALL.built_accuracy(a), Features::ALL.built_accuracy(Accuracy::default()));
    }

    /// Each material feature from its own material, each light kind from its own light,
    /// and none without: a flag read from the wrong field shows here.
    #[test]
    fn each_feature_comes_from_what_uses_it() {
        use crate::scene::{Checker, Light};
        let base = Features::of(&crate::fixtures::far_sphere_scene(10.0));
        let none = Features { mirrors: false, glass: false, checker: false, highlights: false, ..base };
        assert_eq!(base.with_materials(&[Material::diffuse(glam::DVec3::splat(0.5))]), none);
        let with = |m: Material| base.with_materials(&[Material::diffuse(glam::DVec3::splat(0.5)), m]);
        let mirror = Material { kind: MaterialKind::Mirror, ..Material::diffuse(glam::DVec3::splat(0.5)) };
        let glass = Material { kind: MaterialKind::Glass, ..Material::diffuse(glam::DVec3::splat(0.5)) };
        let checker = Material {
            checker: Some(Checker { color: glam::DVec3::ZERO, size: 1.0 }),
            ..Material::diffuse(glam::DVec3::splat(0.5))
        };
        let shiny = Material { specular: 0.5, ..Material::diffuse(glam::DVec3::splat(0.5)) };
        assert_eq!(with(mirror.clone()), Features { mirrors: true, ..none });
        assert_eq!(with(glass.clone()), Features { glass: true, ..none });
        assert_eq!(with(checker), Features { checker: true, ..none });
        assert_eq!(with(shiny), Features { highlights: true, ..none });
        assert!(with(mirror).reflective() && with(glass).reflective() && !none.reflective());

        let mut scene = crate::fixtures::far_sphere_scene(10.0);
        let directional = scene.lights.clone();
        assert!(directional.iter().all(|l| matches!(l.kind, LightKind::Directional { .. })));
        let point = Light { kind: LightKind::Point { position: glam::DVec3::Y }, ..directional[0].clone() };
        scene.lights = vec![point];
        let f = Features::of(&scene);
        assert!(f.point_lights && !f.directional_lights && f.spheres && !f.triangles, "{f:?}");
        scene.lights.clear();
        scene.spheres.clear();
        let empty = Features::of(&scene);
        assert!(!empty.point_lights && !empty.directional_lights && !empty.spheres, "{empty:?}");
        assert_eq!(empty.names(), Vec::<&str>::new());
    }

    /// The constants name each feature's own `HAS_*`, 1 only where it is present; the
    /// description names what is compiled in, the search and the depth.
    #[test]
    fn constants_and_description_follow_the_features() {
        let only_glass = Features {
            spheres: false,
            triangles: false,
            mirrors: false,
            glass: true,
            checker: false,
            highlights: false,
            point_lights: false,
            directional_lights: true,
            planes: false,
            quadrics: false,
            tori: false,
            implicits: false,
        };
        let on: Vec<&str> = only_glass.constants().filter(|(_, v)| *v == 1.0).map(|(c, _)| c).collect();
        assert_eq!(on, ["HAS_GLASS", "HAS_DIRECTIONAL_LIGHTS"]);
        let all: Vec<(&str, f64)> = Features::ALL.constants().collect();
        assert!(all.iter().all(|(_, v)| *v == 1.0) && all.len() == 11, "{all:?}");
        let a = Accuracy { depth: 3, accel: crate::accuracy::Accel::None, ..Accuracy::default() };
        assert_eq!(only_glass.describe(a), "glass, directional lights; brute force; depth 3");
        let dull = Features { glass: false, ..only_glass };
        assert_eq!(
            dull.describe(Accuracy::default()),
            "directional lights; BVH; no bounces (no mirrors or glass)"
        );
        let nothing = Features { directional_lights: false, ..dull };
        assert_eq!(
            nothing.describe(Accuracy::default()),
            "no objects; BVH; no bounces (no mirrors or glass)"
        );
    }

    /// A knob that changes the image is kept: the forms where their primitives are,
    /// Fresnel with glass, the depth with anything that bounces.
    #[test]
    fn knobs_that_change_the_image_are_kept() {
        let a = Accuracy {
            sphere: SphereForm::Stable,
            triangle: TriangleForm::Watertight,
            depth: 7,
            fresnel: Fresnel::Exact,
            ..Accuracy::default()
        };
        let none = Features {
            spheres: false,
            triangles: false,
            mirrors: false,
            glass: false,
            checker: false,
            highlights: false,
            point_lights: false,
            directional_lights: false,
            planes: false,
            quadrics: false,
            tori: false,
            implicits: false,
        };
        let built = |f: Features| f.built_accuracy(a);
        assert_eq!(built(none), Accuracy { depth: 0, ..Accuracy::default() });
        assert_eq!(built(Features { spheres: true, ..none }).sphere, SphereForm::Stable);
        assert_eq!(built(Features { triangles: true, ..none }).triangle, TriangleForm::Watertight);
        let mirrors = built(Features { mirrors: true, ..none });
        assert_eq!((mirrors.depth, mirrors.fresnel), (7, Fresnel::Schlick));
        let glass = built(Features { glass: true, ..none });
        assert_eq!((glass.depth, glass.fresnel), (7, Fresnel::Exact));
    }
}
