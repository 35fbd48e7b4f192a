//! The `raysandbox` binary: parses the command line and hands over to [`cli::run`].

mod cli;
mod cli_values;
mod inspect_cli;
mod record_cli;
mod repeat_bench;
mod viewer;

use std::process::ExitCode;

fn main() -> ExitCode {
    // Warnings, but not winit's about an X server without XSETTINGS or a screen size
    // (Xvfb, remote displays), egui-wgpu's preference of a non-sRGB surface, which
    // raysandbox chooses on purpose, nor wgpu's list of downlevel flags an adapter lacks
    // (lavapipe without half floats on a CPU without F16C; raysandbox uses none of
    // them): noise at every start that asks nothing of the user.
    let filter = "warn,winit=error,egui_wgpu=error,wgpu_core::instance=error";
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or(filter)).init();
    match cli::run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::FAILURE
        }
    }
}
