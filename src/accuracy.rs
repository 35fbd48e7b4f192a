//! The accuracy knobs users trade speed against (docs/design.md §3, §4, §6.5, §7): how
//! spheres and triangles are intersected, how secondary rays leave a surface, how many
//! rays a pixel takes and bounces a ray makes, how glass weighs reflection against
//! refraction, and how rays find the objects.
//!
//! The knobs are one table (below, written with `knob_table!` of src/knob_table.rs): a
//! row per knob gives its name (the `[render]` key, the `--flag`, the events' key), its kind (the
//! values it takes, its default, its panel widget: `src/knob_kind.rs`), whether `auto`
//! decides it (its rule is in `src/auto.rs`), its pipeline-overridable constant of
//! `shaders/raytrace.wgsl` (the variant not chosen is folded away when the pipeline is
//! built), its panel label and what it does. [`Accuracy`], [`Knobs`], [`KnobArgs`] and
//! [`Knob`] are written from it; the f64 reference implements every variant under the
//! same name.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::knob_kind::{Bounces, Epsilon, MarchSteps, Omega, Squares, Variants, variant};
pub use crate::knob_kind::{
    Choice, DEFAULT_DEPTH, DEFAULT_EPSILON_DIGITS, DEFAULT_OMEGA_TENTHS, DEFAULT_STEPS, MAX_DEPTH,
    MAX_SAMPLES, MAX_STEPS, MIN_STEPS, Widget, samples_per_axis, valid_samples,
};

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
variant!(SphereForm[Lecture, Stable]);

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
variant!(TriangleForm[Cramer, MollerTrumbore, Watertight]);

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
variant!(OffsetMethod[Fixed, ScaleAware]);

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
variant!(Fresnel[Schlick, Exact]);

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
variant!(Accel[None, Bvh]);

/// How rays are intersected with quadrics (docs/design.md §17.2). The discriminants are
/// the values of the shader's `QUADRIC_FORM` (its `QUADRIC_*` constants).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum QuadricForm {
    /// The textbook quadratic formula: misses rays along an axis where `a = 0`, and
    /// cancels where `a` is small or the eye is far.
    #[default]
    Lecture = 0,
    /// The ray restarted near the shape, then Press et al.'s `q` form of the roots.
    Stable = 1,
}
variant!(QuadricForm[Lecture, Stable]);

/// How rays are intersected with tori (docs/design.md §17.3). The discriminants are the
/// values of the shader's `TORUS_FORM` (its `TORUS_*` constants).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum TorusForm {
    /// Ferrari's closed form of the quartic, from the ray as given.
    #[default]
    Closed = 0,
    /// The closed form's roots polished by Newton steps on the torus's own function.
    Polished = 1,
    /// Every root isolated between the derivatives' roots and refined (Yuksel 2022),
    /// from the ray restarted near the torus.
    Bracketed = 2,
}
variant!(TorusForm[Closed, Polished, Bracketed]);

/// How rays find the roots of the scene's own implicit functions (docs/design.md
/// §17.6). The discriminants are the values of the shader's `IMPLICIT_METHOD` (its
/// `IMPLICIT_*` constants).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ImplicitMethod {
    /// Hart's sphere tracing: steps of f / L. Safe only when L bounds the function's
    /// slope; with no bound given it takes L = 1 and may step through the surface.
    #[default]
    SphereTrace = 0,
    /// Keinert et al.'s over-relaxed sphere tracing: steps of ω f / L, back to the plain
    /// step when two spheres stop overlapping.
    OverRelaxed = 1,
    /// The box crossed in fixed steps; the first sign change refined by bisection. Needs
    /// only a continuous function; misses a shell thinner than the step.
    Bisection = 2,
    /// The same steps, the sign change refined by regula falsi (the Illinois variant).
    RegulaFalsi = 3,
}
variant!(ImplicitMethod[SphereTrace, OverRelaxed, Bisection, RegulaFalsi]);

/// The step of the central differences that give an implicit surface's normal. The
/// discriminants are the values of the shader's `GRADIENT_STEP`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum GradientStep {
    /// A fixed 1e-3: cancels where the coordinates are large (f32's spacing there is
    /// the step's size), blurs detail smaller than it.
    #[default]
    Fixed = 0,
    /// The larger of 2^-10 of the box's half diagonal and 2^-16 of the point's largest
    /// coordinate (128 of its f32 ulps): the difference keeps 7 bits however far from
    /// the origin the surface is, at the price of blurring detail finer than the step.
    ScaleAware = 1,
}
variant!(GradientStep[Fixed, ScaleAware]);

