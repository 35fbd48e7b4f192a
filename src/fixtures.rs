//! The scenes the tests and the benchmarks share: small scenes built in code, each
//! putting one numerical extreme in front of the camera (a far sphere, a shared
//! triangle edge, a closed mesh, shadow acne), so that `tests/suite/extremes.rs` and
//! `raysandbox bench accuracy` measure the same things.

use glam::DVec3;

use crate::accuracy::{Accuracy, OffsetMethod, SphereForm, TriangleForm};
use crate::camera::{Camera, Film, Lens};
use crate::scene::{Light, LightKind, Material, Scene, Sphere, Triangle, icosphere};

/// The yardstick's knobs: the f64 reference with the robust variants.
pub const REFERENCE_ACCURACY: Accuracy = Accuracy {
    sphere: SphereForm::Stable,
    triangle: TriangleForm::Watertight,
    offset: OffsetMethod::ScaleAware,
    samples: 1,
    depth: crate::accuracy::DEFAULT_DEPTH,
    fresnel: crate::accuracy::Fresnel::Exact,
    accel: crate::accuracy::Accel::Bvh,
    quadric: crate::accuracy::QuadricForm::Stable,
    torus: crate::accuracy::TorusForm::Bracketed,
    implicit: crate::accuracy::ImplicitMethod::Bisection,
    steps: crate::accuracy::DEFAULT_STEPS,
    epsilon: crate::accuracy::DEFAULT_EPSILON_DIGITS,
    omega: crate::accuracy::DEFAULT_OMEGA_TENTHS,
    gradient: crate::accuracy::GradientStep::ScaleAware,
    progressive: false,
    lens: false,
};

/// A plain test scene: grey diffuse objects, blue background, a directional light.
pub fn test_scene(camera: Camera, spheres: Vec<Sphere>, triangles: Vec<Triangle>) -> Scene {
    Scene {
        camera,
        camera_keys: Vec::new(),
        accuracy: Accuracy::default(),
        background: DVec3::new(0.0, 0.0, 1.0),
        ambient: DVec3::splat(0.1),
        materials: vec![Material::diffuse(DVec3::splat(0.8))],
        spheres,
        triangles,
        shapes: vec![],
        lights: vec![Light {
            kind: LightKind::Directional { direction: DVec3::new(-0.3, -1.0, -0.5).normalize() },
            color: DVec3::ONE,
            intensity: 1.0,
        }],
        models: Vec::new(),
        functions: Vec::new(),
        auto: crate::auto::AutoKnobs::NONE,
    }
}

fn look(from: DVec3, to: DVec3, film: Film) -> Camera {
    Camera { from, to, up: DVec3::Y, film, lens: Lens::default() }
}

/// A radius-1 sphere `distance` away, framed to fill most of the image.
pub fn far_sphere_scene(distance: f64) -> Scene {
    let film = Film { width: 2.4 / distance, height: 2.4 / distance, distance: 1.0 };
    test_scene(
        look(DVec3::ZERO, DVec3::new(0.0, 0.0, -1.0), film),
        vec![Sphere { center: DVec3::new(0.0, 0.0, -distance), radius: 1.0, material: 0 }],
        vec![],
    )
}

/// A unit quad of two triangles seen head-on: its shared diagonal runs through pixel
/// centres of an odd-sized image.
pub fn quad_scene() -> Scene {
    let q = [
        DVec3::new(-1.0, -1.0, 0.0),
        DVec3::new(1.0, -1.0, 0.0),
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::new(-1.0, 1.0, 0.0),
    ];
    let tri = |a, b, c| Triangle { vertices: [a, b, c], normals: None, material: 0 };
    test_scene(
        look(DVec3::new(0.0, 0.0, 2.0), DVec3::ZERO, Film { width: 0.5, height: 0.5, distance: 1.0 }),
        vec![],
        vec![tri(q[0], q[1], q[2]), tri(q[0], q[2], q[3])],
    )
}

/// A closed icosphere of 5120 triangles.
pub fn icosphere_scene() -> Scene {
    test_scene(
        look(DVec3::new(0.3, 0.2, 3.0), DVec3::ZERO, Film { width: 0.6, height: 0.6, distance: 1.0 }),
        vec![],
        icosphere(4, 0),
    )
}

