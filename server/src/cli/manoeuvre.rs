//! `wheelhouse manoeuvre`: standard manoeuvres from the command line.

#[derive(Debug, Clone, clap::Subcommand)]
pub enum ManoeuvreCommand {}

pub fn run(cmd: ManoeuvreCommand) -> anyhow::Result<()> {
    match cmd {}
}
