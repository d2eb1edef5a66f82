//! The running NMEA outputs: the tick loop's sink, the task that encodes and sends each
//! frame, and the handle the HTTP API and the server use to add, list and remove
//! outputs.
//!
//! The sink hands frames to the task over a short queue and never waits: when the task
//! is behind, the frame is refused (the loop counts it) and the next one is sent
//! instead — live sensor data, where a late sentence is worth less than a loop that
//! keeps time.

use std::collections::{BTreeMap, HashMap};
use std::sync::{Arc, Mutex};

use client_proto::{NmeaOutput, NmeaOutputSpec};
use tokio::sync::mpsc;
use tokio::task::JoinHandle;

use super::encoder::{Encoder, Hull, Lookup};
use super::identity::{IdentityBook, ShipIdentity};
use super::plan::{Plan, PlanError};
use super::transport::{datagrams, TcpOut, UdpOut};
use crate::sim::frame::{FrameSink, TickFrame};

/// Frames queued for the encoding task.
const FRAME_QUEUE: usize = 8;

/// Why an output could not be added.
#[derive(Debug, Clone, PartialEq)]
pub struct AddError {
    /// `invalid_field`, `not_loopback`, `unknown_ship` or `address_in_use`.
    pub code: &'static str,
    pub field: String,
    pub message: String,
}

impl From<PlanError> for AddError {
    fn from(e: PlanError) -> Self {
        AddError {
            code: e.code,
            field: e.field,
            message: e.message,
        }
    }
}

impl std::fmt::Display for AddError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}

struct Output {
    id: String,
    encoder: Encoder,
    udp: Option<UdpOut>,
    tcp: Option<TcpOut>,
    sent: u64,
}

impl Output {
    fn describe(&self, epoch: Option<i64>) -> NmeaOutput {
        let p = self.encoder.plan();
        NmeaOutput {
            id: self.id.clone(),
            ship: p.ship.clone(),
            udp: p.udp.map(|a| a.to_string()),
            tcp_listen: self.tcp.as_ref().map(|t| t.local_addr().to_string()),
            sentences: p
                .sentences
                .iter()
                .map(|s| s.formatter().to_owned())
                .collect(),
            talkers: p
                .talkers
                .iter()
                .map(|(s, t)| (s.formatter().to_owned(), t.clone()))
                .collect(),
            gnss_hz: p.rates_hz[0],
            heading_hz: p.rates_hz[1],
            other_hz: p.rates_hz[2],
            ais: p.ais,
            ais_range_nm: p.ais_range_m / 1852.0,
            ais_interval_s: p.ais_interval_s,
            allow_remote: p.allow_remote,
            tcp_clients: self.tcp.as_ref().map_or(0, TcpOut::client_count),
            tcp_clients_dropped: self.tcp.as_ref().map_or(0, TcpOut::dropped),
            sentences_sent: self.sent,
            utc_at_sim_zero_unix_ms: epoch,
        }
    }
}

#[derive(Default)]
struct Outputs {
    by_id: BTreeMap<u64, Output>,
    next_id: u64,
    /// UTC (Unix ms) of simulated time 0: the first frame's wall time less its sim time.
    epoch_ms: Option<i64>,
}

struct Shared {
    outputs: Mutex<Outputs>,
    identities: Arc<IdentityBook>,
    hulls: HashMap<String, Hull>,
}

impl Lookup for Shared {
    fn identity(&self, ship_id: &str) -> ShipIdentity {
        self.identities.get(ship_id)
    }
    fn hull(&self, model: &str) -> Option<Hull> {
        self.hulls.get(model).copied()
    }
}

/// The lookup for one frame: the shared identities and hulls, and the frame's chart for
/// the echo sounder.
struct FrameLookup<'a> {
    shared: &'a Shared,
    chart: Option<&'a crate::chart::Chart>,
}

impl Lookup for FrameLookup<'_> {
    fn identity(&self, ship_id: &str) -> ShipIdentity {
        self.shared.identity(ship_id)
    }
    fn hull(&self, model: &str) -> Option<Hull> {
        self.shared.hull(model)
    }
    fn charted_depth_m(&self, north_m: f64, east_m: f64) -> Option<f64> {
        match self.chart?.index.depth_at([north_m, east_m]) {
            crate::chart::Depth::Charted(d) => Some(d),
            _ => None,
        }
    }
}

/// The NMEA outputs of a server (cheap to clone).
#[derive(Clone)]
pub struct NmeaHandle {
    shared: Arc<Shared>,
    task: Arc<Mutex<Option<JoinHandle<()>>>>,
}

/// The tick loop's side.
pub struct NmeaSink {
    frames: mpsc::Sender<Arc<TickFrame>>,
}

impl FrameSink for NmeaSink {
    fn name(&self) -> &str {
        "nmea"
    }

    fn offer(&mut self, frame: Arc<TickFrame>) -> bool {
        self.frames.try_send(frame).is_ok()
    }
}

/// Starts the encoding task (outputs are added afterwards); `hulls` by model id.
pub fn start(
    identities: Arc<IdentityBook>,
    hulls: HashMap<String, Hull>,
) -> (NmeaSink, NmeaHandle) {
    let shared = Arc::new(Shared {
        outputs: Mutex::default(),
        identities,
        hulls,
    });
    let (frames, mut rx) = mpsc::channel::<Arc<TickFrame>>(FRAME_QUEUE);
    let worker = shared.clone();
    let task = tokio::spawn(async move {
        while let Some(frame) = rx.recv().await {
            worker.send(&frame);
            if frame.last {
                break;
            }
        }
    });
    (
        NmeaSink { frames },
        NmeaHandle {
            shared,
            task: Arc::new(Mutex::new(Some(task))),
        },
    )
}

