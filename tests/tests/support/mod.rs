//! What the tests that run the real `wheelhouse` binary share: finding it, a free
//! loopback port, and a scratch directory of their own.
//!
//! Included with `mod support;` by each such test file (each file is its own crate, so
//! not every one uses every function).
#![allow(dead_code)]

use std::net::TcpListener;
use std::path::PathBuf;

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

/// A new empty directory `wheelhouse-{suite}-{name}-{pid}-{nanos}` under the temp dir.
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
