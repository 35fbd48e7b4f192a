//! Getting a GPU, and drawing to an offscreen texture that is read back as an image.
//!
//! [`Gpu::headless`] picks an adapter without a window (lavapipe on a machine without a
//! GPU; `WGPU_ADAPTER_NAME` and `WGPU_BACKEND` choose another), on an instance that never
//! contacts a display server. [`Offscreen`] is the
//! texture the CLI, the benchmarks and the tests render into through
//! [`Renderer::render`], and the readback that turns it into an [`image::RgbaImage`].

use crate::renderer::{FrameParams, RenderError, Renderer};

/// The texture format of offscreen renders: 8-bit sRGB, so the shader writes linear
/// colour and the hardware encodes it, as it does for a window's sRGB surface.
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// Why no GPU could be used.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter at all.
    #[error(
        "no GPU adapter found ({0}); for headless rendering install a software Vulkan driver, \
         e.g. `apt-get install mesa-vulkan-drivers` (lavapipe)"
    )]
    NoAdapter(String),
    /// `WGPU_ADAPTER_NAME` names no adapter.
    #[error("WGPU_ADAPTER_NAME={wanted:?} matches no adapter; available: {available}")]
    NoMatchingAdapter {
        /// The name asked for.
        wanted: String,
        /// The adapters found.
        available: String,
    },
    /// The adapter refused to give a device. The message includes wgpu's, which is
    /// therefore not also the error's source.
    #[error("the GPU adapter refused to create a device: {0}")]
    Device(wgpu::RequestDeviceError),
}

/// An adapter, its device and queue.
pub struct Gpu {
    /// The wgpu instance the adapter came from.
    pub instance: wgpu::Instance,
    /// The adapter in use.
    pub adapter: wgpu::Adapter,
    /// The logical device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

/// The window-system surface extensions an instance leaves out.
#[derive(Clone, Copy)]
enum WindowSystems {
    /// X11 and Wayland: an instance that never presents.
    All,
    /// Wayland only: a window on an X11 display.
    Wayland,
}

impl Gpu {
    /// The wgpu instance raysandbox uses: Vulkan, Metal or DX12 unless `WGPU_BACKEND`
    /// says otherwise (probing GL on a headless machine only prints EGL errors).
    pub fn instance() -> wgpu::Instance {
        let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle();
        descriptor.backends = wgpu::Backends::PRIMARY;
        wgpu::Instance::new(descriptor.with_env())
    }

    /// The wgpu instance of headless rendering, which never presents: where the backends
    /// are Vulkan's alone (the default on Linux and the BSDs, or `WGPU_BACKEND=vulkan`),
    /// a Vulkan instance without the window-system surface extensions (X11, Wayland);
    /// otherwise [`Gpu::instance`].
    ///
    /// With those extensions enabled, Mesa's Vulkan device-select layer connects to the
    /// Wayland compositor and the X server while it lists the GPUs, to put the one
    /// driving the display first; without a Wayland session libwayland then prints
    /// "error: XDG_RUNTIME_DIR is invalid or not set" on every render. A render to a
    /// PNG has no business with a display server.
    pub fn headless_instance() -> wgpu::Instance {
        Gpu::instance_leaving_out(WindowSystems::All, "raysandbox headless")
    }

    /// The wgpu instance of a window on an X11 display: [`Gpu::instance`], but where the
    /// backends are Vulkan's alone, without the Wayland surface extension, for the reason
    /// [`Gpu::headless_instance`] gives: with it, Mesa's device-select layer connects to
    /// a Wayland compositor that an X11 session does not have, and libwayland prints
    /// "error: XDG_RUNTIME_DIR is invalid or not set" twice at every start.
    pub fn x11_window_instance() -> wgpu::Instance {
        Gpu::instance_leaving_out(WindowSystems::Wayland, "raysandbox")
    }

