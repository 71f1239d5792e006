//! The model-efficiency table: parameters, bytes, inference latency and the maximum
//! control frequency, measured on this machine.

use crate::method::MethodId;
use crate::paper::MODEL_EFFICIENCY;
use crate::reproduce::factory::learned_planner;
use anyhow::Result;
use std::fmt::Write;
use std::path::Path;
use std::time::Instant;
use trinav_ppo::Policy;
use trinav_sim::{run_episode, Level, Sim, SimOptions, Suite, SuiteSize};

/// Measured figures of one policy.
#[derive(Debug, Clone, PartialEq)]
pub struct Efficiency {
    /// Method name.
    pub method: String,
    /// Observation length.
    pub obs_dim: usize,
    /// Trainable parameters (actor + log-std + critic).
    pub params: usize,
    /// Parameters used at inference (actor + log-std).
    pub actor_params: usize,
    /// Bytes of all parameters as f32.
    pub bytes: usize,
    /// `Policy::act` calls timed.
    pub calls: usize,
    /// Median `Policy::act` latency (ms): normalisation + actor MLP.
    pub act_median_ms: f64,
    /// Median full learned-planner step (ms): grid map update + features + inference,
    /// over the steps of one 20 x 20 high episode.
    pub step_median_ms: f64,
    /// Mean full learned-planner step (ms).
    pub step_mean_ms: f64,
    /// Steps in that episode.
    pub steps: usize,
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Measures the policy in `checkpoint`: `calls` timed single calls of `Policy::act` (after
/// a warm-up), and one episode of the learned planner on 20 x 20 high, layout 0, target 0.
pub fn measure(method: &str, checkpoint: &Path, calls: usize) -> Result<Efficiency> {
    let mut policy = Policy::load(checkpoint)?;
    let obs_dim = policy.obs_dim();
    let mut obs = vec![0.0f32; obs_dim];
    let mut out = vec![0.0f32; policy.act_dim()];
    let mut lat = Vec::with_capacity(calls);
    for k in 0..(calls + calls / 10) {
        // Vary the input so nothing is constant-folded across calls.
        for (i, o) in obs.iter_mut().enumerate() {
            *o = (((k * 31 + i * 17) % 200) as f32 / 100.0) - 1.0;
        }
        let t0 = Instant::now();
        policy.act(std::hint::black_box(&obs), &mut out);
        let dt = t0.elapsed().as_secs_f64();
        std::hint::black_box(&out);
        if k >= calls / 10 {
            lat.push(dt * 1e3);
        }
    }
    let scenario = Suite::Paper.cell(SuiteSize::S20, Level::High, 0);
    let mut planner = learned_planner(policy.clone(), method, &scenario)?;
    let mut sim = Sim::new(&scenario, 0, &SimOptions { seed: 0, ..SimOptions::default() })?;
    let ep = run_episode(&mut sim, &mut planner)?;
    let mut steps: Vec<f64> = ep.records.iter().map(|r| r.plan_time_s * 1e3).collect();
    let step_mean_ms = steps.iter().sum::<f64>() / steps.len().max(1) as f64;
    Ok(Efficiency {
        method: method.to_string(),
        obs_dim,
        params: policy.param_count(),
        actor_params: policy.actor_param_count(),
        bytes: policy.size_bytes(),
        calls,
        act_median_ms: median(&mut lat),
        step_median_ms: median(&mut steps),
        step_mean_ms,
        steps: ep.steps,
    })
}

/// The model-efficiency table: the paper's column beside ours (one column per measured policy).
pub fn table(ours: &[Efficiency]) -> String {
    let p = &MODEL_EFFICIENCY;
    let mut s = String::new();
    let _ = write!(s, "| Quantity | Paper |");
    for e in ours {
        let _ = write!(s, " {} (ours) |", e.method);
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "|---|---|{}", "---|".repeat(ours.len()));
    let mut row = |name: &str, paper: String, f: &dyn Fn(&Efficiency) -> String| {
        let _ = write!(s, "| {name} | {paper} |");
        for e in ours {
            let _ = write!(s, " {} |", f(e));
        }
        let _ = writeln!(s);
    };
    row("Architecture", p.architecture.clone(), &|_| "MLP [64, 64] tanh".into());
    row("Observation dimension", p.observation_dim.to_string(), &|e| e.obs_dim.to_string());
    row("Total parameters", p.total_parameters.to_string(), &|e| e.params.to_string());
    row("Parameters used at inference (actor)", "–".into(), &|e| e.actor_params.to_string());
    row("Model size (MB = MiB of f32)", format!("{:.4}", p.model_size_mb), &|e| {
        format!("{:.4} ({} bytes)", e.bytes as f64 / 1_048_576.0, e.bytes)
    });
    row("Inference latency (ms), `Policy::act` median", format!("{:.2}", p.inference_latency_ms), &|e| {
        format!("{:.4}", e.act_median_ms)
    });
    row(
        "Max control frequency (Hz) = 1 / inference latency",
        format!("{:.1}", p.max_control_frequency_hz),
        &|e| format!("{:.0}", 1e3 / e.act_median_ms),
    );
    row("Full planner step (ms), median / mean (grid map + features + inference)", "–".into(), &|e| {
        format!("{:.3} / {:.3}", e.step_median_ms, e.step_mean_ms)
    });
    row("Max control frequency (Hz) = 1 / full step (median)", "–".into(), &|e| {
        format!("{:.0}", 1e3 / e.step_median_ms)
    });
    s
}

/// Stage 4: measures the shipped standard and no-map policies; a failed measurement
/// becomes a note.
pub fn run(st: &mut super::stage::Stages<'_>) -> Vec<Efficiency> {
    let t0 = std::time::Instant::now();
    let mut eff = Vec::new();
    for m in [MethodId::PpoStandard, MethodId::PpoNoMap] {
        if let Some(ck) = st.checkpoint(m) {
            match measure(m.name(), &ck, st.opts.plan.latency_calls) {
                Ok(e) => eff.push(e),
                Err(e) => st.notes.push(format!("efficiency of {m} failed: {e:#}")),
            }
        }
    }
    st.time("model efficiency", t0);
    eff
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_odd_even() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), 2.5);
        assert!(median(&mut []).is_nan());
    }

    #[test]
    fn table_shape() {
        let e = Efficiency {
            method: "x".into(),
            obs_dim: 68,
            params: 17283,
            actor_params: 8769,
            bytes: 69132,
            calls: 10,
            act_median_ms: 0.01,
            step_median_ms: 0.5,
            step_mean_ms: 0.6,
            steps: 100,
        };
        let t = table(&[e]);
        assert!(t.contains("| Total parameters | 17283 | 17283 |"), "{t}");
        assert!(t.contains("| 100000 |"), "{t}");
        let cols = t.lines().next().unwrap().matches('|').count();
        assert!(t.lines().all(|l| l.matches('|').count() == cols), "{t}");
    }
}
