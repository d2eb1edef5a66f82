//! `wheelhouse bench server`: a real server under load, measured from the outside.
//!
//! It starts the server in this process (recording on, Zenoh publishing on, HTTP on a
//! free loopback port) with `--ships` ships, spawns this same binary as `bench subscriber`
//! in another process to receive every state over Zenoh (per-ship state keys for the
//! first `--per-ship-state-keys` ships, the fleet key for the rest), and waits until that
//! subscriber has received a state of every ship (with `--wait-presence`, also seen every
//! ship in the processes' lists on `{prefix}/directory/*`; `presence_ready_s` says when
//! they were). After `--warmup` seconds more it measures a window of
//! `--seconds`: tick lateness (the loop's own histogram), states recorded (the recorder's
//! frames written, from `/health`) and received (the subscriber's count), CPU and memory
//! of this process (server and bench; the subscriber's CPU is reported apart), RSS sampled
//! through the window, and the recording's size per state at the end.
//!
//! `--find-max` runs it repeatedly, bisecting between `--min-ships` and `--ships` for at
//! most `--max-runs` runs, for the largest fleet with no late tick in the window.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use serde::Serialize;
use serde_json::{json, Value};

use super::measure::{cpu_seconds, free_port, get_json, peak_rss_mb, print, r3, r4, rss_mb};
use super::rss::rss_over;
use super::sub_process::Subscriber;
use crate::config::{InitialShip, ServerConfig};
use crate::physics::equilibrium::steady_surge_speed;
use crate::ships::ShipRegistry;
use crate::sim::TickSchedule;

