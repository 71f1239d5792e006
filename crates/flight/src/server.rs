//! `trinav sitl`: the simulated Crazyflie ([`SimVehicle`]) served over UDP, one CRTP
//! packet per datagram, as CrazySim and the firmware's software-in-the-loop builds do.
//!
//! Enough of the firmware's protocol for crazyflie-lib and cflib to connect and fly:
//! - link service (port 15): echo on channel 0, source on channel 1 (the firmware's
//!   magic string), the null packet answered with a null;
//! - platform (port 13, channel 1): protocol version ([`SitlConfig::protocol_version`]),
//!   firmware version string;
//! - log (port 5): TOC v2 (info and items), block create / append v2, delete, start,
//!   stop, reset; data packets `[block, timestamp (3 bytes, ms), values]` at each block's
//!   period, each variable in the type the client asked for;
//! - parameters (port 2): TOC v2, read, write (read-only ones refuse with EACCES);
//! - memories (port 4): none;
//! - generic setpoints (port 7): hover (type 10, and legacy type 5 with its clockwise
//!   yaw rate), stop; the legacy commander (port 3) with zero thrust is a stop.
//!
//! Request/answer traffic is never dropped (clients do not retry it over UDP; a radio link
//! retransmits it); [`SitlConfig::packet_loss`] drops log data and setpoints, and
//! [`SitlConfig::latency_s`] delays every packet both ways.

use crate::crtp::{self, LogType, Packet, ParamType};
use crate::sim_vehicle::{SimVehicle, VehicleCommand, VehicleReport};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::{BTreeMap, VecDeque};
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Log variables served: (group, name, TOC type).
pub const LOG_VARS: [(&str, &str, LogType); 8] = [
    ("range", "front", LogType::U16),
    ("range", "left", LogType::U16),
    ("range", "right", LogType::U16),
    ("stateEstimate", "x", LogType::F32),
    ("stateEstimate", "y", LogType::F32),
    ("stateEstimate", "z", LogType::F32),
    ("stateEstimate", "yaw", LogType::F32),
    ("pm", "vbat", LogType::F32),
];

/// Parameters served: (group, name, type, read-only).
pub const PARAMS: [(&str, &str, ParamType, bool); 4] = [
    ("deck", "bcMultiranger", ParamType::U8, true),
    ("deck", "bcFlow2", ParamType::U8, true),
    ("commander", "enHighLevel", ParamType::U8, false),
    ("stabilizer", "estimator", ParamType::U8, false),
];

const ENOENT: u8 = 2;
const E2BIG: u8 = 7;
const ENOMEM: u8 = 12;
const EACCES: u8 = 13;
const EEXIST: u8 = 17;
const EINVAL: u8 = 22;
const MAX_BLOCKS: usize = 16;
const MAX_BLOCK_BYTES: usize = 26;

struct LogBlock {
    vars: Vec<(usize, LogType)>,
    period_s: Option<f64>,
    next_s: f64,
}

/// Counters of a server's run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ServerStats {
    /// Datagrams received.
    pub received: u64,
    /// Datagrams sent.
    pub sent: u64,
    /// Datagrams dropped by the loss model or a link-drop fault.
    pub dropped: u64,
    /// Hover setpoints applied.
    pub setpoints: u64,
}

/// What a server did, shared with whoever started it.
#[derive(Debug, Clone, Default)]
pub struct ServerReport {
    /// The vehicle's report.
    pub vehicle: VehicleReport,
    /// Packet counters.
    pub stats: ServerStats,
}

/// The SITL server. [`SitlServer::run`] serves until the stop flag is raised.
pub struct SitlServer {
    socket: UdpSocket,
    vehicle: SimVehicle,
    epoch: Instant,
    client: Option<SocketAddr>,
    blocks: BTreeMap<u8, LogBlock>,
    params: Vec<f64>,
    to_client: VecDeque<(f64, Vec<u8>)>,
    to_vehicle: VecDeque<(f64, Packet)>,
    rng: ChaCha8Rng,
    stats: ServerStats,
    report: Arc<Mutex<ServerReport>>,
}

