//! A recording read as a stream: one linear pass, record by record, in bounded memory.
//!
//! The summary section is never needed: the file is scanned from its header, chunks are
//! decompressed one at a time and their CRCs checked, and the scan stops at the first
//! record that is cut or corrupt. A file whose writer was killed (no summary, an open
//! chunk whose length was never written) therefore reads up to its last complete chunk,
//! and [`Scan::damage`] says where and why the scan stopped. Memory is one chunk (the
//! `mcap` crate's sans-io [`LinearReader`] on a buffered file) plus what the caller keeps:
//! every command over recordings (inspect, replay, verify, merge, recover, layout,
//! resume) keeps only what it needs per ship and per action, never every message, so a
//! file of any length reads with the memory of its fleet.
//!
//! On a terminal a progress bar shows the bytes read and a time estimate (`indicatif`);
//! when standard error is not a terminal nothing is drawn.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, IsTerminal as _, Read};
use std::path::Path;

use anyhow::Context as _;
use client_proto::{HelmRecord, SessionEvent, ShipEvent, ShipState};
use indicatif::{ProgressBar, ProgressStyle};
use mcap::records::{Metadata, Record};
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use serde::Deserialize;

use super::records::{EnvironmentChange, RawAttachment, RawChannel, RawMessage, RawSchema};
use crate::recorder::{schemas, topics};

/// One record of the file, as the commands use them (header and footer are absorbed
/// into [`Scan::library`], [`Scan::profile`] and [`Scan::complete`]).
#[derive(Debug)]
pub enum Item {
    Schema(RawSchema),
    /// A channel seen for the first time (its schema's name filled in).
    Channel(RawChannel),
    Metadata(Metadata),
    Attachment(RawAttachment),
    Message(RawMessage),
}

/// A wheelhouse message, decoded.
#[derive(Debug)]
pub enum Decoded {
    /// A `/ships/{id}/state` message (one state) or a `/fleet/state` one (many).
    States(Vec<ShipState>),
    Helm(HelmRecord),
    ShipEvent(ShipEvent),
    SessionEvent(SessionEvent),
    Environment(EnvironmentChange),
}

/// A `/fleet/state` message (only the part replay needs).
#[derive(Deserialize)]
struct FleetState {
    states: Vec<ShipState>,
}

/// A linear pass over a recording.
pub struct Scan<R: Read> {
    source: R,
    reader: LinearReader,
    /// Bytes consumed from the source so far.
    consumed: u64,
    /// The end of the last record that parsed.
    good_until: u64,
    finished: bool,
    pub library: String,
    pub profile: String,
    /// Whether the file ended with its footer (a writer that finished).
    pub complete: bool,
    damage: Option<(u64, String)>,
    schemas: BTreeMap<u16, String>,
    channels: BTreeMap<u16, RawChannel>,
    progress: Option<ProgressBar>,
    /// The attachments met by the decoding passes (`next_decoded*`), which return only
    /// messages: few and small (charts), and re-simulation needs them.
    pub attachments: Vec<RawAttachment>,
}

