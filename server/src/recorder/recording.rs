//! One MCAP recording, written synchronously frame by frame.
//!
//! [`Recording`] needs no thread: the recorder thread drives it for a live session, and the
//! CLI drives it directly to record a manoeuvre. Chunks are closed and handed to the OS at
//! least every `flush_interval_s` of wall time, so a killed process loses at most that much:
//! the file stays readable up to its last complete chunk.
//!
//! The MCAP writer keeps one chunk index per chunk in memory until the summary, and with
//! message indexes (which Foxglove's indexed reader needs) each carries an offset per
//! channel in its chunk: thousands of per-ship channels, a chunk a second or more. The
//! recording mirrors the writer's chunking and counts what it keeps
//! ([`Recording::index_bytes`]), so that the recorder thread can roll to a new file before
//! that grows without bound.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use client_proto::fleet_proto;
use mcap::records::MessageHeader;
use mcap::{Compression, WriteOptions, Writer};
use serde::{Deserialize, Serialize};

use std::collections::HashSet;

use super::file::FileIdentity;
use super::fleet_state::fleet_state_json;
use super::foxglove::{geojson_message, FeatureCollection, GeoJson, LocationFix};
use super::layout::{topics, Layout, Route, SchemaIds};
use super::log::Log;
use super::scenario::Scenario;
use super::scene::{Hull, Hulls, SceneUpdate};
use super::session::{log_time_ns, SessionInfo};
use super::tf::FrameTransforms;
use super::RecorderSettings;
use crate::sim::frame::TickFrame;

/// What a finished recording holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecorderReport {
    pub path: PathBuf,
    pub messages: u64,
    pub channels: u32,
    pub chunks: u32,
    pub frames: u64,
    pub bytes: u64,
}

pub struct Recording {
    writer: Writer<BufWriter<File>>,
    path: PathBuf,
    identity: FileIdentity,
    /// A second handle on the file, to read its size without disturbing the writer.
    probe: File,
    started_unix_ns: u64,
    layout: Layout,
    flush_interval: Duration,
    last_flush: Instant,
    unflushed: bool,
    messages: u64,
    frames: u64,
    bytes: u64,
    buf: Vec<u8>,
    /// The fleet's `foxglove.GeoJSON` message, reused from tick to tick.
    geojson: Vec<u8>,
    /// The names of the last frame whose every state was routed
    /// ([`TickFrame::names`]): the routes the layout keeps by index are theirs.
    routed_names: Option<crate::sim::frame::Names>,
    fleet_indices: Vec<usize>,
    /// The frame's ships with channels of their own, by index: the ships of `/tf` and
    /// `/scene`.
    own_indices: Vec<usize>,
    /// When `/fleet/geojson` was last written (sim time).
    fleet_geojson_s: Option<f64>,
    hulls: Hulls,
    /// The ships the last `/scene` message drew, and when (sim time).
    scene_ships: HashSet<String>,
    scene_sent_s: Option<f64>,
    /// The writer's chunking, mirrored: its target size, the bytes and channels of the
    /// open chunk, and the estimated bytes of the chunk indexes it keeps.
    chunk_size: u64,
    chunk_bytes: u64,
    chunk_channels: HashSet<u16>,
    message_indexes: bool,
    index_bytes: u64,
    /// Whether this file continues an earlier one ([`Recording::write_continuation`]).
    continued: bool,
    /// `/fleet/state` in protobuf (`[recording] fleet_encoding`), else JSON.
    fleet_protobuf: bool,
}

/// What the MCAP writer keeps per chunk until the summary: a `ChunkIndex` (its fixed
/// fields, the compression name, an empty map), measured as `size_of` plus the heap.
pub const CHUNK_INDEX_BYTES: u64 = 160;
/// And per channel present in the chunk when message indexes are written: one
/// `BTreeMap<u16, u64>` entry (10 bytes in nodes of 11 entries, about 60 % full).
pub const INDEX_ENTRY_BYTES: u64 = 18;
/// The record header of a message inside a chunk (opcode, length, channel, sequence,
/// two times).
const MESSAGE_RECORD_BYTES: u64 = 1 + 8 + 2 + 4 + 8 + 8;

