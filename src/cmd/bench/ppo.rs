//! `trinav bench ppo`: gradient step, one PPO update with the paper's settings,
//! end-to-end env steps/s with a trivial env, single-observation forward.

use trinav_ppo::bench;
use trinav_ppo::PpoConfig;

/// Arguments of `trinav bench ppo`.
#[derive(clap::Args)]
pub struct Args {
    /// Print the figures as JSON.
    #[arg(long)]
    pub json: bool,
    /// Gradient steps timed.
    #[arg(long, default_value_t = 3000)]
    pub iters: usize,
    /// Updates timed end to end.
    #[arg(long, default_value_t = 10)]
    pub updates: usize,
}

/// Runs the benchmark.
pub fn run(args: Args) -> anyhow::Result<()> {
    let cfg = PpoConfig::paper();
    let (obs, act) = (68, 1);
    let threads = rayon::current_num_threads();
    let grad_us = bench::gradient_step_us(&cfg, obs, act, args.iters);
    let mirrored = PpoConfig { mirror_coef: 1.0, ..cfg.clone() };
    let grad_mirror_us = bench::gradient_step_us(&mirrored, obs, act, args.iters);
    let anchored = PpoConfig { anchor_coef: 1.0, ..cfg.clone() };
    let grad_anchor_us = bench::gradient_step_us(&anchored, obs, act, args.iters);
    let fwd_us = bench::forward_us(&cfg, obs, act, args.iters * 20);
    // The recurrent actor of configs/exp/ppo-recurrent.toml (GRU of 16, sequences of 16).
    let recurrent =
        PpoConfig { recurrent: Some(trinav_ppo::Recurrent { hidden: 16, seq_len: 16 }), ..cfg.clone() };
    let grad_rec_us = bench::gradient_step_us(&recurrent, obs, act, args.iters);
    let fwd_rec_us = bench::forward_us(&recurrent, obs, act, args.iters * 20);
    let (fps, update_s) = bench::end_to_end(&cfg, obs, args.updates, None);
    let (fps_par, _) = bench::end_to_end(&cfg, obs, args.updates, Some(true));
    let steps_per_update = cfg.n_epochs * cfg.minibatches_per_epoch();
    let grad_limit = cfg.rollout_size() as f64 / (steps_per_update as f64 * grad_us * 1e-6);
    if args.json {
        println!(
            "{}",
            serde_json::json!({
                "threads": threads,
                "obs_dim": obs, "params": trinav_ppo::ActorCritic::new(obs, act, &cfg).param_count(),
                "gradient_step_us": grad_us,
                "gradient_step_with_mirror_term_us": grad_mirror_us,
                "gradient_step_with_anchor_term_us": grad_anchor_us,
                "gradient_steps_per_update": steps_per_update,
                "update_plus_rollout_s": update_s,
                "end_to_end_env_steps_per_s": fps,
                "end_to_end_env_steps_per_s_forced_parallel_envs": fps_par,
                "gradient_limit_env_steps_per_s": grad_limit,
                "forward_single_obs_us": fwd_us,
                "gradient_step_recurrent_us": grad_rec_us,
                "forward_single_obs_recurrent_us": fwd_rec_us,
            })
        );
    } else {
        println!("PPO, paper settings (68 inputs, [64,64] tanh actor and critic, 2048 x 10 epochs / 64), {threads} threads");
        println!("  gradient step (minibatch 64, fwd+loss+bwd+clip+Adam): {grad_us:8.1} us");
        println!("  the same with the mirror term (mirror_coef > 0):      {grad_mirror_us:8.1} us");
        println!(
            "  the same with the anchor term ({} anchors):         {grad_anchor_us:8.1} us",
            bench::BENCH_ANCHORS
        );
        println!(
            "  one iteration (2048-step rollout + {steps_per_update} grad steps): {:8.1} ms",
            update_s * 1e3
        );
        println!("  end-to-end, trivial env, 4 envs, automatic mode:   {fps:8.0} env steps/s");
        println!("  end-to-end, trivial env, 4 envs forced on rayon:   {fps_par:8.0} env steps/s");
        println!("  limit set by the gradient step alone:           {grad_limit:8.0} env steps/s");
        println!("  single-observation forward (actor):             {fwd_us:8.2} us");
        println!("  recurrent actor (GRU 16, sequences of 16): gradient step {grad_rec_us:8.1} us, forward {fwd_rec_us:6.2} us");
    }
    Ok(())
}
