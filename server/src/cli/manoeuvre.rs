//! `wheelhouse manoeuvre`: the standard manoeuvres from the command line, with their IMO
//! metrics as a table or as one JSON object, and the time series as CSV, SVG or MCAP.

use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::Serialize;

use super::ships::registry;
use crate::manoeuvre::approach::ApproachKeys;
use crate::manoeuvre::imo::Criterion;
use crate::manoeuvre::run::Run;
use crate::manoeuvre::trace::to_csv;
use crate::manoeuvre::zigzag::Side;
use crate::manoeuvre::{charts, drive, speed, ApproachMode, Conditions};
use crate::physics::{Controls, EnvironmentSpec, DEFAULT_DT_S};
use crate::recorder::{RecorderSettings, Recording, SessionInfo};
use crate::sim::frame::TickFrame;
use crate::sim::settings::SessionSettings;
use crate::sim::snapshot::{ship_state, Orders, Stamp};
use crate::wall_time::unix_ms_now;
use client_proto::{HelmOrder, HelmRecord, OrderSource, ShipStatus};

#[derive(Debug, Clone, clap::Subcommand)]
pub enum ManoeuvreCommand {
    /// Turning circle: rudder hard over from a steady approach.
    #[command(allow_negative_numbers = true)]
    Turning {
        #[command(flatten)]
        common: Common,
        /// Rudder angle, degrees, positive to starboard.
        #[arg(long, value_name = "DEG")]
        rudder: f64,
        #[command(flatten)]
        output: Output,
    },
    /// Zigzag δ/ψ: rudder reversed at each heading deviation of ψ.
    #[command(allow_negative_numbers = true)]
    Zigzag {
        #[command(flatten)]
        common: Common,
        /// Rudder angle δ, degrees (its side is set by --first).
        #[arg(long, value_name = "DEG")]
        rudder: f64,
        /// Heading deviation ψ at which the rudder is reversed, degrees.
        #[arg(long, value_name = "DEG")]
        heading: f64,
        #[arg(long, value_enum, default_value_t = Side::Starboard)]
        first: Side,
        #[command(flatten)]
        output: Output,
    },
    /// Crash stop: full astern from the approach condition, rudder amidships.
    #[command(allow_negative_numbers = true)]
    Stopping {
        #[command(flatten)]
        common: Common,
        /// Astern revolutions (default: the ship's astern limit), negative.
        #[arg(long, value_name = "N")]
        rps_astern: Option<f64>,
        #[command(flatten)]
        output: Output,
    },
    /// Steady straight-ahead speed at given revolutions (the paper's speed test), on
    /// heading 000° in the given wind and current; `--rps` may be negative (astern). The
    /// time series (`--csv`, `--svg`, `--mcap`) holds the steady run for ten ship lengths.
    #[command(allow_negative_numbers = true)]
    Speed {
        #[command(flatten)]
        common: Common,
        #[command(flatten)]
        output: Output,
    },
}

