//! Writing recorded messages into a new MCAP file, for `recover` (one damaged input) and
//! `merge` (several inputs): both copy messages as they were recorded onto channels of
//! their own numbering, and both must leave a complete, durable file.

use std::fs::File;
use std::io::BufWriter;

use mcap::records::MessageHeader;

use super::read::RawMessage;

pub type FileWriter = mcap::Writer<BufWriter<File>>;

/// Writes `m`, exactly as recorded, on the output's channel `channel_id`.
pub fn copy_message(
    writer: &mut FileWriter,
    channel_id: u16,
    m: &RawMessage,
) -> mcap::McapResult<()> {
    let header = MessageHeader {
        channel_id,
        sequence: m.sequence,
        log_time: m.log_time,
        publish_time: m.publish_time,
    };
    writer.write_to_known_channel(&header, &m.data)
}

/// Writes the summary and the footer, and syncs the file to disk.
pub fn finish(mut writer: FileWriter) -> anyhow::Result<()> {
    writer.finish()?;
    let file = writer
        .into_inner()
        .into_inner()
        .map_err(|e| e.into_error())?;
    file.sync_all()?;
    Ok(())
}
