//! The accuracy knobs users trade speed against (docs/design.md §3, §4, §6.5, §7): how spheres and
//! triangles are intersected, how secondary rays leave a surface, how many bounces a ray
//! makes and how glass weighs reflection against refraction.
//!
//! Each knob becomes a pipeline-overridable constant of `shaders/raytrace.wgsl`, so the
//! variant not chosen is folded away when the pipeline is built, and the f64 reference
//! implements every variant under the same name. They are set in a scene's `[render]`
//! table, on the command line, and in the viewer's panel.

use std::fmt;

use serde::{Deserialize, Serialize};

/// How rays are intersected with spheres. The discriminants are the values of the
/// shader's `SPHERE_FORM` (its `SPHERE_*` constants; tests/suite/shader_layout.rs checks
/// them).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum SphereForm {
    /// The lecture's quadratic formula: loses all precision far from the sphere.
    #[default]
    Lecture = 0,
    /// Ray Tracing Gems ch. 7: perpendicular-vector discriminant and the `q` root trick.
    Stable = 1,
}

/// How rays are intersected with triangles. The discriminants are the values of the
/// shader's `TRIANGLE_FORM` (its `TRIANGLE_*` constants).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum TriangleForm {
    /// The lecture's Cramer's rule: cracks on shared edges.
    #[default]
    Cramer = 0,
    /// Möller–Trumbore (1997), with its absolute determinant epsilon.
    MollerTrumbore = 1,
    /// Woop, Benthin, Wald (2013): no cracks on shared edges or vertices.
    Watertight = 2,
}

/// Where shadow rays start. The discriminants are the values of the shader's
/// `OFFSET_METHOD` (its `OFFSET_FIXED` and `OFFSET_SCALE_AWARE`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum OffsetMethod {
    /// A fixed 1e-4 along the normal: right for scenes of size ~1 near the origin.
    #[default]
    Fixed = 0,
    /// Wächter & Binder (Ray Tracing Gems ch. 6): a number of ulps along the normal.
    ScaleAware = 1,
}

/// How glass splits light between its reflected and refracted rays (docs/design.md
/// §7.3). The discriminants are the values of the shader's `FRESNEL` (its `FRESNEL_*`
/// constants).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Fresnel {
    /// Schlick's approximation: a fifth power instead of the full equations. Reflects a
    /// little even where the indices match.
    #[default]
    Schlick = 0,
    /// The dielectric Fresnel equations, unpolarised (the mean of s and p).
    Exact = 1,
}

/// How rays find the objects they might hit (docs/design.md §9). The discriminants are
/// the values of the shader's `ACCEL` (its `ACCEL_*` constants).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Accel {
    /// The lecture's loop: every ray tests every sphere and every triangle.
    None = 0,
    /// A bounding volume hierarchy (binned SAH) over spheres and triangles together.
    #[default]
    Bvh = 1,
}

impl Accel {
    /// Every variant.
    pub const ALL: [Accel; 2] = [Accel::None, Accel::Bvh];
}

impl fmt::Display for Accel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Accel::None => "none",
            Accel::Bvh => "bvh",
        })
    }
}

impl Fresnel {
    /// Every variant.
    pub const ALL: [Fresnel; 2] = [Fresnel::Schlick, Fresnel::Exact];
}

impl fmt::Display for Fresnel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Fresnel::Schlick => "schlick",
            Fresnel::Exact => "exact",
        })
    }
}

/// The most bounces a ray makes (`depth`): the shader's `MAX_DEPTH`, which sizes its ray
/// stack.
pub const MAX_DEPTH: u32 = 16;

/// The bounces of a scene that gives no `depth`.
pub const DEFAULT_DEPTH: u32 = 5;

fn default_depth() -> u32 {
    DEFAULT_DEPTH
}