#[derive(Debug, Clone, clap::Args)]
pub struct Common {
    /// Ship model id, or the path of a ship file.
    #[arg(long, value_name = "ID")]
    ship: String,
    /// Approach revolutions per second (default: the ship's approach condition).
    #[arg(long, value_name = "N")]
    rps: Option<f64>,
    /// The start: `steady` is the equilibrium on heading 000° in the given wind and
    /// current (surge balance, and the drift angle and check helm that hold the heading;
    /// `--json` reports them as approach_drift_deg and approach_rudder_deg); `calm` is
    /// the calm-water approach (no drift, rudder amidships) whatever the wind. Where no
    /// steady approach exists within the rudder's range the run starts calm, says so on
    /// stderr and reports approach_steady: false.
    #[arg(long, value_enum, value_name = "HOW", default_value_t = ApproachMode::Steady)]
    approach: ApproachMode,
    /// Integrator step, seconds.
    #[arg(long, value_name = "S", default_value_t = DEFAULT_DT_S)]
    dt: f64,
    /// Directory of extra ship files (default: ./config/ships when it exists).
    #[arg(long, value_name = "DIR")]
    ships_dir: Option<PathBuf>,
    /// True wind speed, m/s (forces on the ship's windage).
    #[arg(long, value_name = "MPS", default_value_t = 0.0)]
    wind_speed: f64,
    /// Degrees true the wind comes from.
    #[arg(long, value_name = "DEG", default_value_t = 0.0)]
    wind_from: f64,
    /// Current speed, m/s.
    #[arg(long, value_name = "MPS", default_value_t = 0.0)]
    current_speed: f64,
    /// Degrees true the current sets toward.
    #[arg(long, value_name = "DEG", default_value_t = 0.0)]
    current_toward: f64,
    /// Water depth, m (default: deep water). Below 4 × draught the MMG standard model's
    /// hull, wake, thrust-deduction and flow-straightening coefficients take the Kijima-type
    /// shallow-water factors (docs/physics.md §7.4); `--json` adds depth_m and h_over_t.
    /// At least 1.2 × draught; the paper family has no shallow-water correction yet.
    #[arg(long, value_name = "M")]
    depth_m: Option<f64>,
}

#[derive(Debug, Clone, clap::Args)]
pub struct Output {
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Write the time series as CSV.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Write the trajectory (or, for a zigzag, heading and rudder against time) as SVG.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
    /// Write every step as an MCAP recording (the server's channels), for Foxglove.
    #[arg(long, value_name = "FILE")]
    mcap: Option<PathBuf>,
}

