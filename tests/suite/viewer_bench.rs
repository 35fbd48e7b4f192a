//! The window's frame cost against the offscreen render of the same frame, in a short
//! run of `raysandbox bench viewer` under Xvfb: a tracing window frame may cost at most
//! `SLOW_RATIO` (3×) its paired offscreen render. The benchmark runs twice, each in a
//! fresh process: the first fills Mesa's shader cache, because a process whose pipelines
//! miss that cache draws every tracing window frame 10–40× slower on lavapipe (README
//! "Benchmarks", issue 12, not fixed); the second is measured, so that any other
//! regression of the window path cannot hide.

use std::process::Command;

use crate::common::gpu;
use crate::xvfb::{Xvfb, require_tools};

#[test]
fn a_tracing_window_frame_costs_at_most_three_paired_offscreen_renders() {
    if gpu().is_none() || !require_tools() {
        return;
    }
    let x = Xvfb::start();
    let run = |frames: &str| {
        Command::new(env!("CARGO_BIN_EXE_raysandbox"))
            .args(["bench", "viewer", "--runs", "1", "--frames", frames, "--width", "320", "--height", "180"])
            .env("DISPLAY", &x.display)
            .output()
            .expect("the benchmark runs")
    };
    // Fills the shader cache (its ratios are not asserted: see the module's comment).
    let warm_up = run("12");
    eprintln!(
        "warm-up: {}",
        String::from_utf8_lossy(&warm_up.stdout).lines().find(|l| l.contains("ratios")).unwrap_or("")
    );
    let output = run("12");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    let run = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("run"))
        .unwrap_or_else(|| panic!("no run line:\n{stdout}\n{stderr}"));
    eprintln!("{run}");
    let ratios: Vec<f64> = run.split_whitespace().filter_map(|w| w.parse().ok()).collect();
    assert!(ratios.len() >= 2, "a ratio per tracing phase: {run}");
    assert!(
        output.status.success(),
        "a tracing phase cost more than 3x its paired offscreen render:\n{stdout}\n{stderr}"
    );
    assert!(ratios.iter().all(|r| *r > 0.0 && *r <= 3.0), "{run}");
}
