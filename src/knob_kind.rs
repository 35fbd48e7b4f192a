//! The kinds of value an accuracy knob takes, and what each kind knows: how the command
//! line and a scene file's `[render]` table write its values, the number the pipeline
//! constant gets, and the widget the panel shows. The rows of the knob table in
//! `src/accuracy.rs` name one kind each: [`Variants`] of an enum, [`Squares`] for
//! samples, [`Bounces`] for depth.

use std::fmt;
use std::hash::Hash;
use std::marker::PhantomData;

use serde::{Deserialize, Serialize};

/// The most bounces a ray makes (`depth`): the shader's `MAX_DEPTH`, which sizes its ray
/// stack.
pub const MAX_DEPTH: u32 = 16;

/// The bounces of a scene that gives no `depth`.
pub const DEFAULT_DEPTH: u32 = 5;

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

/// The widget the panel shows for a knob; values by their [`KnobKind::code`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Widget {
    /// One radio button per value.
    Radio(Vec<u32>),
    /// A slider over `min..=max`.
    Slider(u32, u32),
}

/// One kind of knob value.
pub trait KnobKind {
    /// The value, as `Accuracy` holds it.
    type Value: Copy + PartialEq + Eq + Hash + fmt::Debug + fmt::Display + Serialize + Send + Sync + 'static;

    /// The value of a file and a command line that leave the knob out (and of `auto`
    /// before it decides).
    fn default() -> Self::Value;

    /// A value as the command line writes it (`auto` is read before); `auto` says
    /// whether the refusal offers it.
    fn parse(text: &str, auto: bool) -> Result<Self::Value, String>;

    /// A value as a `[render]` table writes it; `auto` says whether `"auto"` is taken
    /// (as the default, decided afterwards). Errors name the value and what is taken.
    fn deserialize<'de, D: serde::Deserializer<'de>>(
        deserializer: D,
        auto: bool,
    ) -> Result<Self::Value, D::Error>;

    /// The value of the knob's pipeline constant.
    fn constant(value: Self::Value) -> f64;

    /// The value as a number, for code that handles every knob alike (the panel).
    fn code(value: Self::Value) -> u32;

    /// The value of a [`KnobKind::code`], if it is one.
    fn from_code(code: u32) -> Option<Self::Value>;

    /// The panel's widget.
    fn widget() -> Widget;

    /// The values taken, as `--help` lists them.
    fn values_help() -> String;

    /// The value in `Accuracy`'s one-line summary, after the knob's `name`.
    fn summary(name: &str, value: Self::Value) -> String {
        format!("{name} {value}")
    }
}

/// An enum knob's variant: its name is its `clap::ValueEnum` name, as files and the
/// command line write it; its number (the discriminant) is the shader's.
pub trait Variant: clap::ValueEnum + Copy + Eq + Hash + fmt::Debug + Default + Send + Sync + 'static {
    /// The discriminant: the value of the knob's pipeline constant.
    fn number(self) -> u32;
}

/// Writes a [`Variant`]'s `ALL`, `Display` (its name) and number, for an enum whose
/// variants are listed in their order.
macro_rules! variant {
    ($enum:ident [$($variant:ident),+ $(,)?]) => {
        impl $enum {
            /// Every variant, in the order of their numbers.
            pub const ALL: [$enum; [$(stringify!($variant)),+].len()] = [$($enum::$variant),+];
        }

        impl $crate::knob_kind::Variant for $enum {
            fn number(self) -> u32 {
                self as u32
            }
        }

        impl std::fmt::Display for $enum {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                let value = clap::ValueEnum::to_possible_value(self).expect("no variant is skipped");
                f.write_str(value.get_name())
            }
        }
    };
}
pub(crate) use variant;

/// An enum knob.
pub struct Variants<T>(PhantomData<T>);