pub fn run(cmd: ManoeuvreCommand) -> anyhow::Result<()> {
    match cmd {
        ManoeuvreCommand::Turning {
            common,
            rudder,
            output,
        } => {
            let (model, cond) = setup(&common)?;
            let (result, run) = drive::turning(model, &cond, rudder)?;
            let svg_text = output
                .svg
                .as_ref()
                .map(|_| charts::turning_svg(&run, &result));
            finish(
                &output,
                depth_keys(&common, &run),
                &run,
                svg_text,
                &result,
                &result.imo,
                || {
                    let l = result.length_m;
                    vec![
                        (
                            "advance",
                            format!("{:.3} m  ({:.4} L)", result.advance_m, result.advance_m / l),
                        ),
                        (
                            "transfer",
                            format!(
                                "{:.3} m  ({:.4} L)",
                                result.transfer_m,
                                result.transfer_m / l
                            ),
                        ),
                        (
                            "tactical diameter",
                            format!(
                                "{:.3} m  ({:.4} L)",
                                result.tactical_diameter_m,
                                result.tactical_diameter_m / l
                            ),
                        ),
                        (
                            "steady turning diameter",
                            format!(
                                "{:.3} m  ({:.4} L)",
                                result.steady_turning_diameter_m,
                                result.steady_turning_diameter_m / l
                            ),
                        ),
                        (
                            "steady speed ratio U/U0",
                            format!("{:.4}", result.steady_speed_ratio),
                        ),
                        ("time to 90°", format!("{:.2} s", result.time_to_90_s)),
                        ("approach", approach(&result.approach_speed_mps, result.rps)),
                        ("measured at", result.reference_point.to_owned()),
                    ]
                },
            )
        }
        ManoeuvreCommand::Zigzag {
            common,
            rudder,
            heading,
            first,
            output,
        } => {
            let (model, cond) = setup(&common)?;
            let (result, run) = drive::zigzag(model, &cond, rudder, heading, first)?;
            let svg_text = output
                .svg
                .as_ref()
                .map(|_| charts::zigzag_svg(&run, &result));
            finish(
                &output,
                depth_keys(&common, &run),
                &run,
                svg_text,
                &result,
                &result.imo,
                || {
                    vec![
                        (
                            "first overshoot",
                            format!("{:.2}°", result.first_overshoot_deg),
                        ),
                        (
                            "second overshoot",
                            format!("{:.2}°", result.second_overshoot_deg),
                        ),
                        (
                            "initial turning time",
                            format!("{:.2} s", result.initial_turning_time_s),
                        ),
                        (
                            "time to first overshoot",
                            format!("{:.2} s", result.time_to_first_overshoot_s),
                        ),
                        ("approach", approach(&result.approach_speed_mps, result.rps)),
                        ("measured at", result.reference_point.to_owned()),
                    ]
                },
            )
        }
        ManoeuvreCommand::Stopping {
            common,
            rps_astern,
            output,
        } => {
            let (model, cond) = setup(&common)?;
            let (result, run) = drive::stopping(model, &cond, rps_astern)?;
            let svg_text = output
                .svg
                .as_ref()
                .map(|_| charts::stopping_svg(&run, &result));
            finish(
                &output,
                depth_keys(&common, &run),
                &run,
                svg_text,
                &result,
                &result.imo,
                || {
                    let l = result.length_m;
                    vec![
                        (
                            "track reach",
                            format!(
                                "{:.2} m  ({:.3} L)",
                                result.track_reach_m,
                                result.track_reach_m / l
                            ),
                        ),
                        (
                            "head reach",
                            format!(
                                "{:.2} m  ({:.3} L)",
                                result.head_reach_m,
                                result.head_reach_m / l
                            ),
                        ),
                        (
                            "lateral deviation",
                            format!("{:.2} m", result.lateral_deviation_m),
                        ),
                        ("stopping time", format!("{:.1} s", result.stopping_time_s)),
                        (
                            "heading change",
                            format!("{:+.2}°", result.heading_change_deg),
                        ),
                        ("astern revolutions", format!("{} rps", result.rps_astern)),
                        ("shaft stopped", seconds(result.shaft_stopped_s)),
                        ("full astern reached", seconds(result.full_astern_s)),
                        ("approach", approach(&result.approach_speed_mps, result.rps)),
                    ]
                    .into_iter()
                    .chain(
                        // Only a ship with an engine reversal sequence fires astern.
                        result
                            .astern_firing_s
                            .map(|t| ("firing astern", format!("{t:.1} s"))),
                    )
                    .chain(result.experience.as_ref().map(|e| {
                        (
                            "published experience",
                            format!(
                                "head reach {}–{} L ({}): {}",
                                e.head_reach_min_l,
                                e.head_reach_max_l,
                                e.source,
                                if e.within { "within" } else { "outside" }
                            ),
                        )
                    }))
                    .collect()
                },
            )
        }
        ManoeuvreCommand::Speed { common, output } => {
            let (model, cond) = setup(&common)?;
            let rps = common.rps.unwrap_or(model.spec.approach.rps);
            let (result, mut run) = speed::speed(model, &cond, rps)?;
            if output.csv.is_some() || output.svg.is_some() || output.mcap.is_some() {
                speed::hold(&mut run)?;
            }
            let svg_text = output
                .svg
                .as_ref()
                .map(|_| charts::speed_svg(&run, &result));
            write_files(&output, &run, svg_text)?;
            if output.json {
                println!("{}", with_depth(&result, depth_keys(&common, &run))?);
            } else {
                let r = &result;
                println!(
                    "{} at {} rps: steady speed {:.5} m/s (Fn {:.4})",
                    r.ship, r.rps, r.speed_mps, r.froude_number
                );
                let k = &r.approach;
                if k.approach_drift_deg != 0.0 || k.approach_rudder_deg != 0.0 {
                    println!(
                        "  drift {:.3}°, check helm {:+.3}° on heading 000°",
                        k.approach_drift_deg, k.approach_rudder_deg
                    );
                }
            }
            Ok(())
        }
    }
}

