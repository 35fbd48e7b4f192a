//! `raysandbox snapshot`, run as a CI job would: passing, failing with the actual image
//! and the heatmap, blessing, a missing golden, tolerance boundaries, JUnit XML, a
//! located error in snapshots.toml, determinism; and the examples' own cases.

use std::path::Path;
use std::process::{Command, Output};

use raysandbox::snapshot::Setup;

use crate::common::{gpu, load_png, require_gpu, root};

fn snapshot(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_raysandbox"))
        .arg("snapshot")
        .arg(dir)
        .args(args)
        .env_remove("RAYSANDBOX_BLESS")
        .output()
        .expect("the binary runs")
}

fn text(output: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr))
}

/// A GLSL Sandbox shader of one flat colour, red = `red`/255 exactly (GLSL colours are
/// stored as written).
fn flat(red: u8) -> String {
    format!("void main() {{\n  gl_FragColor = vec4({red}.0 / 255.0, 0.2, 0.3, 1.0);\n}}\n")
}

const CASES: &str = "[[case]]\nname = \"flat\"\nshader = \"flat.frag\"\nsize = [32, 16]\ntolerance = \"exact\"\n\n\
                     [[case]]\nname = \"flat-loose\"\nshader = \"flat.frag\"\nsize = [32, 16]\ntolerance = { max_channel = 1 }\n\n\
                     [[case]]\nname = \"clock\"\nshader = \"clock.frag\"\nsize = [16, 8]\ntime = 3.5\n";

fn setup_dir(dir: &Path) {
    std::fs::write(dir.join("snapshots.toml"), CASES).unwrap();
    std::fs::write(dir.join("flat.frag"), flat(128)).unwrap();
    std::fs::copy(root().join("examples/shaders/glsl/clock.frag"), dir.join("clock.frag")).unwrap();
}

