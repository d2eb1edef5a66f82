//! The stations: the bridge console of each ship and the instructor console, served as
//! pages by the server itself, and the live data they read.
//!
//! - `assets`: the HTML, CSS and JavaScript modules compiled into the binary, with
//!   their content types, ETags and a same-origin Content-Security-Policy. No build step
//!   and nothing from another origin: a class needs only a browser.
//! - `stream`: `GET /api/v1/stream`, Server-Sent Events sampled from the latest frame,
//!   so that a slow browser gets the latest states and never slows the tick loop.
//! - `fleet`: `GET /api/v1/fleet`, the compact summary for large fleets.
//! - `hub`: what they share: the events as the tick loop hands them over, and the
//!   fleet summary built at most once a second.
//! - `query`: the stream's query, checked before it opens.
//!
//! The pages call the same JSON API as every other client, with the same tokens: a
//! station can do nothing a `curl` with its token could not.

mod assets;
mod fleet;
mod hub;
mod query;
mod stream;

use axum::routing::get;
use axum::Router;

use crate::http::ApiState;

pub use hub::StationsHub;

/// The pages and their assets (the API routes are in [`crate::http::routes`]).
pub fn pages() -> Router<ApiState> {
    Router::new()
        .route("/", get(assets::index))
        .route("/instructor", get(assets::instructor))
        .route("/bridge/{id}", get(assets::bridge))
        .route("/assets/{name}", get(assets::file))
}

pub use fleet::{get as fleet, info as stations_info};
pub use stream::stream;