/// The media type of a recorded chart.
pub const CHART_MEDIA_TYPE: &str = "application/geo+json";

/// The attachment name of the chart that came into force at `tick`.
pub fn chart_attachment_name(tick: u64) -> String {
    format!("chart-tick-{tick}.geojson")
}

/// The tick of a chart attachment's name.
pub fn chart_attachment_tick(name: &str) -> Option<u64> {
    name.strip_prefix("chart-tick-")?
        .strip_suffix(".geojson")?
        .parse()
        .ok()
}

/// The scene is re-sent at least this often (sim time), for viewers that seek.
pub const SCENE_REFRESH_S: f64 = 1.0;

/// `/fleet/geojson`, the Map panel's picture of the ships beyond the per-ship channels,
/// is written at most this often (sim time): at 20 000 ships it is 4.5 MB of JSON a
/// frame, and a chart of thousands of dots needs no 10 Hz (their states, every tick,
/// are on `/fleet/state`).
pub const FLEET_GEOJSON_PERIOD_S: f64 = 1.0;

/// A `/session/environment` message.
#[derive(Serialize)]
pub struct EnvironmentRecord<'a> {
    pub tick: u64,
    pub sim_time_s: f64,
    pub environment: &'a crate::physics::EnvironmentSpec,
}

impl Recording {
    /// Creates (or truncates) the file at `path` and writes the session's metadata.
    pub fn create(
        path: &Path,
        settings: &RecorderSettings,
        info: &SessionInfo,
    ) -> anyhow::Result<Self> {
        let file = File::create(path)
            .with_context(|| format!("cannot create the recording {}", path.display()))?;
        Self::from_file(file, path.to_owned(), settings, info)
    }

    /// Starts a recording in `file`, already open for writing at `path`.
    pub fn from_file(
        file: File,
        path: PathBuf,
        settings: &RecorderSettings,
        info: &SessionInfo,
    ) -> anyhow::Result<Self> {
        let options = write_options(settings, &info.version)?;
        let identity = FileIdentity::of(&file)?;
        let probe = file.try_clone()?;
        let mut writer = options.create(BufWriter::new(file))?;
        writer.write_metadata(&info.session_metadata())?;
        for model in info.model_metadata()? {
            writer.write_metadata(&model)?;
        }
        let fleet_protobuf = fleet_protobuf_named(&settings.fleet_encoding)?;
        let schemas = SchemaIds::add(&mut writer, fleet_protobuf)?;
        let mut recording = Recording {
            writer,
            path,
            identity,
            probe,
            started_unix_ns: info.started_unix_ns,
            layout: Layout::new(schemas, settings.per_ship_channel_limit),
            flush_interval: Duration::from_secs_f64(settings.flush_interval_s.max(0.0)),
            last_flush: Instant::now(),
            unflushed: false,
            messages: 0,
            frames: 0,
            bytes: 0,
            buf: Vec::with_capacity(1024),
            geojson: Vec::new(),
            routed_names: None,
            fleet_indices: Vec::new(),
            own_indices: Vec::new(),
            fleet_geojson_s: None,
            hulls: hulls_of(info),
            scene_ships: HashSet::new(),
            scene_sent_s: None,
            chunk_size: settings.chunk_size_bytes.max(1),
            chunk_bytes: 0,
            chunk_channels: HashSet::new(),
            message_indexes: settings.message_indexes,
            index_bytes: 0,
            continued: false,
            fleet_protobuf,
        };
        // The header and metadata reach the disk at once: an empty session still leaves
        // a file that says what it was.
        recording.flush()?;
        Ok(recording)
    }