impl Shared {
    fn send(&self, frame: &TickFrame) {
        let mut outputs = self.outputs.lock().unwrap_or_else(|e| e.into_inner());
        let epoch = *outputs.epoch_ms.get_or_insert_with(|| {
            frame.wall_time_unix_ms as i64 - libm::round(frame.sim_time_s * 1000.0) as i64
        });
        let utc_ms = epoch + libm::round(frame.sim_time_s * 1000.0) as i64;
        let lookup = FrameLookup {
            shared: self,
            chart: frame.chart.as_deref(),
        };
        for output in outputs.by_id.values_mut() {
            // A TCP client that has just connected gets every ship's static data first:
            // its first contact with them, which would otherwise wait for the next
            // 6-minute slot.
            if let Some(tcp) = output.tcp.as_ref().filter(|t| t.has_new_clients()) {
                let greeting = output.encoder.static_reports(&frame.states, &lookup);
                if !greeting.is_empty() {
                    output.sent += greeting.iter().map(|b| b.len() as u64).sum::<u64>();
                    let bytes: Vec<u8> =
                        greeting.iter().flatten().flat_map(|s| s.bytes()).collect();
                    tcp.greet(bytes.into());
                }
            }
            let bundles = output
                .encoder
                .encode(frame.sim_time_s, utc_ms, &frame.states, &lookup);
            if bundles.is_empty() {
                continue;
            }
            output.sent += bundles.iter().map(|b| b.len() as u64).sum::<u64>();
            if let Some(udp) = &output.udp {
                udp.send(&datagrams(&bundles));
            }
            if let Some(tcp) = &output.tcp {
                let bytes: Vec<u8> = bundles.iter().flatten().flat_map(|s| s.bytes()).collect();
                tcp.send(bytes.into());
            }
        }
    }
}

impl NmeaHandle {
    /// Every ship's AIS identity (the HTTP API records created ships' here).
    pub fn identities(&self) -> Arc<IdentityBook> {
        self.shared.identities.clone()
    }

    /// Adds an output for one of `ships` (the ids that exist now).
    pub async fn add(
        &self,
        spec: &NmeaOutputSpec,
        ship_exists: impl Fn(&str) -> bool,
    ) -> Result<NmeaOutput, AddError> {
        let plan = Plan::resolve(spec)?;
        if !ship_exists(&plan.ship) {
            return Err(AddError {
                code: "unknown_ship",
                field: "ship".into(),
                message: format!("no ship {:?} in this process's session", plan.ship),
            });
        }
        let in_use = |field: &str, addr, e: std::io::Error| AddError {
            code: "address_in_use",
            field: field.to_owned(),
            message: format!("cannot use {addr}: {e}"),
        };
        let udp = match plan.udp {
            Some(addr) => Some(
                UdpOut::new(addr)
                    .await
                    .map_err(|e| in_use("udp", addr, e))?,
            ),
            None => None,
        };
        let tcp = match plan.tcp_listen {
            Some(addr) => Some(
                TcpOut::bind(addr)
                    .await
                    .map_err(|e| in_use("tcp_listen", addr, e))?,
            ),
            None => None,
        };
        let mut outputs = self
            .shared
            .outputs
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        outputs.next_id += 1;
        let n = outputs.next_id;
        let output = Output {
            id: format!("nmea-{n}"),
            encoder: Encoder::new(plan),
            udp,
            tcp,
            sent: 0,
        };
        let described = output.describe(outputs.epoch_ms);
        tracing::info!(id = %described.id, ship = %described.ship, udp = ?described.udp,
            tcp_listen = ?described.tcp_listen, "NMEA output started");
        outputs.by_id.insert(n, output);
        Ok(described)
    }

    pub fn list(&self) -> Vec<NmeaOutput> {
        let outputs = self
            .shared
            .outputs
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        outputs
            .by_id
            .values()
            .map(|o| o.describe(outputs.epoch_ms))
            .collect()
    }

    /// Stops output `id` (its TCP listener and clients close); whether it existed.
    pub fn remove(&self, id: &str) -> bool {
        let Some(n) = id.strip_prefix("nmea-").and_then(|n| n.parse::<u64>().ok()) else {
            return false;
        };
        let mut outputs = self
            .shared
            .outputs
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        outputs.by_id.remove(&n).is_some()
    }

    /// Closes every output and ends the task without waiting (a start that failed).
    pub fn stop_now(&self) {
        if let Some(task) = self.task.lock().unwrap_or_else(|e| e.into_inner()).take() {
            task.abort();
        }
        let mut outputs = self
            .shared
            .outputs
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        outputs.by_id.clear();
    }

    /// Closes every output and waits for the task (after the loop's last frame).
    pub async fn stop(&self) {
        let task = self.task.lock().unwrap_or_else(|e| e.into_inner()).take();
        if let Some(task) = task {
            let _ = tokio::time::timeout(std::time::Duration::from_secs(2), task).await;
        }
        let mut outputs = self
            .shared
            .outputs
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        outputs.by_id.clear();
    }
}
