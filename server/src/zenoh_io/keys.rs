//! The key expressions of the Zenoh API, all under one configurable prefix.
//!
//! - `{prefix}/ships/{id}/state`: states (published every tick; a queryable gives the latest);
//! - `{prefix}/ships/{id}/helm`: helm orders (put, or get for an acknowledgement);
//! - `{prefix}/ships/{id}/events`: rejected orders and other ship events;
//! - `{prefix}/ships/{id}`: the liveliness token of a ship that exists.
//!
//! Ship ids are `[A-Za-z0-9_-]{1,64}`, so each is exactly one key chunk and `ships/*/state`
//! matches every ship.

use anyhow::{bail, Context};
use zenoh::key_expr::KeyExpr;

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Keys {
    prefix: String,
}

impl Keys {
    /// Validates `prefix`: one or more plain key chunks, no wildcards.
    pub fn new(prefix: &str) -> anyhow::Result<Self> {
        let key = KeyExpr::try_from(prefix)
            .map_err(anyhow::Error::from_boxed)
            .with_context(|| format!("zenoh key prefix {prefix:?}"))?;
        if key.is_wild() {
            bail!("zenoh key prefix {prefix:?} must not contain wildcards");
        }
        Ok(Keys {
            prefix: prefix.to_owned(),
        })
    }

    pub fn prefix(&self) -> &str {
        &self.prefix
    }

    pub fn ship(&self, id: &str) -> String {
        format!("{}/ships/{id}", self.prefix)
    }

    pub fn state(&self, id: &str) -> String {
        format!("{}/ships/{id}/state", self.prefix)
    }

    pub fn helm(&self, id: &str) -> String {
        format!("{}/ships/{id}/helm", self.prefix)
    }

    pub fn events(&self, id: &str) -> String {
        format!("{}/ships/{id}/events", self.prefix)
    }

    /// Every ship's states: what a monitor subscribes to.
    /// The session's environment (wind, gusts, current).
    pub fn environment(&self) -> String {
        format!("{}/environment", self.prefix)
    }

    pub fn all_states(&self) -> String {
        format!("{}/ships/*/state", self.prefix)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_under_the_prefix() {
        let keys = Keys::new("wheelhouse").unwrap();
        assert_eq!(keys.state("a-1"), "wheelhouse/ships/a-1/state");
        assert_eq!(keys.helm("a"), "wheelhouse/ships/a/helm");
        assert_eq!(keys.events("a"), "wheelhouse/ships/a/events");
        assert_eq!(keys.ship("a"), "wheelhouse/ships/a");
        let all = KeyExpr::try_from(keys.all_states()).unwrap();
        assert!(all.intersects(&KeyExpr::try_from(keys.state("b_2")).unwrap()));
        assert!(Keys::new("site/room-1").is_ok());
    }

    #[test]
    fn bad_prefixes_are_refused() {
        for bad in ["", "a/", "/a", "a//b", "a/*", "a/**", "a?b"] {
            assert!(Keys::new(bad).is_err(), "{bad:?}");
        }
    }
}