crate::knob_table::knob_table! {
    // Knob => field: kind, auto decides it, pipeline constant, panel label, what it does.

    /// Sphere intersection.
    Sphere => sphere: Variants<SphereForm>, true, "SPHERE_FORM", "sphere",
        "Sphere intersection";
    /// Triangle intersection.
    Triangle => triangle: Variants<TriangleForm>, true, "TRIANGLE_FORM", "triangle",
        "Triangle intersection";
    /// Secondary-ray origin offset.
    Offset => offset: Variants<OffsetMethod>, true, "OFFSET_METHOD", "offset",
        "Secondary-ray origin offset";
    /// Camera rays per pixel, on a stratified jittered grid: a perfect square (1, 4, 9,
    /// 16, ...). 1 samples the pixel centre, as the lecture does.
    Samples => samples: Squares, false, "SAMPLES_PER_AXIS", "samples/pixel",
        "Camera rays per pixel, stratified and jittered";
    /// Bounces: how many mirror or glass interactions a ray follows (0: direct lighting
    /// only), at most [`MAX_DEPTH`]. A ray cut off there carries no more light (black).
    Depth => depth: Bounces, false, "DEPTH", "depth (bounces)",
        "Bounces through mirrors and glass";
    /// How glass weighs reflection against refraction.
    Fresnel => fresnel: Variants<Fresnel>, false, "FRESNEL", "fresnel",
        "Fresnel weights of glass";
    /// How rays find the objects: brute force (none, the lecture's loop) or the BVH.
    Accel => accel: Variants<Accel>, true, "ACCEL", "accel",
        "How rays find objects (none: brute force, the lecture's loop)";
    /// Quadric intersection.
    Quadric => quadric: Variants<QuadricForm>, true, "QUADRIC_FORM", "quadric",
        "Quadric intersection";
    /// Torus intersection.
    Torus => torus: Variants<TorusForm>, true, "TORUS_FORM", "torus",
        "Torus intersection: closed form, polished, bracketed";
    /// The root finder of the scene's own implicit functions.
    Implicit => implicit: Variants<ImplicitMethod>, true, "IMPLICIT_METHOD", "implicit",
        "Root finder of the scene's own implicit functions";
    /// Steps of the implicit root finder: sphere tracing's most steps, or the fixed steps
    /// across the box that bracketing takes.
    Steps => steps: MarchSteps, false, "IMPLICIT_STEPS", "implicit steps",
        "Steps of the implicit root finder";
    /// The central-difference step of implicit normals.
    Gradient => gradient: Variants<GradientStep>, false, "GRADIENT_STEP", "gradient step",
        "Central-difference step of implicit normals";
    /// Where sphere tracing stops: within 10^-epsilon (t + box) of the surface.
    Epsilon => epsilon: Epsilon, false, "IMPLICIT_EPSILON", "trace ε (10^-k)",
        "Sphere tracing stops within 10^-k (t + box) of the surface";
    /// Over-relaxation's factor ω, in tenths.
    Omega => omega: Omega, false, "IMPLICIT_OMEGA", "ω (tenths)",
        "Over-relaxation's factor, in tenths";
}

/// Which knobs follow `auto`: those the file, the command line and the panel left open.
/// Only knobs whose row lets `auto` decide them are ever in it.
#[derive(Clone, Copy, Default, PartialEq, Eq, Hash)]
pub struct AutoKnobs(u32);

impl AutoKnobs {
    /// None automatic: every knob as given (scenes built in code, the fixtures).
    pub const NONE: AutoKnobs = AutoKnobs(0);
    /// Every knob `auto` decides: a scene file with no `[render]` choice.
    pub const ALL: AutoKnobs = {
        let mut bits = 0;
        let mut i = 0;
        while i < Knob::ALL.len() {
            if Knob::ALL[i].auto() {
                bits |= 1 << i;
            }
            i += 1;
        }
        AutoKnobs(bits)
    };

    const fn bit(knob: Knob) -> u32 {
        1 << knob as u32
    }

    /// These knobs automatic (those `auto` decides).
    pub fn of(knobs: &[Knob]) -> AutoKnobs {
        let mut set = AutoKnobs::NONE;
        for &k in knobs {
            set.insert(k);
        }
        set
    }

    /// `self` with `knob` no longer automatic.
    pub fn without(self, knob: Knob) -> AutoKnobs {
        AutoKnobs(self.0 & !AutoKnobs::bit(knob))
    }

