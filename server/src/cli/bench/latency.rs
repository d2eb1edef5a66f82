//! `wheelhouse bench latency`: how long a helm order takes to show in the published state.
//!
//! A server runs in this process with `--ships` ships (recording and Zenoh on, as in a
//! session); a Zenoh client session of its own, connected over loopback TCP, puts helm
//! orders to the first ship, each at a random phase of the tick, and watches that ship's
//! published states. An order's latency is from its put to the arrival of the first state
//! whose `rudder_order_deg` is the order's. Part of that is by design: an order waits for
//! the next tick boundary (up to one period). `excess_over_tick_*` is the latency less that
//! wait: from the start of the tick that applied the order to the state's arrival (the
//! tick's work, publication and delivery). An order put too close to a boundary to reach
//! the loop in time waits one tick more: `missed_tick_orders` counts those, and
//! `excess_over_first_boundary_*` is the stricter figure that counts that extra period as
//! excess (from the first tick start after the put). Tick starts come from the states
//! themselves (`wall_time_unix_ms`, stamped as the tick starts, on the bench's clock), so
//! the excess is to 1 ms (the stamp's resolution, which can only overstate it).

use std::time::{Duration, SystemTime, UNIX_EPOCH};

use anyhow::{bail, Context};
use client_proto::ShipState;
use serde_json::json;

use super::measure::{free_port, print, quantile, r3};
use super::server::{check_options, config, runtime, RunOptions};
use crate::sim::TickSchedule;
use crate::zenoh_io::{zenoh_config, Keys, ZenohSettings};

