//! The records of a recording, and a whole recording read into memory ([`Recorded`]).
//!
//! [`Recorded`] keeps every record as it was and decodes the wheelhouse messages; it is
//! for small files and the tests. The commands read through [`super::stream`] instead,
//! in one or two linear passes that keep only what each needs.

use std::collections::BTreeMap;
use std::path::Path;

use client_proto::{HelmRecord, SessionEvent, ShipEvent, ShipState};

use super::stream::{self, Decoded, Item, Scan};
use crate::recorder::{MODEL_METADATA_PREFIX, SESSION_METADATA};

pub use super::records::{EnvironmentChange, RawAttachment, RawChannel, RawMessage, RawSchema};

/// Everything a recording holds, in file order, in memory: for small files and the
/// tests. The commands stream instead ([`super::stream`]), whatever the file's size.
#[derive(Debug, Default)]
pub struct Recorded {
    pub library: String,
    pub profile: String,
    pub schemas: Vec<RawSchema>,
    pub channels: BTreeMap<u16, RawChannel>,
    pub messages: Vec<RawMessage>,
    pub metadata: Vec<mcap::records::Metadata>,
    pub attachments: Vec<RawAttachment>,
    /// Whether the file ended with its footer (a writer that finished).
    pub complete: bool,
    /// Why and where (byte offset of the end of the last good record) reading stopped
    /// early, if it did.
    pub damage: Option<(u64, String)>,
    /// The ship states, in recorded order (per-ship and fleet channels alike).
    pub states: Vec<ShipState>,
    pub helm: Vec<HelmRecord>,
    pub ship_events: Vec<ShipEvent>,
    pub session_events: Vec<SessionEvent>,
    pub environments: Vec<EnvironmentChange>,
}

impl Recorded {
    /// Reads the recording at `path`, all of it into memory.
    pub fn open(path: &Path) -> anyhow::Result<Self> {
        Ok(Self::collect(stream::open(path, "reading")?))
    }

    /// Reads a recording from memory.
    pub fn parse(bytes: &[u8]) -> Self {
        let mut scan = Scan::new(bytes, bytes.len() as u64, None);
        Self::collect_from(&mut scan)
    }

    /// Reads the recording at `path` in one streamed pass, keeping everything but the
    /// messages themselves and the ships' tracks: `messages` stays empty and `states`
    /// holds each ship's latest state (by tick, then seq), in order of first appearance.
    /// Memory is the fleet and the actions, whatever the file's length (for `layout`
    /// and `serve --resume`). `label` names the pass on the progress bar.
    pub fn digest(path: &Path, label: &str) -> anyhow::Result<Self> {
        let mut scan = stream::open(path, label)?;
        let mut recorded = Recorded::default();
        let mut index: std::collections::HashMap<String, usize> = Default::default();
        while let Some(item) = scan.next_item() {
            match item {
                Item::Schema(s) => recorded.schemas.push(s),
                Item::Channel(c) => {
                    recorded.channels.insert(c.id, c);
                }
                Item::Metadata(m) => recorded.metadata.push(m),
                Item::Attachment(a) => recorded.attachments.push(a),
                Item::Message(m) => match scan.decode(&m) {
                    Some(Decoded::States(states)) => {
                        for state in states {
                            match index.get(&state.id) {
                                Some(&i) => {
                                    let kept = &mut recorded.states[i];
                                    if (state.tick, state.seq) >= (kept.tick, kept.seq) {
                                        *kept = state;
                                    }
                                }
                                None => {
                                    index.insert(state.id.clone(), recorded.states.len());
                                    recorded.states.push(state);
                                }
                            }
                        }
                    }
                    Some(Decoded::Helm(h)) => recorded.helm.push(h),
                    Some(Decoded::ShipEvent(e)) => recorded.ship_events.push(e),
                    Some(Decoded::SessionEvent(e)) => recorded.session_events.push(e),
                    Some(Decoded::Environment(e)) => recorded.environments.push(e),
                    None => {}
                },
            }
        }
        recorded.library = scan.library.clone();
        recorded.profile = scan.profile.clone();
        recorded.complete = scan.complete;
        recorded.damage = scan.damage().cloned();
        Ok(recorded)
    }

