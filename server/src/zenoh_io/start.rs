//! Opening the Zenoh session, declaring the process's endpoints and starting the
//! publishing task.

use std::sync::atomic::AtomicUsize;
use std::sync::Arc;

use anyhow::Context;
use client_proto::{GridAnchor, ScheduledClockChange};
use tokio::sync::{mpsc, oneshot, watch};
use zenoh::key_expr::KeyExpr;
use zenoh::query::ConsolidationMode;
use zenoh::sample::{Sample, SampleKind};
use zenoh::Session;

use super::config::zenoh_config;
use super::directory::Directory;
use super::environment;
use super::forward::Forwarder;
use super::handle::ZenohHandle;
use super::helm::HelmInput;
use super::keys::Keys;
use super::latest_state::LatestState;
use super::own_list::OwnList;
use super::publish::{Publishing, DECLARE_BUDGET};
use super::sink::ZenohSink;
use super::{processes, session_clock, ZenohSettings};
use crate::access::Access;
use crate::limits::RateLimiter;
use crate::sim::frame::{FrameSink, TickFrame};
use crate::sim::request::messages::Requests;

/// Frames the publishing task may fall behind by before the loop's offers are refused.
pub const FRAME_QUEUE: usize = 8;

/// What the transport needs from the rest of the server.
pub struct ZenohInputs {
    /// Helm orders and instructor requests go to the tick loop through it.
    pub requests: Requests,
    /// The latest frame, which answers state queries.
    pub latest: watch::Receiver<Arc<TickFrame>>,
    /// Who may steer what (the attachment `bearer <token>`).
    pub access: Arc<Access>,
    /// Orders per second per client, shared with HTTP.
    pub limiter: Arc<RateLimiter>,
    /// This process's id in the session, in its owner tokens.
    pub process_id: String,
    /// The session's shared clock, when this process is one of several.
    pub cluster: Option<ClusterInputs>,
}

/// What the shared clock needs: the loop's clock for others to join, the changes this
/// process schedules, and the count of other processes for the session to read.
pub struct ClusterInputs {
    pub clock: watch::Receiver<GridAnchor>,
    pub changes: mpsc::Receiver<ScheduledClockChange>,
    pub peers: Arc<AtomicUsize>,
}

/// Opens the Zenoh session `settings` describe.
pub async fn open(settings: &ZenohSettings) -> anyhow::Result<Session> {
    let config = zenoh_config(settings)?;
    zenoh::open(config)
        .await
        .map_err(anyhow::Error::from_boxed)
        .with_context(|| format!("cannot open the zenoh session on {:?}", settings.listen))
}

/// Opens the session and starts publishing the frames the returned sink is offered.
/// Must be called within a tokio runtime (the task and the helm replies run on it).
pub async fn start(
    settings: &ZenohSettings,
    inputs: ZenohInputs,
) -> anyhow::Result<(Box<dyn FrameSink>, ZenohHandle)> {
    let session = open(settings).await?;
    start_on(session, settings, inputs).await
}