fn toc_crc<T>(items: &[T], name: impl Fn(&T) -> String) -> u32 {
    let mut bytes = Vec::new();
    for i in items {
        bytes.extend_from_slice(name(i).as_bytes());
        bytes.push(0);
    }
    crtp::crc32(&bytes)
}

impl SitlServer {
    /// Binds `addr` (e.g. `127.0.0.1:19850`; port 0 picks a free one).
    pub fn bind(addr: SocketAddr, vehicle: SimVehicle) -> std::io::Result<Self> {
        let socket = UdpSocket::bind(addr)?;
        socket.set_read_timeout(Some(Duration::from_millis(2)))?;
        let c = vehicle.config();
        let params = vec![c.multiranger as u8 as f64, c.flow_deck as u8 as f64, 0.0, 2.0];
        let seed = c.seed ^ 0x0a11_ce55;
        Ok(Self {
            socket,
            vehicle,
            epoch: Instant::now(),
            client: None,
            blocks: BTreeMap::new(),
            params,
            to_client: VecDeque::new(),
            to_vehicle: VecDeque::new(),
            rng: ChaCha8Rng::seed_from_u64(seed),
            stats: ServerStats::default(),
            report: Arc::new(Mutex::new(ServerReport::default())),
        })
    }

    /// The bound address.
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// A handle on the report, updated as the server runs.
    pub fn report_handle(&self) -> Arc<Mutex<ServerReport>> {
        self.report.clone()
    }

    fn now(&self) -> f64 {
        self.epoch.elapsed().as_secs_f64()
    }

    fn lost(&mut self) -> bool {
        let p = self.vehicle.config().packet_loss;
        p > 0.0 && self.rng.random::<f64>() < p
    }

    /// Serves until `stop` is raised.
    pub fn run(mut self, stop: &AtomicBool) -> std::io::Result<ServerReport> {
        let mut buf = [0u8; 64];
        self.epoch = Instant::now();
        let mut last_report = 0.0;
        while !stop.load(Ordering::Relaxed) {
            loop {
                match self.socket.recv_from(&mut buf) {
                    Ok((n, from)) => {
                        self.stats.received += 1;
                        self.client = Some(from);
                        self.vehicle.advance_to(self.now());
                        if self.vehicle.link_down() {
                            self.stats.dropped += 1;
                            continue;
                        }
                        let Ok(pk) = Packet::decode(&buf[..n]) else { continue };
                        if pk.port == crtp::PORT_SETPOINT_GENERIC && self.lost() {
                            self.stats.dropped += 1;
                            continue;
                        }
                        let due = self.now() + self.vehicle.config().latency_s;
                        self.to_vehicle.push_back((due, pk));
                    }
                    Err(e)
                        if matches!(
                            e.kind(),
                            std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                        ) =>
                    {
                        break
                    }
                    // A client that went away makes Linux report ECONNREFUSED on the next
                    // receive; that is not our error.
                    Err(e) if e.kind() == std::io::ErrorKind::ConnectionRefused => break,
                    Err(e) => return Err(e),
                }
            }
            let now = self.now();
            while let Some((due, _)) = self.to_vehicle.front() {
                if *due > now {
                    break;
                }
                let (due, pk) = self.to_vehicle.pop_front().expect("front exists");
                self.vehicle.advance_to(due);
                self.handle(pk);
            }
            self.vehicle.advance_to(now);
            self.emit_logs(now);
            while let Some((due, _)) = self.to_client.front() {
                if *due > now {
                    break;
                }
                let (_, bytes) = self.to_client.pop_front().expect("front exists");
                if let Some(c) = self.client {
                    if self.vehicle.link_down() {
                        self.stats.dropped += 1;
                    } else if self.socket.send_to(&bytes, c).is_ok() {
                        self.stats.sent += 1;
                    }
                }
            }
            if now - last_report > 0.05 {
                last_report = now;
                self.publish();
            }
        }
        self.publish();
        let r = self.report.lock().map(|r| r.clone()).unwrap_or_default();
        Ok(r)
    }

