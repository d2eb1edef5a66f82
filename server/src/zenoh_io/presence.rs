//! The liveliness tokens of one owned ship: `{prefix}/ships/{id}` (the ship exists) and
//! `{prefix}/owners/{id}/{process}` (this process simulates it), declared when the ship
//! first appears in a frame and undeclared when it is removed.
//!
//! They are the only per-ship declarations besides the state keys of the first
//! `per_ship_state_keys` ships (the helm and state keys are served by one wildcard
//! subscriber and queryable per process), because declaration cost grows with the keys
//! already declared. Tokens are what other processes and monitors watch, so they cannot be
//! shared; the publishing task declares them within a time budget per frame instead.

use zenoh::liveliness::LivelinessToken;
use zenoh::Session;

use super::keys::Keys;

pub struct Presence {
    ship: LivelinessToken,
    owner: LivelinessToken,
}

impl Presence {
    pub async fn declare(
        session: &Session,
        keys: &Keys,
        id: &str,
        process: &str,
    ) -> zenoh::Result<Self> {
        let owner = session
            .liveliness()
            .declare_token(keys.owner(id, process))
            .await?;
        let ship = session.liveliness().declare_token(keys.ship(id)).await?;
        Ok(Presence { ship, owner })
    }

    /// The ship token last: once a watcher sees it vanish, the ship no longer takes orders
    /// here.
    pub async fn undeclare(self) -> zenoh::Result<()> {
        self.owner.undeclare().await?;
        self.ship.undeclare().await
    }
}
