//! This process's own [`ShipDirectory`]: kept in step with the frames by the publishing
//! task, put on `{prefix}/directory/{process}` when it changes, and given to a get by a
//! queryable on the same key.
//!
//! Checking a frame costs one comparison of ids a ship (the frame's order is stable), so
//! a fleet whose ships stay the same pays no more than that; only a change (ships added
//! or removed, which the frame's `removed` alone would miss when a frame was refused)
//! builds a new list.

use std::collections::HashSet;
use std::sync::{Arc, RwLock};
use std::time::{SystemTime, UNIX_EPOCH};

use client_proto::{ShipDirectory, ShipState};
use zenoh::bytes::Encoding;
use zenoh::key_expr::KeyExpr;
use zenoh::query::Query;
use zenoh::Wait;

/// What a new list changed.
#[derive(Debug, Default, PartialEq)]
pub struct Change {
    pub added: Vec<String>,
    pub removed: Vec<String>,
}

pub struct OwnList {
    list: ShipDirectory,
    /// The latest list's JSON, which the queryable answers with.
    json: Arc<RwLock<Arc<Vec<u8>>>>,
}

impl OwnList {
    /// An empty list, versioned from now (a restarted process's lists win).
    pub fn new(process: &str) -> Self {
        let start_us = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_micros() as u64);
        let list = ShipDirectory {
            process: process.to_owned(),
            version: start_us,
            ships: Vec::new(),
        };
        let json = Arc::new(RwLock::new(Arc::new(
            serde_json::to_vec(&list).expect("lists serialise"),
        )));
        OwnList { list, json }
    }

    pub fn list(&self) -> &ShipDirectory {
        &self.list
    }

    /// The latest list's JSON.
    pub fn json(&self) -> Arc<Vec<u8>> {
        self.json.read().expect("list lock").clone()
    }

    /// Makes the list the ships of `states`, if it is not already; returns what changed
    /// (`None`: nothing, and no new list).
    pub fn update(&mut self, states: &[ShipState]) -> Option<Change> {
        let same = states.len() == self.list.ships.len()
            && states
                .iter()
                .zip(&self.list.ships)
                .all(|(state, id)| state.id == *id);
        if same {
            return None;
        }
        let old: HashSet<&str> = self.list.ships.iter().map(String::as_str).collect();
        let new: HashSet<&str> = states.iter().map(|s| s.id.as_str()).collect();
        let change = Change {
            added: states
                .iter()
                .filter(|s| !old.contains(s.id.as_str()))
                .map(|s| s.id.clone())
                .collect(),
            removed: self
                .list
                .ships
                .iter()
                .filter(|id| !new.contains(id.as_str()))
                .cloned()
                .collect(),
        };
        self.set(states.iter().map(|s| s.id.clone()).collect());
        Some(change)
    }

    /// An empty list: the process is closing.
    pub fn clear(&mut self) {
        self.set(Vec::new());
    }

    fn set(&mut self, ships: Vec<String>) {
        self.list.version += 1;
        self.list.ships = ships;
        let json = Arc::new(serde_json::to_vec(&self.list).expect("lists serialise"));
        *self.json.write().expect("list lock") = json;
    }

    /// What the queryable on the process's directory key `key` answers with.
    pub fn answerer(&self, key: KeyExpr<'static>) -> ListAnswerer {
        ListAnswerer {
            key,
            json: self.json.clone(),
        }
    }
}

/// Answers gets on `{prefix}/directory/{process}` with the latest list.
pub struct ListAnswerer {
    /// The process's own key (a get may ask with a wildcard).
    key: KeyExpr<'static>,
    json: Arc<RwLock<Arc<Vec<u8>>>>,
}

impl ListAnswerer {
    pub fn on_query(&self, query: Query) {
        let json = self.json.read().expect("list lock").clone();
        let sent = query
            .reply(self.key.clone(), json.as_slice())
            .encoding(Encoding::APPLICATION_JSON)
            .wait();
        if let Err(e) = sent {
            tracing::warn!("cannot answer a directory query: {e}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn states(ids: &[&str]) -> Vec<ShipState> {
        ids.iter().map(|id| ShipState::at_rest(id, "m")).collect()
    }

    fn answered(list: &OwnList) -> ShipDirectory {
        serde_json::from_slice(&list.json()).unwrap()
    }

    #[test]
    fn a_new_list_is_made_only_when_the_ships_change() {
        let mut list = OwnList::new("p1");
        let first = list.list().version;
        assert_eq!(answered(&list).ships, Vec::<String>::new());
        let change = list.update(&states(&["a", "b"])).unwrap();
        assert_eq!(change.added, ["a", "b"]);
        assert!(change.removed.is_empty());
        assert_eq!(list.list().version, first + 1);
        assert!(list.update(&states(&["a", "b"])).is_none());
        assert_eq!(list.list().version, first + 1);
        // A removal and an addition in one frame (or across a refused frame).
        let change = list.update(&states(&["a", "c"])).unwrap();
        assert_eq!(
            change,
            Change {
                added: vec!["c".into()],
                removed: vec!["b".into()],
            }
        );
        let now = answered(&list);
        assert_eq!(now.process, "p1");
        assert_eq!(now.version, first + 2);
        assert_eq!(now.ships, ["a", "c"]);
        list.clear();
        assert!(answered(&list).ships.is_empty());
        assert_eq!(answered(&list).version, first + 3);
    }
}
