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

/// An unused vertex id: pads a ridge key shorter than `K`.
pub const NO_VERTEX: u32 = u32::MAX;

#[derive(Clone, Copy)]
struct Entry<const K: usize> {
    stamp: u32,
    key: [u32; K],
    /// `NO_VERTEX` once the ridge has met its second facet.
    facet: u32,
    slot: u8,
}

/// The ridge keys of one step, each expected exactly twice.
pub struct RidgeTable<const K: usize> {
    entries: Vec<Entry<K>>,
    /// The step uses the first `mask + 1` entries (a power of two sized to its ridges, so
    /// that a small step after a large one stays in cache).
    mask: usize,
    stamp: u32,
}

/// A ridge key met a third time: the new facets do not form a closed cone (a degenerate
/// step).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ThirdFacetOnRidge;

impl<const K: usize> Default for RidgeTable<K> {
    fn default() -> Self {
        RidgeTable { entries: vec![], mask: 0, stamp: 0 }
    }
}

impl<const K: usize> RidgeTable<K> {
    /// Starts a step that will insert at most `ridges` keys (half of them are matches).
    pub fn begin(&mut self, ridges: usize) {
        let want = (ridges * 2).next_power_of_two().max(16);
        if self.entries.len() < want {
            self.entries = vec![Entry { stamp: 0, key: [NO_VERTEX; K], facet: NO_VERTEX, slot: 0 }; want];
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

    /// Offers the ridge `key` (the ridge's vertex ids in increasing order, padded with
    /// [`NO_VERTEX`]) of `facet`, where it is the neighbour slot `slot`. Returns the facet
    /// and slot that offered the same key earlier in this step (`None` for the first
    /// offer); a third offer is an error. Call [`RidgeTable::begin`] first.
    #[inline]
    pub fn meet(&mut self, key: [u32; K], facet: u32, slot: u8) -> Result<Option<(u32, u8)>, ThirdFacetOnRidge> {
        self.offer(key, facet, slot, true)
    }

    /// As [`RidgeTable::meet`], but a key offered `2 m` times is paired in the order of the
    /// offers (the first with the second, the third with the fourth, ...): a horizon that
    /// touches itself along a ridge, which the expanding polytope of the epsilon search
    /// tolerates (a curved set's support points can make it).
    #[inline]
    pub fn meet_in_pairs(&mut self, key: [u32; K], facet: u32, slot: u8) -> Option<(u32, u8)> {
        self.offer(key, facet, slot, false).unwrap_or(None)
    }

    #[inline(always)]
    fn offer(
        &mut self,
        key: [u32; K],
        facet: u32,
        slot: u8,
        strict: bool,
    ) -> Result<Option<(u32, u8)>, ThirdFacetOnRidge> {
        let mut hash: u64 = 0x9e37_79b9_7f4a_7c15;
        for &v in key.iter().take_while(|&&v| v != NO_VERTEX) {
            hash = (hash ^ v as u64).wrapping_mul(0x0100_0000_01b3);
        }
        let mask = self.mask;
        let bits = (mask + 1).trailing_zeros();
        // The high bits of a multiplicative hash (the low bits of a product only depend on
        // the low bits of its factors).
        let mut at = (hash.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> (64 - bits)) as usize;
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
    fn each_key_meets_its_first_offer_once_and_a_third_offer_is_refused() {
        let mut t: RidgeTable<3> = RidgeTable::default();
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
        let mut t: RidgeTable<2> = RidgeTable::default();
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
        let mut t: RidgeTable<2> = RidgeTable::default();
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
        let mut t: RidgeTable<1> = RidgeTable::default();
        t.begin(4);
        assert_eq!(t.meet([7], 1, 0), Ok(None));
        t.stamp = u32::MAX;
        t.begin(4);
        assert_eq!(t.stamp, 1);
        assert_eq!(t.meet([7], 2, 0), Ok(None));
    }
}
