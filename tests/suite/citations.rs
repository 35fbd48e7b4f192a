//! Citations that cannot go stale: every repository path that the docs, the README and
//! the comments of code, shaders, scenes and scripts cite (`src/...`, `docs/...`,
//! `tests/...`, `shaders/...`, `examples/...`, `.ci/...`) exists; a `path:symbol`
//! names a symbol that is in that file; a `path:line` is refused (lines move); and
//! every relative Markdown link resolves. Code blocks and string literals are examples,
//! not citations, and are not read; nor are paths with a placeholder (`<case>`, `*`).
//! The mutation tables of docs/testing.md cite shader lines as `raytrace.wgsl:124`,
//! without a directory: they record where each mutant was when that run was made.

use std::path::{Path, PathBuf};

use crate::common::root;

const TOP: [&str; 6] = ["src/", "tests/", "docs/", "shaders/", "examples/", ".ci/"];

/// The files whose prose is read, and the comment marker of each (`None`: Markdown).
fn sources() -> Vec<(PathBuf, Option<&'static str>)> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else {
                out.push(path);
            }
        }
    }
    let mut files = Vec::new();
    for dir in ["src", "tests", "docs", "shaders", "examples", ".ci"] {
        walk(&root().join(dir), &mut files);
    }
    files.push(root().join("README.md"));
    files.push(root().join("Cargo.toml"));
    files
        .into_iter()
        .filter_map(|f| {
            let marker = match f.extension().and_then(|e| e.to_str()) {
                Some("md") => None,
                Some("rs" | "wgsl" | "glsl" | "frag") => Some("//"),
                Some("toml") => Some("#"),
                None if f.parent().and_then(|p| p.file_name()).is_some_and(|n| n == ".ci") => Some("#"),
                _ => return None,
            };
            Some((f, marker))
        })
        .collect()
}

/// The prose of `text`: Markdown outside code blocks, or the comments after `marker`
/// outside the code blocks of doc comments; with each line's number.
fn prose(text: &str, marker: Option<&str>) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut fence = false;
    for (n, line) in text.lines().enumerate() {
        let part = match marker {
            None => line,
            // The first marker outside a string literal (an even number of quotes
            // before it).
            Some(m) => {
                match line.match_indices(m).map(|(k, _)| k).find(|&k| line[..k].matches('"').count() % 2 == 0)
                {
                    Some(k) => &line[k..],
                    None => continue,
                }
            }
        };
        if part.trim_start_matches(['/', '!', '#', ' ']).starts_with("```") {
            fence = !fence;
            continue;
        }
        if !fence {
            out.push((n + 1, part.to_string()));
        }
    }
    out
}

/// Path-like citations in `line`: (path, what follows a `:`, if a symbol or a number).
fn citations(line: &str) -> Vec<(String, Option<String>)> {
    let mut out = Vec::new();
    let bytes = line.as_bytes();
    for top in TOP {
        for (at, _) in line.match_indices(top) {
            let before = line[..at].chars().last();
            if before.is_some_and(|c| c.is_alphanumeric() || matches!(c, '/' | '.' | '-' | '_')) {
                continue;
            }
            let mut end = at;
            while end < bytes.len()
                && (bytes[end].is_ascii_alphanumeric() || b"_./-<>*{}".contains(&bytes[end]))
            {
                end += 1;
            }
            let path = line[at..end].trim_end_matches(['.', '-']).to_string();
            let after = &line[at + path.len()..];
            let symbol = after.strip_prefix(':').map(|rest| {
                rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect::<String>()
            });
            out.push((path, symbol.filter(|s| !s.is_empty())));
        }
    }
    out
}

/// Relative Markdown link targets in `line`, outside code spans.
fn links(line: &str) -> Vec<String> {
    let outside_code: String = line
        .split('`')
        .enumerate()
        .filter(|(k, _)| k % 2 == 0)
        .map(|(_, part)| part)
        .collect::<Vec<_>>()
        .join(" ");
    let line = outside_code.as_str();
    line.match_indices("](")
        .filter_map(|(at, _)| {
            let rest = &line[at + 2..];
            let target: String = rest.chars().take_while(|c| *c != ')' && !c.is_whitespace()).collect();
            let external = ["http:", "https:", "mailto:", "#"].iter().any(|p| target.starts_with(p));
            (!external && !target.is_empty()).then(|| target.split('#').next().unwrap_or("").to_string())
        })
        .collect()
}

#[test]
fn every_cited_path_symbol_and_link_exists() {
    let mut problems = Vec::new();
    let mut checked = 0;
    for (file, marker) in sources() {
        let Ok(text) = std::fs::read_to_string(&file) else { continue };
        let name = file.strip_prefix(root()).unwrap().display().to_string();
        for (n, line) in prose(&text, marker) {
            for (path, symbol) in citations(&line) {
                if path.contains(['<', '>', '*', '{', '}']) {
                    continue;
                }
                checked += 1;
                let target = root().join(&path);
                if !target.exists() {
                    problems.push(format!("{name}:{n}: {path} does not exist"));
                    continue;
                }
                match symbol {
                    Some(s) if s.chars().all(|c| c.is_ascii_digit()) => {
                        problems
                            .push(format!("{name}:{n}: {path}:{s} cites a line, which moves: cite a symbol"));
                    }
                    Some(s) if target.is_file() => {
                        let cited = std::fs::read_to_string(&target).unwrap_or_default();
                        if !cited.contains(s.as_str()) {
                            problems.push(format!("{name}:{n}: {path} has no `{s}`"));
                        }
                    }
                    _ => {}
                }
            }
            if marker.is_none() {
                for link in links(&line) {
                    checked += 1;
                    let target = file.parent().unwrap().join(&link);
                    if !target.exists() {
                        problems.push(format!("{name}:{n}: the link {link} does not resolve"));
                    }
                }
            }
        }
    }
    assert!(checked > 300, "only {checked} citations read");
    assert!(problems.is_empty(), "{} stale citations:\n{}", problems.len(), problems.join("\n"));
}

/// The reader finds what it must, and a stale citation is one.
#[test]
fn the_citation_reader_sees_paths_symbols_lines_and_links() {
    let found = citations("see src/guard.rs:guarded and docs/design.md §8, (src/files.rs).");
    assert_eq!(found.len(), 3, "{found:?}");
    assert!(found.contains(&("src/guard.rs".to_string(), Some("guarded".to_string()))), "{found:?}");
    assert!(found.contains(&("src/files.rs".to_string(), None)), "{found:?}");
    assert!(found.contains(&("docs/design.md".to_string(), None)), "{found:?}");
    assert_eq!(citations("src/camera.rs:214")[0].1.as_deref(), Some("214"));
    assert!(citations("naga's back/spv/block.rs and mysrc/x.rs").is_empty());
    assert_eq!(
        links("[a](architecture.md#layers) [b](https://x) [c](#here) `float[](1., 2.)`"),
        ["architecture.md"]
    );
    assert_eq!(
        prose("//! `src/a.rs`\n//! ```\n//! src/b.rs\n//! ```\nlet x = \"src/c.rs\";\n", Some("//")).len(),
        1
    );
}