#[derive(Debug, Clone, clap::Args)]
pub struct ServerArgs {
    /// Ships in the session (with --find-max: the upper bound of the search).
    #[arg(long, value_name = "N")]
    pub ships: usize,
    /// Ticks per second.
    #[arg(long, value_name = "H", default_value_t = 10.0)]
    pub hz: f64,
    /// Length of the measured window, seconds.
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    pub seconds: f64,
    #[command(flatten)]
    pub run: RunOptions,
    /// Search for the largest fleet with no late tick and every state recorded: a bounded
    /// bisection between --min-ships and --ships of at most --max-runs server runs (each
    /// as without it).
    #[arg(long)]
    pub find_max: bool,
    /// Lower bound of the --find-max search.
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub min_ships: usize,
    /// Most server runs --find-max makes.
    #[arg(long, value_name = "K", default_value_t = 6)]
    pub max_runs: u32,
    /// One JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// What every server run takes besides its size and rate.
#[derive(Debug, Clone, clap::Args)]
pub struct RunOptions {
    /// Ship model id of every ship.
    #[arg(long, value_name = "ID", default_value = "kvlcc2")]
    pub ship: String,
    /// Seconds run after the subscriber has every ship, before the window starts.
    #[arg(long, value_name = "S", default_value_t = 2.0)]
    pub warmup: f64,
    /// Most seconds to wait for the subscriber to receive every ship; after that the
    /// window is measured anyway and `subscriber_ships_seen` says how many it had.
    #[arg(long, value_name = "S", default_value_t = 180.0)]
    pub ready_timeout: f64,
    /// Directory for the recordings (a fresh one per run is made inside and removed
    /// after it); default: the system's temporary directory.
    #[arg(long, value_name = "DIR")]
    pub record_dir: Option<PathBuf>,
    /// The server's `[zenoh] per_ship_state_keys`: ships with a state key of their own,
    /// the rest batched on the fleet key.
    #[arg(long, value_name = "N", default_value_t = 1000)]
    pub per_ship_state_keys: usize,
    /// Also wait (up to --ready-timeout) for every ship to be in the processes' lists of
    /// ships (`{prefix}/directory/*`) before the window.
    #[arg(long)]
    pub wait_presence: bool,
    /// The server's `[session.contacts] cpa_range_m`, in nautical miles (default: the
    /// session's 5 nm; 0 turns the CPA/TCPA table off), to measure what it costs.
    #[arg(long, value_name = "NM")]
    pub cpa_range_nm: Option<f64>,
    /// Also report the time of each stage of a frame's way (physics, contacts, snapshot,
    /// serialise, zenoh, mcap) per ship and tick over the window, as
    /// `stages_us_per_ship_tick`, and what of the CPU no stage holds as `other`.
    #[arg(long)]
    pub profile_stages: bool,
    /// The recording's compression, the server's `[recording] compression` (zstd, lz4
    /// or none), to measure what each costs.
    #[arg(long, value_name = "C", default_value = "zstd")]
    pub compression: String,
    /// How the recording writes `/fleet/state`, the server's `[recording]
    /// fleet_encoding` (protobuf or json), to measure what each costs.
    #[arg(long, value_name = "ENCODING", default_value = "protobuf", value_parser = ["protobuf", "json"])]
    pub fleet_encoding: String,
    /// The recording's chunk size before compression, the server's `[recording]
    /// chunk_size_bytes` (default: the server's, 64 MiB), to measure what each costs.
    #[arg(long, value_name = "BYTES", value_parser = clap::value_parser!(u64).range(1..))]
    pub chunk_bytes: Option<u64>,
    /// How the subscriber receives the fleet: `binary` (every state from the binary
    /// fleet frames, `{prefix}/fleet/frame`) or `json` (the per-ship state keys and the
    /// JSON fleet key, as a JSON client would).
    #[arg(long, value_name = "ENCODING", default_value = "binary", value_parser = ["binary", "json"])]
    pub subscribe: String,
}

/// The figures of one server run; the field names are the JSON keys.
#[derive(Debug, Clone, Serialize)]
pub struct ServerFigures {
    pub ships: usize,
    pub hz: f64,
    pub seconds: f64,
    pub ticks_run: u64,
    pub ticks_late: u64,
    pub tick_lateness_p50_ms: f64,
    pub tick_lateness_p99_ms: f64,
    pub tick_lateness_max_ms: f64,
    pub states_recorded_per_s: f64,
    pub states_received_per_s: f64,
    pub mcap_bytes_per_state: f64,
    pub cpu_percent: f64,
    pub peak_rss_mb: f64,
    /// RSS at the end of the window less RSS at its start (after the warm-up).
    pub rss_growth_mb: f64,
    /// Mean RSS over the window's first and last quarters (sampled every 0.5 s): flat
    /// memory has them equal.
    pub rss_mb_first_quarter: f64,
    pub rss_mb_last_quarter: f64,
    /// The "growth over the last 30 s" (which leaves out the first seconds'
    /// warm-up): the rise over 30 s of the least-squares line through the RSS samples of
    /// the window's last 30 s, MiB and per cent of that line's value 30 s before the end;
    /// `null` for a window shorter than 30 s. A line, not the end sample less one 30 s
    /// earlier: RSS steps up and down within each second (the recorder's chunk, a tick's
    /// buffers), and two single samples caught those steps.
    pub rss_growth_last_30s_mb: Option<f64>,
    pub rss_growth_last_30s_percent: Option<f64>,
    /// The server's `per_ship_state_keys` in this run.
    pub per_ship_state_keys: usize,
    /// What the subscriber received the states as (`--subscribe`).
    pub subscribe: String,
    /// How the recording wrote `/fleet/state` (`--fleet-encoding`).
    pub fleet_encoding: String,
    /// The recording's chunk size before compression (`--chunk-bytes`).
    pub chunk_size_bytes: u64,
    /// Received ÷ produced: 1 when the subscriber got every state. With the binary
    /// frames (`--subscribe binary`), exact: the states received of the window's ticks
    /// (`ticks_counted` of them) ÷ ships × those ticks, to 4 decimals; with JSON, the
    /// states received per second ÷ ships × ticks per second (off by up to a tick's
    /// states at either end of the window), to 3.
    pub states_received_ratio: f64,
    /// With the binary frames: the states of the counted ticks the subscriber never got,
    /// and how many ticks were counted (the window's but two at either end).
    pub states_missing: Option<u64>,
    pub ticks_counted: Option<u64>,
    /// Fleet-key samples the subscriber received per second, and samples it could not
    /// parse over the window (a defect if not 0).
    pub fleet_samples_per_s: f64,
    pub subscriber_bad_samples: u64,
    /// The subscriber process's CPU in the window (not in `cpu_percent`).
    pub subscriber_cpu_percent: f64,
    /// `server::start` with this fleet, until it returned.
    pub startup_ms: f64,
    /// From the start until the subscriber had received a state of every ship; `null`
    /// if it had not by `--ready-timeout` (the window was measured anyway).
    pub subscriber_ready_s: Option<f64>,
    /// From the start until the subscriber saw every ship in the processes' lists of
    /// ships (`{prefix}/directory/*`), if it did by the window's end; the window starts
    /// after it only with `--wait-presence`.
    pub presence_ready_s: Option<f64>,
    /// Ships in the processes' lists the subscriber held at the end of the window.
    pub subscriber_ships_alive: i64,
    /// Distinct ships the subscriber had received a state of by the end of the window.
    pub subscriber_ships_seen: u64,
    /// Late ticks before the window (start-up, Zenoh declarations, warm-up).
    pub ticks_late_before_window: u64,
    /// This process's CPU time per tick in the window, and per ship and tick.
    pub cpu_ms_per_tick: f64,
    pub cpu_us_per_ship_tick: f64,
    /// Mean wall time the tick loop spent working per tick (advance and hand-out).
    pub tick_busy_ms_mean: f64,
    /// Frames the recorder and the Zenoh publisher refused in the window (queue full).
    pub recorder_frames_refused: u64,
    pub zenoh_frames_refused: u64,
    /// Frames queued for the recorder (taken, not yet written) at the window's start and
    /// end: a recorder falling behind holds each queued frame's states in memory.
    pub recorder_queued_frames_start: u64,
    pub recorder_queued_frames_end: u64,
    /// The recording: total bytes and states (ships × frames written).
    pub mcap_bytes: u64,
    pub states_recorded: u64,
    /// With `--profile-stages`: each stage's time over the window per ship and tick, µs,
    /// and `other`, the process's CPU per ship and tick less their sum (see
    /// `crate::stages` for what the figures hold).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stages_us_per_ship_tick: Option<std::collections::BTreeMap<&'static str, f64>>,
    /// With `--profile-stages`: each thread's CPU over the window per ship and tick, µs,
    /// by thread name (the kernel's 15 characters, numbered threads of one pool summed
    /// under the name without their number): CPU time, not wall time, so it holds on a
    /// busy machine where the stages' figures are upper bounds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub threads_us_per_ship_tick: Option<std::collections::BTreeMap<String, f64>>,
}

pub fn run(args: ServerArgs) -> anyhow::Result<()> {
    check(&args)?;
    let runtime = runtime()?;
    if !args.find_max {
        let figures = runtime.block_on(run_once(args.ships, args.hz, args.seconds, &args.run))?;
        print(&serde_json::to_value(&figures)?, args.json);
        return Ok(());
    }
    let out = runtime.block_on(find_max(&args))?;
    print(&out, args.json);
    Ok(())
}

fn check(args: &ServerArgs) -> anyhow::Result<()> {
    if args.ships == 0 {
        bail!("--ships: must be at least 1");
    }
    TickSchedule::new(args.hz, crate::physics::DEFAULT_DT_S)
        .map_err(|e| anyhow::anyhow!("--hz: {e}"))?;
    if !(args.seconds.is_finite() && args.seconds > 0.0) {
        bail!("--seconds: must be a positive number of seconds");
    }
    check_options(&args.run)?;
    if args.find_max {
        if args.min_ships == 0 || args.min_ships > args.ships {
            bail!("--min-ships: must be between 1 and --ships");
        }
        if args.max_runs == 0 {
            bail!("--max-runs: must be at least 1");
        }
    }
    Ok(())
}

pub fn check_options(run: &RunOptions) -> anyhow::Result<()> {
    if !(run.warmup.is_finite() && run.warmup >= 0.0) {
        bail!("--warmup: must be zero or more seconds");
    }
    if !(run.ready_timeout.is_finite() && run.ready_timeout > 0.0) {
        bail!("--ready-timeout: must be a positive number of seconds");
    }
    ShipRegistry::builtin()
        .resolve(&run.ship)
        .map_err(|e| anyhow::anyhow!("--ship: {e}"))?;
    crate::recorder::compression_named(&run.compression)
        .map_err(|e| anyhow::anyhow!("--compression: {e}"))?;
    Ok(())
}

pub fn runtime() -> anyhow::Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("cannot start the async runtime")
}

