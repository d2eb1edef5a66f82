//! The `wheelhouse` command line: one module per subcommand.

pub mod manoeuvre;
pub mod report;
pub mod serve;
pub mod ships;
