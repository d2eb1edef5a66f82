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
