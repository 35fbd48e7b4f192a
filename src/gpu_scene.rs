//! The GPU twins of the scene and the frame: `#[repr(C)]` `Pod` structs mirroring the
//! structs in `shaders/prelude.wgsl` (tests/suite/shader_layout.rs checks each layout
//! against naga's reflection of the shader), and the scene flattened into them. Plain
//! data, no GPU: the f64 reference walks the same flattened BVH the shader walks. The
//! buffers that hold it on the GPU are src/scene_buffers.rs's.

use bytemuck::{Pod, Zeroable};

use crate::frame::FrameParams;
use crate::scene::{LightKind, Material, Scene};

/// Per-frame uniforms. Mirrors `struct Frame` in shaders/prelude.wgsl: keep in sync.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct FrameUniforms {
    /// The eye `e`.
    pub eye: [f32; 3],
    /// Number of valid entries in the sphere buffer.
    pub sphere_count: u32,
    /// Camera right.
    pub u: [f32; 3],
    /// Number of valid entries in the triangle buffer.
    pub triangle_count: u32,
    /// Camera up.
    pub v: [f32; 3],
    /// Number of valid entries in the light buffer.
    pub light_count: u32,
    /// Camera backwards.
    pub w: [f32; 3],
    /// Pinhole-to-film distance.
    pub film_distance: f32,
    /// Linear RGB of rays that miss.
    pub background: [f32; 3],
    /// Film width.
    pub film_width: f32,
    /// Linear RGB ambient light.
    pub ambient: [f32; 3],
    /// Film height.
    pub film_height: f32,
    /// Target size in pixels, as floats (the shader divides by it).
    pub resolution: [f32; 2],
    /// Seconds since the start.
    pub time: f32,
    /// Frames since the start.
    pub frame_index: u32,
    /// Mouse in pixels, then normalised.
    pub mouse: [f32; 4],
    /// Mouse buttons held, as bits.
    pub mouse_buttons: u32,
    /// Frames already averaged into the previous frame (progressive accumulation).
    pub accumulated: u32,
    /// Lens radius, world units; 0 is the pinhole (docs/design.md §1.8).
    pub aperture: f32,
    /// Distance from the eye to the plane in focus.
    pub focus: f32,
    /// Year, month (0-11), day (1-31), seconds since midnight.
    pub date: [f32; 4],
    /// GLSL Sandbox's surface: centre, then size.
    pub surface: [f32; 4],
    /// Shadertoy's `iMouse`.
    pub clicks: [f32; 4],
    /// Seconds since the previous frame.
    pub time_delta: f32,
    /// Number of valid entries in the shape buffer.
    pub shape_count: u32,
    /// Where the shapes outside the tree are listed in the primitive buffer
    /// ([`GpuBvh::gpu_primitives`]): the first entry and the count.
    pub free_shape_first: u32,
    pub free_shape_count: u32,
}
const _: () = assert!(size_of::<FrameUniforms>() == 208);

/// Mirrors `struct Sphere` in shaders/prelude.wgsl: keep in sync.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuSphere {
    /// Centre.
    pub center: [f32; 3],
    /// Radius.
    pub radius: f32,
    /// Index into the material buffer.
    pub material: u32,
    /// Pads to the struct's 16-byte alignment.
    pub _padding: [u32; 3],
}
const _: () = assert!(size_of::<GpuSphere>() == 32);

/// Mirrors `struct Triangle` in shaders/prelude.wgsl: keep in sync.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuTriangle {
    /// Corner `a`.
    pub a: [f32; 3],
    /// Index into the material buffer.
    pub material: u32,
    /// Corner `b`.
    pub b: [f32; 3],
    /// Fills `b`'s vec3 to 16 bytes.
    pub _padding0: u32,
    /// Corner `c`.
    pub c: [f32; 3],
    /// Fills `c`'s vec3 to 16 bytes.
    pub _padding1: u32,
    /// Unit shading normal at `a`, or zero for "use the geometric normal".
    pub normal_a: [f32; 3],
    /// Fills the vec3 to 16 bytes.
    pub _padding2: u32,
    /// Unit shading normal at `b`, or zero.
    pub normal_b: [f32; 3],
    /// Fills the vec3 to 16 bytes.
    pub _padding3: u32,
    /// Unit shading normal at `c`, or zero.
    pub normal_c: [f32; 3],
    /// Fills the vec3 to 16 bytes.
    pub _padding4: u32,
}
const _: () = assert!(size_of::<GpuTriangle>() == 96);