    /// [`Gpu::instance`], but where the backends are Vulkan's alone (the default on
    /// Linux and the BSDs, or `WGPU_BACKEND=vulkan`) a Vulkan instance without the
    /// surface extensions of `left_out`.
    fn instance_leaving_out(left_out: WindowSystems, name: &'static str) -> wgpu::Instance {
        #[cfg(all(
            unix,
            not(target_vendor = "apple"),
            not(target_os = "android"),
            not(target_os = "netbsd")
        ))]
        {
            // PRIMARY on these systems is Vulkan; GL is the backend that needs a display.
            let backends = wgpu::Backends::PRIMARY.with_env();
            let extensions: &[&std::ffi::CStr] = match left_out {
                WindowSystems::All => &WINDOW_SYSTEMS,
                WindowSystems::Wayland => &[c"VK_KHR_wayland_surface"],
            };
            if backends.contains(wgpu::Backends::VULKAN)
                && !backends.contains(wgpu::Backends::GL)
                && let Some(instance) = vulkan_without(extensions, name)
            {
                return instance;
            }
        }
        let _ = (left_out, name); // used only where Vulkan is the default backend
        Gpu::instance()
    }

    /// Opens a device on the default adapter of [`Gpu::headless_instance`], or the one
    /// `WGPU_ADAPTER_NAME` names (a case-insensitive substring of the adapter's name).
    pub fn headless() -> Result<Gpu, GpuError> {
        Gpu::new(Gpu::headless_instance(), None)
    }

    /// Opens a device on an adapter of `instance` that can present to `surface` (when
    /// given). Timestamp queries are enabled where the adapter has them.
    pub fn new(instance: wgpu::Instance, surface: Option<&wgpu::Surface<'_>>) -> Result<Gpu, GpuError> {
        let adapter = pollster::block_on(pick_adapter(&instance, surface))?;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("raysandbox device"),
            // Timestamps for the panel's timings; filterable f32 textures for the buffers of
            // multipass shaders (src/multipass/runner.rs).
            required_features: adapter.features()
                & (wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::FLOAT32_FILTERABLE),
            // Ask for what the adapter has: large scenes need large storage buffers.
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(GpuError::Device)?;
        Ok(Gpu { instance, adapter, device, queue })
    }

    /// "name (backend, device type)" of the adapter, for reports.
    pub fn adapter_summary(&self) -> String {
        let info = self.adapter.get_info();
        format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type)
    }

    /// Blocks until the GPU has finished all submitted work.
    pub fn wait_idle(&self) {
        // An error here means the device was lost; the next call that uses it says so.
        let _ = self.device.poll(wgpu::PollType::wait_indefinitely());
    }
}

/// The window-system surface extensions of Vulkan on these systems.
#[cfg(all(unix, not(target_vendor = "apple"), not(target_os = "android"), not(target_os = "netbsd")))]
const WINDOW_SYSTEMS: [&std::ffi::CStr; 3] =
    [c"VK_KHR_xlib_surface", c"VK_KHR_xcb_surface", c"VK_KHR_wayland_surface"];

/// A Vulkan instance like the one wgpu makes, with wgpu's usual instance extensions
/// except `left_out`; `None` where Vulkan is unavailable (the caller then falls back to
/// wgpu's own instance, and its error if that fails too).
#[cfg(all(unix, not(target_vendor = "apple"), not(target_os = "android"), not(target_os = "netbsd")))]
fn vulkan_without(left_out: &[&std::ffi::CStr], name: &'static str) -> Option<wgpu::Instance> {
    use wgpu::hal;
    let descriptor = wgpu::InstanceDescriptor::new_without_display_handle().with_env();
    let hal_descriptor = hal::InstanceDescriptor {
        name,
        flags: descriptor.flags,
        memory_budget_thresholds: descriptor.memory_budget_thresholds,
        backend_options: descriptor.backend_options,
        telemetry: None,
        display: None,
    };
    let leave_out_window_systems: Box<hal::vulkan::CreateInstanceCallback<'_>> =
        Box::new(|args: hal::vulkan::CreateInstanceCallbackArgs<'_, '_, '_>| {
            args.extensions.retain(|extension| !left_out.contains(extension));
        });
    // SAFETY: the descriptor is the one `wgpu::Instance::new` would pass to wgpu-hal.
    // wgpu-hal asks callbacks not to remove extensions, because it may take an extension
    // that the driver offers to be enabled. It does not for these: it records the list
    // the instance was created with and checks that list before it makes an X11 or
    // Wayland surface (and the instances made here make none of the kinds left out).
    let instance =
        unsafe { hal::vulkan::Instance::init_with_callback(&hal_descriptor, Some(leave_out_window_systems)) };
    match instance {
        // SAFETY: a valid Vulkan instance, just created; wgpu owns it from here on.
        Ok(instance) => Some(unsafe { wgpu::Instance::from_hal::<hal::api::Vulkan>(instance) }),
        Err(error) => {
            log::debug!("no headless Vulkan instance ({error}); using wgpu's default instance");
            None
        }
    }
}

