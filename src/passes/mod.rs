//! A Shadertoy shader with all its tabs, as a description: its passes (Buffers A to D,
//! then Image, the order Shadertoy runs them every frame), the Common code every pass
//! starts with, and what each pass's four channels read. It comes from a manifest
//! ([`manifest`], TOML in the scene files' style) or from Shadertoy's JSON export
//! ([`shadertoy_json`]), and [`import`] writes one as files and a manifest.
//!
//! The sampler defaults are Shadertoy's: a buffer is read `linear`, `clamp`, not flipped;
//! a texture `mipmap`, `repeat`, flipped (`vflip`: its first row is the image's bottom,
//! as GL uploads it); the keyboard `nearest`, `clamp`.

pub mod import;
pub mod manifest;
pub mod shadertoy_json;

use std::path::PathBuf;

/// One of the passes, in the order they run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum PassKind {
    BufferA,
    BufferB,
    BufferC,
    BufferD,
    Image,
}

impl PassKind {
    /// Every pass, in the order they run.
    pub const ALL: [PassKind; 5] =
        [PassKind::BufferA, PassKind::BufferB, PassKind::BufferC, PassKind::BufferD, PassKind::Image];
    /// The buffers, in order.
    pub const BUFFERS: [PassKind; 4] =
        [PassKind::BufferA, PassKind::BufferB, PassKind::BufferC, PassKind::BufferD];

    /// Shadertoy's name of the tab ("Buffer A", "Image").
    pub fn title(self) -> &'static str {
        match self {
            PassKind::BufferA => "Buffer A",
            PassKind::BufferB => "Buffer B",
            PassKind::BufferC => "Buffer C",
            PassKind::BufferD => "Buffer D",
            PassKind::Image => "Image",
        }
    }

    /// The manifest's name for it (`buffer_a`, `image`): its table, and a channel's
    /// value that reads it.
    pub fn key(self) -> &'static str {
        match self {
            PassKind::BufferA => "buffer_a",
            PassKind::BufferB => "buffer_b",
            PassKind::BufferC => "buffer_c",
            PassKind::BufferD => "buffer_d",
            PassKind::Image => "image",
        }
    }

    /// The pass a manifest key names.
    pub fn from_key(key: &str) -> Option<PassKind> {
        PassKind::ALL.into_iter().find(|k| k.key() == key)
    }

    /// Whether a channel can read it (Image is shown, not read).
    pub fn is_buffer(self) -> bool {
        self != PassKind::Image
    }
}

/// How a channel's texels are filtered.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    Nearest,
    Linear,
    /// Linear between texels and between mipmap levels (trilinear).
    Mipmap,
}

/// What a channel reads outside 0..1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wrap {
    Clamp,
    Repeat,
}

impl Filter {
    pub const ALL: [Filter; 3] = [Filter::Nearest, Filter::Linear, Filter::Mipmap];

    /// The filter named `name` (a manifest's or Shadertoy's word), or why there is none.
    pub fn from_name(name: &str) -> Result<Filter, String> {
        Filter::ALL
            .into_iter()
            .find(|f| f.name() == name)
            .ok_or_else(|| format!("filter `{name}`: one of \"nearest\", \"linear\" or \"mipmap\""))
    }

    /// Its name in a manifest and in Shadertoy's JSON.
    pub fn name(self) -> &'static str {
        match self {
            Filter::Nearest => "nearest",
            Filter::Linear => "linear",
            Filter::Mipmap => "mipmap",
        }
    }
}

impl Wrap {
    pub const ALL: [Wrap; 2] = [Wrap::Clamp, Wrap::Repeat];

    /// The wrap named `name`, or why there is none.
    pub fn from_name(name: &str) -> Result<Wrap, String> {
        Wrap::ALL
            .into_iter()
            .find(|w| w.name() == name)
            .ok_or_else(|| format!("wrap `{name}`: \"clamp\" or \"repeat\""))
    }

    /// Its name in a manifest and in Shadertoy's JSON.
    pub fn name(self) -> &'static str {
        match self {
            Wrap::Clamp => "clamp",
            Wrap::Repeat => "repeat",
        }
    }
}

/// How a channel samples what it reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sampler {
    pub filter: Filter,
    pub wrap: Wrap,
    /// The image's rows flipped on upload, so that v = 0 is its bottom row (textures and
    /// cubemaps; a buffer is never flipped).
    pub vflip: bool,
}

impl Sampler {
    /// Shadertoy's default for a buffer.
    pub const BUFFER: Sampler = Sampler { filter: Filter::Linear, wrap: Wrap::Clamp, vflip: false };
    /// Shadertoy's default for a 2D texture.
    pub const TEXTURE: Sampler = Sampler { filter: Filter::Mipmap, wrap: Wrap::Repeat, vflip: true };
    /// Shadertoy's default for a cubemap.
    pub const CUBEMAP: Sampler = Sampler { filter: Filter::Mipmap, wrap: Wrap::Clamp, vflip: false };
    /// The keyboard's (its texels are read one by one).
    pub const KEYBOARD: Sampler = Sampler { filter: Filter::Nearest, wrap: Wrap::Clamp, vflip: false };
}

/// What a channel reads.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Input {
    /// Nothing: the channel reads black.
    None,
    /// A buffer's latest content (the previous frame's when it is this pass or a later
    /// one).
    Buffer(PassKind),
    /// A 2D texture from an image file.
    Texture(PathBuf),
    /// A cubemap from six face images, in the order +x, -x, +y, -y, +z, -z.
    Cubemap(Box<[PathBuf; 6]>),
    /// Shadertoy's 256×3 keyboard texture.
    Keyboard,
}