/// A sphere on a ground quad, `scale` times the unit size, at `origin`.
pub fn acne_scene(scale: f64, origin: DVec3) -> Scene {
    let p = |x: f64, y: f64, z: f64| origin + scale * DVec3::new(x, y, z);
    let tri = |a, b, c| Triangle { vertices: [a, b, c], normals: None, material: 0 };
    let mut s = test_scene(
        look(p(0.0, 1.5, 5.0), p(0.0, 0.5, 0.0), Film::default()),
        vec![Sphere { center: p(0.0, 1.0, 0.0), radius: scale, material: 0 }],
        vec![
            tri(p(-20.0, 0.0, -20.0), p(20.0, 0.0, 20.0), p(20.0, 0.0, -20.0)),
            tri(p(-20.0, 0.0, -20.0), p(-20.0, 0.0, 20.0), p(20.0, 0.0, 20.0)),
        ],
    );
    s.background = DVec3::ZERO;
    s
}

/// The Whitted showcase, `examples/scenes/whitted.toml`: the built-in scene.
pub fn whitted_scene() -> Scene {
    crate::loader::builtin()
}

/// One scene the accuracy benchmark measures.
pub struct AccuracyCase {
    /// Short name for tables.
    pub name: &'static str,
    /// The scene (its `accuracy` is replaced per variant).
    pub scene: Scene,
    /// Image size.
    pub resolution: [u32; 2],
}

/// The accuracy benchmark's scenes: the built-in one and the extremes.
pub fn accuracy_cases() -> Vec<AccuracyCase> {
    vec![
        AccuracyCase { name: "default", scene: crate::loader::diffuse(), resolution: [320, 180] },
        AccuracyCase { name: "sphere at 1e3", scene: far_sphere_scene(1e3), resolution: [128, 128] },
        AccuracyCase { name: "sphere at 1e4", scene: far_sphere_scene(1e4), resolution: [128, 128] },
        AccuracyCase { name: "quad diagonal", scene: quad_scene(), resolution: [101, 101] },
        AccuracyCase { name: "icosphere 5120", scene: icosphere_scene(), resolution: [96, 96] },
        AccuracyCase {
            name: "acne 1e4 at 1e5",
            scene: acne_scene(1e4, DVec3::splat(1e5)),
            resolution: [160, 90],
        },
    ]
}

/// The scenes `bench shapes` (and `bench accuracy`) measure the quadric and torus forms
/// on (docs/design.md §17): the showcase, a torus 1e4 away seen edge-on, a paraboloid
/// seen down its axis.
pub fn shape_cases() -> Vec<AccuracyCase> {
    // From the source tree: the showcase's blob is a WGSL file beside it.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenes/implicit.toml");
    let showcase = crate::loader::load(std::path::Path::new(path))
        .inspect_err(|e| log::warn!("the showcase is left out: {e}"))
        .ok()
        .map(|scene| AccuracyCase { name: "implicit showcase", scene, resolution: [160, 90] });
    showcase
        .into_iter()
        .chain([
            AccuracyCase { name: "torus at 1e4, edge-on", scene: far_torus_scene(1e4), resolution: [96, 48] },
            AccuracyCase {
                name: "paraboloid down its axis",
                scene: paraboloid_scene(),
                resolution: [33, 33],
            },
        ])
        .collect()
}

/// A ring torus (R = 2, r = 0.5) about +y at the origin, seen edge-on from `distance`
/// along +z, a little above its equator; the view is 5 units wide there.
pub fn far_torus_scene(distance: f64) -> Scene {
    use crate::scene::{Shape, ShapeKind, shapes::basis_about};
    let film = Film { width: 1.0, height: 0.5, distance: distance / 5.0 };
    let camera = look(DVec3::new(0.0, 0.1, distance), DVec3::ZERO, film);
    let mut scene = test_scene(camera, Vec::new(), Vec::new());
    scene.shapes = vec![Shape {
        kind: ShapeKind::Torus { major: 2.0, minor: 0.5 },
        center: DVec3::ZERO,
        axes: basis_about(DVec3::Y),
        material: 0,
    }];
    scene.accuracy = REFERENCE_ACCURACY;
    scene
}

/// A paraboloid opening along +z from its vertex at the origin (radius 2 at height 4),
/// seen from 10 below the vertex down its axis: the centre pixel's ray has `a = 0`.
pub fn paraboloid_scene() -> Scene {
    use crate::scene::{NamedQuadric, Shape, shapes::basis_about};
    let camera =
        look(DVec3::new(0.0, 0.0, -10.0), DVec3::ZERO, Film { width: 1.0, height: 1.0, distance: 1.0 });
    let mut scene = test_scene(camera, Vec::new(), Vec::new());
    scene.shapes = vec![Shape {
        kind: NamedQuadric::Paraboloid { radius: 2.0, height: 4.0 }.surface(),
        center: DVec3::ZERO,
        axes: basis_about(DVec3::Z),
        material: 0,
    }];
    scene.accuracy = REFERENCE_ACCURACY;
    scene
}

