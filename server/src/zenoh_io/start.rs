//! Opening the Zenoh session and starting the publishing task.

use std::sync::Arc;

use anyhow::Context;
use tokio::sync::{mpsc, oneshot, watch};

use super::config::zenoh_config;
use super::environment;
use super::handle::ZenohHandle;
use super::keys::Keys;
use super::publish::{Publishing, DECLARE_BUDGET};
use super::ship::Shared;
use super::sink::ZenohSink;
use super::ZenohSettings;
use crate::sim::messages::{FrameSink, Requests, TickFrame};

/// Frames the publishing task may fall behind by before the loop's offers are refused.
pub const FRAME_QUEUE: usize = 8;

/// Opens the session and starts publishing the frames the returned sink is offered; helm
/// orders go to the tick loop through `requests`, and `latest` answers state queries.
/// Must be called within a tokio runtime (the task and the helm replies run on it).
pub async fn start(
    settings: &ZenohSettings,
    requests: Requests,
    latest: watch::Receiver<Arc<TickFrame>>,
) -> anyhow::Result<(Box<dyn FrameSink>, ZenohHandle)> {
    let keys = Keys::new(&settings.prefix)?;
    let config = zenoh_config(settings)?;
    let session = zenoh::open(config)
        .await
        .map_err(anyhow::Error::from_boxed)
        .with_context(|| format!("cannot open the zenoh session on {:?}", settings.listen))?;
    tracing::info!(
        zid = %session.zid(),
        listen = ?settings.listen,
        connect = ?settings.connect,
        prefix = %settings.prefix,
        "zenoh session open"
    );
    environment::declare(
        &session,
        keys.environment(),
        requests.clone(),
        latest.clone(),
        tokio::runtime::Handle::current(),
    )
    .await
    .context("cannot declare the environment key")?;
    let shared = Shared {
        session: session.clone(),
        keys,
        requests,
        latest,
        runtime: tokio::runtime::Handle::current(),
    };
    let (frames, queue) = mpsc::channel(FRAME_QUEUE);
    let (shutdown, stop) = oneshot::channel();
    let publishing = tokio::spawn(Publishing::new(shared, DECLARE_BUDGET).run(queue, stop));
    let handle = ZenohHandle::new(
        session,
        settings.listen.clone(),
        settings.prefix.clone(),
        shutdown,
        publishing,
    );
    Ok((Box::new(ZenohSink::new(frames)), handle))
}
