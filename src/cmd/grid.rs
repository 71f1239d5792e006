//! `trinav grid`: rebuild the behavior grid map from a JSON Lines trace and write, for the
//! chosen steps, G and g as NPY files and PNG panels (environment | G | g).

use anyhow::Context;
use std::path::PathBuf;
use trinav_grid::{replay, GridConfig, GridMode};
use trinav_viz::grid_panel::write_grid_panel;

/// Arguments of `trinav grid`.
#[derive(clap::Args)]
pub struct Args {
    /// JSON Lines trace (`trinav simulate --trace`, or a flight log with the same fields).
    #[arg(long)]
    pub trace: PathBuf,
    /// Output directory (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Write every k-th step (0-based step index; 0 = only the steps of `--steps`).
    #[arg(long, default_value_t = 10)]
    pub every: usize,
    /// Also write these step indices (comma separated, e.g. `0,120`).
    #[arg(long, value_delimiter = ',')]
    pub steps: Vec<usize>,
    /// Grid configuration (TOML, fields of `GridConfig`; default: the paper's).
    #[arg(long)]
    pub grid_config: Option<PathBuf>,
    /// Override the configuration's mode.
    #[arg(long)]
    pub mode: Option<GridMode>,
    /// Skip the panels (NPY only).
    #[arg(long)]
    pub no_png: bool,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut cfg = match &args.grid_config {
        Some(p) => {
            let s = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            GridConfig::from_toml_str(&s).with_context(|| format!("grid config {}", p.display()))?
        }
        None => GridConfig::default(),
    };
    if let Some(mode) = args.mode {
        cfg.mode = mode;
    }
    let text =
        std::fs::read_to_string(&args.trace).with_context(|| format!("reading {}", args.trace.display()))?;
    let trace = replay::parse_trace(&text).with_context(|| format!("trace {}", args.trace.display()))?;
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let select = replay::StepSelection { every: args.every, steps: args.steps.clone() };
    let mode = format!("{:?}", cfg.mode);
    let written = replay::replay(&trace, cfg, &select, &args.out, |f| -> anyhow::Result<()> {
        if !args.no_png {
            let panel = trinav_viz::convert::replay_panel(&trace, f, &mode);
            write_grid_panel(&panel, &args.out.join(format!("step_{:06}", f.index)))?;
        }
        Ok(())
    })
    .with_context(|| format!("replaying {}", args.trace.display()))?;
    println!(
        "replayed {} steps of {}; wrote {written} step(s) (G_*.npy, g_*.npy{}) to {}",
        trace.steps.len(),
        args.trace.display(),
        if args.no_png { "" } else { ", step_*.png, step_*.svg" },
        args.out.display()
    );
    Ok(())
}
