//! The GLSL channel header of one pass of a multipass shader: its four channels bound at
//! group 1 (channel `k`'s texture at binding `2k`, its sampler at `2k + 1`), and the
//! `rs_` texture functions the rewrite calls (src/glsl/rewrite.rs), each taking a texture
//! unit, the value of `iChannel0..3`. It takes the place of shaders/glsl/back_buffer.glsl,
//! which a shader of one file gets, and defines the same functions.
//!
//! A unit dispatches with `if`s on a constant, so each call reads one texture. A call
//! whose coordinates do not fit its channel (a `vec3` into a 2D channel) reads black, as
//! does a channel bound to nothing; WebGL would refuse the first to compile.

use std::fmt::Write;

use crate::passes::Input;

/// What a channel's texture is to the shader.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// Nothing: a 1x1 black texture, `iChannelResolution` 0.
    None,
    /// A 2D texture: a buffer, an image file, the keyboard.
    Flat,
    /// A cubemap.
    Cube,
}

impl View {
    /// How `input` is seen.
    pub fn of(input: &Input) -> View {
        match input {
            Input::None => View::None,
            Input::Cubemap(_) => View::Cube,
            Input::Buffer(_) | Input::Texture(_) | Input::Keyboard => View::Flat,
        }
    }

    /// The binding's view dimension.
    pub fn dimension(self) -> wgpu::TextureViewDimension {
        match self {
            View::Cube => wgpu::TextureViewDimension::Cube,
            View::None | View::Flat => wgpu::TextureViewDimension::D2,
        }
    }

    fn glsl_type(self) -> &'static str {
        match self {
            View::Cube => "textureCube",
            View::None | View::Flat => "texture2D",
        }
    }

    fn combined(self) -> &'static str {
        match self {
            View::Cube => "samplerCube",
            View::None | View::Flat => "sampler2D",
        }
    }
}

/// One `rs_` function: its signature, the call it makes on a channel of `view` (`$` is
/// the channel's combined sampler), and what it returns for any other unit.
struct Function {
    signature: &'static str,
    view: View,
    call: &'static str,
    otherwise: &'static str,
}

const FUNCTIONS: [Function; 11] = [
    Function {
        signature: "vec4 rs_texture(int unit, vec2 uv)",
        view: View::Flat,
        call: "texture($, uv)",
        otherwise: "vec4(0.0)",
    },
    Function {
        signature: "vec4 rs_texture(int unit, vec2 uv, float bias)",
        view: View::Flat,
        call: "texture($, uv, bias)",
        otherwise: "vec4(0.0)",
    },
    Function {
        signature: "vec4 rs_textureLod(int unit, vec2 uv, float lod)",
        view: View::Flat,
        call: "textureLod($, uv, lod)",
        otherwise: "vec4(0.0)",
    },
    Function {
        signature: "vec4 rs_textureGrad(int unit, vec2 uv, vec2 dx, vec2 dy)",
        view: View::Flat,
        call: "textureGrad($, uv, dx, dy)",
        otherwise: "vec4(0.0)",
    },
    Function {
        signature: "vec4 rs_texelFetch(int unit, ivec2 p, int lod)",
        view: View::Flat,
        call: "texelFetch($, p, lod)",
        otherwise: "vec4(0.0)",
    },
    Function {
        signature: "vec4 rs_texture(int unit, vec3 d)",
        view: View::Cube,
        call: "texture($, d)",
        otherwise: "vec4(0.0)",
    },
    Function {
        signature: "vec4 rs_texture(int unit, vec3 d, float bias)",
        view: View::Cube,
        call: "texture($, d, bias)",
        otherwise: "vec4(0.0)",
    },
    Function {
        signature: "vec4 rs_textureLod(int unit, vec3 d, float lod)",
        view: View::Cube,
        call: "textureLod($, d, lod)",
        otherwise: "vec4(0.0)",
    },
    Function {
        signature: "vec4 rs_textureGrad(int unit, vec3 d, vec3 dx, vec3 dy)",
        view: View::Cube,
        call: "textureGrad($, d, dx, dy)",
        otherwise: "vec4(0.0)",
    },
    // Both kinds have a size: a cubemap's is its face's.
    Function {
        signature: "ivec2 rs_textureSize(int unit, int lod)",
        view: View::None,
        call: "textureSize($, lod)",
        otherwise: "ivec2(0)",
    },
    Function {
        signature: "vec3 rs_channel_resolution(int unit)",
        view: View::None,
        call: "vec3(vec2(textureSize($, 0)), 1.0)",
        otherwise: "vec3(0.0)",
    },
];