/// A torus of exactly `n` triangles (major radius 1, minor 0.4, about the y axis): a
/// closed, evenly tessellated surface for the growth benchmark and the large-mesh tests.
/// The grid has `sides` segments around the tube and enough rings for `n`; the last
/// ring may be cut short, which leaves a gap but keeps the count exact.
pub fn torus(n: usize, material: u32) -> Vec<Triangle> {
    let sides = ((n as f64 / 6.0).sqrt().round() as usize).max(3);
    let rings = n.div_ceil(2 * sides).max(3);
    let point = |ring: usize, side: usize| {
        let u = std::f64::consts::TAU * (ring % rings) as f64 / rings as f64;
        let v = std::f64::consts::TAU * (side % sides) as f64 / sides as f64;
        let r = 1.0 + 0.4 * v.cos();
        DVec3::new(r * u.cos(), 0.4 * v.sin(), r * u.sin())
    };
    let mut triangles = Vec::with_capacity(n);
    'grid: for ring in 0..rings {
        for side in 0..sides {
            let (a, b) = (point(ring, side), point(ring + 1, side));
            let (c, d) = (point(ring + 1, side + 1), point(ring, side + 1));
            for vertices in [[a, b, c], [a, c, d]] {
                if triangles.len() == n {
                    break 'grid;
                }
                triangles.push(Triangle { vertices, normals: None, material });
            }
        }
    }
    triangles
}

/// The growth benchmark's scene: a torus of `n` triangles seen whole from above at an
/// angle (it covers about half the image), one point light with shadows, the robust
/// forms.
pub fn torus_scene(n: usize) -> Scene {
    let camera = look(DVec3::new(0.0, 3.1, 4.0), DVec3::new(0.0, -0.15, 0.0), Film::default());
    mesh_benchmark(test_scene(camera, Vec::new(), torus(n, 0)))
}

/// A benchmark mesh's lighting and knobs: one point light with shadows, the robust forms.
fn mesh_benchmark(scene: Scene) -> Scene {
    Scene {
        lights: vec![Light {
            kind: LightKind::Point { position: DVec3::new(2.0, 4.0, 3.0) },
            color: DVec3::ONE,
            intensity: 25.0,
        }],
        accuracy: Accuracy { samples: 1, ..REFERENCE_ACCURACY },
        ..scene
    }
}

/// A radius-1 sphere at the origin tessellated along latitude and longitude: `rings`
/// bands from pole to pole, `2 * rings` segments around, so 4 * rings * (rings - 1)
/// triangles (a fan at each pole, two triangles a cell between). 158 rings give 99,224.
pub fn mesh_sphere(rings: usize, material: u32) -> Vec<Triangle> {
    let rings = rings.max(2);
    let segments = 2 * rings;
    let point = |ring: usize, segment: usize| {
        let theta = std::f64::consts::PI * ring as f64 / rings as f64;
        let phi = std::f64::consts::TAU * (segment % segments) as f64 / segments as f64;
        DVec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin())
    };
    let mut triangles = Vec::with_capacity(4 * rings * (rings - 1));
    for ring in 0..rings {
        for segment in 0..segments {
            let (a, b) = (point(ring, segment), point(ring + 1, segment));
            let (c, d) = (point(ring + 1, segment + 1), point(ring, segment + 1));
            // The poles' cells are triangles: a == d at the north pole, b == c at the south.
            if ring > 0 {
                triangles.push(Triangle { vertices: [a, c, d], normals: None, material });
            }
            if ring + 1 < rings {
                triangles.push(Triangle { vertices: [a, b, c], normals: None, material });
            }
        }
    }
    triangles
}

/// Half the film's diagonal, in units of its distance behind the pinhole.
fn half_diagonal(film: &Film) -> f64 {
    0.5 * film.width.hypot(film.height) / film.distance
}

/// The BVH walk's benchmark scene (`bench scale`): [`mesh_sphere`] of `rings` rings seen
/// head on from the distance at which it covers `coverage` of the image, one point light
/// with shadows, the robust forms. A coverage of 1 or more fills the image (the
/// silhouette 5% past the film's corners); below, the silhouette is a disc of that
/// share of the film's area, which fits the 16:9 film up to 0.44.
pub fn mesh_sphere_scene(rings: usize, coverage: f64) -> Scene {
    let film = Film::default();
    let radius_on_film = if coverage >= 1.0 {
        1.05 * half_diagonal(&film)
    } else {
        let area = film.width * film.height / (film.distance * film.distance);
        (coverage.max(0.0) * area / std::f64::consts::PI).sqrt().min(0.5 * film.height / film.distance)
    };
    // The silhouette's half angle a has tan a = radius_on_film and sin a = 1 / distance.
    let distance = radius_on_film.hypot(1.0) / radius_on_film.max(1e-6);
    let camera = look(DVec3::new(0.0, 0.0, distance), DVec3::ZERO, film);
    mesh_benchmark(test_scene(camera, Vec::new(), mesh_sphere(rings, 0)))
}

