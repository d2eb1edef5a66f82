//! The `wheelhouse` binary: with no arguments it serves the default session; the
//! subcommands run the server, list ship models and run standard manoeuvres offline.

use clap::{CommandFactory as _, FromArgMatches as _, Parser, Subcommand};
use wheelhouse::cli;

#[derive(Parser)]
#[command(
    name = "wheelhouse",
    version,
    about = "Networked real-time ship bridge simulation server (MMG model)"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run the simulation server (the default when no subcommand is given).
    Serve(cli::serve::ServeArgs),
    /// List the ship models.
    Ships(cli::ships::ShipsArgs),
    /// Run a standard manoeuvre offline and print its IMO metrics.
    #[command(subcommand)]
    Manoeuvre(cli::manoeuvre::ManoeuvreCommand),
    /// Run the paper's validation programme for a ship and write a report with figures.
    Report(cli::report::ReportArgs),
    /// Republish a recording on Zenoh and Foxglove, or --verify it by re-simulation.
    #[command(after_help = cli::exit::REPLAY)]
    Replay(cli::replay::ReplayArgs),
    /// Summarise a recording, or export one ship's track as CSV.
    Inspect(cli::inspect::InspectArgs),
    /// Write a Foxglove layout for a recording's ships (map, 3D, plots, log, actions).
    Layout(cli::layout::LayoutArgs),
    /// Write a well-formed copy of a damaged recording.
    Recover(cli::recover::RecoverArgs),
    /// Run a Zenoh router between the processes of a session on several hosts.
    Router(cli::router::RouterArgs),
    /// Merge the recordings of one session's processes into one file, on one timeline.
    Merge(cli::merge::MergeArgs),
    /// Measure performance: physics, server under load, helm latency, start-up, growth.
    #[command(subcommand)]
    Bench(cli::bench::BenchCommand),
}

fn main() -> std::process::ExitCode {
    // Every command's --help ends with its exit statuses (cli::exit).
    let matches = cli::exit::document(Cli::command()).get_matches();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    if let Err(e) = lane_code_from_env() {
        eprintln!("wheelhouse: {e}");
        return std::process::ExitCode::from(2);
    }
    let result = match cli.command {
        None => cli::serve::run(cli::serve::ServeArgs::default()),
        Some(Command::Serve(args)) => cli::serve::run(args),
        Some(Command::Ships(args)) => cli::ships::run(args),
        Some(Command::Manoeuvre(cmd)) => cli::manoeuvre::run(cmd),
        Some(Command::Report(args)) => cli::report::run(args),
        Some(Command::Replay(args)) => cli::replay::run(args),
        Some(Command::Inspect(args)) => cli::inspect::run(args),
        Some(Command::Recover(args)) => cli::recover::run(args),
        Some(Command::Layout(args)) => cli::layout::run(args),
        Some(Command::Merge(args)) => cli::merge::run(args),
        Some(Command::Bench(cmd)) => cli::bench::run(cmd),
        Some(Command::Router(args)) => cli::router::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("wheelhouse: {e:#}");
            std::process::ExitCode::from(cli::exit::code_of(&e))
        }
    }
}

/// `WHEELHOUSE_LANE_CODE=portable` makes the physics step with its portable copy (four
/// lanes) even on an AVX2 or AVX-512 CPU, `avx2` with the AVX2 copies (a fleet eight lanes
/// to a group) even on an AVX-512 CPU, `avx512` insists on the sixteen-lane AVX-512 copy;
/// `auto` or unset chooses by the CPU.
/// All give the same bits; this is how a recording is shown to verify with each.
fn lane_code_from_env() -> Result<(), String> {
    use wheelhouse::physics::lanes::cpu::{
        cpu_has_avx2, cpu_has_avx512, force_avx2, force_portable,
    };
    const VAR: &str = "WHEELHOUSE_LANE_CODE";
    match std::env::var(VAR).as_deref() {
        Err(std::env::VarError::NotPresent) | Ok("" | "auto") => Ok(()),
        Ok("portable") => {
            force_portable(true);
            Ok(())
        }
        Ok("avx2") if cpu_has_avx2() => {
            force_avx2();
            Ok(())
        }
        Ok("avx2") => Err(format!("{VAR}=avx2, but this CPU has no AVX2")),
        Ok("avx512") if cpu_has_avx512() => Ok(()),
        Ok("avx512") => Err(format!(
            "{VAR}=avx512, but this CPU has no AVX-512 (F, DQ and VL)"
        )),
        Ok(other) => Err(format!(
            "{VAR}={other:?}: expected portable, avx2, avx512 or auto"
        )),
        Err(e) => Err(format!("{VAR}: {e}")),
    }
}
