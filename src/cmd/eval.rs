//! `trinav eval`: planners x suite cells x instances, in parallel, resumable.

use super::common::{Noise, RunArgs};
use super::progress::Reporter;
use anyhow::{Context, Result};
use std::path::PathBuf;
use trinav_eval::manifest::{self, Manifest};
use trinav_eval::method::MethodId;
use trinav_eval::registry::Registry;
use trinav_eval::reproduce::Progress;
use trinav_eval::runner::PlannerFactory;
use trinav_eval::runner::{file_instances, instances, run_eval, EvalSpec, Files};
use trinav_eval::summary::{summarise, to_csv, to_markdown};
use trinav_sim::{DynamicsKind, Level, Scenario, Suite, SuiteSize};

/// Arguments of `trinav eval`.
#[derive(clap::Args)]
pub struct Args {
    /// Methods, comma-separated (built-in: the shipped policies ppo-nomap, ppo-nomap-sshape,
    /// ppo-standard, ppo-enhanced, ppo-avoid, ppo-lab, ppo-standard-dagger,
    /// ppo-enhanced-dagger, ppo-nomap-mix, ppo-nomap-sshape-mix, ppo-trinav; the classical
    /// mpc, dwa, apf, track-search, goal; the references oracle, oracle-seen,
    /// oracle-seen-still; or policy:DIR[+sshape]; a classical
    /// planner takes a TOML config as NAME:FILE.toml and S-shape as NAME+sshape; any method
    /// is kept inside the workspace as NAME+fence).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "ppo-nomap,ppo-nomap-sshape,ppo-standard,ppo-enhanced,mpc,dwa,apf,oracle"
    )]
    pub methods: Vec<String>,
    /// Suite: paper (fitted to the paper's path lengths and clearances), paper-v1 (its
    /// first fit, one field for every level), dense (obstacles over the whole ring,
    /// targets all around it), or a world family: forest, walls,
    /// arena, traffic, mixed (docs/families.md).
    #[arg(long, default_value = "paper", conflicts_with = "scenarios")]
    pub suite: Suite,
    /// World sizes (m), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "5,20")]
    pub sizes: Vec<SuiteSize>,
    /// Congestion levels, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "none,low,moderate,high")]
    pub levels: Vec<Level>,
    /// Layout seeds per cell (default 96: with 4 targets, 384 episodes per cell, enough
    /// for a 95 % interval of +-5 points whatever the success rate).
    #[arg(long, default_value_t = 96)]
    pub layouts: u64,
    /// First layout seed.
    #[arg(long, default_value_t = 0)]
    pub first_layout: u64,
    /// Scenario files (TOML, docs/scenario-format.md) or directories of them (every
    /// `*.toml` inside, sorted), comma- or space-separated, instead of the suite: every
    /// method flies every target of every file, `--repeats` times.
    #[arg(
        long,
        value_delimiter = ',',
        num_args = 1..,
        conflicts_with_all = ["sizes", "levels", "layouts", "first_layout"]
    )]
    pub scenarios: Vec<PathBuf>,
    /// With --scenarios: runs of each (file, target), each with its own simulator seed
    /// (sensor noise, dropouts, pose noise); with --noise off repeats are identical.
    #[arg(long, default_value_t = 1, requires = "scenarios")]
    pub repeats: u32,
    /// Targets per world: the first N (suite: default 4 of the 8 it places; scenario
    /// files: default all of the file's).
    #[arg(long)]
    pub targets: Option<usize>,
    /// Vehicle model.
    #[arg(long, default_value = "kinematic")]
    pub dynamics: DynamicsKind,
    /// Sensor noise.
    #[arg(long, default_value = "on")]
    pub noise: Noise,
    /// Command latency (ms, 0 to 1000) for every world: a command takes effect this long
    /// after it is issued (the radio link of a real flight). Default: each scenario's own
    /// `vehicle.command_latency_s` (0 for suite cells).
    #[arg(long)]
    pub latency_ms: Option<f64>,
    /// Output directory (episodes.csv, summary.csv, summary.md). An existing
    /// episodes.csv is resumed: only missing episodes run.
    #[arg(long, default_value = "out/eval")]
    pub out: PathBuf,
    /// Start the output directory over: remove its episodes, summaries and manifest first.
    /// Without it, a directory whose results were flown with other settings is refused.
    #[arg(long)]
    pub restart: bool,
    /// Policies, threads, progress.
    #[command(flatten)]
    pub run: RunArgs,
}

