//! The viewer's ray inspector (docs/inspector.md): I (or the panel's checkbox) turns
//! inspect mode on; a click on the image inspects that pixel, shift+click keeps the one
//! before for comparison. A window lists the pixel's rays with the GPU's f32 values
//! beside f64's (src/inspect/), and the rays are drawn over the image.

use raysandbox::camera::{Basis, Camera};
use raysandbox::frame::FrameParams;
use raysandbox::gpu::Gpu;
use raysandbox::inspect::{Inspection, RayValues};
use raysandbox::reference::inspect_log::RayKind;
use raysandbox::scene::Scene;

/// The colour of values that differ beyond the threshold, and of the first disagreement.
const DIFFERS: egui::Color32 = egui::Color32::from_rgb(255, 150, 60);

/// One inspected pixel, and the view it was inspected in (to draw its rays).
struct Inspected {
    inspection: Inspection,
    camera: Camera,
}

/// Inspect mode, and the pixels inspected.
pub struct Inspector {
    pub on: bool,
    /// Draw the rays over the image.
    pub draw_rays: bool,
    current: Option<Inspected>,
    previous: Option<Inspected>,
    /// The debug pipeline's renderer, and the scene (its load count) and knobs it was
    /// made for: a click on the same scene reuses it (building it is what an inspection
    /// costs, up to seconds on lavapipe).
    debug: Option<(u64, raysandbox::accuracy::Accuracy, raysandbox::renderer::Renderer)>,
}

impl Default for Inspector {
    fn default() -> Self {
        Inspector { on: false, draw_rays: true, current: None, previous: None, debug: None }
    }
}

impl Inspector {
    /// Inspects `pixel` of the image `size` of `scene` (load number `generation`) seen by
    /// `camera`; with `keep_previous` the pixel inspected before stays beside it.
    #[allow(clippy::too_many_arguments)]
    pub fn inspect(
        &mut self,
        gpu: &Gpu,
        scene: &Scene,
        generation: u64,
        camera: Camera,
        size: [u32; 2],
        pixel: [u32; 2],
        keep_previous: bool,
    ) -> Result<&Inspection, String> {
        let frame = FrameParams::new(&camera, size).map_err(|e| e.to_string())?;
        let scene = Scene { camera, ..scene.clone() };
        let current = (generation, scene.accuracy);
        if !matches!(&self.debug, Some((g, a, _)) if (*g, *a) == current) {
            self.debug = None;
            let renderer =
                raysandbox::inspect::gpu::inspect_renderer(gpu, &scene).map_err(|e| e.to_string())?;
            self.debug = Some((generation, scene.accuracy, renderer));
        }
        let Some((_, _, renderer)) = &self.debug else {
            return Err("the debug pipeline is missing".to_string());
        };
        let inspection = Inspection::with(gpu, renderer, &scene, &frame, pixel).map_err(|e| e.to_string())?;
        let previous = self.current.take();
        self.previous = if keep_previous { previous } else { None };
        Ok(&self.current.insert(Inspected { inspection, camera }).inspection)
    }

    /// The inspector's window and, over `image` (the image's rectangle in points), the
    /// inspected rays.
    pub fn ui(&mut self, ctx: &egui::Context, image: egui::Rect) {
        if !self.on {
            return;
        }
        if self.draw_rays {
            let painter = ctx.layer_painter(egui::LayerId::new(
                egui::Order::Background,
                egui::Id::unique("inspected rays"),
            ));
            let painter = painter.with_clip_rect(image);
            for (inspected, faded) in [(&self.previous, true), (&self.current, false)] {
                if let Some(inspected) = inspected {
                    draw_rays(&painter, image, inspected, faded);
                }
            }
        }
        let mut open = self.on;
        // In the image's right half, so that a click on its left half stays in view.
        let width = (0.5 * image.width() - 20.0).max(200.0);
        egui::Window::new("Ray inspector")
            .open(&mut open)
            .default_pos(image.right_top() + egui::vec2(-width - 10.0, 10.0))
            .default_width(width)
            .max_width(width)
            .default_height(0.6 * image.height())
            .scroll([true, true])
            .show(ctx, |ui| {
                ui.checkbox(&mut self.draw_rays, "draw the rays over the image");
                match &self.current {
                    None => {
                        ui.label("Click a pixel of the image; shift+click keeps this one for comparison.");
                    }
                    Some(current) => tree_ui(ui, &current.inspection, "this pixel"),
                }
                if let Some(previous) = &self.previous {
                    ui.separator();
                    egui::CollapsingHeader::new("the pixel before").default_open(true).show(ui, |ui| {
                        tree_ui(ui, &previous.inspection, "the pixel before");
                    });
                }
            });
        self.on = open;
    }
}

