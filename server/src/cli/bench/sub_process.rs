//! The server bench's subscriber process as the bench sees it: started with the bench's
//! own executable (`wheelhouse bench subscriber`), read line by line on a thread of its own,
//! stopped (standard input closed, then killed) when dropped.
//!
//! Besides its running totals, the subscriber of the binary fleet frames lists the states
//! it received of each tick once that tick is settled (see `subscriber.rs`). The bench
//! counts those over the window's ticks: states received of the ticks the server ran, an
//! exact figure, where the running total over the window's seconds is off by up to a
//! tick's states at either end (±0.3 % in 30 s at 10 Hz).

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::ops::RangeInclusive;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use serde_json::Value;

use super::measure::cpu_seconds_of;

/// The latest line the subscriber printed.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct SubReport {
    pub t_s: f64,
    pub received: u64,
    pub distinct: u64,
    pub fleet_samples: u64,
    pub bad_samples: u64,
    pub alive: i64,
    /// Every tick up to this one has been listed in `ticks` (binary frames only).
    pub settled_through: Option<u64>,
}

/// The subscriber process; killed (stdin closed, then kill) when dropped.
pub(super) struct Subscriber {
    child: Child,
    latest: Arc<Mutex<Option<SubReport>>>,
    /// States received of each settled tick (binary frames only).
    ticks: Arc<Mutex<BTreeMap<u64, u64>>>,
}

impl Subscriber {
    pub fn spawn(endpoint: &str, expect: usize, encoding: &str) -> anyhow::Result<Self> {
        let exe = std::env::current_exe().context("cannot find this executable")?;
        let mut child = Command::new(exe)
            .args(["bench", "subscriber", "--connect", endpoint, "--expect"])
            .arg(expect.to_string())
            .args(["--encoding", encoding])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .context("cannot start the subscriber process")?;
        let stdout = child.stdout.take().context("no subscriber stdout")?;
        let latest = Arc::new(Mutex::new(None));
        let sink = latest.clone();
        let ticks = Arc::new(Mutex::new(BTreeMap::new()));
        let tick_sink = ticks.clone();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                let Ok(line) = line else { break };
                let Ok(v) = serde_json::from_str::<Value>(&line) else {
                    continue;
                };
                let report = SubReport {
                    t_s: v["t_s"].as_f64().unwrap_or(0.0),
                    received: v["received"].as_u64().unwrap_or(0),
                    distinct: v["distinct"].as_u64().unwrap_or(0),
                    fleet_samples: v["fleet_samples"].as_u64().unwrap_or(0),
                    bad_samples: v["bad_samples"].as_u64().unwrap_or(0),
                    alive: v["alive"].as_i64().unwrap_or(0),
                    settled_through: v["settled_through"].as_u64(),
                };
                add_ticks(&tick_sink, &v["ticks"]);
                if let Ok(mut latest) = sink.lock() {
                    *latest = Some(report);
                }
            }
        });
        Ok(Subscriber {
            child,
            latest,
            ticks,
        })
    }

    pub fn cpu_seconds(&self) -> anyhow::Result<f64> {
        cpu_seconds_of(&self.child.id().to_string())
    }

    pub fn latest(&mut self) -> anyhow::Result<Option<SubReport>> {
        if let Some(status) = self.child.try_wait()? {
            bail!("the subscriber process exited early: {status}");
        }
        Ok(*self.latest.lock().unwrap_or_else(|e| e.into_inner()))
    }

    /// The next report after the one held now, so that a window's ends are both fresh.
    pub async fn next(&mut self) -> anyhow::Result<SubReport> {
        let before = self.latest()?.map(|r| r.t_s);
        let deadline = Instant::now() + Duration::from_secs(10);
        loop {
            if let Some(r) = self.latest()? {
                if Some(r.t_s) != before {
                    return Ok(r);
                }
            }
            if Instant::now() > deadline {
                bail!("the subscriber stopped reporting");
            }
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
    }

    /// The states received of the ticks in `ticks`, once the subscriber has settled them
    /// all (waiting up to 10 s for it; `None` when it never lists ticks: JSON).
    pub async fn received_in(&mut self, ticks: RangeInclusive<u64>) -> anyhow::Result<Option<u64>> {
        let deadline = Instant::now() + Duration::from_secs(10);
        loop {
            match self.latest()?.and_then(|r| r.settled_through) {
                None => return Ok(None),
                Some(settled) if settled >= *ticks.end() => break,
                Some(_) if Instant::now() > deadline => {
                    bail!("the subscriber did not settle tick {} in 10 s", ticks.end())
                }
                Some(_) => tokio::time::sleep(Duration::from_millis(20)).await,
            }
        }
        let counted = self.ticks.lock().unwrap_or_else(|e| e.into_inner());
        Ok(Some(counted.range(ticks).map(|(_, n)| n).sum()))
    }
}

/// Adds a report's `"ticks": [[tick, states], ...]` into `into` (a tick listed again, for
/// frames that came after it was settled, adds up).
fn add_ticks(into: &Mutex<BTreeMap<u64, u64>>, listed: &Value) {
    let Some(listed) = listed.as_array() else {
        return;
    };
    let mut into = into.lock().unwrap_or_else(|e| e.into_inner());
    for pair in listed {
        if let (Some(tick), Some(states)) = (pair[0].as_u64(), pair[1].as_u64()) {
            *into.entry(tick).or_default() += states;
        }
    }
}

impl Drop for Subscriber {
    fn drop(&mut self) {
        drop(self.child.stdin.take());
        let deadline = Instant::now() + Duration::from_secs(5);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = self.child.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tick_listed_twice_adds_up_and_bad_pairs_are_skipped() {
        let counted = Mutex::new(BTreeMap::new());
        add_ticks(&counted, &serde_json::json!([[7, 1000], [8, 20000]]));
        add_ticks(&counted, &serde_json::json!([[7, 500], ["x", 3], [9]]));
        add_ticks(&counted, &serde_json::json!(null));
        let counted = counted.into_inner().unwrap();
        assert_eq!(counted, BTreeMap::from([(7, 1500), (8, 20000)]));
    }
}
