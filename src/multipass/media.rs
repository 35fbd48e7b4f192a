//! The textures of a multipass shader's channels that come from files: 2D images (PNG,
//! JPEG) and cubemaps of six faces, decoded with limits, flipped as Shadertoy's `vflip`
//! asks, with a full mipmap chain made on the CPU; a visible placeholder for a file that
//! is missing or cannot be decoded, with the reason; and the keyboard's 256x3 texture.
//!
//! Rows as GL has them: the image's first row goes to the texture's first row, which GL
//! samples at v = 0, the bottom of the picture. Shadertoy's `vflip` (its default for
//! textures) uploads the picture bottom row first, so that it stands upright under
//! `fragCoord / iResolution`; it is applied here the same way, before the mipmaps.

use std::path::Path;

use image::RgbaImage;

use crate::keyboard::{KEYS, Keyboard};

/// The largest side of a channel's image, in pixels (Shadertoy's largest are 1024).
pub const MAX_SIDE: u32 = 8192;

/// An image and its mipmaps, level 0 first, down to 1x1.
#[derive(Clone, Debug)]
pub struct Mipmapped {
    pub levels: Vec<RgbaImage>,
}

impl Mipmapped {
    /// `image` with its mipmap chain: each level half the one before (rounded down,
    /// at least 1), filtered with a triangle kernel.
    pub fn new(image: RgbaImage) -> Mipmapped {
        let mut levels = vec![image];
        loop {
            let last = levels.last().expect("level 0 is there");
            let (w, h) = last.dimensions();
            if w == 1 && h == 1 {
                break;
            }
            let next = image::imageops::resize(
                last,
                (w / 2).max(1),
                (h / 2).max(1),
                image::imageops::FilterType::Triangle,
            );
            levels.push(next);
        }
        Mipmapped { levels }
    }

    /// Level 0's size.
    pub fn size(&self) -> [u32; 2] {
        let (w, h) = self.levels[0].dimensions();
        [w, h]
    }
}

/// Decodes the image at `path` (PNG or JPEG, told by its bytes), flipped when `vflip`.
pub fn load_image(path: &Path, vflip: bool) -> Result<RgbaImage, String> {
    let reader = image::ImageReader::open(path)
        .map_err(|e| format!("{}: cannot read the image: {e}", path.display()))?
        .with_guessed_format()
        .map_err(|e| format!("{}: cannot read the image: {e}", path.display()))?;
    let mut reader = reader;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_SIDE);
    limits.max_image_height = Some(MAX_SIDE);
    reader.limits(limits);
    let decoded = crate::guard::guarded("image", "decoding an image", || reader.decode())
        .map_err(|e| format!("{}: the image decoder failed: {}", path.display(), e.message))?
        .map_err(|e| format!("{}: cannot decode the image: {e}", path.display()))?;
    let mut image = decoded.to_rgba8();
    if vflip {
        image::imageops::flip_vertical_in_place(&mut image);
    }
    Ok(image)
}

/// What a missing or unreadable image shows: a magenta and black checker of 8x8
/// squares, 64 pixels square, unmistakable in any picture.
pub fn placeholder() -> RgbaImage {
    RgbaImage::from_fn(64, 64, |x, y| {
        if ((x / 8) + (y / 8)) % 2 == 0 {
            image::Rgba([255, 0, 255, 255])
        } else {
            image::Rgba([0, 0, 0, 255])
        }
    })
}

/// The six faces of a cubemap (+x, -x, +y, -y, +z, -z), each square and of one size.
pub fn load_cube(paths: &[std::path::PathBuf; 6], vflip: bool) -> Result<[RgbaImage; 6], String> {
    let mut faces = Vec::with_capacity(6);
    for path in paths {
        faces.push(load_image(path, vflip)?);
    }
    let size = faces[0].dimensions();
    for (path, face) in paths.iter().zip(&faces) {
        if face.width() != face.height() || face.dimensions() != size {
            return Err(format!(
                "{}: a cubemap face is {}x{}; all six must be square and of one size ({}x{} for the first)",
                path.display(),
                face.width(),
                face.height(),
                size.0,
                size.1
            ));
        }
    }
    Ok(faces.try_into().expect("six faces"))
}

