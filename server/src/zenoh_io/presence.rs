//! The liveliness token `{prefix}/ships/{id}` of an owned ship with a state key of its
//! own (the first `per_ship_state_keys` ships), declared when the ship first appears in
//! a frame and undeclared when it is removed.
//!
//! Every ship of the process, with a token or not, is in the process's list on
//! `{prefix}/directory/{process}` (see `own_list.rs`): zenoh matches each token
//! declaration against the tokens already declared, so tokens for a whole large fleet
//! would take minutes and a core. The tokens are for people and small tools watching a
//! training session's ships come and go; the ships they cover are declared within a time
//! budget per frame.

use zenoh::liveliness::LivelinessToken;
use zenoh::Session;

use super::keys::Keys;

pub struct Presence {
    ship: LivelinessToken,
}

impl Presence {
    pub async fn declare(session: &Session, keys: &Keys, id: &str) -> zenoh::Result<Self> {
        let ship = session.liveliness().declare_token(keys.ship(id)).await?;
        Ok(Presence { ship })
    }

    pub async fn undeclare(self) -> zenoh::Result<()> {
        self.ship.undeclare().await
    }
}
