//! `wheelhouse bench startup`: from starting `wheelhouse serve` to its first answer.
//!
//! Each run spawns this same binary as `wheelhouse serve` with the default fleet on free
//! loopback ports and a scratch recording directory, and times from the spawn until
//! `GET /health` answers 200 (polled every 2 ms): process start, configuration, Zenoh,
//! recorder and HTTP all included. The server is then stopped with SIGTERM, as a user
//! would, and must exit cleanly. `serve` installs its signal handlers only after it has
//! printed its addresses, so the bench waits for that banner (and a little more) before
//! the SIGTERM: a signal in between would kill the process before it can close cleanly.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use serde_json::json;

use super::measure::{free_port, get_json, print, quantile, r3};
use super::server::runtime;

#[derive(Debug, Clone, clap::Args)]
pub struct StartupArgs {
    /// Start-ups to time.
    #[arg(long, value_name = "R", default_value_t = 5)]
    pub runs: usize,
    /// One JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// A server that has not answered by then has failed to start.
const PATIENCE: Duration = Duration::from_secs(60);

pub fn run(args: StartupArgs) -> anyhow::Result<()> {
    if args.runs == 0 {
        bail!("--runs: must be at least 1");
    }
    let runtime = runtime()?;
    let mut times = Vec::new();
    for i in 0..args.runs {
        times.push(runtime.block_on(once(i))?);
    }
    print(
        &json!({
            "runs": args.runs,
            "startup_ms": r3(quantile(&times, 0.5)),
            "startup_min_ms": r3(quantile(&times, 0.0)),
            "startup_max_ms": r3(quantile(&times, 1.0)),
        }),
        args.json,
    );
    Ok(())
}

async fn once(i: usize) -> anyhow::Result<f64> {
    let dir = std::env::temp_dir().join(format!(
        "wheelhouse-bench-startup-{}-{i}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir)?;
    let http: std::net::SocketAddr = format!("127.0.0.1:{}", free_port()?).parse()?;
    let zenoh = format!("tcp/127.0.0.1:{}", free_port()?);
    let exe = std::env::current_exe().context("cannot find this executable")?;
    let t0 = Instant::now();
    let mut child = Command::new(exe)
        .arg("serve")
        .arg("--http")
        .arg(http.to_string())
        .args(["--zenoh-listen", &zenoh, "--record-dir"])
        .arg(&dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .context("cannot start wheelhouse serve")?;
    let answered = loop {
        if let Ok((200, _)) = get_json(http, "/health").await {
            break Ok(t0.elapsed().as_secs_f64() * 1e3);
        }
        if let Some(status) = child.try_wait()? {
            break Err(anyhow::anyhow!(
                "wheelhouse serve exited before serving: {status}"
            ));
        }
        if t0.elapsed() > PATIENCE {
            break Err(anyhow::anyhow!(
                "wheelhouse serve did not answer in {PATIENCE:?}"
            ));
        }
        tokio::time::sleep(Duration::from_millis(2)).await;
    };
    // The banner's last line comes just before the signal handlers are installed.
    let stdout = child.stdout.take().context("no stdout")?;
    let (banner_tx, banner) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        use std::io::BufRead as _;
        for line in std::io::BufReader::new(stdout).lines() {
            let Ok(line) = line else { break };
            if line.starts_with("Ctrl-C stops the server") {
                let _ = banner_tx.send(());
            }
        }
    });
    if answered.is_ok() {
        banner
            .recv_timeout(Duration::from_secs(20))
            .context("wheelhouse serve never printed its banner")?;
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    // SIGTERM to the child this run started, by its pid: a clean stop closes the recording.
    let _ = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status();
    let deadline = Instant::now() + Duration::from_secs(20);
    let status = loop {
        if let Some(status) = child.try_wait()? {
            break Some(status);
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    };
    let _ = std::fs::remove_dir_all(&dir);
    let ms = answered?;
    match status {
        Some(s) if s.success() => Ok(ms),
        Some(s) => bail!("wheelhouse serve did not stop cleanly: {s}"),
        None => bail!("wheelhouse serve did not stop within 20 s of SIGTERM"),
    }
}