/// `depth` as the file gives it: a number in 0..=MAX_DEPTH, refused where it stands (a
/// serde error inside a value is located at that value).
fn bounded_depth<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<u32, D::Error> {
    let depth = i64::deserialize(deserializer)?;
    u32::try_from(depth).ok().filter(|d| *d <= MAX_DEPTH).ok_or_else(|| {
        serde::de::Error::custom(format!(
            "depth = {depth} is out of range: 0 (direct lighting only) to {MAX_DEPTH} bounces"
        ))
    })
}

/// The full set of knobs of one render.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Accuracy {
    /// Sphere intersection.
    #[serde(default, deserialize_with = "variant_or_auto")]
    pub sphere: SphereForm,
    /// Triangle intersection.
    #[serde(default, deserialize_with = "variant_or_auto")]
    pub triangle: TriangleForm,
    /// Secondary-ray origin offset.
    #[serde(default, deserialize_with = "variant_or_auto")]
    pub offset: OffsetMethod,
    /// Camera rays per pixel, on a stratified jittered grid: a perfect square (1, 4, 9,
    /// 16, ...). 1 samples the pixel centre, as the lecture does.
    #[serde(default = "one")]
    pub samples: u32,
    /// Bounces: how many mirror or glass interactions a ray follows (0: direct lighting
    /// only), at most [`MAX_DEPTH`]. A ray cut off there carries no more light (black).
    #[serde(default = "default_depth", deserialize_with = "bounded_depth")]
    pub depth: u32,
    /// How glass weighs reflection against refraction.
    #[serde(default)]
    pub fresnel: Fresnel,
    /// How rays find the objects: brute force or the BVH.
    #[serde(default, deserialize_with = "variant_or_auto")]
    pub accel: Accel,
    /// Progressive accumulation (the viewer's, not a scene setting): compiles in the
    /// jitter and the running mean with the previous frame.
    #[serde(skip)]
    pub progressive: bool,
    /// The thin-lens code is compiled in (`THIN_LENS`, docs/design.md §1.8): set when the
    /// scene's camera has an aperture, not a `[render]` setting. Off, the pipeline is
    /// the pinhole's.
    #[serde(skip)]
    pub lens: bool,
}

/// A knob's variant, or `"auto"`: the default here, decided afterwards for the scene
/// (`AutoKnobs::of_file` says which knobs are auto, src/auto.rs).
fn variant_or_auto<'de, D, T>(deserializer: D) -> Result<T, D::Error>
where
    D: serde::Deserializer<'de>,
    T: Deserialize<'de> + Default,
{
    use serde::de::{Error, IntoDeserializer};
    let text = String::deserialize(deserializer)?;
    if text == "auto" {
        return Ok(T::default());
    }
    T::deserialize(text.as_str().into_deserializer())
        .map_err(|e: D::Error| D::Error::custom(format!("{e}, or `auto`")))
}

fn one() -> u32 {
    1
}

/// The largest samples per pixel accepted (32 x 32).
pub const MAX_SAMPLES: u32 = 1024;

/// Whether `n` is a valid samples-per-pixel count: a perfect square in 1..=MAX_SAMPLES.
pub fn valid_samples(n: u32) -> bool {
    (1..=MAX_SAMPLES).contains(&n) && samples_per_axis(n) * samples_per_axis(n) == n
}

/// The side of the stratification grid for `n` samples.
pub fn samples_per_axis(n: u32) -> u32 {
    (f64::from(n).sqrt().round() as u32).max(1)
}

impl Default for Accuracy {
    /// The lecture's forms, a fixed offset, one sample at the pixel centre.
    fn default() -> Self {
        Accuracy {
            sphere: SphereForm::default(),
            triangle: TriangleForm::default(),
            offset: OffsetMethod::default(),
            samples: 1,
            depth: DEFAULT_DEPTH,
            fresnel: Fresnel::default(),
            accel: Accel::default(),
            progressive: false,
            lens: false,
        }
    }
}

impl SphereForm {
    /// Every variant, for benchmarks and the panel.
    pub const ALL: [SphereForm; 2] = [SphereForm::Lecture, SphereForm::Stable];
}

