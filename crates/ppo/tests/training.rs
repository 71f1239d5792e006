//! End-to-end behaviour: learning, determinism across thread counts, exact resume,
//! checkpoint validation.

use std::path::PathBuf;

use trinav_ppo::envs::{Pendulum, Trivial};
use trinav_ppo::{CheckpointError, Env, Policy, PpoConfig, PpoError, TrainOptions, Trainer};

fn pendulum_factory() -> Box<trinav_ppo::EnvFactory> {
    Box::new(|_i: usize| Box::new(Pendulum::new()) as Box<dyn Env>)
}

fn trivial_factory(obs: usize) -> Box<trinav_ppo::EnvFactory> {
    Box::new(move |_i: usize| Box::new(Trivial::new(obs, 1, 37)) as Box<dyn Env>)
}

fn small_cfg() -> PpoConfig {
    PpoConfig { n_envs: 3, n_steps: 64, batch_size: 32, n_epochs: 3, ..PpoConfig::paper() }
}

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("trinav-ppo-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn pendulum_improves_within_small_budget() {
    // Short version of the learning check (the full one: docs/ppo.md). Random policy
    // scores about -1,200; after 40k steps the deterministic policy is far better.
    let mut t = Trainer::new(PpoConfig::pendulum(), pendulum_factory(), Some(pendulum_factory()), 0).unwrap();
    let (before, _) = t.evaluate(5).unwrap();
    let opts = TrainOptions { total_timesteps: 40_960, eval_freq: 0, progress: false, ..Default::default() };
    t.learn(&opts).unwrap();
    let (after, _) = t.evaluate(10).unwrap();
    assert!(before < -900.0, "untrained {before}");
    assert!(after > -700.0 && after > before + 400.0, "before {before} after {after}");
}

#[test]
fn results_do_not_depend_on_thread_count_or_parallelism() {
    let run = |threads: usize, parallel: bool| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut t = Trainer::new(small_cfg(), trivial_factory(5), None, 7).unwrap();
            t.set_parallel_envs(parallel);
            for _ in 0..3 {
                t.update(10_000).unwrap();
            }
            t.params().to_vec()
        })
    };
    let a = run(1, true);
    assert!(a == run(2, true), "1 vs 2 threads");
    assert!(a == run(4, false), "parallel vs serial envs");
}

#[test]
fn resume_continues_bit_identically() {
    let total = 6 * 3 * 64;
    let mut straight = Trainer::new(small_cfg(), pendulum_factory(), None, 3).unwrap();
    for _ in 0..6 {
        straight.update(total).unwrap();
    }
    let dir = tmp_dir("resume");
    let mut first = Trainer::new(small_cfg(), pendulum_factory(), None, 3).unwrap();
    for _ in 0..2 {
        first.update(total).unwrap();
    }
    let meta = serde_json::json!({"env": "pendulum"});
    first.save_checkpoint(&dir.join("ck"), &meta).unwrap();
    drop(first);
    let (mut resumed, env_meta) = Trainer::resume(&dir.join("ck"), pendulum_factory(), None).unwrap();
    assert_eq!(env_meta, meta);
    assert_eq!(resumed.total_timesteps(), total);
    for _ in 2..6 {
        resumed.update(total).unwrap();
    }
    assert!(straight.params() == resumed.params(), "weights differ after resume");
    assert!(straight.obs_rms() == resumed.obs_rms(), "obs statistics differ after resume");
}

