//! `wheelhouse ships`: list the ship models this installation knows.

use std::path::PathBuf;

use anyhow::Context;

use crate::physics::equilibrium::steady_surge_speed;
use crate::ships::ShipRegistry;

#[derive(Debug, Clone, Default, clap::Args)]
pub struct ShipsArgs {
    /// Print a JSON array instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Directory of extra ship files (default: ./config/ships when it exists).
    #[arg(long, value_name = "DIR")]
    pub ships_dir: Option<PathBuf>,
}

/// The registry a command uses: the presets plus `dir`, or `./config/ships` if present.
pub fn registry(dir: Option<&PathBuf>) -> anyhow::Result<ShipRegistry> {
    match dir {
        Some(dir) => ShipRegistry::with_dir(dir).context("loading ship files"),
        None => {
            let default = PathBuf::from("config/ships");
            if default.is_dir() {
                ShipRegistry::with_dir(&default).context("loading ship files")
            } else {
                Ok(ShipRegistry::builtin())
            }
        }
    }
}

pub fn run(args: ShipsArgs) -> anyhow::Result<()> {
    let reg = registry(args.ships_dir.as_ref())?;
    let rows: Vec<serde_json::Value> = reg
        .models()
        .map(|m| {
            let s = &m.spec;
            serde_json::json!({
                "id": s.id,
                "name": s.name,
                "family": m.family(),
                "length_m": s.particulars.length_m,
                "beam_m": s.particulars.beam_m,
                "approach_rps": s.approach.rps,
                "approach_speed_mps": steady_surge_speed(m, s.approach.rps),
                "max_rudder_deg": s.limits.max_rudder_deg,
                "rudder_rate_degps": s.limits.rudder_rate_degps,
                "rps_max_ahead": s.limits.rps_max_ahead,
                "rps_max_astern": s.limits.rps_max_astern,
            })
        })
        .collect();
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    println!(
        "{:<16} {:<13} {:>8} {:>9} {:>10}  name",
        "id", "family", "L (m)", "U0 (m/s)", "rps"
    );
    for r in &rows {
        println!(
            "{:<16} {:<13} {:>8.2} {:>9.4} {:>10.4}  {}",
            r["id"].as_str().unwrap_or_default(),
            r["family"].as_str().unwrap_or_default(),
            r["length_m"].as_f64().unwrap_or_default(),
            r["approach_speed_mps"].as_f64().unwrap_or_default(),
            r["approach_rps"].as_f64().unwrap_or_default(),
            r["name"].as_str().unwrap_or_default(),
        );
    }
    Ok(())
}
