//! The error view (D, or the panel's checkbox): the current view's |GPU − reference|
//! as a heatmap over the image, with hit/miss disagreements in their own colour, a
//! legend and the numbers. The f64 reference (and the f32 CPU mode, for the GPU's hit
//! mask) render the same view on a worker thread, band by band, and any change of the
//! image cancels them and starts again.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use image::RgbaImage;
use raysandbox::error_view::{ErrorMap, HEAT_FULL_SCALE, HIT_MISS_COLOR, error_map, heat};
use raysandbox::renderer::FrameParams;
use raysandbox::scene::Scene;

use super::events::Event;
use super::view::ImageKey;

/// The widest image the error view compares: the f64 reference renders it in about a
/// second on two cores for the showcase.
pub const ERROR_VIEW_WIDTH: u32 = 240;

/// Bands the reference is rendered in: how often the heatmap grows.
const BANDS: u32 = 8;

/// The reference's progress: its image and hit mask so far, the GPU's hit mask (the f32
/// CPU mode), and how many rows are done.
struct Band {
    reference: RgbaImage,
    reference_hits: Vec<bool>,
    gpu_hits: Arc<Vec<bool>>,
    rows: u32,
}

/// A reference render in progress.
struct Job {
    cancel: Arc<AtomicBool>,
    bands: mpsc::Receiver<Band>,
    gpu_image: RgbaImage,
    height: u32,
}

impl Drop for Job {
    fn drop(&mut self) {
        self.cancel.store(true, Ordering::Relaxed);
    }
}

/// The error view's state.
#[derive(Default)]
pub struct ErrorView {
    /// Shown (the toggle).
    pub enabled: bool,
    /// The image the map is for, and the map so far.
    for_key: Option<ImageKey>,
    job: Option<Job>,
    map: Option<ErrorMap>,
    texture: Option<egui::TextureHandle>,
    /// Why there is no error view for this image (a user's shader, accumulation).
    unavailable: Option<&'static str>,
}

/// The size the error view compares for a trace of `size`: at most
/// [`ERROR_VIEW_WIDTH`] wide, the same aspect.
pub fn error_size(size: [u32; 2]) -> [u32; 2] {
    if size[0] <= ERROR_VIEW_WIDTH {
        return size;
    }
    let height = (f64::from(size[1]) * f64::from(ERROR_VIEW_WIDTH) / f64::from(size[0])).round() as u32;
    [ERROR_VIEW_WIDTH, height.max(1)]
}

impl ErrorView {
    /// Follows the image: when `key` is not the one mapped, cancels the job and starts
    /// another with `start` (the scene with the view's camera, the frame, and the GPU's
    /// image of it), or records why it cannot; takes the bands finished meanwhile.
    /// Returns the `error_view` event when the map is complete.
    pub fn update(
        &mut self,
        key: &ImageKey,
        start: impl FnOnce() -> Result<(Scene, FrameParams, RgbaImage), &'static str>,
    ) -> Option<Event> {
        if !self.enabled {
            self.off();
            return None;
        }
        if self.for_key.as_ref() != Some(key) {
            self.for_key = Some(key.clone());
            self.job = None;
            self.map = None;
            self.texture = None;
            match start() {
                Ok((scene, frame, gpu_image)) => {
                    self.unavailable = None;
                    self.job = Some(spawn(scene, frame, gpu_image));
                }
                Err(why) => self.unavailable = Some(why),
            }
        }
        let job = self.job.as_ref()?;
        let mut latest = None;
        while let Ok(band) = job.bands.try_recv() {
            latest = Some(band);
        }
        let band = latest?;
        let map = error_map(&job.gpu_image, &band.reference, &band.gpu_hits, &band.reference_hits, band.rows);
        let done = band.rows >= job.height;
        let event = done.then(|| Event::ErrorView {
            size: [map.heatmap.width(), map.heatmap.height()],
            noticeable_pixels: map.diff.noticeable_pixels,
            hit_miss: map.hit_miss,
            max: map.diff.max,
            mean: map.diff.mean,
        });
        self.map = Some(map);
        self.texture = None;
        if done {
            self.job = None;
        }
        event
    }

    /// Stops the reference, if it runs, and forgets the map: the view is hidden.
    pub fn off(&mut self) {
        self.job = None;
        self.for_key = None;
        self.map = None;
        self.texture = None;
    }