/// Mirrors `struct Material` in shaders/prelude.wgsl: keep in sync.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuMaterial {
    /// Linear RGB albedo (diffuse) or tint (mirror, glass).
    pub color: [f32; 3],
    /// The `MaterialKind` discriminant: the prelude's `MATERIAL_*`.
    pub kind: u32,
    /// Linear RGB of the checker's odd squares.
    pub checker_color: [f32; 3],
    /// Edge of a checker square, world units; 0 for no checker.
    pub checker_size: f32,
    /// Emitted linear RGB.
    pub emission: [f32; 3],
    /// Index of refraction inside glass.
    pub ior: f32,
    /// Weight of the Blinn-Phong highlight.
    pub specular: f32,
    /// Exponent of the Blinn-Phong highlight.
    pub shininess: f32,
    /// Pads to the struct's 16-byte alignment.
    pub _padding: [u32; 2],
}
const _: () = assert!(size_of::<GpuMaterial>() == 64);

impl GpuMaterial {
    /// The material rounded to f32 in the shader's layout.
    pub fn from_material(m: &Material) -> GpuMaterial {
        let (checker_color, checker_size) = match m.checker {
            Some(c) => (f32x3(c.color), c.size as f32),
            None => ([0.0; 3], 0.0),
        };
        GpuMaterial {
            color: f32x3(m.color),
            kind: m.kind as u32,
            checker_color,
            checker_size,
            emission: f32x3(m.emission),
            ior: m.ior as f32,
            specular: m.specular as f32,
            shininess: m.shininess as f32,
            _padding: [0; 2],
        }
    }
}

/// Mirrors `struct Light` in shaders/prelude.wgsl: keep in sync.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuLight {
    /// Position (point light) or unit travel direction (directional light).
    pub vector: [f32; 3],
    /// [`LIGHT_POINT`] or [`LIGHT_DIRECTIONAL`].
    pub kind: u32,
    /// Colour times intensity.
    pub radiance: [f32; 3],
    /// Fills the vec3 to 16 bytes.
    pub _padding: u32,
}
const _: () = assert!(size_of::<GpuLight>() == 32);

/// Mirrors `struct BvhNode` in shaders/prelude.wgsl: keep in sync. The layout of
/// [`crate::bvh::BvhNode`], with its box rounded outwards to f32.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuBvhNode {
    /// Smallest corner.
    pub min: [f32; 3],
    /// A leaf's first primitive, or an interior node's right child.
    pub left_or_first: u32,
    /// Largest corner.
    pub max: [f32; 3],
    /// A leaf's primitive count; 0 for an interior node.
    pub count: u32,
}
const _: () = assert!(size_of::<GpuBvhNode>() == 32);

/// The BVH in GPU layout.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GpuBvh {
    /// The nodes, depth-first.
    pub nodes: Vec<GpuBvhNode>,
    /// Primitive references, leaf by leaf.
    pub primitives: Vec<u32>,
    /// The shapes outside the tree ([`crate::bvh::Bvh::free_shapes`]).
    pub free_shapes: Vec<u32>,
    /// The tree's depth.
    pub depth: u32,
    /// How long building it took.
    pub build_time: std::time::Duration,
}

impl GpuBvh {
    /// The tree `bvh` (built over the f64 scene) with every box refitted around the f32
    /// primitives the GPU intersects (`data`) and rounded outwards, so that no f32
    /// primitive pokes out of its box: the same tree, conservative in f32.
    ///
    /// A shape's box is its f64 box from the tree's build ([`crate::bvh::shape_bounds`] of
    /// `shapes`, the scene's), whose margin covers the GPU's f32 placement.
    pub fn from_bvh(bvh: &crate::bvh::Bvh, data: &GpuSceneData, shapes: &[crate::scene::Shape]) -> GpuBvh {
        use crate::bvh::{Aabb, SHAPE_BIT, TRIANGLE_BIT, shape_bounds};
        let to_f64 = |v: [f32; 3]| glam::DVec3::from(glam::Vec3::from(v).as_dvec3());
        let primitive_box = |p: u32| -> Aabb {
            if p & SHAPE_BIT != 0 {
                shape_bounds(&shapes[(p & !SHAPE_BIT) as usize]).unwrap_or(Aabb::EMPTY)
            } else if p & TRIANGLE_BIT != 0 {
                let t = &data.triangles[(p & !TRIANGLE_BIT) as usize];
                Aabb::EMPTY.with(to_f64(t.a)).with(to_f64(t.b)).with(to_f64(t.c))
            } else {
                let s = &data.spheres[p as usize];
                let (c, r) = (to_f64(s.center), f64::from(s.radius));
                Aabb { min: c - r, max: c + r }
            }
        };
        let mut boxes = vec![Aabb::EMPTY; bvh.nodes.len()];
        // Children come after their parents: refit from the back.
        for (i, node) in bvh.nodes.iter().enumerate().rev() {
            boxes[i] = if node.count > 0 {
                bvh.primitives[node.left_or_first as usize..][..node.count as usize]
                    .iter()
                    .fold(Aabb::EMPTY, |b, &p| b.union(primitive_box(p)))
            } else {
                boxes[i + 1].union(boxes[node.left_or_first as usize])
            };
        }
        let nodes = bvh
            .nodes
            .iter()
            .zip(&boxes)
            .map(|(node, b)| GpuBvhNode {
                min: b.min.to_array().map(round_down),
                left_or_first: node.left_or_first,
                max: b.max.to_array().map(round_up),
                count: node.count,
            })
            .collect();
        GpuBvh {
            nodes,
            primitives: bvh.primitives.clone(),
            free_shapes: bvh.free_shapes.clone(),
            depth: bvh.depth,
            build_time: bvh.build_time,
        }
    }

