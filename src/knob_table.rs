//! The macro the knob table in `src/accuracy.rs` is written with: from one row per knob
//! (its name, kind, whether `auto` decides it, its pipeline constant, its panel label and
//! what it does) it writes the `Knob` enum, `Accuracy` with its defaults, `[render]`
//! reading, summary and pipeline constants, the user's `Knobs` and the command line's
//! `KnobArgs`. What is the same for every knob lives in `src/knob_kind.rs`; what one
//! knob's kind knows, in its `KnobKind`.

/// Writes the knob types from the table's rows: `Knob => field: Kind, auto, "CONSTANT",
/// "panel label", "what it does";`, each after its doc comment.
macro_rules! knob_table {
    ($(
        $(#[$doc:meta])*
        $knob:ident => $field:ident: $kind:ty, $auto:literal, $constant:literal, $label:literal, $what:literal;
    )+) => {
        /// One accuracy knob: a row of the table.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum Knob {
            $($(#[$doc])* $knob,)+
        }

        /// The number of knobs.
        const COUNT: usize = [$(stringify!($field)),+].len();

        /// The `[render]` keys, in the table's order.
        const FIELDS: &[&str] = &[$(stringify!($field)),+];

        impl Knob {
            /// Every knob, in the table's order.
            pub const ALL: [Knob; COUNT] = [$(Knob::$knob),+];

            /// The name a `[render]` table, the command line (`--name`), the events and
            /// `auto`'s decisions use.
            pub fn name(self) -> &'static str {
                match self { $(Knob::$knob => stringify!($field),)+ }
            }

            /// The knob named `name`.
            pub fn from_name(name: &str) -> Option<Knob> {
                Knob::ALL.into_iter().find(|k| k.name() == name)
            }

            /// The panel's label.
            pub fn label(self) -> &'static str {
                match self { $(Knob::$knob => $label,)+ }
            }

            /// What the knob does: the start of its `--help` and the panel's hover text.
            pub fn what(self) -> &'static str {
                match self { $(Knob::$knob => $what,)+ }
            }

            /// Whether `auto` may decide the knob (`src/auto.rs` has its rule).
            pub const fn auto(self) -> bool {
                match self { $(Knob::$knob => $auto,)+ }
            }

            /// The name of its pipeline constant in `shaders/raytrace.wgsl`.
            pub fn constant(self) -> &'static str {
                match self { $(Knob::$knob => $constant,)+ }
            }

            /// Its `--help` and the panel's hover text: what it does, the values it takes
            /// and its default.
            pub fn help(self) -> String {
                match self { $(Knob::$knob => $crate::knob_kind::help::<$kind>($what, $auto),)+ }
            }

            /// The panel's widget for it.
            pub fn widget(self) -> $crate::knob_kind::Widget {
                match self { $(Knob::$knob => <$kind as $crate::knob_kind::KnobKind>::widget(),)+ }
            }

            /// The name of its value numbered `code`, if that is one.
            pub fn value_name(self, code: u32) -> Option<String> {
                match self {
                    $(Knob::$knob => <$kind as $crate::knob_kind::KnobKind>::from_code(code).map(|v| v.to_string()),)+
                }
            }
        }

        impl std::fmt::Display for Knob {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        /// The full set of knobs of one render.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
        pub struct Accuracy {
            $($(#[$doc])* pub $field: <$kind as $crate::knob_kind::KnobKind>::Value,)+
            /// Progressive accumulation (the viewer's, not a scene setting): compiles in the
            /// jitter and the running mean with the previous frame.
            #[serde(skip)]
            pub progressive: bool,
            /// The thin-lens code is compiled in (`THIN_LENS`, docs/design.md §1.8): set when
            /// the scene's camera has an aperture, not a `[render]` setting. Off, the pipeline
            /// is the pinhole's.
            #[serde(skip)]
            pub lens: bool,
        }

        impl Default for Accuracy {
            /// Every knob's default: the lecture's forms, a fixed offset, one sample at the
            /// pixel centre, five bounces.
            fn default() -> Self {
                Accuracy {
                    $($field: <$kind as $crate::knob_kind::KnobKind>::default(),)+
                    progressive: false,
                    lens: false,
                }
            }
        }

        impl Accuracy {
            /// The pipeline constants of `shaders/raytrace.wgsl` for these knobs.
            pub fn constants(&self) -> [(&'static str, f64); COUNT + 2] {
                [
                    ("PROGRESSIVE", f64::from(u8::from(self.progressive))),
                    ("THIN_LENS", f64::from(u8::from(self.lens))),
                    $(($constant, <$kind as $crate::knob_kind::KnobKind>::constant(self.$field)),)+
                ]
            }

            /// `knob`'s value as a number (`KnobKind::code`).
            pub fn code(&self, knob: Knob) -> u32 {
                match knob { $(Knob::$knob => <$kind as $crate::knob_kind::KnobKind>::code(self.$field),)+ }
            }

            /// Sets `knob` to the value numbered `code`; false, and nothing set, if that
            /// is no value of it.
            pub fn set_code(&mut self, knob: Knob, code: u32) -> bool {
                match knob {
                    $(Knob::$knob => match <$kind as $crate::knob_kind::KnobKind>::from_code(code) {
                        Some(v) => {
                            self.$field = v;
                            true
                        }
                        None => false,
                    },)+
                }
            }

            /// `knob`'s value as files write it.
            pub fn value_name(&self, knob: Knob) -> String {
                match knob { $(Knob::$knob => self.$field.to_string(),)+ }
            }
        }

        impl std::fmt::Display for Accuracy {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                let parts = [$(<$kind as $crate::knob_kind::KnobKind>::summary(stringify!($field), self.$field)),+];
                f.write_str(&parts.join(", "))
            }
        }

        /// A `[render]` table: every key a knob, each read by its kind (located at its
        /// value), the others refused at their key; knobs left out take their default.
        impl<'de> serde::Deserialize<'de> for Accuracy {
            fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                struct Keys;
                impl<'de> serde::de::DeserializeSeed<'de> for Keys {
                    type Value = Knob;
                    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<Knob, D::Error> {
                        let name = <String as serde::Deserialize>::deserialize(d)?;
                        Knob::from_name(&name).ok_or_else(|| serde::de::Error::unknown_field(&name, FIELDS))
                    }
                }
                struct Table;
                impl<'de> serde::de::Visitor<'de> for Table {
                    type Value = Accuracy;
                    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                        f.write_str("a table of accuracy knobs")
                    }
                    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Accuracy, A::Error> {
                        let mut accuracy = Accuracy::default();
                        while let Some(knob) = map.next_key_seed(Keys)? {
                            match knob {
                                $(Knob::$knob => {
                                    accuracy.$field =
                                        map.next_value_seed($crate::knob_kind::ValueSeed::<$kind, $auto>::new())?;
                                })+
                            }
                        }
                        Ok(accuracy)
                    }
                }
                deserializer.deserialize_struct("Accuracy", FIELDS, Table)
            }
        }

        /// Knobs chosen by the user (command line, panel, a snapshot case) rather than the
        /// scene file: each one set wins over the file's `[render]` table, also when the
        /// file reloads; the ones left `None` follow the file.
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        pub struct Knobs {
            $($(#[$doc])* pub $field: Option<<$kind as $crate::knob_kind::KnobKind>::Value>,)+
            /// The knobs set back to `auto` (`--sphere auto`, the panel's auto button):
            /// they are decided for the scene and view even where the file chose a variant.
            pub auto: AutoKnobs,
        }

        impl Knobs {
            /// The file's knobs with the user's chosen ones in their place.
            pub fn apply(&self, file: Accuracy) -> Accuracy {
                Accuracy { $($field: self.$field.unwrap_or(file.$field),)+ ..file }
            }

            /// Marks as chosen every knob in which `to` differs from `from` (an edit in
            /// the panel), keeping earlier choices.
            pub fn choose_changes(&mut self, from: Accuracy, to: Accuracy) {
                $(if to.$field != from.$field {
                    self.$field = Some(to.$field);
                })+
            }

            /// Whether the user chose a value for `knob`.
            pub fn is_chosen(&self, knob: Knob) -> bool {
                match knob { $(Knob::$knob => self.$field.is_some(),)+ }
            }

            /// Chooses `knob` at its value in `shown`.
            pub fn choose_from(&mut self, knob: Knob, shown: &Accuracy) {
                match knob { $(Knob::$knob => self.$field = Some(shown.$field),)+ }
            }

            /// Leaves `knob` to the file again.
            pub fn unchoose(&mut self, knob: Knob) {
                match knob { $(Knob::$knob => self.$field = None,)+ }
            }
        }

        /// The knobs on the command line (`--sphere stable`, `--accel auto`); each one
        /// given overrides the scene's `[render]` table.
        #[derive(clap::Args, Clone, Copy, Debug, Default)]
        pub struct KnobArgs {
            $(
                #[arg(
                    long,
                    value_parser = $crate::knob_kind::parse_choice::<$kind, $auto>,
                    help = Knob::$knob.help(),
                )]
                pub $field: Option<$crate::knob_kind::Choice<<$kind as $crate::knob_kind::KnobKind>::Value>>,
            )+
        }

        impl KnobArgs {
            /// The knobs the user chose or set to `auto`; the others follow the scene file.
            pub fn chosen(&self) -> Knobs {
                use $crate::knob_kind::Choice;
                let mut knobs = Knobs::default();
                $(match self.$field {
                    Some(Choice::Is(v)) => knobs.$field = Some(v),
                    Some(Choice::Auto) => knobs.auto.insert(Knob::$knob),
                    None => {}
                })+
                knobs
            }
        }
    };
}
pub(crate) use knob_table;
