//! The hasher of the checker's tables of names: names are short, and std's SipHash cost more
//! than the lookups themselves. foldhash's fast hasher (hashbrown's default) is several times
//! cheaper on short keys and is seeded per process, so a file of names crafted to collide
//! cannot turn the tables into lists (an unseeded hash such as rustc's Fx could be).

use std::collections::{HashMap, HashSet};

pub(super) type FastMap<K, V> = HashMap<K, V, foldhash::fast::RandomState>;
pub(super) type FastSet<K> = HashSet<K, foldhash::fast::RandomState>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_find_their_entries() {
        let mut m: FastMap<String, usize> = FastMap::default();
        for i in 0..10_000 {
            m.insert(format!("v{i}"), i);
        }
        assert!((0..10_000).all(|i| m.get(&format!("v{i}")) == Some(&i)));
        assert_eq!(m.get("v10000"), None);
        let s: FastSet<&str> = ["a", "a\0", "ab", "ba"].into_iter().collect();
        assert_eq!(s.len(), 4);
    }
}