/// Bisection for the largest passing fleet in [`--min-ships`, `--ships`]: the first run is
/// at the upper bound; each failure lowers the bound, each pass raises the floor; it ends
/// after `--max-runs` runs or once the interval is within 5 % of the answer found.
async fn find_max(args: &ServerArgs) -> anyhow::Result<Value> {
    let mut runs = Vec::new();
    let mut best: Option<ServerFigures> = None;
    let (mut lo, mut hi) = (args.min_ships, args.ships);
    let mut candidate = hi;
    for _ in 0..args.max_runs {
        let figures = run_once(candidate, args.hz, args.seconds, &args.run).await?;
        eprintln!(
            "find-max: {candidate} ships: {} late of {} ticks, {} frames the recorder refused",
            figures.ticks_late, figures.ticks_run, figures.recorder_frames_refused
        );
        runs.push(json!({"ships": candidate, "ticks_late": figures.ticks_late,
                         "recorder_frames_refused": figures.recorder_frames_refused,
                         "tick_lateness_p99_ms": figures.tick_lateness_p99_ms}));
        // On time and every state recorded: a fleet whose recorder falls behind does not
        // pass, however punctual its ticks.
        if figures.ticks_late == 0 && figures.recorder_frames_refused == 0 {
            lo = candidate;
            best = Some(figures);
        } else if candidate <= lo {
            break; // Even the lower bound has late ticks.
        } else {
            hi = candidate - 1;
        }
        if lo >= hi || (best.is_some() && hi - lo <= (hi / 20).max(1)) {
            break;
        }
        candidate = lo + (hi - lo).div_ceil(2);
    }
    let mut out = match &best {
        Some(f) => serde_json::to_value(f)?,
        None => json!({}),
    };
    out["max_ships_on_time"] = json!(best.as_ref().map(|f| f.ships));
    out["search_runs"] = json!(runs);
    Ok(out)
}

