//! The trainer's gradient against finite differences.
#![allow(clippy::needless_range_loop)]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::critic_extra::critic_rows;
use super::minibatch::{minibatch_gradient, GradWorkspace, LossCoefs, Minibatch};
use crate::config::PpoConfig;
use crate::model::ActorCritic;

/// The full PPO loss gradient (surrogate incl. clipped samples, entropy, clipped value
/// loss) against central finite differences of the reported loss, for every
/// parameter of a small actor-critic.
#[test]
fn minibatch_gradient_matches_finite_differences() {
    let cfg = PpoConfig {
        net_arch: crate::config::NetArch { pi: vec![6, 5], vf: vec![4] },
        log_std_init: -0.3,
        ..PpoConfig::paper()
    };
    // An asymmetric critic (two privileged features after the three observations),
    // so its input rows are checked too.
    let model = ActorCritic::asymmetric(3, 2, 2, &cfg);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut params = model.init_params(&cfg, &mut rng);
    for p in params.iter_mut() {
        *p += rng.random_range(-0.3..0.3);
    }
    let b = 8;
    let obs: Vec<f32> = (0..b * 3).map(|_| rng.random_range(-1.0..1.0)).collect();
    let extra: Vec<f32> = (0..b * 2).map(|_| rng.random_range(-1.0..1.0)).collect();
    let mut critic_obs = Vec::new();
    critic_rows(&obs, &extra, 3, 2, &mut critic_obs);
    let mut mb = Minibatch {
        critic_obs,
        obs,
        actions: (0..b * 2).map(|_| rng.random_range(-1.0..1.0)).collect(),
        old_log_prob: vec![0.0; b],
        old_values: (0..b).map(|_| rng.random_range(-1.0..1.0)).collect(),
        advantages: (0..b).map(|_| rng.random_range(-2.0..2.0)).collect(),
        returns: (0..b).map(|_| rng.random_range(-1.0..1.0)).collect(),
        teacher: (0..b * 2).map(|_| rng.random_range(-1.0..1.0)).collect(),
        teacher_w: (0..b).map(|i| if i % 3 == 1 { 0.0 } else { 1.0 }).collect(),
        actor_obs: Vec::new(),
        act_sign: vec![-1.0, 1.0],
        anchor_actions: (0..3 * 2).map(|_| rng.random_range(-1.0..1.0)).collect(),
        h_init: Vec::new(),
        carry: Vec::new(),
    };
    // The mirror term reads each state's reflection (here: the first two components
    // swapped, the third negated) after the states, the anchor term its three anchors
    // after those (or right after the states without the mirror term).
    let reflected: Vec<f32> = mb.obs.chunks_exact(3).flat_map(|r| [r[1], r[0], -r[2]]).collect();
    let anchors: Vec<f32> = (0..3 * 3).map(|_| rng.random_range(-1.0..1.0)).collect();
    let states = mb.obs.clone();
    // Old log-probs: current ones shifted so ratios fall well inside and well outside
    // the clip range (away from the kinks at 1 +- clip).
    let mut ws = model.actor.workspace(b);
    model.actor.forward(model.split(&params).0, &mb.obs, b, &mut ws);
    for i in 0..b {
        let lp = crate::loss::gaussian_log_prob(
            &mb.actions[i * 2..i * 2 + 2],
            &ws.output()[i * 2..i * 2 + 2],
            model.split(&params).1,
        );
        mb.old_log_prob[i] = lp - [0.0, 0.5, -0.5, 0.05, -0.6, 0.7, 0.02, -0.04][i];
    }
    // The imitation term (bc > 0, some samples unlabelled), the mirror term and the
    // anchor term are part of the checked loss.
    let cases = [
        (None, 0.0, false, 1.0, 0.0, 0.0),
        (Some(0.3f32), 0.0, false, 1.0, 0.0, 0.0),
        (None, 0.7f32, false, 1.0, 0.0, 0.0),
        (None, 0.7, true, 0.4, 0.0, 0.0),
        (None, 0.0, false, 1.0, 0.6f32, 0.0),
        (None, 0.7, false, 1.0, 0.6, 0.0),
        (None, 0.0, false, 1.0, 0.0, 0.8f32),
        (None, 0.7, false, 1.0, 0.6, 0.8),
    ];
    for (clip_vf, bc, bc_nll, ppo_w, mirror, anchor) in cases {
        mb.actor_obs = states.clone();
        if mirror > 0.0 {
            mb.actor_obs.extend_from_slice(&reflected);
        }
        if anchor > 0.0 {
            mb.actor_obs.extend_from_slice(&anchors);
        }
        let c =
            LossCoefs { clip: 0.2, clip_vf, ent_coef: 0.05, vf_coef: 0.5, bc, mirror, anchor, bc_nll, ppo_w };
        let mut gws = GradWorkspace::new(&model, b);
        let mut grads = vec![0.0; params.len()];
        minibatch_gradient(&model, &params, &mb, c, &mut gws, &mut grads);
        let loss = |p: &[f32]| {
            let mut g = vec![0.0; p.len()];
            let mut w = GradWorkspace::new(&model, b);
            minibatch_gradient(&model, p, &mb, c, &mut w, &mut g).loss
        };
        let case = format!("{clip_vf:?}, bc {bc}, mirror {mirror}, anchor {anchor}");
        assert_matches_finite_differences(&params, &grads, loss, &case);
    }
}

