//! `QuadrotorConfig`: airframe, motors, aerodynamics, energy and the firmware controller.

use serde::{Deserialize, Serialize};
use trinav_core::error::{check_range, ConfigError};

use super::params as p;
use super::pid::PidGains;

/// The quadrotor model's parameters. `Default` is a Crazyflie 2.1 with Flow deck v2 and
/// Multi-ranger deck (the paper's vehicle) running the stock firmware PID controller.
/// Every field has a serde default, so a TOML table only lists what it changes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct QuadrotorConfig {
    /// Take-off mass (kg; default 0.0309 = 27 g Crazyflie 2.1 + 1.6 g Flow deck + 2.3 g
    /// Multi-ranger deck, Bitcraze).
    pub mass_kg: f64,
    /// Principal inertia `[Ixx, Iyy, Izz]` (kg m^2; default Förster 2015
    /// `[16.57e-6, 16.66e-6, 29.26e-6]`).
    pub inertia_kg_m2: [f64; 3],
    /// Centre of mass to rotor axis (m; default 0.046, X configuration).
    pub arm_length_m: f64,
    /// Rotor thrust constant `T = kf omega^2` (N/(rad/s)^2; default Förster 2015 2.88e-8;
    /// see `params` for why this and not ~2.2e-8).
    pub thrust_coeff: f64,
    /// Reaction torque per unit thrust, `Q = gamma T` (m; default 0.005964552, Förster).
    pub torque_per_thrust_m: f64,
    /// PWM-to-thrust quadratic coefficient `a` in `T = a p^2 + b p`, p = pwm/65535 (N;
    /// default 0.091492681, Förster via firmware).
    pub pwm_to_thrust_a: f64,
    /// PWM-to-thrust linear coefficient `b` (N; default 0.067673604).
    pub pwm_to_thrust_b: f64,
    /// First-order rotor-speed time constant (s; default 0.005).
    pub motor_time_constant_s: f64,
    /// Horizontal rotor-drag coefficient: `Lambda_1 = this * sum(omega_i)` (kg/rad;
    /// default 9.1785e-7, Förster).
    pub rotor_drag_xy: f64,
    /// Vertical rotor-drag coefficient: `Lambda_2 = this * sum(omega_i)` (kg/rad; default
    /// 10.311e-7, Förster).
    pub rotor_drag_z: f64,
    /// Angular damping `kappa = diag(k1, k1, k2)` of Eq. (1) (N m s/rad; default
    /// `[0, 0, 0]`: not identified for the Crazyflie, the rate loop dominates).
    pub angular_damping: [f64; 2],
    /// Gravity (m/s^2; default 9.81).
    pub gravity: f64,
    /// Air density (kg/m^3; default 1.225).
    pub air_density: f64,
    /// Propeller radius (m; default 0.0231348).
    pub prop_radius_m: f64,
    /// Rotor figure of merit (ideal induced / shaft power, 0..1; default 0.45).
    pub figure_of_merit: f64,
    /// Motor and driver efficiency (shaft / electrical power, 0..1; default 0.39).
    pub motor_efficiency: f64,
    /// Electronics base load (W; default 0.5).
    pub base_power_w: f64,
    /// Physics integration rate (Hz; default 1000; a multiple of the attitude rate).
    pub physics_rate_hz: u32,
    /// Firmware controller gains, limits and loop rates.
    pub controller: ControllerConfig,
}

impl Default for QuadrotorConfig {
    fn default() -> Self {
        Self {
            mass_kg: p::MASS_PAPER,
            inertia_kg_m2: p::INERTIA,
            arm_length_m: p::ARM_LENGTH,
            thrust_coeff: p::KF_FORSTER,
            torque_per_thrust_m: p::TORQUE_PER_THRUST,
            pwm_to_thrust_a: p::PWM_TO_THRUST_A,
            pwm_to_thrust_b: p::PWM_TO_THRUST_B,
            motor_time_constant_s: p::MOTOR_TIME_CONSTANT,
            rotor_drag_xy: p::ROTOR_DRAG_XY,
            rotor_drag_z: p::ROTOR_DRAG_Z,
            angular_damping: [0.0, 0.0],
            gravity: p::GRAVITY,
            air_density: p::AIR_DENSITY,
            prop_radius_m: p::PROP_RADIUS,
            figure_of_merit: p::FIGURE_OF_MERIT,
            motor_efficiency: p::MOTOR_EFFICIENCY,
            base_power_w: p::BASE_POWER,
            physics_rate_hz: 1000,
            controller: ControllerConfig::default(),
        }
    }
}

