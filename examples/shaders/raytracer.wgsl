// A small ray tracer written against the shader contract: the scene's spheres from the
// storage buffer, the camera from `frame` through `camera_ray`, one light, and a mirror
// bounce. Run it on any scene:
//
//     raysandbox --shader examples/shaders/raytracer.wgsl examples/scenes/spheres.toml

#include "lib/sky.wgsl"

struct Params {
    mirror: f32,        // @range 0.0 1.0 @default 0.3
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

fn shade(ray: Ray, t: f32, index: u32) -> vec3<f32> {
    let s = spheres[index];
    let p = ray.origin + t * ray.direction;
    let n = normalize(p - s.center);
    var light = frame.ambient;
    for (var i = 0u; i < frame.light_count; i += 1u) {
        var l = -lights[i].vector;
        if lights[i].kind == LIGHT_POINT {
            l = normalize(lights[i].vector - p);
        }
        let shadow = hit_spheres(Ray(p + 1e-3 * n, l), 0.0);
        if shadow.x == FAR {
            light += lights[i].radiance * max(dot(n, l), 0.0);
        }
    }
    return materials[s.material].color * light;
}

fn main_image(pixel: vec2<f32>) -> vec4<f32> {
    let ray = camera_ray(pixel);
    let hit = hit_spheres(ray, 0.0);
    if hit.x == FAR {
        return vec4<f32>(sky(ray.direction), 1.0);
    }
    let index = u32(hit.y);
    var color = shade(ray, hit.x, index);
    // One mirror bounce.
    let p = ray.origin + hit.x * ray.direction;
    let n = normalize(p - spheres[index].center);
    let bounce = Ray(p + 1e-3 * n, reflect(ray.direction, n));
    let second = hit_spheres(bounce, 0.0);
    var reflected = sky(bounce.direction);
    if second.x < FAR {
        reflected = shade(bounce, second.x, u32(second.y));
    }
    color = mix(color, reflected, params.mirror);
    return vec4<f32>(color, 1.0);
}
