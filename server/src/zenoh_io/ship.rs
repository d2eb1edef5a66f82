//! Everything one owned ship declares on Zenoh, made when the ship first appears in a
//! frame and undeclared when it is removed.
//!
//! Declarations cost routing work across the whole Zenoh network, so they happen once per
//! ship, never per tick. Only ships this process simulates get them: a ship owned by
//! another process is steered through that process's helm subscriber.

use std::sync::atomic::AtomicUsize;
use std::sync::Arc;

use tokio::sync::watch;
use zenoh::bytes::Encoding;
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::{Publisher, Subscriber};
use zenoh::qos::CongestionControl;
use zenoh::query::Queryable;
use zenoh::Session;

use super::helm::HelmInput;
use super::keys::Keys;
use super::latest_state::LatestState;
use crate::sim::messages::{Requests, TickFrame};

pub struct ShipEndpoints {
    pub state: Publisher<'static>,
    pub events: Arc<Publisher<'static>>,
    /// Where the ship sat in the last frame published, for the state queryable.
    pub slot: Arc<AtomicUsize>,
    helm_orders: Subscriber<()>,
    helm_acks: Queryable<()>,
    latest_state: Queryable<()>,
    presence: LivelinessToken,
}

/// What every ship's declarations share.
#[derive(Clone)]
pub struct Shared {
    pub session: Session,
    pub keys: Keys,
    pub requests: Requests,
    pub latest: watch::Receiver<Arc<TickFrame>>,
    pub runtime: tokio::runtime::Handle,
}

impl ShipEndpoints {
    pub async fn declare(shared: &Shared, id: &str, slot: usize) -> zenoh::Result<Self> {
        let session = &shared.session;
        let keys = &shared.keys;
        // Drop, not Block: a slow subscriber must never stall the publishing task.
        let state = session
            .declare_publisher(keys.state(id))
            .congestion_control(CongestionControl::Drop)
            .encoding(Encoding::APPLICATION_JSON)
            .await?;
        let events = Arc::new(
            session
                .declare_publisher(keys.events(id))
                .congestion_control(CongestionControl::Drop)
                .encoding(Encoding::APPLICATION_JSON)
                .await?,
        );
        let helm = Arc::new(HelmInput {
            id: id.to_owned(),
            helm_key: keys.helm(id),
            requests: shared.requests.clone(),
            events: events.clone(),
            latest: shared.latest.clone(),
            runtime: shared.runtime.clone(),
        });
        let helm_for_puts = helm.clone();
        let helm_orders = session
            .declare_subscriber(keys.helm(id))
            .callback(move |sample| helm_for_puts.on_put(sample))
            .await?;
        let helm_acks = session
            .declare_queryable(keys.helm(id))
            .callback(move |query| helm.on_query(query))
            .await?;
        let slot = Arc::new(AtomicUsize::new(slot));
        let latest = LatestState {
            id: id.to_owned(),
            state_key: keys.state(id),
            latest: shared.latest.clone(),
            slot: slot.clone(),
        };
        let latest_state = session
            .declare_queryable(keys.state(id))
            .complete(true)
            .callback(move |query| latest.on_query(query))
            .await?;
        let presence = session.liveliness().declare_token(keys.ship(id)).await?;
        Ok(ShipEndpoints {
            state,
            events,
            slot,
            helm_orders,
            helm_acks,
            latest_state,
            presence,
        })
    }

    /// Undeclares everything, the liveliness token last: once a watcher sees the token
    /// vanish, the ship no longer takes orders.
    pub async fn undeclare(self) -> zenoh::Result<()> {
        self.helm_orders.undeclare().await?;
        self.helm_acks.undeclare().await?;
        self.latest_state.undeclare().await?;
        self.state.undeclare().await?;
        // The helm callbacks held the other references; if one is still running, the
        // publisher is undeclared when it lets go.
        if let Ok(events) = Arc::try_unwrap(self.events) {
            events.undeclare().await?;
        }
        self.presence.undeclare().await?;
        Ok(())
    }
}
