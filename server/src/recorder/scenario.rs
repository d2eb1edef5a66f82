//! What was simulated, in the recording itself: the `wheelhouse.scenario` metadata record
//! and the scenario (configuration) file as an attachment.
//!
//! The session metadata says how the session ran (grid, origin, models); this says what it
//! was set up to do: the configuration file as written, and the settings, initial ships and
//! environment actually in force after command-line overrides. Together with the models'
//! records a recording can be understood, and re-simulated, from the file alone.

use std::collections::BTreeMap;

use mcap::records::Metadata;
use mcap::Attachment;
use serde::{Deserialize, Serialize};

/// Name of the scenario metadata record.
pub const SCENARIO_METADATA: &str = "wheelhouse.scenario";
/// Media type of the scenario attachment.
pub const SCENARIO_MEDIA_TYPE: &str = "application/toml";

/// The scenario a session was started from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// Where it came from: the config file's path, or `<default config>`.
    pub source: String,
    /// The attachment's name (the file name, or `default.toml`).
    pub file_name: String,
    /// The configuration file's text.
    pub text: String,
    /// The effective `[session]` settings, as JSON.
    pub session: serde_json::Value,
    /// The initial ships (create requests), as JSON.
    pub ships: serde_json::Value,
}

impl Scenario {
    pub fn metadata(&self) -> Metadata {
        let entries = [
            ("source", self.source.clone()),
            ("attachment", self.file_name.clone()),
            ("session", self.session.to_string()),
            ("initial_ships", self.ships.to_string()),
        ];
        Metadata {
            name: SCENARIO_METADATA.into(),
            metadata: entries
                .map(|(k, v)| (k.to_owned(), v))
                .into_iter()
                .collect::<BTreeMap<_, _>>(),
        }
    }

    /// The file as an MCAP attachment, stamped with the session start.
    pub fn attachment(&self, started_unix_ns: u64) -> Attachment<'_> {
        Attachment {
            log_time: started_unix_ns,
            create_time: started_unix_ns,
            name: self.file_name.clone(),
            media_type: SCENARIO_MEDIA_TYPE.into(),
            data: std::borrow::Cow::Borrowed(self.text.as_bytes()),
        }
    }
}
