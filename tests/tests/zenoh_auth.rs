//! Zenoh's own security on a real server: user/password authentication, the example access
//! control that keeps observers off the helm, and the shipped example configs.
//!
//! Each test starts a whole server (`wheelhouse::server::start`) on free loopback ports,
//! recording into a temp dir, and talks to it from separate Zenoh client sessions, as a
//! bridge station or an observer's screen would. Helm orders are checked where they end
//! up: the ship's `rudder_order_deg` read back over HTTP.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use client_proto::{HelmAck, ShipState};
use serde_json::Value;
use wheelhouse::config::{self, ServerConfig};
use wheelhouse::server::{self, RunningServer};
use wheelhouse::zenoh_io::{zenoh_config, ZenohSettings};
use wheelhouse_tests::{free_port, http_client};
use zenoh::Session;

const PATIENCE: Duration = Duration::from_secs(20);
/// The ship of the default fleet the tests steer.
const SHIP: &str = "kvlcc2";

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(path)
}

/// A directory of its own for each use (the tests run in parallel), removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(what: &str) -> TempDir {
        static COUNT: AtomicU64 = AtomicU64::new(0);
        let dir = std::env::temp_dir().join(format!(
            "wheelhouse-zenoh-auth-{}-{what}-{}",
            std::process::id(),
            COUNT.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Paths in a shipped config are relative to the repository root (where the server is
/// run from); the tests run in `tests/`.
fn rooted(path: &mut Option<PathBuf>) {
    if let Some(p) = path.as_mut() {
        if p.is_relative() {
            *p = repo(p.to_str().unwrap());
        }
    }
}

fn load_example(name: &str) -> ServerConfig {
    let mut config = config::load(Some(&repo(&format!("config/examples/{name}")))).unwrap();
    rooted(&mut config.zenoh.dictionary_file);
    rooted(&mut config.zenoh.config_file);
    rooted(&mut config.ships_dir);
    config
}

struct Running {
    server: RunningServer,
    endpoint: String,
    base: String,
    http: reqwest::Client,
    _dir: TempDir,
}

/// `config` on free ports, recording into a temp dir, the default fleet at 20 Hz.
async fn start(mut config: ServerConfig) -> Running {
    let dir = TempDir::new("recording");
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    config.http.listen = "127.0.0.1:0".parse().unwrap();
    config.zenoh.listen = vec![endpoint.clone()];
    config.recording.dir = dir.0.clone();
    config.session.tick_hz = 20.0;
    let server = server::start(config).await.expect("the server starts");
    let base = format!("http://{}/api/v1", server.http_addr);
    let http = http_client(PATIENCE);
    Running {
        server,
        endpoint,
        base,
        http,
        _dir: dir,
    }
}

impl Running {
    fn client_settings(&self, login: Option<(&str, &str)>) -> ZenohSettings {
        ZenohSettings {
            mode: "client".into(),
            listen: vec![],
            connect: vec![self.endpoint.clone()],
            user: login.map(|(u, _)| u.to_owned()),
            password: login.map(|(_, p)| p.to_owned()),
            ..ZenohSettings::default()
        }
    }

    /// A client session; `Err` with zenoh's message if it is refused.
    async fn open(&self, login: Option<(&str, &str)>) -> Result<Session, String> {
        let config = zenoh_config(&self.client_settings(login)).unwrap();
        tokio::time::timeout(PATIENCE, zenoh::open(config))
            .await
            .expect("zenoh::open answers in time")
            .map_err(|e| e.to_string())
    }

    async fn rudder_order(&self) -> f64 {
        let state: Value = self
            .http
            .get(format!("{}/ships/{SHIP}", self.base))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        state["rudder_order_deg"].as_f64().unwrap()
    }

    async fn wait_for_rudder_order(&self, want: f64) {
        let waited = tokio::time::timeout(PATIENCE, async {
            loop {
                if self.rudder_order().await == want {
                    return;
                }
                tokio::time::sleep(Duration::from_millis(50)).await;
            }
        })
        .await;
        assert!(
            waited.is_ok(),
            "the rudder order never became {want} (it is {})",
            self.rudder_order().await
        );
    }
}

fn helm_key() -> String {
    format!("wheelhouse/ships/{SHIP}/helm")
}

fn rudder(deg: f64) -> String {
    serde_json::json!({ "rudder_deg": deg }).to_string()
}

/// The first state of the ship that `session` receives.
async fn first_state(session: &Session) -> ShipState {
    let sub = session
        .declare_subscriber(format!("wheelhouse/ships/{SHIP}/state"))
        .await
        .unwrap();
    let sample = tokio::time::timeout(PATIENCE, sub.recv_async())
        .await
        .expect("a state arrives")
        .unwrap();
    serde_json::from_slice(&sample.payload().to_bytes()).unwrap()
}

/// The replies to a helm query, waited for at most `timeout`: (acks, errors).
async fn helm_query(session: &Session, order: String, timeout: Duration) -> (Vec<HelmAck>, usize) {
    let replies = session
        .get(helm_key())
        .payload(order)
        .timeout(timeout)
        .await
        .unwrap();
    let (mut acks, mut errors) = (Vec::new(), 0);
    while let Ok(reply) = replies.recv_async().await {
        match reply.result() {
            Ok(sample) => acks.push(serde_json::from_slice(&sample.payload().to_bytes()).unwrap()),
            Err(_) => errors += 1,
        }
    }
    (acks, errors)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_session_must_log_in_as_a_listed_user() {
    let users = TempDir::new("users");
    let dictionary = users.0.join("users.txt");
    std::fs::write(
        &dictionary,
        "bridge1:good-secret\ninstructor:other-secret\n",
    )
    .unwrap();
    let mut config = ServerConfig::default();
    config.zenoh.dictionary_file = Some(dictionary);
    let running = start(config).await;

    // A listed user with the right password gets in: states arrive, orders reach the ship.
    let bridge = running
        .open(Some(("bridge1", "good-secret")))
        .await
        .expect("a listed user is let in");
    assert_eq!(first_state(&bridge).await.id, SHIP);
    assert_eq!(running.rudder_order().await, 0.0);
    bridge.put(helm_key(), rudder(10.0)).await.unwrap();
    running.wait_for_rudder_order(10.0).await;

    // A wrong password, an unknown user and no credentials at all: a client session's
    // open fails (zenoh refuses the handshake, and a client that reaches none of its
    // endpoints does not open), so nothing of the server's is ever seen.
    for (login, what) in [
        (Some(("bridge1", "wrong-secret")), "a wrong password"),
        (Some(("nobody", "good-secret")), "an unknown user"),
        (None, "no credentials"),
    ] {
        let refused = running.open(login).await;
        assert!(refused.is_err(), "{what} was let in");
        println!("{what}: {}", refused.err().unwrap());
    }
    // The refusals changed nothing for the session that is in.
    bridge.put(helm_key(), rudder(-5.0)).await.unwrap();
    running.wait_for_rudder_order(-5.0).await;

    bridge.close().await.unwrap();
    running.server.shutdown().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_example_acl_keeps_observers_off_the_helm() {
    let running = start(load_example("acl-server.toml")).await;
    let observer = running
        .open(Some(("observer", "change-me-observer")))
        .await
        .expect("the observer logs in");
    let bridge = running
        .open(Some(("bridge1", "change-me-bridge1")))
        .await
        .expect("the bridge logs in");

    // The observer watches: states reach it.
    assert_eq!(first_state(&observer).await.id, SHIP);
    assert_eq!(running.rudder_order().await, 0.0);

    // Its put and its query on the helm are dropped at the server's door: no order, no
    // answer. A second of ticks (20 Hz) is ample for an order that got through to show.
    observer.put(helm_key(), rudder(20.0)).await.unwrap();
    let (acks, errors) = helm_query(&observer, rudder(25.0), Duration::from_secs(2)).await;
    assert!(
        acks.is_empty() && errors == 0,
        "the observer's query was answered: {acks:?}, {errors} errors"
    );
    tokio::time::sleep(Duration::from_secs(1)).await;
    assert_eq!(
        running.rudder_order().await,
        0.0,
        "an observer order got through"
    );

    // The bridge's identical put and query do steer.
    bridge.put(helm_key(), rudder(20.0)).await.unwrap();
    running.wait_for_rudder_order(20.0).await;
    let (acks, _) = helm_query(&bridge, rudder(25.0), PATIENCE).await;
    assert_eq!(acks.len(), 1, "the bridge's query is acknowledged");
    assert_eq!(acks[0].order.rudder_deg, Some(25.0));
    running.wait_for_rudder_order(25.0).await;

    observer.close().await.unwrap();
    bridge.close().await.unwrap();
    running.server.shutdown().await.unwrap();
}

#[test]
fn every_shipped_example_config_loads_and_keeps_the_network_rule() {
    let mut tomls: Vec<PathBuf> = std::fs::read_dir(repo("config/examples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    tomls.sort();
    assert!(!tomls.is_empty());
    for path in tomls {
        let name = path.file_name().unwrap().to_str().unwrap();
        let config = load_example(name);
        config.check().unwrap_or_else(|e| panic!("{name}: {e:#}"));
        let z = &config.zenoh;
        assert!(!z.multicast_scouting && !z.gossip_scouting, "{name}");
        for endpoint in z.listen.iter().chain(&z.connect) {
            assert!(endpoint.starts_with("tcp/127.0.0.1:"), "{name}: {endpoint}");
        }
        // With its Zenoh file under it, as the server builds it.
        let zenoh = zenoh_config(z).unwrap_or_else(|e| panic!("{name}: {e:#}"));
        for key in ["scouting/multicast/enabled", "scouting/gossip/enabled"] {
            assert_eq!(zenoh.get_json(key).unwrap(), "false", "{name}: {key}");
        }
        println!("{name}: loads");
    }
}

/// The example Zenoh files on their own: loadable by zenoh, and opening nothing the TOML
/// does not (no endpoints, no scouting of their own).
#[test]
fn the_example_zenoh_files_set_no_endpoints_or_scouting() {
    for entry in std::fs::read_dir(repo("config/examples")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|x| x != "json5") {
            continue;
        }
        zenoh::Config::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let text = std::fs::read_to_string(&path).unwrap();
        for word in ["endpoints", "scouting", "multicast", "0.0.0.0"] {
            assert!(
                !text
                    .lines()
                    .filter(|l| !l.trim_start().starts_with("//"))
                    .any(|l| l.contains(word)),
                "{}: sets {word}",
                path.display()
            );
        }
    }
}
