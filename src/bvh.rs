//! The bounding volume hierarchy over a scene's spheres, triangles and bounded shapes
//! together (docs/design.md §9): built on the CPU with binned SAH, flattened into an array of
//! nodes in depth-first order, and traversed both by the shader (`closest_hit_bvh`,
//! `occluded_bvh` in shaders/intersect.wgsl) and by the f64 reference
//! (src/reference/traversal.rs), so that a BVH bug shows up as a GPU-against-reference
//! difference.
//!
//! Layout: node `i` is a leaf when `count > 0` (its primitives are
//! `primitives[first..first + count]`), else an interior node whose left child is `i + 1`
//! and whose right child is `left_or_first`. A primitive is a sphere index, a triangle
//! index with [`TRIANGLE_BIT`] set, or a shape index with [`SHAPE_BIT`] set. A shape
//! without a box (an endless plane, an unclipped quadric) stays outside the tree, in
//! [`Bvh::free_shapes`], and every ray tests it after the walk. The tree is at most
//! [`MAX_TREE_DEPTH`] deep, which bounds the shader's traversal stack.

use std::time::{Duration, Instant};

use glam::DVec3;

use crate::scene::{Scene, Shape, Sphere, Triangle};

/// Set in a primitive reference that names a triangle; clear for a sphere or a shape.
pub const TRIANGLE_BIT: u32 = 1 << 31;

/// Set in a primitive reference that names a plane, quadric, torus or implicit (a
/// shape); clear for a sphere or a triangle.
pub const SHAPE_BIT: u32 = 1 << 30;

/// The deepest a node may be (the root is depth 0): the shader's `BVH_STACK_SIZE`. A
/// traversal holds at most one deferred node per level above the current one.
pub const MAX_TREE_DEPTH: u32 = 32;

/// The most primitives in a leaf.
pub const MAX_LEAF_SIZE: usize = 4;

/// SAH bins per axis.
const BINS: usize = 16;

/// The cost of visiting a node relative to intersecting one primitive, in the SAH.
/// Measured on lavapipe (`raysandbox bench scale`): 1 gave the fastest frames among 0.5,
/// 1 and 2 on the 100k-triangle torus.
const TRAVERSAL_COST: f64 = 1.0;

/// An axis-aligned box; empty when `min > max` on some axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Smallest corner.
    pub min: DVec3,
    /// Largest corner.
    pub max: DVec3,
}

impl Aabb {
    /// The box that contains nothing: the identity of [`Aabb::union`].
    pub const EMPTY: Aabb = Aabb { min: DVec3::splat(f64::INFINITY), max: DVec3::splat(f64::NEG_INFINITY) };

    /// The smallest box containing both.
    pub fn union(self, other: Aabb) -> Aabb {
        Aabb { min: self.min.min(other.min), max: self.max.max(other.max) }
    }

    /// The box grown to contain `p`.
    pub fn with(self, p: DVec3) -> Aabb {
        Aabb { min: self.min.min(p), max: self.max.max(p) }
    }

    /// Half the surface area (what the SAH compares); 0 for an empty or flat box.
    pub fn half_area(self) -> f64 {
        let e = (self.max - self.min).max(DVec3::ZERO);
        e.x * e.y + e.y * e.z + e.z * e.x
    }

    /// The centre.
    pub fn center(self) -> DVec3 {
        0.5 * (self.min + self.max)
    }

    /// Whether `p` is inside or on the box.
    pub fn contains(self, p: DVec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }
}

/// The box of a sphere.
pub fn sphere_bounds(sphere: &Sphere) -> Aabb {
    Aabb { min: sphere.center - sphere.radius, max: sphere.center + sphere.radius }
}

/// The box of a triangle.
pub fn triangle_bounds(triangle: &Triangle) -> Aabb {
    let [a, b, c] = triangle.vertices;
    Aabb::EMPTY.with(a).with(b).with(c)
}