async fn pick_adapter(
    instance: &wgpu::Instance,
    surface: Option<&wgpu::Surface<'_>>,
) -> Result<wgpu::Adapter, GpuError> {
    if let Ok(wanted) = std::env::var("WGPU_ADAPTER_NAME") {
        let mut adapters = instance.enumerate_adapters(wgpu::Backends::all()).await;
        if let Some(surface) = surface {
            adapters.retain(|a| a.is_surface_supported(surface));
        }
        let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
        return adapters
            .into_iter()
            .find(|a| a.get_info().name.to_lowercase().contains(&wanted.to_lowercase()))
            .ok_or(GpuError::NoMatchingAdapter { wanted, available: names.join(", ") });
    }
    instance
        .request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::from_env().unwrap_or_default(),
            compatible_surface: surface,
            ..Default::default()
        })
        .await
        .map_err(|e| GpuError::NoAdapter(e.to_string()))
}

/// An offscreen colour target and the buffer its pixels are read back through.
pub struct Offscreen {
    format: wgpu::TextureFormat,
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    readback: wgpu::Buffer,
    size: [u32; 2],
    padded_row_bytes: u32,
}

impl Offscreen {
    /// A `width` x `height` target in [`OFFSCREEN_FORMAT`].
    pub fn new(device: &wgpu::Device, size: [u32; 2]) -> Result<Offscreen, RenderError> {
        Offscreen::with_format(device, size, OFFSCREEN_FORMAT)
    }

    /// A target in `format`, which must be an 8-bit RGBA or BGRA format (read back as
    /// RGBA either way): for renderers built for a window's surface format.
    pub fn with_format(
        device: &wgpu::Device,
        size: [u32; 2],
        format: wgpu::TextureFormat,
    ) -> Result<Offscreen, RenderError> {
        Offscreen::with_usage(device, size, format, wgpu::TextureUsages::empty())
    }

    fn with_usage(
        device: &wgpu::Device,
        size: [u32; 2],
        format: wgpu::TextureFormat,
        usage: wgpu::TextureUsages,
    ) -> Result<Offscreen, RenderError> {
        use wgpu::TextureFormat as F;
        if !matches!(format, F::Rgba8UnormSrgb | F::Rgba8Unorm | F::Bgra8UnormSrgb | F::Bgra8Unorm) {
            return Err(RenderError::Readback(format!(
                "cannot read back {format:?}: not 8-bit RGBA or BGRA"
            )));
        }
        let max = device.limits().max_texture_dimension_2d;
        let [width, height] = size;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::BadSize { width, height, max });
        }
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("offscreen target"),
            size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC | usage,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        // Rows of a texture-to-buffer copy must start at multiples of 256 bytes.
        let padded_row_bytes = (width * 4).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("offscreen readback"),
            size: u64::from(padded_row_bytes) * u64::from(height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Ok(Offscreen { format, texture, view, readback, size, padded_row_bytes })
    }

    /// The target's size in pixels.
    pub fn size(&self) -> [u32; 2] {
        self.size
    }

    /// The view to render into.
    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
    }

    /// The target's format.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    fn check_format(&self, renderer: &Renderer) -> Result<(), RenderError> {
        if renderer.target_format() == self.format {
            Ok(())
        } else {
            Err(RenderError::Pipeline(format!(
                "the renderer draws {:?} but the offscreen target is {:?}",
                renderer.target_format(),
                self.format
            )))
        }
    }

    /// Renders one frame into the target and waits for the GPU, without reading back.
    /// The frame's resolution is this target's size.
    pub fn render(&self, gpu: &Gpu, renderer: &Renderer, frame: &FrameParams) -> Result<(), RenderError> {
        self.check_format(renderer)?;
        let frame = FrameParams { resolution: self.size, ..*frame };
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("offscreen frame") });
        renderer.render(&gpu.queue, &mut encoder, &self.view, &frame);
        gpu.queue.submit([encoder.finish()]);
        gpu.wait_idle();
        Ok(())
    }

    /// Renders one frame and reads it back as an RGBA image (sRGB-encoded bytes).
    pub fn render_to_image(
        &self,
        gpu: &Gpu,
        renderer: &Renderer,
        frame: &FrameParams,
    ) -> Result<image::RgbaImage, RenderError> {
        self.render_after(gpu, renderer, frame, None)?;
        self.read_image(gpu, renderer)
    }

    /// A target that a later frame can also read as its previous frame
    /// ([`Renderer::history_bind_group`] of [`Offscreen::view`]).
    pub fn feedback(
        device: &wgpu::Device,
        size: [u32; 2],
        format: wgpu::TextureFormat,
    ) -> Result<Offscreen, RenderError> {
        Offscreen::with_usage(device, size, format, wgpu::TextureUsages::TEXTURE_BINDING)
    }

    /// Renders one frame with `previous` as its previous frame (black when `None`) and
    /// waits for the GPU.
    pub fn render_after(
        &self,
        gpu: &Gpu,
        renderer: &Renderer,
        frame: &FrameParams,
        previous: Option<&wgpu::BindGroup>,
    ) -> Result<(), RenderError> {
        self.check_format(renderer)?;
        let frame = FrameParams { resolution: self.size, ..*frame };
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("offscreen frame") });
        let extras = crate::renderer::RenderExtras { timestamps: None, history: previous };
        renderer.render_with(&gpu.queue, &mut encoder, &self.view, &frame, extras);
        gpu.queue.submit([encoder.finish()]);
        Ok(())
    }

    /// Reads the target back as an RGBA image, top row first (a GLSL renderer's
    /// bottom-up rows are flipped).
    pub fn read_image(&self, gpu: &Gpu, renderer: &Renderer) -> Result<image::RgbaImage, RenderError> {
        self.read_rows(gpu, renderer.rows_bottom_up())
    }

    /// Reads the target back as an RGBA image, top row first: flipped when its rows are
    /// `bottom_up` (GL's, as GLSL draws them).
    pub fn read_rows(&self, gpu: &Gpu, bottom_up: bool) -> Result<image::RgbaImage, RenderError> {
        read_back(gpu, &self.texture, &self.readback, self.padded_row_bytes, bottom_up)
    }

    /// Submits the copy of the target into its readback buffer, to be read by
    /// [`PendingRead::finish`] while the GPU goes on with later work.
    pub fn start_read(&self, gpu: &Gpu, bottom_up: bool) -> PendingRead<'_> {
        start_read(gpu, &self.texture, &self.readback, self.padded_row_bytes, bottom_up)
    }
}

