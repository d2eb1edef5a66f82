//! The record directory's size cap: the oldest recordings are removed first.
//!
//! One file per run adds up, and a full disk would end the next recording (and maybe
//! more than that), so the recorder keeps the directory under `[limits]
//! record_dir_max_mb`: at start and every so often while recording it adds up the
//! recordings' sizes and removes the oldest (by the start time in their name, then
//! their modification time) until the total fits. Only files named like recordings
//! (`wheelhouse-*.mcap`) are counted or touched, the file being written never is, and
//! every removal is logged with its name and size: an operator must be able to tell
//! where a recording went.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// What one pass did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RetentionReport {
    /// The files removed, oldest first, with their sizes.
    pub removed: Vec<(PathBuf, u64)>,
    /// The recordings' total size after the pass (the current one included).
    pub total_bytes: u64,
    /// Files that could not be removed, with why.
    pub errors: Vec<(PathBuf, String)>,
}

fn is_recording(path: &Path) -> bool {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    name.starts_with("wheelhouse-") && name.ends_with(".mcap") && path.is_file()
}

/// Removes the oldest recordings in `dir` until their total is at most `max_bytes`,
/// never touching `current` (the recording being written).
pub fn enforce_cap(dir: &Path, max_bytes: u64, current: Option<&Path>) -> RetentionReport {
    let mut report = RetentionReport::default();
    let Ok(entries) = std::fs::read_dir(dir) else {
        // A directory that is gone is the recorder's problem to report, not this pass's.
        return report;
    };
    let mut files: Vec<(PathBuf, u64, SystemTime)> = entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| is_recording(p))
        .filter_map(|p| {
            let meta = std::fs::metadata(&p).ok()?;
            let modified = meta.modified().unwrap_or(SystemTime::UNIX_EPOCH);
            Some((p, meta.len(), modified))
        })
        .collect();
    report.total_bytes = files.iter().map(|f| f.1).sum();
    // The name holds the UTC start (YYYYMMDD-HHMMSS): oldest first, ties by mtime.
    files.sort_by(|a, b| a.0.file_name().cmp(&b.0.file_name()).then(a.2.cmp(&b.2)));
    for (path, len, _) in files {
        if report.total_bytes <= max_bytes {
            break;
        }
        if current.is_some_and(|c| c == path) {
            continue;
        }
        match std::fs::remove_file(&path) {
            Ok(()) => {
                report.total_bytes -= len;
                tracing::warn!(
                    path = %path.display(),
                    bytes = len,
                    cap_bytes = max_bytes,
                    "removed the oldest recording to keep the record directory under its cap \
                     (limits.record_dir_max_mb)"
                );
                report.removed.push((path, len));
            }
            Err(e) => {
                tracing::error!(path = %path.display(), "cannot remove an old recording: {e}");
                report.errors.push((path, e.to_string()));
            }
        }
    }
    if report.total_bytes > max_bytes && report.errors.is_empty() {
        tracing::warn!(
            total_bytes = report.total_bytes,
            cap_bytes = max_bytes,
            "the current recording alone is over the record directory's cap"
        );
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch() -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "wheelhouse-retention-{}-{:?}",
            std::process::id(),
            std::time::SystemTime::now()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn the_oldest_go_first_and_the_current_one_stays() {
        let dir = scratch();
        let write = |name: &str, len: usize| {
            let p = dir.join(name);
            std::fs::write(&p, vec![0u8; len]).unwrap();
            p
        };
        let old = write("wheelhouse-20260101-000000.mcap", 400);
        let mid = write("wheelhouse-20260102-000000.mcap", 400);
        let new = write("wheelhouse-20260103-000000.mcap", 400);
        let current = write("wheelhouse-20260104-000000.mcap", 400);
        let other = write("notes.txt", 10_000);
        let report = enforce_cap(&dir, 1000, Some(&current));
        assert_eq!(report.removed, vec![(old.clone(), 400), (mid.clone(), 400)]);
        assert_eq!(report.total_bytes, 800);
        assert!(!old.exists() && !mid.exists() && new.exists() && current.exists());
        assert!(other.exists(), "only recordings are touched");
        // Under the cap: nothing more goes.
        assert!(enforce_cap(&dir, 1000, Some(&current)).removed.is_empty());
        // The current file is never removed, even alone over the cap.
        let report = enforce_cap(&dir, 10, Some(&current));
        assert_eq!(report.removed, vec![(new.clone(), 400)]);
        assert!(current.exists());
        assert!(enforce_cap(&dir.join("gone"), 10, None).removed.is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
