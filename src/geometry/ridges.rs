//! Matching the new facets of an incremental convex hull along their shared ridges.
//!
//! When a point replaces the facets it sees by the cone from the point to their horizon,
//! every new facet has one neighbour beyond the horizon (known) and, across each ridge
//! through the new point, one neighbour among the other new facets: the facet with the same
//! ridge. [`RidgeTable`] pairs them in one pass, an open-addressing hash table reused from
//! step to step (an entry belongs to the current step when it carries the step's stamp),
//! so a step costs a hash per ridge instead of a sort of all of them. Both the hull
//! ([`crate::geometry::hull`]) and the expanding polytope of the epsilon search
//! (`analysis::epsilon_search`) link their facets with it.
//!
//! A ridge is keyed by its vertex ids other than the new point's: an array ([`RidgeKey`]
//! for `[u32; K]`, padded with [`NO_VERTEX`]), or those ids packed into one `u64`
//! ([`packed_bits`]) when they fit, which makes hashing and comparing a key one operation
//! (the linking is most of a hull's time).

/// An unused vertex id: pads a ridge key shorter than `K`.
pub const NO_VERTEX: u32 = u32::MAX;

/// A ridge's key: equal for the two facets of a ridge, different for different ridges.
pub trait RidgeKey: Copy + PartialEq + Default {
    /// A hash of the key (the table takes the high bits of its product with a constant).
    fn hash(&self) -> u64;
}

impl<const K: usize> RidgeKey for [u32; K]
where
    [u32; K]: Default,
{
    #[inline]
    fn hash(&self) -> u64 {
        let mut hash: u64 = 0x9e37_79b9_7f4a_7c15;
        for &v in self.iter().take_while(|&&v| v != NO_VERTEX) {
            hash = (hash ^ v as u64).wrapping_mul(0x0100_0000_01b3);
        }
        hash
    }
}

impl RidgeKey for u64 {
    #[inline]
    fn hash(&self) -> u64 {
        *self ^ (*self >> 32)
    }
}

/// Bits per vertex id when `len` ids below `ids` are packed into a `u64` key, or `None`
/// when they do not fit (then the key is an array).
pub fn packed_bits(len: usize, ids: usize) -> Option<u32> {
    let bits = (64 / len.max(1)).min(32) as u32;
    ((ids as u64) <= (1u64 << bits)).then_some(bits)
}

/// The key of the vertex ids `parts` (one after the other) packed `bits` to an id (see
/// [`packed_bits`]): the reference the keys of [`pack_ids_but_each`] are tested against.
#[cfg(test)]
pub fn pack_ids(bits: u32, parts: &[&[u32]]) -> u64 {
    // Plain loops: a chained iterator over the parts compiled to several times the work.
    let mut key = 0u64;
    for part in parts {
        for &w in part.iter() {
            key = (key << bits) | w as u64;
        }
    }
    key
}

/// [`pack_ids`] of `ids` without the one at `skip`: the key of the ridge of a facet
/// opposite one of its vertices (the reference [`pack_ids_but_each`] is tested against).
#[cfg(test)]
pub fn pack_ids_but(bits: u32, ids: &[u32], skip: usize) -> u64 {
    let mut key = 0u64;
    for (j, &w) in ids.iter().enumerate() {
        if j != skip {
            key = (key << bits) | w as u64;
        }
    }
    key
}

/// [`pack_ids_but`] of `ids` for every `skip` at once (`keys[k]` without `ids[k]`), from
/// running prefixes and suffixes: linear in `ids.len()` instead of quadratic.
#[inline]
pub fn pack_ids_but_each(bits: u32, ids: &[u32], keys: &mut [u64]) {
    let m = ids.len();
    if m == 0 {
        return;
    }
    // Suffixes first, stored in `keys`: keys[k] = pack(ids[k + 1..]).
    let mut suffix = 0u64;
    let mut shift = 0u32;
    for k in (0..m).rev() {
        keys[k] = suffix;
        if k > 0 {
            suffix |= (ids[k] as u64) << shift;
            shift += bits;
        }
    }
    // Then each prefix pack(ids[..k]) above its suffix's m - 1 - k ids (no shift when the
    // suffix is empty; the prefix is empty for k = 0).
    let mut prefix = 0u64;
    for k in 0..m {
        if k > 0 {
            let low = bits * (m - 1 - k) as u32;
            keys[k] |= if low == 0 { prefix } else { prefix << low };
        }
        prefix = (prefix << bits) | ids[k] as u64;
    }
}