/// Reads `texture`, an 8-bit RGBA or BGRA texture with `COPY_SRC` (a window's trace
/// target), back as an RGBA image, top row first: flipped when its rows are `bottom_up`.
pub fn read_texture(
    gpu: &Gpu,
    texture: &wgpu::Texture,
    bottom_up: bool,
) -> Result<image::RgbaImage, RenderError> {
    let padded = (texture.width() * 4).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
    let readback = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("texture readback"),
        size: u64::from(padded) * u64::from(texture.height()),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    read_back(gpu, texture, &readback, padded, bottom_up)
}

/// Copies `texture` into `readback` (rows `padded_row_bytes` apart) and reads it.
fn read_back(
    gpu: &Gpu,
    texture: &wgpu::Texture,
    readback: &wgpu::Buffer,
    padded_row_bytes: u32,
    bottom_up: bool,
) -> Result<image::RgbaImage, RenderError> {
    start_read(gpu, texture, readback, padded_row_bytes, bottom_up).finish(gpu)
}

/// Submits the copy of `texture` into `readback`, to be read later.
fn start_read<'t>(
    gpu: &Gpu,
    texture: &'t wgpu::Texture,
    readback: &'t wgpu::Buffer,
    padded_row_bytes: u32,
    bottom_up: bool,
) -> PendingRead<'t> {
    let (width, height) = (texture.width(), texture.height());
    let mut encoder = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("offscreen readback") });
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: readback,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded_row_bytes),
                rows_per_image: Some(height),
            },
        },
        wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
    );
    let submission = gpu.queue.submit([encoder.finish()]);
    PendingRead { texture, readback, padded_row_bytes, bottom_up, submission }
}

/// A target's copy into its readback buffer, submitted and not yet read: the GPU goes on
/// with later work (the next frame) while it waits.
pub struct PendingRead<'t> {
    texture: &'t wgpu::Texture,
    readback: &'t wgpu::Buffer,
    padded_row_bytes: u32,
    bottom_up: bool,
    submission: wgpu::SubmissionIndex,
}