/// Runs the evaluation.
pub fn run(args: Args) -> Result<()> {
    let (instances, files) = if args.scenarios.is_empty() {
        anyhow::ensure!(args.layouts >= 1, "--layouts must be at least 1");
        let targets = args.targets.unwrap_or(4);
        anyhow::ensure!(
            (1..=8).contains(&targets),
            "--targets: {targets} is out of range (allowed: 1..=8; the suite places 8 per world)"
        );
        (
            instances(args.suite, &args.sizes, &args.levels, args.first_layout, args.layouts, targets),
            Files::new(),
        )
    } else {
        anyhow::ensure!(args.repeats >= 1, "--repeats: 0 is out of range (allowed: at least 1)");
        let files = load_scenarios(&args.scenarios)?;
        (file_instances(&files, args.targets, args.repeats)?, files)
    };
    if let Some(ms) = args.latency_ms {
        anyhow::ensure!(
            ms.is_finite() && (0.0..=1000.0).contains(&ms),
            "--latency-ms: {ms} is out of range (allowed: 0 to 1000)"
        );
    }
    let spec = EvalSpec {
        command_latency_s: args.latency_ms.map(|ms| ms / 1000.0),
        methods: args.methods.clone(),
        instances,
        files,
        dynamics: args.dynamics,
        sensor_noise: args.noise.is_on(),
    };
    let registry = Registry::new(args.run.policies_dir());
    // Every method is built once before anything is written, so a bad name or file leaves
    // no half-made output directory behind.
    let manifest = Manifest::of(&spec, &registry)?;
    if let Some(first) = spec.instances.first() {
        let probe = first.scenario(&spec.files)?;
        for m in &spec.methods {
            registry.make(m, &probe).with_context(|| format!("--methods: `{m}`"))?;
        }
    }
    // One writer per output directory (episodes.csv is appended).
    let _lock = trinav_core::io::lock_dir(&args.out)?;
    manifest::claim(&args.out, &manifest, args.restart)?;
    let summary = run_spec(&spec, &registry, &args.out, args.run.threads, args.run.quiet)?;
    println!("{summary}");
    println!("results: {}", args.out.display());
    Ok(())
}

/// Loads and validates scenario files (a directory stands for the `*.toml` files in it),
/// keyed by their path as given. A path that appears
/// twice, or that cannot be written in a CSV field (a comma, quote or line break), is
/// refused, as is any file with an error (which names the field).
fn load_scenarios(paths: &[PathBuf]) -> Result<Files> {
    let mut expanded = Vec::new();
    for p in paths {
        if p.is_dir() {
            let mut inside: Vec<PathBuf> = std::fs::read_dir(p)
                .with_context(|| format!("--scenarios: reading {}", p.display()))?
                .map(|e| e.map(|e| e.path()))
                .collect::<std::io::Result<_>>()
                .with_context(|| format!("--scenarios: reading {}", p.display()))?;
            inside.retain(|f| f.is_file() && f.extension().is_some_and(|x| x == "toml"));
            inside.sort();
            anyhow::ensure!(!inside.is_empty(), "--scenarios: {} holds no .toml file", p.display());
            expanded.extend(inside);
        } else {
            expanded.push(p.clone());
        }
    }
    let mut files = Files::new();
    for p in &expanded {
        let key = p.to_str().with_context(|| format!("--scenarios: {} is not valid UTF-8", p.display()))?;
        anyhow::ensure!(
            !key.contains([',', '"', '\n', '\r']),
            "--scenarios: `{key}` contains a comma, quote or line break, which episodes.csv cannot hold; rename it"
        );
        let sc = Scenario::load(p).with_context(|| format!("--scenarios: {}", p.display()))?;
        anyhow::ensure!(files.insert(key.to_string(), sc).is_none(), "--scenarios: {key} is given twice");
    }
    Ok(files)
}

