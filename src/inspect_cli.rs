//! `raysandbox inspect SCENE --pixel X,Y`: one pixel's ray tree as text, or as JSON with
//! `--json` (src/inspect/, docs/inspector.md).

use std::path::PathBuf;

use anyhow::Result;

use raysandbox::accuracy::KnobArgs;
use raysandbox::gpu::Gpu;
use raysandbox::inspect::{Inspection, text::inspection_text};

/// The options of `raysandbox inspect`.
#[derive(clap::Args)]
pub struct InspectArgs {
    /// Scene file (TOML).
    scene: PathBuf,
    /// The pixel: column and row from the top-left, e.g. 320,180.
    #[arg(long, value_parser = crate::cli_values::parse_pixel)]
    pixel: [u32; 2],
    /// Image width in pixels [default: 640, or derived from --height and the film's aspect].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    width: Option<u32>,
    /// Image height in pixels [default: derived from the width and the film's aspect].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    height: Option<u32>,
    /// Print the tree as JSON instead of text.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    knobs: KnobArgs,
}

/// `raysandbox inspect`.
pub fn inspect(args: InspectArgs) -> Result<()> {
    let InspectArgs { scene, pixel, width, height, json, knobs } = args;
    let setup = raysandbox::snapshot::Setup {
        shader: None,
        dialect: None,
        scene: Some(scene),
        width,
        height,
        time: 0.0,
        frames: 1,
        mouse: None,
        knobs: knobs.chosen(),
        alpha: false,
    };
    // The scene first: a bad file fails before the GPU starts.
    let prepared = setup.prepare()?;
    let gpu = Gpu::headless()?;
    let inspection = Inspection::of(&gpu, &prepared.scene, &prepared.frame, pixel)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&inspection)?);
    } else {
        print!("{}", inspection_text(&inspection));
    }
    Ok(())
}
