//! Assembling a running server: tick loop, transports and recorder, started and stopped together.
//!
//! Start order: the HTTP listener is bound first (a port already taken fails before
//! anything else starts), then Zenoh and the recorder, whose sinks go to the tick loop,
//! and the live Foxglove server, then the loop's clock, then the HTTP API. Shutdown runs the other way round so that
//! nothing is lost: HTTP stops taking requests, the loop runs its last tick (applying
//! every order it accepted) and hands that frame to every sink, Zenoh closes, and the
//! recorder finishes its file.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicUsize;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use anyhow::Context as _;
use tokio::sync::{mpsc, oneshot, watch};
use tokio::task::JoinHandle;

use crate::config::{ServerConfig, DEFAULT_CONFIG};
use crate::foxglove_live::{self, LiveHandle};
use crate::http::{self, ApiState, StatusFn};
use crate::nmea::NmeaHandle;
use crate::recorder::{self, RecorderHandle, Scenario, SessionInfo};
use crate::sim::frame::{FrameSink, TickFrame};
use crate::sim::request::messages::Requests;
use crate::sim::session::ClusterLink;
use crate::sim::tick_loop::SessionStart;
use crate::sim::{SimHandle, SimStats, Simulation};
use crate::zenoh_io::{self, ZenohHandle};

/// How long in-flight HTTP requests get to finish at shutdown.
const HTTP_DRAIN: Duration = Duration::from_secs(5);

/// A server started by [`start`]; stop it with [`RunningServer::shutdown`].
pub struct RunningServer {
    /// The address the HTTP API is bound to (the real port when configured with 0).
    pub http_addr: SocketAddr,
    /// The Zenoh endpoints listened on; empty when Zenoh is disabled.
    pub zenoh_endpoints: Vec<String>,
    /// The MCAP file being written; `None` when recording is disabled.
    pub recording: Option<PathBuf>,
    /// The live Foxglove WebSocket server's port; `None` when it is off.
    pub foxglove_port: Option<u16>,
    /// Tokens generated at start (name, token), to be shown once; and whether no
    /// tokens are configured at all (everything open).
    pub generated_tokens: Vec<(String, String)>,
    pub access_open: bool,
    requests: Requests,
    latest: watch::Receiver<Arc<TickFrame>>,
    sim: SimHandle,
    http_stop: oneshot::Sender<()>,
    http_task: JoinHandle<std::io::Result<()>>,
    zenoh: Option<ZenohHandle>,
    recorder: Arc<Mutex<Option<RecorderHandle>>>,
    live: Option<LiveHandle>,
    /// The NMEA outputs (issue 18).
    pub nmea: NmeaHandle,
}

/// Starts everything `config` asks for.
pub async fn start(config: ServerConfig) -> anyhow::Result<RunningServer> {
    start_resumed(config, None).await
}

