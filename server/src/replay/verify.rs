//! `replay --verify`: re-simulate a recording from its inputs and compare bit for bit.
//!
//! A fresh `Session` with the recording's grid, origin, models and initial environment
//! is driven tick by tick with what the recording says went in: each ship as its
//! `create_ship` event describes it (its exact physics state), each accepted order at its
//! `applied_tick` in arrival order, each environment change, time-scale change, chart and
//! removal at its tick, and the instructor's training actions through the same session
//! calls the API makes: a placement, the heading autopilot engaged, a scripted manoeuvre
//! started or cancelled (a pause needs nothing: no tick runs while paused). The orders a
//! pilot gave inside a tick (recorded with source `scenario`) are not replayed: the
//! re-simulated autopilot or manoeuvre gives them again.
//! Every recorded state is then compared with the re-simulated one field by field, f64s
//! by their bit patterns; the first difference is reported. The session's own code does
//! the re-simulation, so what is checked is the server, not a copy of it.
//!
//! The session keeps the recorded `[session.contacts]` (a collision that stopped two
//! ships stops them again), and a `serve --resume` continuation starts at its first
//! tick. A session whose recorder rolled to new files (`{first}.part0002.mcap`, ...) is
//! verified from its first file through every part in order, as one recording: the parts
//! repeat the session's metadata and the environment in force at their start, which are
//! read once. Split in three so no part is long: `inputs` gathers what went in by tick,
//! `compare` says what counts as the same state, this file runs the session between.

mod compare;
mod inputs;

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{anyhow, bail, Context as _};
use client_proto::ShipState;
use serde::Serialize;

use super::read::Recorded;
use super::stream::{self, Decoded};
use crate::chart::{ChartDoc, FeatureKind};
use crate::physics::ShipModel;
use crate::ships::ShipRegistry;
use crate::sim::session::Session;
use crate::sim::version::{
    recorded_sim_version, refusal_reason, reproduces, Waters, SIM_VERSION, SIM_VERSION_KEY,
};
use crate::sim::SessionSettings;
use compare::compare_tick;
pub use compare::first_field_difference;
use inputs::{tick_inputs, HelmInput, TickInputs};

/// The first state that differs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Difference {
    pub tick: u64,
    pub ship: String,
    pub field: String,
    pub recorded: String,
    pub resimulated: String,
}

/// What a verification found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VerifyReport {
    pub ticks: u64,
    pub states_compared: u64,
    pub ships: usize,
    pub orders_applied: usize,
    pub environment_changes: usize,
    pub removals: usize,
    pub clock_changes: usize,
    /// Ships placed by the instructor, autopilots engaged, scripted manoeuvres started.
    pub placements: usize,
    pub autopilot_engagements: usize,
    pub manoeuvres: usize,
    /// The copy of the physics step that re-simulated (`avx512`, `avx2` or `portable`,
    /// see `WHEELHOUSE_LANE_CODE`): all give the same bits.
    pub lane_code: &'static str,
    /// The first tick of a file that starts later than tick 0 (a `serve --resume`
    /// continuation), verified from there.
    pub resumed_at_tick: Option<u64>,
    /// Where and why reading stopped before the file's footer, if it did (a recording
    /// whose writer was killed verifies up to its last complete chunk).
    pub damage: Option<(u64, String)>,
    /// `None`: every recorded state was reproduced bit for bit.
    pub first_difference: Option<Difference>,
    /// The files verified: the one given and the parts the recorder rolled to after it.
    pub files: Vec<std::path::PathBuf>,
}

impl VerifyReport {
    pub fn identical(&self) -> bool {
        self.first_difference.is_none()
    }
}

fn meta_f64(meta: &BTreeMap<String, String>, key: &str) -> anyhow::Result<f64> {
    meta.get(key)
        .ok_or_else(|| anyhow!("the session metadata has no {key}"))?
        .parse()
        .with_context(|| format!("session metadata {key}"))
}

/// What the first pass keeps: the metadata and the inputs, not the states.
#[derive(Default)]
struct Inputs {
    rec: Recorded,
}

