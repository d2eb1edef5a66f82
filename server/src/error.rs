//! The one error every request can end in, whichever transport brought it.
//!
//! A rejection carries the HTTP status and the JSON body `{"error":{"code","message",
//! "field"?}}` (client-proto's [`ErrorBody`]). HTTP returns it as is; Zenoh puts the body
//! on the reply or the ship's event key. It lives at the crate's root, not in `sim`, so
//! the access rules, the limits and the remote-ship client can reject a request without
//! depending on the tick loop.

use client_proto::ErrorBody;

/// A rejection: the HTTP status and the JSON body every transport returns.
#[derive(Debug, Clone, PartialEq)]
pub struct ApiError {
    pub status: u16,
    pub body: ErrorBody,
}

impl ApiError {
    /// The answer to a request for a ship the session does not have (404 `unknown_ship`),
    /// the same from every route and from the session itself.
    pub fn unknown_ship(id: &str) -> Self {
        ApiError::new(404, "unknown_ship", format!("no ship with id {id:?}"), None)
    }

    pub fn new(status: u16, code: &str, message: impl Into<String>, field: Option<&str>) -> Self {
        ApiError {
            status,
            body: ErrorBody::new(code, message, field),
        }
    }
}