/// The channel header of a pass whose channels are seen as `views`.
pub fn glsl_header(views: [View; 4]) -> String {
    let mut out = String::from(
        "// This pass's channels (src/multipass/channels.rs): channel k is iChannelk, its\n\
         // texture at binding 2k of group 1, its sampler at 2k + 1.\n",
    );
    for (k, view) in views.iter().enumerate() {
        let what = match view {
            View::None => "nothing (black)",
            View::Flat => "a 2D texture",
            View::Cube => "a cubemap",
        };
        let _ = writeln!(out, "// iChannel{k}: {what}");
        let _ =
            writeln!(out, "layout(set = 1, binding = {}) uniform {} rs_channel{k};", 2 * k, view.glsl_type());
        let _ = writeln!(out, "layout(set = 1, binding = {}) uniform sampler rs_sampler{k};", 2 * k + 1);
    }
    for function in &FUNCTIONS {
        let _ = writeln!(out, "{} {{", function.signature);
        for (k, view) in views.iter().enumerate() {
            // `View::None` in a function: any bound channel (size and resolution).
            let fits = if function.view == View::None { *view != View::None } else { *view == function.view };
            if fits {
                let sampler = format!("{}(rs_channel{k}, rs_sampler{k})", view.combined());
                let call = function.call.replace('$', &sampler);
                let _ = writeln!(out, "    if (unit == {k}) {{ return {call}; }}");
            }
        }
        let _ = writeln!(out, "    return {};\n}}", function.otherwise);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dialect::Dialect;

    fn parse_pass(views: [View; 4], text: &str) -> Result<naga::Module, String> {
        let header = glsl_header(views);
        let pieces = crate::glsl::compose_pass(None, text, Dialect::Shadertoy, Some(&header))
            .map_err(|(_, e)| e.message)?;
        let source: String = pieces
            .iter()
            .map(|p| match p {
                crate::glsl::Piece::Program { text, .. } => format!("{text}\n"),
                crate::glsl::Piece::User(line) | crate::glsl::Piece::Common(line) => {
                    format!("{}\n", line.text)
                }
            })
            .collect();
        let module = crate::glsl::parse(&source).map_err(|(_, e)| e)?;
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
            .validate(&module)
            .map_err(|e| format!("{e:?}"))?;
        Ok(module)
    }

    /// Every texture function a Shadertoy shader calls parses and validates with naga
    /// against every kind of channel, also inside loops and `if`s and through a sampler
    /// parameter.
    #[test]
    fn every_texture_function_compiles_for_every_kind_of_channel() {
        let text = "\
vec4 blur(sampler2D s, vec2 uv) { return texture(s, uv) + texture(s, uv, 1.0); }
vec4 sky(samplerCube s, vec3 d) { return texture(s, d) + textureLod(s, d, 2.0); }
void mainImage(out vec4 c, in vec2 p) {
    vec2 uv = p / iResolution.xy;
    c = blur(iChannel0, uv) + sky(iChannel2, vec3(uv, 1.0));
    for (int i = 0; i < 4; i++) {
        if (uv.x > 0.5) { c += texture(iChannel1, uv * float(i)) + vec4(dFdx(uv.x)); }
    }
    c += textureLod(iChannel0, uv, 0.0) + textureGrad(iChannel1, uv, dFdx(uv), dFdy(uv));
    c += texelFetch(iChannel3, ivec2(p), 0) + vec4(vec2(textureSize(iChannel0, 0)), iChannelResolution[2].xy);
    c += textureGrad(iChannel2, vec3(uv, 1.0), vec3(0.0), vec3(0.0)) + vec4(iChannelTime[1]);
}
";
        parse_pass([View::Flat, View::Flat, View::Cube, View::None], text).unwrap_or_else(|e| panic!("{e}"));
        parse_pass([View::Cube, View::None, View::Flat, View::Flat], text).unwrap_or_else(|e| panic!("{e}"));
    }

    /// Each function reads only the channels of its kind, and the header binds each
    /// channel where the pipeline's layout has it.
    #[test]
    fn a_unit_reads_its_own_channel_or_black() {
        let header = glsl_header([View::Flat, View::None, View::Cube, View::Flat]);
        assert!(header.contains("layout(set = 1, binding = 4) uniform textureCube rs_channel2;"), "{header}");
        assert!(header.contains("layout(set = 1, binding = 7) uniform sampler rs_sampler3;"), "{header}");
        let body = |signature: &str| {
            let start = header.find(signature).unwrap_or_else(|| panic!("no {signature}"));
            header[start..].split("\n}").next().unwrap().to_string()
        };
        let flat = body("vec4 rs_texture(int unit, vec2 uv) {");
        assert!(flat.contains("if (unit == 0) { return texture(sampler2D(rs_channel0, rs_sampler0), uv); }"));
        assert!(
            flat.contains("unit == 3") && !flat.contains("unit == 1") && !flat.contains("unit == 2"),
            "{flat}"
        );
        let cube = body("vec4 rs_texture(int unit, vec3 d) {");
        assert!(
            cube.contains("samplerCube(rs_channel2, rs_sampler2)") && !cube.contains("unit == 0"),
            "{cube}"
        );
        let resolution = body("vec3 rs_channel_resolution(int unit) {");
        assert!(
            !resolution.contains("unit == 1") && resolution.ends_with("return vec3(0.0);"),
            "{resolution}"
        );
    }
}
