//! The live recorder: a dedicated thread that writes the session's frames to its file.
//!
//! MCAP writing is synchronous and disks stall, so the file is written off the tick loop,
//! fed by a bounded queue the loop never waits on. A disk error ends the recording but not
//! the thread: it keeps draining frames (counting them) so the loop sees a healthy sink and
//! the session goes on. Between frames the thread still flushes on time, so a paused
//! session's last chunk reaches the disk too. With a directory cap the thread also keeps
//! the record directory under it (see [`super::retention`]), at start and every
//! [`RETENTION_PERIOD`], off the tick loop like everything else on the disk.
//!
//! Rolling: once the MCAP writer keeps `roll_index_bytes` of chunk indexes, the file is
//! finished (summary, indexes) and the session goes on in a new one, `{first}.part0002.mcap`
//! and so on beside the first `{first}.mcap`, so the names sort in time order. Each file starts with the session's
//! metadata (and the scenario, a `wheelhouse.continues` record naming the file before, and
//! the environment in force), so each opens alone in Foxglove.

use std::sync::mpsc::{sync_channel, Receiver, RecvTimeoutError};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{anyhow, Context};

use super::file::{create_part, create_unique};
use super::handle::RecorderHandle;
use super::recording::{RecorderReport, Recording};
use super::retention::enforce_cap;
use super::scenario::Scenario;
use super::session::SessionInfo;
use super::sink::RecorderSink;
use super::status::{RecorderState, SharedStatus};
use super::RecorderSettings;
use crate::sim::frame::{FrameSink, TickFrame};
use crate::stages::{self, Stage};

/// Frames the recorder may fall behind by before the loop's offers are refused.
pub const FRAME_QUEUE: usize = 32;

/// How often the record directory's size is checked against its cap while recording.
pub const RETENTION_PERIOD: Duration = Duration::from_secs(10);

/// Starts recording the session into a new file in `settings.dir`.
pub fn start(
    settings: &RecorderSettings,
    info: SessionInfo,
) -> anyhow::Result<(Box<dyn FrameSink>, RecorderHandle)> {
    start_with(settings, info, None)
}

/// [`start`], recording the scenario the session was started from too.
pub fn start_with(
    settings: &RecorderSettings,
    info: SessionInfo,
    scenario: Option<&Scenario>,
) -> anyhow::Result<(Box<dyn FrameSink>, RecorderHandle)> {
    start_with_cap(settings, info, scenario, None)
}

/// [`start_with`], keeping the record directory under `dir_max_bytes` (oldest
/// recordings removed first; `None`: no cap).
pub fn start_with_cap(
    settings: &RecorderSettings,
    info: SessionInfo,
    scenario: Option<&Scenario>,
    dir_max_bytes: Option<u64>,
) -> anyhow::Result<(Box<dyn FrameSink>, RecorderHandle)> {
    let (file, path) = create_unique(&settings.dir, info.started_unix_ns)
        .with_context(|| format!("cannot create a recording in {}", settings.dir.display()))?;
    let created = Recording::from_file(file, path.clone(), settings, &info).and_then(|mut r| {
        if let Some(scenario) = scenario {
            r.write_scenario(scenario)?;
        }
        Ok(r)
    });
    let recording = match created {
        Ok(recording) => recording,
        Err(e) => {
            // Nothing useful is in it; a stray empty file would look like a recording.
            let _ = std::fs::remove_file(&path);
            return Err(e);
        }
    };
    let (frames, queue) = sync_channel(FRAME_QUEUE);
    let status = Arc::new(SharedStatus::new(path.clone()));
    let poll = Duration::from_secs_f64(settings.flush_interval_s.clamp(0.01, 60.0));
    let thread_status = status.clone();
    let roll = Roll {
        settings: settings.clone(),
        info,
        scenario: scenario.cloned(),
        part: 1,
    };
    let thread = std::thread::Builder::new()
        .name("recorder".into())
        .spawn(move || run(recording, queue, &thread_status, poll, dir_max_bytes, roll))
        .context("cannot start the recorder thread")?;
    tracing::info!(path = %path.display(), "recording");
    let sink = RecorderSink::new(frames, status.clone());
    Ok((Box::new(sink), RecorderHandle::new(path, status, thread)))
}

/// What the thread needs to start the session's next file.
struct Roll {
    settings: RecorderSettings,
    info: SessionInfo,
    scenario: Option<Scenario>,
    /// The number of the file being written, from 1.
    part: u32,
}

