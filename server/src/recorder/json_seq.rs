//! Serialising an iterator as a JSON array without collecting it first.
//!
//! The fleet messages select some of a frame's states by index; building a `Vec` of them
//! every tick would allocate for nothing.

use std::cell::Cell;

use serde::{Serialize, Serializer};

/// An iterator serialised as a sequence; it can be serialised once.
pub struct Seq<I>(Cell<Option<I>>);

impl<I> Seq<I> {
    pub fn new(items: I) -> Self {
        Seq(Cell::new(Some(items)))
    }
}

impl<I> Serialize for Seq<I>
where
    I: Iterator,
    I::Item: Serialize,
{
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let items = self
            .0
            .take()
            .ok_or_else(|| serde::ser::Error::custom("a Seq serialises once"))?;
        serializer.collect_seq(items)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serialises_the_items() {
        let seq = Seq::new([1, 2, 3].iter().map(|x| x * 2));
        assert_eq!(serde_json::to_string(&seq).unwrap(), "[2,4,6]");
        assert!(serde_json::to_string(&seq).is_err());
    }
}
