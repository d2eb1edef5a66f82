//! `wheelhouse ships`: list the ship models.

#[derive(Debug, Clone, Default, clap::Args)]
pub struct ShipsArgs {}

pub fn run(_args: ShipsArgs) -> anyhow::Result<()> {
    Ok(())
}
