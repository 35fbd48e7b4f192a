//! Syntax highlighting for the editor: egui_extras with syntect, whose bundled syntaxes
//! lack WGSL and GLSL, so both come from shaders/syntax/ (written for raysandbox).

use std::sync::OnceLock;

use egui_extras::syntax_highlighting::{CodeTheme, SyntectSettings, highlight_with};
use raysandbox::dialect::Dialect;

const WGSL_SYNTAX: &str = include_str!("../../../shaders/syntax/wgsl.sublime-syntax");
const GLSL_SYNTAX: &str = include_str!("../../../shaders/syntax/glsl.sublime-syntax");

/// syntect's defaults plus WGSL and GLSL, built once (egui_extras memoises highlighting
/// by the settings' address).
fn settings() -> &'static SyntectSettings {
    static SETTINGS: OnceLock<SyntectSettings> = OnceLock::new();
    SETTINGS.get_or_init(|| {
        let mut builder = syntect::parsing::SyntaxSet::load_defaults_newlines().into_builder();
        for source in [WGSL_SYNTAX, GLSL_SYNTAX] {
            let syntax = syntect::parsing::SyntaxDefinition::load_from_str(source, true, None)
                .expect("shaders/syntax/*.sublime-syntax parse (tested)");
            builder.add(syntax);
        }
        SyntectSettings { ps: builder.build(), ts: syntect::highlighting::ThemeSet::load_defaults() }
    })
}

/// The syntax name for `dialect`.
pub fn language(dialect: Dialect) -> &'static str {
    if dialect.is_glsl() { "GLSL" } else { "WGSL" }
}

/// `code` highlighted as `language`, unwrapped (the gutter's rows must match the text's).
pub fn layout(ui: &egui::Ui, code: &str, language: &str) -> egui::text::LayoutJob {
    let theme = CodeTheme::from_style(ui.style());
    let mut job = highlight_with(ui.ctx(), ui.style(), &theme, code, language, settings());
    job.wrap.max_width = f32::INFINITY;
    job
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both syntaxes load, and colour a keyword differently from a name.
    #[test]
    fn wgsl_and_glsl_are_highlighted() {
        let set = &settings().ps;
        for (name, code, keyword) in
            [("WGSL", "fn main_image() {}\n", "fn"), ("GLSL", "void main() {}\n", "void")]
        {
            let syntax = set.find_syntax_by_name(name).unwrap_or_else(|| panic!("{name} loaded"));
            let theme = &settings().ts.themes["base16-mocha.dark"];
            let mut lines = syntect::easy::HighlightLines::new(syntax, theme);
            let spans = lines.highlight_line(code, set).unwrap();
            let colour_of =
                |word: &str| spans.iter().find(|(_, t)| t.trim() == word).map(|(s, _)| s.foreground);
            assert!(colour_of(keyword).is_some(), "{name}: {spans:?}");
            assert_ne!(
                colour_of(keyword),
                spans.iter().find(|(_, t)| t.contains("main")).map(|(s, _)| s.foreground),
                "{name}"
            );
        }
    }
}