impl<T> KnobKind for Variants<T>
where
    T: Variant + fmt::Display + Serialize + for<'de> Deserialize<'de>,
{
    type Value = T;

    fn default() -> T {
        T::default()
    }

    fn parse(text: &str, auto: bool) -> Result<T, String> {
        T::from_str(text, false).map_err(|_| {
            let auto = if auto { "auto, " } else { "" };
            format!("`{text}`: expected {auto}{}", names::<T>().join(", "))
        })
    }

    fn deserialize<'de, D: serde::Deserializer<'de>>(deserializer: D, auto: bool) -> Result<T, D::Error> {
        use serde::de::{Error, IntoDeserializer};
        let text = String::deserialize(deserializer)?;
        if auto && text == "auto" {
            return Ok(T::default());
        }
        T::deserialize(text.as_str().into_deserializer())
            .map_err(|e: D::Error| if auto { D::Error::custom(format!("{e}, or `auto`")) } else { e })
    }

    fn constant(value: T) -> f64 {
        f64::from(value.number())
    }

    fn code(value: T) -> u32 {
        value.number()
    }

    fn from_code(code: u32) -> Option<T> {
        T::value_variants().iter().copied().find(|v| v.number() == code)
    }

    fn widget() -> Widget {
        Widget::Radio(T::value_variants().iter().map(|v| v.number()).collect())
    }

    fn values_help() -> String {
        let names = names::<T>();
        match names.split_last() {
            Some((last, [])) => last.clone(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => String::new(),
        }
    }
}

fn names<T: clap::ValueEnum>() -> Vec<String> {
    T::value_variants()
        .iter()
        .filter_map(|v| v.to_possible_value())
        .map(|p| p.get_name().to_string())
        .collect()
}

/// Camera rays per pixel, on a stratified grid: a perfect square up to
/// [`MAX_SAMPLES`]; the constant is the grid's side.
pub struct Squares;

impl Squares {
    fn refusal(n: impl fmt::Display) -> String {
        format!("{n} is not a square number of samples per pixel in 1..={MAX_SAMPLES} (1, 4, 9, 16, ...)")
    }
}

impl KnobKind for Squares {
    type Value = u32;

    fn default() -> u32 {
        1
    }

    fn parse(text: &str, _auto: bool) -> Result<u32, String> {
        text.parse::<u32>()
            .ok()
            .filter(|&n| valid_samples(n))
            .ok_or_else(|| Squares::refusal(format!("`{text}`")))
    }

    fn deserialize<'de, D: serde::Deserializer<'de>>(deserializer: D, _auto: bool) -> Result<u32, D::Error> {
        let n = i64::deserialize(deserializer)?;
        u32::try_from(n)
            .ok()
            .filter(|&n| valid_samples(n))
            .ok_or_else(|| serde::de::Error::custom(Squares::refusal(format!("samples = {n}"))))
    }

    fn constant(value: u32) -> f64 {
        f64::from(samples_per_axis(value))
    }

    fn code(value: u32) -> u32 {
        value
    }

    fn from_code(code: u32) -> Option<u32> {
        valid_samples(code).then_some(code)
    }

    fn widget() -> Widget {
        Widget::Radio(vec![1, 4, 9, 16])
    }

    fn values_help() -> String {
        "1, 4, 9, 16, ...".to_string()
    }

    fn summary(_name: &str, value: u32) -> String {
        format!("{value} spp")
    }
}

/// Bounces through mirrors and glass: 0 (direct lighting only) to [`MAX_DEPTH`].
pub struct Bounces;

impl Bounces {
    fn refusal(n: impl fmt::Display) -> String {
        format!("{n} is out of range: 0 (direct lighting only) to {MAX_DEPTH} bounces")
    }
}

impl KnobKind for Bounces {
    type Value = u32;

    fn default() -> u32 {
        DEFAULT_DEPTH
    }

    fn parse(text: &str, _auto: bool) -> Result<u32, String> {
        text.parse::<u32>()
            .ok()
            .filter(|&d| d <= MAX_DEPTH)
            .ok_or_else(|| Bounces::refusal(format!("`{text}`")))
    }

    /// Refused where it stands: a serde error inside a value is located at that value.
    fn deserialize<'de, D: serde::Deserializer<'de>>(deserializer: D, _auto: bool) -> Result<u32, D::Error> {
        let depth = i64::deserialize(deserializer)?;
        u32::try_from(depth)
            .ok()
            .filter(|&d| d <= MAX_DEPTH)
            .ok_or_else(|| serde::de::Error::custom(Bounces::refusal(format!("depth = {depth}"))))
    }

    fn constant(value: u32) -> f64 {
        f64::from(value.min(MAX_DEPTH))
    }

    fn code(value: u32) -> u32 {
        value
    }

    fn from_code(code: u32) -> Option<u32> {
        (code <= MAX_DEPTH).then_some(code)
    }

    fn widget() -> Widget {
        Widget::Slider(0, MAX_DEPTH)
    }

    fn values_help() -> String {
        format!("0 (direct lighting only) to {MAX_DEPTH}")
    }
}

/// Writes a knob kind whose values are the integers `$min..=$max`: its refusal names
/// the range, the panel shows a slider, the pipeline constant is `$constant(value)`
/// and the summary `$summary(name, value)`.
macro_rules! integer_kind {
    ($(#[$doc:meta])* $kind:ident, $min:expr, $max:expr, $default:expr, $unit:expr,
     $constant:expr, $summary:expr) => {
        $(#[$doc])*
        pub struct $kind;

        impl $kind {
            fn refusal(n: impl fmt::Display) -> String {
                format!("{n} is out of range: {} to {} {}", $min, $max, $unit)
            }

            fn valid(n: u32) -> bool {
                ($min..=$max).contains(&n)
            }
        }

        impl KnobKind for $kind {
            type Value = u32;

            fn default() -> u32 {
                $default
            }

            fn parse(text: &str, _auto: bool) -> Result<u32, String> {
                text.parse::<u32>()
                    .ok()
                    .filter(|&n| $kind::valid(n))
                    .ok_or_else(|| $kind::refusal(format!("`{text}`")))
            }

            /// Refused where it stands, as depth is.
            fn deserialize<'de, D: serde::Deserializer<'de>>(deserializer: D, _auto: bool) -> Result<u32, D::Error> {
                let value = i64::deserialize(deserializer)?;
                u32::try_from(value)
                    .ok()
                    .filter(|&n| $kind::valid(n))
                    .ok_or_else(|| serde::de::Error::custom($kind::refusal(value)))
            }

            fn constant(value: u32) -> f64 {
                let constant: fn(u32) -> f64 = $constant;
                constant(value.clamp($min, $max))
            }

            fn code(value: u32) -> u32 {
                value
            }

            fn from_code(code: u32) -> Option<u32> {
                $kind::valid(code).then_some(code)
            }

            fn widget() -> Widget {
                Widget::Slider($min, $max)
            }

            fn values_help() -> String {
                format!("{} to {} {}", $min, $max, $unit)
            }

            fn summary(name: &str, value: u32) -> String {
                let summary: fn(&str, u32) -> String = $summary;
                summary(name, value)
            }
        }
    };
}

/// The fewest and most steps of the implicit root finder, and the default.
pub const MIN_STEPS: u32 = 8;
pub const MAX_STEPS: u32 = 1024;
pub const DEFAULT_STEPS: u32 = 128;

integer_kind!(
    /// The steps of the implicit root finder (`steps`): [`MIN_STEPS`] to [`MAX_STEPS`].
    MarchSteps, MIN_STEPS, MAX_STEPS, DEFAULT_STEPS, "steps", f64::from, |name, v| format!("{v} {name}")
);

/// The default of [`Epsilon`]: sphere tracing stops within 1e-5 (t + box).
pub const DEFAULT_EPSILON_DIGITS: u32 = 5;

integer_kind!(
    /// Where sphere tracing stops (`epsilon`): within 10^-k (t + the box's half
    /// diagonal) of the surface, k from 2 to 7 (7 is f32's last digit).
    Epsilon, 2, 7, DEFAULT_EPSILON_DIGITS, "(ε = 10^-k of t + box)", |k| 10f64.powi(-(k as i32)),
    |name, k| format!("{name} 1e-{k}")
);

/// The default of [`Omega`]: ω = 1.6.
pub const DEFAULT_OMEGA_TENTHS: u32 = 16;

integer_kind!(
    /// Over-relaxation's factor (`omega`) in tenths: ω from 1.1 to 1.9 (the fallback to
    /// plain steps keeps any ω below 2 safe).
    Omega, 11, 19, DEFAULT_OMEGA_TENTHS, "(ω in tenths)", |tenths| f64::from(tenths) / 10.0,
    |name, tenths| format!("{name} {:.1}", f64::from(tenths) / 10.0)
);

/// A knob's value on the command line: `auto`, or one of its values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Choice<T> {
    /// Decided for the scene and view (`--sphere auto`).
    Auto,
    /// This value.
    Is(T),
}

/// Reads a knob's command-line value of kind `K`; `auto` only where the knob has it.
pub fn parse_choice<K: KnobKind, const AUTO: bool>(text: &str) -> Result<Choice<K::Value>, String> {
    if AUTO && text == "auto" {
        return Ok(Choice::Auto);
    }
    K::parse(text, AUTO).map(Choice::Is)
}

/// Reads one knob's value of kind `K` from a `[render]` table; `"auto"` only where the
/// knob has it.
pub struct ValueSeed<K, const AUTO: bool>(PhantomData<K>);

impl<K, const AUTO: bool> ValueSeed<K, AUTO> {
    /// The seed.
    pub fn new() -> Self {
        ValueSeed(PhantomData)
    }
}

impl<K, const AUTO: bool> Default for ValueSeed<K, AUTO> {
    fn default() -> Self {
        ValueSeed::new()
    }
}

impl<'de, K: KnobKind, const AUTO: bool> serde::de::DeserializeSeed<'de> for ValueSeed<K, AUTO> {
    type Value = K::Value;

    fn deserialize<D: serde::Deserializer<'de>>(self, deserializer: D) -> Result<K::Value, D::Error> {
        K::deserialize(deserializer, AUTO)
    }
}

/// A knob's `--help`: what it does, the values it takes, and its default.
pub fn help<K: KnobKind>(what: &str, auto: bool) -> String {
    let (values, default) = if auto {
        (format!("auto, {}", K::values_help()), "auto".to_string())
    } else {
        (K::values_help(), K::default().to_string())
    };
    format!("{what}: {values} [default: the scene's, else {default}]")
}