impl Inputs {
    /// The metadata of the first file, and the inputs of every file in turn. A later
    /// part's metadata repeats the first's and is checked, not kept: it must continue the
    /// file before it. Its first environment record is the environment in force at the
    /// roll, kept only if it is a change.
    fn read(files: &[PathBuf]) -> anyhow::Result<Self> {
        let mut rec = Recorded::default();
        for (k, path) in files.iter().enumerate() {
            let mut scan = stream::open(path, "verify: reading the actions")?;
            let mut continues = None;
            let mut carried = k > 0;
            while let Some(decoded) = scan.next_decoded_but_states(
                |m| {
                    if k == 0 {
                        rec.metadata.push(m.clone());
                    } else if m.name == crate::recorder::CONTINUES_METADATA {
                        continues = Some(m.metadata.clone());
                    }
                },
                true,
            ) {
                match decoded {
                    // The second pass streams them.
                    Decoded::States(_) => {}
                    Decoded::Helm(h) => rec.helm.push(h),
                    Decoded::ShipEvent(e) => rec.ship_events.push(e),
                    Decoded::SessionEvent(e) => rec.session_events.push(e),
                    Decoded::Environment(e) => {
                        let in_force = rec.environments.last().map(|l| &l.environment);
                        let repeat = carried && in_force == Some(&e.environment);
                        carried = false;
                        if !repeat {
                            rec.environments.push(e);
                        }
                    }
                }
            }
            if k > 0 {
                check_continues(path, &files[k - 1], k, continues.as_ref())?;
            }
            if let (Some((offset, why)), true) = (scan.damage(), k + 1 < files.len()) {
                bail!(
                    "{} is damaged at byte {offset} ({why}) but later parts follow it",
                    path.display()
                );
            }
            // The charts, recorded as attachments at the tick they came into force.
            rec.attachments.append(&mut scan.attachments);
        }
        Ok(Inputs { rec })
    }
}

/// `part` must say that it continues `previous` as the session's part `k + 1`.
fn check_continues(
    part: &Path,
    previous: &Path,
    k: usize,
    continues: Option<&BTreeMap<String, String>>,
) -> anyhow::Result<()> {
    let name = previous.file_name().map(|n| n.to_string_lossy());
    let says = continues.map(|c| (c.get("previous").cloned(), c.get("part").cloned()));
    match says {
        Some((Some(p), Some(n)))
            if Some(p.as_str()) == name.as_deref() && n == (k + 1).to_string() =>
        {
            Ok(())
        }
        _ => bail!(
            "{} does not say that it continues {} as part {} (its wheelhouse.continues: {:?})",
            part.display(),
            previous.display(),
            k + 1,
            continues
        ),
    }
}

/// `path` and the files the recorder rolled to after it (`{stem}.part0002.mcap`, ...), in
/// order. A missing part with later ones beside it is an error: a session verified with a
/// hole in it would not be the session.
pub fn session_files(path: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let mut files = vec![path.to_owned()];
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let Some(stem) = name.strip_suffix(".mcap") else {
        return Ok(files);
    };
    let part_of = |file: &str| -> Option<u32> {
        let digits = file
            .strip_prefix(stem)?
            .strip_prefix(".part")?
            .strip_suffix(".mcap")?;
        if digits.len() == 4 && digits.bytes().all(|b| b.is_ascii_digit()) {
            digits.parse().ok()
        } else {
            None
        }
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_owned(),
        _ => PathBuf::from("."),
    };
    let mut parts: Vec<u32> = std::fs::read_dir(&dir)
        .map(|entries| {
            entries
                .filter_map(|e| part_of(&e.ok()?.file_name().to_string_lossy()))
                .collect()
        })
        .unwrap_or_default();
    parts.sort_unstable();
    for (k, part) in parts.into_iter().enumerate() {
        let expected = k as u32 + 2;
        if part != expected {
            bail!(
                "part {expected} of the session's recording ({stem}.part{expected:04}.mcap) is \
                 missing, and part {part} is there: the recording has a hole"
            );
        }
        files.push(path.with_file_name(format!("{stem}.part{part:04}.mcap")));
    }
    Ok(files)
}

