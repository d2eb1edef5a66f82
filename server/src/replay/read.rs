//! Reading a recording back, whole or damaged, in one linear pass.
//!
//! The summary section is never needed: the file is scanned from its header record by
//! record, chunks are decompressed and their CRCs checked, and the scan stops at the
//! first record that is cut or corrupt. A file whose writer was killed (no summary, an
//! open chunk whose length was never written) therefore reads up to its last complete
//! chunk, and [`Recorded::damage`] says where and why the scan stopped. Every record is
//! kept as it was (for `recover`), and the wheelhouse messages are also decoded.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Context as _;
use client_proto::{HelmRecord, SessionEvent, ShipEvent, ShipState};
use mcap::records::Record;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use serde::Deserialize;

use crate::physics::EnvironmentSpec;
use crate::recorder::{schemas, topics, MODEL_METADATA_PREFIX, SESSION_METADATA};

/// A schema as recorded.
#[derive(Debug, Clone)]
pub struct RawSchema {
    pub id: u16,
    pub name: String,
    pub encoding: String,
    pub data: Vec<u8>,
}

/// A channel as recorded, with its schema's name.
#[derive(Debug, Clone)]
pub struct RawChannel {
    pub id: u16,
    pub schema_id: u16,
    pub topic: String,
    pub message_encoding: String,
    pub metadata: BTreeMap<String, String>,
    pub schema_name: String,
}

/// A message as recorded.
#[derive(Debug, Clone)]
pub struct RawMessage {
    pub channel_id: u16,
    pub sequence: u32,
    pub log_time: u64,
    pub publish_time: u64,
    pub data: Vec<u8>,
}

/// An attachment as recorded.
#[derive(Debug, Clone)]
pub struct RawAttachment {
    pub log_time: u64,
    pub create_time: u64,
    pub name: String,
    pub media_type: String,
    pub data: Vec<u8>,
}

/// A `/session/environment` message.
#[derive(Debug, Clone, Deserialize)]
pub struct EnvironmentChange {
    pub tick: u64,
    pub sim_time_s: f64,
    pub environment: EnvironmentSpec,
}

/// A `/fleet/state` message (only the part replay needs).
#[derive(Deserialize)]
struct FleetState {
    states: Vec<ShipState>,
}

/// Everything a recording holds, in file order.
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
    /// Reads the recording at `path`.
    pub fn open(path: &Path) -> anyhow::Result<Self> {
        let bytes =
            std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
        let recorded = Self::parse(&bytes);
        if recorded.library.is_empty() && recorded.damage.is_some() {
            let (_, why) = recorded.damage.unwrap_or_default();
            anyhow::bail!("{} is not an MCAP file: {why}", path.display());
        }
        Ok(recorded)
    }

    /// Reads a recording from memory.
    pub fn parse(bytes: &[u8]) -> Self {
        let mut recorded = Recorded::default();
        let options = LinearReaderOptions::default()
            .with_skip_end_magic(true)
            .with_validate_chunk_crcs(true)
            // The open chunk of a killed writer has a placeholder length of u64::MAX: a
            // limit stops the reader there instead of reserving it. Records inside chunks
            // are decompressed, so the limit is well above the file's size.
            .with_record_length_limit(bytes.len().saturating_mul(64).max(256 << 20));
        let mut reader = LinearReader::new_with_options(options);
        let mut rest = bytes;
        let mut good_until = 0u64;
        while let Some(event) = reader.next_event() {
            match event {
                Ok(LinearReadEvent::ReadRequest(need)) => {
                    let len = need.min(rest.len());
                    reader.insert(len).copy_from_slice(&rest[..len]);
                    reader.notify_read(len);
                    rest = &rest[len..];
                }
                Ok(LinearReadEvent::Record { opcode, data }) => {
                    match mcap::parse_record(opcode, data) {
                        Ok(record) => {
                            recorded.add(record);
                            good_until = (bytes.len() - rest.len()) as u64;
                        }
                        Err(e) => {
                            recorded.damage = Some((good_until, e.to_string()));
                            break;
                        }
                    }
                }
                Err(e) => {
                    recorded.damage = Some((good_until, e.to_string()));
                    break;
                }
            }
        }
        if !recorded.complete && recorded.damage.is_none() {
            recorded.damage = Some((good_until, "the file ends without a footer".into()));
        }
        recorded
    }

    fn add(&mut self, record: Record<'_>) {
        match record {
            Record::Header(h) => {
                self.library = h.library;
                self.profile = h.profile;
            }
            Record::Footer(_) => self.complete = true,
            // A schema is repeated in the summary: the first copy is kept.
            Record::Schema { header, data } if !self.schemas.iter().any(|s| s.id == header.id) => {
                self.schemas.push(RawSchema {
                    id: header.id,
                    name: header.name,
                    encoding: header.encoding,
                    data: data.into_owned(),
                });
            }
            Record::Channel(c) => {
                let schema_name = self
                    .schemas
                    .iter()
                    .find(|s| s.id == c.schema_id)
                    .map(|s| s.name.clone())
                    .unwrap_or_default();
                self.channels.entry(c.id).or_insert(RawChannel {
                    id: c.id,
                    schema_id: c.schema_id,
                    topic: c.topic,
                    message_encoding: c.message_encoding,
                    metadata: c.metadata,
                    schema_name,
                });
            }
            Record::Message { header, data } => {
                self.decode(header.channel_id, &data);
                self.messages.push(RawMessage {
                    channel_id: header.channel_id,
                    sequence: header.sequence,
                    log_time: header.log_time,
                    publish_time: header.publish_time,
                    data: data.into_owned(),
                });
            }
            Record::Attachment { header, data, .. } => self.attachments.push(RawAttachment {
                log_time: header.log_time,
                create_time: header.create_time,
                name: header.name,
                media_type: header.media_type,
                data: data.into_owned(),
            }),
            // Metadata records also appear in the summary's index only by reference.
            Record::Metadata(m) => self.metadata.push(m),
            _ => {}
        }
    }

    /// Decodes the wheelhouse messages; anything else (the Foxglove views) is kept raw.
    fn decode(&mut self, channel_id: u16, data: &[u8]) {
        let Some(channel) = self.channels.get(&channel_id) else {
            return;
        };
        let topic = channel.topic.as_str();
        match channel.schema_name.as_str() {
            schemas::SHIP_STATE => {
                if let Ok(state) = serde_json::from_slice(data) {
                    self.states.push(state);
                }
            }
            schemas::FLEET_STATE => {
                if let Ok(fleet) = serde_json::from_slice::<FleetState>(data) {
                    self.states.extend(fleet.states);
                }
            }
            schemas::HELM_RECORD => {
                if let Ok(record) = serde_json::from_slice(data) {
                    self.helm.push(record);
                }
            }
            schemas::SHIP_EVENT if topic == topics::EVENTS => {
                if let Ok(event) = serde_json::from_slice(data) {
                    self.ship_events.push(event);
                }
            }
            schemas::SESSION_EVENT => {
                if let Ok(event) = serde_json::from_slice(data) {
                    self.session_events.push(event);
                }
            }
            schemas::ENVIRONMENT_RECORD => {
                if let Ok(change) = serde_json::from_slice(data) {
                    self.environments.push(change);
                }
            }
            _ => {}
        }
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
