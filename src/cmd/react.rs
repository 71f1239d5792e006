//! `trinav react`: the reaction checks (`trinav_eval::reactions`) for any planners, as a
//! table: does each do the obvious thing at a wall ahead, at a close side reading, with
//! nothing seen, and at a cylinder on the line?

use trinav_eval::reactions::{react, Check, Room};

/// Arguments of `trinav react`.
#[derive(clap::Args)]
pub struct Args {
    /// Planners, comma-separated registry names (e.g. `ppo-trinav,policy:runs/x/checkpoints/last`).
    /// Check a learned policy as its actor alone (`policy:DIR`, no `+sshape`).
    #[arg(long, value_delimiter = ',', required = true)]
    pub methods: Vec<String>,
    /// The kind of world the checks are flown in: `open` (worlds 5-8 m across at 0.5 m/s)
    /// or `lab` (the paper's 1.63 x 2.0 m room at 0.3 m/s, for policies trained in it).
    #[arg(long, default_value = "open")]
    pub room: Room,
    /// Exit with an error when any check fails (for scripts and CI).
    #[arg(long)]
    pub strict: bool,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let registry = trinav_eval::registry::Registry::new(trinav_eval::registry::default_policies_dir());
    // Every name is resolved before anything is flown, so a typo fails at once.
    for m in &args.methods {
        trinav_eval::runner::PlannerFactory::make(&registry, m, &Check::NothingSeen.world_in(args.room))
            .map_err(|e| anyhow::anyhow!("--methods: `{m}`: {e:#}"))?;
    }
    let names: Vec<&str> = Check::ALL.iter().map(|c| c.name()).collect();
    println!("| method | {} |", names.join(" | "));
    println!("|---|{}", "---|".repeat(names.len()));
    let mut failed = 0;
    for m in &args.methods {
        let mut cells = Vec::new();
        for c in Check::ALL {
            let r = react(&registry, m, c, args.room)?;
            failed += usize::from(!r.passed);
            cells.push(format!("{} ({})", if r.passed { "pass" } else { "FAIL" }, r.detail));
        }
        println!("| {m} | {} |", cells.join(" | "));
    }
    println!("\n{failed} of {} checks failed", args.methods.len() * Check::ALL.len());
    if args.strict && failed > 0 {
        anyhow::bail!("{failed} reaction checks failed");
    }
    Ok(())
}