/// Uploads `faces` (one for a 2D texture, six for a cube), each with its mipmaps, as an
/// 8-bit RGBA texture. The values are read as stored (no sRGB decoding), as Shadertoy
/// reads its textures by default.
pub fn upload(device: &wgpu::Device, queue: &wgpu::Queue, label: &str, faces: &[Mipmapped]) -> wgpu::Texture {
    let [width, height] = faces[0].size();
    let levels = faces[0].levels.len() as u32;
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width, height, depth_or_array_layers: faces.len() as u32 },
        mip_level_count: levels,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8Unorm,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    for (layer, face) in faces.iter().enumerate() {
        for (level, image) in face.levels.iter().enumerate() {
            let (w, h) = image.dimensions();
            queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &texture,
                    mip_level: level as u32,
                    origin: wgpu::Origin3d { x: 0, y: 0, z: layer as u32 },
                    aspect: wgpu::TextureAspect::All,
                },
                image.as_raw(),
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(4 * w),
                    rows_per_image: Some(h),
                },
                wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
            );
        }
    }
    texture
}

/// The keyboard's texture: 256x3, one byte a texel (read as `.x`).
pub fn keyboard_texture(device: &wgpu::Device) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("keyboard"),
        size: wgpu::Extent3d { width: KEYS as u32, height: 3, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::R8Unorm,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    })
}

/// Writes `keyboard`'s state into its texture.
pub fn write_keyboard(queue: &wgpu::Queue, texture: &wgpu::Texture, keyboard: &Keyboard) {
    queue.write_texture(
        texture.as_image_copy(),
        &keyboard.texels(),
        wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(KEYS as u32), rows_per_image: Some(3) },
        wgpu::Extent3d { width: KEYS as u32, height: 3, depth_or_array_layers: 1 },
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mipmap_chain_halves_down_to_one_pixel() {
        let chain = Mipmapped::new(RgbaImage::from_pixel(8, 3, image::Rgba([200, 100, 50, 255])));
        let sizes: Vec<(u32, u32)> = chain.levels.iter().map(RgbaImage::dimensions).collect();
        assert_eq!(sizes, [(8, 3), (4, 1), (2, 1), (1, 1)]);
        // A flat colour stays itself at every level.
        assert!(chain.levels.iter().all(|l| l.pixels().all(|p| p.0 == [200, 100, 50, 255])));
        assert_eq!(chain.size(), [8, 3]);
    }

    #[test]
    fn vflip_puts_the_first_row_last() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("rows.png");
        let image = RgbaImage::from_fn(2, 3, |_, y| image::Rgba([y as u8 * 100, 0, 0, 255]));
        image.save(&path).unwrap();
        assert_eq!(load_image(&path, false).unwrap().get_pixel(0, 0).0[0], 0);
        assert_eq!(load_image(&path, true).unwrap().get_pixel(0, 0).0[0], 200);
    }

    /// A JPEG is told by its bytes, whatever its name says, and decodes to RGBA.
    #[test]
    fn a_jpeg_decodes_whatever_its_name() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("photo.png");
        let grey = image::RgbImage::from_pixel(16, 8, image::Rgb([200, 200, 200]));
        grey.save_with_format(&path, image::ImageFormat::Jpeg).unwrap();
        let loaded = load_image(&path, false).unwrap();
        assert_eq!(loaded.dimensions(), (16, 8));
        let p = loaded.get_pixel(3, 3).0;
        assert!(p[..3].iter().all(|v| v.abs_diff(200) <= 2) && p[3] == 255, "{p:?}");
    }

    #[test]
    fn a_bad_image_says_which_file_and_why() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("missing.png");
        let e = load_image(&missing, true).unwrap_err();
        assert!(e.starts_with(&format!("{}: cannot read the image", missing.display())), "{e}");
        let garbage = dir.path().join("garbage.jpg");
        std::fs::write(&garbage, b"\xff\xd8\xff\xe0 not a jpeg").unwrap();
        let e = load_image(&garbage, true).unwrap_err();
        assert!(e.contains("garbage.jpg") && e.contains("decode"), "{e}");
        let p = placeholder();
        assert_eq!((p.get_pixel(0, 0).0, p.get_pixel(8, 0).0), ([255, 0, 255, 255], [0, 0, 0, 255]));
    }

    #[test]
    fn cube_faces_must_be_square_and_alike() {
        let dir = tempfile::tempdir().unwrap();
        let paths: [std::path::PathBuf; 6] = std::array::from_fn(|k| dir.path().join(format!("f{k}.png")));
        for (k, path) in paths.iter().enumerate() {
            let side = if k == 4 { 2 } else { 4 };
            RgbaImage::new(side, side).save(path).unwrap();
        }
        let e = load_cube(&paths, false).unwrap_err();
        assert!(e.contains("f4.png") && e.contains("2x2"), "{e}");
        RgbaImage::new(4, 4).save(&paths[4]).unwrap();
        assert_eq!(load_cube(&paths, false).unwrap().map(|f| f.dimensions()), [(4, 4); 6]);
    }
}
