//! Shader-declared parameters: the sliders a shader asks for.
//!
//! A shader declares a uniform struct named `Params` bound as
//! `@group(2) @binding(0) var<uniform> params: Params;`, with annotations in comments on
//! its members:
//!
//! ```wgsl
//! struct Params {
//!     speed: f32,          // @range 0.0 10.0 @default 1.0
//!     tint: vec3<f32>,     // @color @default 1.0 0.5 0.2
//!     rings: i32,          // @range 1 16
//!     wobble: u32,         // @toggle
//! }
//! ```
//!
//! The layout (names, types, offsets, size) is reflected from the shader with naga; the
//! annotations are read from the member's source line. The viewer turns each member into
//! a slider, drag value, colour picker or checkbox. Values are kept across a reload for
//! every member whose name and type are unchanged.

use naga::{AddressSpace, ScalarKind, TypeInner, VectorSize};

/// The bind group and binding of the `params` uniform.
pub const PARAMS_GROUP: u32 = 2;

/// The type of a parameter, as the panel edits it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamKind {
    /// `f32`.
    Float,
    /// `i32`.
    Int,
    /// `u32`.
    Uint,
    /// `u32` with `@toggle`: 0 or 1.
    Toggle,
    /// `vec2/3/4<f32>`: that many components.
    Vector(u8),
    /// `vec3/4<f32>` with `@color`: linear RGB(A).
    Color(u8),
}

impl ParamKind {
    fn components(self) -> usize {
        match self {
            ParamKind::Float | ParamKind::Int | ParamKind::Uint | ParamKind::Toggle => 1,
            ParamKind::Vector(n) | ParamKind::Color(n) => n as usize,
        }
    }
}

/// One member of `Params`.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamField {
    /// Member name.
    pub name: String,
    /// Byte offset in the uniform buffer.
    pub offset: u32,
    /// How it is edited.
    pub kind: ParamKind,
    /// `@range min max`.
    pub range: Option<(f64, f64)>,
    /// `@default v...`, one value per component.
    pub default: Option<Vec<f64>>,
}

/// The reflected `Params` struct.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamsLayout {
    /// Size of the struct in bytes.
    pub size: u32,
    /// Its members, in order.
    pub fields: Vec<ParamField>,
}

/// Current values, one `[f64; 4]` per field (components beyond the field's are unused).
#[derive(Clone, Debug, PartialEq)]
pub struct ParamValues(pub Vec<[f64; 4]>);

impl ParamsLayout {
    /// Reflects the `params` uniform from a validated module; `user_source` provides the
    /// annotations. `None` when the shader declares no parameters; an error for a
    /// `params` of a type the panel cannot edit.
    pub fn reflect(module: &naga::Module, user_source: &str) -> Result<Option<ParamsLayout>, String> {
        let Some((_, var)) =
            module.global_variables.iter().find(|(_, v)| v.name.as_deref() == Some("params"))
        else {
            return Ok(None);
        };
        let binding = var.binding.as_ref().map(|b| (b.group, b.binding));
        if var.space != AddressSpace::Uniform || binding != Some((PARAMS_GROUP, 0)) {
            return Err(format!(
                "`params` must be declared `@group({PARAMS_GROUP}) @binding(0) var<uniform> params: Params;`"
            ));
        }
        let TypeInner::Struct { members, span } = &module.types[var.ty].inner else {
            return Err("`params` must be a struct".to_string());
        };
        let mut fields = Vec::new();
        for member in members {
            let name = member.name.clone().unwrap_or_default();
            let notes = annotations(user_source, &name);
            let kind = match &module.types[member.ty].inner {
                TypeInner::Scalar(s) if s.width == 4 => match s.kind {
                    ScalarKind::Float => ParamKind::Float,
                    ScalarKind::Sint => ParamKind::Int,
                    ScalarKind::Uint if notes.toggle => ParamKind::Toggle,
                    ScalarKind::Uint => ParamKind::Uint,
                    _ => return Err(format!("parameter `{name}`: unsupported scalar type")),
                },
                TypeInner::Vector { size, scalar }
                    if scalar.kind == ScalarKind::Float && scalar.width == 4 =>
                {
                    let n = match size {
                        VectorSize::Bi => 2,
                        VectorSize::Tri => 3,
                        VectorSize::Quad => 4,
                    };
                    if notes.color && n >= 3 { ParamKind::Color(n) } else { ParamKind::Vector(n) }
                }
                _ => return Err(format!("parameter `{name}`: use f32, i32, u32 or vecN<f32>")),
            };
            fields.push(ParamField {
                name,
                offset: member.offset,
                kind,
                range: notes.range,
                default: notes.default,
            });
        }
        Ok(Some(ParamsLayout { size: *span, fields }))
    }