/// A square field of `n` analytic tori (the shape, not triangles: [`ShapeKind::Torus`]),
/// each turned its own way, over an endless floor, seen from above at an angle, one point
/// light with shadows, the robust forms: how the frame time grows with the shape count,
/// brute force against the BVH (`bench scale`, tests/suite/bvh.rs).
///
/// [`ShapeKind::Torus`]: crate::scene::ShapeKind::Torus
pub fn torus_field_scene(n: usize) -> Scene {
    use crate::scene::{PlaneBound, Shape, ShapeKind, shapes::basis_about};
    let side = (n as f64).sqrt().ceil().max(1.0) as usize;
    let spacing = 4.0 / side as f64;
    // torus_scene's view and light, without its triangles.
    let mut scene = Scene { triangles: Vec::new(), ..torus_scene(1) };
    scene.shapes = std::iter::once(Shape {
        kind: ShapeKind::Plane { bound: PlaneBound::Unbounded },
        center: DVec3::new(0.0, -0.6, 0.0),
        axes: basis_about(DVec3::Y),
        material: 0,
    })
    .chain((0..n).map(|k| {
        let (i, j) = ((k % side) as f64, (k / side) as f64);
        let centre = DVec3::new(-2.0 + spacing * (i + 0.5), -0.2, -2.0 + spacing * (j + 0.5));
        let turn = DVec3::new((0.7 * i + 1.3 * j).sin(), 1.5, (1.1 * i - 0.4 * j).cos()).normalize();
        Shape {
            kind: ShapeKind::Torus { major: 0.3 * spacing, minor: 0.1 * spacing },
            center: centre,
            axes: basis_about(turn),
            material: 0,
        }
    }))
    .collect();
    scene
}

/// `examples/models/knot.obj`: a (2, 3) torus knot tube written as an OBJ of quads with
/// per-vertex normals and a `.mtl` colour, generated here (`cargo run --example
/// make_models` writes it; a test checks the checked-in file is this text).
pub fn torus_knot_obj(segments: usize, sides: usize) -> String {
    use std::fmt::Write as _;
    let curve = |t: f64| {
        let r = 2.0 + (3.0 * t).cos();
        DVec3::new(r * (2.0 * t).cos(), (3.0 * t).sin(), r * (2.0 * t).sin()) * 0.35
    };
    let mut out = String::from(
        "# A (2, 3) torus knot, generated by raysandbox::fixtures::torus_knot_obj.\n\
         mtllib knot.mtl\no knot\n",
    );
    let mut normals = Vec::with_capacity(segments * sides);
    for i in 0..segments {
        let t = std::f64::consts::TAU * i as f64 / segments as f64;
        let h = 1e-4;
        let tangent = (curve(t + h) - curve(t - h)).normalize();
        let side = tangent.cross(DVec3::Y).normalize();
        let up = side.cross(tangent);
        for j in 0..sides {
            let a = std::f64::consts::TAU * j as f64 / sides as f64;
            let n = side * a.cos() + up * a.sin();
            let p = curve(t) + 0.12 * n;
            let _ = writeln!(out, "v {:.5} {:.5} {:.5}", p.x, p.y, p.z);
            normals.push(n);
        }
    }
    for n in normals {
        let _ = writeln!(out, "vn {:.5} {:.5} {:.5}", n.x, n.y, n.z);
    }
    out.push_str("usemtl copper\n");
    let index = |i: usize, j: usize| (i % segments) * sides + (j % sides) + 1;
    for i in 0..segments {
        for j in 0..sides {
            let corners = [index(i, j), index(i + 1, j), index(i + 1, j + 1), index(i, j + 1)];
            let _ = writeln!(out, "f {}", corners.map(|k| format!("{k}//{k}")).join(" "));
        }
    }
    out
}

/// `examples/models/knot.mtl`, the knot's colour.
pub const TORUS_KNOT_MTL: &str = "# The torus knot's colour.\nnewmtl copper\nKd 0.85 0.45 0.25\n";

/// The segments and sides of the checked-in knot.
pub const TORUS_KNOT_SIZE: (usize, usize) = (160, 12);