#[test]
fn snapshot_passes_fails_blesses_and_reports() {
    if gpu().is_none() {
        return;
    }
    let work = tempfile::tempdir().unwrap();
    let dir = work.path();
    setup_dir(dir);
    let golden = dir.join("golden");

    // No goldens: every case fails, none is written.
    let run = snapshot(dir, &[]);
    assert_eq!(run.status.code(), Some(1), "{}", text(&run));
    assert_eq!(text(&run).matches("NEW").count(), 3, "{}", text(&run));
    assert!(!golden.exists());

    // --bless writes them and says which; then the run passes.
    let run = snapshot(dir, &["--bless"]);
    assert!(run.status.success(), "{}", text(&run));
    assert_eq!(text(&run).matches("BLESS").count(), 3, "{}", text(&run));
    let run = snapshot(dir, &[]);
    assert!(run.status.success(), "{}", text(&run));
    assert_eq!(text(&run).matches("PASS").count(), 3, "{}", text(&run));
    let adapter = gpu().unwrap().adapter.get_info().name;
    assert!(
        text(&run).contains(&format!("3 cases on {adapter}")),
        "the summary names the adapter, {adapter}: {}",
        text(&run)
    );

    // One level of red: the exact case fails with the actual image and the heatmap; the
    // case allowing 1 passes (its boundary), and would fail at 2 levels.
    std::fs::write(dir.join("flat.frag"), flat(129)).unwrap();
    let run = snapshot(dir, &[]);
    assert_eq!(run.status.code(), Some(1), "{}", text(&run));
    let out = text(&run);
    assert!(
        out.lines().any(|l| l.starts_with("FAIL") && l.contains(" flat ") && l.contains("max   1")),
        "{out}"
    );
    assert!(out.lines().any(|l| l.starts_with("PASS") && l.contains("flat-loose")), "{out}");
    let actual = load_png(&golden.join("flat.actual.png"));
    assert_eq!(actual.get_pixel(0, 0).0[0], 129);
    let heat = load_png(&golden.join("flat.diff.png"));
    assert_eq!(heat.dimensions(), (32, 16));
    assert!(!golden.join("flat-loose.actual.png").exists(), "a pass writes nothing");

    // Two levels: the loose case fails too. JUnit: one testcase per case, the failing
    // ones with a failure.
    std::fs::write(dir.join("flat.frag"), flat(130)).unwrap();
    let report = dir.join("report.xml");
    let run = snapshot(dir, &["--junit", report.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(1));
    assert!(text(&run).lines().any(|l| l.starts_with("FAIL") && l.contains("flat-loose")), "{}", text(&run));
    let xml = std::fs::read_to_string(&report).unwrap();
    let doc = roxmltree::Document::parse(&xml).expect("the report is XML");
    let cases: Vec<_> = doc.descendants().filter(|n| n.has_tag_name("testcase")).collect();
    assert_eq!(cases.len(), 3, "{xml}");
    let failing: Vec<&str> = cases
        .iter()
        .filter(|c| c.children().any(|n| n.has_tag_name("failure")))
        .map(|c| c.attribute("name").unwrap())
        .collect();
    assert_eq!(failing, ["flat", "flat-loose"], "{xml}");

    // A pass removes the failure's files left by an earlier run: flat is back at 128.
    std::fs::write(dir.join("flat.frag"), flat(128)).unwrap();
    assert!(golden.join("flat.actual.png").exists(), "the failure above left its image");
    let run = snapshot(dir, &["--filter", "flat"]);
    assert!(run.status.success(), "{}", text(&run));
    assert!(!golden.join("flat.actual.png").exists() && !golden.join("flat.diff.png").exists());
    std::fs::write(dir.join("flat.frag"), flat(130)).unwrap();

    // A golden of another size fails, saying so, with the actual image beside it.
    std::fs::write(dir.join("snapshots.toml"), CASES.replace("size = [16, 8]", "size = [18, 8]")).unwrap();
    let run = snapshot(dir, &["--filter", "clock"]);
    assert_eq!(run.status.code(), Some(1), "{}", text(&run));
    assert!(text(&run).contains("size (18, 8), the golden's (16, 8)"), "{}", text(&run));
    assert_eq!(load_png(&golden.join("clock.actual.png")).dimensions(), (18, 8));
    std::fs::write(dir.join("snapshots.toml"), CASES).unwrap();

    // --filter runs a subset; --bless then fixes the failing ones only.
    let run = snapshot(dir, &["--filter", "clock"]);
    assert!(run.status.success(), "{}", text(&run));
    assert_eq!(text(&run).matches("PASS").count(), 1, "{}", text(&run));
    let run = snapshot(dir, &["--bless"]);
    assert!(run.status.success(), "{}", text(&run));
    assert_eq!(text(&run).matches("BLESS").count(), 2, "{}", text(&run));
    assert!(!golden.join("flat.actual.png").exists(), "blessing removes the failure's files");
    assert!(snapshot(dir, &[]).status.success());

    // A missing golden fails the run again.
    std::fs::remove_file(golden.join("clock.png")).unwrap();
    let run = snapshot(dir, &[]);
    assert_eq!(run.status.code(), Some(1));
    assert!(text(&run).lines().any(|l| l.starts_with("NEW") && l.contains("clock")), "{}", text(&run));
}

/// The default tolerance is portable: one level anywhere passes (another CPU's
/// rounding), two fail; `--exact` holds every case to the byte.
#[test]
fn the_default_tolerance_allows_one_level_and_exact_none() {
    if gpu().is_none() {
        return;
    }
    let work = tempfile::tempdir().unwrap();
    let dir = work.path();
    std::fs::write(
        dir.join("snapshots.toml"),
        "[[case]]\nname = \"flat\"\nshader = \"flat.frag\"\nsize = [32, 16]\n",
    )
    .unwrap();
    std::fs::write(dir.join("flat.frag"), flat(128)).unwrap();
    assert!(snapshot(dir, &["--bless"]).status.success());
    std::fs::write(dir.join("flat.frag"), flat(129)).unwrap();
    let run = snapshot(dir, &[]);
    assert!(run.status.success(), "one level passes the default: {}", text(&run));
    let run = snapshot(dir, &["--exact"]);
    assert_eq!(run.status.code(), Some(1), "{}", text(&run));
    assert!(text(&run).contains("a channel differs by 1 > 0"), "{}", text(&run));
    std::fs::write(dir.join("flat.frag"), flat(130)).unwrap();
    let run = snapshot(dir, &[]);
    assert_eq!(run.status.code(), Some(1), "two levels fail the default: {}", text(&run));
    assert!(text(&run).contains("100.000% of pixels differ by more than 1"), "{}", text(&run));
}

/// A case whose shader makes naga panic is an ERROR with the internal error, and the
/// cases after it still run (naga's own behaviour, `RAYSANDBOX_NAGA_UNPATCHED`, makes
/// tests/shaders/glsl/out_arguments.glsl panic in its SPIR-V writer).
#[test]
fn a_panicking_case_is_an_error_and_the_rest_run() {
    if gpu().is_none() {
        return;
    }
    let work = tempfile::tempdir().unwrap();
    let dir = work.path();
    let panics = root().join("tests/shaders/glsl/out_arguments.glsl");
    std::fs::write(
        dir.join("snapshots.toml"),
        format!(
            "[[case]]\nname = \"panics\"\nshader = {:?}\nsize = [8, 4]\n\n\
             [[case]]\nname = \"flat\"\nshader = \"flat.frag\"\nsize = [8, 4]\n",
            panics.display().to_string()
        ),
    )
    .unwrap();
    std::fs::write(dir.join("flat.frag"), flat(128)).unwrap();
    assert!(snapshot(dir, &["--bless"]).status.success(), "both render with the copy on");
    let run = Command::new(env!("CARGO_BIN_EXE_raysandbox"))
        .arg("snapshot")
        .arg(dir)
        .env(raysandbox::out_arguments::UNPATCHED_ENV, "1")
        .output()
        .unwrap();
    let out = text(&run);
    assert_eq!(run.status.code(), Some(1), "{out}");
    assert!(
        out.lines()
            .any(|l| l.starts_with("ERROR") && l.contains("panics") && l.contains("internal error in naga")),
        "{out}"
    );
    assert!(out.lines().any(|l| l.starts_with("PASS") && l.contains("flat")), "{out}");
    assert!(out.contains("1 passed, 0 failed, 0 without a golden, 1 errors"), "{out}");
    assert!(!out.contains("panicked at"), "{out}");
}

/// A malformed snapshots.toml is an error at its line and column; a filter that matches
/// nothing fails rather than passing vacuously.
#[test]
fn snapshot_refuses_malformed_lists_and_empty_runs() {
    if gpu().is_none() {
        return;
    }
    let work = tempfile::tempdir().unwrap();
    let dir = work.path();
    std::fs::write(
        dir.join("snapshots.toml"),
        "[[case]]\nname = \"a\"\nshader = \"x.frag\"\nsise = [1, 2]\n",
    )
    .unwrap();
    let run = snapshot(dir, &[]);
    assert_eq!(run.status.code(), Some(1));
    assert!(text(&run).contains("snapshots.toml:4:1"), "{}", text(&run));
    assert!(text(&run).contains("sise"), "{}", text(&run));
    setup_dir(dir);
    let run = snapshot(dir, &["--filter", "nothing-matches"]);
    assert_eq!(run.status.code(), Some(1));
    assert!(text(&run).contains("no case ran"), "{}", text(&run));
}

/// The same case on the same adapter gives the same bytes, run after run.
#[test]
fn snapshots_are_deterministic() {
    let gpu = require_gpu!();
    let glsl = root().join("examples/shaders/glsl");
    for setup in [
        Setup::shader(glsl.join("raytracer.frag")).size(96, 54).at(1.25),
        Setup::shader(glsl.join("feedback.frag")).size(32, 16).frames(7),
        Setup::scene(root().join("examples/scenes/spheres.toml")).size(96, 54),
    ] {
        let first = setup.render(gpu).unwrap();
        let second = setup.render(gpu).unwrap();
        assert!(first == second, "{setup:?} differs between runs");
    }
}

/// The examples' snapshot list passes against its checked-in goldens: what docs/headless.md's
/// CI section runs.
#[test]
fn the_example_snapshots_pass() {
    if gpu().is_none() {
        return;
    }
    let run = snapshot(&root().join("examples/snapshots"), &[]);
    assert!(run.status.success(), "{}", text(&run));
    assert_eq!(text(&run).matches("PASS").count(), 5, "{}", text(&run));
}