/// The session the recording was made in, as far as re-simulation needs it.
fn settings(rec: &Recorded) -> anyhow::Result<SessionSettings> {
    let meta = rec
        .session()
        .ok_or_else(|| anyhow!("the recording has no wheelhouse.session metadata"))?;
    if let Some(continues) = rec.metadata(crate::recorder::CONTINUES_METADATA) {
        let get = |k: &str| continues.get(k).map_or("?", String::as_str);
        bail!(
            "the file is part {} of a session's recording, continuing {}: it does not start \
             from the ships' exact states; verify the session's first file, which verifies \
             every part after it in order",
            get("part"),
            get("previous")
        );
    }
    let recorded = recorded_sim_version(meta.get(SIM_VERSION_KEY).map(String::as_str))
        .map_err(|e| anyhow!(e))?;
    let mut waters = Waters::default();
    for a in &rec.attachments {
        if crate::recorder::chart_attachment_tick(&a.name).is_some() {
            waters.charted = true;
            // A chart that does not parse is refused where it is applied, with its tick.
            let banked = std::str::from_utf8(&a.data)
                .ok()
                .and_then(|text| ChartDoc::parse(text).ok())
                .is_some_and(|doc| doc.features.iter().any(|f| f.kind == FeatureKind::Bank));
            waters.banked |= banked;
        }
    }
    if !reproduces(recorded, waters) {
        let why = refusal_reason(recorded, waters)
            .map(|r| format!(" ({r})"))
            .unwrap_or_default();
        bail!(
            "the recording was made with sim_version {recorded}; this build simulates \
             sim_version {SIM_VERSION}, so its bits are not comparable{why}"
        );
    }
    let initial = rec
        .environments
        .iter()
        .find(|e| e.tick == 0)
        .map(|e| e.environment.clone())
        .unwrap_or_default();
    Ok(SessionSettings {
        tick_hz: meta_f64(meta, "tick_hz")?,
        dt_s: meta_f64(meta, "dt_s")?,
        origin_lat_deg: meta_f64(meta, "origin_lat_deg")?,
        origin_lon_deg: meta_f64(meta, "origin_lon_deg")?,
        // The thread count changes nothing (the physics is deterministic across it).
        physics_threads: 1,
        max_ships: usize::MAX,
        environment: initial,
        contacts: contact_settings(rec)?,
        ..SessionSettings::default()
    })
}

/// The session's `[session.contacts]` (what a collision does to the ships), from the
/// effective settings the `wheelhouse.scenario` record holds: a session that stopped
/// colliding ships must be re-simulated stopping them. Without the record (a file of
/// `manoeuvre --mcap`) or the key (the defaults are not written) they are the defaults.
fn contact_settings(rec: &Recorded) -> anyhow::Result<crate::sim::contacts::ContactSettings> {
    let Some(text) = rec
        .metadata(crate::recorder::SCENARIO_METADATA)
        .and_then(|m| m.get("session"))
    else {
        return Ok(Default::default());
    };
    let session: serde_json::Value = serde_json::from_str(text)
        .context("the wheelhouse.scenario metadata's session is not JSON")?;
    match session.get("contacts") {
        None => Ok(Default::default()),
        Some(contacts) => serde_json::from_value(contacts.clone())
            .context("the wheelhouse.scenario metadata's session.contacts"),
    }
}

