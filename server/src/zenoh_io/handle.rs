//! The server's handle on the Zenoh transport: what it serves, and a clean shutdown.

use std::sync::Arc;

use tokio::sync::{oneshot, watch};
use tokio::task::JoinHandle;
use zenoh::liveliness::LivelinessToken;
use zenoh::Session;

use super::directory::Directory;
use super::forward::Forwarder;
use super::keys::Keys;
use crate::remote::RemoteShips;
use crate::sim::frame::TickFrame;
use crate::sim::SimStats;

pub struct ZenohHandle {
    session: Session,
    listen: Vec<String>,
    keys: Keys,
    process: String,
    directory: Directory,
    forwarder: Forwarder,
    /// `{prefix}/processes/{process}`, held while the session runs.
    process_token: LivelinessToken,
    shutdown: oneshot::Sender<()>,
    publishing: JoinHandle<()>,
}

impl ZenohHandle {
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
        session: Session,
        listen: Vec<String>,
        keys: Keys,
        process: String,
        directory: Directory,
        forwarder: Forwarder,
        process_token: LivelinessToken,
        shutdown: oneshot::Sender<()>,
        publishing: JoinHandle<()>,
    ) -> Self {
        ZenohHandle {
            session,
            listen,
            keys,
            process,
            directory,
            forwarder,
            process_token,
            shutdown,
            publishing,
        }
    }

    /// The ships other processes own, for the HTTP API.
    pub fn remote(&self) -> Arc<dyn RemoteShips> {
        Arc::new(self.forwarder.clone())
    }

    /// Starts putting this process's status on `{prefix}/processes/{process}/status`.
    pub fn report_status(&self, stats: Arc<SimStats>, latest: watch::Receiver<Arc<TickFrame>>) {
        super::processes::report_status(
            self.session.clone(),
            self.keys.clone(),
            self.process.clone(),
            stats,
            latest,
        );
    }

    /// The endpoints the session listens on, as configured (e.g. `tcp/127.0.0.1:7447`).
    pub fn listen_endpoints(&self) -> &[String] {
        &self.listen
    }

    pub fn prefix(&self) -> &str {
        self.keys.prefix()
    }

    /// This session's Zenoh id.
    pub fn zid(&self) -> String {
        self.session.zid().to_string()
    }

    /// Which process owns which ship, as the session's processes' lists say.
    pub fn directory(&self) -> &Directory {
        &self.directory
    }

    /// The session, for other parts of the server that speak Zenoh.
    pub fn session(&self) -> &Session {
        &self.session
    }

    /// Stops publishing, undeclares every ship (their liveliness tokens vanish) and
    /// closes the session.
    pub async fn close(self) -> anyhow::Result<()> {
        // The task may have ended already (its sink dropped): nothing to signal then.
        let _ = self.shutdown.send(());
        self.publishing.await?;
        let _ = self.process_token.undeclare().await;
        self.session
            .close()
            .await
            .map_err(anyhow::Error::from_boxed)?;
        Ok(())
    }
}
