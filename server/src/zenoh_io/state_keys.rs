//! Which key each ship's state is published on: its own `{prefix}/ships/{id}/state` for
//! the first `per_ship_state_keys` ships seen, the shared `{prefix}/fleet/state` beyond.
//!
//! One put per state is what a large fleet cannot afford: zenoh routes and frames each
//! sample on its own, which at 20 000 ships × 10 Hz is most of a core before a byte is
//! sent. So, as the recorder does with its MCAP channels, only a bounded number of ships
//! get keys of their own and the rest are batched into fleet samples. A ship keeps its
//! route for the publishing task's life, even when it is removed and created again, so
//! the declarations stay bounded by the limit.
//!
//! The keys are *declared* (`Session::declare_keyexpr`): zenoh caches the route of a
//! declared key, while a put on an undeclared one is matched against the routing tree
//! every time, and that tree holds every ship's liveliness token under the same `ships/`
//! chunk. Declaring at most a thousand keys is cheap (milliseconds).

use std::collections::{HashMap, HashSet};

use zenoh::key_expr::KeyExpr;
use zenoh::Session;

use super::keys::Keys;

/// Where one ship's state goes.
pub enum Route {
    Own(KeyExpr<'static>),
    Fleet,
}

pub struct StateKeys {
    keys: Keys,
    limit: usize,
    own: HashMap<String, KeyExpr<'static>>,
    /// Ships whose own key could not be declared: on the fleet key, not retried.
    refused: HashSet<String>,
    fleet: Option<KeyExpr<'static>>,
}

impl StateKeys {
    pub fn new(keys: Keys, limit: usize) -> Self {
        StateKeys {
            keys,
            limit,
            own: HashMap::new(),
            refused: HashSet::new(),
            fleet: None,
        }
    }

    /// Whether ship `id` has a state key of its own.
    pub fn has_own(&self, id: &str) -> bool {
        self.own.contains_key(id)
    }

    /// The route of ship `id`, giving it a key of its own the first time it is seen if the
    /// limit allows.
    pub async fn route(&mut self, session: &Session, id: &str) -> Route {
        if let Some(key) = self.own.get(id) {
            // A key expression clone is a reference count.
            return Route::Own(key.clone());
        }
        if self.own.len() >= self.limit || self.refused.contains(id) {
            return Route::Fleet;
        }
        match session.declare_keyexpr(self.keys.state(id)).await {
            Ok(key) => {
                self.own.insert(id.to_owned(), key.clone());
                Route::Own(key)
            }
            Err(e) => {
                tracing::warn!(ship = %id, "cannot declare the ship's state key; its states go on the fleet key: {e}");
                self.refused.insert(id.to_owned());
                Route::Fleet
            }
        }
    }

    /// `{prefix}/fleet/state`, declared on first use (undeclared if that fails: it still
    /// works, only without the cached route).
    pub async fn fleet(&mut self, session: &Session) -> zenoh::Result<KeyExpr<'static>> {
        if let Some(key) = &self.fleet {
            return Ok(key.clone());
        }
        let key = match session.declare_keyexpr(self.keys.fleet_state()).await {
            Ok(key) => key,
            Err(e) => {
                tracing::warn!("cannot declare the fleet state key: {e}");
                KeyExpr::try_from(self.keys.fleet_state())?
            }
        };
        self.fleet = Some(key.clone());
        Ok(key)
    }
}