/// Starts a server with `ships` ships at `hz`, measures a window of `seconds` and stops it.
pub async fn run_once(
    ships: usize,
    hz: f64,
    seconds: f64,
    options: &RunOptions,
) -> anyhow::Result<ServerFigures> {
    let base = options
        .record_dir
        .clone()
        .unwrap_or_else(std::env::temp_dir);
    let dir = base.join(format!(
        "wheelhouse-bench-{}-{}-{ships}",
        std::process::id(),
        crate::wall_time::unix_ms_now()
    ));
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let result = measure(ships, hz, seconds, options, &dir).await;
    let _ = std::fs::remove_dir_all(&dir);
    result
}

pub(super) fn config(
    ships: usize,
    hz: f64,
    model: &str,
    endpoint: &str,
    dir: &std::path::Path,
) -> anyhow::Result<ServerConfig> {
    let registry = ShipRegistry::builtin();
    let m = registry
        .resolve(model)
        .map_err(|e| anyhow::anyhow!("--ship: {e}"))?;
    let rps = m.spec.approach.rps;
    // One equilibrium solve for the whole fleet, not one per ship.
    let speed = steady_surge_speed(&m, rps);
    let mut config = ServerConfig::default();
    config.http.listen = "127.0.0.1:0".parse()?;
    config.zenoh.listen = vec![endpoint.to_owned()];
    config.recording.dir = dir.to_owned();
    config.session.tick_hz = hz;
    config.session.max_ships = ships;
    config.ships = (0..ships)
        .map(|i| InitialShip {
            id: Some(format!("b{i:06}")),
            model: m.id().to_owned(),
            // A grid of ships 0.01° apart, all steaming north.
            lat_deg: Some(35.0 + (i / 100) as f64 * 0.01),
            lon_deg: Some(139.5 + (i % 100) as f64 * 0.01),
            heading_deg: Some(0.0),
            speed_mps: Some(speed),
            rps: Some(rps),
            ..InitialShip::default()
        })
        .collect();
    config.check()?;
    Ok(config)
}

/// The recorder's frames written, from `/health`.
async fn frames_written(addr: std::net::SocketAddr) -> anyhow::Result<u64> {
    let (status, body) = get_json(addr, "/health").await?;
    if status != 200 {
        bail!("/health answered {status}");
    }
    let recording = &body["recording"];
    if recording["state"] != "ok" {
        bail!("the recording is not healthy: {recording}");
    }
    recording["frames_written"]
        .as_u64()
        .context("/health has no recording.frames_written")
}

fn refused(stats: &crate::sim::StatsSnapshot, name: &str) -> u64 {
    stats
        .sinks
        .iter()
        .filter(|s| s.name.contains(name))
        .map(|s| s.refused)
        .sum()
}