    fn publish(&self) {
        if let Ok(mut r) = self.report.lock() {
            r.vehicle = self.vehicle.report().clone();
            r.stats = self.stats.clone();
        }
    }

    fn reply(&mut self, port: u8, channel: u8, data: Vec<u8>) {
        let due = self.now() + self.vehicle.config().latency_s;
        if let Ok(b) = Packet::new(port, channel, data).encode() {
            self.to_client.push_back((due, b));
        }
    }

    fn handle(&mut self, pk: Packet) {
        let d = &pk.data;
        match (pk.port, pk.channel) {
            _ if pk.is_null() => self.reply(crtp::PORT_LINK, 3, vec![]),
            (crtp::PORT_LINK, 0) => self.reply(crtp::PORT_LINK, 0, d.clone()),
            // Source: a full packet starting with the firmware's magic string; cflib asks
            // for it before the protocol version.
            (crtp::PORT_LINK, 1) => {
                let mut r = b"Bitcraze Crazyflie".to_vec();
                r.resize(crtp::MAX_PAYLOAD, 0);
                self.reply(crtp::PORT_LINK, 1, r);
            }
            (crtp::PORT_PLATFORM, 1) => self.platform(d),
            (crtp::PORT_LOG, 0) => {
                let names: Vec<String> = LOG_VARS.iter().map(|(g, n, _)| format!("{g}.{n}")).collect();
                let types: Vec<u8> = LOG_VARS.iter().map(|v| v.2 as u8).collect();
                self.toc(crtp::PORT_LOG, d, &names, &types);
            }
            (crtp::PORT_PARAM, 0) => {
                let names: Vec<String> = PARAMS.iter().map(|(g, n, _, _)| format!("{g}.{n}")).collect();
                let types: Vec<u8> = PARAMS.iter().map(|p| p.2.toc_byte(p.3)).collect();
                self.toc(crtp::PORT_PARAM, d, &names, &types);
            }
            (crtp::PORT_LOG, 1) => self.log_control(d),
            (crtp::PORT_PARAM, 1) if d.len() >= 2 => self.param_read(d),
            (crtp::PORT_PARAM, 2) if d.len() >= 2 => self.param_write(d),
            (crtp::PORT_MEMORY, 0) if d.first() == Some(&1) => self.reply(crtp::PORT_MEMORY, 0, vec![1, 0]),
            (crtp::PORT_SETPOINT_GENERIC, 0) => self.setpoint(d),
            (crtp::PORT_COMMANDER, 0) if d.len() == 14 && d[12] == 0 && d[13] == 0 => {
                self.vehicle.command(VehicleCommand::Stop);
            }
            _ => {}
        }
    }

    /// Protocol version, device type name and firmware name.
    fn platform(&mut self, d: &[u8]) {
        match d.first() {
            Some(0) => {
                let v = self.vehicle.config().protocol_version;
                self.reply(crtp::PORT_PLATFORM, 1, vec![0, v]);
            }
            Some(1) => {
                let mut r = vec![1];
                r.extend_from_slice(b"trinav-sitl");
                self.reply(crtp::PORT_PLATFORM, 1, r);
            }
            Some(2) => {
                let mut r = vec![2];
                r.extend_from_slice(b"CF21");
                self.reply(crtp::PORT_PLATFORM, 1, r);
            }
            _ => {}
        }
    }

    /// A parameter's value by id (at least two bytes of id in `d`).
    fn param_read(&mut self, d: &[u8]) {
        let id = u16::from_le_bytes([d[0], d[1]]) as usize;
        let mut r = vec![d[0], d[1]];
        match PARAMS.get(id) {
            Some(p) => {
                r.push(0);
                r.extend(p.2.encode(self.params[id]));
            }
            None => r.push(ENOENT),
        }
        self.reply(crtp::PORT_PARAM, 1, r);
    }