    /// The primitive buffer as the GPU gets it: the leaves' references, then the
    /// indices of the shapes outside the tree (`free_shape_first`, `free_shape_count` in
    /// the frame uniforms say where), which the rays test after the walk.
    pub fn gpu_primitives(&self) -> Vec<u32> {
        self.primitives.iter().chain(&self.free_shapes).copied().collect()
    }

    /// Bytes the tree takes on the GPU: its nodes and the primitive list it uploads
    /// ([`GpuBvh::gpu_primitives`], the free shapes included).
    pub fn bytes(&self) -> usize {
        self.nodes.len() * size_of::<GpuBvhNode>()
            + (self.primitives.len() + self.free_shapes.len()) * size_of::<u32>()
    }
}

/// The most rays the ray inspector's log holds (shaders/inspect.wgsl's
/// `INSPECT_MAX_RAYS`).
pub const INSPECT_MAX_RAYS: usize = 256;

/// Mirrors `struct InspectRay` in shaders/inspect.wgsl (the meaning of each field is
/// there): one ray of the inspected pixel, as the GPU computed it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuInspectRay {
    pub origin: [f32; 3],
    pub kind: u32,
    pub direction: [f32; 3],
    pub parent: u32,
    pub position: [f32; 3],
    pub t: f32,
    pub geometric_normal: [f32; 3],
    pub hit_kind: u32,
    pub shading_normal: [f32; 3],
    pub hit_index: u32,
    pub weight: [f32; 3],
    pub beta: f32,
    pub contribution: [f32; 3],
    pub gamma: f32,
    pub offset: [f32; 3],
    pub discriminant: f32,
    pub depth: u32,
    pub fresnel: f32,
    pub box_tests: u32,
    pub primitive_tests: u32,
    pub implicit_interval: [f32; 2],
    pub implicit_steps: u32,
    pub implicit_found: u32,
}
const _: () = assert!(size_of::<GpuInspectRay>() == 160);

/// Mirrors the fields of `struct InspectLog` in shaders/inspect.wgsl before its rays.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuInspectHeader {
    /// The pixel to inspect, written by the CPU.
    pub pixel: [u32; 2],
    /// Rays recorded.
    pub count: u32,
    /// Rays past [`INSPECT_MAX_RAYS`], not recorded.
    pub dropped: u32,
    /// The camera ray's film position in camera coordinates; w unused.
    pub film: [f32; 4],
    /// The inspected ray's colour; w unused.
    pub color: [f32; 4],
}
const _: () = assert!(size_of::<GpuInspectHeader>() == 48);

/// Bytes of the ray inspector's log buffer.
pub const INSPECT_LOG_BYTES: usize =
    size_of::<GpuInspectHeader>() + INSPECT_MAX_RAYS * size_of::<GpuInspectRay>();

/// The largest f32 at or below `x`.
pub fn round_down(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) > x { f.next_down() } else { f }
}

/// The smallest f32 at or above `x`.
pub fn round_up(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) < x { f.next_up() } else { f }
}

