//! The server's handle on a running recorder: where it writes, how it is doing, and the
//! final report once the file is closed.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::thread::JoinHandle;

use anyhow::anyhow;

use super::recording::RecorderReport;
use super::status::{RecorderStatus, SharedStatus};

pub struct RecorderHandle {
    path: PathBuf,
    status: Arc<SharedStatus>,
    thread: JoinHandle<anyhow::Result<RecorderReport>>,
}

impl RecorderHandle {
    pub(super) fn new(
        path: PathBuf,
        status: Arc<SharedStatus>,
        thread: JoinHandle<anyhow::Result<RecorderReport>>,
    ) -> Self {
        RecorderHandle {
            path,
            status,
            thread,
        }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn status(&self) -> RecorderStatus {
        self.status.snapshot()
    }

    /// Waits for the recorder to close its file: after the frame marked `last`, or once
    /// the sink is dropped. An error if the recording failed at any point.
    pub fn join(self) -> anyhow::Result<RecorderReport> {
        self.thread
            .join()
            .map_err(|_| anyhow!("the recorder thread panicked"))?
    }
}