/// The box a shape takes into the tree, or `None` for one that stays outside it: its
/// world box ([`Shape::world_bounds`]) grown by a margin that covers the f32 rounding of
/// the GPU's placement (the shader works in the shape's own coordinates, moved and
/// turned in f32: a few units of f32's epsilon of the coordinates involved), so that a
/// point the GPU finds on the shape is never outside the box. A box with a coordinate
/// past f32's range stays outside too: the GPU's box could not hold it.
pub fn shape_bounds(shape: &Shape) -> Option<Aabb> {
    let [min, max] = shape.world_bounds()?;
    let scale = min.abs().max(max.abs()).max_element() + (max - min).max_element();
    let margin = 16.0 * f64::from(f32::EPSILON) * scale;
    let bounds = Aabb { min: min - margin, max: max + margin };
    let in_range = |v: DVec3| v.abs().max_element() < f64::from(f32::MAX) / 2.0;
    (in_range(bounds.min) && in_range(bounds.max)).then_some(bounds)
}

/// One node of the flattened tree (module docs for the layout).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BvhNode {
    /// Contains every primitive below the node.
    pub bounds: Aabb,
    /// A leaf's first primitive, or an interior node's right child.
    pub left_or_first: u32,
    /// A leaf's primitive count; 0 for an interior node.
    pub count: u32,
}

/// A built hierarchy.
#[derive(Clone, Debug, PartialEq)]
pub struct Bvh {
    /// Depth-first: the root first, every left child right after its parent. Empty for a
    /// scene without objects.
    pub nodes: Vec<BvhNode>,
    /// Primitive references, leaf by leaf.
    pub primitives: Vec<u32>,
    /// The shapes without a box ([`shape_bounds`]), in the scene's order: not in the
    /// tree, tested by every ray after the walk.
    pub free_shapes: Vec<u32>,
    /// The deepest node's depth.
    pub depth: u32,
    /// How long [`Bvh::build`] took.
    pub build_time: Duration,
}

/// A primitive while the tree is built.
#[derive(Clone, Copy)]
struct Item {
    bounds: Aabb,
    centroid: DVec3,
    reference: u32,
}

impl Bvh {
    /// The tree over the scene's spheres, triangles and bounded shapes.
    pub fn of(scene: &Scene) -> Bvh {
        Bvh::build(&scene.spheres, &scene.triangles, &scene.shapes)
    }

    /// Builds the tree over `spheres`, `triangles` and those `shapes` that have a box
    /// (binned SAH over all three axes, object median where the SAH cannot split or the
    /// depth bound requires it). Deterministic: the same scene always gives the same tree.
    pub fn build(spheres: &[Sphere], triangles: &[Triangle], shapes: &[Shape]) -> Bvh {
        let start = Instant::now();
        let item = |bounds: Aabb, reference: u32| Item { bounds, centroid: bounds.center(), reference };
        let shape_boxes: Vec<Option<Aabb>> = shapes.iter().map(shape_bounds).collect();
        let mut items: Vec<Item> = spheres
            .iter()
            .enumerate()
            .map(|(i, s)| item(sphere_bounds(s), i as u32))
            .chain(
                triangles.iter().enumerate().map(|(i, t)| item(triangle_bounds(t), i as u32 | TRIANGLE_BIT)),
            )
            .chain(
                shape_boxes.iter().enumerate().filter_map(|(i, b)| Some(item((*b)?, i as u32 | SHAPE_BIT))),
            )
            .collect();
        let mut builder =
            Builder { nodes: Vec::with_capacity(2 * items.len() / MAX_LEAF_SIZE + 1), depth: 0 };
        if !items.is_empty() {
            builder.node(&mut items, 0, 0);
        }
        Bvh {
            nodes: builder.nodes,
            primitives: items.iter().map(|i| i.reference).collect(),
            free_shapes: (0..shapes.len() as u32).filter(|&i| shape_boxes[i as usize].is_none()).collect(),
            depth: builder.depth,
            build_time: start.elapsed(),
        }
    }

