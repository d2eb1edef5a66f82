//! `bench server --profile-stages`: where a window's CPU went, by stage of a frame's way
//! (`crate::stages`, wall time on each stage's thread) and by thread (CPU time from
//! `/proc/self/task`, which holds where the stages' wall times overlap on busy cores).

use std::collections::BTreeMap;

use anyhow::Context;

use super::measure::{r3, USER_HZ};
use crate::stages::{self, Stage};

/// The counters at the start of a window.
pub struct Profile {
    stages: [u64; Stage::ALL.len()],
    threads: BTreeMap<u32, (String, f64)>,
}

/// A window's figures per ship and tick, µs.
pub struct Figures {
    /// Each stage by name, and `other`: the process's CPU less their sum.
    pub stages: BTreeMap<&'static str, f64>,
    /// Each thread's CPU by name, the numbered threads of one pool summed under the name
    /// without their number; threads that did no work left out.
    pub threads: BTreeMap<String, f64>,
}

impl Profile {
    pub fn start() -> anyhow::Result<Profile> {
        Ok(Profile {
            stages: stages::busy_ns(),
            threads: thread_cpu_seconds()?,
        })
    }

    /// The figures since [`Profile::start`], over `ship_ticks` ship-ticks in which the
    /// process used `cpu_s` seconds of CPU.
    pub fn since(&self, cpu_s: f64, ship_ticks: f64) -> anyhow::Result<Figures> {
        let (stages_now, threads_now) = (stages::busy_ns(), thread_cpu_seconds()?);
        let mut shown = BTreeMap::new();
        let mut staged = 0.0;
        for (k, stage) in Stage::ALL.iter().enumerate() {
            let us = (stages_now[k] - self.stages[k]) as f64 / 1e3 / ship_ticks;
            staged += us;
            shown.insert(stage.name(), r3(us));
        }
        shown.insert("other", r3(cpu_s * 1e6 / ship_ticks - staged));
        let mut by_name = BTreeMap::<String, f64>::new();
        for (tid, (name, end)) in &threads_now {
            let start = self.threads.get(tid).map_or(0.0, |(_, s)| *s);
            let pool = name.trim_end_matches(|c: char| c.is_ascii_digit());
            *by_name.entry(pool.to_owned()).or_default() += end - start;
        }
        let threads = by_name
            .into_iter()
            .filter(|(_, s)| *s > 0.0)
            .map(|(name, s)| (name, r3(s * 1e6 / ship_ticks)))
            .collect();
        Ok(Figures {
            stages: shown,
            threads,
        })
    }
}

/// CPU seconds of each thread of this process so far, by thread id, with its name: the
/// `/proc/self/task/*/stat` lines. A thread that ended is not in it.
fn thread_cpu_seconds() -> anyhow::Result<std::collections::BTreeMap<u32, (String, f64)>> {
    let mut threads = std::collections::BTreeMap::new();
    for entry in std::fs::read_dir("/proc/self/task").context("/proc/self/task")? {
        let entry = entry?;
        let Some(tid) = entry
            .file_name()
            .to_str()
            .and_then(|t| t.parse::<u32>().ok())
        else {
            continue;
        };
        let path = entry.path().join("stat");
        // A thread may end between the listing and the read.
        let Ok(stat) = std::fs::read_to_string(&path) else {
            continue;
        };
        let (Some(open), Some(close)) = (stat.find('('), stat.rfind(')')) else {
            continue;
        };
        let name = stat[open + 1..close].to_owned();
        let fields: Vec<&str> = stat[close + 1..].split_whitespace().collect();
        let ticks = |i: usize| fields.get(i).and_then(|f| f.parse::<f64>().ok());
        if let (Some(user), Some(system)) = (ticks(11), ticks(12)) {
            threads.insert(tid, (name, (user + system) / USER_HZ));
        }
    }
    Ok(threads)
}
