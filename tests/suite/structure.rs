//! The code's structure against docs/architecture.md: every module in exactly one
//! layer of its table, every `use` of another module going to the same layer or one
//! below (`crate::` in the library, `raysandbox::` and `crate::` in the binary), and no
//! circle of files that use each other. Read from the sources as text, the way a
//! reviewer reads the imports; test code (a `#[cfg(test)]` section, a `*tests.rs` file)
//! is left out.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use crate::common::root;

/// The layer table of docs/architecture.md: module name to layer number.
fn layers() -> BTreeMap<String, u32> {
    let doc = std::fs::read_to_string(root().join("docs/architecture.md")).unwrap();
    let mut layers = BTreeMap::new();
    for line in doc.lines() {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let (Some(number), Some(modules)) = (cells.get(1).and_then(|c| c.parse::<u32>().ok()), cells.get(3))
        else {
            continue;
        };
        for module in modules.split(',').map(str::trim).filter(|m| !m.is_empty()) {
            let before = layers.insert(module.to_string(), number);
            assert!(before.is_none(), "{module} is in two layers of docs/architecture.md");
        }
    }
    assert!(layers.len() > 20, "docs/architecture.md's layer table was not found");
    layers
}

/// Every `.rs` file under `dir`.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The module path of a file relative to `src/` (`scene/mesh.rs` is `scene::mesh`).
fn module_path(relative: &str) -> Vec<String> {
    let stem = relative.trim_end_matches(".rs").trim_end_matches("/mod");
    if stem == "lib" || stem == "main" {
        return Vec::new();
    }
    stem.split('/').map(str::to_string).collect()
}

/// The file of the longest prefix of `path` that is a module, relative to `src/`.
fn module_file(src: &Path, path: &[String]) -> Option<String> {
    (1..=path.len()).rev().find_map(|n| {
        let joined = path[..n].join("/");
        [format!("{joined}.rs"), format!("{joined}/mod.rs")].into_iter().find(|f| src.join(f).is_file())
    })
}

/// The identifiers `a::b::c` after `at` in `line`.
fn segments(line: &str, at: usize) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = &line[at..];
    loop {
        let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        if name.is_empty() {
            break;
        }
        rest = &rest[name.len()..];
        out.push(name);
        match rest.strip_prefix("::") {
            Some(r) => rest = r,
            None => break,
        }
    }
    out
}

/// The module paths one file uses: every `crate::`, `raysandbox::` and `super::` path
/// outside comments and test code. (Both crates' modules live under `src/`, and no name
/// is a module of both, so a path names a file whichever crate it starts from.)
fn uses(relative: &str, text: &str) -> Vec<Vec<String>> {
    let here = module_path(relative);
    let parent = here[..here.len().saturating_sub(1)].to_vec();
    let mut out = Vec::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        if line.trim_start().starts_with("#[cfg(test)]") {
            break;
        }
        for prefix in ["crate::", "raysandbox::"] {
            for (at, _) in code.match_indices(prefix) {
                let before = code[..at].chars().last();
                if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
                    continue;
                }
                out.push(segments(code, at + prefix.len()));
            }
        }
        for (at, _) in code.match_indices("super::") {
            if code[..at].ends_with("super::") {
                continue; // counted from the first `super::` of a chain
            }
            let mut base = parent.clone();
            let mut rest = at + "super::".len();
            while code[rest..].starts_with("super::") {
                base.pop();
                rest += "super::".len();
            }
            base.extend(segments(code, rest));
            out.push(base);
        }
    }
    out
}

