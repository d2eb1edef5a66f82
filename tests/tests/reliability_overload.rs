//! Overload: helm floods over HTTP and Zenoh, the order-rate limit and the cap on HTTP
//! connections, against the real server started in-process on free loopback ports.
//!
//! The flood test measures what matters to the other bridges: the lateness of the other
//! ships' ticks (each state's wall time against the fixed tick grid, from a Zenoh
//! subscriber) before and during a flood of one ship's helm from several HTTP connections
//! and a Zenoh session at once, and that none of their states goes missing. The figures
//! are printed (`--nocapture`) for the README; the bounds asserted are generous, since
//! the machine is shared and this is a debug build, but a tick loop that waited on the
//! flood (a lock held across it, a queue it blocked on) would miss them by far.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use client_proto::ShipState;
use serde_json::{json, Value};
use tokio::io::{AsyncReadExt as _, AsyncWriteExt as _};
use wheelhouse::access::{Role, TokenSpec};
use wheelhouse::config::{InitialShip, ServerConfig};
use wheelhouse::server::{self, RunningServer};
use wheelhouse_tests::{free_port, http_client, zenoh_client};

const TICK_HZ: f64 = 20.0;
const PATIENCE: Duration = Duration::from_secs(30);

fn ship(id: &str, lon: f64) -> InitialShip {
    InitialShip {
        id: Some(id.into()),
        model: "kvlcc2".into(),
        lat_deg: Some(35.4),
        lon_deg: Some(lon),
        approach: true,
        ..Default::default()
    }
}

fn config(zenoh: bool) -> ServerConfig {
    let mut c = ServerConfig::default();
    c.http.listen = "127.0.0.1:0".parse().unwrap();
    c.zenoh.enabled = zenoh;
    c.zenoh.listen = vec![format!("tcp/127.0.0.1:{}", free_port())];
    c.recording.enabled = false;
    c.session.tick_hz = TICK_HZ;
    c.ships = vec![
        ship("victim", 139.80),
        ship("other-1", 139.82),
        ship("other-2", 139.84),
        ship("other-3", 139.86),
    ];
    c
}

fn client() -> reqwest::Client {
    http_client(PATIENCE)
}

async fn helm(http: &reqwest::Client, base: &str, id: &str, rudder: f64) -> (u16, Value) {
    let r = http
        .post(format!("{base}/api/v1/ships/{id}/helm"))
        .body(json!({ "rudder_deg": rudder }).to_string())
        .send()
        .await
        .expect("the server answers");
    let status = r.status().as_u16();
    (status, r.json().await.unwrap_or(Value::Null))
}

