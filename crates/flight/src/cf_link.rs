//! The vehicle link over Bitcraze's crazyflie-lib: `radio://` and `usb://` through
//! crazyflie-link, and `udp://` through [`UdpConnection`], our implementation of
//! crazyflie-link's public connection trait (one CRTP packet per datagram, as cflib's UDP
//! driver, CrazySim and the firmware's SITL builds use). crazyflie-lib is async (Tokio);
//! this link owns a small runtime and offers the synchronous [`VehicleLink`].
//!
//! Telemetry is two log blocks at 100 ms: `range.front/left/right`, and
//! `stateEstimate.x/y/z/yaw` + `pm.vbat`. Commands are `setpoint_hover` (generic setpoint
//! type 10: yaw rate in deg/s, counter-clockwise positive) and `setpoint_stop`.

use crate::link::{LinkError, LinkStats, Telemetry, VehicleInfo, VehicleLink};
use crate::sim_vehicle::{RangeSample, StateEstimate, VehicleCommand};
use crate::uri::LinkUri;
use crazyflie_lib::subsystems::log::LogPeriod;
use crazyflie_lib::{Crazyflie, NoTocCache};
use crazyflie_link::{Connection, ConnectionStatus, ConnectionTrait, Packet};
use std::net::SocketAddr;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// `udp://` for crazyflie-link: a connected UDP socket, one CRTP packet per datagram.
pub struct UdpConnection {
    socket: tokio::net::UdpSocket,
    closed: tokio::sync::Notify,
}

impl UdpConnection {
    /// Binds an ephemeral local port and connects it to `addr`.
    pub async fn connect(addr: SocketAddr) -> std::io::Result<Self> {
        let local: SocketAddr = if addr.is_ipv4() { "0.0.0.0:0" } else { "[::]:0" }.parse().expect("literal");
        let socket = tokio::net::UdpSocket::bind(local).await?;
        socket.connect(addr).await?;
        Ok(Self { socket, closed: tokio::sync::Notify::new() })
    }
}

#[async_trait::async_trait]
impl ConnectionTrait for UdpConnection {
    async fn wait_close(&self) -> String {
        self.closed.notified().await;
        "closed".into()
    }

    async fn close(&self) {
        self.closed.notify_waiters();
    }

    async fn status(&self) -> ConnectionStatus {
        ConnectionStatus::Connected
    }

    async fn wait_disconnect(&self) {
        self.closed.notified().await;
    }

    async fn send_packet(&self, packet: Packet) -> crazyflie_link::error::Result<()> {
        let mut b = Vec::with_capacity(1 + packet.get_data().len());
        // The link bits (3-2) set, as the firmware's own packets have them.
        b.push(packet.get_header() | 0x0c);
        b.extend_from_slice(packet.get_data());
        // A datagram the kernel refuses (ICMP port unreachable while nobody listens) is a
        // lost packet, as over a radio; the watchdogs see the silence.
        let _ = self.socket.send(&b).await;
        Ok(())
    }

    async fn recv_packet(&self) -> crazyflie_link::error::Result<Packet> {
        let mut buf = [0u8; 64];
        loop {
            match self.socket.recv(&mut buf).await {
                Ok(n) if (1..=31).contains(&n) => {
                    let h = buf[0];
                    return Ok(Packet::new(h >> 4, h & 0x03, buf[1..n].to_vec()));
                }
                Ok(_) => continue,
                // ECONNREFUSED from an earlier send: nobody is listening yet.
                Err(_) => tokio::time::sleep(Duration::from_millis(5)).await,
            }
        }
    }

    async fn link_statistics(&self) -> Option<crazyflie_link::RadioLinkStatistics> {
        None
    }
}

#[derive(Default)]
struct Shared {
    state: Option<StateEstimate>,
    ranges: Option<RangeSample>,
    state_samples: u64,
    range_samples: u64,
    lost: Option<String>,
}

/// A Crazyflie connected through crazyflie-lib.
pub struct CrazyflieLink {
    rt: tokio::runtime::Runtime,
    cf: Arc<Crazyflie>,
    uri: String,
    info: VehicleInfo,
    epoch: Instant,
    shared: Arc<Mutex<Shared>>,
    commands_sent: u64,
}