impl TriangleForm {
    /// Every variant.
    pub const ALL: [TriangleForm; 3] =
        [TriangleForm::Cramer, TriangleForm::MollerTrumbore, TriangleForm::Watertight];
}

impl OffsetMethod {
    /// Every variant.
    pub const ALL: [OffsetMethod; 2] = [OffsetMethod::Fixed, OffsetMethod::ScaleAware];
}

impl Accuracy {
    /// The pipeline constants of `shaders/raytrace.wgsl` for these knobs.
    pub fn constants(&self) -> [(&'static str, f64); 9] {
        [
            ("PROGRESSIVE", f64::from(u8::from(self.progressive))),
            ("THIN_LENS", f64::from(u8::from(self.lens))),
            ("SPHERE_FORM", self.sphere as u32 as f64),
            ("TRIANGLE_FORM", self.triangle as u32 as f64),
            ("OFFSET_METHOD", self.offset as u32 as f64),
            ("SAMPLES_PER_AXIS", f64::from(samples_per_axis(self.samples))),
            ("DEPTH", f64::from(self.depth.min(MAX_DEPTH))),
            ("FRESNEL", self.fresnel as u32 as f64),
            ("ACCEL", self.accel as u32 as f64),
        ]
    }
}

impl fmt::Display for SphereForm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            SphereForm::Lecture => "lecture",
            SphereForm::Stable => "stable",
        })
    }
}

impl fmt::Display for TriangleForm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            TriangleForm::Cramer => "cramer",
            TriangleForm::MollerTrumbore => "moller-trumbore",
            TriangleForm::Watertight => "watertight",
        })
    }
}

impl fmt::Display for OffsetMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            OffsetMethod::Fixed => "fixed",
            OffsetMethod::ScaleAware => "scale-aware",
        })
    }
}

impl fmt::Display for Accuracy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "sphere {}, triangle {}, offset {}, {} spp, depth {}, fresnel {}, accel {}",
            self.sphere, self.triangle, self.offset, self.samples, self.depth, self.fresnel, self.accel
        )
    }
}

/// Knobs chosen by the user (command line, panel) rather than the scene file: each one
/// set wins over the file's `[render]` table, also when the file reloads; the ones left
/// `None` follow the file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Knobs {
    /// Sphere intersection.
    pub sphere: Option<SphereForm>,
    /// Triangle intersection.
    pub triangle: Option<TriangleForm>,
    /// Shadow-ray origin offset.
    pub offset: Option<OffsetMethod>,
    /// Samples per pixel.
    pub samples: Option<u32>,
    /// Bounces.
    pub depth: Option<u32>,
    /// Fresnel weights of glass.
    pub fresnel: Option<Fresnel>,
    /// Brute force or the BVH.
    pub accel: Option<Accel>,
    /// The knobs set back to `auto` (`--sphere auto`, the panel's auto button): they are
    /// decided for the scene and view even where the file chose a variant.
    pub auto: AutoKnobs,
}

impl Knobs {
    /// The knobs a `[render]`-style table sets, read exactly as a scene file's `[render]`
    /// table is ([`Accuracy`]'s names, variants, bounds and `"auto"`): scene files and
    /// snapshot cases share this one reading. A key set to `"auto"` follows `auto`;
    /// keys not given follow the scene.
    pub fn from_table(table: &toml::Table) -> Result<Knobs, String> {
        let accuracy: Accuracy = toml::Value::Table(table.clone())
            .try_into()
            .map_err(|e: toml::de::Error| e.message().to_string())?;
        if !valid_samples(accuracy.samples) {
            return Err(format!(
                "`samples = {}`: give a square number of samples per pixel, 1..={MAX_SAMPLES} (1, 4, 9, 16, ...)",
                accuracy.samples
            ));
        }
        let auto = |key: &str| table.get(key).is_some_and(|v| v.as_str() == Some("auto"));
        let chosen = |key: &str| table.contains_key(key) && !auto(key);
        Ok(Knobs {
            sphere: chosen("sphere").then_some(accuracy.sphere),
            triangle: chosen("triangle").then_some(accuracy.triangle),
            offset: chosen("offset").then_some(accuracy.offset),
            samples: chosen("samples").then_some(accuracy.samples),
            depth: chosen("depth").then_some(accuracy.depth),
            fresnel: chosen("fresnel").then_some(accuracy.fresnel),
            accel: chosen("accel").then_some(accuracy.accel),
            auto: AutoKnobs {
                sphere: auto("sphere"),
                triangle: auto("triangle"),
                offset: auto("offset"),
                accel: auto("accel"),
            },
        })
    }