fn setup(
    common: &Common,
) -> anyhow::Result<(std::sync::Arc<crate::physics::ShipModel>, Conditions)> {
    let mut model = registry(common.ships_dir.as_ref())?.resolve(&common.ship)?;
    if let Some(depth_m) = common.depth_m {
        let spec = crate::physics::shallow_water::in_depth(&model.spec, depth_m, "--depth-m")
            .map_err(|e| anyhow::anyhow!("{}: {}", e.key, e.reason))?;
        model = std::sync::Arc::new(
            crate::physics::ShipModel::new(spec)
                .map_err(|e| anyhow::anyhow!("--depth-m: {}: {}", e.key, e.reason))?,
        );
    }
    let cond = Conditions {
        rps: common.rps,
        approach: common.approach,
        dt_s: common.dt,
        env: EnvironmentSpec {
            wind_speed_mps: common.wind_speed,
            wind_from_deg: common.wind_from,
            current_speed_mps: common.current_speed,
            current_toward_deg: common.current_toward,
            ..EnvironmentSpec::default()
        },
    };
    warn_approach(&model, &cond);
    Ok((model, cond))
}

/// A time from the order, or why there is none.
fn seconds(t: Option<f64>) -> String {
    t.map_or("not before the stop".to_owned(), |t| format!("{t:.1} s"))
}

fn approach(speed: &f64, rps: f64) -> String {
    format!("{speed:.4} m/s at {rps} rps")
}

/// The approach's drift and check helm, for the table.
fn approach_row(k: &ApproachKeys) -> (&'static str, String) {
    (
        "approach drift, helm",
        format!(
            "{:.3}°, {:+.3}°{}",
            k.approach_drift_deg,
            k.approach_rudder_deg,
            if k.approach_steady {
                ""
            } else {
                " (not steady)"
            }
        ),
    )
}

/// Says on stderr when the steady approach cannot be had and the run starts calm (before
/// the manoeuvre, which may then fail for its own reasons).
fn warn_approach(model: &crate::physics::ShipModel, cond: &Conditions) {
    let rps = cond.rps.unwrap_or(model.spec.approach.rps);
    if !rps.is_finite() || cond.env.validate().is_err() {
        return;
    }
    let field = crate::physics::EnvironmentField::new(cond.env.clone());
    let approach = crate::manoeuvre::approach::Approach::new(model, rps, cond.approach, &field);
    if let Some(reason) = &approach.failure {
        eprintln!(
            "wheelhouse: no steady approach in this wind and current ({reason}); \
             starting from the calm-water approach instead (approach_steady: false)"
        );
    }
}

/// `depth_m` and `h_over_t` for the JSON, when a depth was given.
fn depth_keys(common: &Common, run: &Run) -> Option<(f64, f64)> {
    common
        .depth_m
        .map(|d| (d, d / run.model.spec.particulars.draught_m))
}

/// `result` as JSON, with the depth keys after its own when there are some.
fn with_depth<T: Serialize>(result: &T, depth: Option<(f64, f64)>) -> anyhow::Result<String> {
    let Some((depth_m, h_over_t)) = depth else {
        return Ok(serde_json::to_string(result)?);
    };
    let mut value = serde_json::to_value(result)?;
    if let Some(map) = value.as_object_mut() {
        map.insert("depth_m".into(), depth_m.into());
        map.insert("h_over_t".into(), h_over_t.into());
    }
    Ok(serde_json::to_string(&value)?)
}

