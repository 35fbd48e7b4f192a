//! Where in a file something is, and how an error there is shown: `file:line:column:
//! message`, then the source line with a caret under the offending text, as compilers
//! print it. Scene files and shaders report their errors this way.

use std::fmt;
use std::ops::Range;

/// A place in a file, 1-based, columns counted in characters.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The file's name as the user gave it.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub column: usize,
    /// The whole source line, for the caret display.
    pub source_line: String,
    /// How many characters the caret underlines (at least 1).
    pub width: usize,
}

impl Location {
    /// Turns a byte span of `source` into a line, column and caret width.
    pub fn from_span(file: &str, source: &str, span: Range<usize>) -> Location {
        let start = floor_char_boundary(source, span.start.min(source.len()));
        let line_start = source[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = source[start..].find('\n').map_or(source.len(), |i| start + i);
        let line = source[..start].matches('\n').count() + 1;
        let column = source[line_start..start].chars().count() + 1;
        let end = floor_char_boundary(source, span.end.clamp(start, line_end));
        let source_line = source[line_start..line_end].trim_end_matches('\r').to_string();
        Location {
            file: file.to_string(),
            line,
            column,
            source_line,
            width: source[start..end].chars().count().max(1),
        }
    }

    /// `file:line:column: message`, the source line, and a caret line.
    pub fn render(&self, message: impl fmt::Display) -> String {
        let gutter = self.line.to_string().len();
        format!(
            "{}:{}:{}: {message}\n{:gutter$} |\n{} | {}\n{:gutter$} | {:pad$}{}",
            self.file,
            self.line,
            self.column,
            "",
            self.line,
            self.source_line,
            "",
            "",
            "^".repeat(self.width),
            pad = self.column.saturating_sub(1)
        )
    }
}

fn floor_char_boundary(s: &str, mut index: usize) -> usize {
    while !s.is_char_boundary(index) {
        index -= 1;
    }
    index
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn location_counts_lines_and_characters() {
        let source = "a = 1\nbé = [1, 2]\n";
        let at = Location::from_span("f.toml", source, 12..18);
        assert_eq!((at.line, at.column), (2, 6));
        assert_eq!(at.source_line, "bé = [1, 2]");
        assert_eq!(at.width, 6);
        assert_eq!(at.render("oops"), "f.toml:2:6: oops\n  |\n2 | bé = [1, 2]\n  |      ^^^^^^");
    }

    /// A span starting inside a character (byte 1 of `é`) starts at that character.
    #[test]
    fn a_span_inside_a_character_starts_at_it() {
        let at = Location::from_span("f", "é = 1", 1..2);
        assert_eq!((at.line, at.column, at.width), (1, 1, 1));
    }
}