    /// Records what the session was started from: the `wheelhouse.scenario` metadata and
    /// the scenario file as an attachment.
    pub fn write_scenario(&mut self, scenario: &Scenario) -> anyhow::Result<()> {
        self.writer.write_metadata(&scenario.metadata())?;
        self.writer
            .attach(&scenario.attachment(self.started_unix_ns))?;
        self.flush()
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn messages_written(&self) -> u64 {
        self.messages
    }

    /// The estimated bytes the MCAP writer keeps for this file's chunk indexes until
    /// [`Recording::finish`]: what grows with the recording's length.
    pub fn index_bytes(&self) -> u64 {
        self.index_bytes
    }

    /// Records, in a file that continues the session's recording `previous` (the
    /// `part`th file of it, from 1), the `wheelhouse.continues` metadata.
    pub fn write_continuation(&mut self, previous: &Path, part: u32) -> anyhow::Result<()> {
        let name = previous
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let metadata = mcap::records::Metadata {
            name: CONTINUES_METADATA.into(),
            metadata: [
                ("previous".to_owned(), name),
                ("part".to_owned(), part.to_string()),
            ]
            .into_iter()
            .collect(),
        };
        self.writer.write_metadata(&metadata)?;
        self.continued = true;
        self.flush()
    }

    /// Size of the file on disk as of the last flush.
    pub fn bytes_written(&self) -> u64 {
        self.bytes
    }

    /// Records every state, order and event of `frame`.
    pub fn write_frame(&mut self, frame: &TickFrame) -> anyhow::Result<()> {
        self.fleet_indices.clear();
        self.own_indices.clear();
        // Unknown until every state is routed: a frame that fails halfway leaves the
        // routes kept by index mixed.
        let same_names = frame.same_names(self.routed_names.take());
        for (index, state) in frame.states.iter().enumerate() {
            match self
                .layout
                .route_at(&mut self.writer, index, &state.id, same_names)?
            {
                Route::Own(channels) => {
                    self.own_indices.push(index);
                    let log_time = self.log_time(state.sim_time_s);
                    self.write_raw(channels.state, log_time, frame.state_json(index))?;
                    self.write_json(
                        channels.location,
                        log_time,
                        &LocationFix::of(state, log_time),
                    )?;
                }
                Route::Fleet(_) => self.fleet_indices.push(index),
            }
        }
        self.routed_names = frame.names;
        self.write_fleet(frame)?;
        let log_time = self.log_time(frame.sim_time_s);
        // The 3D picture holds the ships with channels of their own: 20 000 hulls would
        // be no picture, and placing them all is 5 MB of JSON a tick.
        if !self.own_indices.is_empty() {
            let tf = self
                .layout
                .shared(&mut self.writer, topics::TF, |s| s.frame_transforms)?;
            let own = std::mem::take(&mut self.own_indices);
            let transforms = FrameTransforms {
                states: &frame.states,
                only: Some(&own),
                log_time_ns: log_time,
            };
            let written = self.write_json(tf, log_time, &transforms);
            self.own_indices = own;
            written?;
        }
        self.write_scene(frame, log_time)?;
        // A file the recorder rolled to starts with the environment in force.
        if frame.environment_changed || (self.continued && self.frames == 0) {
            let channel = self
                .layout
                .shared(&mut self.writer, topics::ENVIRONMENT, |s| s.environment)?;
            let record = EnvironmentRecord {
                tick: frame.tick,
                sim_time_s: frame.sim_time_s,
                environment: &frame.environment,
            };
            self.write_json(channel, log_time, &record)?;
        }
        self.write_chart_and_cpa(frame, log_time)?;
        for event in &frame.session_events {
            let channel = self
                .layout
                .shared(&mut self.writer, topics::ACTIONS, |s| s.session_event)?;
            let time = self.log_time(event.sim_time_s);
            self.write_json(channel, time, event)?;
            let log = self
                .layout
                .shared(&mut self.writer, topics::LOG, |s| s.log)?;
            self.write_json(log, time, &Log::of_session_event(event, time))?;
        }
        for record in &frame.helm {
            let channel = match self.layout.known_route(&record.id) {
                Some(Route::Own(channels)) => channels.helm,
                Some(Route::Fleet(fleet)) => fleet.helm,
                None => self.layout.session_helm(&mut self.writer)?,
            };
            self.write_json(channel, self.log_time(record.sim_time_s), record)?;
        }
        if !frame.events.is_empty() {
            let channel = self.layout.session_events(&mut self.writer)?;
            let log_time = self.log_time(frame.sim_time_s);
            let log = self
                .layout
                .shared(&mut self.writer, topics::LOG, |s| s.log)?;
            for event in &frame.events {
                self.write_json(channel, log_time, event)?;
                self.write_json(log, log_time, &Log::of_ship_event(event, log_time))?;
            }
        }
        self.frames += 1;
        self.unflushed = true;
        self.flush_if_due()?;
        Ok(())
    }

    /// Flushes if the last flush is `flush_interval_s` old and something is unflushed.
    pub fn flush_if_due(&mut self) -> anyhow::Result<bool> {
        if self.unflushed && self.last_flush.elapsed() >= self.flush_interval {
            self.flush()?;
            return Ok(true);
        }
        Ok(false)
    }

    /// Closes the open chunk and hands everything written so far to the OS.
    pub fn flush(&mut self) -> anyhow::Result<()> {
        self.writer.flush()?;
        self.chunk_closed();
        self.last_flush = Instant::now();
        self.unflushed = false;
        if !self.identity.is_at(&self.path) {
            bail!(
                "the recording {} was removed or replaced while being written",
                self.path.display()
            );
        }
        self.bytes = self.probe.metadata()?.len();
        Ok(())
    }

    /// Writes the summary and indexes, and syncs the file to disk.
    pub fn finish(mut self) -> anyhow::Result<RecorderReport> {
        let summary = self.writer.finish()?;
        let file = self
            .writer
            .into_inner()
            .into_inner()
            .map_err(|e| e.into_error())?;
        file.sync_all()?;
        let stats = summary.stats.unwrap_or_default();
        Ok(RecorderReport {
            bytes: file.metadata()?.len(),
            path: self.path,
            messages: stats.message_count,
            channels: stats.channel_count,
            chunks: stats.chunk_count,
            frames: self.frames,
        })
    }

    fn log_time(&self, sim_time_s: f64) -> u64 {
        log_time_ns(self.started_unix_ns, sim_time_s)
    }

    /// `/scene`: the hulls, when the fleet changed or the last scene is a second old.
    fn write_scene(&mut self, frame: &TickFrame, log_time: u64) -> anyhow::Result<()> {
        let own = || self.own_indices.iter().map(|&i| &frame.states[i]);
        let changed = self.own_indices.len() != self.scene_ships.len()
            || !frame.removed.is_empty()
            || own().any(|s| !self.scene_ships.contains(&s.id));
        let stale = self
            .scene_sent_s
            .is_none_or(|t| frame.sim_time_s - t >= SCENE_REFRESH_S);
        if !(changed || stale) || (self.own_indices.is_empty() && frame.removed.is_empty()) {
            return Ok(());
        }
        let channel = self
            .layout
            .shared(&mut self.writer, topics::SCENE, |s| s.scene_update)?;
        let own = self.own_indices.iter().map(|&i| &frame.states[i]);
        let scene = SceneUpdate::new(
            own.map(|s| (s.id.as_str(), s.model.as_str())),
            frame.removed.iter().map(String::as_str),
            &self.hulls,
            log_time,
        );
        self.write_json(channel, log_time, &scene)?;
        self.scene_ships.clear();
        let own = self.own_indices.iter().map(|&i| frame.states[i].id.clone());
        self.scene_ships.extend(own);
        self.scene_sent_s = Some(frame.sim_time_s);
        Ok(())
    }

    fn write_fleet(&mut self, frame: &TickFrame) -> anyhow::Result<()> {
        let Some(&first) = self.fleet_indices.first() else {
            return Ok(());
        };
        let Route::Fleet(fleet) = self
            .layout
            .route(&mut self.writer, &frame.states[first].id)?
        else {
            unreachable!("fleet_indices only holds ships routed to the fleet");
        };
        let log_time = self.log_time(frame.sim_time_s);
        let indices = std::mem::take(&mut self.fleet_indices);
        let mut bytes = std::mem::take(&mut self.buf);
        if self.fleet_protobuf {
            let header = fleet_proto::FleetHeader {
                tick: frame.tick,
                sim_time_s: frame.sim_time_s,
                wall_time_unix_ms: frame.wall_time_unix_ms,
            };
            fleet_proto::encode(
                header,
                indices.iter().map(|&i| &frame.states[i]),
                &mut bytes,
            );
        } else {
            fleet_state_json(frame, &indices, &mut bytes);
        }
        let written = self.write_raw(fleet.state, log_time, &bytes);
        self.buf = bytes;
        written?;
        let due = self
            .fleet_geojson_s
            .is_none_or(|t| frame.sim_time_s - t >= FLEET_GEOJSON_PERIOD_S - 1e-9);
        if !due {
            self.fleet_indices = indices;
            return Ok(());
        }
        self.fleet_geojson_s = Some(frame.sim_time_s);
        let collection = FeatureCollection {
            states: &frame.states,
            indices: &indices,
        };
        let mut message = std::mem::take(&mut self.geojson);
        message.clear();
        let written = match geojson_message(&mut message, &collection) {
            Ok(()) => self.write_raw(fleet.geojson, log_time, &message),
            Err(e) => Err(e.into()),
        };
        self.geojson = message;
        self.fleet_indices = indices;
        written
    }

    /// The chart at every change (issue 21), as an attachment (`chart-tick-{tick}.geojson`,
    /// what `replay --verify` re-applies) and as a `foxglove.GeoJSON` message on `/chart`
    /// (the Map panel draws it); the CPA/TCPA table on `/session/cpa` each time a new one
    /// has entries, for the ships with channels of their own (the first
    /// `per_ship_channel_limit`: a 20 000-ship fleet's whole table, 800 000 entries a
    /// second, would outweigh its states).
    fn write_chart_and_cpa(&mut self, frame: &TickFrame, log_time: u64) -> anyhow::Result<()> {
        if let (true, Some(chart)) = (frame.chart_changed, &frame.chart) {
            self.writer.attach(&mcap::Attachment {
                log_time,
                create_time: log_time,
                name: chart_attachment_name(frame.tick),
                media_type: CHART_MEDIA_TYPE.into(),
                data: std::borrow::Cow::Borrowed(chart.text.as_bytes()),
            })?;
            let channel = self
                .layout
                .shared(&mut self.writer, topics::CHART, |s| s.geojson)?;
            self.write_json(
                channel,
                log_time,
                &GeoJson {
                    geojson: &chart.text,
                },
            )?;
        }
        if frame.cpa_fresh && !frame.cpa.is_empty() {
            // Routes are given as states are written, which is before this.
            let layout = &self.layout;
            let own = |_: usize, id: &str| matches!(layout.known_route(id), Some(Route::Own(_)));
            let view = frame.cpa.table(&own);
            let json = if view.is_empty() {
                None
            } else {
                Some(serde_json::to_vec(&view)?)
            };
            if let Some(json) = json {
                let channel = self
                    .layout
                    .shared(&mut self.writer, topics::CPA, |s| s.cpa_table)?;
                self.write_raw(channel, log_time, &json)?;
            }
        }
        Ok(())
    }

    fn write_json<T: Serialize + ?Sized>(
        &mut self,
        channel: u16,
        log_time: u64,
        message: &T,
    ) -> anyhow::Result<()> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, message)?;
        let buf = std::mem::take(&mut self.buf);
        let written = self.write_raw(channel, log_time, &buf);
        self.buf = buf;
        written
    }

    /// Writes one message already serialised.
    fn write_raw(&mut self, channel: u16, log_time: u64, bytes: &[u8]) -> anyhow::Result<()> {
        // The writer closes its chunk before a message once the chunk is over its size.
        if self.chunk_bytes > self.chunk_size {
            self.chunk_closed();
        }
        self.chunk_bytes += MESSAGE_RECORD_BYTES + bytes.len() as u64;
        self.chunk_channels.insert(channel);
        let header = MessageHeader {
            channel_id: channel,
            sequence: self.layout.next_sequence(channel),
            log_time,
            publish_time: log_time,
        };
        self.writer.write_to_known_channel(&header, bytes)?;
        self.messages += 1;
        Ok(())
    }
}

