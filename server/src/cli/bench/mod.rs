//! `wheelhouse bench`: the performance figures of issue 7, measured on this machine.
//!
//! One file per command: [`physics`] (ship-steps per second of the fleet step),
//! [`server`] (a real server with N ships, recording and publishing, watched by a Zenoh
//! subscriber in another process), [`latency`] (helm order to published state),
//! [`startup`] (process start to serving) and [`growth`] (CPU per tick against the fleet
//! size, as an SVG). [`subscriber`] is the hidden subcommand the server bench spawns;
//! `profile` is the server bench's `--profile-stages`, `sub_process` its handle on the
//! subscriber's process.
//! With `--json` each prints one JSON object whose keys are a public contract.

pub mod growth;
pub mod latency;
pub mod measure;
pub mod physics;
mod profile;
mod rss;
pub mod server;
pub mod startup;
mod sub_process;
pub mod subscriber;

#[derive(Debug, Clone, clap::Subcommand)]
pub enum BenchCommand {
    /// Fleet physics throughput: ship-steps per second and ns per ship-step.
    Physics(physics::PhysicsArgs),
    /// A real server with N ships at H Hz, recording and publishing on Zenoh to a
    /// subscriber in another process: tick lateness, throughput, CPU and memory.
    Server(server::ServerArgs),
    /// Helm latency: a Zenoh client's order put to the first published state showing it.
    Latency(latency::LatencyArgs),
    /// Start-up time: `wheelhouse serve` with the default fleet until /health answers.
    Startup(startup::StartupArgs),
    /// CPU per tick against the number of ships (several server runs), as JSON and SVG.
    Growth(growth::GrowthArgs),
    /// The server bench's Zenoh subscriber (run in its own process by `bench server`).
    #[command(hide = true)]
    Subscriber(subscriber::SubscriberArgs),
}

pub fn run(cmd: BenchCommand) -> anyhow::Result<()> {
    match cmd {
        BenchCommand::Physics(args) => physics::run(args),
        BenchCommand::Server(args) => server::run(args),
        BenchCommand::Latency(args) => latency::run(args),
        BenchCommand::Startup(args) => startup::run(args),
        BenchCommand::Growth(args) => growth::run(args),
        BenchCommand::Subscriber(args) => subscriber::run(args),
    }
}