#[test]
fn learn_writes_log_and_checkpoints_and_policy_matches() {
    let dir = tmp_dir("learn");
    let mut t = Trainer::new(small_cfg(), trivial_factory(4), Some(trivial_factory(4)), 1).unwrap();
    let opts = TrainOptions {
        total_timesteps: 4 * 192,
        out_dir: Some(dir.clone()),
        eval_freq: 384,
        n_eval_episodes: 2,
        checkpoint_freq: 384,
        progress: false,
        env_meta: serde_json::json!({"name": "trivial"}),
    };
    let s = t.learn(&opts).unwrap();
    assert_eq!(s.updates.len(), 4);
    assert!(s.updates.iter().any(|u| u.eval_success_rate.is_some()));
    let csv = std::fs::read_to_string(dir.join("progress.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for col in ["train/value_loss", "train/policy_gradient_loss", "rollout/ep_rew_mean", "eval/success_rate"]
    {
        assert!(header.contains(col), "{col}");
    }
    assert_eq!(csv.lines().count(), 5);
    for ck in ["last", "best", "step-384", "step-768"] {
        assert!(dir.join("checkpoints").join(ck).join("model.json").exists(), "{ck}");
    }
    let mut p = Policy::load(&dir.join("checkpoints/last")).unwrap();
    assert_eq!(p.env_meta()["name"], "trivial");
    assert!(p.check_dims(4, 1).is_ok());
    assert!(p.check_dims(5, 1).is_err());
    let mut a = [0.0f32];
    p.act(&[0.1, 0.2, 0.3, 0.4], &mut a);
    assert!(a[0].is_finite() && a[0].abs() <= 1.0);
}

#[test]
fn corrupted_or_mismatched_checkpoints_are_refused() {
    let dir = tmp_dir("corrupt");
    let mut t = Trainer::new(small_cfg(), trivial_factory(4), None, 1).unwrap();
    t.update(1000).unwrap();
    let ck = dir.join("ck");
    t.save_checkpoint(&ck, &serde_json::Value::Null).unwrap();
    assert!(Policy::load(&ck).is_ok());
    let w = ck.join("model.safetensors");
    let good = std::fs::read(&w).unwrap();

    // Truncated weights.
    std::fs::write(&w, &good[..good.len() / 2]).unwrap();
    assert!(matches!(Policy::load(&ck), Err(CheckpointError::Corrupted { .. })));
    // One flipped byte.
    let mut bad = good.clone();
    let k = bad.len() - 10;
    bad[k] ^= 0x40;
    std::fs::write(&w, &bad).unwrap();
    let e = Policy::load(&ck).unwrap_err();
    assert!(matches!(e, CheckpointError::Corrupted { .. }), "{e}");
    std::fs::write(&w, &good).unwrap();

    // Wrong observation size in the sidecar (tensor shapes no longer fit).
    let side = ck.join("model.json");
    let json = std::fs::read_to_string(&side).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&json).unwrap();
    v["obs_dim"] = serde_json::json!(5);
    std::fs::write(&side, serde_json::to_string(&v).unwrap()).unwrap();
    let e = Policy::load(&ck).unwrap_err();
    assert!(matches!(e, CheckpointError::Mismatch { .. }), "{e}");
    std::fs::write(&side, &json).unwrap();

    // Resuming with an env of another observation size.
    let e = Trainer::resume(&ck, trivial_factory(6), None).err().unwrap();
    assert!(matches!(e, PpoError::Checkpoint(CheckpointError::Mismatch { .. })), "{e}");
    // Garbage sidecar.
    std::fs::write(&side, "{not json").unwrap();
    assert!(matches!(Policy::load(&ck), Err(CheckpointError::Sidecar { .. })));
}

#[test]
fn config_toml_roundtrip_and_errors_name_the_field() {
    let c =
        PpoConfig::from_toml_str("learning_rate = 1e-3\nnet_arch = { pi = [32], vf = [32, 32] }").unwrap();
    assert_eq!(c.learning_rate, 1e-3);
    assert_eq!(c.n_epochs, 10);
    assert_eq!(PpoConfig::from_toml_str(&PpoConfig::paper().to_toml_string()).unwrap(), PpoConfig::paper());
    let e = PpoConfig::from_toml_str("gamma = 1.5").unwrap_err();
    assert_eq!(e.field, "gamma");
    let e = PpoConfig::from_toml_str("batch_size = 100000").unwrap_err();
    assert_eq!(e.field, "batch_size");
    assert!(PpoConfig::from_toml_str("no_such_field = 1").is_err());
    assert_eq!(PpoConfig::paper().rollout_size(), 2048);
    let m = PpoConfig::pendulum().merge_toml_str("n_epochs = 5").unwrap();
    assert_eq!((m.n_epochs, m.gamma), (5, 0.9));
    assert_eq!(PpoConfig::pendulum().merge_toml_str("clip_range = -1").unwrap_err().field, "clip_range");
}

#[test]
fn target_kl_stops_the_update_early() {
    let cfg = PpoConfig { target_kl: Some(1e-6), learning_rate: 1e-2, ..small_cfg() };
    let mut t = Trainer::new(cfg, trivial_factory(4), None, 2).unwrap();
    t.update(10_000).unwrap();
    let log = t.update(10_000).unwrap();
    // Without early stop every update runs n_epochs = 3 epochs (n_updates would be 6).
    assert!(log.n_updates < 6, "n_updates {}", log.n_updates);
    let mut full = Trainer::new(small_cfg(), trivial_factory(4), None, 2).unwrap();
    full.update(10_000).unwrap();
    assert_eq!(full.update(10_000).unwrap().n_updates, 6);
}

#[test]
fn paper_preset_shapes() {
    let t = Trainer::new(PpoConfig::paper(), trivial_factory(68), None, 0).unwrap();
    assert_eq!(t.model().param_count(), 17_283);
    assert_eq!(t.config().rollout_size(), 2048);
}

/// A one-input environment whose teacher answers `0.6 x + bias` (x drawn uniformly in
/// [-1, 1] every step) and whose reward is always 0: only the imitation term can teach it.
/// `mirrored` gives it the reflection x -> -x, a -> -a.
struct Imitate {
    rng: rand_chacha::ChaCha8Rng,
    x: f32,
    t: u32,
    bias: f32,
    mirrored: bool,
    /// One anchor (observation, action), if any.
    anchor: Option<(f32, f32)>,
}

impl Imitate {
    fn new() -> Self {
        Imitate {
            rng: rand::SeedableRng::seed_from_u64(0),
            x: 0.0,
            t: 0,
            bias: 0.0,
            mirrored: false,
            anchor: None,
        }
    }
    fn draw(&mut self, obs: &mut [f32]) {
        self.x = rand::Rng::random_range(&mut self.rng, -1.0..1.0);
        obs[0] = self.x;
    }
}

impl Env for Imitate {
    fn obs_dim(&self) -> usize {
        1
    }
    fn act_dim(&self) -> usize {
        1
    }
    fn action_low(&self) -> Vec<f32> {
        vec![-1.0]
    }
    fn action_high(&self) -> Vec<f32> {
        vec![1.0]
    }
    fn reset(&mut self, seed: u64, obs: &mut [f32]) {
        self.rng = rand::SeedableRng::seed_from_u64(seed);
        self.t = 0;
        self.draw(obs);
    }
    fn step(&mut self, _action: &[f32], obs: &mut [f32]) -> trinav_ppo::Step {
        self.t += 1;
        self.draw(obs);
        trinav_ppo::Step { reward: 0.0, terminated: false, truncated: self.t >= 20, success: None }
    }
    fn teacher_action(&mut self, out: &mut [f32]) -> bool {
        out[0] = 0.6 * self.x + self.bias;
        true
    }
    fn mirror(&self) -> Option<trinav_ppo::Mirror> {
        self.mirrored.then(|| trinav_ppo::Mirror {
            obs_source: vec![0],
            obs_sign: vec![-1.0],
            act_sign: vec![-1.0],
        })
    }
    fn anchors(&self) -> Vec<trinav_ppo::Anchor> {
        self.anchor.iter().map(|&(x, a)| trinav_ppo::Anchor { obs: vec![x], action: vec![a] }).collect()
    }
}

fn imitate_factory() -> Box<trinav_ppo::EnvFactory> {
    Box::new(|_i: usize| Box::new(Imitate::new()) as Box<dyn Env>)
}

fn mean_action(t: &Trainer, x: f32) -> f32 {
    let model = t.model();
    let mut ws = model.actor.workspace(1);
    let mut norm = [0.0f32];
    trinav_ppo::normalize::normalize_obs(t.obs_rms(), &[x], 10.0, 1e-8, &mut norm);
    model.actor.forward(model.split(t.params()).0, &norm, 1, &mut ws);
    ws.output()[0]
}

#[test]
fn imitation_term_pulls_the_mean_to_the_teacher_and_only_while_on() {
    let cfg = |bc_coef: f64| PpoConfig { bc_coef, ent_coef: 0.0, ..small_cfg() };
    let total = 40 * 3 * 64;
    let mut with = Trainer::new(cfg(2.0), imitate_factory(), None, 5).unwrap();
    let mut without = Trainer::new(cfg(0.0), imitate_factory(), None, 5).unwrap();
    let mut logs = Vec::new();
    for _ in 0..40 {
        logs.push(with.update(total).unwrap());
        without.update(total).unwrap();
    }
    for x in [-0.8f32, -0.3, 0.0, 0.4, 0.9] {
        let a = mean_action(&with, x);
        assert!((a - 0.6 * x).abs() < 0.1, "imitating: mean {a} at x = {x}, teacher {}", 0.6 * x);
    }
    // Reward 0 gives plain PPO nothing to learn from: its mean stays near the
    // initialisation's (the 0.01-gain head) instead of following the teacher.
    let slope = mean_action(&without, 0.9) - mean_action(&without, -0.9);
    assert!(slope.abs() < 0.3, "without the term the mean moved by {slope}");
    assert!(logs[0].bc_loss.unwrap() > 4.0 * logs[38].bc_loss.unwrap(), "bc loss did not fall");
    // The weight falls linearly to 0 at the end of the run, like the learning rate: the
    // last update (after the final rollout) runs without it.
    assert!(logs[..39].iter().all(|l| l.bc_loss.is_some()) && logs[39].bc_loss.is_none());
}

#[test]
fn imitation_anneals_to_plain_ppo_and_resumes_bit_identically() {
    let cfg = PpoConfig { bc_coef: 1.0, bc_anneal_frac: 0.5, ..small_cfg() };
    let total = 6 * 3 * 64;
    let mut straight = Trainer::new(cfg.clone(), imitate_factory(), None, 3).unwrap();
    let logs: Vec<_> = (0..6).map(|_| straight.update(total).unwrap()).collect();
    // Imitation runs for the first half of the steps, then stops.
    assert!(logs[..2].iter().all(|l| l.bc_loss.is_some()), "{logs:?}");
    assert!(logs[3..].iter().all(|l| l.bc_loss.is_none()), "{logs:?}");
    let resumed = trained_across_a_resume(cfg, imitate_factory, 3, "resume-bc", 2, 6, total);
    assert!(straight.params() == resumed.params(), "weights differ after resume");
}

/// A trainer of `cfg` (seed `seed`) run for `before` updates, saved to a checkpoint,
/// dropped, resumed from it and run on to `after` updates (each of a `total`-step run).
fn trained_across_a_resume(
    cfg: PpoConfig,
    factory: fn() -> Box<trinav_ppo::EnvFactory>,
    seed: u64,
    name: &str,
    before: usize,
    after: usize,
    total: u64,
) -> Trainer {
    let dir = tmp_dir(name);
    let mut first = Trainer::new(cfg, factory(), None, seed).unwrap();
    for _ in 0..before {
        first.update(total).unwrap();
    }
    first.save_checkpoint(&dir.join("ck"), &serde_json::Value::Null).unwrap();
    drop(first);
    let (mut resumed, _) = Trainer::resume(&dir.join("ck"), factory(), None).unwrap();
    for _ in before..after {
        resumed.update(total).unwrap();
    }
    resumed
}

#[test]
fn imitation_config_is_validated_by_name() {
    let e = PpoConfig { bc_coef: -1.0, ..PpoConfig::paper() }.validate().unwrap_err();
    assert_eq!(e.field, "bc_coef");
    let e = PpoConfig { bc_anneal_frac: 0.0, ..PpoConfig::paper() }.validate().unwrap_err();
    assert_eq!(e.field, "bc_anneal_frac");
    // Off by default, and absent from a plain config's TOML (old checkpoints stay the same).
    assert!(!PpoConfig::paper().to_toml_string().contains("bc_"));
    let on = PpoConfig::from_toml_str("bc_coef = 0.5\nbc_anneal_frac = 0.25").unwrap();
    assert_eq!((on.bc_coef, on.bc_anneal_frac), (0.5, 0.25));
}

#[test]
fn an_io_error_names_the_file_once_and_keeps_the_os_error_as_its_source() {
    let missing = std::env::temp_dir().join(format!("trinav-missing-{}", std::process::id()));
    let e = match trinav_ppo::checkpoint::load(&missing) {
        Err(e) => e,
        Ok(_) => panic!("loaded a missing checkpoint"),
    };
    let top = e.to_string();
    let source = std::error::Error::source(&e).map(|s| s.to_string()).unwrap_or_default();
    assert!(top.contains(&missing.display().to_string()), "{top}");
    assert!(!source.is_empty() && !top.contains(&source), "top `{top}`, source `{source}`");
}

/// Reward `h` every step for 10 steps, where the bit `h` is drawn at reset and shown only
/// to the critic (the observation is the time): only an asymmetric critic can predict
/// the return.
struct Hidden {
    h: f32,
    t: u32,
    show: bool,
}

impl Env for Hidden {
    fn obs_dim(&self) -> usize {
        1
    }
    fn act_dim(&self) -> usize {
        1
    }
    fn action_low(&self) -> Vec<f32> {
        vec![-1.0]
    }
    fn action_high(&self) -> Vec<f32> {
        vec![1.0]
    }
    fn reset(&mut self, seed: u64, obs: &mut [f32]) {
        self.h = (seed % 2) as f32;
        self.t = 0;
        obs[0] = 0.0;
    }
    fn step(&mut self, _action: &[f32], obs: &mut [f32]) -> trinav_ppo::Step {
        self.t += 1;
        obs[0] = self.t as f32 / 10.0;
        // Every fourth episode is cut short, so the bootstrap reads terminal features.
        let truncated = self.h == 0.0 && self.t >= 7;
        trinav_ppo::Step { reward: self.h, terminated: self.t >= 10, truncated, success: None }
    }
    fn critic_extra_dim(&self) -> usize {
        if self.show {
            2
        } else {
            0
        }
    }
    fn critic_extra(&self, out: &mut [f32]) {
        out[0] = self.h;
        out[1] = self.t as f32 / 10.0;
    }
}

fn hidden_factory(show: bool) -> Box<trinav_ppo::EnvFactory> {
    Box::new(move |_i: usize| Box::new(Hidden { h: 0.0, t: 0, show }) as Box<dyn Env>)
}

#[test]
fn asymmetric_critic_predicts_from_privileged_features_the_actor_never_sees() {
    let cfg = PpoConfig { normalize_reward: false, ..small_cfg() };
    let total = 30 * 3 * 64;
    let ev = |show: bool| {
        let mut t = Trainer::new(cfg.clone(), hidden_factory(show), None, 2).unwrap();
        let logs: Vec<_> = (0..30).map(|_| t.update(total).unwrap()).collect();
        logs[25..].iter().map(|l| l.explained_variance).sum::<f64>() / 5.0
    };
    let (with, without) = (ev(true), ev(false));
    assert!(with > 0.8, "explained variance with the hidden bit: {with}");
    assert!(without < 0.5, "explained variance without it: {without}");

    // Exact resume, and a deployed policy the size of a symmetric one.
    let dir = tmp_dir("resume-asym");
    let mut straight = Trainer::new(cfg.clone(), hidden_factory(true), None, 4).unwrap();
    for _ in 0..5 {
        straight.update(total).unwrap();
    }
    let mut first = Trainer::new(cfg.clone(), hidden_factory(true), None, 4).unwrap();
    for _ in 0..2 {
        first.update(total).unwrap();
    }
    first.save_checkpoint(&dir.join("ck"), &serde_json::Value::Null).unwrap();
    let (mut resumed, _) = Trainer::resume(&dir.join("ck"), hidden_factory(true), None).unwrap();
    for _ in 2..5 {
        resumed.update(total).unwrap();
    }
    assert!(resumed.params() == straight.params(), "resumed asymmetric run differs");
    let policy = Policy::load(&dir.join("ck")).unwrap();
    policy.check_dims(1, 1).unwrap();
    let symmetric = trinav_ppo::ActorCritic::new(1, 1, &cfg);
    assert_eq!(first.model().actor_param_count(), symmetric.actor_param_count());
    assert_eq!(first.model().critic.input_dim(), 3);
    // A checkpoint's critic must match the env's privileged features.
    match Trainer::resume(&dir.join("ck"), hidden_factory(false), None) {
        Err(PpoError::Checkpoint(CheckpointError::Mismatch { field, .. })) => {
            assert_eq!(field, "critic_extra_dim")
        }
        other => panic!("expected a mismatch, got {:?}", other.map(|_| ())),
    }
}

/// A pendulum whose episodes start further into their swing the further training has
/// come (a curriculum): `floor(3 p)` zero-torque steps after the reset at progress p.
/// Records every progress it is told.
struct Staged {
    inner: Pendulum,
    progress: f64,
    told: std::sync::Arc<std::sync::Mutex<Vec<f64>>>,
}

impl Env for Staged {
    fn obs_dim(&self) -> usize {
        self.inner.obs_dim()
    }
    fn act_dim(&self) -> usize {
        self.inner.act_dim()
    }
    fn action_low(&self) -> Vec<f32> {
        self.inner.action_low()
    }
    fn action_high(&self) -> Vec<f32> {
        self.inner.action_high()
    }
    fn reset(&mut self, seed: u64, obs: &mut [f32]) {
        self.inner.reset(seed, obs);
        for _ in 0..(3.0 * self.progress).floor() as usize {
            self.inner.step(&[0.0], obs);
        }
    }
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> trinav_ppo::Step {
        self.inner.step(action, obs)
    }
    fn set_training_progress(&mut self, frac: f64) {
        self.progress = frac;
        self.told.lock().unwrap().push(frac);
    }
}

fn staged_factory(told: std::sync::Arc<std::sync::Mutex<Vec<f64>>>) -> Box<trinav_ppo::EnvFactory> {
    Box::new(move |_i: usize| {
        Box::new(Staged { inner: Pendulum::new(), progress: 0.0, told: told.clone() }) as Box<dyn Env>
    })
}

#[test]
fn training_progress_reaches_every_env_before_each_rollout_and_resumes_exactly() {
    let total = 6 * 3 * 64;
    let told = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let mut straight = Trainer::new(small_cfg(), staged_factory(told.clone()), None, 5).unwrap();
    for _ in 0..6 {
        straight.update(total).unwrap();
    }
    // Three envs, each told before each of the six rollouts.
    let expect: Vec<f64> = (0..6).flat_map(|u| [u as f64 / 6.0; 3]).collect();
    assert_eq!(*told.lock().unwrap(), expect);
    // Pendulum episodes last 200 steps: the second ones start in the fourth rollout
    // (progress 1/2, one step into the swing) and are still running at the checkpoint
    // after it, so their replay must use the progress they started with.
    let dir = tmp_dir("progress-resume");
    let mut first = Trainer::new(small_cfg(), staged_factory(told.clone()), None, 5).unwrap();
    for _ in 0..4 {
        first.update(total).unwrap();
    }
    first.save_checkpoint(&dir.join("ck"), &serde_json::json!({})).unwrap();
    drop(first);
    let (mut resumed, _) = Trainer::resume(&dir.join("ck"), staged_factory(told.clone()), None).unwrap();
    for _ in 4..6 {
        resumed.update(total).unwrap();
    }
    assert!(straight.params() == resumed.params(), "weights differ after resume");
}

/// Two trainers on `Imitate` envs built by `env`, one with `cfg(coef)` and one with
/// `cfg(0)`, after 40 updates side by side.
fn with_and_without(env: fn() -> Imitate, cfg: impl Fn(f64) -> PpoConfig, coef: f64) -> (Trainer, Trainer) {
    let factory =
        || Box::new(move |_i: usize| Box::new(env()) as Box<dyn Env>) as Box<trinav_ppo::EnvFactory>;
    let total = 40 * 3 * 64;
    let mut with = Trainer::new(cfg(coef), factory(), None, 5).unwrap();
    let mut without = Trainer::new(cfg(0.0), factory(), None, 5).unwrap();
    for _ in 0..40 {
        with.update(total).unwrap();
        without.update(total).unwrap();
    }
    (with, without)
}

#[test]
fn the_mirror_term_pulls_the_policy_towards_commuting_with_the_reflection() {
    // A teacher biased to one side (0.6 x + 0.3), with the reflection x -> -x, a -> -a: the
    // mirror term pulls the policy towards the teacher's odd part.
    let cfg = |mirror_coef: f64| PpoConfig { bc_coef: 2.0, mirror_coef, ent_coef: 0.0, ..small_cfg() };
    let (with, without) =
        with_and_without(|| Imitate { bias: 0.3, mirrored: true, ..Imitate::new() }, cfg, 2.0);
    // Imitation alone learns the bias; with the mirror term (weight 2 against the
    // imitation's 2) the best compromise at x = 0 is 0.3 / 5 = 0.06, and the means at x
    // and -x are close to opposite.
    let at0 = |t: &Trainer| mean_action(t, 0.0);
    assert!(at0(&without) > 0.2, "imitation alone: {}", at0(&without));
    assert!(at0(&with).abs() < 0.12, "with the mirror term: {}", at0(&with));
    let odd = mean_action(&with, 0.7) + mean_action(&with, -0.7);
    assert!(odd.abs() < 0.25, "mu(0.7) + mu(-0.7) = {odd}");
    // An environment without a mirror symmetry refuses the term by name.
    let e = match Trainer::new(cfg(1.0), imitate_factory(), None, 5) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("accepted mirror_coef without a mirror"),
    };
    assert!(e.contains("mirror_coef"), "{e}");
    let e = PpoConfig { mirror_coef: -1.0, ..PpoConfig::paper() }.validate().unwrap_err();
    assert_eq!(e.field, "mirror_coef");
    assert!(!PpoConfig::paper().to_toml_string().contains("mirror"));
    // A reflection that is not its own inverse is refused.
    let bad = trinav_ppo::Mirror { obs_source: vec![1, 2, 0], obs_sign: vec![1.0; 3], act_sign: vec![-1.0] };
    assert!(bad.validate(3, 1).is_err());
    let good = trinav_ppo::Mirror {
        obs_source: vec![1, 0, 2],
        obs_sign: vec![1.0, 1.0, -1.0],
        act_sign: vec![-1.0],
    };
    good.validate(3, 1).unwrap();
}

