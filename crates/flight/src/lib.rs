//! trinav-flight: real flight on a Crazyflie 2.1 and its software-in-the-loop twin.
//!
//! - [`crtp`]: the CRTP packet codec and the firmware's port, channel and type numbers;
//! - [`sim_vehicle`]: the simulated Crazyflie (trinav-sim's dynamics and sensors behind the
//!   firmware's commander and supervisor);
//! - [`server`]: `trinav sitl`, that vehicle served over UDP as a Crazyflie (version
//!   handshake, log and parameter TOCs, log blocks, parameters, setpoints);
//! - [`link`]: the [`VehicleLink`] seam, implemented by [`cf_link::CrazyflieLink`]
//!   (crazyflie-lib: `radio://`, `usb://`, and our `udp://` connection) and by
//!   [`sim_link::InProcessLink`] (the simulator on a virtual clock, for fast tests);
//! - [`flight`]: the flight loop (checks, takeoff, navigate, land) and its safety monitors,
//!   writing a trace in the project's format ([`trace`]).
#![warn(missing_docs)]

pub mod cf_link;
pub mod config;
pub mod crtp;
pub mod flight;
mod flight_loop;
pub mod link;
mod monitor;
mod preflight;
pub mod server;
pub mod sim_link;
pub mod sim_vehicle;
pub mod sitl_config;
pub mod trace;
pub mod uri;

pub use config::FlightConfig;
pub use flight::{fly, EndReason, FlightError, FlightSummary, Mission};
pub use link::{LinkError, LinkStats, Telemetry, VehicleInfo, VehicleLink};
pub use sim_link::InProcessLink;
pub use sim_vehicle::{SimVehicle, VehicleCommand, VehicleReport};
pub use sitl_config::{FaultConfig, SitlConfig};
