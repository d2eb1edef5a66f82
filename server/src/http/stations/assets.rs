//! The stations' files, compiled into the binary, served with their content type, an
//! ETag (so a reload costs a 304) and a Content-Security-Policy that lets a page load
//! only what this server serves: no inline script, no other origin.

use std::sync::OnceLock;

use axum::extract::Path;
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};

use crate::error::ApiError;

/// Only this server's own origin, for everything; images may also be `data:` (the
/// canvas's exports), and no page may be framed by another.
pub const CONTENT_SECURITY_POLICY: &str = "default-src 'self'; script-src 'self'; \
     style-src 'self'; img-src 'self' data:; connect-src 'self'; object-src 'none'; \
     base-uri 'none'; form-action 'self'; frame-ancestors 'none'";

/// One embedded file.
pub struct Asset {
    pub name: &'static str,
    pub content_type: &'static str,
    pub bytes: &'static [u8],
}

macro_rules! asset {
    ($name:literal, $type:literal) => {
        Asset {
            name: $name,
            content_type: $type,
            bytes: include_bytes!(concat!("assets/", $name)),
        }
    };
}

/// Every file under `/assets/` and the three pages.
pub static ASSETS: &[Asset] = &[
    asset!("index.html", "text/html; charset=utf-8"),
    asset!("bridge.html", "text/html; charset=utf-8"),
    asset!("instructor.html", "text/html; charset=utf-8"),
    asset!("console.css", "text/css; charset=utf-8"),
    asset!("api.js", "text/javascript; charset=utf-8"),
    asset!("chart.js", "text/javascript; charset=utf-8"),
    asset!("format.js", "text/javascript; charset=utf-8"),
    asset!("start.js", "text/javascript; charset=utf-8"),
    asset!("bridge.js", "text/javascript; charset=utf-8"),
    asset!("instructor.js", "text/javascript; charset=utf-8"),
    asset!("favicon.svg", "image/svg+xml"),
];

/// A strong ETag per asset (FNV-1a of its bytes), computed once.
fn etag(index: usize) -> &'static str {
    static TAGS: OnceLock<Vec<String>> = OnceLock::new();
    &TAGS.get_or_init(|| {
        ASSETS
            .iter()
            .map(|a| {
                let hash = a.bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
                    (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3)
                });
                format!("\"{hash:016x}\"")
            })
            .collect()
    })[index]
}

/// For working on the pages: `WHEELHOUSE_STATIONS_DIR=server/src/http/stations/assets` serves
/// the files of that directory (by the same names, nothing else) instead of the compiled
/// ones, so an edit shows on reload without rebuilding the server.
const DEV_DIR_VAR: &str = "WHEELHOUSE_STATIONS_DIR";

fn from_dev_dir(name: &str) -> Option<Vec<u8>> {
    let dir = std::env::var_os(DEV_DIR_VAR)?;
    std::fs::read(std::path::Path::new(&dir).join(name)).ok()
}

/// The response for asset `name`: 304 when the client's copy is current.
pub fn serve(name: &str, headers: &HeaderMap) -> Response {
    let Some(index) = ASSETS.iter().position(|a| a.name == name) else {
        return ApiError::new(404, "not_found", format!("no asset {name:?}"), None).into_response();
    };
    let asset = &ASSETS[index];
    if let Some(bytes) = from_dev_dir(asset.name) {
        return (
            [
                (
                    header::CONTENT_TYPE,
                    HeaderValue::from_static(asset.content_type),
                ),
                (header::CACHE_CONTROL, HeaderValue::from_static("no-store")),
                (
                    header::CONTENT_SECURITY_POLICY,
                    HeaderValue::from_static(CONTENT_SECURITY_POLICY),
                ),
            ],
            bytes,
        )
            .into_response();
    }
    let tag = etag(index);
    let fresh = headers
        .get(header::IF_NONE_MATCH)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.split(',').any(|t| t.trim() == tag || t.trim() == "*"));
    let common = [
        (header::ETAG, HeaderValue::from_static(tag)),
        // Revalidate every time (a new server version must not be hidden by a cache);
        // with the ETag that is a 304 without a body.
        (header::CACHE_CONTROL, HeaderValue::from_static("no-cache")),
        (
            header::CONTENT_SECURITY_POLICY,
            HeaderValue::from_static(CONTENT_SECURITY_POLICY),
        ),
        (
            header::X_CONTENT_TYPE_OPTIONS,
            HeaderValue::from_static("nosniff"),
        ),
        (
            header::REFERRER_POLICY,
            HeaderValue::from_static("no-referrer"),
        ),
    ];
    if fresh {
        return (StatusCode::NOT_MODIFIED, common).into_response();
    }
    (
        common,
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static(asset.content_type),
        )],
        asset.bytes,
    )
        .into_response()
}

pub async fn index(headers: HeaderMap) -> Response {
    serve("index.html", &headers)
}

pub async fn instructor(headers: HeaderMap) -> Response {
    serve("instructor.html", &headers)
}

/// One page for every ship: the script reads the id from the address.
pub async fn bridge(Path(id): Path<String>, headers: HeaderMap) -> Response {
    if !client_proto::is_valid_ship_id(&id) {
        return ApiError::new(
            404,
            "unknown_ship",
            format!("{id:?} is not a ship id ([A-Za-z0-9_-]{{1,64}})"),
            None,
        )
        .into_response();
    }
    serve("bridge.html", &headers)
}

pub async fn file(Path(name): Path<String>, headers: HeaderMap) -> Response {
    // Pages are served at their own paths only.
    if name.ends_with(".html") {
        return ApiError::new(404, "not_found", format!("no asset {name:?}"), None).into_response();
    }
    serve(&name, &headers)
}

#[cfg(test)]
mod tests {
    use super::*;

    const JS: &str = "text/javascript; charset=utf-8";
    const CSS: &str = "text/css; charset=utf-8";
    const HTML: &str = "text/html; charset=utf-8";

    #[test]
    fn every_asset_is_typed_by_its_extension_and_tagged() {
        for (i, a) in ASSETS.iter().enumerate() {
            let want = match a.name.rsplit('.').next().unwrap() {
                "js" => JS,
                "css" => CSS,
                "html" => HTML,
                "svg" => "image/svg+xml",
                other => panic!("unexpected asset type {other}"),
            };
            assert_eq!(a.content_type, want, "{}", a.name);
            assert!(!a.bytes.is_empty(), "{}", a.name);
            assert_eq!(etag(i).len(), 18);
        }
    }

    #[test]
    fn pages_have_no_inline_script_or_style() {
        for a in ASSETS.iter().filter(|a| a.name.ends_with(".html")) {
            let text = std::str::from_utf8(a.bytes).unwrap();
            for (i, _) in text.match_indices("<script") {
                let tag = &text[i..i + text[i..].find('>').unwrap()];
                assert!(
                    tag.contains("src=\"/assets/"),
                    "{}: inline script {tag}",
                    a.name
                );
            }
            assert!(!text.contains("<style"), "{}: inline style", a.name);
            assert!(!text.contains(" style=\""), "{}: style attribute", a.name);
            assert!(!text.contains(" onclick="), "{}: inline handler", a.name);
            assert!(
                !text.contains("http://") && !text.contains("https://"),
                "{}",
                a.name
            );
        }
    }
}
