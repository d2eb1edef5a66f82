//! `wheelhouse serve`: run the simulation server.

#[derive(Debug, Clone, Default, clap::Args)]
pub struct ServeArgs {}

pub fn run(_args: ServeArgs) -> anyhow::Result<()> {
    anyhow::bail!("the server is being assembled in this change")
}
