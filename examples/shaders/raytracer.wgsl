// A small ray tracer written against the shader contract: the scene's spheres and
// materials from the storage buffers, the camera from `frame` through `camera_ray`,
// Lambert and shadows from the scene's lights, and the materials' mirrors and glass
// followed along one path of up to `bounces` bounces (glass takes the refracted ray and
// adds Schlick's share of the sky in the reflected direction: cheaper than the built-in
// tracer's full tree, and not the same image). Run it on the Whitted scene:
//
//     raysandbox --shader examples/shaders/raytracer.wgsl examples/scenes/whitted.toml
//
// It draws spheres only (the floor of whitted.toml is triangles: it sees the sky there).

#include "lib/sky.wgsl"

struct Params {
    bounces: u32,       // @range 0 8 @default 4
}
@group(2) @binding(0) var<uniform> params: Params;

const FAR: f32 = 3.0e38;

// Nearest sphere hit: (t, index), t = FAR for a miss. The stable form of the quadratic
// (Ray Tracing Gems ch. 7): the discriminant from the perpendicular vector.
fn hit_spheres(ray: Ray, t_min: f32) -> vec2<f32> {
    var best = vec2<f32>(FAR, 0.0);
    for (var i = 0u; i < frame.sphere_count; i += 1u) {
        let s = spheres[i];
        let f = ray.origin - s.center;
        let b = dot(f, ray.direction);
        let perpendicular = f - b * ray.direction;
        let discriminant = s.radius * s.radius - dot(perpendicular, perpendicular);
        if discriminant > 0.0 {
            let c = dot(f, f) - s.radius * s.radius;
            let q = -b - sign(b) * sqrt(discriminant);
            let t0 = min(c / q, q);
            let t1 = max(c / q, q);
            let t = select(t1, t0, t0 > t_min);
            if t > t_min && t < best.x {
                best = vec2<f32>(t, f32(i));
            }
        }
    }
    return best;
}

// Lambert with one shadow ray per light; the material's albedo.
fn shade(p: vec3<f32>, n: vec3<f32>, material: Material) -> vec3<f32> {
    var light = frame.ambient;
    for (var i = 0u; i < frame.light_count; i += 1u) {
        var l = -lights[i].vector;
        var radiance = lights[i].radiance;
        if lights[i].kind == LIGHT_POINT {
            let offset = lights[i].vector - p;
            l = normalize(offset);
            radiance /= dot(offset, offset);
        }
        let shadow = hit_spheres(Ray(p + 1e-3 * n, l), 0.0);
        if shadow.x == FAR {
            light += radiance * max(dot(n, l), 0.0);
        }
    }
    return material.color * light + material.emission;
}

fn main_image(pixel: vec2<f32>) -> vec4<f32> {
    var ray = camera_ray(pixel);
    var weight = vec3<f32>(1.0);
    var color = vec3<f32>(0.0);
    for (var bounce = 0u; bounce <= min(params.bounces, 8u); bounce += 1u) {
        let hit = hit_spheres(ray, 0.0);
        if hit.x == FAR {
            color += weight * sky(ray.direction);
            break;
        }
        let s = spheres[u32(hit.y)];
        let material = materials[s.material];
        let p = ray.origin + hit.x * ray.direction;
        let outward = normalize(p - s.center);
        let entering = dot(outward, ray.direction) < 0.0;
        let n = select(-outward, outward, entering);
        if material.kind == MATERIAL_DIFFUSE {
            color += weight * shade(p, n, material);
            break;
        }
        if bounce == params.bounces {
            break; // Out of bounces: what the mirror or glass would show is black.
        }
        weight *= material.color;
        let mirrored = reflect(ray.direction, n);
        if material.kind == MATERIAL_MIRROR {
            ray = Ray(p + 1e-3 * n, mirrored);
            continue;
        }
        // Glass: WGSL's refract() gives a zero vector on total internal reflection.
        let eta = select(material.ior, 1.0 / material.ior, entering);
        let refracted = refract(ray.direction, n, eta);
        if dot(refracted, refracted) == 0.0 {
            ray = Ray(p + 1e-3 * n, mirrored);
            continue;
        }
        let r0 = (1.0 - eta) / (1.0 + eta);
        let cosine = select(-dot(ray.direction, n), dot(refracted, -n), eta > 1.0);
        let m = 1.0 - cosine;
        let fresnel = r0 * r0 + (1.0 - r0 * r0) * (m * m * m * m * m);
        color += weight * fresnel * sky(mirrored);
        weight *= 1.0 - fresnel;
        ray = Ray(p - 1e-3 * n, refracted);
    }
    return vec4<f32>(color, 1.0);
}
