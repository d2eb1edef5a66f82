//! Decoding client JSON into request types, with one set of rules for every transport.
//!
//! HTTP bodies and Zenoh payloads go through [`decode_json`], so a malformed or mistyped
//! order gets the same error whichever way it came: 400 `malformed_json` for text that is
//! not JSON, 422 `invalid_field` (naming the field) for JSON of the wrong shape: a wrong
//! type, an unknown or missing field, a number that is not finite.

use serde::de::DeserializeOwned;

use super::messages::ApiError;

/// Parses `bytes` as a `T`, or says precisely what is wrong with them.
pub fn decode_json<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, ApiError> {
    // Syntax first: a body that is not JSON at all is a 400, not a 422.
    let value: serde_json::Value = serde_json::from_slice(bytes).map_err(|e| {
        ApiError::new(
            400,
            "malformed_json",
            format!("the body is not valid JSON: {e}"),
            None,
        )
    })?;
    if !value.is_object() {
        return Err(ApiError::new(
            422,
            "invalid_body",
            "the body must be a JSON object",
            None,
        ));
    }
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner().to_string();
        // A missing field is reported at its parent's path: name the field itself.
        let field = quoted_name(&inner)
            .filter(|_| inner.starts_with("unknown field") || inner.starts_with("missing field"))
            .map(|name| {
                if path == "." {
                    name
                } else if path == name || path.ends_with(&format!(".{name}")) {
                    path.clone()
                } else {
                    format!("{path}.{name}")
                }
            })
            .unwrap_or(path);
        ApiError::new(422, "invalid_field", inner, Some(field.as_str()))
    })
}

/// The first `` `name` `` in a serde error message.
fn quoted_name(message: &str) -> Option<String> {
    let start = message.find('`')? + 1;
    let len = message[start..].find('`')?;
    Some(message[start..start + len].to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;
    use client_proto::{CreateShip, HelmOrder};

    #[test]
    fn good_order() {
        let o: HelmOrder = decode_json(br#"{"rudder_deg": 10, "rps": 5.5}"#).unwrap();
        assert_eq!(o.rudder_deg, Some(10.0));
        assert_eq!(o.rps, Some(5.5));
    }

    #[test]
    fn not_json_is_400() {
        let e = decode_json::<HelmOrder>(b"{rudder").unwrap_err();
        assert_eq!(e.status, 400);
        assert_eq!(e.body.error.code, "malformed_json");
    }

    #[test]
    fn wrong_type_names_the_field() {
        let e = decode_json::<HelmOrder>(br#"{"rudder_deg": "hard"}"#).unwrap_err();
        assert_eq!(e.status, 422);
        assert_eq!(e.body.error.field.as_deref(), Some("rudder_deg"));
    }

    #[test]
    fn unknown_and_missing_fields_are_named() {
        let e = decode_json::<HelmOrder>(br#"{"rudder": 1}"#).unwrap_err();
        assert_eq!(e.body.error.field.as_deref(), Some("rudder"));
        let e = decode_json::<CreateShip>(br#"{"id": "a"}"#).unwrap_err();
        assert_eq!(e.body.error.field.as_deref(), Some("model"));
    }

    #[test]
    fn non_objects_are_refused() {
        assert_eq!(decode_json::<HelmOrder>(b"[1]").unwrap_err().status, 422);
        assert_eq!(decode_json::<HelmOrder>(b"1e999").unwrap_err().status, 400);
    }
}
