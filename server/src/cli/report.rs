//! `wheelhouse report`: the paper's validation programme for one ship, as a report
//! directory (figures, `index.html`, `summary.json`, `summary.csv`), with progress on the
//! terminal while the manoeuvres run on every core.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

use super::ships::registry;
use crate::report;

#[derive(Debug, Clone, clap::Args)]
pub struct ReportArgs {
    /// Ship model id, or the path of a ship file.
    #[arg(long, value_name = "ID")]
    pub ship: String,
    /// Approach revolutions per second (default: the ship's approach condition).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub rps: Option<f64>,
    /// Directory to write the report into; created if missing, its report files replaced.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Worker threads for the manoeuvres (default: one per core).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// Directory of extra ship files (default: ./config/ships when it exists).
    #[arg(long, value_name = "DIR")]
    pub ships_dir: Option<PathBuf>,
}

pub fn run(args: ReportArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let model = registry(args.ships_dir.as_ref())?.resolve(&args.ship)?;
    let rps = report::approach_rps(&model, args.rps)?;
    report::prepare_dir(&args.out)?;
    let threads = match args.jobs {
        Some(n) => usize::from(n),
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };

    let bar = progress_bar(report::step_count(&model, rps) as u64);
    bar.set_message(format!("(starting {} at {rps} rps)", model.id()));
    let written = report::generate(&model, rps, &args.out, threads, &|step: &str| {
        bar.set_message(step.to_owned());
        bar.inc(1);
    });
    bar.finish_and_clear();
    let written = written?;

    let s = &written.summary;
    let failed: Vec<String> = s
        .criteria
        .iter()
        .filter(|c| !c.criterion.pass)
        .map(|c| format!("{} {} {}", c.manoeuvre, c.side, c.criterion.name))
        .collect();
    println!(
        "{} ({}) at {rps} rps: {} figures, {} IMO criteria, {} in {:.1} s on {threads} thread(s)",
        s.ship_name,
        s.ship,
        s.figures.len(),
        s.criteria.len(),
        if failed.is_empty() {
            "all pass".to_owned()
        } else {
            format!("failed: {}", failed.join(", "))
        },
        started.elapsed().as_secs_f64()
    );
    println!("{}", written.index.display());
    Ok(())
}

/// A bar on stderr when it is a terminal; silent otherwise (CI logs, pipes). The bar
/// takes the width the line leaves, so that it never wraps on a narrow terminal.
fn progress_bar(len: u64) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len);
    if let Ok(style) = ProgressStyle::with_template(
        "{spinner} {elapsed:>3} [{wide_bar}] {pos}/{len} done, last: {msg}",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.enable_steady_tick(Duration::from_millis(120));
    bar
}