fn lib_err(uri: &str, e: crazyflie_lib::Error) -> LinkError {
    match e {
        crazyflie_lib::Error::ProtocolVersionNotSupported { min_supported, max_supported, found } => LinkError::Other(format!(
            "{uri}: the firmware speaks CRTP protocol version {found}; crazyflie-lib (and so trinav fly) needs \
             {min_supported} to {max_supported} (crazyflie-firmware 2026.04 or newer): update the firmware"
        )),
        crazyflie_lib::Error::Disconnected => LinkError::Lost(format!("{uri}: disconnected")),
        e => LinkError::Other(format!("{uri}: {e:?}")),
    }
}

impl CrazyflieLink {
    /// Connects (version handshake, TOCs), reads the deck parameters and starts the two log
    /// blocks. `timeout` bounds the whole connection.
    pub fn connect(uri: &LinkUri, text: &str, timeout: Duration) -> Result<Self, LinkError> {
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .map_err(|e| LinkError::Other(format!("cannot start the async runtime: {e}")))?;
        let uri_s = text.to_string();
        let shared = Arc::new(Mutex::new(Shared::default()));
        let sh = shared.clone();
        let (cf, info) = rt.block_on(async move {
            let conn = match uri {
                LinkUri::Udp(addr) => Connection::new(Box::new(
                    UdpConnection::connect(*addr).await.map_err(|e| LinkError::Other(format!("{uri_s}: {e}")))?,
                )),
                LinkUri::Radio(s) | LinkUri::Usb(s) => open_usb_link(s).await?,
            };
            let cf = tokio::time::timeout(timeout, Crazyflie::connect_from_link(conn, NoTocCache))
                .await
                .map_err(|_| {
                    LinkError::Other(format!(
                        "{uri_s}: no answer within {:.1} s: is the vehicle on (or trinav sitl / CrazySim running) \
                         at this address, channel and data rate?",
                        timeout.as_secs_f64()
                    ))
                })?
                .map_err(|e| lib_err(&uri_s, e))?;
            let cf = Arc::new(cf);
            let protocol_version = cf.platform.protocol_version().await.map_err(|e| lib_err(&uri_s, e))?;
            let deck = |name: &'static str| {
                let cf = cf.clone();
                async move { cf.param.get::<u8>(name).await.map(|v| v == 1).unwrap_or(false) }
            };
            let info = VehicleInfo {
                protocol_version,
                multiranger: deck("deck.bcMultiranger").await,
                flow_deck: deck("deck.bcFlow2").await,
            };
            if info.multiranger && info.flow_deck {
                start_logs(&cf, &sh).await.map_err(|e| lib_err(&uri_s, e))?;
            }
            let cfw = cf.clone();
            let shw = sh.clone();
            tokio::spawn(async move {
                let why = cfw.wait_disconnect().await;
                if let Ok(mut s) = shw.lock() {
                    s.lost.get_or_insert(why);
                }
            });
            Ok::<_, LinkError>((cf, info))
        })?;
        Ok(Self { rt, cf, uri: text.to_string(), info, epoch: Instant::now(), shared, commands_sent: 0 })
    }
}

/// Opens a Crazyradio or USB link. crazyflie-link panics inside its USB layer when there
/// is no USB subsystem at all (a container, no /dev/bus/usb), so the opening runs in its
/// own task and a panic there becomes an error.
async fn open_usb_link(uri: &str) -> Result<Connection, LinkError> {
    let hint = "is the Crazyradio (or the USB cable) plugged in, and the Bitcraze udev rule installed?";
    if cfg!(target_os = "linux") && !std::path::Path::new("/dev/bus/usb").exists() {
        return Err(LinkError::Other(format!(
            "{uri}: no USB devices are visible (/dev/bus/usb is missing): {hint}"
        )));
    }
    let u = uri.to_string();
    match tokio::spawn(async move { crazyflie_link::LinkContext::new().open_link(&u).await }).await {
        Ok(Ok(c)) => Ok(c),
        Ok(Err(e)) => Err(LinkError::Other(format!("{uri}: cannot open the link ({e}): {hint}"))),
        Err(_) => {
            Err(LinkError::Other(format!("{uri}: the USB layer failed while opening the link: {hint}")))
        }
    }
}