impl Recording {
    /// Counts what the writer keeps for the chunk that was just closed.
    fn chunk_closed(&mut self) {
        if self.chunk_bytes == 0 {
            return;
        }
        let entries = if self.message_indexes {
            self.chunk_channels.len() as u64
        } else {
            0
        };
        self.index_bytes += CHUNK_INDEX_BYTES + entries * INDEX_ENTRY_BYTES;
        self.chunk_bytes = 0;
        self.chunk_channels.clear();
    }
}

/// The metadata record of a file that continues an earlier one of the same session.
pub const CONTINUES_METADATA: &str = "wheelhouse.continues";

/// Each model's length and beam, for the hull outlines.
pub fn hulls_of(info: &SessionInfo) -> Hulls {
    Hulls(
        info.models
            .iter()
            .map(|m| {
                let hull = Hull {
                    length_m: m.particulars.length_m,
                    beam_m: m.particulars.beam_m,
                };
                (m.id.clone(), hull)
            })
            .collect(),
    )
}

/// Whether `[recording] fleet_encoding` `name` is protobuf (`true`) or JSON (`false`).
pub fn fleet_protobuf_named(name: &str) -> anyhow::Result<bool> {
    match name {
        super::FLEET_PROTOBUF => Ok(true),
        super::FLEET_JSON => Ok(false),
        other => bail!("unknown recording fleet_encoding {other:?}: use protobuf or json"),
    }
}

