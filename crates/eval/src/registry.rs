//! Method names -> planners. One place that knows every planner trinav can evaluate.
//!
//! | method | planner |
//! |---|---|
//! | `goal` | reference: steer at the target, blind |
//! | `mpc`, `dwa`, `apf` | classical planners on the same sparse inputs |
//! | `oracle` | sees every obstacle (upper bound) |
//! | `ppo-standard`, `ppo-enhanced`, `ppo-nomap`, `ppo-nomap-sshape` | shipped policies under `policies/<preset>/` |
//! | `ppo-avoid` | shipped policy of the `trinav-avoid` preset (beyond the paper) |
//! | `ppo-lab` | shipped policy of the `trinav-lab` preset: the paper's lab room, for real flights (beyond the paper) |
//! | `policy:DIR` | any checkpoint directory; append `+sshape` to wrap it in S-shape sensing (the sweep it was trained with, if any, else the default) |
//! | `mpc:FILE.toml` (likewise `dwa`, `apf`, `oracle`, `goal`) | the planner with its config read from a TOML file (fields of its `*Config`; unknown or out-of-range fields are errors) |
//! | `mpc+sshape`, `dwa:FILE.toml+sshape`, ... | a classical planner wrapped in S-shape sensing |
//! | `NAME+shield`, `NAME+shield:FILE.toml` (any of the above, e.g. `ppo-trinav+shield`) | wrapped in the shield, a minimal-intervention safety filter on the recent range returns (beyond the paper; `ShieldConfig` defaults, or its fields read from the file) |
//! | `NAME+fence` (any of the above, e.g. `ppo-standard+fence`, `policy:DIR+sshape+fence`) | wrapped in the geofence, which keeps it inside the scenario's workspace (beyond the paper; `GeofenceConfig` defaults) |

use crate::method::MethodId;
use crate::runner::{PlannerFactory, Sources};
use anyhow::{bail, Context, Result};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use trinav_core::{GoalPlanner, GoalPlannerConfig, Planner};
use trinav_nav::presets::preset;
use trinav_nav::LearnedPlanner;
use trinav_planners::{
    Apf, ApfConfig, Dwa, DwaConfig, Geofence, GeofenceConfig, Mpc, MpcConfig, Oracle, OracleConfig,
    OracleSeen, Rect, SShape, SShapeConfig, Shield, ShieldConfig, TrackSearch, TrackSearchConfig,
};
use trinav_ppo::Policy;
use trinav_sim::Scenario;

/// The directory holding the shipped policies: `$TRINAV_POLICIES`, else `policies/` in the
/// current directory, else the source tree's `policies/`.
pub fn default_policies_dir() -> PathBuf {
    if let Ok(p) = std::env::var("TRINAV_POLICIES") {
        return PathBuf::from(p);
    }
    let local = PathBuf::from("policies");
    if local.is_dir() {
        return local;
    }
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../policies")
}

/// Builds planners by method name; loaded policies are cached and cloned per episode.
pub struct Registry {
    policies_dir: PathBuf,
    cache: Mutex<HashMap<PathBuf, Arc<Policy>>>,
}

impl Registry {
    /// A registry reading shipped policies from `policies_dir`.
    pub fn new(policies_dir: PathBuf) -> Self {
        Self { policies_dir, cache: Mutex::new(HashMap::new()) }
    }

    /// Checkpoint directory of a shipped preset.
    pub fn preset_checkpoint(&self, preset_name: &str) -> PathBuf {
        self.policies_dir.join(preset_name)
    }

    fn policy(&self, dir: &Path) -> Result<Arc<Policy>> {
        let mut cache = self.cache.lock().map_err(|_| anyhow::anyhow!("policy cache poisoned"))?;
        if let Some(p) = cache.get(dir) {
            return Ok(p.clone());
        }
        if !dir.join("model.json").exists() && dir.join("checkpoints").is_dir() {
            // A training run's output directory, not a checkpoint.
            bail!(
                "{} is a training run, not a checkpoint: use policy:{}/checkpoints/last (or best, step-N)",
                dir.display(),
                dir.display()
            );
        }
        let p = Arc::new(Policy::load(dir).with_context(|| format!("loading policy {}", dir.display()))?);
        cache.insert(dir.to_path_buf(), p.clone());
        Ok(p)
    }