#[derive(Debug, Clone, clap::Args)]
pub struct LatencyArgs {
    /// Ships in the session (orders go to the first).
    #[arg(long, value_name = "N", default_value_t = 10)]
    pub ships: usize,
    /// Ticks per second.
    #[arg(long, value_name = "H", default_value_t = 10.0)]
    pub hz: f64,
    /// Orders to time.
    #[arg(long, value_name = "K", default_value_t = 100)]
    pub orders: usize,
    #[command(flatten)]
    pub run: RunOptions,
    /// One JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// How long one order may take to show before the bench gives up.
const ORDER_TIMEOUT: Duration = Duration::from_secs(5);

pub fn run(args: LatencyArgs) -> anyhow::Result<()> {
    if args.ships == 0 {
        bail!("--ships: must be at least 1");
    }
    if args.orders == 0 {
        bail!("--orders: must be at least 1");
    }
    let schedule = TickSchedule::new(args.hz, crate::physics::DEFAULT_DT_S)
        .map_err(|e| anyhow::anyhow!("--hz: {e}"))?;
    check_options(&args.run)?;
    let base = args
        .run
        .record_dir
        .clone()
        .unwrap_or_else(std::env::temp_dir);
    let dir = base.join(format!("wheelhouse-bench-latency-{}", std::process::id()));
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let result = runtime()?.block_on(measure(&args, schedule.period(), &dir));
    let _ = std::fs::remove_dir_all(&dir);
    print(&result?, args.json);
    Ok(())
}

/// A small xorshift generator: the order phases need spread, not statistical quality.
struct Phases(u64);

impl Phases {
    fn next(&mut self, period: Duration) -> Duration {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        period.mul_f64((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

async fn measure(
    args: &LatencyArgs,
    period: Duration,
    dir: &std::path::Path,
) -> anyhow::Result<serde_json::Value> {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port()?);
    let config = config(args.ships, args.hz, &args.run.ship, &endpoint, dir)?;
    let ship = config.ships[0]
        .id
        .clone()
        .context("the bench ships have ids")?;
    let server = crate::server::start(config).await.context("server start")?;
    let result = orders(args, period, &endpoint, &ship).await;
    let shutdown = server.shutdown().await;
    let out = result?;
    shutdown.context("server shutdown")?;
    Ok(out)
}

fn unix_ms(t: SystemTime) -> f64 {
    t.duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64() * 1e3)
}

async fn orders(
    args: &LatencyArgs,
    period: Duration,
    endpoint: &str,
    ship: &str,
) -> anyhow::Result<serde_json::Value> {
    let keys = Keys::new("wheelhouse")?;
    let client = zenoh::open(zenoh_config(&ZenohSettings {
        mode: "client".into(),
        listen: vec![],
        connect: vec![endpoint.to_owned()],
        ..ZenohSettings::default()
    })?)
    .await
    .map_err(anyhow::Error::from_boxed)?;
    // (rudder order in force, the tick's start in Unix ms, arrival in Unix ms)
    let (tx, mut states) = tokio::sync::mpsc::unbounded_channel::<(f64, f64, f64)>();
    let _sub = client
        .declare_subscriber(keys.state(ship))
        .callback(move |sample| {
            let at = unix_ms(SystemTime::now());
            if let Ok(s) = serde_json::from_slice::<ShipState>(&sample.payload().to_bytes()) {
                let _ = tx.send((s.rudder_order_deg, s.wall_time_unix_ms as f64, at));
            }
        })
        .await
        .map_err(anyhow::Error::from_boxed)?;
    // The ship's states flowing means its helm subscriber is declared too (same step).
    tokio::time::timeout(
        Duration::from_secs_f64(args.run.ready_timeout),
        states.recv(),
    )
    .await
    .context("no state of the bench ship arrived (--ready-timeout)")?;
    tokio::time::sleep(Duration::from_secs_f64(args.run.warmup)).await;

    let helm = keys.helm(ship);
    let mut phases = Phases(0x9E37_79B9_7F4A_7C15 ^ u64::from(std::process::id()));
    let (mut latency, mut wait, mut excess) = (Vec::new(), Vec::new(), Vec::new());
    let (mut strict, mut missed_ticks) = (Vec::new(), 0usize);
    // Order 0 is a warm-up (first put on a fresh route), not counted.
    for k in 0..=args.orders {
        tokio::time::sleep(phases.next(period)).await;
        while states.try_recv().is_ok() {}
        // Alternate sides so that every order differs from the one in force.
        let rudder = if k % 2 == 0 { 10.0 } else { -10.0 } + (k % 5) as f64;
        let body = json!({ "rudder_deg": rudder }).to_string();
        let put_at = unix_ms(SystemTime::now());
        client
            .put(&helm, body)
            .await
            .map_err(anyhow::Error::from_boxed)?;
        let (tick_start, seen_at) = tokio::time::timeout(ORDER_TIMEOUT, async {
            while let Some((order, tick_start, at)) = states.recv().await {
                if order == rudder {
                    return Some((tick_start, at));
                }
            }
            None
        })
        .await
        .ok()
        .flatten()
        .with_context(|| format!("order {k} never showed in a state within {ORDER_TIMEOUT:?}"))?;
        if k == 0 {
            continue;
        }
        // The first tick start after the put: the applying tick's, less whole periods.
        let p = period.as_secs_f64() * 1e3;
        let missed = ((tick_start - put_at) / p).floor().max(0.0);
        let boundary = (tick_start - missed * p).max(put_at);
        if missed > 0.0 {
            missed_ticks += 1;
        }
        latency.push(seen_at - put_at);
        wait.push(tick_start.max(put_at) - put_at);
        excess.push((seen_at - tick_start.max(put_at)).max(0.0));
        strict.push((seen_at - boundary).max(0.0));
    }
    drop(_sub);
    let _ = client.close().await;
    Ok(json!({
        "ships": args.ships,
        "hz": args.hz,
        "orders": args.orders,
        "helm_latency_p50_ms": r3(quantile(&latency, 0.5)),
        "helm_latency_p99_ms": r3(quantile(&latency, 0.99)),
        "helm_latency_max_ms": r3(quantile(&latency, 1.0)),
        "tick_wait_p50_ms": r3(quantile(&wait, 0.5)),
        "tick_wait_max_ms": r3(quantile(&wait, 1.0)),
        "excess_over_tick_p50_ms": r3(quantile(&excess, 0.5)),
        "excess_over_tick_p99_ms": r3(quantile(&excess, 0.99)),
        "excess_over_tick_max_ms": r3(quantile(&excess, 1.0)),
        "missed_tick_orders": missed_ticks,
        "excess_over_first_boundary_p50_ms": r3(quantile(&strict, 0.5)),
        "excess_over_first_boundary_p99_ms": r3(quantile(&strict, 0.99)),
        "period_ms": r3(period.as_secs_f64() * 1e3),
    }))
}