async fn start_logs(cf: &Arc<Crazyflie>, shared: &Arc<Mutex<Shared>>) -> crazyflie_lib::Result<()> {
    let period = || LogPeriod::from_millis(100);
    let mut ranges = cf.log.create_block().await?;
    for v in ["range.front", "range.left", "range.right"] {
        ranges.add_variable(v).await?;
    }
    let ranges = ranges.start(period()?).await?;
    let mut state = cf.log.create_block().await?;
    for v in ["stateEstimate.x", "stateEstimate.y", "stateEstimate.z", "stateEstimate.yaw", "pm.vbat"] {
        state.add_variable(v).await?;
    }
    let state = state.start(period()?).await?;
    let sh = shared.clone();
    tokio::spawn(async move {
        loop {
            match ranges.next().await {
                Ok(d) => {
                    let g = |k: &str| {
                        d.data.get(k).map_or(crate::crtp::RANGE_NO_RETURN_MM as f64, |v| v.to_f64_lossy())
                    };
                    let mm = [g("range.front"), g("range.left"), g("range.right")]
                        .map(|v| v.clamp(0.0, 65535.0) as u16);
                    if let Ok(mut s) = sh.lock() {
                        s.ranges = Some(RangeSample { timestamp_ms: d.timestamp, mm });
                        s.range_samples += 1;
                    }
                }
                Err(e) => {
                    if let Ok(mut s) = sh.lock() {
                        s.lost.get_or_insert(format!("range log stream ended: {e:?}"));
                    }
                    return;
                }
            }
        }
    });
    let sh = shared.clone();
    tokio::spawn(async move {
        loop {
            match state.next().await {
                Ok(d) => {
                    let g = |k: &str| d.data.get(k).map_or(f64::NAN, |v| v.to_f64_lossy());
                    let e = StateEstimate {
                        timestamp_ms: d.timestamp,
                        x: g("stateEstimate.x"),
                        y: g("stateEstimate.y"),
                        z: g("stateEstimate.z"),
                        yaw_deg: g("stateEstimate.yaw"),
                        vbat: g("pm.vbat"),
                    };
                    if let Ok(mut s) = sh.lock() {
                        s.state = Some(e);
                        s.state_samples += 1;
                    }
                }
                Err(e) => {
                    if let Ok(mut s) = sh.lock() {
                        s.lost.get_or_insert(format!("state log stream ended: {e:?}"));
                    }
                    return;
                }
            }
        }
    });
    Ok(())
}

impl VehicleLink for CrazyflieLink {
    fn describe(&self) -> String {
        self.uri.clone()
    }

    fn info(&self) -> VehicleInfo {
        self.info.clone()
    }

    fn now(&self) -> f64 {
        self.epoch.elapsed().as_secs_f64()
    }

    fn wait_until(&mut self, t: f64) {
        let dt = t - self.now();
        if dt > 0.0 {
            std::thread::sleep(Duration::from_secs_f64(dt));
        }
    }

    fn poll(&mut self) -> Result<Telemetry, LinkError> {
        let mut s = self.shared.lock().map_err(|_| LinkError::Other("telemetry lock poisoned".into()))?;
        if let Some(why) = &s.lost {
            return Err(LinkError::Lost(why.clone()));
        }
        Ok(Telemetry { state: s.state.take(), ranges: s.ranges.take() })
    }

    fn send(&mut self, cmd: VehicleCommand) -> Result<(), LinkError> {
        self.commands_sent += 1;
        let cf = self.cf.clone();
        let r = self.rt.block_on(async move {
            match cmd {
                VehicleCommand::Hover { vx, vy, yaw_rate_deg_s, z } => {
                    cf.commander.setpoint_hover(vx as f32, vy as f32, yaw_rate_deg_s as f32, z as f32).await
                }
                VehicleCommand::Stop => cf.commander.setpoint_stop().await,
            }
        });
        r.map_err(|e| lib_err(&self.uri, e))
    }

    fn stats(&self) -> LinkStats {
        let s = self.shared.lock();
        let (state_samples, range_samples) = s.map(|s| (s.state_samples, s.range_samples)).unwrap_or((0, 0));
        LinkStats { commands_sent: self.commands_sent, state_samples, range_samples, link_quality: None }
    }
}

impl Drop for CrazyflieLink {
    fn drop(&mut self) {
        let cf = self.cf.clone();
        self.rt.block_on(async move {
            let _ = tokio::time::timeout(Duration::from_secs(1), cf.disconnect()).await;
        });
    }
}