    /// Which knobs follow `auto`, given the file's: a chosen variant never does, a knob
    /// set to auto always does, the others as the file says.
    pub fn apply_auto(&self, file: AutoKnobs) -> AutoKnobs {
        let pick = |chosen: bool, auto: bool, file: bool| !chosen && (auto || file);
        AutoKnobs {
            sphere: pick(self.sphere.is_some(), self.auto.sphere, file.sphere),
            triangle: pick(self.triangle.is_some(), self.auto.triangle, file.triangle),
            offset: pick(self.offset.is_some(), self.auto.offset, file.offset),
            accel: pick(self.accel.is_some(), self.auto.accel, file.accel),
        }
    }

    /// The file's knobs with the user's chosen ones in their place.
    pub fn apply(&self, file: Accuracy) -> Accuracy {
        Accuracy {
            sphere: self.sphere.unwrap_or(file.sphere),
            triangle: self.triangle.unwrap_or(file.triangle),
            offset: self.offset.unwrap_or(file.offset),
            samples: self.samples.unwrap_or(file.samples),
            depth: self.depth.unwrap_or(file.depth),
            fresnel: self.fresnel.unwrap_or(file.fresnel),
            accel: self.accel.unwrap_or(file.accel),
            progressive: file.progressive,
            lens: file.lens,
        }
    }

    /// The panel moved knobs into or out of `auto` (`from` to `to`): one set to auto is
    /// no longer chosen; one taken out of auto is chosen at its variant in `accuracy`.
    pub fn choose_auto(&mut self, from: AutoKnobs, to: AutoKnobs, accuracy: Accuracy) {
        fn one<T>(chosen: &mut Option<T>, auto: &mut bool, from: bool, to: bool, variant: T) {
            if to && !from {
                *chosen = None;
            } else if from && !to {
                *chosen = Some(variant);
            }
            *auto = to;
        }
        one(&mut self.sphere, &mut self.auto.sphere, from.sphere, to.sphere, accuracy.sphere);
        one(&mut self.triangle, &mut self.auto.triangle, from.triangle, to.triangle, accuracy.triangle);
        one(&mut self.offset, &mut self.auto.offset, from.offset, to.offset, accuracy.offset);
        one(&mut self.accel, &mut self.auto.accel, from.accel, to.accel, accuracy.accel);
    }

    /// Marks as chosen every knob in which `to` differs from `from` (an edit in the
    /// panel), keeping earlier choices.
    pub fn choose_changes(&mut self, from: Accuracy, to: Accuracy) {
        if to.sphere != from.sphere {
            self.sphere = Some(to.sphere);
        }
        if to.triangle != from.triangle {
            self.triangle = Some(to.triangle);
        }
        if to.offset != from.offset {
            self.offset = Some(to.offset);
        }
        if to.samples != from.samples {
            self.samples = Some(to.samples);
        }
        if to.depth != from.depth {
            self.depth = Some(to.depth);
        }
        if to.fresnel != from.fresnel {
            self.fresnel = Some(to.fresnel);
        }
        if to.accel != from.accel {
            self.accel = Some(to.accel);
        }
    }
}

/// Which knobs follow `auto`: those the file, the command line and the panel left open.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct AutoKnobs {
    pub sphere: bool,
    pub triangle: bool,
    pub offset: bool,
    pub accel: bool,
}