    /// Reads the records of `path` that are not messages (schemas, channels, metadata,
    /// attachments, whether it is complete) in one streamed pass, decoding nothing; and
    /// the number of messages. For `merge`, which then streams the messages.
    pub fn skim(path: &Path, label: &str) -> anyhow::Result<(Self, u64)> {
        let mut scan = stream::open(path, label)?;
        let mut recorded = Recorded::default();
        let mut messages = 0;
        while let Some(item) = scan.next_item() {
            match item {
                Item::Schema(s) => recorded.schemas.push(s),
                Item::Channel(c) => {
                    recorded.channels.insert(c.id, c);
                }
                Item::Metadata(m) => recorded.metadata.push(m),
                Item::Attachment(a) => recorded.attachments.push(a),
                Item::Message(_) => messages += 1,
            }
        }
        recorded.library = scan.library.clone();
        recorded.profile = scan.profile.clone();
        recorded.complete = scan.complete;
        recorded.damage = scan.damage().cloned();
        Ok((recorded, messages))
    }

    fn collect<R: std::io::Read>(mut scan: Scan<R>) -> Self {
        Self::collect_from(&mut scan)
    }

    fn collect_from<R: std::io::Read>(scan: &mut Scan<R>) -> Self {
        let mut recorded = Recorded::default();
        while let Some(item) = scan.next_item() {
            match item {
                Item::Schema(s) => recorded.schemas.push(s),
                Item::Channel(c) => {
                    recorded.channels.insert(c.id, c);
                }
                Item::Metadata(m) => recorded.metadata.push(m),
                Item::Attachment(a) => recorded.attachments.push(a),
                Item::Message(m) => {
                    match scan.decode(&m) {
                        Some(Decoded::States(s)) => recorded.states.extend(s),
                        Some(Decoded::Helm(h)) => recorded.helm.push(h),
                        Some(Decoded::ShipEvent(e)) => recorded.ship_events.push(e),
                        Some(Decoded::SessionEvent(e)) => recorded.session_events.push(e),
                        Some(Decoded::Environment(e)) => recorded.environments.push(e),
                        None => {}
                    }
                    recorded.messages.push(m);
                }
            }
        }
        recorded.library = scan.library.clone();
        recorded.profile = scan.profile.clone();
        recorded.complete = scan.complete;
        recorded.damage = scan.damage().cloned();
        recorded
    }

    /// The metadata record called `name`.
    pub fn metadata(&self, name: &str) -> Option<&BTreeMap<String, String>> {
        self.metadata
            .iter()
            .find(|m| m.name == name)
            .map(|m| &m.metadata)
    }

    /// The `wheelhouse.session` metadata.
    pub fn session(&self) -> Option<&BTreeMap<String, String>> {
        self.metadata(SESSION_METADATA)
    }

    /// The models' full specs, from their `wheelhouse.model.{id}` records.
    pub fn model_specs(&self) -> Vec<crate::physics::ShipSpec> {
        self.metadata
            .iter()
            .filter(|m| m.name.starts_with(MODEL_METADATA_PREFIX))
            .filter_map(|m| serde_json::from_str(m.metadata.get("spec")?).ok())
            .collect()
    }

    /// Messages per topic, in topic order.
    pub fn counts(&self) -> BTreeMap<&str, u64> {
        let mut counts: BTreeMap<&str, u64> = self
            .channels
            .values()
            .map(|c| (c.topic.as_str(), 0))
            .collect();
        for m in &self.messages {
            if let Some(c) = self.channels.get(&m.channel_id) {
                *counts.entry(c.topic.as_str()).or_default() += 1;
            }
        }
        counts
    }

    /// The first and last message log times, ns.
    pub fn time_range(&self) -> Option<(u64, u64)> {
        let first = self.messages.iter().map(|m| m.log_time).min()?;
        let last = self.messages.iter().map(|m| m.log_time).max()?;
        Some((first, last))
    }
}
