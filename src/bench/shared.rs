//! What the benchmarks share: a white PNG canvas in the font egui ships, written when
//! drawn, frame times taken in turns, and the Markdown report headed by the command
//! that made it.

use std::time::{Duration, Instant};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::frame::{FrameParams, RenderError};
use crate::gpu::{Gpu, Offscreen};
use crate::renderer::Renderer;

/// Registers the plots' font (the one egui ships) as plotters' "sans-serif", once.
fn register_font() {
    static FONT: std::sync::Once = std::sync::Once::new();
    FONT.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            plotters::style::FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

/// Draws a `size` PNG at `path`: `draw` gets the white canvas, and what it drew is
/// written when it returns.
pub(super) fn png(
    path: &std::path::Path,
    (w, h): (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), String>,
) -> Result<(), String> {
    register_font();
    let mut buffer = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        draw(&root)?;
        root.present().map_err(|e| e.to_string())?;
    }
    image::RgbImage::from_raw(w, h, buffer).expect("w * h * 3 bytes").save(path).map_err(|e| e.to_string())
}

/// Each renderer's frame times over `frames` rounds (at least one), the renderers taking
/// turns within a round, so that a slow spell of a shared machine falls on all of them.
pub(super) fn frame_times(
    gpu: &Gpu,
    target: &Offscreen,
    renderers: &[Renderer],
    frame: &FrameParams,
    frames: usize,
) -> Result<Vec<Vec<Duration>>, RenderError> {
    let mut samples = vec![Vec::new(); renderers.len()];
    for _ in 0..frames.max(1) {
        for (renderer, samples) in renderers.iter().zip(&mut samples) {
            let start = Instant::now();
            target.render(gpu, renderer, frame)?;
            samples.push(start.elapsed());
        }
    }
    Ok(samples)
}

/// Writes a benchmark's Markdown report `name` into `dir` (created if need be), headed by
/// `title` and the command that made it, so that a checked-in report says how to make it
/// again.
pub fn write_report(dir: &std::path::Path, name: &str, title: &str, markdown: &str) -> anyhow::Result<()> {
    use anyhow::Context;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let command: Vec<String> =
        std::iter::once("raysandbox".to_string()).chain(std::env::args().skip(1)).collect();
    // Timings depend on the build: say which one made them.
    let build = if cfg!(debug_assertions) { "a debug build" } else { "a release build" };
    let text = format!("# {title}\n\nMade by `{}` ({build}).\n\n{markdown}", command.join(" "));
    std::fs::write(dir.join(name), text).with_context(|| format!("cannot write {}", dir.join(name).display()))
}

/// Prints a benchmark's Markdown and, given `--report DIR`, writes it there as `name`
/// ([`write_report`]).
pub fn publish(dir: Option<&std::path::Path>, name: &str, title: &str, markdown: &str) -> anyhow::Result<()> {
    println!("{markdown}");
    if let Some(dir) = dir {
        write_report(dir, name, title, markdown)?;
        eprintln!("wrote {name} to {}", dir.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accuracy::Fresnel;

    /// The canvas is white where nothing was drawn and keeps what was; the plots that go
    /// through it write a PNG of their size.
    #[test]
    fn plots_are_written_as_pngs_of_their_size() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("canvas.png");
        png(&path, (40, 20), |root| root.draw_pixel((3, 4), &BLACK).map_err(|e| e.to_string())).unwrap();
        let image = image::open(&path).unwrap().to_rgb8();
        assert_eq!(image.dimensions(), (40, 20));
        assert_eq!(image.get_pixel(0, 0).0, [255, 255, 255]);
        assert_eq!(image.get_pixel(3, 4).0, [0, 0, 0]);

        let rows: Vec<crate::bench::bounces::BounceRow> = [Fresnel::Schlick, Fresnel::Exact]
            .into_iter()
            .flat_map(|fresnel| {
                (0..3).map(move |depth| crate::bench::bounces::BounceRow {
                    depth,
                    fresnel,
                    ms: 1.0 + f64::from(depth),
                    image_error: 0.1 / (1.0 + f64::from(depth)),
                })
            })
            .collect();
        let bounces = dir.path().join("bounces.png");
        crate::bench::bounce_plot(&rows, &bounces).unwrap();
        assert_eq!(image::open(&bounces).unwrap().to_rgb8().dimensions(), (1040, 440));
    }
}
