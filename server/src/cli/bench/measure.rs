//! What the bench commands measure with: process CPU and memory from `/proc`, free
//! loopback ports, the server's `/health` over plain HTTP, and percentiles.
//!
//! Linux only (`/proc`), like the figures the benches are for; elsewhere the CPU and
//! memory figures are errors rather than zeros.

use std::net::{SocketAddr, TcpListener};
use std::time::Duration;

use anyhow::{bail, Context};
use tokio::io::{AsyncReadExt, AsyncWriteExt};

/// Clock ticks per second of `/proc/*/stat` (USER_HZ: 100 on every Linux port in use).
pub(super) const USER_HZ: f64 = 100.0;

/// User plus system CPU time this process has used, in seconds.
pub fn cpu_seconds() -> anyhow::Result<f64> {
    cpu_seconds_of("self")
}

/// The same for process `pid` (`self`, or a child's id).
pub fn cpu_seconds_of(pid: &str) -> anyhow::Result<f64> {
    let path = format!("/proc/{pid}/stat");
    let stat = std::fs::read_to_string(&path).with_context(|| path.clone())?;
    // The command name (field 2) is in parentheses and may hold spaces: count after it.
    let rest = stat
        .rsplit_once(')')
        .map(|(_, r)| r)
        .with_context(|| format!("{path}: no command name"))?;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // utime and stime are fields 14 and 15 of the whole line, 12 and 13 after the name.
    let ticks = |i: usize| -> anyhow::Result<f64> {
        Ok(fields
            .get(i)
            .with_context(|| format!("{path}: too few fields"))?
            .parse::<f64>()?)
    };
    Ok((ticks(11)? + ticks(12)?) / USER_HZ)
}

/// A `/proc/self/status` memory line (`VmRSS`, `VmHWM`), in MiB.
fn status_mb(key: &str) -> anyhow::Result<f64> {
    let status = std::fs::read_to_string("/proc/self/status").context("/proc/self/status")?;
    for line in status.lines() {
        if let Some(rest) = line.strip_prefix(key).and_then(|r| r.strip_prefix(':')) {
            let kb: f64 = rest
                .trim()
                .trim_end_matches("kB")
                .trim()
                .parse()
                .with_context(|| format!("/proc/self/status {key}"))?;
            return Ok(kb / 1024.0);
        }
    }
    bail!("/proc/self/status has no {key}")
}

/// Resident memory now, MiB.
pub fn rss_mb() -> anyhow::Result<f64> {
    status_mb("VmRSS")
}

/// The largest resident memory so far, MiB.
pub fn peak_rss_mb() -> anyhow::Result<f64> {
    status_mb("VmHWM")
}

/// A loopback port free at the time of asking.
pub fn free_port() -> anyhow::Result<u16> {
    Ok(TcpListener::bind("127.0.0.1:0")?.local_addr()?.port())
}

/// `GET path` on `addr` with `Connection: close`: the status code and the JSON body.
pub async fn get_json(addr: SocketAddr, path: &str) -> anyhow::Result<(u16, serde_json::Value)> {
    let mut stream =
        tokio::time::timeout(Duration::from_secs(5), tokio::net::TcpStream::connect(addr))
            .await
            .context("connect timed out")??;
    let request = format!("GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n");
    stream.write_all(request.as_bytes()).await?;
    let mut response = Vec::new();
    tokio::time::timeout(Duration::from_secs(10), stream.read_to_end(&mut response))
        .await
        .context("response timed out")??;
    let text = String::from_utf8_lossy(&response);
    let (head, body) = text
        .split_once("\r\n\r\n")
        .context("no end of HTTP headers")?;
    let status: u16 = head
        .split_whitespace()
        .nth(1)
        .context("no HTTP status")?
        .parse()?;
    let body = serde_json::from_str(body).context("the body is not JSON")?;
    Ok((status, body))
}

/// The `q`-quantile (0 to 1, nearest rank) of `values`; zero when empty.
pub fn quantile(values: &[f64], q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let rank = ((q.clamp(0.0, 1.0) * sorted.len() as f64).ceil() as usize).max(1);
    sorted[rank - 1]
}

/// Prints `value` as one JSON line, or as a two-column table of its top-level keys.
pub fn print(value: &serde_json::Value, json: bool) {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    if json {
        let _ = writeln!(out, "{value}");
        return;
    }
    if let Some(map) = value.as_object() {
        let width = map.keys().map(String::len).max().unwrap_or(0);
        for (k, v) in map {
            let shown = match v {
                serde_json::Value::Number(n) => match n.as_f64() {
                    Some(f) if n.is_f64() => format!("{f:.3}"),
                    _ => n.to_string(),
                },
                serde_json::Value::String(s) => s.clone(),
                other => other.to_string(),
            };
            let _ = writeln!(out, "{k:<width$}  {shown}");
        }
    }
}

/// Rounds to three decimals, so JSON figures stay readable.
pub fn r3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

/// `x` to 4 decimals (a ratio that must tell 99.9 % from 99.95 %).
pub fn r4(x: f64) -> f64 {
    (x * 10_000.0).round() / 10_000.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_are_nearest_rank() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(quantile(&v, 0.5), 50.0);
        assert_eq!(quantile(&v, 0.99), 99.0);
        assert_eq!(quantile(&v, 1.0), 100.0);
        assert_eq!(quantile(&[], 0.5), 0.0);
    }

    #[test]
    fn proc_figures_are_positive() {
        assert!(cpu_seconds().unwrap() >= 0.0);
        let rss = rss_mb().unwrap();
        assert!(rss > 0.0 && peak_rss_mb().unwrap() >= rss);
    }
}
