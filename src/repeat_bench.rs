//! `raysandbox bench viewer --runs N`: the viewer benchmark in N fresh processes, for a
//! slowdown that, when it happens, lasts a whole process. Each run is a child
//! `raysandbox bench viewer`; its summary line (JSON, see `viewer/bench.rs`) gives the
//! ratio of window frames to paired offscreen renders per phase and where the frames'
//! time went. A run is slow when any ratio exceeds [`SLOW_RATIO`].

use std::process::Command;

use anyhow::{Context as _, Result, bail};

/// A run whose window frames cost more than this many paired offscreen renders is slow:
/// normal runs measure 1.0–2.0 here (the panel's egui cost included).
pub const SLOW_RATIO: f64 = 3.0;

/// The stages of the summary line, in its order.
const STAGES: [&str; 6] = ["panel", "acquire", "record", "submit", "present", "GPU wait"];

/// One child run's summary.
struct Run {
    ratios: Vec<f64>,
    /// Per phase, the medians of [`STAGES`].
    stages: Vec<Vec<f64>>,
}

/// Runs the viewer benchmark `runs` times with `args` (the child's options) and prints
/// each run's ratios, the slow runs' stages next to the normal runs', and the count.
/// Fails when a run is slow, so that a script can tell.
pub fn repeat_viewer_bench(runs: usize, args: &[String]) -> Result<()> {
    let exe = std::env::current_exe().context("cannot find the raysandbox binary")?;
    let mut results = Vec::new();
    for k in 1..=runs {
        let output = Command::new(&exe)
            .args(["bench", "viewer"])
            .args(args)
            .output()
            .with_context(|| format!("cannot run {}", exe.display()))?;
        let stdout = String::from_utf8_lossy(&output.stdout);
        let Some(run) = stdout.lines().rev().find_map(parse_summary) else {
            bail!(
                "run {k}: no summary line (exit {}): {}",
                output.status,
                String::from_utf8_lossy(&output.stderr)
            );
        };
        let slow = run.ratios.iter().any(|r| *r > SLOW_RATIO);
        let ratios: Vec<String> = run.ratios.iter().map(|r| format!("{r:.2}")).collect();
        println!("run {k:>3}: ratios {}{}", ratios.join(" "), if slow { "  SLOW" } else { "" });
        results.push((slow, run));
    }
    let slow = results.iter().filter(|(s, _)| *s).count();
    println!();
    println!("| runs | {} |", STAGES.map(|s| format!("{s} ms")).join(" | "));
    println!("|---|{}", "---:|".repeat(STAGES.len()));
    for (label, want) in [("normal", false), ("slow", true)] {
        let chosen: Vec<&Run> = results.iter().filter(|(s, _)| *s == want).map(|(_, r)| r).collect();
        if chosen.is_empty() {
            continue;
        }
        // The first phase: panel hidden, tracing every frame.
        let cells: Vec<String> = (0..STAGES.len())
            .map(|i| {
                let values = chosen.iter().filter_map(|r| r.stages.first().map(|s| s[i]));
                format!("{:.2}", raysandbox::stats::median(values).unwrap_or(f64::NAN))
            })
            .collect();
        println!("| {label} ({} of them), panel hidden | {} |", chosen.len(), cells.join(" | "));
    }
    println!();
    println!("slow runs: {slow} of {runs} (a tracing phase above {SLOW_RATIO}x its paired offscreen render)");
    if slow > 0 {
        bail!("{slow} of {runs} runs were slow");
    }
    Ok(())
}

fn parse_summary(line: &str) -> Option<Run> {
    let value: serde_json::Value = serde_json::from_str(line).ok()?;
    let bench = value.get("viewer_bench")?;
    let numbers =
        |v: &serde_json::Value| -> Option<Vec<f64>> { v.as_array()?.iter().map(|x| x.as_f64()).collect() };
    Some(Run {
        ratios: numbers(bench.get("ratios")?)?,
        stages: bench.get("stages")?.as_array()?.iter().map(numbers).collect::<Option<_>>()?,
    })
}