#[test]
fn the_anchor_term_holds_the_anchor_action_where_the_teacher_says_otherwise() {
    // The teacher says 0.6 x; one anchor says -0.4 at x = 0.5 (where the teacher says
    // 0.3). Rollout states are uniform on [-1, 1], so without the term the anchor is one
    // point among many.
    let cfg = |anchor_coef: f64| PpoConfig { bc_coef: 2.0, anchor_coef, ent_coef: 0.0, ..small_cfg() };
    let (with, without) =
        with_and_without(|| Imitate { anchor: Some((0.5, -0.4)), ..Imitate::new() }, cfg, 4.0);
    assert!(mean_action(&without, 0.5) > 0.2, "imitation alone: {}", mean_action(&without, 0.5));
    assert!(mean_action(&with, 0.5) < 0.0, "with the anchor term: {}", mean_action(&with, 0.5));
    // Far from the anchor the teacher still rules.
    assert!(mean_action(&with, -0.8) < -0.3, "at -0.8: {}", mean_action(&with, -0.8));
    // An environment without anchors refuses the term by name; the setting is validated
    // and not written when off.
    let e = match Trainer::new(cfg(1.0), imitate_factory(), None, 5) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("accepted anchor_coef without anchors"),
    };
    assert!(e.contains("anchor_coef"), "{e}");
    let e = PpoConfig { anchor_coef: f64::NAN, ..PpoConfig::paper() }.validate().unwrap_err();
    assert_eq!(e.field, "anchor_coef");
    assert!(!PpoConfig::paper().to_toml_string().contains("anchor"));
    assert!(cfg(4.0).to_toml_string().contains("anchor_coef = 4"));
}