async fn ship_state(http: &reqwest::Client, base: &str, id: &str) -> ShipState {
    http.get(format!("{base}/api/v1/ships/{id}"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn excess_orders_get_429_per_connection_and_per_token() {
    let mut c = config(false);
    c.limits.orders_per_s = 10.0;
    c.limits.burst = 5;
    let server = server::start(c).await.unwrap();
    let base = format!("http://{}", server.http_addr);

    // One connection (a raw keep-alive stream: a pooled client may open more) sending
    // as fast as it can for about a second.
    let mut stream = tokio::net::TcpStream::connect(server.http_addr)
        .await
        .unwrap();
    let started = Instant::now();
    let (mut accepted, mut limited, mut last_accepted) = (0u32, 0u32, None);
    for i in 0..400 {
        let rudder = (i % 30) as f64;
        let body = json!({ "rudder_deg": rudder }).to_string();
        let request = format!(
            "POST /api/v1/ships/victim/helm HTTP/1.1\r\nhost: {}\r\ncontent-length: {}\r\n\r\n{body}",
            server.http_addr,
            body.len()
        );
        stream.write_all(request.as_bytes()).await.unwrap();
        let response = read_response(&mut stream).await;
        let status: u16 = response[9..12].parse().unwrap();
        let body: Value = serde_json::from_str(response.split_once("\r\n\r\n").unwrap().1).unwrap();
        match status {
            202 => {
                accepted += 1;
                last_accepted = Some(rudder);
            }
            429 => {
                limited += 1;
                assert_eq!(body["error"]["code"], "rate_limited", "{body}");
                assert!(body["error"]["message"]
                    .as_str()
                    .unwrap()
                    .contains("http:127.0.0.1:"));
            }
            s => panic!("unexpected {s}: {body}"),
        }
        if started.elapsed() > Duration::from_secs(1) {
            break;
        }
    }
    let elapsed = started.elapsed().as_secs_f64();
    let allowed = 5.0 + 10.0 * elapsed + 1.0;
    println!(
        "rate limit 10/s burst 5, one connection: {} orders in {elapsed:.2} s, {accepted} accepted (≤ {allowed:.1} allowed), {limited} refused with 429",
        accepted + limited
    );
    assert!(accepted >= 5, "the burst gets through: {accepted}");
    assert!(f64::from(accepted) <= allowed, "{accepted} > {allowed}");
    assert!(limited > 0);
    let flooder = client();
    // A refused order changed nothing: the ordered rudder is the last accepted one.
    tokio::time::sleep(Duration::from_millis(200)).await;
    let state = ship_state(&flooder, &base, "victim").await;
    assert_eq!(Some(state.rudder_order_deg), last_accepted);

    // Another connection (another client, without tokens) has its own bucket.
    let (status, body) = helm(&client(), &base, "other-1", 5.0).await;
    assert_eq!(status, 202, "{body}");
    server.shutdown().await.unwrap();

    // With tokens, every connection presenting one token is one client.
    let mut c = config(false);
    c.limits.orders_per_s = 1.0;
    c.limits.burst = 3;
    c.access.tokens = vec![TokenSpec {
        name: "boss".into(),
        role: Role::Instructor,
        token: Some("instructor-secret".into()),
        ships: vec![],
    }];
    let server = server::start(c).await.unwrap();
    let base = format!("http://{}", server.http_addr);
    let mut statuses = Vec::new();
    for _ in 0..5 {
        // A new connection each time: no escape from the token's bucket.
        let r = client()
            .post(format!("{base}/api/v1/ships/victim/helm"))
            .bearer_auth("instructor-secret")
            .body(r#"{"rps": 1.0}"#)
            .send()
            .await
            .unwrap();
        statuses.push(r.status().as_u16());
    }
    assert_eq!(statuses[..3], [202, 202, 202]);
    assert_eq!(statuses[3..], [429, 429], "{statuses:?}");
    server.shutdown().await.unwrap();
}

/// Reads one HTTP response (headers and a content-length body) from a raw stream.
async fn read_response(stream: &mut tokio::net::TcpStream) -> String {
    let mut buf = Vec::new();
    let mut chunk = [0u8; 4096];
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        let n = tokio::time::timeout(Duration::from_secs(10), stream.read(&mut chunk))
            .await
            .expect("a response")
            .unwrap();
        buf.extend_from_slice(&chunk[..n]);
        let text = String::from_utf8_lossy(&buf).into_owned();
        if let Some((head, body)) = text.split_once("\r\n\r\n") {
            let len = head
                .lines()
                .find_map(|l| {
                    l.to_ascii_lowercase()
                        .strip_prefix("content-length:")
                        .map(|v| v.trim().parse::<usize>().unwrap())
                })
                .unwrap_or(0);
            if body.len() >= len {
                return text;
            }
        }
        if n == 0 || Instant::now() > deadline {
            return text;
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn connections_beyond_the_cap_are_answered_503_and_closed() {
    let mut c = config(false);
    c.limits.max_http_connections = 3;
    let server = server::start(c).await.unwrap();
    let addr = server.http_addr;
    let request = format!("GET /api/v1/ships/victim HTTP/1.1\r\nhost: {addr}\r\n\r\n");
    // Three keep-alive connections, each served once and held open.
    let mut held = Vec::new();
    for _ in 0..3 {
        let mut s = tokio::net::TcpStream::connect(addr).await.unwrap();
        s.write_all(request.as_bytes()).await.unwrap();
        let r = read_response(&mut s).await;
        assert!(r.starts_with("HTTP/1.1 200"), "{r}");
        held.push(s);
    }
    let mut extra = tokio::net::TcpStream::connect(addr).await.unwrap();
    let _ = extra.write_all(request.as_bytes()).await;
    let r = read_response(&mut extra).await;
    assert!(r.starts_with("HTTP/1.1 503"), "{r}");
    let body: Value = serde_json::from_str(r.split_once("\r\n\r\n").unwrap().1).unwrap();
    assert_eq!(body["error"]["code"], "too_many_connections", "{body}");
    println!(
        "connection cap 3: the 4th connection got {}",
        r.lines().next().unwrap()
    );
    // Closing one frees its place.
    drop(held.pop());
    let deadline = Instant::now() + PATIENCE;
    loop {
        let mut s = tokio::net::TcpStream::connect(addr).await.unwrap();
        s.write_all(request.as_bytes()).await.unwrap();
        let r = read_response(&mut s).await;
        if r.starts_with("HTTP/1.1 200") {
            break;
        }
        assert!(
            Instant::now() < deadline,
            "the freed place never came back: {r}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    drop(held);
    server.shutdown().await.unwrap();
}

/// Per ship: (tick, wall time) of every state seen.
type Seen = Arc<Mutex<BTreeMap<String, Vec<(u64, u64)>>>>;

fn lateness_ms(samples: &[(u64, u64)], period_ms: f64, offset: f64) -> Vec<f64> {
    samples
        .iter()
        .map(|&(tick, wall)| wall as f64 - tick as f64 * period_ms - offset)
        .collect()
}

fn percentile(mut v: Vec<f64>, p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

async fn late_ticks(http: &reqwest::Client, base: &str) -> u64 {
    let h: Value = http
        .get(format!("{base}/health"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    h["late_ticks"].as_u64().unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_helm_flood_over_both_transports_does_not_delay_the_other_ships() {
    let c = config(true);
    let endpoint = c.zenoh.listen[0].clone();
    let server: RunningServer = server::start(c).await.unwrap();
    let base = format!("http://{}", server.http_addr);
    let period_ms = 1000.0 / TICK_HZ;

    let zenoh = zenoh_client(&endpoint).await;
    let seen: Seen = Arc::default();
    let recording = Arc::new(AtomicBool::new(false));
    let sink = seen.clone();
    let on = recording.clone();
    let _sub = zenoh
        .declare_subscriber("wheelhouse/ships/*/state")
        .callback(move |sample| {
            if !on.load(Ordering::Relaxed) {
                return;
            }
            let s: ShipState = serde_json::from_slice(&sample.payload().to_bytes()).unwrap();
            sink.lock()
                .unwrap()
                .entry(s.id)
                .or_default()
                .push((s.tick, s.wall_time_unix_ms));
        })
        .await
        .unwrap();
    let publisher = zenoh
        .declare_publisher("wheelhouse/ships/victim/helm")
        .await
        .unwrap();
    let deadline = Instant::now() + PATIENCE;
    while !publisher.matching_status().await.unwrap().matching() {
        assert!(
            Instant::now() < deadline,
            "the helm subscriber never matched"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }

    // Baseline: two quiet seconds.
    let http = client();
    recording.store(true, Ordering::Relaxed);
    let late_before = late_ticks(&http, &base).await;
    tokio::time::sleep(Duration::from_secs(2)).await;
    let baseline = std::mem::take(&mut *seen.lock().unwrap());
    let late_mid = late_ticks(&http, &base).await;

    // Flood: four HTTP connections and one Zenoh session on the victim's helm, 4 s.
    let stop = Arc::new(AtomicBool::new(false));
    let http_sent = Arc::new(AtomicU64::new(0));
    let http_limited = Arc::new(AtomicU64::new(0));
    let http_busy = Arc::new(AtomicU64::new(0));
    let mut flooders = Vec::new();
    for _ in 0..4 {
        let (stop, sent, limited, busy, base) = (
            stop.clone(),
            http_sent.clone(),
            http_limited.clone(),
            http_busy.clone(),
            base.clone(),
        );
        flooders.push(tokio::spawn(async move {
            let http = client();
            let mut i = 0u64;
            while !stop.load(Ordering::Relaxed) {
                let (status, body) = helm(&http, &base, "victim", (i % 70) as f64 - 35.0).await;
                // 503 server_busy: the queue into the tick loop is full (of the Zenoh
                // flood's orders), refused at once rather than waited on.
                assert!(
                    status == 202
                        || status == 429
                        || (status == 503 && body["error"]["code"] == "server_busy"),
                    "{status} {body}"
                );
                sent.fetch_add(1, Ordering::Relaxed);
                limited.fetch_add(u64::from(status == 429), Ordering::Relaxed);
                busy.fetch_add(u64::from(status == 503), Ordering::Relaxed);
                i += 1;
            }
        }));
    }
    let zenoh_sent = {
        let stop = stop.clone();
        tokio::spawn(async move {
            let mut n = 0u64;
            while !stop.load(Ordering::Relaxed) {
                let rudder = (n % 70) as f64 - 35.0;
                publisher
                    .put(json!({ "rudder_deg": rudder }).to_string())
                    .await
                    .unwrap();
                n += 1;
                if n.is_multiple_of(64) {
                    tokio::task::yield_now().await;
                }
            }
            n
        })
    };
    let flood_s = 4.0;
    // Meanwhile the bridge of another ship sends an order every 100 ms.
    let flood_end = Instant::now() + Duration::from_secs_f64(flood_s);
    let mut bystander = BTreeMap::<u16, u32>::new();
    while Instant::now() < flood_end {
        let (status, _) = helm(&http, &base, "other-2", 3.0).await;
        *bystander.entry(status).or_default() += 1;
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    stop.store(true, Ordering::Relaxed);
    let zenoh_sent = zenoh_sent.await.unwrap();
    for f in flooders {
        f.await.unwrap();
    }
    recording.store(false, Ordering::Relaxed);
    let flood = std::mem::take(&mut *seen.lock().unwrap());
    let late_after = late_ticks(&http, &base).await;

    // The grid offset (wall time of tick 0) from the quietest baseline sample.
    let offset = baseline
        .values()
        .flatten()
        .map(|&(tick, wall)| wall as f64 - tick as f64 * period_ms)
        .fold(f64::INFINITY, f64::min);
    let others = ["other-1", "other-2", "other-3"];
    let mut report = Vec::new();
    for (name, window) in [("quiet", &baseline), ("flood", &flood)] {
        let mut all = Vec::new();
        for id in others {
            let samples = &window[id];
            // Every tick of the window, none missing (the subscriber is reliable).
            let ticks: Vec<u64> = samples.iter().map(|s| s.0).collect();
            let (first, last) = (ticks[0], *ticks.last().unwrap());
            assert_eq!(
                ticks,
                (first..=last).collect::<Vec<_>>(),
                "{name}: {id} lost states"
            );
            all.extend(lateness_ms(samples, period_ms, offset));
        }
        let (p50, p99, max) = (
            percentile(all.clone(), 0.5),
            percentile(all.clone(), 0.99),
            percentile(all.clone(), 1.0),
        );
        println!(
            "{name}: {} states of the other 3 ships, tick lateness p50 {p50:.1} ms, p99 {p99:.1} ms, max {max:.1} ms",
            all.len()
        );
        report.push((p50, p99, max, all.len()));
    }
    let sent = http_sent.load(Ordering::Relaxed);
    let limited = http_limited.load(Ordering::Relaxed);
    let busy = http_busy.load(Ordering::Relaxed);
    println!(
        "flood {flood_s} s: HTTP {sent} orders ({:.0}/s, {limited} refused 429, {busy} refused 503), Zenoh {zenoh_sent} puts ({:.0}/s); late ticks quiet {} flood {}; another ship's bridge meanwhile got {bystander:?}",
        sent as f64 / flood_s,
        zenoh_sent as f64 / flood_s,
        late_mid - late_before,
        late_after - late_mid
    );
    assert!(sent > 100 && zenoh_sent > 1000, "the flood was not a flood");
    assert!(limited > 0, "the HTTP flood was not limited");
    // About 4 s at 20 Hz for each of three ships: none held up enough to fall far behind.
    let (_, p99, max, count) = report[1];
    assert!(
        count as f64 >= 3.0 * TICK_HZ * (flood_s - 0.5),
        "{count} states"
    );
    assert!(p99 < 100.0, "p99 lateness {p99} ms under the flood");
    assert!(max < 500.0, "max lateness {max} ms under the flood");
    // The victim's helm still works once the flood is over.
    tokio::time::sleep(Duration::from_millis(1100)).await;
    let (status, body) = helm(&http, &base, "victim", 7.0).await;
    assert_eq!(status, 202, "{body}");
    zenoh.close().await.unwrap();
    server.shutdown().await.unwrap();
}

/// A Zenoh subscriber that stops reading (its callback blocks, so its session reads
/// nothing and the server's sends back up) while 200 ships publish: the tick loop, the
/// recorder and a healthy subscriber see no difference.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_stalled_zenoh_subscriber_blocks_neither_the_tick_nor_the_recorder() {
    let mut c = config(true);
    let dir = std::env::temp_dir().join(format!(
        "wheelhouse-stall-{}-{}",
        std::process::id(),
        Instant::now().elapsed().as_nanos()
    ));
    c.recording.enabled = true;
    c.recording.dir = dir.clone();
    c.ships = (0..200)
        .map(|i| ship(&format!("s{i:03}"), 139.80 + i as f64 * 0.001))
        .collect();
    let endpoint = c.zenoh.listen[0].clone();
    let server = server::start(c).await.unwrap();
    let base = format!("http://{}", server.http_addr);
    let period_ms = 1000.0 / TICK_HZ;
    let open = || async { zenoh_client(&endpoint).await };
    let stalled = open().await;
    let healthy = open().await;
    let stall_s = 5.0;
    let stalled_once = Arc::new(AtomicBool::new(false));
    let flag = stalled_once.clone();
    let _stuck = stalled
        .declare_subscriber("wheelhouse/ships/*/state")
        .callback(move |_| {
            if !flag.swap(true, Ordering::SeqCst) {
                std::thread::sleep(Duration::from_secs_f64(stall_s));
            }
        })
        .await
        .unwrap();
    let seen: Arc<Mutex<Vec<(u64, u64)>>> = Arc::default();
    let sink = seen.clone();
    let _watch = healthy
        .declare_subscriber("wheelhouse/ships/s199/state")
        .callback(move |sample| {
            let s: ShipState = serde_json::from_slice(&sample.payload().to_bytes()).unwrap();
            sink.lock().unwrap().push((s.tick, s.wall_time_unix_ms));
        })
        .await
        .unwrap();
    let http = client();
    let deadline = Instant::now() + PATIENCE;
    while !stalled_once.load(Ordering::SeqCst) {
        assert!(
            Instant::now() < deadline,
            "the stalled subscriber never got a state"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let late_before = late_ticks(&http, &base).await;
    seen.lock().unwrap().clear();
    tokio::time::sleep(Duration::from_secs_f64(stall_s - 0.5)).await;
    let window = std::mem::take(&mut *seen.lock().unwrap());
    let late_after = late_ticks(&http, &base).await;
    let health: Value = http
        .get(format!("{base}/health"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let offset = window
        .iter()
        .map(|&(t, w)| w as f64 - t as f64 * period_ms)
        .fold(f64::INFINITY, f64::min);
    let lateness = lateness_ms(&window, period_ms, offset);
    let expected = (stall_s - 0.5) * TICK_HZ;
    println!(
        "stalled subscriber, 200 ships: healthy subscriber got {} of ~{expected:.0} states, lateness spread p99 {:.1} ms, late ticks {}, recorder dropped {} frames",
        window.len(),
        percentile(lateness.clone(), 0.99),
        late_after - late_before,
        health["recording"]["frames_dropped"]
    );
    assert!(
        window.len() as f64 >= 0.8 * expected,
        "{} states",
        window.len()
    );
    let ticks: Vec<u64> = window.iter().map(|s| s.0).collect();
    assert!(
        ticks.windows(2).all(|w| w[1] == w[0] + 1),
        "the healthy subscriber lost states"
    );
    assert_eq!(health["recording"]["state"], "ok");
    assert_eq!(health["recording"]["frames_dropped"], 0, "{health}");
    stalled.close().await.unwrap();
    healthy.close().await.unwrap();
    server.shutdown().await.unwrap();
    let _ = std::fs::remove_dir_all(&dir);
}