    /// A learned planner for `scenario` from the checkpoint at `dir` (loaded once, cached).
    pub fn learned(&self, dir: &Path, name: &str, scenario: &Scenario) -> Result<LearnedPlanner> {
        learned_planner((*self.policy(dir)?).clone(), name, scenario)
            .with_context(|| format!("policy {}", dir.display()))
    }
}

/// Wraps a loaded policy for a scenario's sensors and workspace.
pub fn learned_planner(policy: Policy, name: &str, scenario: &Scenario) -> Result<LearnedPlanner> {
    let mut lp =
        LearnedPlanner::from_policy(policy, name, &scenario.sensors.beams, scenario.sensors.max_range, None)?;
    lp.set_workspace_diagonal(scenario.workspace.width().hypot(scenario.workspace.height()));
    Ok(lp)
}

fn boxed<P: Planner + 'static>(p: P) -> Box<dyn Planner> {
    Box::new(p)
}

/// A classical planner's config: its defaults, or a TOML file of overrides (unknown fields
/// and out-of-range values are errors that name the field and the file).
fn planner_config<C: serde::de::DeserializeOwned + Default>(file: Option<&str>) -> Result<C> {
    match file {
        None => Ok(C::default()),
        Some(f) => {
            let text = std::fs::read_to_string(f).with_context(|| format!("reading planner config {f}"))?;
            toml::from_str(&text).with_context(|| format!("planner config {f}"))
        }
    }
}

/// Builds a classical planner (a built-in that is not learned), optionally from a TOML config file; `None`
/// for any other name.
fn classical(name: &str, file: Option<&str>) -> Result<Option<Box<dyn Planner>>> {
    let ctx = |e: trinav_core::ConfigError| {
        anyhow::anyhow!("{e}{}", file.map_or(String::new(), |f| format!(" (in {f})")))
    };
    Ok(Some(match MethodId::of(name) {
        Some(MethodId::Goal) => {
            boxed(GoalPlanner::new(planner_config::<GoalPlannerConfig>(file)?).map_err(ctx)?)
        }
        Some(MethodId::Mpc) => boxed(Mpc::new(planner_config::<MpcConfig>(file)?).map_err(ctx)?),
        Some(MethodId::Dwa) => boxed(Dwa::new(planner_config::<DwaConfig>(file)?).map_err(ctx)?),
        Some(MethodId::Apf) => boxed(Apf::new(planner_config::<ApfConfig>(file)?).map_err(ctx)?),
        Some(MethodId::Oracle) => boxed(Oracle::new(planner_config::<OracleConfig>(file)?).map_err(ctx)?),
        Some(MethodId::OracleSeen) => {
            boxed(OracleSeen::new(planner_config::<OracleConfig>(file)?).map_err(ctx)?)
        }
        Some(MethodId::OracleSeenStill) => {
            boxed(OracleSeen::still(planner_config::<OracleConfig>(file)?).map_err(ctx)?)
        }
        Some(MethodId::TrackSearch) => {
            boxed(TrackSearch::new(planner_config::<TrackSearchConfig>(file)?).map_err(ctx)?)
        }
        _ => return Ok(None),
    }))
}

