//! The running viewer's ray inspector: inspect mode on and off (I, the panel), and a
//! click in it inspecting that pixel of the view (src/viewer/inspector.rs).

use super::super::events::Event;
use super::Running;

impl Running {
    /// Inspect mode on or off.
    pub(super) fn toggle_inspect(&mut self) {
        self.inspector.on = !self.inspector.on;
        self.events.emit(Event::InspectMode { on: self.inspector.on });
    }

    /// Inspects the pixel at (x, y) of the image area (docs/inspector.md): the built-in
    /// tracer's debug pipeline draws the view and reads back its rays, beside f64's.
    pub(super) fn inspect_at(&mut self, x: f64, y: f64) {
        if self.graph.is_some() || !self.renderer.declares_override("INSPECT") {
            self.tell_failure("inspect", "the ray inspector needs the built-in ray tracer".to_string());
            return;
        }
        let size = self.view.image_area.size;
        let pixel = [
            (x.max(0.0) as u32).min(size[0].saturating_sub(1)),
            (y.max(0.0) as u32).min(size[1].saturating_sub(1)),
        ];
        let scene = raysandbox::scene::Scene { accuracy: self.renderer.accuracy(), ..self.scene.clone() };
        let keep = self.site.shift;
        let generation = self.scene_generation;
        match self.inspector.inspect(&self.gpu, &scene, generation, self.view.camera, size, pixel, keep) {
            Ok(inspection) => {
                let event = Event::Inspected {
                    pixel,
                    size,
                    rays: inspection.gpu.len(),
                    first_disagreement: inspection.first_disagreement,
                };
                self.events.emit(event);
            }
            Err(error) => self.tell_failure("inspect", error),
        }
    }
}
