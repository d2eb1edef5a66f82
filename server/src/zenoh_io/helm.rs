//! Helm orders arriving over Zenoh, for one ship: puts (fire and forget) and gets (with an
//! acknowledgement).
//!
//! Both decode with the same rules as HTTP ([`decode_json`]) and hand the order to the tick
//! loop without waiting. A put has nobody to answer, so a rejection is logged and published
//! on the ship's events key; a get is answered with the `HelmAck` or with `reply_err`
//! carrying the JSON error body HTTP would send. These run as Zenoh callbacks, so nothing
//! here may block: the wait for the loop's answer happens in a task on the server runtime.

use std::sync::Arc;
use std::time::Duration;

use client_proto::{ErrorBody, HelmAck, HelmOrder, OrderSource, ShipEvent};
use tokio::sync::{oneshot, watch};
use zenoh::bytes::Encoding;
use zenoh::pubsub::Publisher;
use zenoh::query::Query;
use zenoh::sample::{Sample, SampleKind};
use zenoh::Wait;

use crate::sim::decode::decode_json;
use crate::sim::messages::{submit, ApiError, Request, Requests, TickFrame};

/// How long a helm get waits for the tick loop before giving up with a 504. The loop
/// answers at its next tick, so this only fires when the loop is stuck.
pub const ACK_TIMEOUT: Duration = Duration::from_secs(5);

pub struct HelmInput {
    pub id: String,
    pub helm_key: String,
    pub requests: Requests,
    pub events: Arc<Publisher<'static>>,
    pub latest: watch::Receiver<Arc<TickFrame>>,
    pub runtime: tokio::runtime::Handle,
}

impl HelmInput {
    /// A put on the helm key.
    pub fn on_put(&self, sample: Sample) {
        if sample.kind() != SampleKind::Put {
            return;
        }
        let result = self
            .single_ship(sample.key_expr())
            .and_then(|()| decode_json::<HelmOrder>(&sample.payload().to_bytes()))
            .and_then(|order| submit(&self.requests, self.request(order, None)));
        if let Err(e) = result {
            tracing::warn!(ship = %self.id, code = %e.body.error.code, "zenoh helm put rejected: {}", e.body.error.message);
            self.publish_rejection(e);
        }
    }

    /// A get on the helm key, the order as its payload.
    pub fn on_query(&self, query: Query) {
        let payload = query
            .payload()
            .map(|p| p.to_bytes().into_owned())
            .unwrap_or_default();
        let (reply, answer) = oneshot::channel();
        let submitted = self
            .single_ship(query.key_expr())
            .and_then(|()| decode_json::<HelmOrder>(&payload))
            .and_then(|order| submit(&self.requests, self.request(order, Some(reply))));
        if let Err(e) = submitted {
            reply_error(&query, &e);
            return;
        }
        let helm_key = self.helm_key.clone();
        self.runtime.spawn(async move {
            let outcome = match tokio::time::timeout(ACK_TIMEOUT, answer).await {
                Ok(Ok(outcome)) => outcome,
                Ok(Err(_)) => Err(ApiError::new(
                    503,
                    "shutting_down",
                    "the simulation stopped before answering",
                    None,
                )),
                Err(_) => Err(ApiError::new(
                    504,
                    "timeout",
                    "the simulation did not answer in time",
                    None,
                )),
            };
            match outcome {
                Ok(ack) => reply_ack(&query, &helm_key, &ack),
                Err(e) => reply_error(&query, &e),
            }
        });
    }

    fn request(
        &self,
        order: HelmOrder,
        reply: Option<oneshot::Sender<Result<HelmAck, ApiError>>>,
    ) -> Request {
        Request::Helm {
            id: self.id.clone(),
            order,
            source: OrderSource::Zenoh,
            reply,
        }
    }

    /// An order on a wildcard key (`ships/*/helm`) would steer every ship at once: refused.
    fn single_ship(&self, key: &zenoh::key_expr::KeyExpr<'_>) -> Result<(), ApiError> {
        if key.as_str() == self.helm_key {
            return Ok(());
        }
        Err(ApiError::new(
            400,
            "wildcard_order",
            format!("helm orders must name one ship: use {}", self.helm_key),
            None,
        ))
    }

    fn publish_rejection(&self, e: ApiError) {
        let event = ShipEvent {
            id: self.id.clone(),
            kind: "order_rejected".into(),
            message: e.body.error.message.clone(),
            tick: self.latest.borrow().tick,
            error: Some(e.body.error),
        };
        let json = serde_json::to_vec(&event).expect("events serialise");
        if let Err(e) = self.events.put(json).wait() {
            tracing::warn!(ship = %self.id, "cannot publish a helm rejection: {e}");
        }
    }
}

fn reply_ack(query: &Query, helm_key: &str, ack: &HelmAck) {
    let json = serde_json::to_vec(ack).expect("acks serialise");
    let sent = query
        .reply(helm_key, json)
        .encoding(Encoding::APPLICATION_JSON)
        .wait();
    if let Err(e) = sent {
        tracing::warn!(key = %helm_key, "cannot reply to a helm query: {e}");
    }
}

fn reply_error(query: &Query, e: &ApiError) {
    let body: &ErrorBody = &e.body;
    let json = serde_json::to_vec(body).expect("error bodies serialise");
    let sent = query
        .reply_err(json)
        .encoding(Encoding::APPLICATION_JSON)
        .wait();
    if let Err(err) = sent {
        tracing::warn!(key = %query.key_expr(), "cannot reply to a helm query: {err}");
    }
}