    /// The initial values: `@default`, else the low end of `@range`, else 0 (colours: 1).
    pub fn defaults(&self) -> ParamValues {
        ParamValues(
            self.fields
                .iter()
                .map(|f| {
                    let fallback = match f.kind {
                        ParamKind::Color(_) => 1.0,
                        _ => f.range.map_or(0.0, |r| r.0),
                    };
                    let mut v = [fallback; 4];
                    if let Some(d) = &f.default {
                        for (slot, x) in
                            v.iter_mut().zip(d.iter().chain(std::iter::repeat(d.last().unwrap_or(&fallback))))
                        {
                            *slot = *x;
                        }
                    }
                    v
                })
                .collect(),
        )
    }

    /// Defaults, but with the value of every field of `old` whose name and type match.
    pub fn carry_over(&self, old: Option<(&ParamsLayout, &ParamValues)>) -> ParamValues {
        let mut values = self.defaults();
        if let Some((old_layout, old_values)) = old {
            for (field, value) in self.fields.iter().zip(values.0.iter_mut()) {
                if let Some(k) =
                    old_layout.fields.iter().position(|o| o.name == field.name && o.kind == field.kind)
                {
                    *value = old_values.0[k];
                }
            }
        }
        values
    }

    /// The uniform buffer's bytes for `values` (at least 16, a multiple of 16).
    pub fn bytes(&self, values: &ParamValues) -> Vec<u8> {
        let mut bytes = vec![0u8; (self.size as usize).next_multiple_of(16).max(16)];
        for (field, value) in self.fields.iter().zip(&values.0) {
            for c in 0..field.kind.components() {
                let at = field.offset as usize + 4 * c;
                let word: [u8; 4] = match field.kind {
                    ParamKind::Int => (value[c].round() as i32).to_le_bytes(),
                    ParamKind::Uint | ParamKind::Toggle => (value[c].round().max(0.0) as u32).to_le_bytes(),
                    _ => (value[c] as f32).to_le_bytes(),
                };
                bytes[at..at + 4].copy_from_slice(&word);
            }
        }
        bytes
    }
}

#[derive(Default)]
struct Notes {
    range: Option<(f64, f64)>,
    default: Option<Vec<f64>>,
    color: bool,
    toggle: bool,
}

