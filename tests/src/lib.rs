//! What the end-to-end suites share: the `wheelhouse` binary, a free loopback port, a
//! scratch directory of their own, a server process started and stopped for them, the
//! clients a suite talks to a server with (HTTP, Zenoh), and the rule for tests that need
//! a tool from outside the repository (Python, Chromium).
//!
//! Each file in `tests/tests/` is a crate of its own and uses this library as
//! `wheelhouse_tests`, so there is one copy of each helper, not one per file.

pub mod chromium;

use std::net::TcpListener;
use std::path::PathBuf;
use std::time::Duration;

use wheelhouse::zenoh_io::{zenoh_config, ZenohSettings};

/// target/debug/wheelhouse, next to this test's deps/ directory. `cargo test --workspace`
/// builds it; run alone (`-p wheelhouse-tests`), build it first with
/// `cargo build -p wheelhouse`.
pub fn binary() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let debug = exe.parent().unwrap().parent().unwrap();
    let bin = debug.join(format!("wheelhouse{}", std::env::consts::EXE_SUFFIX));
    assert!(bin.exists(), "{} is not built", bin.display());
    bin
}

/// A loopback port free at the time of asking, so tests run side by side.
pub fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// A new empty directory `wheelhouse-{suite}-{name}-{pid}-{nanos}` under the temp dir,
/// so suites and their tests never share one.
pub fn scratch_dir(suite: &str, name: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_nanos();
    let dir = std::env::temp_dir().join(format!(
        "wheelhouse-{suite}-{name}-{}-{nanos}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// An HTTP client that gives up on a request after `patience`, so that a server that
/// stops answering fails the test instead of hanging it.
pub fn http_client(patience: Duration) -> reqwest::Client {
    reqwest::Client::builder()
        .timeout(patience)
        .build()
        .unwrap()
}

/// A Zenoh session in client mode, connected to a server's listener at `endpoint`
/// (`tcp/127.0.0.1:PORT`), configured by the server's own rules (`zenoh_config`) so that
/// a suite's station talks Zenoh the way a deployed one would.
pub async fn zenoh_client(endpoint: &str) -> zenoh::Session {
    let settings = ZenohSettings {
        mode: "client".into(),
        listen: vec![],
        connect: vec![endpoint.to_owned()],
        ..ZenohSettings::default()
    };
    zenoh::open(zenoh_config(&settings).unwrap()).await.unwrap()
}

/// A running server process, killed if the test ends (or fails) before it is stopped.
pub struct Server(pub std::process::Child);

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Runs `command` (`wheelhouse serve ...`, perhaps wrapped) and waits up to a minute for
/// the banner's HTTP address and recording path; also returns the banner's lines up to
/// them. Later stdout lines are read and dropped so the server never blocks on its pipe.
pub fn start_server(mut command: std::process::Command) -> (Server, String, PathBuf, Vec<String>) {
    use std::io::{BufRead, BufReader};
    use std::time::{Duration, Instant};
    let mut child = command
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let server = Server(child);
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    let (mut http, mut recording, mut lines) = (None, None, Vec::new());
    let deadline = Instant::now() + Duration::from_secs(60);
    while http.is_none() || recording.is_none() {
        let line = rx
            .recv_timeout(deadline.saturating_duration_since(Instant::now()))
            .expect("the server prints its addresses");
        if let Some(url) = line.trim().strip_prefix("http:") {
            http = Some(url.trim().to_owned());
        }
        if let Some(path) = line.trim().strip_prefix("recording:") {
            recording = Some(PathBuf::from(path.trim()));
        }
        lines.push(line);
    }
    (server, http.unwrap(), recording.unwrap(), lines)
}

/// Runs the binary with `args`; whether it succeeded, and its stdout then its stderr.
pub fn run(args: &[&str]) -> (bool, String) {
    let out = std::process::Command::new(binary())
        .args(args)
        .output()
        .unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    (out.status.success(), text)
}

/// Whether python3 with the `zenoh` module (`.ci/run` installs `eclipse-zenoh==1.10.2`) is
/// here; `Err` says what is missing.
pub fn python_with_zenoh() -> Result<(), String> {
    let out = std::process::Command::new("python3")
        .args(["-c", "import zenoh"])
        .output()
        .map_err(|e| format!("python3 cannot be run: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "python3 has no zenoh module (pip install eclipse-zenoh==1.10.2): {}",
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    Ok(())
}

/// What a test does when a tool it needs (`why` says which, and what is wrong) is missing:
/// with the environment variable `CI` set it fails, so that a missing install step in
/// `.ci/run` cannot pass; elsewhere it prints why it is skipped and the test returns.
///
/// ```ignore
/// if let Err(why) = python_with_zenoh() {
///     return wheelhouse_tests::skip_without_tool(&why);
/// }
/// ```
pub fn skip_without_tool(why: &str) {
    if std::env::var_os("CI").is_some() {
        panic!("CI is set and a tool this test needs is missing: {why}");
    }
    println!("skipped (CI is not set): {why}");
}

/// `tests/node`: the Node.js packages (pinned by its `package-lock.json`) and scripts that
/// read recordings as Foxglove does.
pub fn node_dir() -> PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("node")
}

/// Whether node and the pinned packages are here (installing them with `npm ci` if
/// only they are missing); `Err` says what is missing.
fn node_ready() -> Result<(), String> {
    use std::process::Command;
    let version = Command::new("node")
        .arg("--version")
        .output()
        .map_err(|e| format!("node cannot be run: {e}"))?;
    if !version.status.success() {
        return Err("node --version failed".into());
    }
    let dir = node_dir();
    let installed = ["@mcap/core", "protobufjs"]
        .iter()
        .all(|package| dir.join("node_modules").join(package).exists());
    if !installed {
        let out = Command::new("npm")
            .args(["ci", "--no-audit", "--no-fund"])
            .current_dir(&dir)
            .output()
            .map_err(|e| format!("npm cannot be run: {e}"))?;
        if !out.status.success() {
            return Err(format!(
                "npm ci in {} failed: {}",
                dir.display(),
                String::from_utf8_lossy(&out.stderr)
            ));
        }
    }
    Ok(())
}

/// `false` (and why, printed) when a test that needs node must be skipped; fails under
/// CI ([`skip_without_tool`]).
pub fn node_ready_or_skip() -> bool {
    match node_ready() {
        Ok(()) => true,
        Err(why) => {
            skip_without_tool(&why);
            false
        }
    }
}

/// Writes a copy of the recording `src` to `dst` with `meta` applied to every metadata
/// record and `edit` to every message (by topic; `None` leaves the message out): the
/// tests' way to tamper with a recording. Schemas, channels and attachments are copied
/// as they were.
pub fn rewrite_recording(
    src: &std::path::Path,
    dst: &std::path::Path,
    mut meta: impl FnMut(&mut mcap::records::Metadata),
    mut edit: impl FnMut(&str, &[u8]) -> Option<Vec<u8>>,
) {
    let rec = wheelhouse::replay::read::Recorded::open(src).unwrap();
    let file = std::io::BufWriter::new(std::fs::File::create(dst).unwrap());
    let mut writer = mcap::Writer::new(file).unwrap();
    let mut schemas = std::collections::BTreeMap::new();
    for s in &rec.schemas {
        let id = writer.add_schema(&s.name, &s.encoding, &s.data).unwrap();
        schemas.insert(s.id, id);
    }
    let mut channels = std::collections::BTreeMap::new();
    for c in rec.channels.values() {
        let id = writer
            .add_channel(
                schemas[&c.schema_id],
                &c.topic,
                &c.message_encoding,
                &c.metadata,
            )
            .unwrap();
        channels.insert(c.id, (id, c.topic.clone()));
    }
    for m in &rec.metadata {
        let mut m = m.clone();
        meta(&mut m);
        writer.write_metadata(&m).unwrap();
    }
    for a in &rec.attachments {
        writer
            .attach(&mcap::Attachment {
                log_time: a.log_time,
                create_time: a.create_time,
                name: a.name.clone(),
                media_type: a.media_type.clone(),
                data: std::borrow::Cow::Borrowed(&a.data),
            })
            .unwrap();
    }
    for m in &rec.messages {
        let (id, topic) = &channels[&m.channel_id];
        let Some(data) = edit(topic, &m.data) else {
            continue;
        };
        let header = mcap::records::MessageHeader {
            channel_id: *id,
            sequence: m.sequence,
            log_time: m.log_time,
            publish_time: m.publish_time,
        };
        writer.write_to_known_channel(&header, &data).unwrap();
    }
    writer.finish().unwrap();
}

/// Ends `child` and every process of its process group (a browser driver started as the
/// leader of a group of its own: the browser it started goes with it, even when a test
/// panics before its session is closed).
pub fn kill_group(child: &mut std::process::Child) {
    let _ = std::process::Command::new("kill")
        .args(["-KILL", "--", &format!("-{}", child.id())])
        .stderr(std::process::Stdio::null())
        .status();
    let _ = child.kill();
    let _ = child.wait();
}

/// The W3C key actions that press and release each key of `keys` in turn (a key press,
/// not typed text), the same in classic WebDriver and in BiDi.
pub fn key_actions(keys: &str) -> Vec<serde_json::Value> {
    keys.chars()
        .flat_map(|k| {
            let k = k.to_string();
            [
                serde_json::json!({ "type": "keyDown", "value": k }),
                serde_json::json!({ "type": "keyUp", "value": k }),
            ]
        })
        .collect()
}

/// `what` as a file name: every character but ASCII letters and digits made `-` (the
/// name of a screenshot taken when a wait for `what` times out).
pub fn file_stem(what: &str) -> String {
    what.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect()
}

/// Standard base64 (with padding), as both WebDriver protocols send screenshots.
pub fn base64_decode(text: &str) -> Option<Vec<u8>> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => Some(c - b'A'),
        b'a'..=b'z' => Some(c - b'a' + 26),
        b'0'..=b'9' => Some(c - b'0' + 52),
        b'+' => Some(62),
        b'/' => Some(63),
        _ => None,
    };
    let bytes: Vec<u8> = text.bytes().filter(|b| !b.is_ascii_whitespace()).collect();
    let mut out = Vec::with_capacity(bytes.len() / 4 * 3);
    for chunk in bytes.chunks(4) {
        let pad = chunk.iter().rev().take_while(|&&b| b == b'=').count();
        let mut n = 0u32;
        for (i, &b) in chunk.iter().enumerate() {
            let v = if b == b'=' { 0 } else { value(b)? };
            n |= u32::from(v) << (18 - 6 * i);
        }
        let got = [(n >> 16) as u8, (n >> 8) as u8, n as u8];
        out.extend_from_slice(&got[..3 - pad.min(2)]);
    }
    Some(out)
}

#[test]
fn base64_round_trips_known_values() {
    assert_eq!(base64_decode("aGVsbG8=").unwrap(), b"hello");
    assert_eq!(base64_decode("aGk=").unwrap(), b"hi");
    assert_eq!(base64_decode("YWJj").unwrap(), b"abc");
    assert!(base64_decode("a$==").is_none());
}
