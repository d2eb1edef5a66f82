//! The server's handle on the Zenoh transport: what it serves, and a clean shutdown.

use tokio::sync::oneshot;
use tokio::task::JoinHandle;
use zenoh::Session;

use super::directory::Directory;

pub struct ZenohHandle {
    session: Session,
    listen: Vec<String>,
    prefix: String,
    directory: Directory,
    shutdown: oneshot::Sender<()>,
    publishing: JoinHandle<()>,
}

impl ZenohHandle {
    pub(super) fn new(
        session: Session,
        listen: Vec<String>,
        prefix: String,
        directory: Directory,
        shutdown: oneshot::Sender<()>,
        publishing: JoinHandle<()>,
    ) -> Self {
        ZenohHandle {
            session,
            listen,
            prefix,
            directory,
            shutdown,
            publishing,
        }
    }

    /// The endpoints the session listens on, as configured (e.g. `tcp/127.0.0.1:7447`).
    pub fn listen_endpoints(&self) -> &[String] {
        &self.listen
    }

    pub fn prefix(&self) -> &str {
        &self.prefix
    }

    /// This session's Zenoh id.
    pub fn zid(&self) -> String {
        self.session.zid().to_string()
    }

    /// Which process owns which ship, as the session's owner tokens say.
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
        self.session
            .close()
            .await
            .map_err(anyhow::Error::from_boxed)?;
        Ok(())
    }
}