/// Runs a spec into `out` and writes the summaries; returns the Markdown table. Shared
/// with `trinav reproduce`.
pub fn run_spec(
    spec: &EvalSpec,
    registry: &Registry,
    out: &std::path::Path,
    threads: Option<usize>,
    quiet: bool,
) -> Result<String> {
    let progress = Reporter::new("episodes", quiet);
    progress.stage("eval");
    let episodes = out.join("episodes.csv");
    let pool =
        rayon::ThreadPoolBuilder::new().num_threads(threads.unwrap_or(0)).build().context("thread pool")?;
    let rows = pool.install(|| run_eval(spec, registry, &episodes, &progress))?;
    progress.finish();
    let order: Vec<String> =
        MethodId::ALL.iter().map(|m| m.to_string()).chain(spec.methods.iter().cloned()).collect();
    let cells = summarise(&rows, &order);
    trinav_core::io::write_atomic(&out.join("summary.csv"), to_csv(&cells).as_bytes())?;
    let md = to_markdown(&cells, Some(&trinav_eval::summary::paper_success));
    trinav_core::io::write_atomic(&out.join("summary.md"), md.as_bytes())?;
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn repo(p: &str) -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p)
    }

    #[derive(clap::Parser)]
    struct Cli {
        #[command(flatten)]
        args: Args,
    }

    fn eval(out: &std::path::Path, extra: &[&str]) -> Result<()> {
        use clap::Parser;
        let mut argv =
            vec!["eval", "--sizes", "5", "--levels", "low", "--layouts", "1", "--targets", "1", "--quiet"];
        argv.extend_from_slice(extra);
        let out = out.to_str().unwrap().to_string();
        argv.extend_from_slice(&["--out", &out]);
        run(Cli::try_parse_from(argv).unwrap().args)
    }

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("trinav-cmd-eval-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn latency_is_checked_and_a_changed_latency_refuses_the_old_rows() {
        let out = tmp("latency");
        let e = format!("{:#}", eval(&out, &["--methods", "goal", "--latency-ms", "2000"]).unwrap_err());
        assert!(e.contains("--latency-ms: 2000 is out of range (allowed: 0 to 1000)"), "{e}");
        assert!(!out.exists());
        eval(&out, &["--methods", "goal", "--latency-ms", "50"]).unwrap();
        let e = format!("{:#}", eval(&out, &["--methods", "goal", "--latency-ms", "100"]).unwrap_err());
        assert!(e.contains("command_latency_s: 0.05 -> 0.1"), "{e}");
    }

    #[test]
    fn a_rejected_method_leaves_nothing_on_disk() {
        let out = tmp("bogus");
        let e = format!("{:#}", eval(&out, &["--methods", "goal,bogus"]).unwrap_err());
        assert!(e.contains("unknown method `bogus`"), "{e}");
        assert!(!out.exists(), "{} was created", out.display());
    }

    #[test]
    fn rerunning_with_other_noise_refuses_the_old_rows_until_restart() {
        let out = tmp("noise");
        eval(&out, &["--methods", "goal"]).unwrap();
        let e = format!("{:#}", eval(&out, &["--methods", "goal", "--noise", "off"]).unwrap_err());
        assert!(e.contains("sensor_noise: true -> false") && e.contains("--restart"), "{e}");
        eval(&out, &["--methods", "goal", "--noise", "off", "--restart"]).unwrap();
        let m = manifest::read(&out.join(manifest::MANIFEST_FILE)).unwrap().unwrap();
        assert!(!m.sensor_noise);
        assert_eq!(trinav_eval::runner::read_rows(&out.join("episodes.csv")).unwrap().len(), 1);
    }

    #[test]
    fn a_directory_stands_for_its_toml_files_in_order() {
        let files = load_scenarios(&[repo("scenarios/avoid-gate")]).unwrap();
        let names: Vec<&str> = files.keys().map(|k| k.rsplit('/').next().unwrap()).collect();
        assert_eq!(names, (1..=8).map(|i| format!("gate-{i}.toml")).collect::<Vec<_>>());
    }

    #[test]
    fn bad_scenario_lists_are_refused_by_name() {
        let one = repo("scenarios/single-obstacle.toml");
        let e = load_scenarios(&[one.clone(), one]).unwrap_err().to_string();
        assert!(e.contains("given twice"), "{e}");
        let e = load_scenarios(&[repo("docs")]).unwrap_err().to_string();
        assert!(e.contains("holds no .toml file"), "{e}");
        let e = load_scenarios(&[PathBuf::from("a,b.toml")]).unwrap_err().to_string();
        assert!(e.contains("comma"), "{e}");
        let e = format!("{:#}", load_scenarios(&[repo("no-such.toml")]).unwrap_err());
        assert!(e.contains("--scenarios") && e.contains("no-such.toml"), "{e}");
    }

    #[test]
    fn a_family_is_a_suite_its_manifest_records_its_parameters_and_bad_names_list_the_suites() {
        use clap::Parser;
        let e = Cli::try_parse_from(["eval", "--suite", "forrest"]).err().unwrap().to_string();
        assert!(e.contains("invalid value 'forrest' for '--suite <SUITE>'"), "{e}");
        assert!(
            e.contains("[possible values: paper, paper-v1, dense, forest, walls, arena, traffic, mixed]"),
            "{e}"
        );
        let out = tmp("family");
        eval(&out, &["--methods", "goal", "--suite", "walls"]).unwrap();
        let path = out.join(manifest::MANIFEST_FILE);
        let m = manifest::read(&path).unwrap().unwrap();
        assert_eq!(m.suites["walls"]["5"], Suite::Walls.description(trinav_sim::SuiteSize::S5));
        // Rows flown by a generator with other parameters are not reused.
        let text = std::fs::read_to_string(&path).unwrap();
        let changed = text.replacen("\"spacing_m\": 1.3", "\"spacing_m\": 1.2", 1);
        assert_ne!(text, changed, "{text}");
        std::fs::write(&path, changed).unwrap();
        let e = format!("{:#}", eval(&out, &["--methods", "goal", "--suite", "walls"]).unwrap_err());
        assert!(e.contains("suites.walls.5.rules.spacing_m: 1.2 -> 1.3"), "{e}");
    }
}