/// The same check for a recurrent actor: the gradient flows back through the GRU over
/// two sequences of four steps (the second from a stored state, with an episode start at
/// its third step), and from zeros over the anchors, with the imitation term on.
#[test]
fn recurrent_minibatch_gradient_matches_finite_differences() {
    let cfg = PpoConfig {
        net_arch: crate::config::NetArch { pi: vec![6], vf: vec![4] },
        log_std_init: -0.3,
        recurrent: Some(crate::config::Recurrent { hidden: 3, seq_len: 4 }),
        ..PpoConfig::paper()
    };
    let model = ActorCritic::new(3, 1, &cfg);
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let mut params = model.init_params(&cfg, &mut rng);
    for p in params.iter_mut() {
        *p += rng.random_range(-0.3..0.3);
    }
    let b = 8;
    let obs: Vec<f32> = (0..b * 3).map(|_| rng.random_range(-1.0..1.0)).collect();
    let mut h_init = vec![0.0f32; b * 3];
    for v in &mut h_init[12..15] {
        *v = rng.random_range(-0.7..0.7);
    }
    let anchors: Vec<f32> = (0..2 * 3).map(|_| rng.random_range(-1.0..1.0)).collect();
    let mut actor_obs = obs.clone();
    actor_obs.extend_from_slice(&anchors);
    let mb = Minibatch {
        critic_obs: Vec::new(),
        obs,
        actions: (0..b).map(|_| rng.random_range(-1.0..1.0)).collect(),
        old_log_prob: (0..b).map(|_| rng.random_range(-1.5..-0.5)).collect(),
        old_values: (0..b).map(|_| rng.random_range(-1.0..1.0)).collect(),
        advantages: (0..b).map(|_| rng.random_range(-2.0..2.0)).collect(),
        returns: (0..b).map(|_| rng.random_range(-1.0..1.0)).collect(),
        teacher: (0..b).map(|_| rng.random_range(-1.0..1.0)).collect(),
        teacher_w: vec![1.0; b],
        actor_obs,
        act_sign: vec![-1.0],
        anchor_actions: vec![0.0, 0.3],
        h_init,
        carry: vec![false, true, true, true, false, true, false, true],
    };
    let c = LossCoefs {
        clip: 10.0,
        clip_vf: None,
        ent_coef: 0.05,
        vf_coef: 0.5,
        bc: 0.7,
        mirror: 0.0,
        anchor: 0.8,
        bc_nll: false,
        ppo_w: 1.0,
    };
    let mut gws = GradWorkspace::new(&model, b);
    let mut grads = vec![0.0; params.len()];
    minibatch_gradient(&model, &params, &mb, c, &mut gws, &mut grads);
    let loss = |p: &[f32]| {
        let mut g = vec![0.0; p.len()];
        let mut w = GradWorkspace::new(&model, b);
        minibatch_gradient(&model, p, &mb, c, &mut w, &mut g).loss
    };
    let gru = model.split_actor(model.split(&params).0).1.len();
    assert!(gru > 0);
    assert_matches_finite_differences(&params, &grads, loss, "recurrent");
}

/// Every component of `grads` against the central finite difference of `loss` at
/// `params` (step 1e-3), within 2e-3 + 2 % of the analytic value.
fn assert_matches_finite_differences(
    params: &[f32],
    grads: &[f32],
    loss: impl Fn(&[f32]) -> f64,
    case: &str,
) {
    let eps = 1e-3f32;
    for i in 0..params.len() {
        let mut p = params.to_vec();
        p[i] += eps;
        let lp = loss(&p);
        p[i] -= 2.0 * eps;
        let lm = loss(&p);
        let fd = (lp - lm) / (2.0 * eps as f64);
        let g = grads[i] as f64;
        assert!((fd - g).abs() <= 2e-3 + 2e-2 * g.abs(), "param {i} ({case}): {g} vs fd {fd}");
    }
}