/// A method name, parsed: what builds the planner and which files decide its behaviour.
#[derive(Debug, Clone, PartialEq)]
enum MethodSpec<'a> {
    /// `NAME+fence`: the inner method kept inside the workspace (outermost wrapper).
    Fence(Box<MethodSpec<'a>>),
    /// `NAME+shield[:FILE.toml]`: the inner method behind the safety filter.
    Shield { inner: Box<MethodSpec<'a>>, base: &'a str, file: Option<&'a str> },
    /// `goal`, `mpc`, `dwa`, `apf`, `oracle`, with an optional `:FILE.toml` and `+sshape`.
    Classical { name: &'a str, file: Option<&'a str>, sshape: bool },
    /// A checkpoint: `policy:DIR[+sshape]`, or a shipped preset's (`ppo-standard`, ...).
    Learned { dir: PathBuf, preset: Option<&'static str>, sshape: bool },
}

impl Registry {
    fn parse<'a>(&self, method: &'a str) -> Result<MethodSpec<'a>> {
        if let Some(base) = method.strip_suffix("+fence") {
            return Ok(MethodSpec::Fence(Box::new(self.parse(base)?)));
        }
        if let Some((base, rest)) = method.rsplit_once("+shield") {
            let file = match rest {
                "" => None,
                f if f.starts_with(':') && f.len() > 1 => Some(&f[1..]),
                _ => bail!("`{method}`: the shield is written `NAME+shield` or `NAME+shield:FILE.toml`"),
            };
            return Ok(MethodSpec::Shield { inner: Box::new(self.parse(base)?), base, file });
        }
        if let Some(spec) = method.strip_prefix("policy:") {
            let (dir, sshape) = match spec.strip_suffix("+sshape") {
                Some(d) => (d, true),
                None => (spec, false),
            };
            return Ok(MethodSpec::Learned { dir: PathBuf::from(dir), preset: None, sshape });
        }
        let (base, sshape) = match method.strip_suffix("+sshape") {
            Some(b) => (b, true),
            None => (method, false),
        };
        let (name, file) = match base.split_once(':') {
            Some((n, f)) => (n, Some(f)),
            None => (base, None),
        };
        if MethodId::of(name).is_some_and(|m| !m.is_learned()) {
            return Ok(MethodSpec::Classical { name, file, sshape });
        }
        if file.is_some() {
            bail!(
                "`{name}:FILE` takes a config file only for goal, mpc, dwa, apf and oracle (got `{method}`)"
            );
        }
        let Some(preset_name) = MethodId::of(method).and_then(MethodId::preset_name) else {
            bail!(
                "unknown method `{method}`; expected one of {}, policy:DIR[+sshape], or a classical planner \
                 with a config file and / or S-shape: mpc:FILE.toml, dwa+sshape, ...",
                MethodId::ALL.map(MethodId::name).join(", ")
            );
        };
        Ok(MethodSpec::Learned {
            dir: self.preset_checkpoint(preset_name),
            preset: Some(preset_name),
            sshape: false,
        })
    }

    fn method_sources(&self, method: &str) -> Result<Sources> {
        let mut out = Sources::new();
        let mut spec = self.parse(method)?;
        let spec = loop {
            match spec {
                MethodSpec::Fence(inner) => spec = *inner,
                MethodSpec::Shield { inner, file, .. } => {
                    if let Some(f) = file {
                        out.insert(format!("shield config {f}"), crate::manifest::sha256_file(Path::new(f))?);
                    }
                    spec = *inner;
                }
                other => break other,
            }
        };
        match spec {
            MethodSpec::Fence(_) | MethodSpec::Shield { .. } => unreachable!("unwrapped above"),
            MethodSpec::Classical { file: None, .. } => {}
            MethodSpec::Classical { file: Some(f), .. } => {
                out.insert(format!("config {f}"), crate::manifest::sha256_file(Path::new(f))?);
            }
            MethodSpec::Learned { dir, .. } => checkpoint_sources(&dir, &mut out)?,
        }
        Ok(out)
    }

    fn build(&self, method: &str, spec: &MethodSpec<'_>, scenario: &Scenario) -> Result<Box<dyn Planner>> {
        Ok(match spec {
            MethodSpec::Fence(inner) => {
                let base = method.strip_suffix("+fence").unwrap_or(method);
                let inner = self.build(base, inner, scenario)?;
                let w = &scenario.workspace;
                let ws = Rect { x_min: w.x_min, x_max: w.x_max, y_min: w.y_min, y_max: w.y_max };
                Box::new(
                    Geofence::new(GeofenceConfig::default(), ws, inner)
                        .with_context(|| format!("method `{method}`"))?,
                )
            }
            MethodSpec::Shield { inner, base, file } => {
                let inner = self.build(base, inner, scenario)?;
                let cfg =
                    planner_config::<ShieldConfig>(*file).with_context(|| format!("method `{method}`"))?;
                Box::new(Shield::new(cfg, inner).with_context(|| format!("method `{method}`"))?)
            }
            MethodSpec::Classical { name, file, sshape } => {
                let p = classical(name, *file)?.expect("parse admits only classical names here");
                if *sshape {
                    Box::new(SShape::new(SShapeConfig::default(), p)?)
                } else {
                    p
                }
            }
            MethodSpec::Learned { dir, preset: preset_name, sshape } => {
                let lp = self.learned(dir, method, scenario)?;
                // A checkpoint trained with S-shape flies with the sweep it was trained with.
                let trained = lp.meta().sshape_in_training;
                let exec = match preset_name {
                    Some(p) => preset(p).expect("built-in preset").execution_sshape,
                    None => sshape.then(|| trained.unwrap_or_default()),
                };
                match exec {
                    Some(s) => boxed(SShape::new(s, lp)?),
                    None => boxed(lp),
                }
            }
        })
    }
}

