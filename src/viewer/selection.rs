//! Click-to-select: the object the user clicked in the image (found by the f64
//! reference's closest hit, the same ray the shader traces), the panel section that
//! edits its material live, and the edits kept across scene reloads.

use raysandbox::camera::Camera;
use raysandbox::reference::{self, HitKind};
use raysandbox::scene::{Checker, Material, MaterialKind, Scene};

/// An object of the scene, by its index in the scene's arrays.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Object {
    Sphere(usize),
    /// A triangle: of a mesh or the `[[triangles]]` list, flattened on load.
    Triangle(usize),
    /// A plane, quadric or torus, by its index among the scene's shapes.
    Shape(usize),
}

impl std::fmt::Display for Object {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Object::Sphere(i) => write!(f, "sphere {i}"),
            Object::Triangle(i) => write!(f, "triangle {i}"),
            Object::Shape(i) => write!(f, "shape {i}"),
        }
    }
}

/// What is selected: the object and the material it is drawn with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Selection {
    pub object: Object,
    pub material: usize,
}

/// The object under (x, y) physical pixels of an image of `size`, seen by `camera`.
pub fn pick(scene: &Scene, camera: &Camera, size: [u32; 2], x: f64, y: f64) -> Option<Selection> {
    let basis = camera.basis().ok()?;
    let ray = basis.ray_through(&camera.film, x, y, size.map(|s| s.max(1)));
    let hit = reference::closest_object(scene, &ray)?;
    let (object, material) = match hit.kind {
        HitKind::Sphere => (Object::Sphere(hit.index), scene.spheres[hit.index].material),
        HitKind::Triangle => (Object::Triangle(hit.index), scene.triangles[hit.index].material),
        HitKind::Shape => (Object::Shape(hit.index), scene.shapes[hit.index].material),
        HitKind::None => return None,
    };
    Some(Selection { object, material: material as usize })
}

/// How `material` is named in the panel and the event stream.
pub fn material_label(material: &Material) -> String {
    match &material.name {
        Some(name) => format!("`{name}`"),
        None => "its own colour".to_string(),
    }
}

/// How many objects draw with material `index`.
fn users(scene: &Scene, index: usize) -> usize {
    let uses = |m: u32| m as usize == index;
    scene.spheres.iter().filter(|s| uses(s.material)).count()
        + scene.triangles.iter().filter(|t| uses(t.material)).count()
        + scene.shapes.iter().filter(|s| uses(s.material)).count()
}

/// Materials edited in the panel: each one's edit and the file's version it was made
/// from. A reload keeps an edit where the file left that material as it was, and drops
/// it (the file wins, and the user is told) where the file changed it too.
#[derive(Default)]
pub struct MaterialEdits {
    edits: Vec<(usize, Material, Material)>,
}

impl MaterialEdits {
    /// Records that material `index` was `base` in the file and is now `edited`.
    pub fn record(&mut self, index: usize, base: &Material, edited: &Material) {
        match self.edits.iter_mut().find(|(i, _, _)| *i == index) {
            Some((_, _, e)) => *e = edited.clone(),
            None => self.edits.push((index, base.clone(), edited.clone())),
        }
    }

    /// Applies the kept edits to a freshly loaded `scene`; returns the names of the
    /// materials whose edits gave way to the file.
    pub fn reapply(&mut self, scene: &mut Scene) -> Vec<String> {
        let mut replaced = Vec::new();
        self.edits.retain(|(index, base, edited)| match scene.materials.get_mut(*index) {
            Some(m) if m == base => {
                *m = edited.clone();
                true
            }
            Some(m) if m.name == base.name => {
                replaced.push(material_label(m));
                false
            }
            _ => {
                replaced.push(material_label(base));
                false
            }
        });
        replaced
    }
}

