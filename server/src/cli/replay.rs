//! `wheelhouse replay FILE.mcap`: republish a recording at recorded pace, or with
//! `--verify` re-simulate it and check every state bit for bit.
//!
//! Republishing goes to Zenoh (the live server's key expressions under `--prefix`) and to
//! a live Foxglove server, both on loopback unless told otherwise. `--verify` publishes
//! nothing: it exits 0 if the re-simulation reproduces every recorded state, 1 with the
//! first difference, 2 when the recording cannot be verified at all ([`exit`]).

use std::net::SocketAddr;
use std::path::PathBuf;

use super::exit::{self, Exit};
use crate::foxglove_live::FoxgloveSettings;
use crate::replay::{self, Recorded, ReplayOptions};
use crate::zenoh_io::ZenohSettings;

#[derive(Debug, Clone, clap::Args)]
pub struct ReplayArgs {
    /// The recording (a damaged one is replayed up to its last complete chunk).
    pub file: PathBuf,
    /// Pace: recorded time × this (2 = twice as fast).
    #[arg(long, default_value_t = 1.0, value_name = "X")]
    pub speed: f64,
    /// Start at this sim time, seconds from the recording's start.
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub from: Option<f64>,
    /// Stop after this sim time, seconds.
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub to: Option<f64>,
    /// Re-simulate from the recorded first states, orders and actions and compare every
    /// state bit for bit instead of republishing. Given a session's first file, the parts
    /// it rolled to (FILE's stem + .part0002.mcap, ...) are verified after it, in order.
    #[arg(long)]
    pub verify: bool,
    /// With --verify: print the report as JSON.
    #[arg(long)]
    pub json: bool,
    /// First chunk(s) of the Zenoh key expressions ({prefix}/ships/{id}/state).
    #[arg(long, default_value = "wheelhouse", value_name = "PREFIX")]
    pub prefix: String,
    /// Zenoh endpoint to listen on; repeat for several.
    #[arg(long = "zenoh-listen", value_name = "ENDPOINT")]
    pub zenoh_listen: Vec<String>,
    /// Zenoh endpoint to connect to (e.g. a router); repeat for several.
    #[arg(long = "zenoh-connect", value_name = "ENDPOINT")]
    pub zenoh_connect: Vec<String>,
    /// Do not publish on Zenoh.
    #[arg(long)]
    pub no_zenoh: bool,
    /// The live Foxglove server's address.
    #[arg(long, default_value = "127.0.0.1:8765", value_name = "ADDR")]
    pub foxglove: SocketAddr,
    /// Do not start a live Foxglove server.
    #[arg(long)]
    pub no_foxglove: bool,
}

pub fn run(args: ReplayArgs) -> anyhow::Result<()> {
    if args.verify {
        return verify(&args.file, args.json);
    }
    // The metadata, channels and each ship's latest state (for the layout): the frames
    // themselves are streamed from the file as they are due.
    let rec = Recorded::digest(&args.file, "replay: reading")?;
    if let Some((offset, why)) = &rec.damage {
        eprintln!(
            "wheelhouse: {} has no summary or is damaged; read up to byte {offset} ({why})",
            args.file.display()
        );
    }
    let zenoh = (!args.no_zenoh).then(|| {
        let mut z = ZenohSettings {
            prefix: args.prefix.clone(),
            ..ZenohSettings::default()
        };
        if !args.zenoh_listen.is_empty() || !args.zenoh_connect.is_empty() {
            z.listen = args.zenoh_listen.clone();
            z.connect = args.zenoh_connect.clone();
        }
        z
    });
    let foxglove = (!args.no_foxglove).then(|| FoxgloveSettings {
        enabled: true,
        listen: args.foxglove,
        ..FoxgloveSettings::default()
    });
    let options = ReplayOptions {
        speed: args.speed,
        from_s: args.from,
        to_s: args.to,
        zenoh,
        foxglove,
    };
    // A layout for this recording's ships, for whoever opens Foxglove on the replay.
    match super::layout::write_for_replay(&rec, &args.file) {
        Ok(path) => println!("foxglove layout: {}", path.display()),
        Err(e) => eprintln!("wheelhouse: no Foxglove layout: {e:#}"),
    }
    let runtime = tokio::runtime::Runtime::new()?;
    let report = runtime.block_on(replay::replay(&args.file, &rec, &options, |zenoh, port| {
        println!("replaying {}", args.file.display());
        if !zenoh.is_empty() {
            println!("zenoh: {} (prefix {})", zenoh.join(", "), args.prefix);
        }
        if let Some(port) = port {
            println!("foxglove: ws://{}:{port}", args.foxglove.ip());
        }
    }))?;
    println!(
        "replayed {} frames, {} states (ticks {} to {})",
        report.frames,
        report.states,
        report.first_tick.map_or("-".into(), |t| t.to_string()),
        report.last_tick.map_or("-".into(), |t| t.to_string())
    );
    Ok(())
}

fn verify(file: &std::path::Path, json: bool) -> anyhow::Result<()> {
    // Whatever stops the re-simulation before a comparison could fail means "not
    // verified", never "different".
    let report = replay::verify(file)
        .map_err(|e| Exit::new(exit::CANNOT_VERIFY, format!("cannot verify: {e:#}")))?;
    if let Some((offset, why)) = &report.damage {
        eprintln!(
            "wheelhouse: {} has no summary or is damaged; verified up to byte {offset} ({why})",
            file.display()
        );
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "re-simulated {} ticks: {} ships, {} orders, {} environment changes, {} time-scale \
             changes, {} placements, {} autopilot engagements, {} manoeuvres, {} removals; \
             {} states compared ({} physics lane code)",
            report.ticks,
            report.ships,
            report.orders_applied,
            report.environment_changes,
            report.clock_changes,
            report.placements,
            report.autopilot_engagements,
            report.manoeuvres,
            report.removals,
            report.states_compared,
            report.lane_code
        );
        if report.files.len() > 1 {
            println!(
                "the session's recording rolled: verified {} files in order, {} to {}",
                report.files.len(),
                file.display(),
                report.files.last().map_or(file, |f| f.as_path()).display()
            );
        }
        if let Some(tick) = report.resumed_at_tick {
            println!("the file starts at tick {tick} (a resumed session): verified from there");
        }
    }
    match &report.first_difference {
        None => {
            if !json {
                println!("identical: every recorded state reproduced bit for bit");
            }
            Ok(())
        }
        Some(d) => Err(Exit::new(
            exit::DIFFERENCE,
            format!(
                "first difference at tick {}, ship {}, {}: recorded {}, re-simulated {}",
                d.tick, d.ship, d.field, d.recorded, d.resimulated
            ),
        )
        .into()),
    }
}
