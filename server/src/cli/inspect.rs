//! `wheelhouse inspect FILE.mcap [--csv SHIP]`: what a recording holds, or one ship's
//! track as CSV (to standard output, or `--out FILE`).

use std::io::Write as _;
use std::path::PathBuf;

use crate::replay::{inspect, Recorded};

#[derive(Debug, Clone, clap::Args)]
pub struct InspectArgs {
    /// The recording (a damaged one is read up to its last complete chunk).
    pub file: PathBuf,
    /// Export this ship's track as CSV instead of the summary.
    #[arg(long, value_name = "SHIP")]
    pub csv: Option<String>,
    /// With --csv: write to this file instead of standard output.
    #[arg(long, value_name = "FILE", requires = "csv")]
    pub out: Option<PathBuf>,
}

pub fn run(args: InspectArgs) -> anyhow::Result<()> {
    let rec = Recorded::open(&args.file)?;
    match &args.csv {
        None => {
            println!("recording: {}", args.file.display());
            print!("{}", inspect::summary(&rec));
        }
        Some(ship) => {
            let mut out: Box<dyn std::io::Write> = match &args.out {
                Some(path) => Box::new(std::io::BufWriter::new(std::fs::File::create(path)?)),
                None => Box::new(std::io::stdout().lock()),
            };
            let written = inspect::write_csv(&rec, ship, &mut out).and_then(|_| Ok(out.flush()?));
            // `inspect --csv SHIP | head` closes the pipe early: that is not an error.
            if let Err(e) = written {
                let closed = e
                    .downcast_ref::<std::io::Error>()
                    .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe);
                if !closed {
                    return Err(e);
                }
            }
        }
    }
    Ok(())
}
