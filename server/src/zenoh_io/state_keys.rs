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

use zenoh::bytes::Encoding;
use zenoh::key_expr::KeyExpr;
use zenoh::pubsub::Publisher;
use zenoh::qos::CongestionControl;
use zenoh::Session;

use super::keys::Keys;

/// Where one ship's state goes.
#[derive(Clone)]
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
    /// `{prefix}/fleet/state`'s publisher, declared on first use; `Err` once declaring
    /// it failed (logged once).
    fleet: Option<Result<Publisher<'static>, ()>>,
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

    /// The publisher of `{prefix}/fleet/state`, declared on first use; `None` if that
    /// failed. A publisher, not a put on a declared key, for its matching status: the fleet
    /// samples are made only while someone subscribes (at 20 000 ships they are 11 MB of
    /// copies a tick).
    pub async fn fleet(&mut self, session: &Session) -> Option<&Publisher<'static>> {
        if self.fleet.is_none() {
            let declared = session
                .declare_publisher(self.keys.fleet_state())
                .congestion_control(CongestionControl::Drop)
                .encoding(Encoding::APPLICATION_JSON)
                .await
                .map_err(|e| tracing::error!("cannot declare the fleet state publisher: {e}"));
            self.fleet = Some(declared);
        }
        self.fleet.as_ref().and_then(|p| p.as_ref().ok())
    }

    /// Whether a subscriber matches `{prefix}/fleet/state`.
    pub async fn fleet_wanted(&mut self, session: &Session) -> bool {
        match self.fleet(session).await {
            Some(publisher) => publisher
                .matching_status()
                .await
                .is_ok_and(|m| m.matching()),
            None => false,
        }
    }
}
