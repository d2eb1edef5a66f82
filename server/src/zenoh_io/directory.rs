//! Which process of the session owns which ship, as the owners' liveliness tokens say.
//!
//! Every process announces each ship it simulates with a token on
//! `{prefix}/owners/{ship}/{process}`. Watching those tokens (current ones included) gives
//! every process the same directory without any protocol of our own: a process that dies
//! takes its tokens with it, and Zenoh tells every watcher. The helm handlers ask it
//! whether an order is someone else's to apply.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::{Arc, RwLock};

use zenoh::sample::{Sample, SampleKind};

use super::keys::Keys;

#[derive(Clone)]
pub struct Directory {
    process: Arc<str>,
    keys: Keys,
    owners: Arc<RwLock<BTreeMap<String, BTreeSet<String>>>>,
}

impl Directory {
    pub fn new(process: &str, keys: Keys) -> Self {
        Directory {
            process: process.into(),
            keys,
            owners: Arc::default(),
        }
    }

    pub fn process(&self) -> &str {
        &self.process
    }

    /// A token appearing or vanishing.
    pub fn on_change(&self, sample: &Sample) {
        let Some((ship, process)) = self.keys.owner_of(sample.key_expr().as_str()) else {
            return;
        };
        let mut owners = self.owners.write().expect("directory lock");
        match sample.kind() {
            SampleKind::Put => {
                owners
                    .entry(ship.to_owned())
                    .or_default()
                    .insert(process.to_owned());
            }
            SampleKind::Delete => {
                if let Some(set) = owners.get_mut(ship) {
                    set.remove(process);
                    if set.is_empty() {
                        owners.remove(ship);
                    }
                }
            }
        }
    }

    /// Whether another process announces ship `id` and this one does not.
    pub fn owned_elsewhere(&self, id: &str) -> bool {
        let owners = self.owners.read().expect("directory lock");
        owners
            .get(id)
            .is_some_and(|set| !set.contains(&*self.process))
    }

    /// The processes announcing ship `id`.
    pub fn owners_of(&self, id: &str) -> Vec<String> {
        let owners = self.owners.read().expect("directory lock");
        owners
            .get(id)
            .map(|set| set.iter().cloned().collect())
            .unwrap_or_default()
    }

    /// Every (ship, owner) pair, ordered by ship.
    pub fn entries(&self) -> Vec<(String, String)> {
        let owners = self.owners.read().expect("directory lock");
        owners
            .iter()
            .flat_map(|(ship, set)| set.iter().map(move |p| (ship.clone(), p.clone())))
            .collect()
    }
}
