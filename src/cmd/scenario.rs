//! `trinav scenario`: write a suite cell or the training world as TOML, check any
//! scenario file, and render a world to PNG.

use anyhow::Context;
use std::path::PathBuf;

/// Arguments of `trinav scenario`.
#[derive(clap::Args)]
pub struct Args {
    /// The world: --scenario/--from FILE, --suite paper, or --training.
    #[command(flatten)]
    pub world: super::world::WorldArgs,
    /// Write the scenario as TOML here (default: print to stdout unless --render is given).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Render the world to this PNG (and an SVG beside it).
    #[arg(long)]
    pub render: Option<PathBuf>,
    /// Width of the rendered PNG (pixels).
    #[arg(long, default_value_t = 800)]
    pub width: u32,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let sc = args.world.load()?;
    if let Some(out) = &args.out {
        std::fs::write(out, sc.to_toml_string()).with_context(|| format!("writing {}", out.display()))?;
        eprintln!("wrote {} ({} obstacles, {} targets)", out.display(), sc.obstacles.len(), sc.targets.len());
    } else if args.render.is_none() {
        print!("{}", sc.to_toml_string());
    }
    if let Some(png) = &args.render {
        let world = trinav_viz::convert::world_of(&sc, 0.0);
        let files = trinav_viz::trajectories::write_world(&world, &[], &sc.name, args.width, png)?;
        eprintln!("rendered {} and {}", files.png.display(), files.svg.display());
    }
    Ok(())
}
