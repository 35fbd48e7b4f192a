//! Saving from the viewer: a PNG of the current view (through the headless render path,
//! or the running mean while accumulating), and the current camera and film written
//! into the scene file.

use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result};
use image::RgbaImage;

use raysandbox::camera::Camera;
use raysandbox::camera::keys::CameraKey;
use raysandbox::gpu::{Gpu, render_image};
use raysandbox::renderer::{FrameParams, Renderer};
use raysandbox::scene::{self, DEFAULT_SCENE_SOURCE};

use super::reload::SceneSource;

/// Renders `camera` at `size` through the same path as `raysandbox render`.
pub fn render_view(gpu: &Gpu, renderer: &Renderer, camera: &Camera, size: [u32; 2]) -> Result<RgbaImage> {
    let frame = FrameParams::new(camera, size)?;
    Ok(render_image(gpu, renderer, &frame)?)
}

/// Writes `image` to the first free `raysandbox-N.png` in the working directory,
/// opaque, as the window shows it.
pub fn write_png(image: &RgbaImage) -> Result<PathBuf> {
    let path = free_path("raysandbox", "png");
    let mut image = image.clone();
    raysandbox::snapshot::make_opaque(&mut image);
    image.save(&path).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}

/// Writes `camera`'s view and film, and the camera path `keys`, into the scene file,
/// re-reading it first and changing only `[camera]`, `[film]` and `[[camera.keys]]`;
/// for the built-in scene, into a new `scene-N.toml`. Returns the file written.
pub fn save_view(source: &SceneSource, camera: &Camera, keys: &[CameraKey]) -> Result<PathBuf> {
    let (path, text) = match source {
        SceneSource::File(path) => {
            // Re-read: the file may have been edited since it was loaded.
            let text = raysandbox::files::read_text_as_stored(path, scene::MAX_SCENE_FILE_BYTES)
                .with_context(|| format!("cannot read {}", path.display()))?;
            (path.clone(), text)
        }
        SceneSource::Builtin => (free_path("scene", "toml"), DEFAULT_SCENE_SOURCE.to_string()),
    };
    // A byte-order mark stays where it was, outside what TOML reads.
    let bom = text.starts_with(raysandbox::files::BOM);
    let body = text.strip_prefix(raysandbox::files::BOM).unwrap_or(&text);
    let name = path.display().to_string();
    let mut updated = scene::write_keys(&scene::write_view(body, &name, camera)?, &name, keys)?;
    if bom {
        updated.insert(0, raysandbox::files::BOM);
    }
    write_atomically(&path, &updated)?;
    Ok(path)
}

/// The first `stem-N.ext` (N = 1, 2, …; `stem-N` for an empty `ext`, a folder) in the
/// working directory that does not exist.
pub(super) fn free_path(stem: &str, ext: &str) -> PathBuf {
    let dot = if ext.is_empty() { "" } else { "." };
    (1..)
        .map(|n| PathBuf::from(format!("{stem}-{n}{dot}{ext}")))
        .find(|p| !p.exists())
        .expect("some name is free")
}

/// Writes through a temporary file and a rename, so a crash never leaves half a file.
fn write_atomically(path: &Path, contents: &str) -> Result<()> {
    let tmp = path.with_extension("toml.raysandbox-tmp");
    std::fs::write(&tmp, contents).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("cannot replace {}", path.display()))
}
