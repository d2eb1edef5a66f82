//! Which process of the session owns which ship, as the processes' lists say.
//!
//! Every process puts the list of the ships it simulates on `{prefix}/directory/{process}`
//! whenever it changes, and answers a get on it ([`ShipDirectory`]); a list is in force
//! while the process's liveliness token `{prefix}/processes/{process}` lives. Watching
//! both gives every process the same directory without a protocol of its own: a process
//! that dies takes its token with it, Zenoh tells every watcher, and its list is dropped.
//! The helm handlers ask the directory whether an order is someone else's to apply.
//!
//! One list per process replaces a liveliness token per ship: zenoh matches every token
//! declaration against the tokens already declared, which at 20 000 ships kept the
//! presence coming up for minutes and cost a core.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::sync::{Arc, RwLock};

use client_proto::ShipDirectory;

#[derive(Clone)]
pub struct Directory {
    process: Arc<str>,
    lists: Arc<RwLock<Lists>>,
}

#[derive(Default)]
struct Lists {
    /// Each process's latest list: its version and ships.
    by_process: HashMap<String, (u64, Vec<String>)>,
    /// The same, by ship.
    owners: HashMap<String, BTreeSet<String>>,
}

impl Lists {
    fn forget(&mut self, process: &str) {
        let Some((_, ships)) = self.by_process.remove(process) else {
            return;
        };
        for ship in ships {
            if let Some(set) = self.owners.get_mut(&ship) {
                set.remove(process);
                if set.is_empty() {
                    self.owners.remove(&ship);
                }
            }
        }
    }
}

impl Directory {
    pub fn new(process: &str) -> Self {
        Directory {
            process: process.into(),
            lists: Arc::default(),
        }
    }

    pub fn process(&self) -> &str {
        &self.process
    }

    /// A process's list, put or answered to a get. An older list than the one held (a
    /// reply overtaken by a put) is ignored; returns whether it was taken.
    pub fn on_list(&self, list: ShipDirectory) -> bool {
        let mut lists = self.lists.write().expect("directory lock");
        if let Some((version, _)) = lists.by_process.get(&list.process) {
            if *version >= list.version {
                return false;
            }
        }
        lists.forget(&list.process);
        for ship in &list.ships {
            lists
                .owners
                .entry(ship.clone())
                .or_default()
                .insert(list.process.clone());
        }
        lists
            .by_process
            .insert(list.process, (list.version, list.ships));
        true
    }

    /// A process's token vanished: its ships are no longer its.
    pub fn on_process_gone(&self, process: &str) {
        self.lists.write().expect("directory lock").forget(process);
    }

    /// Whether another process announces ship `id` and this one does not.
    pub fn owned_elsewhere(&self, id: &str) -> bool {
        let lists = self.lists.read().expect("directory lock");
        lists
            .owners
            .get(id)
            .is_some_and(|set| !set.contains(&*self.process))
    }

    /// The processes announcing ship `id`, in order.
    pub fn owners_of(&self, id: &str) -> Vec<String> {
        let lists = self.lists.read().expect("directory lock");
        lists
            .owners
            .get(id)
            .map(|set| set.iter().cloned().collect())
            .unwrap_or_default()
    }

    /// Every (ship, owner) pair, ordered by ship.
    pub fn entries(&self) -> Vec<(String, String)> {
        let lists = self.lists.read().expect("directory lock");
        let ordered: BTreeMap<&String, &BTreeSet<String>> = lists.owners.iter().collect();
        ordered
            .into_iter()
            .flat_map(|(ship, set)| set.iter().map(move |p| (ship.clone(), p.clone())))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn list(process: &str, version: u64, ships: &[&str]) -> ShipDirectory {
        ShipDirectory {
            process: process.into(),
            version,
            ships: ships.iter().map(|s| (*s).to_owned()).collect(),
        }
    }

    #[test]
    fn the_latest_list_of_each_live_process_says_who_owns_a_ship() {
        let directory = Directory::new("p1");
        assert!(directory.on_list(list("p1", 10, &["a", "b"])));
        assert!(directory.on_list(list("p2", 5, &["c", "b"])));
        assert!(!directory.owned_elsewhere("a"));
        assert!(!directory.owned_elsewhere("b"), "p1 has it too");
        assert!(directory.owned_elsewhere("c"));
        assert!(!directory.owned_elsewhere("d"));
        assert_eq!(directory.owners_of("b"), ["p1", "p2"]);
        // An older list (a get's reply overtaken by a put) changes nothing.
        assert!(!directory.on_list(list("p2", 4, &["z"])));
        assert!(!directory.on_list(list("p2", 5, &["z"])));
        assert_eq!(directory.owners_of("c"), ["p2"]);
        assert!(directory.owners_of("z").is_empty());
        // A newer one replaces the process's list whole.
        assert!(directory.on_list(list("p2", 6, &["d"])));
        assert!(!directory.owned_elsewhere("c"));
        assert_eq!(directory.owners_of("b"), ["p1"]);
        assert!(directory.owned_elsewhere("d"));
        assert_eq!(
            directory.entries(),
            [("a", "p1"), ("b", "p1"), ("d", "p2")].map(|(s, p)| (s.to_owned(), p.to_owned()))
        );
        // A process gone takes its ships with it; a restarted one starts afresh.
        directory.on_process_gone("p2");
        assert!(!directory.owned_elsewhere("d"));
        assert!(directory.owners_of("d").is_empty());
        assert!(directory.on_list(list("p2", 1, &["d"])));
        assert!(directory.owned_elsewhere("d"));
    }
}
