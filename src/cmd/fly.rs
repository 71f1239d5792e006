//! `trinav fly`: fly a planner on a Crazyflie (or `trinav sitl`, or CrazySim) through a
//! known scenario, with the safety monitors of trinav-flight; writes a trace.

use anyhow::Context;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;
use trinav_flight::cf_link::CrazyflieLink;
use trinav_flight::uri::LinkUri;
use trinav_flight::{fly, EndReason, FlightConfig, FlightSummary, Mission};
use trinav_sim::Scenario;

/// Arguments of `trinav fly`.
#[derive(clap::Args)]
pub struct Args {
    /// The vehicle: radio://N/CHANNEL/RATE/ADDRESS (Crazyradio), usb://N, or
    /// udp://HOST:PORT (trinav sitl, CrazySim).
    #[arg(long)]
    pub uri: String,
    /// The known world: workspace (the geofence), start (= where the vehicle was powered
    /// on: the Flow deck's origin), targets, obstacles (docs/flight.md).
    #[arg(long)]
    pub scenario: PathBuf,
    /// Target index in the scenario.
    #[arg(long, default_value_t = 0)]
    pub target: usize,
    /// Planner: mpc, dwa, apf, goal, ppo-standard, ppo-enhanced, ppo-nomap,
    /// ppo-nomap-sshape, ppo-avoid, ppo-lab, policy:DIR[+sshape], NAME:FILE.toml, NAME+sshape,
    /// NAME+fence (not oracle: a real flight has no true world).
    #[arg(long, default_value = "mpc")]
    pub planner: String,
    /// Connect, run the checks and print the commands the planner would send, without
    /// arming.
    #[arg(long)]
    pub dry_run: bool,
    /// Write the trace here (default flights/<scenario>-t<target>-<unix time>.jsonl).
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Flight settings as TOML (fields of `FlightConfig`, docs/flight.md); the flags below
    /// override it.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Land after this long navigating (s; default the scenario's max_steps x dt; in a dry
    /// run, how long to print commands).
    #[arg(long)]
    pub max_time: Option<f64>,
    /// A log block older than this is stale: hover, then land (s, (0, 2]).
    #[arg(long)]
    pub stale_after: Option<f64>,
    /// Geofence margin from the workspace edge (m, [0, 2]).
    #[arg(long)]
    pub geofence_margin: Option<f64>,
    /// Refuse to take off below this battery voltage (V, [3.0, 4.3]).
    #[arg(long)]
    pub min_battery: Option<f64>,
    /// Give up connecting after this long (s).
    #[arg(long, default_value_t = 5.0)]
    pub connect_timeout: f64,
    /// Do not stop on a keypress (Enter) -- only Ctrl-C stops the flight.
    #[arg(long)]
    pub no_key_stop: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Raises `flag` on Ctrl-C (SIGINT) instead of killing the process, so the flight loop
/// can land.
pub fn stop_on_ctrl_c(flag: Arc<AtomicBool>) {
    std::thread::spawn(move || {
        let Ok(rt) = tokio::runtime::Builder::new_current_thread().enable_all().build() else {
            tracing::warn!("cannot install the Ctrl-C handler; Ctrl-C will kill the process");
            return;
        };
        rt.block_on(async {
            loop {
                if tokio::signal::ctrl_c().await.is_err() {
                    return;
                }
                if flag.swap(true, Ordering::Relaxed) {
                    // Second Ctrl-C: the user insists.
                    eprintln!("second Ctrl-C: exiting without landing");
                    std::process::exit(130);
                }
                eprintln!("Ctrl-C: stopping and landing (Ctrl-C again to exit at once)");
            }
        });
    });
}

fn config(args: &Args) -> anyhow::Result<FlightConfig> {
    let mut c: FlightConfig = match &args.config {
        Some(p) => {
            let text = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            toml::from_str(&text).with_context(|| format!("flight config {}", p.display()))?
        }
        None => FlightConfig::default(),
    };
    c.max_time_s = args.max_time.or(c.max_time_s);
    if let Some(v) = args.stale_after {
        c.stale_after_s = v;
    }
    if let Some(v) = args.geofence_margin {
        c.geofence_margin_m = v;
    }
    if let Some(v) = args.min_battery {
        c.min_battery_v = v;
    }
    c.validate().map_err(|e| anyhow::anyhow!("flight setting {e}"))?;
    Ok(c)
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let cfg = config(&args)?;
    let uri: LinkUri = args.uri.parse()?;
    anyhow::ensure!(
        args.connect_timeout > 0.0 && args.connect_timeout <= 60.0,
        "--connect-timeout must be in (0, 60] s, got {}",
        args.connect_timeout
    );
    let sc = Scenario::load(&args.scenario)?;
    anyhow::ensure!(
        args.target < sc.targets.len(),
        "--target {} but {} has {} target(s) (0 to {})",
        args.target,
        args.scenario.display(),
        sc.targets.len(),
        sc.targets.len().saturating_sub(1)
    );
    let base = args.planner.split(['+', ':']).next().unwrap_or("");
    anyhow::ensure!(
        !["oracle", "oracle-seen", "oracle-seen-still"].contains(&base),
        "--planner {base} reads the true world, which a real flight does not have"
    );
    let mut planner = super::simulate::make_planner(&args.planner, &sc, 0)?;
    let trace = args.trace.clone().unwrap_or_else(|| {
        let secs =
            std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
        PathBuf::from("flights").join(format!("{}-t{}-{secs}.jsonl", sc.name, args.target))
    });
    if let Some(dir) = trace.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    // Installed before connecting, so a Ctrl-C at any point is a stop request (fly refuses
    // to take off once it is raised).
    let stop = Arc::new(AtomicBool::new(false));
    stop_on_ctrl_c(stop.clone());
    eprintln!("connecting to {} ...", args.uri);
    let mut link = CrazyflieLink::connect(&uri, &args.uri, Duration::from_secs_f64(args.connect_timeout))
        .map_err(|e| anyhow::anyhow!("not taking off: {e}"))?;
    if !args.no_key_stop && !args.dry_run {
        stop_on_enter(stop.clone());
    }
    let mission = Mission {
        scenario: &sc,
        target_index: args.target,
        dry_run: args.dry_run,
        trace: Some(trace.clone()),
    };
    let s = fly(&mut link, planner.as_mut(), &mission, &cfg, &stop, &mut |l| eprintln!("{l}"))?;
    drop(link);
    print_summary(&args, &sc, &planner.name(), &s, &trace);
    Ok(())
}

/// Raises `flag` when Enter is pressed.
fn stop_on_enter(flag: Arc<AtomicBool>) {
    std::thread::spawn(move || {
        let mut line = String::new();
        // EOF (no terminal, e.g. under CI) is not a keypress.
        if std::io::stdin().read_line(&mut line).is_ok_and(|n| n > 0) {
            eprintln!("key pressed: stopping and landing");
            flag.store(true, Ordering::Relaxed);
        }
    });
    eprintln!("press Enter or Ctrl-C to stop and land");
}

/// The flight's summary line (or JSON with --json).
fn print_summary(args: &Args, sc: &Scenario, planner: &str, s: &FlightSummary, trace: &Path) {
    let clear: Vec<f64> = s.records.iter().filter_map(|r| r.clearance_surface).collect();
    let min_clear = clear.iter().cloned().fold(None, |m: Option<f64>, c| Some(m.map_or(c, |m| m.min(c))));
    if args.json {
        let v = serde_json::json!({
            "scenario": sc.name, "target": args.target, "planner": planner, "uri": args.uri,
            "end_reason": s.end_reason, "detail": s.detail, "landed": s.landed, "steps": s.records.len(),
            "path_length_m": s.path_length(), "min_clearance_surface_m": min_clear, "link": s.stats,
            "trace": trace,
        });
        println!("{v}");
    } else {
        println!(
            "{}: {} ({}), landed {}, {} steps, path {:.2} m, min clearance {}; trace {}",
            sc.name,
            s.end_reason,
            s.detail,
            s.landed.map_or("unknown".into(), |l| l.to_string()),
            s.records.len(),
            s.path_length(),
            min_clear.map_or("n/a".into(), |c| format!("{c:.2} m")),
            trace.display()
        );
    }
    if s.end_reason != EndReason::TargetReached && s.end_reason != EndReason::DryRun {
        tracing::info!("the flight did not reach the target: {}", s.end_reason);
    }
}