    /// Paints the heatmap over `image` (the image area, in points) and the legend with
    /// the numbers; keeps the frames coming while the reference renders.
    pub fn paint(&mut self, ctx: &egui::Context, image: egui::Rect) {
        if !self.enabled {
            return;
        }
        if self.job.is_some() {
            ctx.request_repaint_after(Duration::from_millis(50));
        }
        if let (None, Some(map)) = (&self.texture, &self.map) {
            let size = [map.heatmap.width() as usize, map.heatmap.height() as usize];
            let pixels = egui::ColorImage::from_rgba_unmultiplied(size, map.heatmap.as_raw());
            self.texture = Some(ctx.load_texture("error view", pixels, egui::TextureOptions::NEAREST));
        }
        if let Some(texture) = &self.texture {
            let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
            let painter = ctx
                .layer_painter(egui::LayerId::new(egui::Order::Background, egui::Id::unique("error view")));
            painter.image(texture.id(), image, uv, egui::Color32::WHITE);
        }
        egui::Window::new("error against the f64 reference")
            .pivot(egui::Align2::RIGHT_TOP)
            .fixed_pos(image.right_top() + egui::vec2(-8.0, 8.0))
            .resizable(false)
            .collapsible(false)
            .show(ctx, |ui| self.legend(ui));
    }

    fn legend(&self, ui: &mut egui::Ui) {
        if let Some(why) = self.unavailable {
            ui.label(why);
            return;
        }
        let Some(map) = &self.map else {
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label("the reference is rendering");
            });
            return;
        };
        let height = map.heatmap.height();
        if map.rows < height {
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label(format!("{} of {height} rows", map.rows));
            });
        }
        // The colour bar: |GPU − reference| per channel, 0 to full scale.
        ui.horizontal(|ui| {
            ui.label("0");
            let (rect, _) = ui.allocate_exact_size(egui::vec2(128.0, 12.0), egui::Sense::hover());
            for i in 0..64u8 {
                let [r, g, b] = heat(i.saturating_mul(HEAT_FULL_SCALE / 64));
                let x0 = rect.left() + f32::from(i) * 2.0;
                let cell =
                    egui::Rect::from_min_max(egui::pos2(x0, rect.top()), egui::pos2(x0 + 2.0, rect.bottom()));
                ui.painter().rect_filled(cell, 0.0, egui::Color32::from_rgb(r, g, b));
            }
            ui.label(format!("{HEAT_FULL_SCALE}/255"));
        });
        ui.horizontal(|ui| {
            let [r, g, b] = HIT_MISS_COLOR;
            let (rect, _) = ui.allocate_exact_size(egui::vec2(12.0, 12.0), egui::Sense::hover());
            ui.painter().rect_filled(rect, 0.0, egui::Color32::from_rgb(r, g, b));
            ui.label("hit/miss differs (f32 rays against f64)");
        });
        let d = &map.diff;
        ui.label(format!(
            "{}x{}: {} pixels differ by more than {}/255, {} hit/miss, max {}/255, mean {:.5}",
            map.heatmap.width(),
            height,
            d.noticeable_pixels,
            raysandbox::compare::ImageDiff::NOTICEABLE,
            map.hit_miss,
            d.max,
            d.mean
        ));
    }
}

/// Starts the reference and the f32 CPU mode on a worker thread.
fn spawn(scene: Scene, frame: FrameParams, gpu_image: RgbaImage) -> Job {
    let cancel = Arc::new(AtomicBool::new(false));
    let (sender, bands) = mpsc::channel();
    let height = frame.resolution[1];
    let stop = cancel.clone();
    let spawned = std::thread::Builder::new().name("error view".into()).spawn(move || {
        let gpu_hits = Arc::new(raysandbox::reference::hits_f32(&scene, &frame).0);
        raysandbox::reference::render_progressive(&scene, &frame, BANDS, &stop, |image, rows| {
            let _ = sender.send(Band {
                reference: image.to_rgba8(),
                reference_hits: image.hit.clone(),
                gpu_hits: gpu_hits.clone(),
                rows,
            });
        });
    });
    if let Err(error) = spawned {
        log::error!("cannot start the error view's thread: {error}");
    }
    Job { cancel, bands, gpu_image, height }
}
