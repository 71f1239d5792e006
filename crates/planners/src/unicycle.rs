//! The constant-speed unicycle with a first-order yaw-rate response, shared by the
//! planners' internal models (SPEC section 3, `kinematic`).
//!
//! Over one control period `dt` with command `c` held and yaw rate `r0` at its start, the
//! yaw rate follows `r(s) = c + (r0 - c) e^{-s/tau}`, so (exactly)
//! `r(dt) = a r0 + (1 - a) c` with `a = e^{-dt/tau}` and the yaw change is
//! `dt c + (r0 - c) tau (1 - a)`. With `tau = 0` the response is instantaneous (`a = 0`).
//! Position is advanced with the mid-step heading (second-order accurate).

/// Planar state of the internal model.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct UnicycleState {
    /// World x (m).
    pub x: f64,
    /// World y (m).
    pub y: f64,
    /// Yaw (rad, unwrapped inside a rollout).
    pub yaw: f64,
    /// Actual yaw rate (rad/s).
    pub r: f64,
}

/// Discrete yaw-rate response of the first-order lag.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct YawLag {
    /// Rate carried over from the previous step: `r(dt) = a r0 + (1 - a) c`.
    pub a: f64,
    /// `tau (1 - a)` (s): yaw change is `(dt - k) c + k r0`.
    pub k: f64,
}

impl YawLag {
    /// Lag for time constant `tau` (s, 0 = instantaneous) and period `dt` (s).
    pub fn new(tau: f64, dt: f64) -> Self {
        if tau <= 0.0 {
            Self { a: 0.0, k: 0.0 }
        } else {
            let a = (-dt / tau).exp();
            Self { a, k: tau * (1.0 - a) }
        }
    }

    /// The yaw rate one period after rate `r0` with command `c` held: `a r0 + (1 - a) c`.
    pub fn rate_after(&self, r0: f64, c: f64) -> f64 {
        self.a * r0 + (1.0 - self.a) * c
    }
}

impl UnicycleState {
    /// Advances one period `dt` with yaw-rate command `c` at forward speed `v`.
    pub fn step(&mut self, c: f64, v: f64, dt: f64, lag: YawLag) {
        let dyaw = (dt - lag.k) * c + lag.k * self.r;
        let m = self.yaw + 0.5 * dyaw;
        let (s, co) = m.sin_cos();
        self.x += v * dt * co;
        self.y += v * dt * s;
        self.yaw += dyaw;
        self.r = lag.rate_after(self.r, c);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn instantaneous_turn_traces_a_circle() {
        // r = 1 rad/s at 0.5 m/s: radius 0.5 m; after pi seconds the vehicle is at (0, 1).
        let mut s = UnicycleState::default();
        let lag = YawLag::new(0.0, 0.01);
        for _ in 0..(std::f64::consts::PI / 0.01).round() as usize {
            s.step(1.0, 0.5, 0.01, lag);
        }
        assert!(s.x.abs() < 1e-3 && (s.y - 1.0).abs() < 1e-3, "{s:?}");
    }

    #[test]
    fn lag_matches_the_closed_form() {
        let tau = 0.2;
        let lag = YawLag::new(tau, 0.1);
        let mut s = UnicycleState::default();
        s.step(1.0, 0.0, 0.1, lag);
        let want_r = 1.0 - (-0.5f64).exp();
        let want_yaw = 0.1 - tau * (1.0 - (-0.5f64).exp());
        assert!((s.r - want_r).abs() < 1e-12 && (s.yaw - want_yaw).abs() < 1e-12);
    }
}