    /// Sets a writable parameter by id; replies with the value kept or an error code.
    fn param_write(&mut self, d: &[u8]) {
        let id = u16::from_le_bytes([d[0], d[1]]) as usize;
        let mut r = vec![d[0], d[1]];
        match PARAMS.get(id) {
            Some(p) if !p.3 => match p.2.decode(&d[2..]) {
                Some(v) => {
                    self.params[id] = v;
                    r.extend(p.2.encode(v));
                }
                None => r.push(EINVAL),
            },
            Some(_) => r.push(EACCES),
            None => r.push(ENOENT),
        }
        self.reply(crtp::PORT_PARAM, 2, r);
    }

    /// A generic setpoint: stop, or hover (the legacy hover's yaw rate is clockwise).
    fn setpoint(&mut self, d: &[u8]) {
        let f = |i: usize| -> Option<f64> {
            d.get(1 + 4 * i..5 + 4 * i).map(|b| f32::from_le_bytes(b.try_into().expect("4 bytes")) as f64)
        };
        match d.first() {
            Some(&crtp::SETPOINT_STOP) => self.vehicle.command(VehicleCommand::Stop),
            Some(&t @ (crtp::SETPOINT_HOVER | crtp::SETPOINT_HOVER_LEGACY)) if d.len() == 17 => {
                let (vx, vy, r, z) =
                    (f(0).unwrap_or(0.0), f(1).unwrap_or(0.0), f(2).unwrap_or(0.0), f(3).unwrap_or(0.0));
                let yaw_rate_deg_s = if t == crtp::SETPOINT_HOVER_LEGACY { -r } else { r };
                self.stats.setpoints += 1;
                self.vehicle.command(VehicleCommand::Hover { vx, vy, yaw_rate_deg_s, z });
            }
            _ => {}
        }
    }

    fn toc(&mut self, port: u8, d: &[u8], names: &[String], types: &[u8]) {
        match d.first() {
            Some(&crtp::TOC_GET_INFO_V2) => {
                let crc = toc_crc(names, |n| n.clone());
                let mut r = vec![crtp::TOC_GET_INFO_V2];
                r.extend_from_slice(&(names.len() as u16).to_le_bytes());
                r.extend_from_slice(&crc.to_le_bytes());
                r.extend_from_slice(&[MAX_BLOCKS as u8, 128]);
                self.reply(port, 0, r);
            }
            Some(&crtp::TOC_GET_ITEM_V2) if d.len() >= 3 => {
                let id = u16::from_le_bytes([d[1], d[2]]) as usize;
                if let Some(name) = names.get(id) {
                    let (g, n) = name.split_once('.').expect("group.name");
                    let mut r = vec![crtp::TOC_GET_ITEM_V2, d[1], d[2], types[id]];
                    r.extend_from_slice(g.as_bytes());
                    r.push(0);
                    r.extend_from_slice(n.as_bytes());
                    r.push(0);
                    self.reply(port, 0, r);
                }
            }
            _ => {}
        }
    }