impl Input {
    /// What the channel reads, in a few words: "Buffer A", "texture rock.png",
    /// "cubemap sky_0.png..", "keyboard", "nothing".
    pub fn describe(&self) -> String {
        let name = |p: &PathBuf| {
            p.file_name().map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into())
        };
        match self {
            Input::None => "nothing".into(),
            Input::Buffer(kind) => kind.title().into(),
            Input::Texture(path) => format!("texture {}", name(path)),
            Input::Cubemap(faces) => format!("cubemap {}..", name(&faces[0])),
            Input::Keyboard => "keyboard".into(),
        }
    }

    /// The sampler Shadertoy gives this kind of input when nothing says otherwise.
    pub fn default_sampler(&self) -> Sampler {
        match self {
            Input::None | Input::Keyboard => Sampler::KEYBOARD,
            Input::Buffer(_) => Sampler::BUFFER,
            Input::Texture(_) => Sampler::TEXTURE,
            Input::Cubemap(_) => Sampler::CUBEMAP,
        }
    }
}

/// One channel: what it reads, and how.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Channel {
    pub input: Input,
    pub sampler: Sampler,
}

impl Channel {
    /// An empty channel.
    pub const NONE: Channel = Channel { input: Input::None, sampler: Sampler::KEYBOARD };

    /// `input` with its default sampler.
    pub fn of(input: Input) -> Channel {
        let sampler = input.default_sampler();
        Channel { input, sampler }
    }
}

/// A pass's code: a file, or text carried by the description (a JSON export's).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Source {
    File(PathBuf),
    /// `name` says where the text came from in messages (`shader.json (Buffer A)`).
    Text {
        name: String,
        text: String,
    },
}

/// One pass.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pass {
    pub kind: PassKind,
    pub source: Source,
    pub channels: [Channel; 4],
}

/// A whole shader: Common and the passes, in the order they run, Image last.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Graph {
    pub common: Option<Source>,
    pub passes: Vec<Pass>,
}

impl Graph {
    /// The pass of `kind`, if the shader has it.
    pub fn pass(&self, kind: PassKind) -> Option<&Pass> {
        self.passes.iter().find(|p| p.kind == kind)
    }

    /// Whether a pass of `reader` reading `buffer` sees the buffer's previous frame
    /// (the buffer is itself or runs after it) rather than this frame's.
    pub fn reads_previous_frame(reader: PassKind, buffer: PassKind) -> bool {
        buffer >= reader
    }

    /// The buffers some channel reads that the shader has no pass for: they read black.
    pub fn missing_buffers(&self) -> Vec<(PassKind, usize, PassKind)> {
        let mut missing = Vec::new();
        for pass in &self.passes {
            for (k, channel) in pass.channels.iter().enumerate() {
                if let Input::Buffer(buffer) = channel.input
                    && self.pass(buffer).is_none()
                {
                    missing.push((pass.kind, k, buffer));
                }
            }
        }
        missing
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_run_buffers_first_then_image() {
        assert!(PassKind::ALL.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(
            PassKind::ALL.map(PassKind::key),
            ["buffer_a", "buffer_b", "buffer_c", "buffer_d", "image"]
        );
        assert_eq!(PassKind::ALL.map(PassKind::title)[4], "Image");
        assert!(PassKind::ALL.iter().all(|k| PassKind::from_key(k.key()) == Some(*k)));
        assert_eq!(PassKind::from_key("Buffer A"), None);
        assert_eq!(PassKind::BUFFERS.map(PassKind::is_buffer), [true; 4]);
        assert!(!PassKind::Image.is_buffer());
    }

    /// Shadertoy's rule: a buffer that runs before the reader is this frame's; itself and
    /// the ones after it are last frame's.
    #[test]
    fn a_buffer_is_this_frames_only_when_it_runs_first() {
        use PassKind::*;
        assert!(!Graph::reads_previous_frame(BufferB, BufferA));
        assert!(Graph::reads_previous_frame(BufferB, BufferB));
        assert!(Graph::reads_previous_frame(BufferB, BufferC));
        assert!(!Graph::reads_previous_frame(Image, BufferD));
    }

    #[test]
    fn each_input_has_shadertoys_default_sampler() {
        assert_eq!(Channel::of(Input::Buffer(PassKind::BufferA)).sampler, Sampler::BUFFER);
        assert_eq!(Channel::of(Input::Texture("a.png".into())).sampler, Sampler::TEXTURE);
        assert_eq!(Channel::of(Input::Keyboard).sampler.filter, Filter::Nearest);
        assert!(Sampler::TEXTURE.vflip && !Sampler::BUFFER.vflip);
        assert_eq!(Filter::ALL.map(Filter::name), ["nearest", "linear", "mipmap"]);
        assert_eq!(Wrap::ALL.map(Wrap::name), ["clamp", "repeat"]);
    }

    #[test]
    fn channels_reading_a_buffer_without_a_pass_are_reported() {
        let pass = |kind, input| Pass {
            kind,
            source: Source::File("x".into()),
            channels: [Channel::of(input), Channel::NONE, Channel::NONE, Channel::NONE],
        };
        let graph = Graph {
            common: None,
            passes: vec![
                pass(PassKind::BufferA, Input::Buffer(PassKind::BufferA)),
                pass(PassKind::Image, Input::Buffer(PassKind::BufferC)),
            ],
        };
        assert_eq!(graph.missing_buffers(), [(PassKind::Image, 0, PassKind::BufferC)]);
        assert!(graph.pass(PassKind::BufferA).is_some() && graph.pass(PassKind::BufferB).is_none());
    }
}