/// Frames the recorder has taken and not yet written: offered less refused less written
/// (`written` from `/health`, read just after `stats`, so at most a frame or two high).
fn recorder_queued(stats: &crate::sim::StatsSnapshot, written: u64) -> u64 {
    let taken: u64 = stats
        .sinks
        .iter()
        .filter(|s| s.name.contains("recorder"))
        .map(|s| s.offered - s.refused)
        .sum();
    taken.saturating_sub(written)
}

async fn measure(
    ships: usize,
    hz: f64,
    seconds: f64,
    options: &RunOptions,
    dir: &std::path::Path,
) -> anyhow::Result<ServerFigures> {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port()?);
    let mut config = config(ships, hz, &options.ship, &endpoint, dir)?;
    config.zenoh.per_ship_state_keys = options.per_ship_state_keys;
    config.recording.compression = options.compression.clone();
    config.recording.fleet_encoding = options.fleet_encoding.clone();
    if let Some(bytes) = options.chunk_bytes {
        config.recording.chunk_size_bytes = bytes;
    }
    let chunk_size_bytes = config.recording.chunk_size_bytes;
    if let Some(nm) = options.cpa_range_nm {
        config.session.contacts.cpa_range_m = nm * 1852.0;
    }
    let t0 = Instant::now();
    let server = crate::server::start(config).await.context("server start")?;
    let startup_ms = t0.elapsed().as_secs_f64() * 1e3;
    let http = server.http_addr;
    let stats = server.stats();
    let result = async {
        let mut sub = Subscriber::spawn(&endpoint, ships, &options.subscribe)?;
        let ready_by = t0 + Duration::from_secs_f64(options.ready_timeout);
        let mut subscriber_ready_s = None;
        let mut presence_ready_s = None;
        loop {
            let now = sub.latest()?.unwrap_or_default();
            if subscriber_ready_s.is_none() && now.distinct >= ships as u64 {
                subscriber_ready_s = Some(r3(t0.elapsed().as_secs_f64()));
            }
            if presence_ready_s.is_none() && now.alive >= ships as i64 {
                presence_ready_s = Some(r3(t0.elapsed().as_secs_f64()));
            }
            if subscriber_ready_s.is_some()
                && (presence_ready_s.is_some() || !options.wait_presence)
            {
                break;
            }
            if Instant::now() > ready_by {
                // Measured anyway: the tick loop and the recorder still carry every ship,
                // and the figures say how many the subscriber had.
                eprintln!(
                    "bench server: after {} s (--ready-timeout) the subscriber has states of \
                     {} and tokens of {} of {ships} ships; measuring anyway",
                    options.ready_timeout, now.distinct, now.alive
                );
                break;
            }
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
        tokio::time::sleep(Duration::from_secs_f64(options.warmup)).await;

        let s0 = stats.snapshot();
        let h0 = stats.lateness().snapshot();
        let busy0 = stats.busy_ns();
        let profile = options
            .profile_stages
            .then(super::profile::Profile::start)
            .transpose()?;
        let f0 = frames_written(http).await?;
        let r0 = sub.next().await?;
        let sub_cpu0 = sub.cpu_seconds()?;
        let (cpu0, rss0, w0) = (cpu_seconds()?, rss_mb()?, Instant::now());

        let rss = rss_over(w0, seconds, || {
            if presence_ready_s.is_none() && sub.latest()?.unwrap_or_default().alive >= ships as i64
            {
                presence_ready_s = Some(r3(t0.elapsed().as_secs_f64()));
            }
            Ok(())
        })
        .await?;

        let (cpu1, rss1, wall) = (cpu_seconds()?, rss_mb()?, w0.elapsed().as_secs_f64());
        let sub_cpu = sub.cpu_seconds()? - sub_cpu0;
        let s1 = stats.snapshot();
        let h = stats.lateness().snapshot().since(&h0);
        let busy = stats.busy_ns() - busy0;
        let ticks_run = s1.tick - s0.tick;
        let cpu = cpu1 - cpu0;
        let ship_ticks = (ticks_run.max(1) as f64) * ships as f64;
        let profiled = profile.map(|p| p.since(cpu, ship_ticks)).transpose()?;
        let f1 = frames_written(http).await?;
        let r1 = sub.next().await?;
        // The window's ticks but the two at either end (a frame's tick and the loop's
        // count may differ by one), counted exactly from the binary frames.
        let counted_ticks = (s0.tick + 2)..=s1.tick.saturating_sub(2).max(s0.tick + 2);
        let ticks_counted = counted_ticks.end() - counted_ticks.start() + 1;
        let expected = ticks_counted * ships as u64;
        let in_ticks = sub.received_in(counted_ticks.clone()).await?;
        drop(sub);
        let ms = |d: Duration| r3(d.as_secs_f64() * 1e3);
        let recorded_per_s = (f1 - f0) as f64 * ships as f64 / wall;
        let received_per_s = (r1.received - r0.received) as f64 / (r1.t_s - r0.t_s);
        anyhow::Ok(ServerFigures {
            ships,
            hz,
            seconds: r3(wall),
            ticks_run,
            ticks_late: s1.late_ticks - s0.late_ticks,
            tick_lateness_p50_ms: ms(h.quantile(0.5)),
            tick_lateness_p99_ms: ms(h.quantile(0.99)),
            tick_lateness_max_ms: ms(h.max()),
            states_recorded_per_s: r3(recorded_per_s),
            states_received_per_s: r3(received_per_s),
            mcap_bytes_per_state: 0.0,
            cpu_percent: r3(cpu / wall * 100.0),
            peak_rss_mb: 0.0,
            rss_growth_mb: r3(rss1 - rss0),
            rss_mb_first_quarter: r3(rss.first_quarter),
            rss_mb_last_quarter: r3(rss.last_quarter),
            rss_growth_last_30s_mb: rss.last_30s.map(|(a, b)| r3(b - a)),
            rss_growth_last_30s_percent: rss.last_30s.map(|(a, b)| r3((b - a) / a * 100.0)),
            per_ship_state_keys: options.per_ship_state_keys,
            subscribe: options.subscribe.clone(),
            fleet_encoding: options.fleet_encoding.clone(),
            chunk_size_bytes,
            states_received_ratio: match in_ticks {
                Some(received) => r4(received as f64 / expected.max(1) as f64),
                None => r3(received_per_s
                    / (ticks_run as f64 * ships as f64 / wall).max(f64::MIN_POSITIVE)),
            },
            states_missing: in_ticks.map(|received| expected.saturating_sub(received)),
            ticks_counted: in_ticks.map(|_| ticks_counted),
            fleet_samples_per_s: r3(
                (r1.fleet_samples - r0.fleet_samples) as f64 / (r1.t_s - r0.t_s)
            ),
            subscriber_bad_samples: r1.bad_samples - r0.bad_samples,
            subscriber_cpu_percent: r3(sub_cpu / wall * 100.0),
            startup_ms: r3(startup_ms),
            subscriber_ready_s,
            presence_ready_s,
            subscriber_ships_alive: r1.alive,
            subscriber_ships_seen: r1.distinct,
            ticks_late_before_window: s0.late_ticks,
            cpu_ms_per_tick: r3(cpu * 1e3 / ticks_run.max(1) as f64),
            cpu_us_per_ship_tick: r3(cpu * 1e6 / ship_ticks),
            tick_busy_ms_mean: r3(busy as f64 / 1e6 / ticks_run.max(1) as f64),
            recorder_frames_refused: refused(&s1, "recorder") - refused(&s0, "recorder"),
            recorder_queued_frames_start: recorder_queued(&s0, f0),
            recorder_queued_frames_end: recorder_queued(&s1, f1),
            zenoh_frames_refused: refused(&s1, "zenoh") - refused(&s0, "zenoh"),
            mcap_bytes: 0,
            states_recorded: 0,
            stages_us_per_ship_tick: profiled.as_ref().map(|p| p.stages.clone()),
            threads_us_per_ship_tick: profiled.map(|p| p.threads),
        })
    }
    .await;
    let path = server.recording_path().map(ToOwned::to_owned);
    let peak = peak_rss_mb()?;
    let shutdown = server.shutdown().await;
    let mut figures = result?;
    shutdown.context("server shutdown")?;
    let path = path.context("the server recorded nothing")?;
    let bytes = std::fs::metadata(&path)?.len();
    let end = stats.snapshot();
    let recorder = end
        .sinks
        .iter()
        .find(|s| s.name.contains("recorder"))
        .context("no recorder sink")?;
    let states = (recorder.offered - recorder.refused) * ships as u64;
    figures.peak_rss_mb = r3(peak);
    figures.mcap_bytes = bytes;
    figures.states_recorded = states;
    figures.mcap_bytes_per_state = r3(bytes as f64 / states.max(1) as f64);
    Ok(figures)
}