    /// Number of leaves.
    pub fn leaf_count(&self) -> usize {
        self.nodes.iter().filter(|n| n.count > 0).count()
    }
}

struct Builder {
    nodes: Vec<BvhNode>,
    depth: u32,
}

/// `ceil(log2(n))` for `n >= 1`.
fn ceil_log2(n: usize) -> u32 {
    usize::BITS - (n.max(1) - 1).leading_zeros()
}

/// The best SAH split of `items` found by binning: (axis, bin boundary, cost), where
/// the cost counts primitive tests per unit of the parent's area.
fn best_split(items: &[Item], centroids: Aabb) -> Option<(usize, usize, f64)> {
    let mut best: Option<(usize, usize, f64)> = None;
    let extent = centroids.max - centroids.min;
    for axis in 0..3 {
        if !(extent[axis] > 0.0) {
            continue;
        }
        let scale = BINS as f64 / extent[axis];
        let mut bins = [(Aabb::EMPTY, 0usize); BINS];
        for item in items {
            let b = bin_of(item.centroid[axis], centroids.min[axis], scale);
            bins[b].0 = bins[b].0.union(item.bounds);
            bins[b].1 += 1;
        }
        // Sweep from the right for the right-hand areas, then from the left.
        let mut right_area = [0.0; BINS];
        let mut right_count = [0usize; BINS];
        let (mut bounds, mut count) = (Aabb::EMPTY, 0);
        for b in (1..BINS).rev() {
            bounds = bounds.union(bins[b].0);
            count += bins[b].1;
            right_area[b] = bounds.half_area();
            right_count[b] = count;
        }
        let (mut bounds, mut count) = (Aabb::EMPTY, 0);
        for split in 1..BINS {
            bounds = bounds.union(bins[split - 1].0);
            count += bins[split - 1].1;
            if count == 0 || right_count[split] == 0 {
                continue;
            }
            let cost = bounds.half_area() * count as f64 + right_area[split] * right_count[split] as f64;
            if best.is_none_or(|(_, _, c)| cost < c) {
                best = Some((axis, split, cost));
            }
        }
    }
    best
}

fn bin_of(x: f64, min: f64, scale: f64) -> usize {
    (((x - min) * scale) as usize).min(BINS - 1)
}

impl Builder {
    /// Builds the subtree over `items` (the primitives from `offset` on) at `depth`.
    fn node(&mut self, items: &mut [Item], offset: usize, depth: u32) {
        self.depth = self.depth.max(depth);
        let index = self.nodes.len();
        let bounds = items.iter().fold(Aabb::EMPTY, |b, i| b.union(i.bounds));
        self.nodes.push(BvhNode { bounds, left_or_first: offset as u32, count: items.len() as u32 });
        let n = items.len();
        if n == 1 {
            return;
        }
        let centroids = items.iter().fold(Aabb::EMPTY, |b, i| b.with(i.centroid));
        // Object medians from here on still end within MAX_TREE_DEPTH; below this depth
        // they must (an unbalanced SAH split could otherwise go on).
        let sah_allowed = depth + ceil_log2(n) < MAX_TREE_DEPTH;
        let split = if sah_allowed { best_split(items, centroids) } else { None };
        let leaf_cost = n as f64;
        let mid = match split {
            Some((axis, boundary, cost)) => {
                let area = bounds.half_area();
                let split_cost = if area > 0.0 { TRAVERSAL_COST + cost / area } else { f64::INFINITY };
                if n <= MAX_LEAF_SIZE && leaf_cost <= split_cost {
                    return;
                }
                let scale = BINS as f64 / (centroids.max[axis] - centroids.min[axis]);
                partition(items, |i| bin_of(i.centroid[axis], centroids.min[axis], scale) < boundary)
            }
            None if n <= MAX_LEAF_SIZE => return,
            None => {
                // Centroids all equal (or the depth bound): halve by position along the
                // widest centroid axis.
                let axis = widest_axis(centroids.max - centroids.min);
                let mid = n / 2;
                items.select_nth_unstable_by(mid, |a, b| a.centroid[axis].total_cmp(&b.centroid[axis]));
                mid
            }
        };
        self.nodes[index].count = 0;
        let (left, right) = items.split_at_mut(mid);
        self.node(left, offset, depth + 1);
        self.nodes[index].left_or_first = self.nodes.len() as u32;
        self.node(right, offset + mid, depth + 1);
    }
}

