//! Recordings read back: replayed, re-simulated exactly, inspected and recovered.
//!
//! - [`stream`]: one linear pass over a file, whole or damaged, record by record in
//!   bounded memory (with a progress bar on a terminal): what every command reads with.
//! - `records`: the record types both readers hand out (re-exported by [`read`]).
//! - [`read`]: a whole file in memory (small files, the tests).
//! - `verify`: re-simulates the session from its recorded inputs and compares every
//!   state bit for bit.
//! - [`frames`], [`republish`]: the recording as tick frames, republished on Zenoh and
//!   the live Foxglove server at recorded pace.
//! - [`inspect`]: a summary and one ship's track as CSV.
//! - [`debrief`]: what a debrief asks of a recording (`inspect --summary`).
//! - [`layout`]: a Foxglove layout for a recording's ships.
//! - `recover`: a well-formed copy of a damaged file.
//! - `merge`: several recordings (the processes of one session) on one timeline.
//! - [`resume`]: the ships' last recorded states, for `serve --resume`.

mod copy;
pub mod debrief;
pub mod frames;
pub mod inspect;
pub mod layout;
pub mod merge;
pub mod read;
mod records;
pub mod recover;
pub mod republish;
pub mod resume;
pub mod stream;
pub mod verify;

pub use merge::{merge, MergeReport};
pub use read::Recorded;
pub use recover::{recover, RecoverReport};
pub use republish::{replay, ReplayOptions, ReplayReport};
pub use resume::ResumePlan;
pub use verify::{verify, Difference, VerifyReport};
