//! The reference's Whitted ray tree, the twin of the shader's (docs/design.md §7):
//! reflection and refraction directions, the Fresnel weights, and `trace` with its
//! `children` and `bounces`, in the shader's order.

#![allow(clippy::neg_cmp_op_on_partial_ord)]

use glam::DVec3;

use super::inspect_log::{self, RayKind};
use super::{Frame, Hit, HitKind, NO_HIT, Surface, closest_hit, direct_light, offset_origin, surface_at};
use crate::accuracy::{Fresnel, MAX_DEPTH};
use crate::camera::Ray;
use crate::scene::{Material, MaterialKind};

/// Twin of `reflect_direction` in the shader.
pub fn reflect_direction(d: DVec3, n: DVec3) -> DVec3 {
    d - 2.0 * d.dot(n) * n
}

/// Twin of the shader's `Refraction`: the refracted unit direction and the cosine of the
/// transmitted angle, or `None` for total internal reflection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Refraction {
    /// Unit direction of the transmitted ray.
    pub direction: DVec3,
    /// Cosine of the transmitted angle.
    pub cos_t: f64,
}

/// Twin of `refract_direction` in the shader: Snell's law for the unit direction `d`
/// at the unit normal `n` facing it, `eta = n_from / n_to`.
pub fn refract_direction(d: DVec3, n: DVec3, eta: f64) -> Option<Refraction> {
    let cos_i = -d.dot(n);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if !(sin2_t < 1.0) {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some(Refraction { direction: (eta * d + (eta * cos_i - cos_t) * n).normalize(), cos_t })
}

/// Twin of `fresnel_reflectance` in the shader.
pub fn fresnel_reflectance(method: Fresnel, cos_i: f64, cos_t: f64, eta: f64) -> f64 {
    match method {
        Fresnel::Exact => fresnel_exact(cos_i, cos_t, eta),
        Fresnel::Schlick => fresnel_schlick(cos_i, cos_t, eta),
    }
}

/// Twin of `fresnel_exact` in the shader: unpolarised dielectric reflectance.
pub fn fresnel_exact(cos_i: f64, cos_t: f64, eta: f64) -> f64 {
    let r_s = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_p = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    0.5 * (r_s * r_s + r_p * r_p)
}

/// Twin of `fresnel_schlick` in the shader: the cosine on the lower index's side.
pub fn fresnel_schlick(cos_i: f64, cos_t: f64, eta: f64) -> f64 {
    let r0 = (eta - 1.0) / (eta + 1.0);
    let cosine = if eta > 1.0 { cos_t } else { cos_i };
    let m = 1.0 - cosine;
    r0 * r0 + (1.0 - r0 * r0) * (m * m * m * m * m)
}

/// Twin of the shader's `Branch`: one ray of the Whitted tree.
#[derive(Clone, Copy)]
struct Branch {
    ray: Ray,
    weight: DVec3,
    depth: u32,
    /// The ray inspector's record of the ray that spawned this one, and its kind.
    parent: Option<usize>,
    kind: RayKind,
}

/// Twin of the shader's `Children`: what a mirror or glass hit spawns.
struct Children {
    next: Branch,
    deferred: Option<Branch>,
}

/// Twin of `children` in the shader.
fn children(
    frame: &Frame,
    branch: &Branch,
    surface: &Surface,
    material: &Material,
    record: Option<usize>,
) -> Children {
    let ray = branch.ray;
    let weight = branch.weight * material.color;
    let depth = branch.depth + 1;
    let n = surface.shading_normal;
    let reflected = Ray {
        origin: offset_origin(frame.accuracy.offset, surface.position, surface.geometric_normal),
        direction: reflect_direction(ray.direction, n),
    };
    let mut reflectance = 1.0;
    let mut refraction = None;
    if material.kind == MaterialKind::Glass {
        let eta = if surface.entering { 1.0 / material.ior } else { material.ior };
        refraction = refract_direction(ray.direction, n, eta);
        if let Some(r) = refraction {
            reflectance = fresnel_reflectance(frame.accuracy.fresnel, -ray.direction.dot(n), r.cos_t, eta);
            inspect_log::fresnel(record, reflectance);
        }
    }
    let parent = record;
    match refraction {
        Some(r) if reflectance < 1.0 => {
            let refracted = Ray {
                origin: offset_origin(frame.accuracy.offset, surface.position, -surface.geometric_normal),
                direction: r.direction,
            };
            Children {
                next: Branch {
                    ray: refracted,
                    weight: weight * (1.0 - reflectance),
                    depth,
                    parent,
                    kind: RayKind::Refracted,
                },
                deferred: (reflectance > 0.0).then_some(Branch {
                    ray: reflected,
                    weight: weight * reflectance,
                    depth,
                    parent,
                    kind: RayKind::Reflected,
                }),
            }
        }
        _ => Children {
            next: Branch { ray: reflected, weight, depth, parent, kind: RayKind::Reflected },
            deferred: None,
        },
    }
}

/// The colour of a camera ray and the hit it found.
pub(super) struct Traced {
    pub(super) color: DVec3,
    pub(super) hit: Hit,
}

/// Twin of `trace` in the shader: the camera ray, then its `bounces`.
pub(super) fn trace(frame: &Frame, camera: &Ray, rays: &mut u64) -> Traced {
    let scene = frame.scene;
    *rays += 1;
    let record = inspect_log::begin(RayKind::Camera, None, 0, camera, DVec3::ONE);
    let hit = closest_hit(frame, camera, 0.0, NO_HIT);
    inspect_log::hit(record, &hit, || super::sphere_discriminant(frame, camera, &hit));
    if hit.kind == HitKind::None {
        inspect_log::contribution(record, scene.background);
        return Traced { color: scene.background, hit };
    }
    let surface = surface_at(frame, camera, &hit);
    inspect_log::surface(record, &surface);
    let material = &scene.materials[surface.material as usize];
    inspect_log::set_current(record);
    let color = material.emission + direct_light(frame, camera, &surface, material, rays);
    inspect_log::contribution(record, color);
    if frame.accuracy.depth == 0 || material.kind == MaterialKind::Diffuse {
        return Traced { color, hit };
    }
    let camera_branch =
        Branch { ray: *camera, weight: DVec3::ONE, depth: 0, parent: None, kind: RayKind::Camera };
    let first = children(frame, &camera_branch, &surface, material, record);
    Traced { color: color + bounces(frame, first, rays), hit }
}

/// Twin of `bounces` in the shader: depth first, the deferred reflections on a stack of
/// at most `MAX_DEPTH` branches (asserted: the shader's fixed array relies on it).
fn bounces(frame: &Frame, first: Children, rays: &mut u64) -> DVec3 {
    let scene = frame.scene;
    let mut stack: Vec<Branch> = first.deferred.into_iter().collect();
    let mut branch = first.next;
    let mut color = DVec3::ZERO;
    let depth_limit = frame.accuracy.depth.min(MAX_DEPTH);
    let max_branches = (2u32 << depth_limit) - 1;
    for _ in 1..max_branches {
        let ray = branch.ray;
        *rays += 1;
        let record = inspect_log::begin(branch.kind, branch.parent, branch.depth, &ray, branch.weight);
        let hit = closest_hit(frame, &ray, 0.0, NO_HIT);
        inspect_log::hit(record, &hit, || super::sphere_discriminant(frame, &ray, &hit));
        let mut followed = false;
        if hit.kind == HitKind::None {
            color += branch.weight * scene.background;
            inspect_log::contribution(record, branch.weight * scene.background);
        } else {
            let surface = surface_at(frame, &ray, &hit);
            inspect_log::surface(record, &surface);
            let material = &scene.materials[surface.material as usize];
            inspect_log::set_current(record);
            let gathered =
                branch.weight * (material.emission + direct_light(frame, &ray, &surface, material, rays));
            inspect_log::contribution(record, gathered);
            color += gathered;
            if branch.depth < depth_limit && material.kind != MaterialKind::Diffuse {
                let spawned = children(frame, &branch, &surface, material, record);
                if let Some(deferred) = spawned.deferred {
                    stack.push(deferred);
                    assert!(
                        stack.len() <= MAX_DEPTH as usize,
                        "the deferred branches outgrew the shader's stack"
                    );
                }
                branch = spawned.next;
                followed = true;
            }
        }
        if !followed {
            match stack.pop() {
                Some(deferred) => branch = deferred,
                None => break,
            }
        }
    }
    color
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, what: &str) {
        assert!((a - b).abs() < 1e-12, "{what}: {a} vs {b}");
    }

    #[test]
    fn reflection_mirrors_the_direction_about_the_normal() {
        let d = DVec3::new(1.0, -1.0, 0.0).normalize();
        let r = reflect_direction(d, DVec3::Y);
        assert!((r - DVec3::new(1.0, 1.0, 0.0).normalize()).length() < 1e-15, "{r:?}");
        assert_eq!(reflect_direction(-DVec3::Y, DVec3::Y), DVec3::Y);
    }

    /// Snell's law in its own form, `sin t = eta sin i`, in the plane of incidence.
    #[test]
    fn refraction_obeys_snells_law_and_stops_at_the_critical_angle() {
        for (angle, eta) in [(0.3f64, 1.0 / 1.5), (0.7, 1.0 / 1.33), (0.2, 1.5), (0.0, 1.5), (0.6, 1.0)] {
            let d = DVec3::new(angle.sin(), -angle.cos(), 0.0);
            let refraction = refract_direction(d, DVec3::Y, eta).unwrap();
            let t = refraction.direction;
            close(t.length(), 1.0, "unit");
            close(t.x, eta * angle.sin(), "sin t = eta sin i");
            assert!(t.y < 0.0 && t.z == 0.0, "onwards, in the plane: {t:?}");
            close(refraction.cos_t, -t.y, "cos t");
        }
        // sin i = 0.7 from glass: sin t = 1.05, beyond the critical angle.
        let steep = DVec3::new(0.7, -(1.0f64 - 0.49).sqrt(), 0.0);
        assert_eq!(refract_direction(steep, DVec3::Y, 1.5), None);
        let grazing = DVec3::new(1.0, 0.0, 0.0);
        assert_eq!(refract_direction(grazing, DVec3::Y, 1.0 / 1.5).map(|r| r.cos_t > 0.0), Some(true));
    }

    /// The Fresnel equations in their sine and tangent form (Born & Wolf), which shares
    /// no code with `fresnel_exact`'s cosine form.
    #[test]
    fn exact_fresnel_agrees_with_the_sine_and_tangent_forms() {
        for (theta_i, n1, n2) in [(0.3f64, 1.0, 1.5), (0.785, 1.0, 1.5), (1.2, 1.0, 1.33), (0.5, 1.5, 1.0)] {
            let theta_t = (n1 / n2 * theta_i.sin()).asin();
            let r_s = ((theta_i - theta_t).sin() / (theta_i + theta_t).sin()).powi(2);
            let r_p = ((theta_i - theta_t).tan() / (theta_i + theta_t).tan()).powi(2);
            let got = fresnel_exact(theta_i.cos(), theta_t.cos(), n1 / n2);
            close(got, 0.5 * (r_s + r_p), "unpolarised mean");
            close(
                fresnel_reflectance(Fresnel::Exact, theta_i.cos(), theta_t.cos(), n1 / n2),
                got,
                "dispatch",
            );
        }
        close(fresnel_exact(1.0, 1.0, 1.0 / 1.5), 0.04, "normal incidence: ((n1 - n2) / (n1 + n2))^2");
        close(fresnel_exact(1.0, 1.0, 1.0), 0.0, "matched indices");
        close(fresnel_exact(0.0, 0.9, 1.0 / 1.5), 1.0, "grazing");
    }

    #[test]
    fn schlick_takes_the_cosine_on_the_lower_index_side() {
        let r0 = 0.04;
        let from_air = fresnel_schlick(0.9, 0.5, 1.0 / 1.5);
        close(from_air, r0 + (1.0 - r0) * 0.1f64.powi(5), "from air: cos i");
        let from_glass = fresnel_schlick(0.9, 0.5, 1.5);
        close(from_glass, r0 + (1.0 - r0) * 0.5f64.powi(5), "from glass: cos t");
        close(fresnel_reflectance(Fresnel::Schlick, 0.9, 0.5, 1.5), from_glass, "dispatch");
        close(fresnel_schlick(1.0, 1.0, 1.0), 0.0, "matched, head on");
        close(fresnel_schlick(0.0, 0.0, 1.0 / 1.5), 1.0, "grazing");
    }

    /// Glass splits a ray by the Fresnel reflectance into a refracted branch (followed
    /// next) and a reflected one (deferred), each one level deeper and tinted; the index
    /// ratio is 1 / ior going in and ior coming out; past the critical angle all of it
    /// reflects. A mirror reflects all of it.
    #[test]
    fn glass_splits_a_ray_by_its_reflectance_and_a_mirror_reflects_it_whole() {
        let scene = crate::loader::from_toml("[camera]\nfrom = [0, 0, 10]\nto = [0, 0, 0]\n", "glass.toml")
            .unwrap_or_else(|e| panic!("{e}"));
        let frame = crate::reference::Frame::for_rays(&scene).unwrap();
        let tint = DVec3::new(0.9, 0.8, 0.7);
        let glass = Material::glass(1.5, tint);
        let at = |angle: f64| Branch {
            ray: Ray { origin: DVec3::Y, direction: DVec3::new(angle.sin(), -angle.cos(), 0.0) },
            weight: DVec3::splat(0.5),
            depth: 2,
            parent: None,
            kind: RayKind::Camera,
        };
        let surface = |entering| Surface {
            position: DVec3::ZERO,
            geometric_normal: DVec3::Y,
            shading_normal: DVec3::Y,
            entering,
            material: 0,
        };
        let weight = 0.5 * tint;
        let reflected = |angle: f64| DVec3::new(angle.sin(), angle.cos(), 0.0);
        for (entering, eta) in [(true, 1.0 / 1.5), (false, 1.5)] {
            let angle = 0.4;
            let split = children(&frame, &at(angle), &surface(entering), &glass, None);
            let refracted = split.next.ray.direction;
            close(refracted.x, eta * angle.sin(), "Snell: sin t = eta sin i");
            let r = fresnel_reflectance(frame.accuracy.fresnel, angle.cos(), -refracted.y, eta);
            assert!(r > 0.0 && r < 1.0, "{r}");
            let deferred = split.deferred.expect("a reflected branch");
            assert!((split.next.weight - weight * (1.0 - r)).abs().max_element() < 1e-12, "refracted weight");
            assert!((deferred.weight - weight * r).abs().max_element() < 1e-12, "reflected weight");
            assert!((deferred.ray.direction - reflected(angle)).length() < 1e-12, "reflected direction");
            assert_eq!((split.next.depth, deferred.depth), (3, 3), "one level deeper");
        }
        // From inside at 0.9 rad: sin t = 1.5 sin 0.9 > 1.
        let total = children(&frame, &at(0.9), &surface(false), &glass, None);
        assert!(total.deferred.is_none(), "one branch");
        assert!((total.next.ray.direction - reflected(0.9)).length() < 1e-12, "reflected");
        assert_eq!((total.next.weight, total.next.depth), (weight, 3), "all of it");
        let mirror = Material { kind: MaterialKind::Mirror, ..Material::diffuse(tint) };
        let whole = children(&frame, &at(0.4), &surface(true), &mirror, None);
        assert!(whole.deferred.is_none() && (whole.next.ray.direction - reflected(0.4)).length() < 1e-12);
        assert_eq!((whole.next.weight, whole.next.depth), (weight, 3), "mirror");
    }
}