/// Writes the requested files and prints the result.
fn finish<T: Serialize>(
    output: &Output,
    depth: Option<(f64, f64)>,
    run: &Run,
    svg_text: Option<String>,
    result: &T,
    imo: &[Criterion],
    rows: impl FnOnce() -> Vec<(&'static str, String)>,
) -> anyhow::Result<()> {
    write_files(output, run, svg_text)?;
    if output.json {
        println!("{}", with_depth(result, depth)?);
        return Ok(());
    }
    println!("{} ({})", run.model.spec.name, run.model.id());
    let k = &run.approach.keys;
    let shown = k.approach_drift_deg != 0.0 || k.approach_rudder_deg != 0.0 || !k.approach_steady;
    let depth_row = depth.map(|(d, h_t)| ("water depth", format!("{d} m (h/T {h_t:.3})")));
    for (name, value) in rows()
        .into_iter()
        .chain(shown.then(|| approach_row(k)))
        .chain(depth_row)
    {
        println!("  {name:<24} {value}");
    }
    if imo.is_empty() {
        println!("  IMO criteria: none apply to this manoeuvre");
    }
    for c in imo {
        println!(
            "  IMO {:<20} {:.3} {} (limit {} {})  {}",
            c.name,
            c.value,
            c.unit,
            c.limit,
            c.unit,
            if c.pass { "PASS" } else { "FAIL" }
        );
    }
    Ok(())
}

/// Writes the `--csv`, `--svg` and `--mcap` files asked for.
fn write_files(output: &Output, run: &Run, svg_text: Option<String>) -> anyhow::Result<()> {
    if let Some(path) = &output.csv {
        write(path, &to_csv(&run.samples))?;
    }
    if let (Some(path), Some(text)) = (&output.svg, svg_text) {
        write(path, &text)?;
    }
    if let Some(path) = &output.mcap {
        write_mcap(path, run).with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

/// The run as a recording: one frame per integrator step (the manoeuvre's own time grid,
/// events included), with the orders it gave as helm records, at the default session
/// origin so that Foxglove's map shows the track.
fn write_mcap(path: &Path, run: &Run) -> anyhow::Result<()> {
    let session = SessionSettings::default();
    let plane = session.plane();
    let started_unix_ns = unix_ms_now() * 1_000_000;
    let info = SessionInfo {
        started_unix_ns,
        origin_lat_deg: session.origin_lat_deg,
        origin_lon_deg: session.origin_lon_deg,
        tick_hz: 1.0 / run.dt,
        dt_s: run.dt,
        version: env!("CARGO_PKG_VERSION").to_owned(),
        models: vec![run.model.spec.clone()],
    };
    let mut recording = Recording::create(path, &RecorderSettings::default(), &info)?;
    let id = run.model.id();
    let mut previous: Option<Controls> = None;
    for (i, sample) in run.samples.iter().enumerate() {
        let tick = i as u64;
        let wall_time_unix_ms = (started_unix_ns / 1_000_000) + (sample.t * 1000.0) as u64;
        // A sample holds the orders of the step that led to it; the orders in force from
        // this instant on are those of the next sample.
        let controls = run.samples.get(i + 1).unwrap_or(sample).controls;
        let orders = Orders {
            rudder_deg: controls.rudder_order_rad.to_degrees(),
            rps: controls.rps_order,
        };
        let mut frame = TickFrame {
            tick,
            sim_time_s: sample.t,
            wall_time_unix_ms,
            ..TickFrame::default()
        };
        if previous != Some(controls) {
            frame.helm.push(HelmRecord {
                id: id.to_owned(),
                source: OrderSource::Scenario,
                order: HelmOrder {
                    rudder_deg: Some(orders.rudder_deg),
                    rps: Some(orders.rps),
                },
                telegraph: None,
                accepted: true,
                error: None,
                received_tick: tick,
                applied_tick: Some(tick),
                sim_time_s: sample.t,
                wall_time_unix_ms,
            });
            previous = Some(controls);
        }
        let stamp = Stamp {
            id,
            model: id,
            tick,
            seq: tick,
            sim_time_s: sample.t,
            wall_time_unix_ms,
            status: ShipStatus::Ok,
        };
        let env = run.field.at(
            run.field.wind_at(sample.t),
            sample.state.x_m,
            sample.state.y_m,
        );
        frame
            .states
            .push(ship_state(stamp, &sample.state, &orders, &env, &plane));
        frame.last = i + 1 == run.samples.len();
        recording.write_frame(&frame)?;
    }
    recording.finish()?;
    Ok(())
}

fn write(path: &Path, text: &str) -> anyhow::Result<()> {
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}