impl PendingRead<'_> {
    /// Waits for the copy (not for work submitted after it) and reads the image, top
    /// row first.
    pub fn finish(self, gpu: &Gpu) -> Result<image::RgbaImage, RenderError> {
        let PendingRead { texture, readback, padded_row_bytes, bottom_up, submission } = self;
        let (width, height) = (texture.width(), texture.height());
        let slice = readback.slice(..);
        map_for_reading(gpu, &slice, submission)?;

        let row_bytes = (width * 4) as usize;
        let mut pixels = Vec::with_capacity(row_bytes * height as usize);
        {
            let mapped = slice.get_mapped_range().map_err(|e| RenderError::Readback(e.to_string()))?;
            for row in mapped.chunks_exact(padded_row_bytes as usize) {
                pixels.extend_from_slice(&row[..row_bytes]);
            }
        }
        readback.unmap();
        if matches!(texture.format(), wgpu::TextureFormat::Bgra8UnormSrgb | wgpu::TextureFormat::Bgra8Unorm) {
            for pixel in pixels.chunks_exact_mut(4) {
                pixel.swap(0, 2);
            }
        }
        let mut image =
            image::RgbaImage::from_raw(width, height, pixels).expect("buffer holds width * height pixels");
        if bottom_up {
            image::imageops::flip_vertical_in_place(&mut image);
        }
        Ok(image)
    }
}

/// Maps `slice` of a MAP_READ buffer once `submission` (the copy into it) is done.
pub fn map_for_reading(
    gpu: &Gpu,
    slice: &wgpu::BufferSlice<'_>,
    submission: wgpu::SubmissionIndex,
) -> Result<(), RenderError> {
    let (sender, receiver) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |result| {
        let _ = sender.send(result);
    });
    let wait = wgpu::PollType::Wait { submission_index: Some(submission), timeout: None };
    gpu.device.poll(wait).map_err(|e| RenderError::Readback(e.to_string()))?;
    receiver
        .recv()
        .map_err(|e| RenderError::Readback(e.to_string()))?
        .map_err(|e| RenderError::Readback(e.to_string()))
}

/// The frames of a sequence read back one frame behind the drawing, so that frame k's
/// copy and readback overlap frame k + 1's drawing: each frame's target must not be drawn
/// into again until its read is finished (two targets taking turns do that).
#[derive(Default)]
pub struct ReadBehind<'t> {
    pending: Option<(u32, PendingRead<'t>)>,
}

impl<'t> ReadBehind<'t> {
    /// Queues frame `k`'s read and hands the frame before it, read, to `each`, which says
    /// whether to go on (when it says no, frame `k` is dropped).
    pub fn push(
        &mut self,
        gpu: &Gpu,
        k: u32,
        read: PendingRead<'t>,
        each: &mut impl FnMut(u32, image::RgbaImage) -> bool,
    ) -> Result<bool, RenderError> {
        let Some((j, earlier)) = self.pending.replace((k, read)) else { return Ok(true) };
        let go_on = each(j, earlier.finish(gpu)?);
        if !go_on {
            self.pending = None;
        }
        Ok(go_on)
    }

    /// Hands the last frame to `each`.
    pub fn finish(
        self,
        gpu: &Gpu,
        each: &mut impl FnMut(u32, image::RgbaImage) -> bool,
    ) -> Result<(), RenderError> {
        if let Some((j, last)) = self.pending {
            each(j, last.finish(gpu)?);
        }
        Ok(())
    }
}

/// Renders `frame` of the renderer's scene offscreen at `frame.resolution`, in the
/// renderer's format, and reads it back: the one-shot path of the CLI, the tests and the
/// viewer's PNG key.
pub fn render_image(
    gpu: &Gpu,
    renderer: &Renderer,
    frame: &FrameParams,
) -> Result<image::RgbaImage, RenderError> {
    Offscreen::with_format(&gpu.device, frame.resolution, renderer.target_format())?
        .render_to_image(gpu, renderer, frame)
}

/// Renders `frames` frames (at least one) from `first`, 1/60 s apart, each reading the
/// one before as its previous frame (the first reads black), and reads back the last:
/// `render --frames`, for feedback shaders.
pub fn render_sequence(
    gpu: &Gpu,
    renderer: &Renderer,
    first: &FrameParams,
    frames: u32,
) -> Result<image::RgbaImage, RenderError> {
    let last = frames.max(1) - 1;
    let targets = sequence_targets(gpu, renderer, first.resolution)?;
    let mut image = None;
    walk_sequence(
        gpu,
        renderer,
        &targets,
        frames,
        |k| sequence_frame(first, k),
        |k, target| {
            if k == last {
                image = Some(target.read_image(gpu, renderer)?);
            }
            Ok(true)
        },
    )?;
    Ok(image.expect("the last frame is drawn"))
}

