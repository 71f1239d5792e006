//! `trinav`: the command-line front end. Glue only: parse, validate, dispatch, report.
//! Every subcommand lives in `cmd/` and calls into the library crates.

mod cmd;

use clap::{Parser, Subcommand};

/// Sparse-range UAV navigation: simulate, build behavior grid maps, train PPO, compare
/// planners, reproduce the paper.
#[derive(Parser)]
#[command(name = "trinav", version, about, long_about = None)]
struct Cli {
    /// Log filter (tracing syntax, e.g. `info` or `trinav_ppo=debug`; default `warn`,
    /// or the `RUST_LOG` environment variable).
    #[arg(long, global = true)]
    log: Option<String>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Write a scenario (a suite cell or a built-in world) as TOML, or render one to PNG.
    Scenario(cmd::scenario::Args),
    /// Run one episode of a scenario and target with a planner; optionally write a trace.
    Simulate(cmd::simulate::Args),
    /// Rebuild the behavior grid map from a trace; write G and g as .npy and PNG panels.
    Grid(cmd::grid::Args),
    /// Train a PPO policy (navigation presets or the Pendulum check).
    Train(cmd::train::Args),
    /// Evaluate planners on suite cells and instances; resumable.
    Eval(cmd::eval::Args),
    /// Fit the suite's layout rules to the paper's path lengths and clearances.
    Calibrate(cmd::calibrate::Args),
    /// Reaction checks: does a planner turn at a wall ahead, away from a close side
    /// reading, hold with nothing seen, pass a cylinder on the line?
    React(cmd::react::Args),
    /// Regenerate every table and figure of the paper into one report.
    Reproduce(cmd::reproduce::Args),
    /// Micro-benchmarks that users can run on their own machine.
    Bench(cmd::bench::Args),
    /// Fly a planner on a Crazyflie (radio://, usb://) or a simulated one (udp://), land at
    /// the target or on any fault; writes a trace.
    Fly(cmd::fly::Args),
    /// Serve the simulated Crazyflie on a UDP port (for `fly`, cflib, CrazySim clients).
    Sitl(cmd::sitl::Args),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let filter = cli.log.clone().or_else(|| std::env::var("RUST_LOG").ok()).unwrap_or_else(|| "warn".into());
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::new(filter))
        .with_writer(std::io::stderr)
        .init();
    let result = match cli.command {
        Command::Scenario(a) => cmd::scenario::run(a),
        Command::Simulate(a) => cmd::simulate::run(a),
        Command::Grid(a) => cmd::grid::run(a),
        Command::Train(a) => cmd::train::run(a),
        Command::Eval(a) => cmd::eval::run(a),
        Command::Calibrate(a) => cmd::calibrate::run(a),
        Command::React(a) => cmd::react::run(a),
        Command::Reproduce(a) => cmd::reproduce::run(a),
        Command::Bench(a) => cmd::bench::run(a),
        Command::Fly(a) => cmd::fly::run(a),
        Command::Sitl(a) => cmd::sitl::run(a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
