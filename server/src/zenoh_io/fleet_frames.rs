//! The binary fleet frames on `{prefix}/fleet/frame`: every ship's state each tick, in
//! frames of at most [`FRAME_SHIPS`] ships (`client_proto::fleet_frame`'s layout).
//!
//! They are for subscribers of a whole large fleet (a monitor, a traffic display, the
//! server bench): about a third of the JSON's bytes, no parsing, one sample per thousand
//! ships. They are made straight from the states (not from their JSON) and only while a
//! subscriber matches the key, so a session nobody watches this way pays nothing.

use zenoh::bytes::Encoding;
use zenoh::pubsub::Publisher;
use zenoh::qos::CongestionControl;
use zenoh::Session;

use client_proto::fleet_frame::{self, FramePart};
use client_proto::ShipState;

use super::keys::Keys;

/// Most ships in one frame (about 210 kB).
pub const FRAME_SHIPS: usize = 1000;

pub struct FleetFrames {
    publisher: Option<Publisher<'static>>,
    buf: Vec<u8>,
}

impl FleetFrames {
    /// Declares the publisher (a failure is logged; the frames are then not published).
    pub async fn declare(session: &Session, keys: &Keys) -> Self {
        let publisher = session
            .declare_publisher(keys.fleet_frame())
            .congestion_control(CongestionControl::Drop)
            .encoding(Encoding::APPLICATION_OCTET_STREAM)
            .await;
        let publisher = match publisher {
            Ok(publisher) => Some(publisher),
            Err(e) => {
                tracing::error!("cannot declare the fleet frame publisher: {e}");
                None
            }
        };
        FleetFrames {
            publisher,
            buf: Vec::new(),
        }
    }

    /// Publishes the tick's states, if anyone subscribes; returns the frames put.
    pub async fn publish(&mut self, tick: u64, sim_time_s: f64, states: &[ShipState]) -> usize {
        let Some(publisher) = &self.publisher else {
            return 0;
        };
        let matching = publisher
            .matching_status()
            .await
            .is_ok_and(|m| m.matching());
        if !matching {
            return 0;
        }
        let total = states.len() as u32;
        for (chunk, part) in states.chunks(FRAME_SHIPS).enumerate() {
            fleet_frame::encode(
                FramePart {
                    tick,
                    sim_time_s,
                    first: (chunk * FRAME_SHIPS) as u32,
                    total,
                },
                part,
                &mut self.buf,
            );
            if let Err(e) = publisher.put(self.buf.as_slice()).await {
                tracing::warn!("cannot publish a fleet frame: {e}");
            }
        }
        states.len().div_ceil(FRAME_SHIPS)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::zenoh_io::{zenoh_config, ZenohSettings};

    // Zenoh refuses tokio's current-thread scheduler.
    #[tokio::test(flavor = "multi_thread", worker_threads = 1)]
    async fn frames_are_made_only_while_someone_subscribes() {
        let settings = ZenohSettings {
            listen: vec![],
            ..ZenohSettings::default()
        };
        let session = zenoh::open(zenoh_config(&settings).unwrap()).await.unwrap();
        let keys = Keys::new("wheelhouse").unwrap();
        let mut frames = FleetFrames::declare(&session, &keys).await;
        let states: Vec<ShipState> = (0..FRAME_SHIPS + 1)
            .map(|i| ShipState::at_rest(&format!("s{i}"), "kvlcc2"))
            .collect();
        assert_eq!(frames.publish(1, 0.1, &states).await, 0);
        let subscriber = session
            .declare_subscriber(keys.fleet_frame())
            .await
            .unwrap();
        assert_eq!(frames.publish(2, 0.2, &states).await, 2);
        let mut seen = 0;
        for _ in 0..2 {
            let sample =
                tokio::time::timeout(std::time::Duration::from_secs(10), subscriber.recv_async())
                    .await
                    .expect("a frame within 10 s")
                    .unwrap();
            let frame = client_proto::fleet_frame::decode(&sample.payload().to_bytes()).unwrap();
            assert_eq!(frame.part.tick, 2);
            seen += frame.states.len();
        }
        assert_eq!(seen, states.len());
        drop(subscriber);
        session.close().await.unwrap();
    }
}