/// [`start`], with the ships of `resume` (`serve --resume`) in the first frame; a resumed
/// ship replaces the configured ship of the same id.
pub async fn start_resumed(
    config: ServerConfig,
    resume: Option<crate::replay::ResumePlan>,
) -> anyhow::Result<RunningServer> {
    let registry = Arc::new(config.registry()?);
    let mut initial = config.initial_ships(&registry)?;
    if let Some(plan) = &resume {
        for id in plan.replace_initial(&mut initial) {
            tracing::info!(ship = %id, "the resumed ship replaces the configured one");
        }
    }
    let (access, generated_tokens) =
        crate::access::Access::new(&config.access, &config.owners()?).context("access")?;
    let access = Arc::new(access);
    let access_open = access.is_open();
    if access_open {
        tracing::warn!("no access tokens configured: every client may do everything");
    }
    if !config.http.listen.ip().is_loopback() && access_open && !config.http.insecure_open {
        anyhow::bail!(
            "http.listen: {} is reachable from other machines and no access tokens are \
             configured, so anyone on the network could steer every ship; configure \
             [[access.tokens]], listen on 127.0.0.1, or pass --insecure-open to serve \
             it open anyway",
            config.http.listen
        );
    }
    // Zenoh first: a process joining a running session asks for its clock before its
    // own tick loop exists, so that its first tick is on the session's grid.
    let zenoh_session = if config.zenoh.enabled {
        Some(zenoh_io::open(&config.zenoh).await.context("zenoh")?)
    } else {
        None
    };
    let peers = Arc::new(AtomicUsize::new(0));
    let (outbox, clock_changes) = mpsc::channel(64);
    let (link, join) = match &zenoh_session {
        Some(session) => {
            let keys = zenoh_io::Keys::new(&config.zenoh.prefix).context("zenoh.prefix")?;
            let patient = !config.zenoh.connect.is_empty();
            let join =
                zenoh_io::session_clock::query(session, &keys, &config.session.process_id, patient)
                    .await;
            let join = match join {
                Ok(join) => join,
                Err(e) => {
                    let _ = session.close().await;
                    return Err(e.context("zenoh"));
                }
            };
            let link = ClusterLink {
                peers: peers.clone(),
                outbox,
            };
            (Some(link), join)
        }
        None => (None, None),
    };
    let plane = config.session.plane();
    let start = SessionStart {
        link,
        join,
        resume_at: resume.as_ref().map(|p| (p.last_tick, p.last_sim_time_s)),
    };
    let setup = |session: &mut crate::sim::session::Session| {
        resume
            .as_ref()
            .map_or(Ok(()), |plan| plan.queue(session, &plane))
    };
    let sim =
        match Simulation::in_session(&config.session, registry.clone(), &initial, start, setup) {
            Ok(sim) => sim,
            Err(e) => {
                if let Some(session) = zenoh_session {
                    let _ = session.close().await;
                }
                return Err(e);
            }
        };
    // One limiter for every transport, so a client's orders count once whichever way
    // they come.
    let limiter = Arc::new(config.limits.rate_limiter());
    let max_http_connections = config.limits.max_http_connections;
    let schedule = sim.schedule();

    let listener = tokio::net::TcpListener::bind(config.http.listen)
        .await
        .with_context(|| format!("http.listen: cannot listen on {}", config.http.listen))?;
    let http_addr = listener.local_addr()?;
    if !http_addr.ip().is_loopback() {
        tracing::warn!(%http_addr, "the HTTP API listens beyond loopback");
    }

    let mut sinks: Vec<Box<dyn FrameSink>> = Vec::new();
    // NMEA 0183 / AIS outputs (issue 18): their sockets are bound here, so a TCP port in
    // use or a bad address fails the start with the output's field named.
    let nmea = start_nmea(&config, &registry, &initial).await?;
    sinks.push(Box::new(nmea.1));
    let nmea = nmea.0;
    let zenoh = if let Some(session) = zenoh_session {
        let inputs = zenoh_io::ZenohInputs {
            requests: sim.requests(),
            latest: sim.latest(),
            access: access.clone(),
            limiter: limiter.clone(),
            process_id: config.session.process_id.clone(),
            cluster: Some(zenoh_io::ClusterInputs {
                clock: sim.clock_anchor(),
                changes: clock_changes,
                peers,
            }),
        };
        let (sink, handle) = zenoh_io::start_on(session, &config.zenoh, inputs)
            .await
            .context("zenoh")?;
        sinks.push(sink);
        Some(handle)
    } else {
        None
    };
    let zenoh_endpoints = zenoh
        .as_ref()
        .map(|z| z.listen_endpoints().to_vec())
        .unwrap_or_default();

    let info = SessionInfo {
        started_unix_ns: sim.started_unix_ns(),
        origin_lat_deg: config.session.origin_lat_deg,
        origin_lon_deg: config.session.origin_lon_deg,
        tick_hz: config.session.tick_hz,
        dt_s: config.session.dt_s,
        version: env!("CARGO_PKG_VERSION").to_owned(),
        models: registry.models().map(|m| m.spec.clone()).collect(),
    };
    let recorder = if config.recording.enabled {
        let scenario = scenario(&config, &initial);
        let cap = config.limits.record_dir_max_bytes();
        match recorder::start_with_cap(&config.recording, info.clone(), Some(&scenario), cap) {
            Ok((sink, handle)) => {
                sinks.push(sink);
                Some(handle)
            }
            Err(e) => {
                close_zenoh(zenoh).await;
                return Err(e.context("recording"));
            }
        }
    } else {
        None
    };
    let live = if config.foxglove.enabled {
        let limit = config.recording.per_ship_channel_limit;
        match foxglove_live::start(&config.foxglove, &info, limit).await {
            Ok((sink, handle)) => {
                sinks.push(sink);
                Some(handle)
            }
            Err(e) => {
                close_zenoh(zenoh).await;
                drop(sinks);
                if let Some(recorder) = recorder {
                    let _ = tokio::task::spawn_blocking(move || recorder.join()).await;
                }
                return Err(e.context("foxglove"));
            }
        }
    } else {
        None
    };
    let foxglove_port = live.as_ref().map(LiveHandle::port);
    let recording = recorder.as_ref().map(|r| r.path().to_owned());

    // The browser stations' events, copied from every frame (issue 17).
    let stations = crate::http::stations::StationsHub::new();
    sinks.push(Box::new(stations.sink()));

    let requests = sim.requests();
    let latest = sim.latest();
    let sim = match sim.spawn(sinks) {
        Ok(sim) => sim,
        Err(e) => {
            // The sinks went with the failed spawn, so the recorder is finishing already.
            close_zenoh(zenoh).await;
            if let Some(recorder) = recorder {
                let _ = tokio::task::spawn_blocking(move || recorder.join()).await;
            }
            return Err(e);
        }
    };
    let recorder = Arc::new(Mutex::new(recorder));

    let mut api = ApiState::new(
        requests.clone(),
        latest.clone(),
        sim.stats(),
        &registry,
        config.session.process_id.clone(),
        schedule.period(),
        config.http.body_limit_bytes,
    );
    api.access = access;
    api.limiter = limiter;
    api.guard = Arc::new(http::WebGuard::new(http_addr, &config.http));
    api.cors = http::cors_layer(&config.http);
    api.stations = stations;
    api.nmea = Some(nmea.clone());
    api.chart_limit = config.http.chart_limit_bytes;
    api.plane = config.session.plane();
    if let Some(zenoh) = &zenoh {
        zenoh.report_status(sim.stats(), latest.clone());
        api.remote = Some(zenoh.remote());
    }
    api.status
        .push(("recording", recorder_status(recorder.clone())));
    let zenoh_info = serde_json::json!({
        "enabled": zenoh.is_some(),
        "listen": zenoh_endpoints,
        "prefix": zenoh.as_ref().map(|z| z.prefix().to_owned()),
    });
    api.status
        .push(("zenoh", Arc::new(move || zenoh_info.clone())));
    let app = http::router(api);
    let (http_stop, stopped) = oneshot::channel::<()>();
    let http_task = tokio::spawn(async move {
        http::serve(listener, app, max_http_connections, async {
            let _ = stopped.await;
        })
        .await
    });
    tracing::info!(%http_addr, ?zenoh_endpoints, ?recording, ?foxglove_port, "server started");

    Ok(RunningServer {
        http_addr,
        zenoh_endpoints,
        recording,
        requests,
        latest,
        sim,
        http_stop,
        http_task,
        zenoh,
        recorder,
        live,
        foxglove_port,
        generated_tokens,
        access_open,
        nmea,
    })
}

