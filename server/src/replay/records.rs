//! The records of a recording as they were written: schemas, channels, messages and
//! attachments, and the decoded `/session/environment` change.
//!
//! Both the in-memory reader ([`super::read`]) and the streaming one ([`super::stream`])
//! hand these out, so they sit in a file of their own that depends on neither.

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::physics::EnvironmentSpec;

/// A schema as recorded.
#[derive(Debug, Clone)]
pub struct RawSchema {
    pub id: u16,
    pub name: String,
    pub encoding: String,
    pub data: Vec<u8>,
}

/// A channel as recorded, with its schema's name.
#[derive(Debug, Clone)]
pub struct RawChannel {
    pub id: u16,
    pub schema_id: u16,
    pub topic: String,
    pub message_encoding: String,
    pub metadata: BTreeMap<String, String>,
    pub schema_name: String,
}

/// A message as recorded.
#[derive(Debug, Clone)]
pub struct RawMessage {
    pub channel_id: u16,
    pub sequence: u32,
    pub log_time: u64,
    pub publish_time: u64,
    pub data: Vec<u8>,
}

/// An attachment as recorded.
#[derive(Debug, Clone)]
pub struct RawAttachment {
    pub log_time: u64,
    pub create_time: u64,
    pub name: String,
    pub media_type: String,
    pub data: Vec<u8>,
}

/// A `/session/environment` message.
#[derive(Debug, Clone, Deserialize)]
pub struct EnvironmentChange {
    pub tick: u64,
    pub sim_time_s: f64,
    pub environment: EnvironmentSpec,
}
