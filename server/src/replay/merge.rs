//! `merge`: several recordings on one timeline, as one MCAP file.
//!
//! A session spread over several server processes (issue 9) leaves one recording per
//! process, each with the ships it owned. Merging them gives the session as one file:
//! every message of every input, ordered by log time (the session's start plus sim time,
//! so the processes' timelines line up); channels with the same topic, schema and
//! encoding become one channel (so `/tf`, `/scene` and `/session/events` are one each);
//! identical schemas are written once. Metadata records and attachments are all kept; a
//! name that an earlier input already used gets `#2`, `#3`, ... (so each process's
//! `wheelhouse.session` stays readable), and a `wheelhouse.merge` record says which
//! inputs went in and what became of each one's names.
//!
//! Inputs are read with [`Recorded`]'s linear reader, so a file whose writer was killed
//! contributes everything up to its last complete chunk. The output gets a summary,
//! indexes and CRCs (Foxglove and indexed readers open it). It is written beside the
//! target under a temporary name and moved into place only when complete, so a failed
//! merge never leaves a half-written OUT (nor, with `overwrite`, destroys the old one).

use std::collections::{BTreeMap, HashMap};
use std::fs::OpenOptions;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use mcap::records::Metadata;
use mcap::{Attachment, WriteOptions};
use serde::Serialize;

use super::copy;
use super::read::Recorded;

/// The name of the metadata record describing the merge.
pub const MERGE_METADATA: &str = "wheelhouse.merge";

/// One input as merged.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MergedInput {
    pub path: PathBuf,
    pub messages: u64,
    /// Whether it ended with its footer; if not, `damage` says where reading stopped.
    pub complete: bool,
    pub damage: Option<(u64, String)>,
    /// Its metadata records' names as written to the output (renamed ones end `#n`).
    pub metadata: Vec<String>,
}

/// What `merge` wrote.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MergeReport {
    pub output: PathBuf,
    pub messages: u64,
    pub channels: usize,
    pub schemas: usize,
    /// Metadata records, the `wheelhouse.merge` record included.
    pub metadata: usize,
    pub attachments: usize,
    /// The first and last message log times, ns since the Unix epoch.
    pub start_ns: Option<u64>,
    pub end_ns: Option<u64>,
    pub inputs: Vec<MergedInput>,
}

/// Names made unique in the order they are seen: the first keeps its name, the next
/// ones get `#2`, `#3`, ...
#[derive(Default)]
struct UniqueNames(HashMap<String, u32>);

impl UniqueNames {
    fn take(&mut self, name: &str) -> String {
        let seen = self.0.entry(name.to_owned()).or_insert(0);
        *seen += 1;
        let mut n = *seen;
        let mut candidate = if n == 1 {
            name.to_owned()
        } else {
            format!("{name}#{n}")
        };
        // An input may itself hold a `name#2`: skip past names already given.
        while n > 1 && self.0.contains_key(&candidate) {
            n += 1;
            candidate = format!("{name}#{n}");
        }
        if n > 1 {
            self.0.insert(candidate.clone(), 1);
            *self.0.get_mut(name).expect("inserted above") = n;
        }
        candidate
    }
}