/// A memory task: the first observation of an episode shows a cue (+1 or -1, with a
/// flag), every later one is zeros, and from the second step on the reward is
/// `-(a - cue)^2`. The teacher knows the cue. Only an actor with memory can do better
/// than `a = 0` (a return of -4 over the four rewarded steps).
struct Cue {
    rng: rand_chacha::ChaCha8Rng,
    cue: f32,
    t: u32,
}

impl Env for Cue {
    fn obs_dim(&self) -> usize {
        2
    }
    fn act_dim(&self) -> usize {
        1
    }
    fn action_low(&self) -> Vec<f32> {
        vec![-1.0]
    }
    fn action_high(&self) -> Vec<f32> {
        vec![1.0]
    }
    fn reset(&mut self, seed: u64, obs: &mut [f32]) {
        self.rng = rand::SeedableRng::seed_from_u64(seed);
        self.cue = if rand::Rng::random_bool(&mut self.rng, 0.5) { 1.0 } else { -1.0 };
        self.t = 0;
        obs.copy_from_slice(&[self.cue, 1.0]);
    }
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> trinav_ppo::Step {
        let reward = if self.t == 0 { 0.0 } else { -(action[0] - self.cue).powi(2) };
        self.t += 1;
        obs.fill(0.0);
        trinav_ppo::Step { reward, terminated: false, truncated: self.t >= 5, success: None }
    }
    fn teacher_action(&mut self, out: &mut [f32]) -> bool {
        out[0] = self.cue;
        true
    }
}