impl Roll {
    fn due(&self, recording: &Recording) -> bool {
        self.settings.roll_index_bytes > 0
            && recording.index_bytes() >= self.settings.roll_index_bytes
    }

    /// Finishes `recording` and starts the next file.
    fn next(&mut self, recording: Recording, status: &SharedStatus) -> anyhow::Result<Recording> {
        let previous = recording.path().to_owned();
        let report = recording.finish()?;
        self.part += 1;
        let (file, path) = create_part(&previous, self.part)?;
        let mut next = Recording::from_file(file, path.clone(), &self.settings, &self.info)?;
        next.write_continuation(&previous, self.part)?;
        if let Some(scenario) = &self.scenario {
            next.write_scenario(scenario)?;
        }
        tracing::info!(
            previous = %previous.display(),
            messages = report.messages,
            path = %path.display(),
            "recording rolled to a new file"
        );
        status.update(|s| {
            s.path = path;
            s.files += 1;
        });
        Ok(next)
    }
}

fn run(
    recording: Recording,
    queue: Receiver<Arc<TickFrame>>,
    status: &SharedStatus,
    poll: Duration,
    dir_max_bytes: Option<u64>,
    mut roll: Roll,
) -> anyhow::Result<RecorderReport> {
    let mut recording = Some(recording);
    let mut next_retention = Instant::now();
    loop {
        if let (Some(cap), Some(rec)) = (dir_max_bytes, recording.as_ref()) {
            if Instant::now() >= next_retention {
                next_retention = Instant::now() + RETENTION_PERIOD;
                let path = rec.path().to_owned();
                let dir = path.parent().unwrap_or(std::path::Path::new("."));
                let report = enforce_cap(dir, cap, Some(&path));
                status.update(|s| s.recordings_removed += report.removed.len() as u64);
            }
        }
        match queue.recv_timeout(poll) {
            Ok(frame) => {
                if let Some(rec) = recording.as_mut() {
                    let start = Instant::now();
                    let serialised = frame.serialise_spent();
                    let written = rec.write_frame(&frame);
                    // The states' JSON it made is the serialise stage's.
                    let made = frame.serialise_spent().saturating_sub(serialised);
                    stages::add(Stage::Mcap, start.elapsed().saturating_sub(made));
                    match written {
                        Ok(()) => status.update(|s| {
                            s.messages_written = rec.messages_written();
                            s.bytes_written = rec.bytes_written();
                            s.frames_written += 1;
                        }),
                        Err(e) => recording = fail(recording, status, e),
                    }
                } else {
                    status.update(|s| s.frames_unwritten += 1);
                }
                if frame.last {
                    break;
                }
                if let Some(rec) = recording.take_if(|rec| roll.due(rec)) {
                    match roll.next(rec, status) {
                        Ok(next) => recording = Some(next),
                        Err(e) => recording = fail(None, status, e),
                    }
                }
            }
            Err(RecvTimeoutError::Timeout) => {
                if let Some(rec) = recording.as_mut() {
                    match rec.flush_if_due() {
                        Ok(_) => status.update(|s| s.bytes_written = rec.bytes_written()),
                        Err(e) => recording = fail(recording, status, e),
                    }
                }
            }
            Err(RecvTimeoutError::Disconnected) => break,
        }
    }
    let Some(recording) = recording else {
        let error = status.snapshot().last_error.unwrap_or_default();
        return Err(anyhow!("the recording failed: {error}"));
    };
    match recording.finish() {
        Ok(report) => {
            status.update(|s| {
                s.state = RecorderState::Finished;
                s.messages_written = report.messages;
                s.bytes_written = report.bytes;
            });
            tracing::info!(
                path = %report.path.display(),
                messages = report.messages,
                bytes = report.bytes,
                "recording finished"
            );
            Ok(report)
        }
        Err(e) => {
            fail(None, status, anyhow!("{e:#}"));
            Err(e.context("cannot finish the recording"))
        }
    }
}

/// Records the failure and gives up the recording. Dropping it lets the MCAP writer try
/// to close the file as it stands, without caring whether that works.
fn fail(
    recording: Option<Recording>,
    status: &SharedStatus,
    error: anyhow::Error,
) -> Option<Recording> {
    let path = status.snapshot().path;
    tracing::error!(path = %path.display(), "recording failed, frames are no longer recorded: {error:#}");
    status.update(|s| {
        s.state = RecorderState::Failed;
        s.last_error = Some(format!("{error:#}"));
    });
    drop(recording);
    None
}