    /// Whether `knob` follows `auto`.
    pub fn has(self, knob: Knob) -> bool {
        self.0 & AutoKnobs::bit(knob) != 0
    }

    /// Makes `knob` automatic, if `auto` decides it.
    pub fn insert(&mut self, knob: Knob) {
        self.0 |= AutoKnobs::bit(knob) & AutoKnobs::ALL.0;
    }

    /// Makes `knob` automatic or not.
    pub fn set(&mut self, knob: Knob, on: bool) {
        if on {
            self.insert(knob);
        } else {
            *self = self.without(knob);
        }
    }

    /// Whether any knob follows `auto`.
    pub fn any(&self) -> bool {
        self.0 != 0
    }

    /// The knobs that follow `auto`, in the table's order.
    pub fn knobs(self) -> impl Iterator<Item = Knob> {
        Knob::ALL.into_iter().filter(move |&k| self.has(k))
    }

    /// The knobs a scene file leaves to `auto`: those its `[render]` table does not set
    /// or sets to `"auto"`. `source` was validated before.
    pub fn of_file(source: &str) -> AutoKnobs {
        let render = source.parse::<toml::Table>().ok().and_then(|t| t.get("render").cloned());
        let open = |knob: &Knob| match render.as_ref().and_then(|r| r.get(knob.name())) {
            None => true,
            Some(value) => value.as_str() == Some("auto"),
        };
        AutoKnobs::of(&Knob::ALL.into_iter().filter(open).collect::<Vec<_>>())
    }
}

impl fmt::Debug for AutoKnobs {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_set().entries(self.knobs().map(Knob::name)).finish()
    }
}

impl Knobs {
    /// The knobs a `[render]`-style table sets, read exactly as a scene file's `[render]`
    /// table is ([`Accuracy`]'s names, values, bounds and `"auto"`): scene files and
    /// snapshot cases share this one reading. A key set to `"auto"` follows `auto`;
    /// keys not given follow the scene.
    pub fn from_table(table: &toml::Table) -> Result<Knobs, String> {
        let accuracy: Accuracy = toml::Value::Table(table.clone())
            .try_into()
            .map_err(|e: toml::de::Error| e.message().to_string())?;
        let mut knobs = Knobs::default();
        for knob in Knob::ALL {
            match table.get(knob.name()) {
                Some(value) if value.as_str() == Some("auto") => knobs.auto.insert(knob),
                Some(_) => knobs.choose_from(knob, &accuracy),
                None => {}
            }
        }
        Ok(knobs)
    }

    /// Which knobs follow `auto`, given the file's: a chosen variant never does, a knob
    /// set to auto always does, the others as the file says.
    pub fn apply_auto(&self, file: AutoKnobs) -> AutoKnobs {
        let mut auto = AutoKnobs::NONE;
        for knob in Knob::ALL {
            auto.set(knob, !self.is_chosen(knob) && (self.auto.has(knob) || file.has(knob)));
        }
        auto
    }