fn cue_factory() -> Box<trinav_ppo::EnvFactory> {
    Box::new(|_i: usize| {
        Box::new(Cue { rng: rand::SeedableRng::seed_from_u64(0), cue: 1.0, t: 0 }) as Box<dyn Env>
    })
}

fn recurrent_cfg() -> PpoConfig {
    PpoConfig {
        recurrent: Some(trinav_ppo::Recurrent { hidden: 8, seq_len: 8 }),
        bc_coef: 1.0,
        ent_coef: 0.0,
        learning_rate: 3e-3,
        ..small_cfg()
    }
}

#[test]
fn a_recurrent_actor_remembers_what_a_feedforward_one_cannot() {
    let opts = TrainOptions { total_timesteps: 60_000, eval_freq: 0, progress: false, ..Default::default() };
    let mut rec = Trainer::new(recurrent_cfg(), cue_factory(), Some(cue_factory()), 1).unwrap();
    rec.learn(&opts).unwrap();
    let (with_memory, _) = rec.evaluate(20).unwrap();
    let ff_cfg = PpoConfig { recurrent: None, ..recurrent_cfg() };
    let mut ff = Trainer::new(ff_cfg, cue_factory(), Some(cue_factory()), 1).unwrap();
    ff.learn(&opts).unwrap();
    let (without, _) = ff.evaluate(20).unwrap();
    assert!(without < -3.0, "a feedforward actor cannot know the cue: {without}");
    assert!(with_memory > -1.0, "the recurrent actor did not learn to remember: {with_memory}");

    // The checkpoint's Policy flies the same: remembers within an episode, forgets at reset.
    let dir = tmp_dir("recurrent-policy");
    rec.save_checkpoint(&dir.join("ck"), &serde_json::json!({})).unwrap();
    let mut p = Policy::load(&dir.join("ck")).unwrap();
    assert!(p.is_recurrent());
    let mut a = [0.0f32];
    for cue in [1.0f32, -1.0] {
        p.reset();
        p.act(&[cue, 1.0], &mut a);
        for _ in 0..4 {
            p.act(&[0.0, 0.0], &mut a);
            assert!((a[0] - cue).abs() < 0.5, "cue {cue}: action {}", a[0]);
        }
    }
    // From a fresh state the zeros alone say nothing: both cues give the same action.
    p.reset();
    p.act(&[0.0, 0.0], &mut a);
    let fresh = a[0];
    p.reset();
    p.act(&[0.0, 0.0], &mut a);
    assert_eq!(a[0], fresh);
}