    fn log_control(&mut self, d: &[u8]) {
        let Some(&cmd) = d.first() else { return };
        let id = d.get(1).copied().unwrap_or(0);
        let code = match cmd {
            6 | 7 => {
                // create / append v2: [cmd, block, (type, id lo, id hi)*]
                if cmd == 6 && self.blocks.contains_key(&id) {
                    EEXIST
                } else if cmd == 6 && self.blocks.len() >= MAX_BLOCKS {
                    ENOMEM
                } else if cmd == 7 && !self.blocks.contains_key(&id) {
                    ENOENT
                } else {
                    let mut vars = Vec::new();
                    let mut bad = None;
                    for op in d[2..].chunks(3) {
                        let var = op.get(1..3).map(|b| u16::from_le_bytes([b[0], b[1]]) as usize);
                        match (LogType::from_nibble(op[0]), var) {
                            (Some(t), Some(v)) if v < LOG_VARS.len() => vars.push((v, t)),
                            _ => bad = Some(ENOENT),
                        }
                    }
                    let block = self.blocks.entry(id).or_insert(LogBlock {
                        vars: Vec::new(),
                        period_s: None,
                        next_s: 0.0,
                    });
                    let bytes: usize = block.vars.iter().chain(vars.iter()).map(|(_, t)| t.size()).sum();
                    match bad {
                        Some(e) => e,
                        None if bytes > MAX_BLOCK_BYTES => E2BIG,
                        None => {
                            block.vars.extend(vars);
                            0
                        }
                    }
                }
            }
            2 => {
                if self.blocks.remove(&id).is_some() {
                    0
                } else {
                    ENOENT
                }
            }
            3 => {
                let now = self.now();
                match (self.blocks.get_mut(&id), d.get(2)) {
                    (Some(b), Some(&p)) if p > 0 => {
                        b.period_s = Some(p as f64 * 0.01);
                        b.next_s = now;
                        0
                    }
                    (Some(_), _) => EINVAL,
                    (None, _) => ENOENT,
                }
            }
            4 => match self.blocks.get_mut(&id) {
                Some(b) => {
                    b.period_s = None;
                    0
                }
                None => ENOENT,
            },
            5 => {
                self.blocks.clear();
                self.reply(crtp::PORT_LOG, 1, vec![5, 0, 0]);
                return;
            }
            _ => return,
        };
        self.reply(crtp::PORT_LOG, 1, vec![cmd, id, code]);
    }

    fn emit_logs(&mut self, now: f64) {
        let state = self.vehicle.state_estimate();
        let ranges = self.vehicle.range_sample();
        let ranges_on = self.vehicle.ranges_logging();
        let values = [
            ranges.mm[0] as f64,
            ranges.mm[1] as f64,
            ranges.mm[2] as f64,
            state.x,
            state.y,
            state.z,
            state.yaw_deg,
            state.vbat,
        ];
        let ts = state.timestamp_ms.to_le_bytes();
        let mut out = Vec::new();
        for (&id, b) in self.blocks.iter_mut() {
            let Some(p) = b.period_s else { continue };
            if now + 1e-9 < b.next_s {
                continue;
            }
            while b.next_s <= now {
                b.next_s += p;
            }
            if !ranges_on && b.vars.iter().any(|(v, _)| *v < 3) {
                continue;
            }
            let mut data = vec![id, ts[0], ts[1], ts[2]];
            for &(v, t) in &b.vars {
                t.push(values[v], &mut data);
            }
            out.push(data);
        }
        for data in out {
            if self.lost() {
                self.stats.dropped += 1;
                continue;
            }
            self.reply(crtp::PORT_LOG, 2, data);
        }
    }
}

/// Starts a server on `addr` in a thread; returns its address, its report and a stop flag
/// that ends it (the thread joins on [`SitlHandle::stop`]).
pub fn spawn(addr: SocketAddr, vehicle: SimVehicle) -> std::io::Result<SitlHandle> {
    let server = SitlServer::bind(addr, vehicle)?;
    let addr = server.local_addr()?;
    let report = server.report_handle();
    let stop = Arc::new(AtomicBool::new(false));
    let s2 = stop.clone();
    let thread = std::thread::spawn(move || server.run(&s2));
    Ok(SitlHandle { addr, report, stop, thread: Some(thread) })
}

/// A server running in a thread.
pub struct SitlHandle {
    /// Where it listens.
    pub addr: SocketAddr,
    report: Arc<Mutex<ServerReport>>,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<std::io::Result<ServerReport>>>,
}

impl SitlHandle {
    /// The report so far.
    pub fn report(&self) -> ServerReport {
        self.report.lock().map(|r| r.clone()).unwrap_or_default()
    }

    /// Stops the server and returns its final report.
    pub fn stop(mut self) -> std::io::Result<ServerReport> {
        self.stop.store(true, Ordering::Relaxed);
        match self.thread.take().map(|t| t.join()) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(std::io::Error::other("the SITL server thread panicked")),
            None => Ok(self.report()),
        }
    }
}

impl Drop for SitlHandle {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