#[test]
fn imports_follow_the_layers_of_docs_architecture_md_and_no_files_form_a_circle() {
    let layers = layers();
    let src = root().join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    // Every module of both crates is in the table, and nothing else is.
    let declared = |crate_root: &str| -> BTreeSet<String> {
        std::fs::read_to_string(src.join(crate_root))
            .unwrap()
            .lines()
            .filter_map(|l| l.trim().strip_prefix("pub mod ").or_else(|| l.trim().strip_prefix("mod ")))
            .map(|l| l.trim_end_matches(';').to_string())
            .collect()
    };
    let mut modules = declared("lib.rs");
    modules.extend(declared("main.rs"));
    modules.insert("main".to_string());
    let listed: BTreeSet<String> = layers.keys().cloned().collect();
    assert_eq!(modules, listed, "docs/architecture.md's layers against src/lib.rs and src/main.rs");

    let layer_of = |relative: &str| -> u32 {
        let top = module_path(relative).first().cloned().unwrap_or_else(|| "main".to_string());
        layers[&top]
    };
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut violations = Vec::new();
    for file in &files {
        let relative = file.strip_prefix(&src).unwrap().to_string_lossy().replace('\\', "/");
        if relative.ends_with("tests.rs") || relative == "lib.rs" {
            continue;
        }
        let text = std::fs::read_to_string(file).unwrap();
        for path in uses(&relative, &text) {
            let Some(target) = module_file(&src, &path) else { continue };
            if target == relative || target == "lib.rs" || target == "main.rs" {
                continue;
            }
            let (from, to) = (layer_of(&relative), layer_of(&target));
            if to > from {
                violations.push(format!("src/{relative} (layer {from}) uses src/{target} (layer {to})"));
            }
            graph.entry(relative.clone()).or_default().insert(target);
        }
    }
    assert!(violations.is_empty(), "imports that run up the layers:\n{}", violations.join("\n"));
    assert!(graph.len() > 40, "the imports were not read: {} files", graph.len());

    // Circles: a depth-first walk that meets a file on its own path.
    fn walk(
        file: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
        circles: &mut Vec<String>,
    ) {
        if let Some(k) = path.iter().position(|p| p == file) {
            circles.push(format!("{} -> {file}", path[k..].join(" -> ")));
            return;
        }
        if !done.insert(file.to_string()) {
            return;
        }
        path.push(file.to_string());
        for next in graph.get(file).into_iter().flatten() {
            walk(next, graph, path, done, circles);
        }
        path.pop();
    }
    let mut circles = Vec::new();
    let mut done = BTreeSet::new();
    for file in graph.keys() {
        walk(file, &graph, &mut Vec::new(), &mut done, &mut circles);
    }
    assert!(circles.is_empty(), "files that use each other:\n{}", circles.join("\n"));
}

/// The reader of the imports sees what it must: a known import of each kind, and
/// nothing in comments or test code.
#[test]
fn the_import_reader_sees_crate_super_and_library_paths() {
    let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let library =
        uses("scene/mesh.rs", "use super::file::{MaterialTable, MeshFile};\nuse crate::accuracy::Knobs;\n");
    assert!(library.contains(&names(&["scene", "file"])), "{library:?}");
    assert!(library.contains(&names(&["accuracy", "Knobs"])), "{library:?}");
    let binary = uses(
        "viewer/running/editing.rs",
        "use super::super::editor::EditorError;\nuse raysandbox::gpu::Gpu;\n",
    );
    assert!(binary.contains(&names(&["viewer", "editor", "EditorError"])), "{binary:?}");
    assert!(binary.contains(&names(&["gpu", "Gpu"])), "{binary:?}");
    let src = root().join("src");
    assert_eq!(
        module_file(&src, &names(&["viewer", "editor", "EditorError"])).as_deref(),
        Some("viewer/editor/mod.rs")
    );
    assert_eq!(module_file(&src, &names(&["scene", "file", "MeshFile"])).as_deref(), Some("scene/file.rs"));
    assert!(uses("a.rs", "// use crate::b::c;\n#[cfg(test)]\nuse crate::d;\n").is_empty());
}

/// No function outside test code is longer than 100 lines: a longer one does several
/// things, and each deserves a name. (Counted from its `fn` line to its closing brace.)
#[test]
fn no_function_outside_tests_is_over_100_lines() {
    let src = root().join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut long = Vec::new();
    for file in files {
        let relative = file.strip_prefix(&src).unwrap().to_string_lossy().replace('\\', "/");
        if relative.ends_with("tests.rs") {
            continue;
        }
        let text = std::fs::read_to_string(&file).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let mut i = 0;
        while i < lines.len() {
            let line = lines[i].trim_start();
            if line.starts_with("#[cfg(test)]") {
                break;
            }
            let signature = ["fn ", "pub fn ", "pub(crate) fn ", "pub(super) fn ", "async fn "]
                .iter()
                .any(|p| line.starts_with(p));
            if signature && !line.trim_end().ends_with(';') {
                let (mut depth, mut opened, mut j) = (0i64, false, i);
                while j < lines.len() {
                    let code = lines[j].split("//").next().unwrap_or("");
                    depth += code.matches('{').count() as i64 - code.matches('}').count() as i64;
                    opened |= code.contains('{');
                    if opened && depth <= 0 {
                        break;
                    }
                    j += 1;
                }
                if j - i + 1 > 100 {
                    let name: String = line
                        .split("fn ")
                        .nth(1)
                        .unwrap_or("")
                        .chars()
                        .take_while(|c| c.is_alphanumeric() || *c == '_')
                        .collect();
                    long.push(format!("src/{relative}: {name} is {} lines", j - i + 1));
                }
                i = j;
            }
            i += 1;
        }
    }
    assert!(long.is_empty(), "{}", long.join("\n"));
}
