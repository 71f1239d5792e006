//! `trinav sitl`: the project's simulated Crazyflie served on a UDP port, from a scenario
//! file. `trinav fly --uri udp://...`, cflib and CrazySim's clients connect to it.

use anyhow::Context;
use std::io::Write;
use std::net::{IpAddr, SocketAddr};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use trinav_flight::server::SitlServer;
use trinav_flight::{SimVehicle, SitlConfig};
use trinav_sim::{DynamicsKind, Scenario};

/// Arguments of `trinav sitl`.
#[derive(clap::Args)]
pub struct Args {
    /// The world the vehicle flies in (its start is where the vehicle "boots").
    #[arg(long)]
    pub scenario: PathBuf,
    /// Address to listen on (loopback by default; CrazySim and cflib scan 19850-19859).
    #[arg(long, default_value = "127.0.0.1")]
    pub bind: IpAddr,
    /// UDP port (0 picks a free one; the address is printed on the first line).
    #[arg(long, default_value_t = 19850)]
    pub port: u16,
    /// Vehicle settings as TOML (fields of `SitlConfig`: dynamics, sensor_noise, seed,
    /// latency_s, packet_loss, battery_v, multiranger, flow_deck, protocol_version,
    /// moved_after_boot, [faults]); the flags below override it.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Dynamics model: kinematic or quadrotor.
    #[arg(long)]
    pub dynamics: Option<DynamicsKind>,
    /// One-way latency added to every packet (ms, 0-1000).
    #[arg(long)]
    pub latency_ms: Option<f64>,
    /// Probability of losing a log-data packet or a setpoint (0-0.5).
    #[arg(long)]
    pub packet_loss: Option<f64>,
    /// Seed of sensor noise and packet loss.
    #[arg(long)]
    pub seed: Option<u64>,
    /// No sensor noise.
    #[arg(long)]
    pub no_noise: bool,
    /// Battery voltage at rest (V, 2.5-4.5).
    #[arg(long)]
    pub battery: Option<f64>,
    /// Fault: the link drops at this time after takeoff (s) ...
    #[arg(long)]
    pub fault_link_drop_at: Option<f64>,
    /// ... for this long (s, default 1).
    #[arg(long)]
    pub fault_link_drop_for: Option<f64>,
    /// Fault: the range log block stops at this time after takeoff (s).
    #[arg(long)]
    pub fault_ranges_stale_at: Option<f64>,
    /// Fault: this beam (0 front, 1 left, 2 right) reads 32767 forever ...
    #[arg(long)]
    pub fault_stuck_beam: Option<usize>,
    /// ... from this time after takeoff (s, default 0).
    #[arg(long)]
    pub fault_stuck_beam_at: Option<f64>,
    /// Stop serving after this many seconds (default: until Ctrl-C).
    #[arg(long)]
    pub duration: Option<f64>,
}

fn config(args: &Args) -> anyhow::Result<SitlConfig> {
    let mut c: SitlConfig = match &args.config {
        Some(p) => {
            let text = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            toml::from_str(&text).with_context(|| format!("SITL config {}", p.display()))?
        }
        None => SitlConfig::default(),
    };
    if let Some(d) = args.dynamics {
        c.dynamics = d;
    }
    if let Some(l) = args.latency_ms {
        c.latency_s = l / 1000.0;
    }
    if let Some(p) = args.packet_loss {
        c.packet_loss = p;
    }
    if let Some(s) = args.seed {
        c.seed = s;
    }
    if args.no_noise {
        c.sensor_noise = false;
    }
    if let Some(b) = args.battery {
        c.battery_v = b;
    }
    let f = &mut c.faults;
    f.link_drop_at_s = args.fault_link_drop_at.or(f.link_drop_at_s);
    f.link_drop_for_s = args.fault_link_drop_for.or(f.link_drop_for_s);
    f.ranges_stale_at_s = args.fault_ranges_stale_at.or(f.ranges_stale_at_s);
    f.stuck_beam = args.fault_stuck_beam.or(f.stuck_beam);
    if let Some(t) = args.fault_stuck_beam_at {
        f.stuck_beam_at_s = t;
    }
    c.validate().map_err(|e| anyhow::anyhow!("SITL setting {e}"))?;
    Ok(c)
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let cfg = config(&args)?;
    let sc = Scenario::load(&args.scenario)?;
    let vehicle = SimVehicle::new(&sc, &cfg).map_err(|e| anyhow::anyhow!("{e}"))?;
    let addr = SocketAddr::new(args.bind, args.port);
    if let Some(d) = args.duration {
        anyhow::ensure!(d > 0.0 && d.is_finite(), "--duration must be a positive number of seconds, got {d}");
    }
    let server = SitlServer::bind(addr, vehicle).with_context(|| format!("binding udp://{addr}"))?;
    let local = server.local_addr()?;
    println!("trinav sitl: {} on udp://{local}", sc.name);
    std::io::stdout().flush()?;
    let stop = Arc::new(AtomicBool::new(false));
    super::fly::stop_on_ctrl_c(stop.clone());
    if let Some(d) = args.duration {
        let s = stop.clone();
        std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_secs_f64(d));
            s.store(true, Ordering::Relaxed);
        });
    }
    let report = server.run(&stop)?;
    let v = &report.vehicle;
    println!(
        "served {} packets in, {} out, {} dropped; takeoffs {}, landings {}, falls {:?}, contacts {:?}, min clearance {}",
        report.stats.received,
        report.stats.sent,
        report.stats.dropped,
        v.takeoffs,
        v.landings,
        v.falls,
        v.contacts,
        v.min_clearance_m.map_or("n/a".into(), |c| format!("{c:.3} m"))
    );
    Ok(())
}