/// The axis of `extent`'s largest component, the first of equals.
fn widest_axis(extent: DVec3) -> usize {
    if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    }
}

/// Moves the items for which `left` holds to the front; returns how many there are.
fn partition(items: &mut [Item], left: impl Fn(&Item) -> bool) -> usize {
    let mut first_right = 0;
    for k in 0..items.len() {
        if left(&items[k]) {
            items.swap(first_right, k);
            first_right += 1;
        }
    }
    first_right
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::icosphere;

    fn check_invariants(bvh: &Bvh, primitive_count: usize) {
        let mut seen = vec![0u32; primitive_count];
        for &p in &bvh.primitives {
            let i = (p & !TRIANGLE_BIT) as usize;
            seen[i.min(primitive_count - 1)] += 1;
        }
        assert_eq!(bvh.primitives.len(), primitive_count);
        // Every node's box contains its children's; every leaf's box its primitives'.
        fn walk(bvh: &Bvh, i: usize, depth: u32) -> (usize, u32) {
            let node = bvh.nodes[i];
            assert!(depth <= MAX_TREE_DEPTH);
            if node.count > 0 {
                assert!(node.count as usize <= MAX_LEAF_SIZE, "leaf {i} holds {}", node.count);
                return (node.count as usize, depth);
            }
            let (l, r) = (i + 1, node.left_or_first as usize);
            assert!(r > l, "the shader ends a walk at a right child that is not after its parent");
            for c in [l, r] {
                let child = bvh.nodes[c].bounds;
                assert_eq!(node.bounds.union(child), node.bounds, "child {c} outside node {i}");
            }
            let (nl, dl) = walk(bvh, l, depth + 1);
            let (nr, dr) = walk(bvh, r, depth + 1);
            (nl + nr, dl.max(dr))
        }
        let (count, depth) = walk(bvh, 0, 0);
        assert_eq!(count, primitive_count);
        assert_eq!(depth, bvh.depth);
    }

    #[test]
    fn an_icosphere_gives_a_valid_shallow_tree() {
        let triangles = icosphere(4, 0);
        let bvh = Bvh::build(&[], &triangles, &[]);
        check_invariants(&bvh, triangles.len());
        let mut references: Vec<u32> = bvh.primitives.clone();
        references.sort_unstable();
        assert_eq!(references, (0..triangles.len() as u32).map(|i| i | TRIANGLE_BIT).collect::<Vec<_>>());
        assert!(bvh.depth <= 16, "5120 triangles, depth {}", bvh.depth);
        for node in bvh.nodes.iter().filter(|n| n.count > 0) {
            assert!(node.count as usize <= MAX_LEAF_SIZE);
            for &p in &bvh.primitives[node.left_or_first as usize..][..node.count as usize] {
                let b = triangle_bounds(&triangles[(p & !TRIANGLE_BIT) as usize]);
                assert_eq!(node.bounds.union(b), node.bounds);
            }
        }
    }

    #[test]
    fn identical_primitives_still_make_a_bounded_tree() {
        let t = icosphere(0, 0)[0];
        let triangles = vec![t; 1000];
        let bvh = Bvh::build(&[], &triangles, &[]);
        check_invariants(&bvh, 1000);
        assert!(bvh.depth <= ceil_log2(1000), "object medians halve: depth {}", bvh.depth);
    }

    #[test]
    fn the_depth_bound_holds_for_a_pathological_sah_input() {
        // Spheres at 2^k: every SAH split peels off the largest one, a list, not a tree.
        let spheres: Vec<Sphere> = (0..200)
            .map(|k| Sphere {
                center: DVec3::splat(1.5f64.powi(k)),
                radius: 0.5 * 1.5f64.powi(k),
                material: 0,
            })
            .collect();
        let bvh = Bvh::build(&spheres, &[], &[]);
        check_invariants(&bvh, spheres.len());
        assert!(bvh.depth <= MAX_TREE_DEPTH);
    }

    #[test]
    fn empty_and_single_scenes() {
        let empty = Bvh::build(&[], &[], &[]);
        assert!(empty.nodes.is_empty() && empty.primitives.is_empty());
        let one = Bvh::build(&[Sphere { center: DVec3::ZERO, radius: 1.0, material: 0 }], &[], &[]);
        assert_eq!(one.nodes.len(), 1);
        assert_eq!((one.nodes[0].count, one.primitives[0]), (1, 0));
        assert_eq!(one.nodes[0].bounds, Aabb { min: DVec3::splat(-1.0), max: DVec3::splat(1.0) });
    }

    #[test]
    fn a_box_has_its_half_area_centre_and_inside() {
        let b = Aabb { min: DVec3::new(1.0, 2.0, 3.0), max: DVec3::new(2.0, 4.0, 6.0) };
        assert_eq!(b.half_area(), 1.0 * 2.0 + 2.0 * 3.0 + 3.0 * 1.0);
        assert_eq!(Aabb::EMPTY.half_area(), 0.0);
        assert_eq!(b.center(), DVec3::new(1.5, 3.0, 4.5));
        assert!(b.contains(b.min) && b.contains(b.max) && b.contains(b.center()));
        for axis in 0..3 {
            let mut outside = b.center();
            outside[axis] = b.max[axis] + 0.5;
            assert!(!b.contains(outside), "past the max on axis {axis}");
            outside[axis] = b.min[axis] - 0.5;
            assert!(!b.contains(outside), "before the min on axis {axis}");
        }
    }

    fn sphere_at(x: f64) -> Sphere {
        Sphere { center: DVec3::new(x, 0.0, 0.0), radius: 0.5, material: 0 }
    }

    /// Two spheres near the origin and three near x = 10, in a row: the SAH splits the
    /// row in the gap (the first bin boundary past the two: the centroids' extent of
    /// 10.4 in 16 bins puts them in bin 0 and the three in bin 15), at the cost of each
    /// side's half area times its count.
    #[test]
    fn the_sah_splits_in_the_gap_at_the_cost_of_both_sides() {
        let spheres: Vec<Sphere> = [0.0, 0.2, 10.0, 10.2, 10.4].map(sphere_at).to_vec();
        let items = items_of(&spheres);
        let centroids = items.iter().fold(Aabb::EMPTY, |b, i| b.with(i.centroid));
        let near = sphere_bounds(&spheres[0]).union(sphere_bounds(&spheres[1]));
        let far = sphere_bounds(&spheres[2]).union(sphere_bounds(&spheres[4]));
        let cost = near.half_area() * 2.0 + far.half_area() * 3.0;
        let (axis, boundary, got) = best_split(&items, centroids).expect("a split");
        assert_eq!((axis, boundary), (0, 1));
        assert!((got - cost).abs() < 1e-9 * cost, "{got} vs {cost}");
        // The built tree: the root's children are the two groups.
        let bvh = Bvh::build(&spheres, &[], &[]);
        check_invariants(&bvh, spheres.len());
        let root = bvh.nodes[0];
        let children = [bvh.nodes[1].bounds, bvh.nodes[root.left_or_first as usize].bounds];
        assert!(children.contains(&near) && children.contains(&far), "{children:?}");
    }

    /// One sphere apart from five: the SAH peels it off where the object median would
    /// split three and three. Every tree has one leaf more than interior nodes.
    #[test]
    fn the_sah_isolates_an_outlier_and_a_binary_tree_has_one_more_leaf_than_inner_nodes() {
        let spheres: Vec<Sphere> = [0.0, 10.0, 10.1, 10.2, 10.3, 10.4].map(sphere_at).to_vec();
        let bvh = Bvh::build(&spheres, &[], &[]);
        check_invariants(&bvh, spheres.len());
        let root = bvh.nodes[0];
        let (left, right) = (bvh.nodes[1], bvh.nodes[root.left_or_first as usize]);
        assert!(
            [left, right].iter().any(|n| n.count == 1 && n.bounds == sphere_bounds(&spheres[0])),
            "{bvh:?}"
        );
        let inner = bvh.nodes.iter().filter(|n| n.count == 0).count();
        assert_eq!(bvh.leaf_count(), inner + 1);
        assert!(bvh.leaf_count() >= 2);
        assert_eq!(Bvh::build(&spheres[..1], &[], &[]).leaf_count(), 1);
    }

    /// A few primitives stay one leaf unless a split pays for its extra node visit:
    /// four overlapping spheres stay together (each half's box is nearly the whole
    /// box), two far pairs split (each half's box is a sliver of the whole), and three
    /// identical spheres, which no split separates, stay a leaf too.
    #[test]
    fn a_small_node_splits_only_where_the_sah_says_it_pays() {
        let overlapping = Bvh::build(&[0.0, 0.1, 0.2, 0.3].map(sphere_at), &[], &[]);
        assert_eq!((overlapping.nodes.len(), overlapping.nodes[0].count), (1, 4), "{overlapping:?}");
        let pairs = Bvh::build(&[0.0, 0.2, 10.0, 10.2].map(sphere_at), &[], &[]);
        check_invariants(&pairs, 4);
        assert_eq!(pairs.nodes.len(), 3, "{pairs:?}");
        assert_eq!((pairs.nodes[0].count, pairs.nodes[1].count, pairs.nodes[2].count), (0, 2, 2));
        let identical = Bvh::build(&[1.0, 1.0, 1.0].map(sphere_at), &[], &[]);
        assert_eq!((identical.nodes.len(), identical.nodes[0].count), (1, 3), "{identical:?}");
    }

    fn items_of(spheres: &[Sphere]) -> Vec<Item> {
        let item = |(i, s): (usize, &Sphere)| Item {
            bounds: sphere_bounds(s),
            centroid: s.center,
            reference: i as u32,
        };
        spheres.iter().enumerate().map(item).collect()
    }

    /// Sixteen spheres of diameter 1 in a row from x = 100: 16 bins over the centroids' extent
    /// of 15 put sphere k in bin k (the last in bin 15), and the cheapest split is the
    /// middle, boundary 8: k spheres on the left cost (2k + 1) k, the rest likewise, and
    /// 8 + 8 gives 272 against 276 for 7 + 9.
    #[test]
    fn the_sah_bins_by_position_from_the_lowest_centroid() {
        let spheres: Vec<Sphere> = (0..16).map(|k| sphere_at(100.0 + f64::from(k))).collect();
        let items = items_of(&spheres);
        let centroids = items.iter().fold(Aabb::EMPTY, |b, i| b.with(i.centroid));
        assert_eq!(best_split(&items, centroids), Some((0, 8, 272.0)));
    }

    /// Degenerate triangles on one line have boxes of no area: no split can pay for
    /// itself, so a few of them stay one leaf.
    #[test]
    fn primitives_without_area_stay_one_leaf() {
        let on_the_line = |x: f64| Triangle {
            vertices: [DVec3::new(x, 0.0, 0.0), DVec3::new(x + 0.5, 0.0, 0.0), DVec3::new(x + 1.0, 0.0, 0.0)],
            normals: None,
            material: 0,
        };
        let bvh = Bvh::build(&[], &[0.0, 3.0, 6.0].map(on_the_line), &[]);
        assert_eq!((bvh.nodes.len(), bvh.nodes[0].count), (1, 3), "{bvh:?}");
    }

    /// Bounded shapes go into the tree beside the spheres, each leaf's box around its
    /// shapes' grown boxes; the endless plane and the endless cylinder stay outside, in
    /// the scene's order.
    #[test]
    fn bounded_shapes_are_tree_primitives_and_endless_ones_stay_free() {
        use crate::scene::shapes::basis_about;
        use crate::scene::{NamedQuadric, PlaneBound, ShapeKind};
        let shape = |kind: ShapeKind, x: f64| Shape {
            kind,
            center: DVec3::new(x, 1.0, -2.0),
            axes: basis_about(DVec3::new(0.3, 1.0, 0.2).normalize()),
            material: 0,
        };
        let shapes = [
            shape(ShapeKind::Plane { bound: PlaneBound::Unbounded }, 0.0),
            shape(ShapeKind::Torus { major: 1.0, minor: 0.25 }, 3.0),
            shape(ShapeKind::Plane { bound: PlaneBound::Disc { radius: 0.5 } }, 6.0),
            shape(NamedQuadric::Cylinder { radius: 1.0, height: None }.surface(), 9.0),
            shape(NamedQuadric::Ellipsoid { radii: [1.0, 2.0, 0.5] }.surface(), 12.0),
            shape(NamedQuadric::Cone { radius: 1.0, height: 2.0 }.surface(), 15.0),
        ];
        let spheres: Vec<Sphere> = (0..6).map(|i| sphere_at(f64::from(i) * 2.5)).collect();
        let bvh = Bvh::build(&spheres, &[], &shapes);
        assert_eq!(bvh.free_shapes, [0, 3]);
        let mut in_tree: Vec<u32> =
            bvh.primitives.iter().filter(|&&p| p & SHAPE_BIT != 0).map(|p| p & !SHAPE_BIT).collect();
        in_tree.sort_unstable();
        assert_eq!(in_tree, [1, 2, 4, 5]);
        assert_eq!(bvh.primitives.len(), spheres.len() + 4);
        for node in bvh.nodes.iter().filter(|n| n.count > 0) {
            for &p in bvh.primitives[node.left_or_first as usize..][..node.count as usize].iter() {
                if p & SHAPE_BIT != 0 {
                    let grown = shape_bounds(&shapes[(p & !SHAPE_BIT) as usize]).unwrap();
                    assert_eq!(node.bounds.union(grown), node.bounds, "shape {p:x} outside its leaf");
                    let [lo, hi] = shapes[(p & !SHAPE_BIT) as usize].world_bounds().unwrap();
                    assert!(grown.min.cmplt(lo).all() && grown.max.cmpgt(hi).all(), "no margin: {grown:?}");
                }
            }
        }
        // Past f32's range the GPU's box could not hold it: free.
        let huge = shape(ShapeKind::Torus { major: 1e39, minor: 1.0 }, 0.0);
        assert_eq!(shape_bounds(&huge), None);
    }

    #[test]
    fn the_widest_axis_is_the_first_of_the_largest() {
        let axes = [
            (1.0, 2.0, 3.0),
            (3.0, 2.0, 1.0),
            (1.0, 3.0, 2.0),
            (2.0, 2.0, 1.0),
            (1.0, 2.0, 2.0),
            (0.0, 0.0, 0.0),
            (2.0, 1.0, 3.0),
        ];
        assert_eq!(axes.map(|(x, y, z)| widest_axis(DVec3::new(x, y, z))), [2, 0, 1, 0, 1, 0, 2]);
    }

    #[test]
    fn ceil_log2_values() {
        assert_eq!([1, 2, 3, 4, 5, 1024, 1025].map(ceil_log2), [0, 1, 2, 2, 3, 10, 11]);
    }
}
