//! Pure pieces of the PPO objective: diagonal Gaussian log-probability and entropy, the
//! clipped surrogate, value loss and their derivatives.

/// `ln(2 pi) / 2`.
pub const HALF_LN_2PI: f32 = 0.918_938_5;

/// Log-density of `action` under a diagonal Gaussian (`mean`, `log_std`), summed over
/// dimensions (SB3 `DiagGaussianDistribution.log_prob`), in the inverse-variance form the
/// loss gradient shares: `sum_j -0.5 d_j^2 / sigma_j^2 - log_std_j - ln(2 pi)/2` with
/// `d = action - mean` and `1 / sigma^2 = exp(-2 log_std)`. The trainer's ratios depend on
/// this exact rounding, so it is part of the contract.
pub fn gaussian_log_prob(action: &[f32], mean: &[f32], log_std: &[f32]) -> f32 {
    let mut s = 0.0f32;
    for ((a, m), ls) in action.iter().zip(mean).zip(log_std) {
        let d = a - m;
        let iv = (-2.0 * ls).exp();
        s += -0.5 * d * d * iv - ls - HALF_LN_2PI;
    }
    s
}

/// Log-density of the action `mean + exp(log_std) * z` drawn with standard normal noise
/// `z`, summed over dimensions: `sum_j -0.5 z_j^2 - log_std_j - ln(2 pi)/2`. Equal to
/// [`gaussian_log_prob`] of that action up to rounding; rollouts store this one, as SB3
/// does, since it needs neither the action nor a division.
pub fn gaussian_log_prob_of_noise(z: &[f32], log_std: &[f32]) -> f32 {
    let mut s = 0.0f32;
    for (z, ls) in z.iter().zip(log_std) {
        s += -0.5 * z * z - ls - HALF_LN_2PI;
    }
    s
}

/// Entropy of a diagonal Gaussian, summed over dimensions: `sum(0.5 + ln(2 pi)/2 + log_std)`.
pub fn gaussian_entropy(log_std: &[f32]) -> f32 {
    log_std.iter().map(|ls| 0.5 + HALF_LN_2PI + ls).sum()
}

/// Per-sample clipped surrogate `min(r A, clip(r, 1-eps, 1+eps) A)` and its derivative
/// with respect to the ratio `r` (0 when the clipped branch is the active minimum).
pub fn clipped_surrogate(ratio: f32, advantage: f32, clip: f32) -> (f32, f32) {
    let unclipped = ratio * advantage;
    let clipped = ratio.clamp(1.0 - clip, 1.0 + clip) * advantage;
    if unclipped <= clipped {
        (unclipped, advantage)
    } else {
        (clipped, 0.0)
    }
}

/// Policy-gradient loss of a batch: `-mean(min(r A, clip(r) A))` (SB3 `policy_loss`).
pub fn policy_loss(ratios: &[f32], advantages: &[f32], clip: f32) -> f32 {
    let n = ratios.len() as f32;
    -ratios.iter().zip(advantages).map(|(r, a)| clipped_surrogate(*r, *a, clip).0).sum::<f32>() / n
}

/// Predicted value used in the value loss: with `clip_vf`,
/// `old + clamp(v - old, -clip_vf, clip_vf)` (SB3), and its derivative w.r.t. `v`.
pub fn clipped_value(value: f32, old_value: f32, clip_vf: Option<f32>) -> (f32, f32) {
    match clip_vf {
        None => (value, 1.0),
        Some(c) => {
            let d = value - old_value;
            if d < -c {
                (old_value - c, 0.0)
            } else if d > c {
                (old_value + c, 0.0)
            } else {
                (value, 1.0)
            }
        }
    }
}