/// Re-simulates the recording at `path` (and the parts it rolled to) and compares every
/// state.
pub fn verify(path: &Path) -> anyhow::Result<VerifyReport> {
    let files = session_files(path)?;
    let Inputs { rec } = Inputs::read(&files)?;
    let settings = settings(&rec)?;
    let models: HashMap<String, Arc<ShipModel>> = rec
        .model_specs()
        .into_iter()
        .map(|spec| {
            let id = spec.id.clone();
            ShipModel::new(spec)
                .map(|m| (id.clone(), Arc::new(m)))
                .map_err(|e| anyhow!("model {id} in the recording: {e}"))
        })
        .collect::<anyhow::Result<_>>()?;
    let mut inputs = tick_inputs(&rec)?;
    // A ship whose entry was not recorded exactly (a `manoeuvre --mcap` run, a file
    // written before create_ship existed) cannot be re-simulated: say so rather than
    // report its absence from the re-simulation as a difference.
    let created: std::collections::HashSet<String> = inputs
        .values()
        .flat_map(|i| i.creates.iter().map(|c| c.id.clone()))
        .collect();

    let mut run = Run {
        session: Session::new(&settings, Arc::new(ShipRegistry::builtin()))
            .map_err(|e| anyhow!("the recorded session settings: {e}"))?,
        models,
        report: VerifyReport {
            ticks: 0,
            states_compared: 0,
            ships: 0,
            orders_applied: 0,
            environment_changes: 0,
            removals: 0,
            clock_changes: 0,
            placements: 0,
            autopilot_engagements: 0,
            manoeuvres: 0,
            lane_code: crate::physics::lanes::cpu::lane_code(),
            resumed_at_tick: None,
            damage: None,
            first_difference: None,
            files: files.clone(),
        },
    };
    // The recorded states not yet compared, by tick.
    let mut pending: BTreeMap<u64, BTreeMap<String, ShipState>> = BTreeMap::new();
    let mut next_tick = 0u64;
    let mut any = false;
    let mut damage = None;
    for file in &files {
        let mut scan = stream::open(file, "verify: re-simulating")?;
        while let Some(decoded) = scan.next_decoded(|_| {}) {
            let Decoded::States(states) = decoded else {
                continue;
            };
            for state in states {
                if !created.contains(&state.id) {
                    bail!(
                        "ship {} (first state at tick {}) has no create_ship action: the \
                         recording does not hold its exact starting state",
                        state.id,
                        state.tick
                    );
                }
                if state.tick < next_tick {
                    bail!(
                        "a state of ship {} at tick {} comes after the states of tick {}: the \
                         file is not in tick order",
                        state.id,
                        state.tick,
                        next_tick
                    );
                }
                if !any {
                    next_tick = run.start(&state, inputs.keys().next().copied());
                }
                any = true;
                pending
                    .entry(state.tick)
                    .or_default()
                    .insert(state.id.clone(), state);
            }
            // Every tick before the newest but one is complete.
            let newest = pending.keys().next_back().copied().unwrap_or(0);
            while next_tick + 1 < newest {
                let expected = pending.remove(&next_tick).unwrap_or_default();
                if !run.tick(next_tick, inputs.remove(&next_tick), &expected)? {
                    return Ok(run.report);
                }
                next_tick += 1;
            }
        }
        damage = scan.damage().cloned();
    }
    if !any {
        bail!("the recording holds no ship states");
    }
    run.report.damage = damage;
    let last_tick = pending.keys().next_back().copied().unwrap_or(0);
    while next_tick <= last_tick {
        let expected = pending.remove(&next_tick).unwrap_or_default();
        if !run.tick(next_tick, inputs.remove(&next_tick), &expected)? {
            break;
        }
        next_tick += 1;
    }
    Ok(run.report)
}

/// The re-simulation under way.
struct Run {
    session: Session,
    models: HashMap<String, Arc<ShipModel>>,
    report: VerifyReport,
}

impl Run {
    /// Where the re-simulation starts, given the first recorded state and the first tick
    /// with an input: tick 0, or — for a file that starts later with nothing before it,
    /// the continuation `serve --resume` writes — that state's tick, on the recorded
    /// clock that ends the tick at that state's sim time (the resumed clock runs at 1×
    /// on the recorded grid, as the live one does).
    fn start(&mut self, first: &ShipState, first_input: Option<u64>) -> u64 {
        let tick = first.tick;
        if tick == 0 || first_input.is_some_and(|t| t < tick) {
            return 0;
        }
        // A session's first frame is not stepped (it shows the ships as they entered),
        // so the clock starts at that frame's sim time, as `serve --resume` starts it.
        let resumed = self.session.clock().resumed_at(first.sim_time_s);
        self.session.start_at(tick, resumed);
        self.report.resumed_at_tick = Some(tick);
        tick
    }