    /// The panel moved knobs into or out of `auto` (`from` to `to`): one set to auto is
    /// no longer chosen; one taken out of auto is chosen at its variant in `shown`.
    pub fn choose_auto(&mut self, from: AutoKnobs, to: AutoKnobs, shown: Accuracy) {
        for knob in Knob::ALL {
            if to.has(knob) && !from.has(knob) {
                self.unchoose(knob);
            } else if from.has(knob) && !to.has(knob) {
                self.choose_from(knob, &shown);
            }
        }
        self.auto = to;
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
        assert_eq!(knobs.auto, AutoKnobs::of(&[Knob::Sphere]));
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
            quadric: QuadricForm::Stable,
            torus: TorusForm::Bracketed,
            implicit: ImplicitMethod::RegulaFalsi,
            steps: 256,
            gradient: GradientStep::ScaleAware,
            epsilon: 6,
            omega: 12,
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
                ("ACCEL", 0.0),
                ("QUADRIC_FORM", 1.0),
                ("TORUS_FORM", 2.0),
                ("IMPLICIT_METHOD", 3.0),
                ("IMPLICIT_STEPS", 256.0),
                ("GRADIENT_STEP", 1.0),
                ("IMPLICIT_EPSILON", 10f64.powi(-6)),
                ("IMPLICIT_OMEGA", 1.2)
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
            .chain(QuadricForm::ALL.iter().map(ToString::to_string))
            .chain(TorusForm::ALL.iter().map(ToString::to_string))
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
                "bvh",
                "lecture",
                "stable",
                "closed",
                "polished",
                "bracketed"
            ]
        );
        assert_eq!(
            Accuracy { samples: 4, depth: 3, ..Accuracy::default() }.to_string(),
            "sphere lecture, triangle cramer, offset fixed, 4 spp, depth 3, fresnel schlick, accel bvh, \
             quadric lecture, torus closed, implicit sphere-trace, 128 steps, gradient fixed, epsilon 1e-5, \
             omega 1.6"
        );
    }

    /// The table's rows agree with everything written from them: the names are the
    /// `[render]` keys, in order; every value the panel offers is numbered, named and
    /// read back from a file as the row's kind says; the pipeline constants follow the
    /// rows; `auto`'s set is the rows that let it decide, and no other knob gets in.
    #[test]
    fn every_part_written_from_the_table_agrees_with_its_row() {
        let written = toml::to_string(&Accuracy::default()).unwrap();
        let keys: Vec<&str> = written.lines().filter_map(|l| l.split_once(" = ")).map(|(k, _)| k).collect();
        assert_eq!(keys, Knob::ALL.map(Knob::name));
        for knob in Knob::ALL {
            assert_eq!(Knob::from_name(knob.name()), Some(knob));
            let values = match knob.widget() {
                Widget::Radio(values) => values,
                Widget::Slider(min, max) => (min..=max).collect(),
            };
            assert!(values.len() > 1, "{knob}");
            for value in values {
                let mut a = Accuracy::default();
                assert!(a.set_code(knob, value), "{knob} {value}");
                assert_eq!(a.code(knob), value, "{knob}");
                assert_eq!(Some(a.value_name(knob)), knob.value_name(value), "{knob}");
                let back: Accuracy = toml::from_str(&toml::to_string(&a).unwrap()).unwrap();
                assert_eq!(back, a, "{knob} = {value} reads back");
            }
            let mut a = Accuracy::default();
            assert!(!a.set_code(knob, 99_999) && a == Accuracy::default(), "{knob}: no such value");
            assert_eq!(AutoKnobs::ALL.has(knob), knob.auto(), "{knob}");
        }
        let constants: Vec<&str> = Accuracy::default().constants()[2..].iter().map(|c| c.0).collect();
        assert_eq!(constants, Knob::ALL.map(Knob::constant));
        assert_eq!(
            AutoKnobs::ALL.knobs().map(Knob::name).collect::<Vec<_>>(),
            ["sphere", "triangle", "offset", "accel", "quadric", "torus", "implicit"]
        );
        let mut depth = AutoKnobs::NONE;
        depth.insert(Knob::Depth);
        assert_eq!(depth, AutoKnobs::NONE, "auto never decides the depth");
        assert_eq!(format!("{:?}", AutoKnobs::of(&[Knob::Sphere, Knob::Accel])), r#"{"sphere", "accel"}"#);
    }

    /// A scene file leaves to `auto` the knobs it leaves out or sets to `"auto"`; one
    /// that chooses all seven leaves none.
    #[test]
    fn a_file_leaves_to_auto_the_knobs_it_does_not_choose() {
        assert_eq!(AutoKnobs::of_file("[camera]\n"), AutoKnobs::ALL);
        let some = "[render]\nsphere = \"auto\"\ntriangle = \"cramer\"\nsamples = 4\n";
        assert_eq!(AutoKnobs::of_file(some), AutoKnobs::ALL.without(Knob::Triangle));
        let all = "[render]\nsphere = \"stable\"\ntriangle = \"cramer\"\noffset = \"fixed\"\naccel = \"bvh\"\n\
             implicit = \"bisection\"\nquadric = \"stable\"\ntorus = \"closed\"\n";
        assert_eq!(AutoKnobs::of_file(all), AutoKnobs::NONE);
        assert!(AutoKnobs::ALL.any() && AutoKnobs::of(&[Knob::Accel]).any() && !AutoKnobs::NONE.any());
    }

    /// The command line's flags are the table's: each knob's name, its values, `auto`
    /// where the row has it, and a `--help` line naming them and the default.
    #[test]
    fn the_command_line_takes_every_knob_as_its_row_says() {
        use clap::{CommandFactory, Parser};
        #[derive(Parser)]
        struct Line {
            #[command(flatten)]
            knobs: KnobArgs,
        }
        let parse = |args: &[&str]| {
            Line::try_parse_from(std::iter::once("raysandbox").chain(args.iter().copied()))
                .map(|l| l.knobs.chosen())
                .map_err(|e| e.to_string())
        };
        let knobs =
            parse(&["--sphere", "auto", "--triangle", "watertight", "--samples", "4", "--depth", "0"])
                .unwrap();
        assert_eq!(
            knobs,
            Knobs {
                triangle: Some(TriangleForm::Watertight),
                samples: Some(4),
                depth: Some(0),
                auto: AutoKnobs::of(&[Knob::Sphere]),
                ..Knobs::default()
            }
        );
        assert_eq!(parse(&["--fresnel", "exact", "--accel", "none"]).unwrap().fresnel, Some(Fresnel::Exact));
        assert_eq!(parse(&[]).unwrap(), Knobs::default());
        for (args, refusal) in [
            (["--sphere", "round"], "`round`: expected auto, lecture, stable"),
            (["--fresnel", "auto"], "`auto`: expected schlick, exact"),
            (["--samples", "3"], "`3` is not a square number"),
            (["--depth", "17"], "`17` is out of range: 0 (direct lighting only) to 16"),
        ] {
            let message = parse(&args).unwrap_err();
            assert!(message.contains(refusal), "{args:?}: {message}");
        }
        let command = Line::command();
        let help = |name: &str| {
            let arg = command.get_arguments().find(|a| a.get_id() == name).unwrap();
            arg.get_help().unwrap().to_string()
        };
        assert_eq!(
            help("sphere"),
            "Sphere intersection: auto, lecture or stable [default: the scene's, else auto]"
        );
        assert_eq!(
            help("fresnel"),
            "Fresnel weights of glass: schlick or exact [default: the scene's, else schlick]"
        );
        assert_eq!(
            help("depth"),
            "Bounces through mirrors and glass: 0 (direct lighting only) to 16 [default: the scene's, else 5]"
        );
        assert_eq!(
            help("samples"),
            "Camera rays per pixel, stratified and jittered: 1, 4, 9, 16, ... [default: the scene's, else 1]"
        );
        assert_eq!(command.get_arguments().count(), Knob::ALL.len());
    }

    #[test]
    fn a_render_table_refuses_values_where_they_stand() {
        for (text, refusal) in [
            ("samples = 3", "samples = 3 is not a square number of samples per pixel in 1..=1024"),
            ("samples = -4", "samples = -4 is not a square number"),
            ("fresnel = \"auto\"", "unknown variant `auto`, expected `schlick` or `exact`"),
            ("sphere = 3", "invalid type: integer `3`, expected a string"),
            ("spere = \"stable\"", "unknown field `spere`, expected one of `sphere`, `triangle`"),
        ] {
            let message = parse(text).unwrap_err();
            assert!(message.contains(refusal), "{text}: {message}");
        }
        let error = toml::from_str::<Accuracy>("sphere = \"stable\"\ndepth = 99\n").unwrap_err();
        assert_eq!(error.span(), Some(26..28), "at the value: {error}");
        let error = toml::from_str::<Accuracy>("depth = 2\nspere = 1\n").unwrap_err();
        assert_eq!(error.span(), Some(10..15), "at the key: {error}");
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
        let none = Knobs::default();
        assert_eq!(none.apply_auto(AutoKnobs::ALL), AutoKnobs::ALL);
        assert_eq!(none.apply_auto(AutoKnobs::NONE), AutoKnobs::NONE);
        let chosen = Knobs {
            sphere: Some(SphereForm::Stable),
            triangle: Some(TriangleForm::Watertight),
            offset: Some(OffsetMethod::Fixed),
            accel: Some(Accel::None),
            implicit: Some(ImplicitMethod::Bisection),
            quadric: Some(QuadricForm::Lecture),
            torus: Some(TorusForm::Bracketed),
            ..Knobs::default()
        };
        assert_eq!(chosen.apply_auto(AutoKnobs::ALL), AutoKnobs::NONE);
        let set_to_auto = Knobs { auto: AutoKnobs::of(&[Knob::Sphere, Knob::Accel]), ..Knobs::default() };
        assert_eq!(
            set_to_auto.apply_auto(AutoKnobs::of(&[Knob::Offset])),
            AutoKnobs::of(&[Knob::Sphere, Knob::Offset, Knob::Accel])
        );
    }

    #[test]
    fn moving_a_knob_into_auto_unchooses_it_and_out_of_auto_chooses_the_variant_shown() {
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
        knobs.choose_auto(AutoKnobs::NONE, AutoKnobs::of(&[Knob::Sphere]), shown);
        assert_eq!(knobs.sphere, None);
        assert_eq!(knobs.triangle, Some(TriangleForm::Cramer), "an unmoved knob keeps its choice");
        assert_eq!(knobs.auto, AutoKnobs::of(&[Knob::Sphere]));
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
