//! The key expressions of the Zenoh API, all under one configurable prefix.
//!
//! - `{prefix}/ships/{id}/state`: states, published every tick for the first
//!   `per_ship_state_keys` ships (a queryable gives the latest of every ship);
//! - `{prefix}/fleet/state`: the states of the ships beyond that, batched: each sample is
//!   `{"tick","sim_time_s","states":[ShipState...]}` (see `fleet.rs`);
//! - `{prefix}/fleet/frame`: every ship's state, binary, in frames of many ships (see
//!   `fleet_frames.rs`);
//! - `{prefix}/ships/{id}/helm`: helm orders (put, or get for an acknowledgement);
//! - `{prefix}/ships/{id}/events`: rejected orders and other ship events;
//! - `{prefix}/ships/{id}/cpa`: the ship's CPA/TCPA to every ship in range, each second
//!   (issue 21);
//! - `{prefix}/ships/{id}`: the liveliness token of a ship that exists, for the ships with
//!   a state key of their own;
//! - `{prefix}/directory/{process}`: the ships a process simulates (`ShipDirectory`, put
//!   on every change and answered to a get);
//! - `{prefix}/processes/{process}`: the liveliness token of a process of the session, and
//!   `{prefix}/processes/{process}/status` its `ProcessStatus`;
//! - `{prefix}/session/clock`: the session's clock (`GridAnchor` replies, `ScheduledClockChange` puts).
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

    /// `{prefix}/ships/{id}/cpa` (issue 21).
    pub fn cpa(&self, id: &str) -> String {
        format!("{}/ships/{id}/cpa", self.prefix)
    }

    /// The batched states of the ships without a state key of their own.
    pub fn fleet_state(&self) -> String {
        format!("{}/fleet/state", self.prefix)
    }

    /// Every ship's state, binary (`client_proto::fleet_frame`), for subscribers of the
    /// whole fleet.
    pub fn fleet_frame(&self) -> String {
        format!("{}/fleet/frame", self.prefix)
    }

    /// The session's environment (wind, gusts, current).
    pub fn environment(&self) -> String {
        format!("{}/environment", self.prefix)
    }

    /// Every per-ship state key: with [`fleet_state`](Self::fleet_state), what a monitor
    /// subscribes to (and what the latest-state queryable answers for every ship).
    pub fn all_states(&self) -> String {
        format!("{}/ships/*/state", self.prefix)
    }

    /// Every ship's helm: what one process's helm subscriber and queryable declare.
    pub fn all_helms(&self) -> String {
        format!("{}/ships/*/helm", self.prefix)
    }

    /// The list of ships process `process` simulates.
    pub fn directory(&self, process: &str) -> String {
        format!("{}/directory/{process}", self.prefix)
    }

    /// Every process's list of ships: what a watcher of the session's ships subscribes to
    /// and gets.
    pub fn all_directories(&self) -> String {
        format!("{}/directory/*", self.prefix)
    }

    /// The ship id in `{prefix}/ships/{id}/{leaf}`; `None` for any other key, a wildcard
    /// included (`*` is not a ship id character).
    pub fn ship_of<'k>(&self, key: &'k str, leaf: &str) -> Option<&'k str> {
        let id = key
            .strip_prefix(self.prefix.as_str())?
            .strip_prefix("/ships/")?
            .strip_suffix(leaf)?
            .strip_suffix('/')?;
        client_proto::is_valid_ship_id(id).then_some(id)
    }

    /// The session's clock: a queryable answering with each process's `GridAnchor`,
    /// and the `ScheduledClockChange`s processes put.
    pub fn session_clock(&self) -> String {
        format!("{}/session/clock", self.prefix)
    }

    /// The liveliness token of a process of the session (owner of ships or not).
    pub fn process(&self, process: &str) -> String {
        format!("{}/processes/{process}", self.prefix)
    }

    pub fn all_processes(&self) -> String {
        format!("{}/processes/*", self.prefix)
    }

    /// A process's `ProcessStatus`, put about once a second.
    pub fn process_status(&self, process: &str) -> String {
        format!("{}/processes/{process}/status", self.prefix)
    }

    /// The process of a process token's key.
    pub fn process_of<'k>(&self, key: &'k str) -> Option<&'k str> {
        let process = key
            .strip_prefix(self.prefix.as_str())?
            .strip_prefix("/processes/")?;
        client_proto::is_valid_ship_id(process).then_some(process)
    }

    /// The process of a directory key.
    pub fn directory_of<'k>(&self, key: &'k str) -> Option<&'k str> {
        let process = key
            .strip_prefix(self.prefix.as_str())?
            .strip_prefix("/directory/")?;
        client_proto::is_valid_ship_id(process).then_some(process)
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
        assert_eq!(keys.fleet_state(), "wheelhouse/fleet/state");
        // Not under `ships/`, so it is no sibling of the ships' liveliness tokens.
        let fleet = KeyExpr::try_from(keys.fleet_state()).unwrap();
        assert!(!fleet.intersects(&KeyExpr::try_from(keys.all_states()).unwrap()));
        let all = KeyExpr::try_from(keys.all_states()).unwrap();
        assert!(all.intersects(&KeyExpr::try_from(keys.state("b_2")).unwrap()));
        assert!(Keys::new("site/room-1").is_ok());
    }

    #[test]
    fn ship_ids_are_read_back_from_keys() {
        let keys = Keys::new("site/wh").unwrap();
        assert_eq!(keys.ship_of(&keys.helm("a-1"), "helm"), Some("a-1"));
        assert_eq!(keys.ship_of(&keys.state("b"), "state"), Some("b"));
        for other in [
            "site/wh/ships/*/helm",
            "site/wh/ships/**/helm",
            "site/wh/ships/a/b/helm",
            "site/wh/ships/a/state",
            "other/ships/a/helm",
            "site/wh/ships//helm",
        ] {
            assert_eq!(keys.ship_of(other, "helm"), None, "{other}");
        }
        assert_eq!(keys.directory_of(&keys.directory("p1")), Some("p1"));
        assert_eq!(keys.directory_of("site/wh/directory/*"), None);
        assert_eq!(keys.directory_of("site/wh/directory/p1/x"), None);
        assert_eq!(keys.process_of(&keys.process("p-2")), Some("p-2"));
        assert_eq!(keys.process_of(&keys.process_status("p-2")), None);
    }

    #[test]
    fn bad_prefixes_are_refused() {
        for bad in ["", "a/", "/a", "a//b", "a/*", "a/**", "a?b"] {
            assert!(Keys::new(bad).is_err(), "{bad:?}");
        }
    }
}
