//! A GLSL lexer just deep enough for the rewrite (src/glsl/) and for telling a file's
//! dialect (src/dialect.rs): identifiers, numbers, punctuation and whole preprocessor
//! lines, each with its byte range, comments and whitespace skipped. Its own module, so
//! that the dialect and the rewrite, which uses the dialect, both stand on it.

/// What a token is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Ident,
    Number,
    /// One character of punctuation.
    Punct,
    /// A whole preprocessor line (`#...` to the end of the line, continuations included).
    Directive,
}

/// A token and where it is in the text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Token {
    pub kind: Kind,
    pub start: usize,
    pub end: usize,
}

impl Token {
    /// The token's text in `text`.
    pub fn text<'a>(&self, text: &'a str) -> &'a str {
        &text[self.start..self.end]
    }

    /// Whether the token is the punctuation `c`.
    pub fn is_punct(&self, text: &str, c: char) -> bool {
        self.kind == Kind::Punct && text[self.start..].starts_with(c)
    }

    /// Whether the token is the identifier `name`.
    pub fn is_ident(&self, text: &str, name: &str) -> bool {
        self.kind == Kind::Ident && self.text(text) == name
    }
}

/// The tokens of `text`, in order.
pub fn tokens(text: &str) -> Vec<Token> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    // Whether only whitespace precedes `i` on its line (a `#` there starts a directive).
    let mut line_start = true;
    while i < bytes.len() {
        let c = bytes[i];
        if c == b'\n' {
            line_start = true;
            i += 1;
        } else if c.is_ascii_whitespace() {
            i += 1;
        } else if text[i..].starts_with("//") {
            i = text[i..].find('\n').map_or(bytes.len(), |n| i + n);
        } else if text[i..].starts_with("/*") {
            i = text[i + 2..].find("*/").map_or(bytes.len(), |n| i + 2 + n + 2);
        } else if c == b'#' && line_start {
            let start = i;
            loop {
                let end = text[i..].find('\n').map_or(bytes.len(), |n| i + n);
                let continued = text[..end].trim_end_matches('\r').ends_with('\\');
                i = end;
                if !continued || i >= bytes.len() {
                    break;
                }
                i += 1;
            }
            out.push(Token { kind: Kind::Directive, start, end: i });
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let start = i;
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            out.push(Token { kind: Kind::Ident, start, end: i });
            line_start = false;
        } else if c.is_ascii_digit() || (c == b'.' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit)) {
            let start = i;
            while i < bytes.len() {
                let b = bytes[i];
                if (b == b'e' || b == b'E') && matches!(bytes.get(i + 1), Some(b'+' | b'-')) {
                    i += 2;
                } else if b.is_ascii_alphanumeric() || b == b'.' || b == b'_' {
                    i += 1;
                } else {
                    break;
                }
            }
            out.push(Token { kind: Kind::Number, start, end: i });
            line_start = false;
        } else {
            let len = text[i..].chars().next().map_or(1, char::len_utf8);
            out.push(Token { kind: Kind::Punct, start: i, end: i + len });
            i += len;
            line_start = false;
        }
        if c != b'\n' && !c.is_ascii_whitespace() {
            line_start = false;
        }
    }
    out
}

/// `text` with its comments replaced by spaces (newlines kept), so that searches for
/// names see code only.
pub fn code_only(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut last = 0;
    let mut i = 0;
    let bytes = text.as_bytes();
    while i < bytes.len() {
        let comment_end = if text[i..].starts_with("//") {
            Some(text[i..].find('\n').map_or(bytes.len(), |n| i + n))
        } else if text[i..].starts_with("/*") {
            Some(text[i + 2..].find("*/").map_or(bytes.len(), |n| i + 2 + n + 2))
        } else {
            None
        };
        match comment_end {
            Some(end) => {
                out.push_str(&text[last..i]);
                out.extend(text[i..end].chars().map(|c| if c == '\n' { '\n' } else { ' ' }));
                i = end;
                last = end;
            }
            None => i += text[i..].chars().next().map_or(1, char::len_utf8),
        }
    }
    out.push_str(&text[last..]);
    out
}

/// Whether `code` defines a function `name` returning `void` (`void name(`).
pub fn defines_function(code: &str, name: &str) -> bool {
    let tokens = tokens(code);
    tokens
        .windows(3)
        .any(|w| w[0].is_ident(code, "void") && w[1].is_ident(code, name) && w[2].is_punct(code, '('))
}

/// Whether `code` uses the identifier `name`.
pub fn has_identifier(code: &str, name: &str) -> bool {
    tokens(code).iter().any(|t| t.is_ident(code, name))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(text: &str) -> Vec<(Kind, &str)> {
        tokens(text).into_iter().map(|t| (t.kind, t.text(text))).collect()
    }

    #[test]
    fn tokens_skip_comments_and_keep_directives_whole() {
        let text =
            "#ifdef GL_ES\nprecision /* c */ mediump float; // end\n  #define A \\\n  1.0\nx=1.5e-3+.5;";
        assert_eq!(
            kinds(text),
            [
                (Kind::Directive, "#ifdef GL_ES"),
                (Kind::Ident, "precision"),
                (Kind::Ident, "mediump"),
                (Kind::Ident, "float"),
                (Kind::Punct, ";"),
                (Kind::Directive, "#define A \\\n  1.0"),
                (Kind::Ident, "x"),
                (Kind::Punct, "="),
                (Kind::Number, "1.5e-3"),
                (Kind::Punct, "+"),
                (Kind::Number, ".5"),
                (Kind::Punct, ";"),
            ]
        );
    }

    #[test]
    fn a_hash_after_code_is_not_a_directive() {
        assert_eq!(kinds("a # b"), [(Kind::Ident, "a"), (Kind::Punct, "#"), (Kind::Ident, "b")]);
    }

    #[test]
    fn code_only_blanks_comments_and_keeps_lengths_and_lines() {
        let text = "a // main()\nb /* x\ny */ c";
        let code = code_only(text);
        assert_eq!(code.len(), text.len());
        assert_eq!(code.lines().count(), text.lines().count());
        assert!(!code.contains("main") && code.contains('c'));
    }
}