/// The NMEA service with the configured outputs; every initial ship's AIS identity
/// recorded.
async fn start_nmea(
    config: &ServerConfig,
    registry: &crate::ships::ShipRegistry,
    initial: &[client_proto::CreateShip],
) -> anyhow::Result<(NmeaHandle, crate::nmea::NmeaSink)> {
    let identities = Arc::new(crate::nmea::IdentityBook::new(&config.ais));
    for ship in initial {
        if let Some(id) = &ship.id {
            identities.record(
                id,
                ship.mmsi,
                ship.name.as_deref(),
                ship.call_sign.as_deref(),
            );
        }
    }
    let hulls = registry
        .models()
        .map(|m| {
            let p = &m.spec.particulars;
            let hull = crate::nmea::encoder::Hull {
                length_overall_m: p.length_overall_m.unwrap_or(p.length_m),
                beam_m: p.beam_m,
                draught_m: p.draught_m,
                block_coefficient: crate::sim::contacts::block_coefficient(m),
            };
            (m.spec.id.clone(), hull)
        })
        .collect();
    let (sink, handle) = crate::nmea::start(identities, hulls);
    for (i, spec) in config.nmea.iter().enumerate() {
        let exists = |id: &str| initial.iter().any(|s| s.id.as_deref() == Some(id));
        if let Err(e) = handle.add(spec, exists).await {
            handle.stop_now();
            anyhow::bail!("nmea[{i}].{e}");
        }
    }
    Ok((handle, sink))
}