/// The Crazyflie firmware's cascaded PID (`controller_pid.c`), in firmware units.
/// Defaults: `platform_defaults_cf2.h` (Crazyflie 2.x).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerConfig {
    /// Attitude and attitude-rate loop rate (Hz; default 500, `ATTITUDE_RATE`).
    pub attitude_rate_hz: u32,
    /// Position and velocity loop rate (Hz; default 100, `POSITION_RATE`).
    pub position_rate_hz: u32,
    /// Roll rate: PWM per deg/s (default kp 250, ki 500, kd 2.5, i_limit 33.3).
    pub roll_rate: PidGains,
    /// Pitch rate: PWM per deg/s (default as roll rate).
    pub pitch_rate: PidGains,
    /// Yaw rate: PWM per deg/s (default kp 120, ki 16.7, i_limit 166.7).
    pub yaw_rate: PidGains,
    /// Roll angle: deg/s per deg (default kp 6, ki 3, i_limit 20).
    pub roll: PidGains,
    /// Pitch angle: deg/s per deg (default as roll).
    pub pitch: PidGains,
    /// Yaw angle: deg/s per deg (default kp 6, ki 1, kd 0.35, i_limit 360).
    pub yaw: PidGains,
    /// Body-yaw-aligned forward velocity: deg pitch per m/s (default kp 25, ki 1, output
    /// limit 22 = 20 deg x 1.1 overhead).
    pub vel_x: PidGains,
    /// Body-yaw-aligned lateral velocity: deg roll per m/s (default as vel_x).
    pub vel_y: PidGains,
    /// Vertical velocity: thrust/1000 PWM per m/s (default kp 25, ki 15, output limit 32.7675).
    pub vel_z: PidGains,
    /// Altitude: m/s per m (default kp 2, ki 0.5, output limit 1.1 = 1 m/s x 1.1).
    pub pos_z: PidGains,
    /// Roll and pitch command limit (deg; default 20, `PID_VEL_ROLL_MAX`).
    pub rp_limit_deg: f64,
    /// Hover thrust feed-forward (PWM; default 36000, `PID_VEL_THRUST_BASE`).
    pub thrust_base: f64,
    /// Minimum collective thrust (PWM; default 20000, `PID_VEL_THRUST_MIN`).
    pub thrust_min: f64,
}

impl Default for ControllerConfig {
    fn default() -> Self {
        Self {
            attitude_rate_hz: p::ATTITUDE_RATE_HZ,
            position_rate_hz: p::POSITION_RATE_HZ,
            roll_rate: PidGains::new(250.0, 500.0, 2.5).with_i_limit(33.3),
            pitch_rate: PidGains::new(250.0, 500.0, 2.5).with_i_limit(33.3),
            yaw_rate: PidGains::new(120.0, 16.7, 0.0).with_i_limit(166.7),
            roll: PidGains::new(6.0, 3.0, 0.0).with_i_limit(20.0),
            pitch: PidGains::new(6.0, 3.0, 0.0).with_i_limit(20.0),
            yaw: PidGains::new(6.0, 1.0, 0.35).with_i_limit(360.0),
            vel_x: PidGains::new(25.0, 1.0, 0.0).with_output_limit(20.0 * 1.1),
            vel_y: PidGains::new(25.0, 1.0, 0.0).with_output_limit(20.0 * 1.1),
            vel_z: PidGains::new(25.0, 15.0, 0.0).with_output_limit(65535.0 / 2.0 / 1000.0),
            pos_z: PidGains::new(2.0, 0.5, 0.0).with_output_limit(1.0 * 1.1),
            rp_limit_deg: 20.0,
            thrust_base: 36000.0,
            thrust_min: 20000.0,
        }
    }
}

impl ControllerConfig {
    /// Checks gains, limits and rates; errors name the field (prefix `controller.`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (name, g) in [
            ("roll_rate", &self.roll_rate),
            ("pitch_rate", &self.pitch_rate),
            ("yaw_rate", &self.yaw_rate),
            ("roll", &self.roll),
            ("pitch", &self.pitch),
            ("yaw", &self.yaw),
            ("vel_x", &self.vel_x),
            ("vel_y", &self.vel_y),
            ("vel_z", &self.vel_z),
            ("pos_z", &self.pos_z),
        ] {
            g.validate(name)?;
        }
        if self.attitude_rate_hz == 0 || self.attitude_rate_hz > 10_000 {
            return Err(ConfigError::new(
                "attitude_rate_hz",
                format!("{} is outside the allowed range [1, 10000]", self.attitude_rate_hz),
            ));
        }
        if self.position_rate_hz == 0 || !self.attitude_rate_hz.is_multiple_of(self.position_rate_hz) {
            return Err(ConfigError::new(
                "position_rate_hz",
                format!(
                    "{} must be > 0 and divide attitude_rate_hz = {}",
                    self.position_rate_hz, self.attitude_rate_hz
                ),
            ));
        }
        check_range("rp_limit_deg", self.rp_limit_deg, 1.0, 60.0)?;
        check_range("thrust_base", self.thrust_base, 0.0, 65535.0)?;
        check_range("thrust_min", self.thrust_min, 0.0, 65535.0)?;
        Ok(())
    }
}