impl AutoKnobs {
    /// Every knob automatic: a scene file with no `[render]` choice.
    pub const ALL: AutoKnobs = AutoKnobs { sphere: true, triangle: true, offset: true, accel: true };
    /// None automatic: every knob as given (scenes built in code, the fixtures).
    pub const NONE: AutoKnobs = AutoKnobs { sphere: false, triangle: false, offset: false, accel: false };

    /// Whether any knob follows `auto`.
    pub fn any(&self) -> bool {
        self.sphere || self.triangle || self.offset || self.accel
    }

    /// The knobs a scene file leaves to `auto`: those its `[render]` table does not set
    /// or sets to `"auto"`. `source` was validated before.
    pub fn of_file(source: &str) -> AutoKnobs {
        let render = source.parse::<toml::Table>().ok().and_then(|t| t.get("render").cloned());
        let open = |knob: &str| match render.as_ref().and_then(|r| r.get(knob)) {
            None => true,
            Some(value) => value.as_str() == Some("auto"),
        };
        AutoKnobs {
            sphere: open("sphere"),
            triangle: open("triangle"),
            offset: open("offset"),
            accel: open("accel"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `[render]`-style table as snapshot cases give it: chosen variants, `"auto"`,
    /// keys left to the scene, and the scene file's own errors.
    #[test]
    fn knobs_read_from_a_table_as_render_is() {
        let table = |text: &str| text.parse::<toml::Table>().unwrap();
        let knobs =
            Knobs::from_table(&table("sphere = \"auto\"\ntriangle = \"watertight\"\nsamples = 4\n")).unwrap();
        assert_eq!(
            (knobs.sphere, knobs.triangle, knobs.samples, knobs.offset),
            (None, Some(TriangleForm::Watertight), Some(4), None)
        );
        assert!(knobs.auto.sphere && !knobs.auto.triangle && !knobs.auto.offset);
        assert_eq!(Knobs::from_table(&toml::Table::new()).unwrap(), Knobs::default());
        assert!(Knobs::from_table(&table("samples = 3\n")).unwrap_err().contains("square"));
        assert!(Knobs::from_table(&table("spere = \"stable\"\n")).unwrap_err().contains("spere"));
        assert!(Knobs::from_table(&table("depth = 99\n")).is_err());
    }

    #[test]
    fn constants_number_the_variants_as_the_shader_does() {
        let a = Accuracy {
            sphere: SphereForm::Stable,
            triangle: TriangleForm::Watertight,
            offset: OffsetMethod::ScaleAware,
            samples: 9,
            depth: 7,
            fresnel: Fresnel::Exact,
            accel: Accel::None,
            progressive: false,
            lens: true,
        };
        assert_eq!(
            a.constants(),
            [
                ("PROGRESSIVE", 0.0),
                ("THIN_LENS", 1.0),
                ("SPHERE_FORM", 1.0),
                ("TRIANGLE_FORM", 2.0),
                ("OFFSET_METHOD", 1.0),
                ("SAMPLES_PER_AXIS", 3.0),
                ("DEPTH", 7.0),
                ("FRESNEL", 1.0),
                ("ACCEL", 0.0)
            ]
        );
        assert_eq!(Accuracy::default().constants()[5], ("SAMPLES_PER_AXIS", 1.0));
        assert!(
            valid_samples(1)
                && valid_samples(16)
                && !valid_samples(0)
                && !valid_samples(8)
                && !valid_samples(4096)
        );
    }

    #[test]
    fn chosen_knobs_win_over_the_file_and_the_rest_follow_it() {
        let mut knobs = Knobs { sphere: Some(SphereForm::Stable), ..Knobs::default() };
        let file = Accuracy { triangle: TriangleForm::Watertight, ..Accuracy::default() };
        let applied = knobs.apply(file);
        assert_eq!((applied.sphere, applied.triangle), (SphereForm::Stable, TriangleForm::Watertight));
        // A panel edit of the offset is a choice; the file's later samples still apply.
        knobs.choose_changes(applied, Accuracy { offset: OffsetMethod::ScaleAware, ..applied });
        let reloaded =
            knobs.apply(Accuracy { sphere: SphereForm::Lecture, samples: 4, ..Accuracy::default() });
        assert_eq!(reloaded.sphere, SphereForm::Stable);
        assert_eq!(reloaded.offset, OffsetMethod::ScaleAware);
        assert_eq!(reloaded.samples, 4);
        assert_eq!(reloaded.triangle, TriangleForm::Cramer);
    }

    #[test]
    fn every_variant_prints_the_name_the_command_line_and_files_take() {
        let names: Vec<String> = SphereForm::ALL
            .iter()
            .map(ToString::to_string)
            .chain(TriangleForm::ALL.iter().map(ToString::to_string))
            .chain(OffsetMethod::ALL.iter().map(ToString::to_string))
            .chain(Fresnel::ALL.iter().map(ToString::to_string))
            .chain(Accel::ALL.iter().map(ToString::to_string))
            .collect();
        assert_eq!(
            names,
            [
                "lecture",
                "stable",
                "cramer",
                "moller-trumbore",
                "watertight",
                "fixed",
                "scale-aware",
                "schlick",
                "exact",
                "none",
                "bvh"
            ]
        );
        assert_eq!(
            Accuracy { samples: 4, depth: 3, ..Accuracy::default() }.to_string(),
            "sphere lecture, triangle cramer, offset fixed, 4 spp, depth 3, fresnel schlick, accel bvh"
        );
    }

    /// `[render]` parsed alone, as a scene file's table is.
    fn parse(text: &str) -> Result<Accuracy, String> {
        toml::from_str::<Accuracy>(text).map_err(|e| e.message().to_string())
    }

    #[test]
    fn a_render_table_defaults_to_one_sample_and_five_bounces_and_bounds_depth() {
        let empty = parse("").unwrap();
        assert_eq!((empty.samples, empty.depth), (1, DEFAULT_DEPTH));
        assert_eq!(parse("depth = 0").unwrap().depth, 0);
        assert_eq!(parse("depth = 16").unwrap().depth, MAX_DEPTH);
        assert_eq!(parse("depth = 2").unwrap().depth, 2);
        for bad in ["depth = 17", "depth = -1"] {
            let message = parse(bad).unwrap_err();
            assert!(message.contains("out of range: 0 (direct lighting only) to 16"), "{bad}: {message}");
        }
    }

    #[test]
    fn auto_takes_the_default_variant_and_other_names_are_refused_with_auto_offered() {
        let a = parse("sphere = \"auto\"\ntriangle = \"auto\"\naccel = \"auto\"").unwrap();
        assert_eq!((a.sphere, a.triangle, a.accel), (SphereForm::Lecture, TriangleForm::Cramer, Accel::Bvh));
        let chosen = parse("sphere = \"stable\"\naccel = \"none\"\noffset = \"scale-aware\"").unwrap();
        assert_eq!(
            (chosen.sphere, chosen.accel, chosen.offset),
            (SphereForm::Stable, Accel::None, OffsetMethod::ScaleAware)
        );
        let message = parse("sphere = \"round\"").unwrap_err();
        assert!(message.contains("round") && message.ends_with(", or `auto`"), "{message}");
    }

    #[test]
    fn samples_must_be_perfect_squares_up_to_the_limit() {
        for n in [1, 4, 9, 16, 25, 36, 1024] {
            assert!(valid_samples(n), "{n}");
        }
        for n in [0, 2, 3, 5, 8, 15, 24, 1025, 1089] {
            assert!(!valid_samples(n), "{n}");
        }
        assert_eq!([0, 1, 4, 9, 1024].map(samples_per_axis), [1, 1, 2, 3, 32]);
    }

    #[test]
    fn auto_follows_the_file_unless_chosen_and_a_knob_set_to_auto_follows_it_always() {
        use AutoKnobs;
        let none = Knobs::default();
        assert_eq!(none.apply_auto(AutoKnobs::ALL), AutoKnobs::ALL);
        assert_eq!(none.apply_auto(AutoKnobs::NONE), AutoKnobs::NONE);
        let chosen = Knobs {
            sphere: Some(SphereForm::Stable),
            triangle: Some(TriangleForm::Watertight),
            offset: Some(OffsetMethod::Fixed),
            accel: Some(Accel::None),
            ..Knobs::default()
        };
        assert_eq!(chosen.apply_auto(AutoKnobs::ALL), AutoKnobs::NONE);
        let set_to_auto =
            Knobs { auto: AutoKnobs { sphere: true, accel: true, ..AutoKnobs::NONE }, ..Knobs::default() };
        assert_eq!(
            set_to_auto.apply_auto(AutoKnobs { offset: true, ..AutoKnobs::NONE }),
            AutoKnobs { sphere: true, offset: true, accel: true, triangle: false }
        );
    }

    #[test]
    fn moving_a_knob_into_auto_unchooses_it_and_out_of_auto_chooses_the_variant_shown() {
        use AutoKnobs;
        let shown = Accuracy {
            sphere: SphereForm::Stable,
            triangle: TriangleForm::MollerTrumbore,
            offset: OffsetMethod::ScaleAware,
            accel: Accel::None,
            ..Accuracy::default()
        };
        let mut knobs = Knobs {
            sphere: Some(SphereForm::Lecture),
            triangle: Some(TriangleForm::Cramer),
            ..Knobs::default()
        };
        knobs.choose_auto(AutoKnobs::NONE, AutoKnobs { sphere: true, ..AutoKnobs::NONE }, shown);
        assert_eq!(knobs.sphere, None);
        assert_eq!(knobs.triangle, Some(TriangleForm::Cramer), "an unmoved knob keeps its choice");
        assert_eq!(knobs.auto, AutoKnobs { sphere: true, ..AutoKnobs::NONE });
        knobs.choose_auto(AutoKnobs::ALL, AutoKnobs::NONE, shown);
        assert_eq!(
            (knobs.sphere, knobs.triangle, knobs.offset, knobs.accel),
            (
                Some(SphereForm::Stable),
                Some(TriangleForm::MollerTrumbore),
                Some(OffsetMethod::ScaleAware),
                Some(Accel::None)
            )
        );
        assert_eq!(knobs.auto, AutoKnobs::NONE);
        // Staying in auto (or out of it) changes no choice.
        let mut kept = Knobs { offset: Some(OffsetMethod::Fixed), ..Knobs::default() };
        kept.choose_auto(AutoKnobs::ALL, AutoKnobs::ALL, shown);
        assert_eq!((kept.sphere, kept.offset), (None, Some(OffsetMethod::Fixed)));
        kept.choose_auto(AutoKnobs::NONE, AutoKnobs::NONE, shown);
        assert_eq!((kept.sphere, kept.offset), (None, Some(OffsetMethod::Fixed)));
    }

    #[test]
    fn a_panel_edit_chooses_exactly_the_knobs_it_changed() {
        let from = Accuracy::default();
        let every = Accuracy {
            sphere: SphereForm::Stable,
            triangle: TriangleForm::Watertight,
            offset: OffsetMethod::ScaleAware,
            samples: 4,
            depth: 2,
            fresnel: Fresnel::Exact,
            accel: Accel::None,
            ..from
        };
        let mut knobs = Knobs::default();
        knobs.choose_changes(from, every);
        assert_eq!(
            knobs,
            Knobs {
                sphere: Some(SphereForm::Stable),
                triangle: Some(TriangleForm::Watertight),
                offset: Some(OffsetMethod::ScaleAware),
                samples: Some(4),
                depth: Some(2),
                fresnel: Some(Fresnel::Exact),
                accel: Some(Accel::None),
                ..Knobs::default()
            }
        );
        assert_eq!(knobs.apply(from), every);
        let mut untouched = Knobs::default();
        untouched.choose_changes(every, every);
        assert_eq!(untouched, Knobs::default());
    }
}
