//! Tick frames as Foxglove messages: the recording's topics, schemas and JSON, live.
//!
//! Channels are created the first time they have something to say, as in the recording:
//! `/ships/{id}/state|location|helm`, `/tf` and `/scene` for the first
//! `per_ship_channel_limit` ships (as in the recording), `/session/events`,
//! `/session/actions`, `/session/log` and `/session/environment`. Serialising is skipped
//! for a channel no viewer subscribes to, so an idle live server costs next to nothing.

use std::collections::{HashMap, HashSet};
use std::sync::Arc;

use foxglove::{ChannelBuilder, Context, PartialMetadata, RawChannel, Schema};
use serde::Serialize;

use crate::recorder::schemas::{self, ENCODING, MESSAGE_ENCODING};
use crate::recorder::{
    hulls_of, log_time_ns, topics, EnvironmentRecord, FrameTransforms, Hulls, LocationFix, Log,
    SceneUpdate, SessionInfo, SCENE_REFRESH_S,
};
use crate::sim::frame::TickFrame;

pub struct LivePublisher {
    context: Arc<Context>,
    channels: HashMap<String, Arc<RawChannel>>,
    started_unix_ns: u64,
    hulls: Hulls,
    per_ship_limit: usize,
    own_channels: HashSet<String>,
    scene_ships: HashSet<String>,
    scene_sent_s: Option<f64>,
    buf: Vec<u8>,
}

impl LivePublisher {
    pub fn new(context: Arc<Context>, info: &SessionInfo, per_ship_limit: usize) -> Self {
        LivePublisher {
            context,
            channels: HashMap::new(),
            started_unix_ns: info.started_unix_ns,
            hulls: hulls_of(info),
            per_ship_limit,
            own_channels: HashSet::new(),
            scene_ships: HashSet::new(),
            scene_sent_s: None,
            buf: Vec::with_capacity(1024),
        }
    }

    /// Publishes every message of `frame`.
    pub fn publish(&mut self, frame: &TickFrame) {
        let time = log_time_ns(self.started_unix_ns, frame.sim_time_s);
        let mut own = Vec::with_capacity(frame.states.len().min(self.per_ship_limit));
        for (i, state) in frame.states.iter().enumerate() {
            if !self.own_channels.contains(&state.id) {
                if self.own_channels.len() >= self.per_ship_limit {
                    continue;
                }
                self.own_channels.insert(state.id.clone());
            }
            own.push(i);
            let state_topic = format!("/ships/{}/state", state.id);
            self.send(&state_topic, schemas::SHIP_STATE, time, state);
            let location = format!("/ships/{}/location", state.id);
            self.send(
                &location,
                schemas::LOCATION_FIX,
                time,
                &LocationFix::of(state, time),
            );
        }
        // As in the recording: the 3D picture holds the ships with channels of their own.
        if !own.is_empty() {
            let tf = FrameTransforms {
                states: &frame.states,
                only: Some(&own),
                log_time_ns: time,
            };
            self.send(topics::TF, schemas::FRAME_TRANSFORMS, time, &tf);
        }
        self.publish_scene(frame, &own, time);
        for record in &frame.helm {
            let topic = if self.own_channels.contains(&record.id) {
                format!("/ships/{}/helm", record.id)
            } else {
                "/session/helm".to_owned()
            };
            self.send(&topic, schemas::HELM_RECORD, time, record);
        }
        for event in &frame.events {
            self.send(topics::EVENTS, schemas::SHIP_EVENT, time, event);
            self.send(
                topics::LOG,
                schemas::LOG,
                time,
                &Log::of_ship_event(event, time),
            );
        }
        for event in &frame.session_events {
            self.send(topics::ACTIONS, schemas::SESSION_EVENT, time, event);
            self.send(
                topics::LOG,
                schemas::LOG,
                time,
                &Log::of_session_event(event, time),
            );
        }
        if frame.environment_changed {
            let record = EnvironmentRecord {
                tick: frame.tick,
                sim_time_s: frame.sim_time_s,
                environment: &frame.environment,
            };
            self.send(
                topics::ENVIRONMENT,
                schemas::ENVIRONMENT_RECORD,
                time,
                &record,
            );
        }
    }

    fn publish_scene(&mut self, frame: &TickFrame, own: &[usize], time: u64) {
        let ships = || own.iter().map(|&i| &frame.states[i]);
        let changed = own.len() != self.scene_ships.len()
            || !frame.removed.is_empty()
            || ships().any(|s| !self.scene_ships.contains(&s.id));
        let stale = self
            .scene_sent_s
            .is_none_or(|t| (frame.sim_time_s - t).abs() >= SCENE_REFRESH_S);
        if !(changed || stale) || (own.is_empty() && frame.removed.is_empty()) {
            return;
        }
        let scene = SceneUpdate::new(
            ships().map(|s| (s.id.as_str(), s.model.as_str())),
            frame.removed.iter().map(String::as_str),
            &self.hulls,
            time,
        );
        self.send(topics::SCENE, schemas::SCENE_UPDATE, time, &scene);
        self.scene_ships.clear();
        self.scene_ships.extend(ships().map(|s| s.id.clone()));
        self.scene_sent_s = Some(frame.sim_time_s);
    }

    fn send<T: Serialize + ?Sized>(&mut self, topic: &str, schema: &str, time: u64, message: &T) {
        let channel = match self.channels.get(topic) {
            Some(channel) => channel.clone(),
            None => match self.channel(topic, schema) {
                Some(channel) => channel,
                None => return,
            },
        };
        if !channel.has_sinks() {
            return;
        }
        self.buf.clear();
        if serde_json::to_writer(&mut self.buf, message).is_ok() {
            channel.log_with_meta(&self.buf, PartialMetadata::with_log_time(time));
        }
    }

    fn channel(&mut self, topic: &str, schema: &str) -> Option<Arc<RawChannel>> {
        let text = schemas::all()
            .into_iter()
            .find(|(name, _)| *name == schema)
            .map(|(_, text)| text)?;
        let built = ChannelBuilder::new(topic)
            .context(&self.context)
            .message_encoding(MESSAGE_ENCODING)
            .schema(Schema::new(schema, ENCODING, text.into_bytes()))
            .build_raw();
        match built {
            Ok(channel) => {
                self.channels.insert(topic.to_owned(), channel.clone());
                Some(channel)
            }
            Err(e) => {
                tracing::warn!(topic, "cannot add a Foxglove channel: {e}");
                None
            }
        }
    }
}