/// [`start`] on a session already open (the server opens it first to ask for the
/// session's clock before its tick loop exists).
pub async fn start_on(
    session: Session,
    settings: &ZenohSettings,
    inputs: ZenohInputs,
) -> anyhow::Result<(Box<dyn FrameSink>, ZenohHandle)> {
    let keys = Keys::new(&settings.prefix)?;
    tracing::info!(
        zid = %session.zid(),
        listen = ?settings.listen,
        connect = ?settings.connect,
        prefix = %settings.prefix,
        process = %inputs.process_id,
        "zenoh session open"
    );
    let runtime = tokio::runtime::Handle::current();
    environment::declare(
        &session,
        keys.environment(),
        inputs.requests.clone(),
        inputs.latest.clone(),
        runtime.clone(),
        inputs.access.clone(),
    )
    .await
    .context("cannot declare the environment key")?;
    if let Some(cluster) = inputs.cluster {
        session_clock::declare(
            &session,
            &keys,
            &inputs.process_id,
            cluster.clock,
            cluster.changes,
            inputs.requests.clone(),
        )
        .await
        .context("cannot declare the session clock")?;
        processes::watch_peers(&session, &keys, &inputs.process_id, cluster.peers).await?;
    }
    let directory = Directory::new(&inputs.process_id);
    watch_directory(&session, &keys, &directory, &runtime).await?;
    let list = OwnList::new(&inputs.process_id);
    let own_key = KeyExpr::try_from(keys.directory(&inputs.process_id))
        .map_err(anyhow::Error::from_boxed)
        .context("the process id in a key")?;
    let answerer = list.answerer(own_key.clone());
    session
        .declare_queryable(own_key)
        .callback(move |query| answerer.on_query(query))
        .background()
        .await
        .map_err(anyhow::Error::from_boxed)
        .context("cannot declare the process's directory queryable")?;
    let process_token = processes::declare_token(&session, &keys, &inputs.process_id).await?;
    let helm = Arc::new(HelmInput {
        keys: keys.clone(),
        session: session.clone(),
        requests: inputs.requests,
        access: inputs.access,
        limiter: inputs.limiter,
        directory: directory.clone(),
        latest: inputs.latest.clone(),
        runtime,
    });
    let helm_for_puts = helm.clone();
    session
        .declare_subscriber(keys.all_helms())
        .callback(move |sample| helm_for_puts.on_put(sample))
        .background()
        .await
        .map_err(anyhow::Error::from_boxed)
        .context("cannot declare the helm subscriber")?;
    session
        .declare_queryable(keys.all_helms())
        .callback(move |query| helm.on_query(query))
        .background()
        .await
        .map_err(anyhow::Error::from_boxed)
        .context("cannot declare the helm queryable")?;
    let latest = LatestState {
        keys: keys.clone(),
        latest: inputs.latest,
    };
    session
        .declare_queryable(keys.all_states())
        .callback(move |query| latest.on_query(query))
        .background()
        .await
        .map_err(anyhow::Error::from_boxed)
        .context("cannot declare the state queryable")?;
    let forwarder = Forwarder {
        session: session.clone(),
        keys: keys.clone(),
        directory: directory.clone(),
    };
    let (frames, queue) = mpsc::channel(FRAME_QUEUE);
    let (shutdown, stop) = oneshot::channel();
    let publishing = Publishing::new(
        session.clone(),
        keys.clone(),
        list,
        directory.clone(),
        DECLARE_BUDGET,
        settings.per_ship_state_keys,
    );
    let publishing = tokio::spawn(publishing.run(queue, stop));
    let handle = ZenohHandle::new(
        session,
        settings.listen.clone(),
        keys,
        inputs.process_id,
        directory,
        forwarder,
        process_token,
        shutdown,
        publishing,
    );
    Ok((Box::new(ZenohSink::new(frames)), handle))
}

/// Feeds `directory` with every process's list of ships: the lists put from now on, those
/// of the processes already running (a get), and the end of a process's list when its
/// token vanishes. A process that restarts under the same id may announce itself before
/// its old token's lease runs out, so a vanished token is followed by a get for the
/// process's list, which a live process answers.
async fn watch_directory(
    session: &Session,
    keys: &Keys,
    directory: &Directory,
    runtime: &tokio::runtime::Handle,
) -> anyhow::Result<()> {
    let watcher = directory.clone();
    session
        .declare_subscriber(keys.all_directories())
        .callback(move |sample| take_list(&watcher, &sample))
        .background()
        .await
        .map_err(anyhow::Error::from_boxed)
        .context("cannot watch the processes' lists of ships")?;
    let watcher = directory.clone();
    let (asker, keys_for_gone, spawner) = (session.clone(), keys.clone(), runtime.clone());
    session
        .liveliness()
        .declare_subscriber(keys.all_processes())
        .callback(move |sample| {
            if sample.kind() != SampleKind::Delete {
                return;
            }
            let Some(process) = keys_for_gone.process_of(sample.key_expr().as_str()) else {
                return;
            };
            watcher.on_process_gone(process);
            spawner.spawn(ask_lists(
                asker.clone(),
                keys_for_gone.directory(process),
                watcher.clone(),
            ));
        })
        .background()
        .await
        .map_err(anyhow::Error::from_boxed)
        .context("cannot watch the session's processes")?;
    runtime.spawn(ask_lists(
        session.clone(),
        keys.all_directories(),
        directory.clone(),
    ));
    Ok(())
}

/// Gets the lists on `key` into `directory`.
async fn ask_lists(session: Session, key: String, directory: Directory) {
    let replies = match session
        .get(&key)
        .consolidation(ConsolidationMode::None)
        .await
    {
        Ok(replies) => replies,
        Err(e) => {
            tracing::warn!(%key, "cannot ask for the processes' lists of ships: {e}");
            return;
        }
    };
    while let Ok(reply) = replies.recv_async().await {
        if let Ok(sample) = reply.result() {
            take_list(&directory, sample);
        }
    }
}

fn take_list(directory: &Directory, sample: &Sample) {
    match serde_json::from_slice::<client_proto::ShipDirectory>(&sample.payload().to_bytes()) {
        Ok(list) => {
            directory.on_list(list);
        }
        Err(e) => tracing::warn!(
            key = %sample.key_expr(),
            "a list of ships that is not a ShipDirectory: {e}"
        ),
    }
}
