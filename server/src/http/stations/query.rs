//! The query of `GET /api/v1/stream`: `ships=ID,ID`, `hz`, `summary`, checked before
//! the stream opens so that a bad value is a 422 naming its key, not a silent default.

use std::collections::BTreeSet;

use crate::error::ApiError;

/// What a client asked the stream for.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamQuery {
    /// The ships whose states and events it wants; `None`: all.
    pub ships: Option<BTreeSet<String>>,
    /// `state` events per second.
    pub hz: f64,
    /// Also (or, without `ships`, instead of states) the fleet summary at ≤ 1 Hz.
    pub summary: bool,
}

/// `state` events per second when `hz` is not given.
pub const DEFAULT_HZ: f64 = 5.0;

fn invalid(field: &str, message: String) -> ApiError {
    ApiError::new(422, "out_of_range", message, Some(field))
}

/// `%XX` escapes and `+` decoded; `None` if an escape is broken or not UTF-8.
fn percent_decode(s: &str) -> Option<String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'%' => {
                let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
                out.push(u8::from_str_radix(hex, 16).ok()?);
                i += 3;
            }
            b'+' => {
                out.push(b' ');
                i += 1;
            }
            b => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8(out).ok()
}

impl StreamQuery {
    /// Parses the raw query; `max_hz` is the tick rate (no state is newer than a tick).
    pub fn parse(raw: Option<&str>, max_hz: f64) -> Result<StreamQuery, ApiError> {
        let mut q = StreamQuery {
            ships: None,
            hz: DEFAULT_HZ.min(max_hz),
            summary: false,
        };
        let mut seen = BTreeSet::new();
        for pair in raw.unwrap_or("").split('&').filter(|p| !p.is_empty()) {
            let (key, value) = pair.split_once('=').unwrap_or((pair, ""));
            let key = percent_decode(key).unwrap_or_else(|| key.to_owned());
            let Some(value) = percent_decode(value) else {
                return Err(invalid(
                    &key,
                    format!("{key}: the value is not valid percent-encoded UTF-8"),
                ));
            };
            if !seen.insert(key.clone()) {
                return Err(invalid(&key, format!("{key} is given twice")));
            }
            match key.as_str() {
                "ships" => {
                    let mut ids = BTreeSet::new();
                    for id in value.split(',').map(str::trim).filter(|s| !s.is_empty()) {
                        if !client_proto::is_valid_ship_id(id) {
                            return Err(invalid(
                                "ships",
                                format!("ships: {id:?} is not a ship id ([A-Za-z0-9_-]{{1,64}})"),
                            ));
                        }
                        ids.insert(id.to_owned());
                    }
                    if ids.is_empty() {
                        return Err(invalid(
                            "ships",
                            "ships: give at least one id (omit the key for every ship)".into(),
                        ));
                    }
                    q.ships = Some(ids);
                }
                "hz" => {
                    let hz: f64 = value
                        .trim()
                        .parse()
                        .map_err(|_| invalid("hz", format!("hz: {value:?} is not a number")))?;
                    // A little slack so that `hz=10` on a 10 Hz session passes whatever
                    // the rounding of its period.
                    if !(hz.is_finite() && hz > 0.0 && hz <= max_hz * (1.0 + 1e-9)) {
                        return Err(invalid(
                            "hz",
                            format!("hz: must be above 0 and at most the tick rate, {max_hz} Hz"),
                        ));
                    }
                    q.hz = hz;
                }
                "summary" => {
                    q.summary = match value.as_str() {
                        "1" | "true" => true,
                        "0" | "false" => false,
                        _ => {
                            return Err(invalid(
                                "summary",
                                format!("summary: {value:?} must be 1 or 0"),
                            ))
                        }
                    }
                }
                _ => {
                    return Err(ApiError::new(
                        422,
                        "unknown_field",
                        format!(
                            "unknown query key {key:?}: the stream takes ships, hz and summary"
                        ),
                        Some(&key),
                    ))
                }
            }
        }
        Ok(q)
    }

    /// Whether ship `id` is one the client asked for.
    pub fn wants(&self, id: &str) -> bool {
        self.ships.as_ref().is_none_or(|s| s.contains(id))
    }

    /// Whether the stream sends `state` events (not with a bare `summary=1`).
    pub fn sends_states(&self) -> bool {
        !self.summary || self.ships.is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(e: ApiError) -> (u16, Option<String>) {
        (e.status, e.body.error.field)
    }

    #[test]
    fn defaults_and_values() {
        let q = StreamQuery::parse(None, 10.0).unwrap();
        assert_eq!((q.ships, q.hz, q.summary), (None, 5.0, false));
        assert_eq!(StreamQuery::parse(None, 2.0).unwrap().hz, 2.0);
        let q = StreamQuery::parse(Some("ships=a%2Cb,c&hz=10&summary=1"), 10.0).unwrap();
        let ids: Vec<_> = q.ships.clone().unwrap().into_iter().collect();
        assert_eq!(ids, ["a", "b", "c"]);
        assert_eq!(q.hz, 10.0);
        assert!(q.summary && q.sends_states() && q.wants("a") && !q.wants("d"));
        let q = StreamQuery::parse(Some("summary=1"), 10.0).unwrap();
        assert!(!q.sends_states() && q.wants("anything"));
    }

    #[test]
    fn bad_values_name_their_key() {
        let some = |f: &str| (422, Some(f.to_owned()));
        for (raw, key) in [
            ("hz=0", "hz"),
            ("hz=-1", "hz"),
            ("hz=11", "hz"),
            ("hz=fast", "hz"),
            ("hz=NaN", "hz"),
            ("hz=inf", "hz"),
            ("ships=", "ships"),
            ("ships=a%20b", "ships"),
            ("ships=a/b", "ships"),
            ("summary=yes", "summary"),
            ("hz=1&hz=2", "hz"),
            ("colour=red", "colour"),
            ("ships=%ZZ", "ships"),
        ] {
            let e = StreamQuery::parse(Some(raw), 10.0).unwrap_err();
            assert_eq!(field(e), some(key), "{raw}");
        }
    }
}