/// Normalises `x` in place to mean 0 and unit (Bessel-corrected, as `torch.std`) standard
/// deviation, `(x - mean) / (std + 1e-8)`; a single element is left unchanged (SB3).
pub fn normalize_advantages(x: &mut [f32]) {
    let n = x.len();
    if n < 2 {
        return;
    }
    let mean = x.iter().map(|v| *v as f64).sum::<f64>() / n as f64;
    let var = x.iter().map(|v| (*v as f64 - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let (mean, inv) = (mean as f32, 1.0 / (var.sqrt() as f32 + 1e-8));
    for v in x.iter_mut() {
        *v = (*v - mean) * inv;
    }
}

/// `1 - Var(y_true - y_pred) / Var(y_true)` (SB3 `explained_variance`); NaN when
/// `Var(y_true) = 0`.
pub fn explained_variance(y_pred: &[f32], y_true: &[f32]) -> f64 {
    let n = y_true.len() as f64;
    let var = |it: &mut dyn Iterator<Item = f64>| {
        let v: Vec<f64> = it.collect();
        let m = v.iter().sum::<f64>() / n;
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n
    };
    let vy = var(&mut y_true.iter().map(|v| *v as f64));
    if vy == 0.0 {
        return f64::NAN;
    }
    let vd = var(&mut y_true.iter().zip(y_pred).map(|(t, p)| (*t - *p) as f64));
    1.0 - vd / vy
}

#[cfg(test)]
#[allow(clippy::needless_range_loop, clippy::manual_memcpy)]
mod tests {
    use super::*;

    /// `ln N(x; mu, sigma)` in f64 from the density's definition.
    fn closed_form_log_prob(a: &[f32], m: &[f32], ls: &[f32]) -> f64 {
        // N(x; mu, sigma) = exp(-(x-mu)^2 / (2 sigma^2)) / (sigma sqrt(2 pi))
        let mut expect = 0.0f64;
        for i in 0..a.len() {
            let s = (ls[i] as f64).exp();
            let d = (a[i] - m[i]) as f64;
            expect += (-(d * d) / (2.0 * s * s)).exp().ln() - (s * (2.0 * std::f64::consts::PI).sqrt()).ln();
        }
        expect
    }

    #[test]
    fn log_prob_matches_closed_form() {
        let (a, m, ls) = ([0.3f32, -1.2], [0.1f32, 0.5], [0.2f32, -0.7]);
        let expect = closed_form_log_prob(&a, &m, &ls);
        assert!((gaussian_log_prob(&a, &m, &ls) as f64 - expect).abs() < 1e-5);
    }

    #[test]
    fn log_prob_of_the_noise_is_the_log_prob_of_the_action_it_draws() {
        let (m, ls, z) = ([0.1f32, 0.5, -2.0], [0.2f32, -0.7, -1.5], [0.8f32, -1.9, 0.05]);
        let a: Vec<f32> = (0..3).map(|j| m[j] + ls[j].exp() * z[j]).collect();
        let lp = gaussian_log_prob_of_noise(&z, &ls) as f64;
        assert!((lp - closed_form_log_prob(&a, &m, &ls)).abs() < 1e-5);
        assert!((lp - gaussian_log_prob(&a, &m, &ls) as f64).abs() < 1e-5);
        // At the mean the noise is 0 and the density its peak, 1 / (sigma sqrt(2 pi)).
        let peak = gaussian_log_prob_of_noise(&[0.0], &[0.4]) as f64;
        assert!((peak + 0.4 + 0.5 * (2.0 * std::f64::consts::PI).ln()).abs() < 1e-6);
    }

    #[test]
    fn entropy_matches_closed_form() {
        // H = 0.5 ln(2 pi e sigma^2) per dimension.
        let ls = [0.0f32, 0.4, -1.0];
        let expect: f64 = ls
            .iter()
            .map(|l| 0.5 * (2.0 * std::f64::consts::PI * std::f64::consts::E * (2.0 * *l as f64).exp()).ln())
            .sum();
        assert!((gaussian_entropy(&ls) as f64 - expect).abs() < 1e-5);
    }

    #[test]
    fn clipped_surrogate_hand_cases() {
        // Positive advantage: ratio above 1 + eps is clipped (no gradient).
        assert_eq!(clipped_surrogate(1.5, 2.0, 0.2), (2.4, 0.0));
        // Positive advantage, ratio below 1 - eps: the unclipped term is the minimum.
        assert_eq!(clipped_surrogate(0.5, 2.0, 0.2), (1.0, 2.0));
        // Negative advantage, ratio below 1 - eps: clipped, no gradient.
        let (v, g) = clipped_surrogate(0.5, -1.0, 0.2);
        assert!((v + 0.8).abs() < 1e-6 && g == 0.0);
        // Negative advantage, ratio above 1 + eps: unclipped (pessimistic) term.
        assert_eq!(clipped_surrogate(1.5, -1.0, 0.2), (-1.5, -1.0));
        // Inside the range: identity.
        assert_eq!(clipped_surrogate(1.1, 3.0, 0.2).1, 3.0);
        let l = policy_loss(&[1.5, 0.5], &[2.0, 2.0], 0.2);
        assert!((l + (2.4 + 1.0) / 2.0).abs() < 1e-6);
    }

    #[test]
    fn value_clipping() {
        assert_eq!(clipped_value(2.0, 1.0, None), (2.0, 1.0));
        assert_eq!(clipped_value(2.0, 1.0, Some(0.5)), (1.5, 0.0));
        assert_eq!(clipped_value(0.0, 1.0, Some(0.5)), (0.5, 0.0));
        assert_eq!(clipped_value(1.2, 1.0, Some(0.5)), (1.2, 1.0));
    }

    #[test]
    fn advantage_normalisation_uses_bessel() {
        let mut x = [1.0f32, 2.0, 3.0];
        normalize_advantages(&mut x);
        // mean 2, sample std 1
        assert!((x[0] + 1.0).abs() < 1e-6 && x[1].abs() < 1e-6 && (x[2] - 1.0).abs() < 1e-6);
        let mut one = [5.0f32];
        normalize_advantages(&mut one);
        assert_eq!(one, [5.0]);
    }

    #[test]
    fn explained_variance_cases() {
        assert!((explained_variance(&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0]) - 1.0).abs() < 1e-12);
        assert!(explained_variance(&[0.0, 0.0], &[1.0, 1.0]).is_nan());
        assert!(explained_variance(&[0.0, 0.0, 0.0], &[1.0, 2.0, 3.0]) < 1.0);
    }
}