/// The annotations in the comment of member `name` of `struct Params` in `source`.
fn annotations(source: &str, name: &str) -> Notes {
    let mut notes = Notes::default();
    let Some(start) = source.find("struct Params") else {
        return notes;
    };
    let body = &source[start..];
    let body = &body[..body.find('}').unwrap_or(body.len())];
    let Some(line) = body.lines().find(|l| {
        let code = l.split("//").next().unwrap_or("");
        code.trim_start().strip_prefix(name).is_some_and(|rest| rest.trim_start().starts_with(':'))
    }) else {
        return notes;
    };
    let Some((_, comment)) = line.split_once("//") else {
        return notes;
    };
    let mut words = comment.split_whitespace().peekable();
    while let Some(word) = words.next() {
        let numbers = |words: &mut std::iter::Peekable<std::str::SplitWhitespace>| {
            let mut out = Vec::new();
            while let Some(x) = words.peek().and_then(|w| w.parse::<f64>().ok()) {
                out.push(x);
                words.next();
            }
            out
        };
        match word {
            "@range" => {
                if let [lo, hi] = numbers(&mut words)[..] {
                    notes.range = Some((lo.min(hi), lo.max(hi)));
                }
            }
            "@default" => notes.default = Some(numbers(&mut words)).filter(|v| !v.is_empty()),
            "@color" => notes.color = true,
            "@toggle" => notes.toggle = true,
            _ => {}
        }
    }
    notes
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shader::{ComposedShader, SourceFiles};
    use std::path::Path;

    struct One(&'static str);
    impl SourceFiles for One {
        fn read(&self, _: &Path) -> std::io::Result<String> {
            Ok(self.0.to_string())
        }
    }

    const SHADER: &str = "struct Params {
    speed: f32,        // @range 0.0 10.0 @default 2.5
    tint: vec3<f32>,   // @color @default 1.0 0.5 0.25
    rings: i32,        // @range 1 16
    wobble: u32,       // @toggle
    offset: vec2<f32>,
}
@group(2) @binding(0) var<uniform> params: Params;
fn main_image(pixel: vec2<f32>) -> vec4<f32> {
    return vec4<f32>(params.tint * params.speed + vec3<f32>(f32(params.rings + i32(params.wobble)) + params.offset.x), 1.0);
}
";

    fn layout(source: &'static str) -> Option<ParamsLayout> {
        let shader = ComposedShader::compose(Path::new("p.wgsl"), &One(source)).unwrap();
        let (module, _) = shader.validate().unwrap();
        ParamsLayout::reflect(&module, shader.user_source()).unwrap()
    }

    #[test]
    fn reflects_members_types_offsets_and_annotations() {
        let l = layout(SHADER).unwrap();
        let names: Vec<_> = l.fields.iter().map(|f| (f.name.as_str(), f.offset, f.kind)).collect();
        assert_eq!(
            names,
            [
                ("speed", 0, ParamKind::Float),
                ("tint", 16, ParamKind::Color(3)),
                ("rings", 28, ParamKind::Int),
                ("wobble", 32, ParamKind::Toggle),
                ("offset", 40, ParamKind::Vector(2)),
            ]
        );
        assert_eq!(l.size, 48);
        assert_eq!(l.fields[0].range, Some((0.0, 10.0)));
        assert_eq!(l.fields[2].range, Some((1.0, 16.0)));
        let d = l.defaults();
        assert_eq!(d.0[0][0], 2.5);
        assert_eq!(&d.0[1][..3], &[1.0, 0.5, 0.25]);
        assert_eq!(d.0[2][0], 1.0, "low end of the range");
    }

    #[test]
    fn bytes_follow_the_layout() {
        let l = layout(SHADER).unwrap();
        let mut v = l.defaults();
        v.0[2][0] = 7.0;
        v.0[3][0] = 1.0;
        let b = l.bytes(&v);
        assert_eq!(b.len(), 48);
        assert_eq!(f32::from_le_bytes(b[0..4].try_into().unwrap()), 2.5);
        assert_eq!(f32::from_le_bytes(b[20..24].try_into().unwrap()), 0.5);
        assert_eq!(i32::from_le_bytes(b[28..32].try_into().unwrap()), 7);
        assert_eq!(u32::from_le_bytes(b[32..36].try_into().unwrap()), 1);
    }

    #[test]
    fn values_survive_when_name_and_type_match() {
        let old = layout(SHADER).unwrap();
        let mut values = old.defaults();
        values.0[0][0] = 9.0; // speed
        values.0[2][0] = 3.0; // rings
        let new = layout(
            "struct Params {
    rings: f32,   // now a float: reset
    speed: f32,   // @range 0.0 10.0
}
@group(2) @binding(0) var<uniform> params: Params;
fn main_image(pixel: vec2<f32>) -> vec4<f32> { return vec4<f32>(params.speed + params.rings); }
",
        )
        .unwrap();
        let carried = new.carry_over(Some((&old, &values)));
        assert_eq!(carried.0[1][0], 9.0, "speed kept");
        assert_eq!(carried.0[0][0], 0.0, "rings changed type: default");
    }

    #[test]
    fn shader_without_params_has_none() {
        assert_eq!(layout("fn main_image(pixel: vec2<f32>) -> vec4<f32> { return vec4<f32>(1.0); }\n"), None);
    }

    fn refusal(source: &'static str) -> String {
        let shader = ComposedShader::compose(Path::new("p.wgsl"), &One(source)).unwrap();
        let (module, _) = shader.validate().unwrap();
        ParamsLayout::reflect(&module, shader.user_source()).unwrap_err()
    }

    #[test]
    fn kinds_follow_the_type_and_only_the_annotation_that_fits_it() {
        let l = layout(
            "struct Params {
    count: u32,          // a plain u32
    dir: vec3<f32>,      // a direction
    flat: vec2<f32>,     // @color (a colour needs three components)
    rgba: vec4<f32>,     // @color
}
@group(2) @binding(0) var<uniform> params: Params;
fn main_image(pixel: vec2<f32>) -> vec4<f32> { return params.rgba + vec4<f32>(params.dir, f32(params.count)) + params.flat.xyxy; }
",
        )
        .unwrap();
        let kinds: Vec<_> = l.fields.iter().map(|f| f.kind).collect();
        assert_eq!(kinds, [ParamKind::Uint, ParamKind::Vector(3), ParamKind::Vector(2), ParamKind::Color(4)]);
        assert_eq!(l.fields.iter().map(|f| f.range).collect::<Vec<_>>(), [None; 4]);
    }

    #[test]
    fn a_colour_without_default_is_white_and_a_short_default_repeats_its_last_value() {
        let l = layout(
            "struct Params {
    tint: vec3<f32>,   // @color
    dir: vec3<f32>,    // @default 0.5
    pair: vec2<f32>,   // @range 3 -2
}
@group(2) @binding(0) var<uniform> params: Params;
fn main_image(pixel: vec2<f32>) -> vec4<f32> { return vec4<f32>(params.tint + params.dir + params.pair.x, 1.0); }
",
        )
        .unwrap();
        let d = l.defaults();
        assert_eq!(&d.0[0][..3], &[1.0; 3]);
        assert_eq!(&d.0[1][..3], &[0.5; 3]);
        assert_eq!(l.fields[2].range, Some((-2.0, 3.0)), "a reversed range is put in order");
        assert_eq!(&d.0[2][..2], &[-2.0; 2]);
    }

    #[test]
    fn bytes_write_every_component_and_clamp_unsigned_values_at_zero() {
        let l = layout(SHADER).unwrap();
        let mut v = l.defaults();
        v.0[1] = [0.125, 0.25, 0.75, 9.0];
        v.0[3][0] = -3.0;
        v.0[4] = [1.5, -2.5, 7.0, 7.0];
        let b = l.bytes(&v);
        let f = |at: usize| f32::from_le_bytes(b[at..at + 4].try_into().unwrap());
        assert_eq!([f(16), f(20), f(24)], [0.125, 0.25, 0.75]);
        assert_eq!(u32::from_le_bytes(b[32..36].try_into().unwrap()), 0);
        assert_eq!([f(40), f(44)], [1.5, -2.5]);
        assert_eq!(&b[36..40], &[0; 4], "padding stays zero");
    }

    #[test]
    fn params_the_panel_cannot_edit_are_refused_with_the_declaration_it_needs() {
        let wrong_group = refusal(
            "struct Params { speed: f32 }
@group(3) @binding(0) var<uniform> params: Params;
fn main_image(pixel: vec2<f32>) -> vec4<f32> { return vec4<f32>(params.speed); }
",
        );
        assert!(wrong_group.contains("@group(2) @binding(0) var<uniform> params: Params;"), "{wrong_group}");
        let storage = refusal(
            "struct Params { speed: f32 }
@group(2) @binding(0) var<storage, read> params: Params;
fn main_image(pixel: vec2<f32>) -> vec4<f32> { return vec4<f32>(params.speed); }
",
        );
        assert!(storage.contains("var<uniform> params"), "{storage}");
        let not_struct = refusal(
            "@group(2) @binding(0) var<uniform> params: vec4<f32>;
fn main_image(pixel: vec2<f32>) -> vec4<f32> { return params; }
",
        );
        assert_eq!(not_struct, "`params` must be a struct");
        let int_vector = refusal(
            "struct Params { steps: vec3<i32> }
@group(2) @binding(0) var<uniform> params: Params;
fn main_image(pixel: vec2<f32>) -> vec4<f32> { return vec4<f32>(vec3<f32>(params.steps), 1.0); }
",
        );
        assert_eq!(int_vector, "parameter `steps`: use f32, i32, u32 or vecN<f32>");
    }

    #[test]
    fn a_64_bit_scalar_is_refused_even_where_validation_would_let_it_through() {
        // The validator the project uses refuses f64 (no FLOAT64 capability), so this
        // builds the module with the parser alone: `reflect` must not take an f64 for
        // the panel's f32.
        let module = naga::front::wgsl::parse_str(
            "struct Params { x: f64 }\n@group(2) @binding(0) var<uniform> params: Params;\n",
        )
        .unwrap();
        assert_eq!(
            ParamsLayout::reflect(&module, "").unwrap_err(),
            "parameter `x`: use f32, i32, u32 or vecN<f32>"
        );
    }
}