/// The tree of one pixel: its colour, where the columns part, and a section a ray.
fn tree_ui(ui: &mut egui::Ui, inspection: &Inspection, title: &str) {
    let [x, y] = inspection.pixel;
    let id = format!("{title} {x},{y}");
    ui.strong(format!("{title}: pixel {x},{y}, {} rays", inspection.gpu.len()));
    let rgb = |c: [f64; 3]| format!("({:.4}, {:.4}, {:.4})", c[0], c[1], c[2]);
    ui.label(format!("colour: GPU {}, f64 {}", rgb(inspection.color_gpu), rgb(inspection.color_f64)));
    ui.label(format!("film position: {}", values(&inspection.film_gpu)));
    let f32_cpu = &inspection.f32_cpu;
    ui.label(format!(
        "f32 CPU mode: the camera ray {} at t {}",
        if f32_cpu.hit { "hits" } else { "misses" },
        values(&[f32_cpu.t])
    ));
    match inspection.first_disagreement {
        Some(k) => ui.colored_label(DIFFERS, format!("the GPU and f64 first disagree on what ray {k} hits")),
        None => ui.label("the GPU and f64 agree on what every ray hits"),
    };
    for (k, ray) in inspection.gpu.iter().enumerate() {
        let reference = inspection.f64.get(k);
        let from = ray.parent.map_or(String::new(), |p| format!(" from {p}"));
        let heading = match ray.hit.as_str() {
            "nothing" => format!("{k}: {:?} ray{from}, misses", ray.kind),
            hit => format!("{k}: {:?} ray{from}, {hit}", ray.kind),
        }
        .to_lowercase();
        let heading = if inspection.first_disagreement == Some(k) {
            egui::RichText::new(heading).color(DIFFERS)
        } else {
            egui::RichText::new(heading)
        };
        egui::CollapsingHeader::new(heading).id_salt((&id, k)).default_open(k == 0).show(ui, |ui| {
            ray_grid(ui, inspection, k, ray, reference, &id);
        });
    }
}

/// One ray's quantities: GPU, then f64, the differing ones coloured.
fn ray_grid(
    ui: &mut egui::Ui,
    inspection: &Inspection,
    k: usize,
    ray: &RayValues,
    reference: Option<&RayValues>,
    id: &str,
) {
    let differing = inspection.differing(k);
    let theirs = reference.map(RayValues::quantities).unwrap_or_default();
    egui::Grid::new((id, k, "grid")).striped(true).show(ui, |ui| {
        ui.label("");
        ui.strong("GPU (f32)");
        ui.strong("f64");
        ui.end_row();
        ui.label("hit");
        ui.label(&ray.hit);
        ui.label(reference.map_or("—", |r| r.hit.as_str()));
        ui.end_row();
        for (name, mine) in ray.quantities() {
            let other = theirs.iter().find(|(n, _)| *n == name).map_or("—".to_string(), |(_, v)| values(v));
            if differing.contains(&name) {
                ui.colored_label(DIFFERS, name);
                ui.colored_label(DIFFERS, values(&mine));
            } else {
                ui.label(name);
                ui.label(values(&mine));
            }
            ui.label(other);
            ui.end_row();
        }
        if let Some(search) = ray.implicit {
            ui.label("root finder");
            ui.label(format!("{} evaluations, last interval {}", search.steps, values(&search.interval)));
            ui.label("—");
            ui.end_row();
        }
        ui.label("tests");
        ui.label(format!("{} boxes, {} primitives", ray.box_tests, ray.primitive_tests));
        ui.label(
            reference.map_or(String::new(), |r| {
                format!("{} boxes, {} primitives", r.box_tests, r.primitive_tests)
            }),
        );
        ui.end_row();
    });
}

/// Numbers with 7 significant digits (f32's).
fn values(v: &[f64]) -> String {
    let one = |x: f64| if x.abs() >= 1e30 { "no hit".to_string() } else { format!("{x:.7}") };
    match v {
        [x] => one(*x),
        _ => format!("({})", v.iter().map(|x| one(*x)).collect::<Vec<_>>().join(", ")),
    }
}