#[derive(Clone, Copy, Default)]
struct Entry<Key> {
    stamp: u32,
    key: Key,
    /// `NO_VERTEX` once the ridge has met its second facet.
    facet: u32,
    slot: u8,
}

/// The ridge keys of one step, each expected exactly twice.
pub struct RidgeTable<Key> {
    entries: Vec<Entry<Key>>,
    /// The step uses the first `mask + 1` entries (a power of two sized to its ridges, so
    /// that a small step after a large one stays in cache).
    mask: usize,
    stamp: u32,
}

/// A ridge key met a third time: the new facets do not form a closed cone (a degenerate
/// step).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ThirdFacetOnRidge;

impl<Key> Default for RidgeTable<Key> {
    fn default() -> Self {
        RidgeTable { entries: vec![], mask: 0, stamp: 0 }
    }
}

impl<Key: RidgeKey> RidgeTable<Key> {
    /// Starts a step that will insert at most `ridges` keys (half of them are matches).
    pub fn begin(&mut self, ridges: usize) {
        let want = (ridges * 2).next_power_of_two().max(16);
        if self.entries.len() < want {
            self.entries = vec![Entry { facet: NO_VERTEX, ..Default::default() }; want];
            self.stamp = 0;
        }
        self.mask = want - 1;
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            // The stamp wrapped: entries of an old step could carry it.
            self.entries.iter_mut().for_each(|e| e.stamp = 0);
            self.stamp = 1;
        }
    }

    /// Offers the ridge `key` (for an array, the ridge's vertex ids in increasing order,
    /// padded with [`NO_VERTEX`]) of `facet`, where it is the neighbour slot `slot`.
    /// Returns the facet and slot that offered the same key earlier in this step (`None`
    /// for the first offer); a third offer is an error. Call [`RidgeTable::begin`] first.
    #[inline]
    pub fn meet(&mut self, key: Key, facet: u32, slot: u8) -> Result<Option<(u32, u8)>, ThirdFacetOnRidge> {
        self.offer(key, facet, slot, true)
    }

    /// As [`RidgeTable::meet`], but a key offered `2 m` times is paired in the order of the
    /// offers (the first with the second, the third with the fourth, ...): a horizon that
    /// touches itself along a ridge, which the expanding polytope of the epsilon search
    /// tolerates (a curved set's support points can make it).
    #[inline]
    pub fn meet_in_pairs(&mut self, key: Key, facet: u32, slot: u8) -> Option<(u32, u8)> {
        self.offer(key, facet, slot, false).unwrap_or(None)
    }

    #[inline(always)]
    fn offer(&mut self, key: Key, facet: u32, slot: u8, strict: bool) -> Result<Option<(u32, u8)>, ThirdFacetOnRidge> {
        let mask = self.mask;
        let bits = (mask + 1).trailing_zeros();
        // The high bits of a multiplicative hash (the low bits of a product only depend on
        // the low bits of its factors).
        let mut at = (key.hash().wrapping_mul(0x9e37_79b9_7f4a_7c15) >> (64 - bits)) as usize;
        loop {
            let e = &mut self.entries[at];
            if e.stamp != self.stamp {
                *e = Entry { stamp: self.stamp, key, facet, slot };
                return Ok(None);
            }
            if e.key == key {
                if e.facet != NO_VERTEX {
                    let earlier = (e.facet, e.slot);
                    e.facet = NO_VERTEX;
                    return Ok(Some(earlier));
                }
                if strict {
                    return Err(ThirdFacetOnRidge);
                }
            }
            at = (at + 1) & mask;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ridge_key_without_one_id_is_the_key_of_the_others() {
        let ids = [3u32, 17, 40, 41, 1000];
        for skip in 0..ids.len() {
            let rest: Vec<u32> = ids.iter().enumerate().filter(|&(j, _)| j != skip).map(|(_, &w)| w).collect();
            assert_eq!(pack_ids_but(16, &ids, skip), pack_ids(16, &[&rest]), "skip {skip}");
        }
        assert_ne!(pack_ids_but(16, &ids, 0), pack_ids_but(16, &ids, 1));
    }

    #[test]
    fn every_key_without_one_id_at_once_is_each_key_alone() {
        for ids in [&[7u32][..], &[3, 9], &[3, 17, 40, 41, 1000], &[1, 2, 3, 4, 5, 6, 7]] {
            let bits = packed_bits(ids.len() - 1, 1 << 9).unwrap();
            let mut keys = [0u64; 8];
            pack_ids_but_each(bits, ids, &mut keys[..ids.len()]);
            for (skip, &key) in keys[..ids.len()].iter().enumerate() {
                assert_eq!(key, pack_ids_but(bits, ids, skip), "{ids:?} without {skip}");
            }
        }
    }

    #[test]
    fn each_key_meets_its_first_offer_once_and_a_third_offer_is_refused() {
        let mut t: RidgeTable<[u32; 3]> = RidgeTable::default();
        t.begin(6);
        assert_eq!(t.meet([1, 2, NO_VERTEX], 10, 0), Ok(None));
        assert_eq!(t.meet([1, 3, NO_VERTEX], 11, 1), Ok(None));
        assert_eq!(t.meet([1, 2, NO_VERTEX], 12, 2), Ok(Some((10, 0))));
        assert_eq!(t.meet([1, 2, NO_VERTEX], 13, 0), Err(ThirdFacetOnRidge));
        assert_eq!(t.meet([1, 3, NO_VERTEX], 14, 2), Ok(Some((11, 1))));
        // A new step forgets the old keys, also when the table grows.
        t.begin(6);
        assert_eq!(t.meet([1, 2, NO_VERTEX], 20, 0), Ok(None));
        t.begin(1000);
        assert_eq!(t.meet([1, 2, NO_VERTEX], 30, 0), Ok(None));
        assert_eq!(t.meet([1, 2, NO_VERTEX], 31, 4), Ok(Some((30, 0))));
    }

    #[test]
    fn in_pairs_a_key_offered_four_times_makes_two_pairs_in_order() {
        let mut t: RidgeTable<[u32; 2]> = RidgeTable::default();
        t.begin(8);
        assert_eq!(t.meet_in_pairs([4, 5], 1, 0), None);
        assert_eq!(t.meet_in_pairs([4, 5], 2, 1), Some((1, 0)));
        assert_eq!(t.meet_in_pairs([4, 5], 3, 2), None);
        assert_eq!(t.meet_in_pairs([4, 6], 9, 0), None);
        assert_eq!(t.meet_in_pairs([4, 5], 4, 3), Some((3, 2)));
        assert_eq!(t.meet_in_pairs([4, 6], 8, 1), Some((9, 0)));
    }

    #[test]
    fn many_keys_in_a_small_table_all_find_their_pairs() {
        let mut t: RidgeTable<[u32; 2]> = RidgeTable::default();
        let n = 500u32;
        t.begin(2 * n as usize);
        for i in 0..n {
            assert_eq!(t.meet([i, i + 1], i, 0), Ok(None));
        }
        for i in (0..n).rev() {
            assert_eq!(t.meet([i, i + 1], n + i, 1), Ok(Some((i, 0))));
        }
    }

    #[test]
    fn a_wrapped_stamp_does_not_revive_old_keys() {
        let mut t: RidgeTable<[u32; 1]> = RidgeTable::default();
        t.begin(4);
        assert_eq!(t.meet([7], 1, 0), Ok(None));
        t.stamp = u32::MAX;
        t.begin(4);
        assert_eq!(t.stamp, 1);
        assert_eq!(t.meet([7], 2, 0), Ok(None));
    }

    #[test]
    fn packed_keys_pair_as_arrays_do() {
        assert_eq!(packed_bits(4, 1 << 16), Some(16));
        assert_eq!(packed_bits(4, (1 << 16) + 1), None);
        assert_eq!(packed_bits(0, usize::MAX >> 1), None);
        assert_eq!(packed_bits(1, u32::MAX as usize), Some(32));
        let pack = |ids: [u32; 4]| pack_ids(16, &[&ids[..2], &ids[2..]]);
        let mut t: RidgeTable<u64> = RidgeTable::default();
        t.begin(8);
        assert_eq!(t.meet(pack([1, 2, 3, 65535]), 1, 0), Ok(None));
        assert_eq!(t.meet(pack([1, 2, 4, 65535]), 2, 3), Ok(None));
        assert_eq!(t.meet(pack([1, 2, 3, 65535]), 3, 1), Ok(Some((1, 0))));
        assert_eq!(t.meet(pack([1, 2, 3, 65535]), 4, 1), Err(ThirdFacetOnRidge));
        assert_eq!(t.meet(pack([1, 2, 4, 65535]), 5, 2), Ok(Some((2, 3))));
    }
}