/// Mirrors `struct Shape` in shaders/prelude.wgsl: keep in sync. A plane, quadric or
/// torus in its own coordinates (docs/design.md §17).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuShape {
    /// The origin of the shape's coordinates.
    pub center: [f32; 3],
    /// [`SHAPE_PLANE`], [`SHAPE_QUADRIC`], [`SHAPE_TORUS`] or [`SHAPE_IMPLICIT`].
    pub kind: u32,
    /// The shape's x axis in the world.
    pub axis_x: [f32; 3],
    /// Index into the material buffer.
    pub material: u32,
    /// The shape's y axis.
    pub axis_y: [f32; 3],
    /// A plane's bound (0 none, 1 rectangle, 2 disc); a quadric's clip (1 clipped).
    pub bound: u32,
    /// The shape's z axis: a plane's normal, a torus's axis.
    pub axis_z: [f32; 3],
    pub _padding0: u32,
    /// The parameters: a plane's extent, a torus's radii, a quadric's A..D.
    pub p0: [f32; 4],
    /// A quadric's E..H.
    pub p1: [f32; 4],
    /// A quadric's I, J.
    pub p2: [f32; 4],
    /// A quadric's clip box, in the shape's coordinates.
    pub clip_min: [f32; 3],
    pub _padding1: u32,
    /// The clip box's far corner.
    pub clip_max: [f32; 3],
    pub _padding2: u32,
}

/// [`GpuShape::kind`] of a plane: the prelude's `SHAPE_PLANE`.
pub const SHAPE_PLANE: u32 = 0;

/// [`GpuShape::kind`] of a quadric: the prelude's `SHAPE_QUADRIC`.
pub const SHAPE_QUADRIC: u32 = 1;

/// [`GpuShape::kind`] of a torus: the prelude's `SHAPE_TORUS`.
pub const SHAPE_TORUS: u32 = 2;

/// [`GpuShape::kind`] of the scene's own implicit surface: the prelude's
/// `SHAPE_IMPLICIT`. Its `bound` is the function's number, `p0` the box's half sides and
/// the Lipschitz bound (0: none given), `clip_min` and `clip_max` the box in the world.
pub const SHAPE_IMPLICIT: u32 = 3;

impl GpuShape {
    /// The shape rounded to f32 in the shader's layout.
    pub fn from_shape(shape: &crate::scene::Shape) -> GpuShape {
        use crate::scene::ShapeKind;
        let f = |x: f64| x as f32;
        let mut out = GpuShape {
            center: f32x3(shape.center),
            kind: SHAPE_PLANE,
            axis_x: f32x3(shape.axes[0]),
            material: shape.material,
            axis_y: f32x3(shape.axes[1]),
            bound: 0,
            axis_z: f32x3(shape.axes[2]),
            ..GpuShape::zeroed()
        };
        match shape.kind {
            ShapeKind::Plane { bound } => {
                let (code, extent) = bound.code_and_extent();
                out.bound = code;
                out.p0 = [f(extent[0]), f(extent[1]), 0.0, 0.0];
            }
            ShapeKind::Quadric { coefficients: q, clip } => {
                out.kind = SHAPE_QUADRIC;
                out.p0 = [f(q[0]), f(q[1]), f(q[2]), f(q[3])];
                out.p1 = [f(q[4]), f(q[5]), f(q[6]), f(q[7])];
                out.p2 = [f(q[8]), f(q[9]), 0.0, 0.0];
                if let Some([lo, hi]) = clip {
                    out.bound = 1;
                    out.clip_min = f32x3(lo);
                    out.clip_max = f32x3(hi);
                }
            }
            ShapeKind::Torus { major, minor } => {
                out.kind = SHAPE_TORUS;
                out.p0 = [f(major), f(minor), 0.0, 0.0];
            }
            ShapeKind::Implicit { function, half, lipschitz } => {
                out.kind = SHAPE_IMPLICIT;
                out.bound = function;
                out.p0 = [f(half.x), f(half.y), f(half.z), f(lipschitz.unwrap_or(0.0))];
                out.clip_min = f32x3(shape.center - half);
                out.clip_max = f32x3(shape.center + half);
            }
        }
        out
    }
}

/// [`GpuLight::kind`] of a point light: the prelude's `LIGHT_POINT`.
pub const LIGHT_POINT: u32 = 0;

/// [`GpuLight::kind`] of a directional light: the prelude's `LIGHT_DIRECTIONAL`.
pub const LIGHT_DIRECTIONAL: u32 = 1;

fn f32x3(v: glam::DVec3) -> [f32; 3] {
    v.as_vec3().to_array()
}