/// Where a point lands on the film of `basis` (and `camera`'s film), as a fraction of
/// the image from its top-left, or `None` behind the eye: the inverse of `camera_ray`.
fn project(camera: &Camera, basis: &Basis, p: glam::DVec3) -> Option<glam::DVec2> {
    let d = p - basis.e;
    let depth = -d.dot(basis.w);
    if depth.is_nan() || depth <= 1e-6 {
        return None;
    }
    let film = camera.film;
    let x = d.dot(basis.u) * film.distance / depth;
    let y = d.dot(basis.v) * film.distance / depth;
    // camera_ray: x = width (0.5 - px / W) on the film, which is mirrored behind the eye.
    Some(glam::DVec2::new(0.5 + x / film.width, 0.5 - y / film.height))
}

/// The segment from `a` to `b`, cut to the part in front of the eye.
fn visible_segment(
    camera: &Camera,
    basis: &Basis,
    a: glam::DVec3,
    b: glam::DVec3,
) -> Option<[glam::DVec2; 2]> {
    let depth = |p: glam::DVec3| -(p - basis.e).dot(basis.w);
    let near = 1e-3 * camera.film.distance;
    let (da, db) = (depth(a), depth(b));
    if da < near && db < near {
        return None;
    }
    let cut =
        |from: glam::DVec3, to: glam::DVec3, df: f64, dt: f64| from + (to - from) * ((near - df) / (dt - df));
    let a = if da < near { cut(a, b, da, db) } else { a };
    let b = if db < near { cut(b, a, db, da) } else { b };
    Some([project(camera, basis, a)?, project(camera, basis, b)?])
}

/// The inspected rays as lines over the image: camera rays yellow, reflected cyan,
/// refracted magenta, shadow rays green where they reach the light and red where
/// blocked; hit points as dots.
fn draw_rays(painter: &egui::Painter, image: egui::Rect, inspected: &Inspected, faded: bool) {
    let Ok(basis) = inspected.camera.basis() else {
        return;
    };
    let to_screen =
        |f: glam::DVec2| image.min + egui::vec2(f.x as f32 * image.width(), f.y as f32 * image.height());
    // A ray that hits nothing is drawn as far as the scene's camera distance, ten times.
    let reach = 10.0 * (inspected.camera.from - inspected.camera.to).length().max(1.0);
    for ray in &inspected.inspection.gpu {
        let origin = glam::DVec3::from(ray.origin);
        let direction = glam::DVec3::from(ray.direction);
        let blocked = ray.hit.ends_with("blocked");
        let end = match ray.position {
            Some(p) => glam::DVec3::from(p),
            None => origin + direction * ray.t.min(reach),
        };
        let color = match ray.kind {
            RayKind::Camera => egui::Color32::YELLOW,
            RayKind::Reflected => egui::Color32::from_rgb(80, 220, 255),
            RayKind::Refracted => egui::Color32::from_rgb(255, 90, 255),
            RayKind::Shadow if blocked => egui::Color32::from_rgb(255, 60, 60),
            RayKind::Shadow => egui::Color32::from_rgb(90, 255, 90),
        };
        let color = if faded { color.gamma_multiply(0.4) } else { color };
        if let Some([a, b]) = visible_segment(&inspected.camera, &basis, origin, end) {
            painter.line_segment([to_screen(a), to_screen(b)], egui::Stroke::new(1.5, color));
        }
        if let Some(p) = ray.position.and_then(|p| project(&inspected.camera, &basis, glam::DVec3::from(p))) {
            painter.circle_filled(to_screen(p), 3.0, color);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    /// A point on a pixel's camera ray projects back to that pixel's place on the image.
    #[test]
    fn projection_inverts_the_camera_ray() {
        let camera = raysandbox::loader::builtin().camera;
        let basis = camera.basis().unwrap();
        let size = [64, 36];
        for (px, py) in [(0.5, 0.5), (20.5, 10.5), (63.5, 35.5)] {
            let ray = basis.ray_through(&camera.film, px, py, size);
            let p = ray.origin + 7.0 * ray.direction;
            let f = project(&camera, &basis, p).unwrap();
            assert!((f.x - px / 64.0).abs() < 1e-9 && (f.y - py / 36.0).abs() < 1e-9, "{f} for {px},{py}");
        }
        assert_eq!(project(&camera, &basis, basis.e + basis.w), None, "behind the eye");
        let behind = basis.e + basis.w;
        let ahead = basis.e - 5.0 * basis.w;
        let [a, _] = visible_segment(&camera, &basis, behind, ahead).unwrap();
        assert!(a.is_finite());
        assert_eq!(visible_segment(&camera, &basis, behind, behind + DVec3::X), None);
    }
}
