//! One module per subcommand. Each exposes `Args` (clap) and `run(Args) -> anyhow::Result<()>`.

pub mod bench;
pub mod calibrate;
pub mod common;
pub mod eval;
pub mod fly;
pub mod grid;
pub mod progress;
pub mod react;
pub mod reproduce;
pub mod scenario;
pub mod simulate;
pub mod sitl;
pub mod train;
pub mod world;