/// Draws `frames` frames (at least one), frame k with `frame_at(k)` (all of the same
/// size), each reading the one before as its previous frame, and hands each, read back,
/// to `each`, which says whether to go on: `raysandbox record`. Frame k is read back
/// while frame k + 1 draws ([`ReadBehind`]).
pub fn draw_sequence(
    gpu: &Gpu,
    renderer: &Renderer,
    frames: u32,
    frame_at: impl Fn(u32) -> FrameParams,
    mut each: impl FnMut(u32, image::RgbaImage) -> bool,
) -> Result<(), RenderError> {
    let targets = sequence_targets(gpu, renderer, frame_at(0).resolution)?;
    let bottom_up = renderer.rows_bottom_up();
    let mut behind = ReadBehind::default();
    walk_sequence(gpu, renderer, &targets, frames, frame_at, |k, target| {
        behind.push(gpu, k, target.start_read(gpu, bottom_up), &mut each)
    })?;
    behind.finish(gpu, &mut each)
}

/// The two targets of a sequence, which take turns as the other's previous frame.
fn sequence_targets(gpu: &Gpu, renderer: &Renderer, size: [u32; 2]) -> Result<[Offscreen; 2], RenderError> {
    let format = renderer.target_format();
    Ok([Offscreen::feedback(&gpu.device, size, format)?, Offscreen::feedback(&gpu.device, size, format)?])
}

/// The frames of a sequence, each drawn into one of the two `targets`, which take turns
/// as the other's previous frame; `after` sees the target of each frame and says whether
/// to go on.
fn walk_sequence<'t>(
    gpu: &Gpu,
    renderer: &Renderer,
    targets: &'t [Offscreen; 2],
    frames: u32,
    frame_at: impl Fn(u32) -> FrameParams,
    mut after: impl FnMut(u32, &'t Offscreen) -> Result<bool, RenderError>,
) -> Result<(), RenderError> {
    let histories = targets.each_ref().map(|t| renderer.history_bind_group(&gpu.device, t.view()));
    for k in 0..frames.max(1) {
        let frame = frame_at(k);
        // The other target is the previous frame: on the first, black (wgpu clears a
        // texture before its first use) and as large as the image, as the viewer's is
        // and as Shadertoy's buffer is on its first frame.
        let previous = &histories[((k + 1) % 2) as usize];
        let target = &targets[(k % 2) as usize];
        target.render_after(gpu, renderer, &frame, Some(previous))?;
        if !after(k, target)? {
            break;
        }
    }
    Ok(())
}

/// The frame rate of `render --frames` and `snapshot`'s sequences.
pub const SEQUENCE_FPS: f64 = 60.0;

/// Frame `k` of a headless sequence from `first`: 1/60 s apart, `frame_index` counting
/// on, the mouse held (Shadertoy's press is new on the first frame only).
pub fn sequence_frame(first: &FrameParams, k: u32) -> FrameParams {
    sequence_frame_at(first, k, SEQUENCE_FPS)
}

/// Frame `k` of a sequence from `first` at `fps`: the clock `first.time + k / fps`
/// (worked out in f64 and rounded once, so that frame k's clock is the f32 nearest to
/// its time, as `render --time` takes it), `iTimeDelta` `1 / fps`.
pub fn sequence_frame_at(first: &FrameParams, k: u32, fps: f64) -> FrameParams {
    FrameParams {
        time: (f64::from(first.time) + f64::from(k) / fps) as f32,
        time_delta: (1.0 / fps) as f32,
        frame_index: first.frame_index + k,
        clicks: if k == 0 {
            first.clicks
        } else {
            [first.clicks[0], first.clicks[1], first.clicks[2], -first.clicks[3].abs()]
        },
        ..*first
    }
}

/// The camera ray's hit distance for every pixel (row-major; [`crate::reference::NO_HIT`]
/// as f32 for a miss), from a renderer built with `Output::Distance` for `Rgba8Unorm`:
/// the f32 bits come back exactly.
pub fn render_distances(
    gpu: &Gpu,
    renderer: &Renderer,
    frame: &FrameParams,
) -> Result<Vec<f32>, RenderError> {
    let image = render_image(gpu, renderer, frame)?;
    Ok(image.pixels().map(|p| f32::from_bits(u32::from_le_bytes(p.0))).collect())
}
