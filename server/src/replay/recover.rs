//! `recover`: a well-formed copy of a damaged recording.
//!
//! Everything the linear reader could read (up to the last complete chunk) is written to
//! a new file with the same schemas, channels, messages (sequence numbers and times
//! kept), metadata and attachments, and a fresh summary, indexes and CRCs, so that indexed
//! readers (Foxglove, `mcap info`) open it. The input is never modified.

use std::fs::OpenOptions;
use std::io::BufWriter;
use std::path::Path;

use anyhow::Context as _;
use mcap::{Attachment, WriteOptions};
use serde::Serialize;

use super::copy;
use super::read::Recorded;

/// What `recover` wrote.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecoverReport {
    pub messages: u64,
    pub channels: usize,
    pub metadata: usize,
    pub attachments: usize,
    /// Where and why reading the input stopped, if it was damaged.
    pub damage: Option<(u64, String)>,
}

/// Writes a well-formed copy of `rec` to `out`, which must not exist.
pub fn recover(rec: &Recorded, out: &Path) -> anyhow::Result<RecoverReport> {
    let file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(out)
        .with_context(|| format!("cannot create {}", out.display()))?;
    let library = if rec.library.is_empty() {
        "wheelhouse recover".to_owned()
    } else {
        rec.library.clone()
    };
    let mut writer = WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .compression_threads(0)
        .profile(rec.profile.clone())
        .library(library)
        .create(BufWriter::new(file))?;
    let mut schema_ids = std::collections::HashMap::new();
    for s in &rec.schemas {
        let id = writer.add_schema(&s.name, &s.encoding, &s.data)?;
        schema_ids.insert(s.id, id);
    }
    let mut channel_ids = std::collections::HashMap::new();
    for c in rec.channels.values() {
        let schema = schema_ids.get(&c.schema_id).copied().unwrap_or(0);
        let id = writer.add_channel(schema, &c.topic, &c.message_encoding, &c.metadata)?;
        channel_ids.insert(c.id, id);
    }
    for m in &rec.metadata {
        writer.write_metadata(m)?;
    }
    for a in &rec.attachments {
        writer.attach(&Attachment {
            log_time: a.log_time,
            create_time: a.create_time,
            name: a.name.clone(),
            media_type: a.media_type.clone(),
            data: std::borrow::Cow::Borrowed(&a.data),
        })?;
    }
    let mut messages = 0;
    for m in &rec.messages {
        let Some(&channel_id) = channel_ids.get(&m.channel_id) else {
            continue;
        };
        copy::copy_message(&mut writer, channel_id, m)?;
        messages += 1;
    }
    copy::finish(writer)?;
    Ok(RecoverReport {
        messages,
        channels: channel_ids.len(),
        metadata: rec.metadata.len(),
        attachments: rec.attachments.len(),
        damage: rec.damage.clone(),
    })
}
