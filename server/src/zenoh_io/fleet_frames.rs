//! The binary fleet frames on `{prefix}/fleet/frame`: every ship's state each tick, in
//! frames of at most [`FRAME_SHIPS`] ships (`client_proto::fleet_frame`'s layout).
//!
//! They are for subscribers of a whole large fleet (a monitor, a traffic display, the
//! server bench): about a third of the JSON's bytes, no parsing, one sample per thousand
//! ships. They are made straight from the states (not from their JSON) and only while a
//! subscriber matches the key, so a session nobody watches this way pays nothing.
//!
//! A tick's frames are spread over [`SPREAD_SHARE`] of the time since the last tick's,
//! rather than put back to back: at 20 000 ships a tick is a 4 MB burst into a link's
//! queue of 1 MiB, and congestion control *drop* then lost 1.6–3 % of the states even for
//! a subscriber that kept up on average (docs/performance.md, session 18). Spread, the
//! same bytes go out at about the rate the subscriber reads them. They are spread only
//! over [`IDLE_SHARE`] of what is left until the next tick, and only when the tick took
//! less than [`BUSY_LIMIT`] of the interval: on a 2-core machine whose loop is busy most
//! of the interval, publishing spread out competes with the loop and the recorder (at
//! 50 000 ships, spread, the loop's mean tick went from 51–71 to 62–82 ms, more ticks were
//! late, and no more states were received).

use std::time::Duration;

use tokio::time::Instant;
use zenoh::bytes::Encoding;
use zenoh::pubsub::Publisher;
use zenoh::qos::CongestionControl;
use zenoh::Session;

use client_proto::fleet_frame::{self, FramePart};
use client_proto::ShipState;

use super::keys::Keys;
use crate::wall_time::unix_ms_now;

/// Most ships in one frame (about 210 kB).
pub const FRAME_SHIPS: usize = 1000;

/// The share of the interval between two ticks' frames that a tick's frames are spread
/// over: the rest is left for the other keys' puts and for a late tick to catch up.
pub const SPREAD_SHARE: f64 = 0.4;

/// The share of the time left until the next tick (the interval less the time since the
/// tick started) that a tick's frames may be spread over.
pub const IDLE_SHARE: f64 = 0.75;

/// Frames go back to back when their tick took more than this share of the interval.
pub const BUSY_LIMIT: f64 = 0.5;

/// The longest a tick's frames are spread over, however slowly the ticks come (a paused
/// or slowed session should not hold its frames back for long).
pub const SPREAD_MAX: Duration = Duration::from_millis(200);

pub struct FleetFrames {
    publisher: Option<Publisher<'static>>,
    buf: Vec<u8>,
    /// When the previous tick's frames started, for the interval between ticks.
    last_start: Option<Instant>,
}

/// How long a tick's frames may be spread over: [`SPREAD_SHARE`] of `since_last` (the time
/// since the previous tick's frames), and at most [`IDLE_SHARE`] of what is left of that
/// interval `since_tick` (the time since this tick started), and at most [`SPREAD_MAX`];
/// nothing for the first tick, when more frames are already waiting (`behind`: catch up
/// first), or when the tick took more than [`BUSY_LIMIT`] of the interval.
pub fn spread(since_last: Option<Duration>, since_tick: Duration, behind: bool) -> Duration {
    match since_last {
        Some(gap) if !behind && since_tick <= gap.mul_f64(BUSY_LIMIT) => gap
            .mul_f64(SPREAD_SHARE)
            .min(gap.saturating_sub(since_tick).mul_f64(IDLE_SHARE))
            .min(SPREAD_MAX),
        _ => Duration::ZERO,
    }
}

/// When frame `k` of a tick's `n` may go, from the tick's `start`, with the tick's frames
/// spread evenly over `spread` (the first goes at once).
pub fn frame_due(start: Instant, spread: Duration, k: usize, n: usize) -> Instant {
    if n == 0 {
        return start;
    }
    start + spread.mul_f64(k as f64 / n as f64)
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
            last_start: None,
        }
    }

    /// Publishes the tick's states, if anyone subscribes, spread over [`spread`] of the
    /// time since the previous tick's (none when `behind`: more frames are waiting);
    /// `wall_time_unix_ms` is when the tick started; returns the frames put.
    pub async fn publish(
        &mut self,
        tick: u64,
        sim_time_s: f64,
        wall_time_unix_ms: u64,
        states: &[ShipState],
        behind: bool,
    ) -> usize {
        let Some(publisher) = &self.publisher else {
            return 0;
        };
        let matching = publisher
            .matching_status()
            .await
            .is_ok_and(|m| m.matching());
        if !matching {
            self.last_start = None;
            return 0;
        }
        let start = Instant::now();
        let since_tick = Duration::from_millis(unix_ms_now().saturating_sub(wall_time_unix_ms));
        let over = spread(self.last_start.map(|t| start - t), since_tick, behind);
        self.last_start = Some(start);
        let total = states.len() as u32;
        let n = states.len().div_ceil(FRAME_SHIPS);
        for (chunk, part) in states.chunks(FRAME_SHIPS).enumerate() {
            if chunk > 0 && !over.is_zero() {
                tokio::time::sleep_until(frame_due(start, over, chunk, n)).await;
            }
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

    #[test]
    fn a_ticks_frames_are_spread_over_a_share_of_the_interval() {
        let ms = Duration::from_millis;
        assert_eq!(
            spread(None, ms(30), false),
            Duration::ZERO,
            "the first tick"
        );
        assert_eq!(spread(Some(ms(100)), ms(30), false), ms(40));
        let last_spread = ms(37) + Duration::from_micros(500);
        assert_eq!(
            spread(Some(ms(100)), ms(50), false),
            last_spread,
            "before the next tick"
        );
        assert_eq!(
            spread(Some(ms(100)), ms(51), false),
            Duration::ZERO,
            "a busy loop"
        );
        assert_eq!(
            spread(Some(ms(100)), ms(120), false),
            Duration::ZERO,
            "a late tick"
        );
        assert_eq!(
            spread(Some(ms(100)), ms(30), true),
            Duration::ZERO,
            "catching up"
        );
        let paused = spread(Some(ms(10_000)), ms(30), false);
        assert_eq!(paused, SPREAD_MAX, "a paused session");
        let t0 = Instant::now();
        assert_eq!(frame_due(t0, ms(40), 0, 20), t0);
        assert_eq!(frame_due(t0, ms(40), 10, 20), t0 + ms(20));
        assert_eq!(frame_due(t0, ms(40), 19, 20), t0 + ms(38));
        assert_eq!(frame_due(t0, ms(40), 0, 0), t0);
    }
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
        assert_eq!(
            frames.publish(1, 0.1, unix_ms_now(), &states, false).await,
            0
        );
        let subscriber = session
            .declare_subscriber(keys.fleet_frame())
            .await
            .unwrap();
        assert_eq!(
            frames.publish(2, 0.2, unix_ms_now(), &states, false).await,
            2
        );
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
