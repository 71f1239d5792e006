//! Measurements behind `trinav bench ppo` (wall-clock; see BENCHMARKS.md).

use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::config::PpoConfig;
use crate::env::Env;
use crate::envs::Trivial;
use crate::model::ActorCritic;
use crate::optim::{clip_grad_norm, Adam};
use crate::trainer::{minibatch_gradient, GradWorkspace, LossCoefs, Minibatch};
use crate::{TrainOptions, Trainer};

/// Anchors in [`gradient_step_us`]'s anchor term: as many as a navigation env gives.
pub const BENCH_ANCHORS: usize = 32;

/// Mean time of one full gradient step (forward, loss, backward of actor and critic,
/// global clip, Adam) on a minibatch of `cfg.batch_size`, in microseconds. With
/// `cfg.mirror_coef > 0` the step includes the mirror term (the actor over the states and
/// their reflections, here the observation reversed); with `cfg.anchor_coef > 0` the
/// anchor term over [`BENCH_ANCHORS`] anchors.
pub fn gradient_step_us(cfg: &PpoConfig, obs_dim: usize, act_dim: usize, iters: usize) -> f64 {
    let model = ActorCritic::new(obs_dim, act_dim, cfg);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut params = model.init_params(cfg, &mut rng);
    let b = cfg.batch_size;
    let mut mb = Minibatch {
        obs: (0..b * obs_dim).map(|_| rng.random_range(-1.0..1.0)).collect(),
        actions: (0..b * act_dim).map(|_| rng.random_range(-1.0..1.0)).collect(),
        old_log_prob: (0..b).map(|_| rng.random_range(-2.0..0.0)).collect(),
        old_values: (0..b).map(|_| rng.random_range(-1.0..1.0)).collect(),
        advantages: (0..b).map(|_| rng.random_range(-1.0..1.0)).collect(),
        returns: (0..b).map(|_| rng.random_range(-1.0..1.0)).collect(),
        teacher: Vec::new(),
        teacher_w: Vec::new(),
        critic_obs: Vec::new(),
        actor_obs: Vec::new(),
        act_sign: vec![-1.0; act_dim],
        anchor_actions: Vec::new(),
        h_init: Vec::new(),
        carry: Vec::new(),
    };
    if let Some(r) = cfg.recurrent {
        // Whole sequences from zero states, no episode starts inside.
        mb.h_init = vec![0.0; b * r.hidden];
        mb.carry = (0..b).map(|k| k % r.seq_len != 0).collect();
    }
    mb.actor_obs = mb.obs.clone();
    if cfg.mirror_coef > 0.0 {
        let reflected: Vec<f32> =
            mb.obs.chunks_exact(obs_dim).flat_map(|r| r.iter().rev().copied()).collect();
        mb.actor_obs.extend_from_slice(&reflected);
    }
    if cfg.anchor_coef > 0.0 {
        mb.actor_obs.extend((0..BENCH_ANCHORS * obs_dim).map(|_| rng.random_range(-1.0f32..1.0)));
        mb.anchor_actions = vec![0.0; BENCH_ANCHORS * act_dim];
    }
    let c = LossCoefs {
        clip: cfg.clip_range as f32,
        clip_vf: None,
        ent_coef: cfg.ent_coef as f32,
        vf_coef: cfg.vf_coef as f32,
        bc: 0.0,
        mirror: cfg.mirror_coef as f32,
        anchor: cfg.anchor_coef as f32,
        bc_nll: false,
        ppo_w: 1.0,
    };
    let mut ws = GradWorkspace::new(&model, b);
    let mut grads = vec![0.0; params.len()];
    let mut adam = Adam::new(params.len(), 0.9, 0.999, 1e-5);
    let mut step = |params: &mut Vec<f32>| {
        minibatch_gradient(&model, params, &mb, c, &mut ws, &mut grads);
        clip_grad_norm(&mut grads, 0.5);
        adam.step(params, &grads, 1e-6);
    };
    for _ in 0..iters / 10 + 1 {
        step(&mut params);
    }
    let t = Instant::now();
    for _ in 0..iters {
        step(&mut params);
    }
    t.elapsed().as_secs_f64() * 1e6 / iters as f64
}

/// Mean time of one single-observation deterministic forward (actor only; a recurrent
/// actor's GRU step included), microseconds.
pub fn forward_us(cfg: &PpoConfig, obs_dim: usize, act_dim: usize, iters: usize) -> f64 {
    let model = ActorCritic::new(obs_dim, act_dim, cfg);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let params = model.init_params(cfg, &mut rng);
    let x: Vec<f32> = (0..obs_dim).map(|_| rng.random_range(-1.0..1.0)).collect();
    let mut ws = model.actor_workspace(1);
    let mut hidden = vec![0.0f32; model.hidden_dim()];
    let pa = model.split(&params).0;
    let mut acc = 0.0f32;
    let t = Instant::now();
    for _ in 0..iters {
        model.actor_step(pa, &x, 1, &mut hidden, &mut ws);
        acc += ws.output()[0];
    }
    let us = t.elapsed().as_secs_f64() * 1e6 / iters as f64;
    std::hint::black_box(acc);
    us
}

/// End-to-end training throughput with the trivial env: (env steps per second including
/// updates, mean seconds per iteration), over `updates` iterations of `cfg`, stepping the
/// envs on the rayon pool (`Some(true)`), serially (`Some(false)`) or by the automatic
/// choice (`None`).
pub fn end_to_end(
    cfg: &PpoConfig,
    obs_dim: usize,
    updates: usize,
    parallel_envs: Option<bool>,
) -> (f64, f64) {
    let mk = move || Box::new(move |_i: usize| Box::new(Trivial::new(obs_dim, 1, 500)) as Box<dyn Env>);
    let mut t = Trainer::new(cfg.clone(), mk(), None, 0).expect("valid bench config");
    if let Some(p) = parallel_envs {
        t.set_parallel_envs(p);
    }
    let total = (updates * cfg.rollout_size()) as u64;
    t.update(total + cfg.rollout_size() as u64).expect("update"); // warm-up
    let opts = TrainOptions {
        total_timesteps: total + cfg.rollout_size() as u64,
        eval_freq: 0,
        progress: false,
        ..Default::default()
    };
    let start = Instant::now();
    let s = t.learn(&opts).expect("learn");
    let el = start.elapsed().as_secs_f64();
    let steps = (s.updates.len() * cfg.rollout_size()) as f64;
    (steps / el, el / s.updates.len().max(1) as f64)
}