/// Merges `inputs` (path, recording) into `out`. `out` must not exist unless `overwrite`.
pub fn merge(
    inputs: &[(PathBuf, Recorded)],
    out: &Path,
    overwrite: bool,
) -> anyhow::Result<MergeReport> {
    let dir = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let file_name = out
        .file_name()
        .with_context(|| format!("{} is not a file name", out.display()))?;
    let temp = dir.join(format!(
        ".{}.merge-{}.tmp",
        file_name.to_string_lossy(),
        std::process::id()
    ));
    let result = write(inputs, &temp, out).and_then(|report| {
        if overwrite {
            std::fs::rename(&temp, out)
                .with_context(|| format!("cannot move the merge into {}", out.display()))?;
        } else {
            // A hard link fails if OUT appeared meanwhile: never overwrite by accident.
            std::fs::hard_link(&temp, out)
                .with_context(|| format!("cannot create {}", out.display()))?;
            std::fs::remove_file(&temp)?;
        }
        Ok(report)
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result
}

fn write(inputs: &[(PathBuf, Recorded)], temp: &Path, out: &Path) -> anyhow::Result<MergeReport> {
    let file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(temp)
        .with_context(|| format!("cannot create {}", temp.display()))?;
    let profile = inputs
        .iter()
        .map(|(_, r)| r.profile.as_str())
        .find(|p| !p.is_empty())
        .unwrap_or_default()
        .to_owned();
    let mut writer = WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .compression_threads(0)
        .profile(profile)
        .library(format!("wheelhouse {} merge", env!("CARGO_PKG_VERSION")))
        .create(BufWriter::new(file))?;

    // Schemas by content, channels by (topic, schema, encoding).
    let mut schemas: HashMap<(&str, &str, &[u8]), u16> = HashMap::new();
    let mut channels: HashMap<(&str, u16, &str), u16> = HashMap::new();
    // (input, recorded channel id) to the output's channel id.
    let mut channel_map: HashMap<(usize, u16), u16> = HashMap::new();
    for (i, (_, rec)) in inputs.iter().enumerate() {
        let mut schema_map: HashMap<u16, u16> = HashMap::new();
        for s in &rec.schemas {
            let key = (s.name.as_str(), s.encoding.as_str(), s.data.as_slice());
            let id = match schemas.get(&key) {
                Some(&id) => id,
                None => {
                    let id = writer.add_schema(&s.name, &s.encoding, &s.data)?;
                    schemas.insert(key, id);
                    id
                }
            };
            schema_map.insert(s.id, id);
        }
        for c in rec.channels.values() {
            // Schema id 0 is "no schema" in MCAP.
            let schema = schema_map.get(&c.schema_id).copied().unwrap_or(0);
            let key = (c.topic.as_str(), schema, c.message_encoding.as_str());
            let id = match channels.get(&key) {
                Some(&id) => id,
                None => {
                    let id =
                        writer.add_channel(schema, &c.topic, &c.message_encoding, &c.metadata)?;
                    channels.insert(key, id);
                    id
                }
            };
            channel_map.insert((i, c.id), id);
        }
    }

    let mut names = UniqueNames::default();
    names.take(MERGE_METADATA);
    let mut attachment_names = UniqueNames::default();
    let mut merged_inputs = Vec::new();
    let mut merge_record = BTreeMap::new();
    merge_record.insert("inputs".to_owned(), inputs.len().to_string());
    let mut attachments = 0;
    for (i, (path, rec)) in inputs.iter().enumerate() {
        let mut written_names = Vec::new();
        for m in &rec.metadata {
            let name = names.take(&m.name);
            writer.write_metadata(&Metadata {
                name: name.clone(),
                metadata: m.metadata.clone(),
            })?;
            written_names.push(name);
        }
        for a in &rec.attachments {
            writer.attach(&Attachment {
                log_time: a.log_time,
                create_time: a.create_time,
                name: attachment_names.take(&a.name),
                media_type: a.media_type.clone(),
                data: std::borrow::Cow::Borrowed(&a.data),
            })?;
            attachments += 1;
        }
        let n = i + 1;
        merge_record.insert(format!("input.{n}.path"), path.display().to_string());
        merge_record.insert(format!("input.{n}.library"), rec.library.clone());
        merge_record.insert(
            format!("input.{n}.messages"),
            rec.messages.len().to_string(),
        );
        merge_record.insert(format!("input.{n}.complete"), rec.complete.to_string());
        if let Some((offset, why)) = rec.damage.as_ref().filter(|_| !rec.complete) {
            merge_record.insert(
                format!("input.{n}.damage"),
                format!("read up to byte {offset}: {why}"),
            );
        }
        merge_record.insert(
            format!("input.{n}.metadata"),
            serde_json::to_string(&written_names)?,
        );
        merged_inputs.push(MergedInput {
            path: path.clone(),
            messages: rec.messages.len() as u64,
            complete: rec.complete,
            damage: rec.damage.clone().filter(|_| !rec.complete),
            metadata: written_names,
        });
    }
    writer.write_metadata(&Metadata {
        name: MERGE_METADATA.to_owned(),
        metadata: merge_record,
    })?;

    // One timeline: by log time, ties in input order and then file order (a stable sort).
    let mut order: Vec<(u64, usize, usize)> = inputs
        .iter()
        .enumerate()
        .flat_map(|(i, (_, rec))| {
            rec.messages
                .iter()
                .enumerate()
                .map(move |(k, m)| (m.log_time, i, k))
        })
        .collect();
    order.sort_by_key(|&(t, _, _)| t);
    let mut messages = 0;
    for &(_, i, k) in &order {
        let m = &inputs[i].1.messages[k];
        let Some(&channel_id) = channel_map.get(&(i, m.channel_id)) else {
            continue;
        };
        copy::copy_message(&mut writer, channel_id, m)?;
        messages += 1;
    }
    copy::finish(writer)?;
    Ok(MergeReport {
        output: out.to_owned(),
        messages,
        channels: channels.len(),
        schemas: schemas.len(),
        metadata: merged_inputs
            .iter()
            .map(|i| i.metadata.len())
            .sum::<usize>()
            + 1,
        attachments,
        start_ns: order.first().map(|o| o.0),
        end_ns: order.last().map(|o| o.0),
        inputs: merged_inputs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repeated_names_get_a_suffix() {
        let mut names = UniqueNames::default();
        assert_eq!(names.take("a"), "a");
        assert_eq!(names.take("a"), "a#2");
        assert_eq!(names.take("b"), "b");
        assert_eq!(names.take("a"), "a#3");
        // An input already holding "c#2" does not collide with a renamed "c".
        assert_eq!(names.take("c#2"), "c#2");
        assert_eq!(names.take("c"), "c");
        assert_eq!(names.take("c"), "c#3");
    }
}