impl QuadrotorConfig {
    /// Checks every field; the error names the field (nested ones as `controller.vel_x.kp`)
    /// and the allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_range("mass_kg", self.mass_kg, 0.005, 2.0)?;
        for (i, v) in self.inertia_kg_m2.iter().enumerate() {
            check_range(&format!("inertia_kg_m2[{i}]"), *v, 1e-7, 1e-1)?;
        }
        check_range("arm_length_m", self.arm_length_m, 0.01, 1.0)?;
        check_range("thrust_coeff", self.thrust_coeff, 1e-10, 1e-4)?;
        check_range("torque_per_thrust_m", self.torque_per_thrust_m, 1e-4, 0.1)?;
        check_range("pwm_to_thrust_a", self.pwm_to_thrust_a, 0.0, 100.0)?;
        check_range("pwm_to_thrust_b", self.pwm_to_thrust_b, 0.0, 100.0)?;
        check_range("motor_time_constant_s", self.motor_time_constant_s, 1e-4, 0.5)?;
        check_range("rotor_drag_xy", self.rotor_drag_xy, 0.0, 1e-3)?;
        check_range("rotor_drag_z", self.rotor_drag_z, 0.0, 1e-3)?;
        check_range("angular_damping[0]", self.angular_damping[0], 0.0, 1e-2)?;
        check_range("angular_damping[1]", self.angular_damping[1], 0.0, 1e-2)?;
        check_range("gravity", self.gravity, 0.1, 30.0)?;
        check_range("air_density", self.air_density, 0.05, 5.0)?;
        check_range("prop_radius_m", self.prop_radius_m, 0.005, 1.0)?;
        check_range("figure_of_merit", self.figure_of_merit, 0.05, 1.0)?;
        check_range("motor_efficiency", self.motor_efficiency, 0.05, 1.0)?;
        check_range("base_power_w", self.base_power_w, 0.0, 100.0)?;
        self.controller.validate().map_err(|e| e.within("controller"))?;
        let att = self.controller.attitude_rate_hz;
        if self.physics_rate_hz < 500
            || self.physics_rate_hz > 100_000
            || !self.physics_rate_hz.is_multiple_of(att)
        {
            return Err(ConfigError::new(
                "physics_rate_hz",
                format!(
                    "{} must lie in [500, 100000] and be a multiple of controller.attitude_rate_hz = {att}",
                    self.physics_rate_hz
                ),
            ));
        }
        let max_thrust = 4.0 * (self.pwm_to_thrust_a + self.pwm_to_thrust_b);
        let weight = self.mass_kg * self.gravity;
        if max_thrust < 1.2 * weight {
            return Err(ConfigError::new(
                "mass_kg",
                format!(
                    "weight {weight:.4} N needs a thrust-to-weight of at least 1.2, but the motors give \
                     {max_thrust:.4} N at full PWM (pwm_to_thrust_a + pwm_to_thrust_b per motor)"
                ),
            ));
        }
        Ok(())
    }

    /// Per-motor thrust (N) at PWM command `pwm` in [0, 65535].
    #[inline]
    pub fn pwm_to_thrust(&self, pwm: f64) -> f64 {
        let x = (pwm / 65535.0).clamp(0.0, 1.0);
        self.pwm_to_thrust_a * x * x + self.pwm_to_thrust_b * x
    }

    /// PWM command giving per-motor thrust `thrust` (N), clamped to [0, 65535].
    pub fn thrust_to_pwm(&self, thrust: f64) -> f64 {
        let (a, b) = (self.pwm_to_thrust_a, self.pwm_to_thrust_b);
        let x =
            if a > 0.0 { (-b + (b * b + 4.0 * a * thrust.max(0.0)).sqrt()) / (2.0 * a) } else { thrust / b };
        (x * 65535.0).clamp(0.0, 65535.0)
    }

    /// Electrical power (W) in hover at this mass (momentum theory, see `energy`).
    pub fn hover_power_w(&self) -> f64 {
        let t = self.mass_kg * self.gravity / 4.0;
        super::energy::PowerModel::new(self).power_w_from_thrusts(&[t; 4])
    }
}