/// The selection section of the panel: what is selected and its material's widgets.
/// Returns true when the material changed.
pub fn selection_ui(
    ui: &mut egui::Ui,
    scene: &Scene,
    selection: &Selection,
    material: &mut Material,
) -> bool {
    let shared = users(scene, selection.material);
    ui.label(format!("selected: {}, material {}", selection.object, material_label(material)));
    if shared > 1 {
        ui.weak(format!("edits apply to all {shared} objects with this material"));
    }
    let mut changed = false;
    ui.horizontal(|ui| {
        ui.label("type");
        for kind in MaterialKind::ALL {
            changed |= ui.radio_value(&mut material.kind, kind, kind.name()).changed();
        }
    });
    let label = if material.kind == MaterialKind::Diffuse { "albedo" } else { "tint" };
    changed |= color_row(ui, label, &mut material.color);
    if material.kind == MaterialKind::Glass {
        changed |=
            ui.add(egui::Slider::new(&mut material.ior, 1.0..=3.0).text("ior").max_decimals(3)).changed();
    }
    if material.kind == MaterialKind::Diffuse {
        let mut on = material.checker.is_some();
        let size_guess = scene.camera.focus_distance() * 0.2;
        ui.horizontal(|ui| {
            changed |= ui.checkbox(&mut on, "checker").changed();
            let checker =
                material.checker.get_or_insert(Checker { color: glam::DVec3::splat(0.1), size: size_guess });
            if on {
                changed |= color_row(ui, "", &mut checker.color);
                let speed = 0.01 * checker.size;
                changed |= ui
                    .add(
                        egui::DragValue::new(&mut checker.size)
                            .speed(speed)
                            .range(1e-6..=1e6)
                            .prefix("size "),
                    )
                    .changed();
            }
        });
        if !on {
            material.checker = None;
        }
    }
    changed |= ui.add(egui::Slider::new(&mut material.specular, 0.0..=1.0).text("highlight")).changed();
    if material.specular > 0.0 {
        changed |= ui
            .add(egui::Slider::new(&mut material.shininess, 1.0..=1000.0).logarithmic(true).text("shininess"))
            .changed();
    }
    changed |= color_row(ui, "emission", &mut material.emission);
    ui.weak(
        "edits are live, not written to the file; a reload keeps them unless the file changes this material",
    );
    changed
}

/// A linear-RGB colour button; true when it changed.
fn color_row(ui: &mut egui::Ui, label: &str, color: &mut glam::DVec3) -> bool {
    let mut rgb = color.as_vec3().to_array();
    let changed = ui
        .horizontal(|ui| {
            if !label.is_empty() {
                ui.label(label);
            }
            ui.color_edit_button_rgb(&mut rgb).changed()
        })
        .inner;
    if changed {
        *color = glam::Vec3::from_array(rgb).as_dvec3().max(glam::DVec3::ZERO);
    }
    changed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_edit_survives_a_reload_unless_the_file_changed_that_material() {
        let mut scene = raysandbox::loader::builtin();
        let base = scene.materials[0].clone();
        let edited = Material { kind: MaterialKind::Mirror, ..base.clone() };
        let mut edits = MaterialEdits::default();
        edits.record(0, &base, &edited);
        // The file did not touch material 0: the edit is applied again.
        let mut reloaded = raysandbox::loader::builtin();
        assert!(edits.reapply(&mut reloaded).is_empty());
        assert_eq!(reloaded.materials[0], edited);
        // The file changed it: the file wins, and says so.
        scene.materials[0].color *= 0.5;
        let replaced = edits.reapply(&mut scene);
        assert_eq!(replaced.len(), 1, "{replaced:?}");
        assert_ne!(scene.materials[0], edited);
        let mut again = raysandbox::loader::builtin();
        assert!(edits.reapply(&mut again).is_empty());
        assert_eq!(again.materials[0], base, "a dropped edit stays dropped");
    }

    #[test]
    fn a_click_on_a_sphere_selects_it() {
        let scene = raysandbox::loader::builtin();
        let size = [320, 180];
        let camera = scene.camera;
        let basis = camera.basis().unwrap();
        // The green sphere's centre, projected into the image.
        let (x, y) = basis.project(&camera.film, scene.spheres[1].center, size).unwrap();
        let selection = pick(&scene, &camera, size, x, y).unwrap();
        assert_eq!(selection.object, Object::Sphere(1));
        assert_eq!(selection.material, scene.spheres[1].material as usize);
        // The sky selects nothing.
        assert_eq!(pick(&scene, &camera, size, 160.0, 1.0), None);
    }
}
