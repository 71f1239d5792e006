//! The vehicle link run in-process against [`SimVehicle`] on a virtual clock: the same
//! log periods, latency, packet loss and scheduled faults as `trinav sitl`, without a
//! network or real time, so flights in tests are fast and deterministic.

use crate::link::{LinkError, LinkStats, Telemetry, VehicleInfo, VehicleLink};
use crate::sim_vehicle::{SimVehicle, VehicleCommand, TICK_S};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Period of both log blocks (s), as `trinav fly` requests them.
pub const LOG_PERIOD_S: f64 = 0.1;

/// In-process link; the clock starts at 0 and advances only in [`VehicleLink::wait_until`].
pub struct InProcessLink {
    vehicle: SimVehicle,
    now: f64,
    to_host: VecDeque<(f64, Telemetry)>,
    to_vehicle: VecDeque<(f64, VehicleCommand)>,
    next_log: f64,
    rng: ChaCha8Rng,
    stats: LinkStats,
    stop_at: Option<(f64, Arc<AtomicBool>)>,
}

impl InProcessLink {
    /// Connects to `vehicle`.
    pub fn new(vehicle: SimVehicle) -> Self {
        let seed = vehicle.config().seed ^ 0x5eed_1177;
        Self {
            vehicle,
            now: 0.0,
            to_host: VecDeque::new(),
            to_vehicle: VecDeque::new(),
            next_log: 0.0,
            rng: ChaCha8Rng::seed_from_u64(seed),
            stats: LinkStats::default(),
            stop_at: None,
        }
    }

    /// Raises `flag` when the clock reaches `t` (as Ctrl-C would).
    pub fn raise_at(&mut self, t: f64, flag: Arc<AtomicBool>) {
        self.stop_at = Some((t, flag));
    }

    /// The simulated vehicle.
    pub fn vehicle(&self) -> &SimVehicle {
        &self.vehicle
    }

    /// Keeps simulating with no commands (e.g. to let the supervisor act).
    pub fn idle_until(&mut self, t: f64) {
        self.wait_until(t);
    }

    fn lost(&mut self) -> bool {
        let p = self.vehicle.config().packet_loss;
        p > 0.0 && self.rng.random::<f64>() < p
    }

    fn tick_to(&mut self, tau: f64) {
        while let Some(&(due, cmd)) = self.to_vehicle.front() {
            if due > tau + 1e-9 {
                break;
            }
            self.vehicle.advance_to(due);
            self.vehicle.command(cmd);
            self.to_vehicle.pop_front();
        }
        self.vehicle.advance_to(tau);
        if tau + 1e-9 >= self.next_log {
            self.next_log += LOG_PERIOD_S;
            if !self.vehicle.link_down() {
                let latency = self.vehicle.config().latency_s;
                let mut tel = Telemetry::default();
                if !self.lost() {
                    tel.state = Some(self.vehicle.state_estimate());
                }
                if self.vehicle.ranges_logging() && !self.lost() {
                    tel.ranges = Some(self.vehicle.range_sample());
                }
                self.to_host.push_back((tau + latency, tel));
            }
        }
    }
}

impl VehicleLink for InProcessLink {
    fn describe(&self) -> String {
        "in-process simulator".into()
    }

    fn info(&self) -> VehicleInfo {
        let c = self.vehicle.config();
        VehicleInfo {
            protocol_version: c.protocol_version,
            multiranger: c.multiranger,
            flow_deck: c.flow_deck,
        }
    }

    fn now(&self) -> f64 {
        self.now
    }

    fn wait_until(&mut self, t: f64) {
        while self.now + 1e-9 < t {
            let tau = (self.now + TICK_S).min(t);
            self.tick_to(tau);
            self.now = tau;
            if let Some((at, flag)) = &self.stop_at {
                if self.now >= *at {
                    flag.store(true, Ordering::Relaxed);
                }
            }
        }
    }

    fn poll(&mut self) -> Result<Telemetry, LinkError> {
        let mut out = Telemetry::default();
        while let Some(&(due, tel)) = self.to_host.front() {
            if due > self.now + 1e-9 {
                break;
            }
            if tel.state.is_some() {
                self.stats.state_samples += 1;
                out.state = tel.state;
            }
            if tel.ranges.is_some() {
                self.stats.range_samples += 1;
                out.ranges = tel.ranges;
            }
            self.to_host.pop_front();
        }
        Ok(out)
    }

    fn send(&mut self, cmd: VehicleCommand) -> Result<(), LinkError> {
        self.stats.commands_sent += 1;
        if self.vehicle.link_down() || self.lost() {
            return Ok(()); // gone, as over a real link: the sender cannot tell
        }
        let due = self.now + self.vehicle.config().latency_s;
        self.to_vehicle.push_back((due, cmd));
        Ok(())
    }

    fn stats(&self) -> LinkStats {
        self.stats
    }
}