/// The scene in GPU layout, before upload.
#[derive(Clone, Debug, Default)]
pub struct GpuSceneData {
    /// One entry per sphere.
    pub spheres: Vec<GpuSphere>,
    /// One entry per triangle.
    pub triangles: Vec<GpuTriangle>,
    /// One entry per material.
    pub materials: Vec<GpuMaterial>,
    /// One entry per light.
    pub lights: Vec<GpuLight>,
    /// One entry per plane, quadric and torus.
    pub shapes: Vec<GpuShape>,
    /// Background, linear RGB.
    pub background: [f32; 3],
    /// Ambient light, linear RGB.
    pub ambient: [f32; 3],
}

impl GpuSceneData {
    /// Rounds the scene to f32 in the shader's layout.
    pub fn from_scene(scene: &Scene) -> GpuSceneData {
        GpuSceneData {
            spheres: scene
                .spheres
                .iter()
                .map(|s| GpuSphere {
                    center: f32x3(s.center),
                    radius: s.radius as f32,
                    material: s.material,
                    _padding: [0; 3],
                })
                .collect(),
            triangles: scene
                .triangles
                .iter()
                .map(|t| {
                    let [a, b, c] = t.vertices.map(f32x3);
                    let [normal_a, normal_b, normal_c] = t.normals.map_or([[0.0; 3]; 3], |ns| ns.map(f32x3));
                    GpuTriangle {
                        a,
                        material: t.material,
                        b,
                        _padding0: 0,
                        c,
                        _padding1: 0,
                        normal_a,
                        _padding2: 0,
                        normal_b,
                        _padding3: 0,
                        normal_c,
                        _padding4: 0,
                    }
                })
                .collect(),
            materials: scene.materials.iter().map(GpuMaterial::from_material).collect(),
            lights: scene
                .lights
                .iter()
                .map(|l| {
                    let (vector, kind) = match l.kind {
                        LightKind::Point { position } => (position, LIGHT_POINT),
                        LightKind::Directional { direction } => (direction, LIGHT_DIRECTIONAL),
                    };
                    GpuLight {
                        vector: f32x3(vector),
                        kind,
                        radiance: f32x3(l.color * l.intensity),
                        _padding: 0,
                    }
                })
                .collect(),
            shapes: scene.shapes.iter().map(GpuShape::from_shape).collect(),
            background: f32x3(scene.background),
            ambient: f32x3(scene.ambient),
        }
    }

    /// The uniforms for one frame of this scene, whose tree is `bvh` (`None`: a shader
    /// that traces no scene).
    pub fn frame_uniforms(&self, frame: &FrameParams, bvh: Option<&GpuBvh>) -> FrameUniforms {
        let b = &frame.basis;
        FrameUniforms {
            eye: f32x3(b.e),
            sphere_count: self.spheres.len() as u32,
            u: f32x3(b.u),
            triangle_count: self.triangles.len() as u32,
            v: f32x3(b.v),
            light_count: self.lights.len() as u32,
            w: f32x3(b.w),
            film_distance: frame.film.distance as f32,
            background: self.background,
            film_width: frame.film.width as f32,
            ambient: self.ambient,
            film_height: frame.film.height as f32,
            resolution: [frame.resolution[0] as f32, frame.resolution[1] as f32],
            time: frame.time,
            frame_index: frame.frame_index,
            mouse: frame.mouse,
            mouse_buttons: frame.mouse_buttons,
            accumulated: frame.accumulated,
            aperture: frame.lens.aperture as f32,
            focus: frame.lens.focus.unwrap_or(1.0) as f32,
            date: frame.date,
            surface: frame.surface,
            clicks: frame.clicks,
            time_delta: frame.time_delta,
            shape_count: self.shapes.len() as u32,
            free_shape_first: bvh.map_or(0, |t| t.primitives.len() as u32),
            free_shape_count: bvh.map_or(0, |t| t.free_shapes.len() as u32),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tree's size counts what is uploaded: every node (32 bytes) and every word of
    /// the primitive list, the free shapes' too.
    #[test]
    fn a_trees_bytes_are_what_it_uploads() {
        let bvh = GpuBvh {
            nodes: vec![GpuBvhNode::zeroed(); 3],
            primitives: vec![0, 1, 2],
            free_shapes: vec![7, 8],
            depth: 1,
            build_time: std::time::Duration::ZERO,
        };
        assert_eq!(size_of::<GpuBvhNode>(), 32);
        assert_eq!(bvh.bytes(), 3 * 32 + bvh.gpu_primitives().len() * 4);
        assert_eq!(bvh.bytes(), 3 * 32 + 5 * 4);
    }
}
