//! `wheelhouse router`: a Zenoh router for a session spread over several hosts.
//!
//! The processes of a session on one host can connect to each other directly (peer
//! mode); between hosts they each connect to a router, which routes every key between
//! them. This is the `zenoh` crate in router mode with the project's rules (multicast
//! scouting off, explicit endpoints), so a deployment needs no separate `zenohd` install;
//! `zenohd` works just as well.

use anyhow::Context as _;

use crate::zenoh_io::{zenoh_config, ZenohSettings};

#[derive(Debug, Clone, clap::Args)]
pub struct RouterArgs {
    /// Endpoint to listen on; repeat for several.
    #[arg(long, value_name = "ENDPOINT", default_values_t = ["tcp/127.0.0.1:7446".to_string()])]
    pub listen: Vec<String>,
    /// Another router to connect to; repeat for several.
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// A Zenoh JSON5 configuration (access control, authentication) applied first.
    #[arg(long, value_name = "FILE")]
    pub zenoh_config: Option<std::path::PathBuf>,
}

pub fn run(args: RouterArgs) -> anyhow::Result<()> {
    let _ = tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| "info,zenoh=warn".into()),
        )
        .with_writer(std::io::stderr)
        .try_init();
    let settings = ZenohSettings {
        mode: "router".into(),
        listen: args.listen,
        connect: args.connect,
        config_file: args.zenoh_config,
        ..ZenohSettings::default()
    };
    let config = zenoh_config(&settings)?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("cannot start the async runtime")?;
    runtime.block_on(async move {
        let signals = super::serve::Signals::watch()?;
        let session = zenoh::open(config)
            .await
            .map_err(anyhow::Error::from_boxed)
            .with_context(|| format!("cannot start the router on {:?}", settings.listen))?;
        let mut out = std::io::stdout();
        use std::io::Write as _;
        let _ = writeln!(out, "wheelhouse router {}", env!("CARGO_PKG_VERSION"));
        for endpoint in &settings.listen {
            let _ = writeln!(out, "  zenoh:     {endpoint}");
        }
        let _ = writeln!(out, "Ctrl-C stops the router.");
        let _ = out.flush();
        signals.wait().await;
        session.close().await.map_err(anyhow::Error::from_boxed)?;
        Ok(())
    })
}