    /// Applies the inputs of `tick`, produces it and compares it with `expected`;
    /// `false` once a difference is found (in the report).
    fn tick(
        &mut self,
        tick: u64,
        input: Option<TickInputs<'_>>,
        expected: &BTreeMap<String, ShipState>,
    ) -> anyhow::Result<bool> {
        let session = &mut self.session;
        let report = &mut self.report;
        if let Some(input) = input {
            for created in input.creates {
                // A ship created and removed before its first frame never existed.
                if expected.get(&created.id).is_none_or(|s| s.seq != 0) {
                    continue;
                }
                let model = self.models.get(&created.model).cloned().ok_or_else(|| {
                    anyhow!(
                        "ship {}: model {} is not in the recording",
                        created.id,
                        created.model
                    )
                })?;
                created
                    .check_model(&model)
                    .and_then(|()| {
                        session.queue_exact_create(
                            created.id.clone(),
                            model,
                            created.state,
                            created.orders(),
                        )
                    })
                    .map_err(|e| {
                        anyhow!("tick {tick}: ship {}: {}", created.id, e.body.error.message)
                    })?;
                report.ships += 1;
            }
            for update in input.clock {
                session
                    .update_clock(&update, "replay")
                    .map_err(|e| anyhow!("tick {tick}: time scale: {}", e.body.error.message))?;
                report.clock_changes += 1;
            }
            if let Some(text) = input.chart {
                let text = std::str::from_utf8(text)
                    .map_err(|_| anyhow!("tick {tick}: the recorded chart is not UTF-8"))?;
                let chart = session
                    .parse_chart(text)
                    .map_err(|e| anyhow!("tick {tick}: chart: {}", e.body.error.message))?;
                session.set_chart_by(Arc::new(chart), "replay");
            }
            if let Some(spec) = input.environment {
                session
                    .set_environment(spec.clone())
                    .map_err(|e| anyhow!("tick {tick}: environment: {}", e.body.error.message))?;
                report.environment_changes += 1;
            }
            for place in input.places {
                session
                    .place(place.id.clone(), place.place, place.author)
                    .map_err(|e| {
                        anyhow!(
                            "tick {tick}: placing ship {}: {}",
                            place.id,
                            e.body.error.message
                        )
                    })?;
                report.placements += 1;
            }
            for input in input.helm {
                match input {
                    HelmInput::Order(order) => {
                        if let Err(e) = session.helm(&order.id, order.order, order.source, true) {
                            report.first_difference = Some(Difference {
                                tick,
                                ship: order.id.clone(),
                                field: "order".into(),
                                recorded: "accepted".into(),
                                resimulated: format!("rejected: {}", e.body.error.message),
                            });
                            return Ok(false);
                        }
                        report.orders_applied += 1;
                    }
                    HelmInput::Engage(e) => {
                        let source = client_proto::OrderSource::Scenario;
                        session
                            .engage(&e.id, e.heading_deg, e.rps, source, true)
                            .map_err(|err| {
                                anyhow!(
                                    "tick {tick}: the autopilot of ship {}: {}",
                                    e.id,
                                    err.body.error.message
                                )
                            })?;
                        report.autopilot_engagements += 1;
                    }
                }
            }
            for start in input.starts {
                let status = session
                    .start_manoeuvre(&start.ship, start.spec, &start.author)
                    .map_err(|e| {
                        anyhow!(
                            "tick {tick}: manoeuvre {} of ship {}: {}",
                            start.manoeuvre,
                            start.ship,
                            e.body.error.message
                        )
                    })?;
                if status.id != start.manoeuvre {
                    bail!(
                        "tick {tick}: the recording's manoeuvre {} was re-simulated as {}: \
                         a manoeuvre is missing from the recording",
                        start.manoeuvre,
                        status.id
                    );
                }
                report.manoeuvres += 1;
            }
            for (ship, mid, author) in input.cancels {
                session.manoeuvre(&ship, &mid, Some(author)).map_err(|e| {
                    anyhow!(
                        "tick {tick}: cancelling manoeuvre {mid}: {}",
                        e.body.error.message
                    )
                })?;
            }
            for id in input.removals {
                // The ship is gone either way; a refusal shows in the states below.
                let _ = session.remove(id);
                report.removals += 1;
            }
        }
        let frame = session.advance(0, false);
        report.ticks += 1;
        if frame.tick != tick {
            bail!(
                "the re-simulation produced tick {} for tick {tick}",
                frame.tick
            );
        }
        let produced: BTreeMap<&str, &ShipState> =
            frame.states.iter().map(|s| (s.id.as_str(), s)).collect();
        let expected: BTreeMap<&str, &ShipState> =
            expected.iter().map(|(id, s)| (id.as_str(), s)).collect();
        if let Some(difference) = compare_tick(tick, &expected, &produced) {
            report.first_difference = Some(difference);
            return Ok(false);
        }
        report.states_compared += expected.len() as u64;
        Ok(true)
    }
}