/// The scenario the recording attaches: the config file as written, and what is in force.
fn scenario(config: &ServerConfig, initial: &[client_proto::CreateShip]) -> Scenario {
    let (source, file_name, text) = match &config.source {
        Some(path) => (
            path.display().to_string(),
            path.file_name()
                .map_or("scenario.toml".into(), |n| n.to_string_lossy().into_owned()),
            std::fs::read_to_string(path).unwrap_or_else(|e| format!("# unreadable: {e}\n")),
        ),
        None => (
            "<default config>".to_owned(),
            "default.toml".to_owned(),
            DEFAULT_CONFIG.to_owned(),
        ),
    };
    Scenario {
        source,
        file_name,
        text,
        session: serde_json::to_value(&config.session).unwrap_or_default(),
        ships: serde_json::to_value(initial).unwrap_or_default(),
    }
}

fn recorder_status(recorder: Arc<Mutex<Option<RecorderHandle>>>) -> StatusFn {
    Arc::new(move || {
        let guard = recorder.lock().unwrap_or_else(|e| e.into_inner());
        match guard.as_ref() {
            Some(handle) => serde_json::to_value(handle.status()).unwrap_or_default(),
            None => serde_json::json!({ "enabled": false }),
        }
    })
}

async fn close_zenoh(zenoh: Option<ZenohHandle>) {
    if let Some(zenoh) = zenoh {
        if let Err(e) = zenoh.close().await {
            tracing::warn!("closing zenoh: {e:#}");
        }
    }
}

impl RunningServer {
    /// The queue into the tick loop (what the transports use).
    pub fn requests(&self) -> Requests {
        self.requests.clone()
    }

    /// The latest tick frame.
    pub fn latest(&self) -> watch::Receiver<Arc<TickFrame>> {
        self.latest.clone()
    }

    pub fn stats(&self) -> Arc<SimStats> {
        self.sim.stats()
    }

    pub fn recording_path(&self) -> Option<&Path> {
        self.recording.as_deref()
    }

    /// Stops taking requests, runs the last tick, closes every transport and finishes
    /// the recording. Every part is shut down even if an earlier one fails; the first
    /// failure is returned.
    pub async fn shutdown(self) -> anyhow::Result<()> {
        let mut first_error: Option<anyhow::Error> = None;
        let mut note = |e: anyhow::Error| {
            tracing::error!("shutdown: {e:#}");
            first_error.get_or_insert(e);
        };

        let _ = self.http_stop.send(());
        let mut http_task = self.http_task;
        match tokio::time::timeout(HTTP_DRAIN, &mut http_task).await {
            Ok(Ok(Ok(()))) => {}
            Ok(Ok(Err(e))) => note(anyhow::Error::from(e).context("http server")),
            Ok(Err(e)) => note(anyhow::Error::from(e).context("http server task")),
            Err(_) => {
                http_task.abort();
                tracing::warn!("HTTP requests still open after {HTTP_DRAIN:?}; dropped");
            }
        }

        let sim = self.sim;
        match tokio::task::spawn_blocking(move || sim.stop()).await {
            Ok(Ok(report)) => tracing::info!(
                tick = report.last_frame.tick,
                late_ticks = report.stats.late_ticks,
                "tick loop stopped"
            ),
            Ok(Err(e)) => note(e),
            Err(e) => note(anyhow::Error::from(e).context("tick loop")),
        }

        self.nmea.stop().await;

        if let Some(zenoh) = self.zenoh {
            if let Err(e) = zenoh.close().await {
                note(e.context("closing zenoh"));
            }
        }

        if let Some(live) = self.live {
            if let Err(e) = live.stop().await {
                note(e.context("foxglove"));
            }
        }

        let recorder = self
            .recorder
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take();
        if let Some(recorder) = recorder {
            match tokio::task::spawn_blocking(move || recorder.join()).await {
                Ok(Ok(report)) => tracing::info!(?report, "recording finished"),
                Ok(Err(e)) => note(e.context("recording")),
                Err(e) => note(anyhow::Error::from(e).context("recorder")),
            }
        }
        match first_error {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}