#[test]
fn recurrent_training_resumes_bit_identically_whatever_the_thread_count() {
    let total = 6 * 3 * 64;
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut t = Trainer::new(recurrent_cfg(), cue_factory(), None, 5).unwrap();
            for _ in 0..6 {
                t.update(total).unwrap();
            }
            t.params().to_vec()
        })
    };
    let straight = run(1);
    assert!(straight == run(2), "1 vs 2 threads");
    let resumed = trained_across_a_resume(recurrent_cfg(), cue_factory, 5, "resume-recurrent", 2, 6, total);
    assert!(straight == resumed.params(), "weights differ after resume");
}

#[test]
fn recurrent_settings_are_validated_by_name() {
    let bad = |r: trinav_ppo::Recurrent, field: &str| {
        let cfg = PpoConfig { recurrent: Some(r), ..small_cfg() };
        let e = cfg.validate().unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    };
    bad(trinav_ppo::Recurrent { hidden: 0, seq_len: 8 }, "recurrent.hidden");
    bad(trinav_ppo::Recurrent { hidden: 300, seq_len: 8 }, "recurrent.hidden");
    bad(trinav_ppo::Recurrent { hidden: 8, seq_len: 0 }, "recurrent.seq_len");
    // 64 steps per env, minibatch 32: 12 divides neither.
    bad(trinav_ppo::Recurrent { hidden: 8, seq_len: 12 }, "recurrent.seq_len");
    let cfg = PpoConfig {
        recurrent: Some(trinav_ppo::Recurrent { hidden: 8, seq_len: 8 }),
        mirror_coef: 0.5,
        ..small_cfg()
    };
    assert!(cfg.validate().unwrap_err().to_string().contains("mirror_coef"));
    let toml = "[recurrent]\nhidden = 16\nseq_len = 16\n";
    let parsed = PpoConfig::paper().merge_toml_str(toml).unwrap();
    assert_eq!(parsed.recurrent, Some(trinav_ppo::Recurrent { hidden: 16, seq_len: 16 }));
    assert!(PpoConfig::paper().merge_toml_str("[recurrent]\nhidden = 16\nseq = 4\n").is_err());
}