/// Opens `path` for a pass; `label` names the pass on the progress bar.
pub fn open(path: &Path, label: &str) -> anyhow::Result<Scan<BufReader<File>>> {
    let file = File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    let len = file.metadata().map(|m| m.len()).unwrap_or(0);
    let progress = std::io::stderr().is_terminal().then(|| {
        let bar = ProgressBar::new(len);
        bar.set_style(
            ProgressStyle::with_template(
                "{msg} [{bar:30}] {binary_bytes}/{binary_total_bytes} ({binary_bytes_per_sec}, {eta} left)",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        bar.set_message(format!("{label} {}", path.display()));
        bar
    });
    let mut scan = Scan::new(BufReader::with_capacity(1 << 20, file), len, progress);
    // The first record must be there: a file that is not MCAP at all is an error, not a
    // recording with nothing in it.
    let first = scan.fill_header();
    if let Err(why) = first {
        anyhow::bail!("{} is not an MCAP file: {why}", path.display());
    }
    Ok(scan)
}

impl<R: Read> Scan<R> {
    /// A pass over `source`, `len` bytes long (0 if unknown).
    pub fn new(source: R, len: u64, progress: Option<ProgressBar>) -> Self {
        let options = LinearReaderOptions::default()
            .with_skip_end_magic(true)
            .with_validate_chunk_crcs(true)
            // The open chunk of a killed writer has a placeholder length of u64::MAX: a
            // limit stops the reader there instead of reserving it. Records inside chunks
            // are decompressed, so the limit is well above the file's size.
            .with_record_length_limit((len as usize).saturating_mul(64).max(256 << 20));
        Scan {
            source,
            reader: LinearReader::new_with_options(options),
            consumed: 0,
            good_until: 0,
            finished: false,
            library: String::new(),
            profile: String::new(),
            complete: false,
            damage: None,
            schemas: BTreeMap::new(),
            channels: BTreeMap::new(),
            progress,
            attachments: Vec::new(),
        }
    }

    /// Reads up to the header record (or fails: the source is not MCAP).
    fn fill_header(&mut self) -> Result<(), String> {
        match self.raw_next() {
            Some(Ok(Record::Header(h))) => {
                self.library = h.library;
                self.profile = h.profile;
                Ok(())
            }
            Some(Ok(_)) => Err("it does not start with a header record".into()),
            Some(Err(why)) => Err(why),
            None => Err(self
                .damage
                .clone()
                .map_or_else(|| "it is empty".into(), |d| d.1)),
        }
    }

    /// The next record, or `None` at the end (or where the file is damaged).
    fn raw_next(&mut self) -> Option<Result<Record<'static>, String>> {
        if self.finished {
            return None;
        }
        while let Some(event) = self.reader.next_event() {
            match event {
                Ok(LinearReadEvent::ReadRequest(need)) => {
                    let buf = self.reader.insert(need);
                    let n = match read_some(&mut self.source, buf) {
                        Ok(n) => n,
                        Err(e) => {
                            self.stop(format!("read error: {e}"));
                            return Some(Err(e.to_string()));
                        }
                    };
                    self.reader.notify_read(n);
                    self.consumed += n as u64;
                    if let Some(bar) = &self.progress {
                        bar.set_position(self.consumed);
                    }
                }
                Ok(LinearReadEvent::Record { opcode, data }) => {
                    return match mcap::parse_record(opcode, data) {
                        Ok(record) => {
                            let record = record.into_owned();
                            self.good_until = self.consumed;
                            Some(Ok(record))
                        }
                        Err(e) => {
                            self.stop(e.to_string());
                            Some(Err(e.to_string()))
                        }
                    };
                }
                Err(e) => {
                    self.stop(e.to_string());
                    return Some(Err(e.to_string()));
                }
            }
        }
        self.finished = true;
        if !self.complete && self.damage.is_none() {
            self.damage = Some((self.good_until, "the file ends without a footer".into()));
        }
        if let Some(bar) = self.progress.take() {
            bar.finish_and_clear();
        }
        None
    }

    fn stop(&mut self, why: String) {
        self.finished = true;
        self.damage = Some((self.good_until, why));
        if let Some(bar) = self.progress.take() {
            bar.finish_and_clear();
        }
    }

    /// The next item, or `None` when the file (or its readable part) is done.
    pub fn next_item(&mut self) -> Option<Item> {
        loop {
            let record = match self.raw_next()? {
                Ok(record) => record,
                Err(_) => return None,
            };
            match record {
                Record::Header(h) => {
                    self.library = h.library;
                    self.profile = h.profile;
                }
                Record::Footer(_) => self.complete = true,
                // A schema and a channel are repeated in the summary: the first copy counts.
                Record::Schema { header, data } if !self.schemas.contains_key(&header.id) => {
                    self.schemas.insert(header.id, header.name.clone());
                    return Some(Item::Schema(RawSchema {
                        id: header.id,
                        name: header.name,
                        encoding: header.encoding,
                        data: data.into_owned(),
                    }));
                }
                Record::Channel(c) if !self.channels.contains_key(&c.id) => {
                    let channel = RawChannel {
                        id: c.id,
                        schema_id: c.schema_id,
                        schema_name: self.schemas.get(&c.schema_id).cloned().unwrap_or_default(),
                        topic: c.topic,
                        message_encoding: c.message_encoding,
                        metadata: c.metadata,
                    };
                    self.channels.insert(c.id, channel.clone());
                    return Some(Item::Channel(channel));
                }
                Record::Message { header, data } => {
                    return Some(Item::Message(RawMessage {
                        channel_id: header.channel_id,
                        sequence: header.sequence,
                        log_time: header.log_time,
                        publish_time: header.publish_time,
                        data: data.into_owned(),
                    }))
                }
                Record::Attachment { header, data, .. } => {
                    return Some(Item::Attachment(RawAttachment {
                        log_time: header.log_time,
                        create_time: header.create_time,
                        name: header.name,
                        media_type: header.media_type,
                        data: data.into_owned(),
                    }))
                }
                Record::Metadata(m) => return Some(Item::Metadata(m)),
                _ => {}
            }
        }
    }

    /// Why and where (byte offset of the end of the last good record) reading stopped
    /// early, once the scan has ended; `None` for a complete file.
    pub fn damage(&self) -> Option<&(u64, String)> {
        self.damage.as_ref()
    }

    /// The channels seen so far.
    pub fn channels(&self) -> &BTreeMap<u16, RawChannel> {
        &self.channels
    }

    /// The channel of a message.
    pub fn channel(&self, id: u16) -> Option<&RawChannel> {
        self.channels.get(&id)
    }

    /// Decodes a wheelhouse message (`None` for the Foxglove views and anything unknown).
    pub fn decode(&self, m: &RawMessage) -> Option<Decoded> {
        let channel = self.channels.get(&m.channel_id)?;
        decode(channel, &m.data)
    }

    /// Only the messages, decoded (the rest is skipped), with `on_meta` told of every
    /// metadata record; for the passes that need nothing else.
    pub fn next_decoded(&mut self, on_meta: impl FnMut(&Metadata)) -> Option<Decoded> {
        self.next_decoded_but_states(on_meta, false)
    }

    /// As [`Self::next_decoded`], but with `skip_states` the ship states (nearly all of
    /// a recording) are not even parsed: for a pass that wants the actions only.
    pub fn next_decoded_but_states(
        &mut self,
        mut on_meta: impl FnMut(&Metadata),
        skip_states: bool,
    ) -> Option<Decoded> {
        loop {
            match self.next_item()? {
                Item::Message(m) => {
                    let Some(channel) = self.channels.get(&m.channel_id) else {
                        continue;
                    };
                    let state = matches!(
                        channel.schema_name.as_str(),
                        schemas::SHIP_STATE | schemas::FLEET_STATE
                    );
                    if skip_states && state {
                        continue;
                    }
                    if let Some(d) = decode(channel, &m.data) {
                        return Some(d);
                    }
                }
                Item::Metadata(m) => on_meta(&m),
                Item::Attachment(a) => self.attachments.push(a),
                _ => {}
            }
        }
    }
}

/// Reads what `source` has into `buf`, retrying on interruption; 0 only at its end.
fn read_some(source: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut filled = 0;
    while filled < buf.len() {
        match source.read(&mut buf[filled..]) {
            Ok(0) => break,
            Ok(n) => filled += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(filled)
}

/// Decodes a message on `channel`.
pub fn decode(channel: &RawChannel, data: &[u8]) -> Option<Decoded> {
    match channel.schema_name.as_str() {
        schemas::SHIP_STATE => serde_json::from_slice(data)
            .ok()
            .map(|s| Decoded::States(vec![s])),
        // Protobuf since `[recording] fleet_encoding` (session 16), JSON before and on
        // request: the channel says which.
        schemas::FLEET_STATE if channel.message_encoding == schemas::PROTOBUF => {
            client_proto::fleet_proto::decode(data)
                .ok()
                .map(|f| Decoded::States(f.states))
        }
        schemas::FLEET_STATE => serde_json::from_slice::<FleetState>(data)
            .ok()
            .map(|f| Decoded::States(f.states)),
        schemas::HELM_RECORD => serde_json::from_slice(data).ok().map(Decoded::Helm),
        schemas::SHIP_EVENT if channel.topic == topics::EVENTS => {
            serde_json::from_slice(data).ok().map(Decoded::ShipEvent)
        }
        schemas::SESSION_EVENT => serde_json::from_slice(data).ok().map(Decoded::SessionEvent),
        schemas::ENVIRONMENT_RECORD => serde_json::from_slice(data).ok().map(Decoded::Environment),
        _ => None,
    }
}