/// The recording compression `name` (`[recording] compression`) names: `None` for none.
pub fn compression_named(name: &str) -> anyhow::Result<Option<Compression>> {
    Ok(match name {
        "zstd" => Some(Compression::Zstd),
        "lz4" => Some(Compression::Lz4),
        "none" | "" => None,
        other => bail!("unknown recording compression {other:?}: use zstd, lz4 or none"),
    })
}

fn write_options(settings: &RecorderSettings, version: &str) -> anyhow::Result<WriteOptions> {
    fleet_protobuf_named(&settings.fleet_encoding)?;
    let compression = compression_named(&settings.compression)?;
    let level = settings.compression_level;
    let zstd = matches!(compression, Some(Compression::Zstd));
    if zstd && !(1..=22).contains(&level) {
        bail!("recording compression_level {level}: zstd's levels are 1 to 22");
    }
    Ok(WriteOptions::new()
        .compression(compression)
        // lz4 keeps its default (0); the level is zstd's.
        .compression_level(if zstd { level } else { 0 })
        .chunk_size(Some(settings.chunk_size_bytes.max(1)))
        .emit_message_indexes(settings.message_indexes)
        // Single-threaded zstd is faster on small machines and spawns no worker threads.
        .compression_threads(0)
        .library(format!("wheelhouse/{version} {}", mcap::LIBRARY_IDENTIFIER)))
}