/// Adds the digests of a checkpoint's sidecar and weights to `out`.
pub fn checkpoint_sources(dir: &Path, out: &mut Sources) -> Result<()> {
    for name in [trinav_ppo::checkpoint::SIDECAR_FILE, "model.safetensors"] {
        let f = dir.join(name);
        let digest = crate::manifest::sha256_file(&f).with_context(|| {
            format!("policy {}: not a checkpoint directory (it needs {name})", dir.display())
        })?;
        out.insert(name.to_string(), digest);
    }
    Ok(())
}

impl PlannerFactory for Registry {
    fn make(&self, method: &str, scenario: &Scenario) -> Result<Box<dyn Planner>> {
        let spec = self.parse(method)?;
        self.build(method, &spec, scenario)
    }

    /// The SHA-256 of each file the method reads (a classical planner's config, a
    /// checkpoint's weights and sidecar); empty for a built-in planner with its defaults.
    fn sources(&self, method: &str) -> Result<Sources> {
        self.method_sources(method)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use trinav_sim::{run_episode, Sim, SimOptions};

    fn world() -> Scenario {
        trinav_sim::Suite::Dense.cell(trinav_sim::SuiteSize::S5, trinav_sim::Level::Low, 1)
    }

    fn file(name: &str, text: &str) -> String {
        let p = std::env::temp_dir().join(format!("trinav-registry-{}-{name}", std::process::id()));
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    }

    fn commands(method: &str) -> Vec<f64> {
        let sc = world();
        let mut p = Registry::new(default_policies_dir()).make(method, &sc).unwrap();
        let mut sim = Sim::new(&sc, 0, &SimOptions::default()).unwrap();
        run_episode(&mut sim, p.as_mut()).unwrap().records.iter().map(|r| r.r_cmd).collect()
    }

    #[test]
    fn a_checkpoint_trained_with_s_shape_flies_with_its_own_sweep() {
        // A copy of the shipped no-map S-shape policy whose checkpoint says it was trained
        // with half the default amplitude: `+sshape` flies that sweep, not the default.
        let src = default_policies_dir().join("paper-nomap-sshape");
        let dir = std::env::temp_dir().join(format!("trinav-registry-{}-half-sweep", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let json = std::fs::read_to_string(src.join("model.json")).unwrap();
        let half = json.replacen("\"amplitude\": 0.5", "\"amplitude\": 0.25", 1);
        assert_ne!(half, json, "the shipped checkpoint records its training sweep");
        std::fs::write(dir.join("model.json"), half).unwrap();
        std::fs::copy(src.join("model.safetensors"), dir.join("model.safetensors")).unwrap();
        let own = commands(&format!("policy:{}+sshape", dir.display()));
        let sc = world();
        let lp = Registry::new(default_policies_dir()).learned(&dir, "half", &sc).unwrap();
        let cfg = SShapeConfig { amplitude: 0.25, ..SShapeConfig::default() };
        let mut by_hand = SShape::new(cfg, lp).unwrap();
        let mut sim = Sim::new(&sc, 0, &SimOptions::default()).unwrap();
        let want: Vec<f64> =
            run_episode(&mut sim, &mut by_hand).unwrap().records.iter().map(|r| r.r_cmd).collect();
        assert_eq!(own, want);
        // The shipped one, trained with the default sweep, flies the default.
        let shipped = commands(&format!("policy:{}+sshape", src.display()));
        assert_ne!(own, shipped);
        assert_eq!(shipped, commands("ppo-nomap-sshape"));
    }

    #[test]
    fn ppo_trinav_flies_the_half_sweep_it_was_trained_with() {
        // The trinav preset trains and flies with S-shape at half the paper's amplitude:
        // `ppo-trinav` is its checkpoint with that sweep, which `+sshape` reads from the
        // checkpoint, and not the actor alone.
        let dir = default_policies_dir().join("trinav");
        let swept = commands("ppo-trinav");
        assert_eq!(swept, commands(&format!("policy:{}+sshape", dir.display())));
        assert_ne!(swept, commands(&format!("policy:{}", dir.display())));
        let exec = preset("trinav").unwrap().execution_sshape.expect("trinav flies with S-shape");
        assert_eq!(exec.amplitude, 0.25);
    }

    #[test]
    fn a_config_file_changes_the_planner_and_defaults_fill_the_rest() {
        let same = file("dwa-same.toml", "samples = 21\n");
        let wide = file("dwa-wide.toml", "obstacle_radius_m = 0.6\nw_clearance = 4.0\n");
        assert_eq!(commands(&format!("dwa:{same}")), commands("dwa"));
        assert_ne!(commands(&format!("dwa:{wide}")), commands("dwa"));
    }

    #[test]
    fn the_seen_oracle_flies_the_oracles_search_on_what_its_beams_returned() {
        // It takes the oracle's settings file, and refuses a bad one by the field's name.
        let cfg = file("oracle-margin.toml", "safety_margin_m = 0.1\n");
        let seen = commands("oracle-seen");
        assert!(!seen.is_empty());
        assert_ne!(commands(&format!("oracle-seen:{cfg}")), seen, "the settings file is read");
        let sc = world();
        let r = Registry::new(default_policies_dir());
        assert_eq!(r.make("oracle-seen", &sc).unwrap().name(), "oracle-seen");
        assert_eq!(r.make("oracle-seen-still", &sc).unwrap().name(), "oracle-seen-still");
        assert_eq!(r.make("oracle-seen+fence", &sc).unwrap().name(), "oracle-seen+fence");
        let bad = file("oracle-bad.toml", "samples = 1\n");
        let e = r.make(&format!("oracle-seen:{bad}"), &sc).err().unwrap().to_string();
        assert!(e.contains("samples"), "{e}");
    }

    #[test]
    fn fence_wraps_any_method_outermost() {
        let r = Registry::new(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../policies"));
        let sc = world();
        assert_eq!(r.make("mpc+fence", &sc).unwrap().name(), "mpc+fence");
        assert_eq!(r.make("dwa+sshape+fence", &sc).unwrap().name(), "dwa+sshape+fence");
        let learned = r.make("ppo-standard", &sc).unwrap().name();
        assert_eq!(r.make("ppo-standard+fence", &sc).unwrap().name(), format!("{learned}+fence"));
        assert!(r.make("bogus+fence", &sc).is_err());
    }

    #[test]
    fn shield_wraps_any_method_and_reads_its_config() {
        let r = Registry::new(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../policies"));
        let sc = world();
        assert_eq!(r.make("mpc+shield", &sc).unwrap().name(), "mpc+shield");
        assert_eq!(r.make("goal+shield+fence", &sc).unwrap().name(), "goal+shield+fence");
        let learned = r.make("ppo-trinav", &sc).unwrap().name();
        assert_eq!(r.make("ppo-trinav+shield", &sc).unwrap().name(), format!("{learned}+shield"));
        // The blind goal planner flies into the dense 5 x 5 world's obstacles; the shield
        // changes its commands, and a config file changes them again.
        let wide = file("shield-wide.toml", "clearance_m = 0.4\n");
        assert_ne!(commands("goal+shield"), commands("goal"));
        assert_ne!(commands(&format!("goal+shield:{wide}")), commands("goal+shield"));
        // The shipped setting with possibly moving returns reads, and it changes commands.
        let movers = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/shield/movers.toml");
        let movers = format!("goal+shield:{}", movers.display());
        assert_eq!(r.make(&movers, &sc).unwrap().name(), "goal+shield");
        assert_ne!(commands(&movers), commands("goal+shield"));
        let bad = file("shield-bad.toml", "clearance_m = 9.0\n");
        let e = format!("{:#}", r.make(&format!("goal+shield:{bad}"), &sc).err().unwrap());
        assert!(e.contains("shield.clearance_m"), "{e}");
        let e = format!("{:#}", r.make("goal+shieldx", &sc).err().unwrap());
        assert!(e.contains("NAME+shield:FILE.toml"), "{e}");
        assert!(r.make("bogus+shield", &sc).is_err());
        // The manifest records the shield's config file.
        let sources = r.method_sources(&format!("goal+shield:{wide}")).unwrap();
        assert!(sources.keys().any(|k| k.contains("shield config")), "{sources:?}");
    }

    #[test]
    fn a_training_run_directory_gets_a_hint_to_its_checkpoints() {
        let run = std::env::temp_dir().join(format!("trinav-run-dir-{}", std::process::id()));
        std::fs::create_dir_all(run.join("checkpoints/last")).unwrap();
        let r = Registry::new(default_policies_dir());
        let e = r.make(&format!("policy:{}", run.display()), &world()).err().unwrap();
        let msg = format!("{e:#}");
        assert!(msg.contains("is a training run") && msg.contains("/checkpoints/last"), "{msg}");
        let _ = std::fs::remove_dir_all(&run);
    }

    #[test]
    fn sshape_wraps_any_classical_planner() {
        let sc = world();
        let r = Registry::new(default_policies_dir());
        for m in ["mpc+sshape", "dwa+sshape", "apf+sshape", "goal+sshape"] {
            let p = r.make(m, &sc).unwrap();
            assert!(p.name().ends_with("+sshape"), "{m}: {}", p.name());
        }
        // The blind goal planner commands 0 on a straight line: S-shape replaces it by a sweep.
        assert_ne!(commands("goal+sshape"), commands("goal"));
    }

    #[test]
    fn bad_method_specs_are_refused_with_the_reason() {
        let sc = world();
        let r = Registry::new(default_policies_dir());
        let err = |m: &str| r.make(m, &sc).err().map(|e| format!("{e:#}")).unwrap_or_default();
        let unknown = file("dwa-unknown.toml", "obstacle_radius = 0.3\n");
        assert!(
            err(&format!("dwa:{unknown}")).contains("obstacle_radius"),
            "{}",
            err(&format!("dwa:{unknown}"))
        );
        let range = file("dwa-range.toml", "samples = 1\n");
        let e = err(&format!("dwa:{range}"));
        assert!(e.contains("samples") && e.contains("[2, 1001]") && e.contains(&range), "{e}");
        assert!(err("mpc:/no/such/file.toml").contains("/no/such/file.toml"));
        assert!(err("ppo-standard:x.toml").contains("only for goal, mpc, dwa, apf and oracle"));
        assert!(err("rrt").contains("unknown method `rrt`"));
    }
}
