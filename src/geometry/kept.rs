//! Working storage kept per thread from call to call: the hull and the epsilon search
//! create thousands of facets per call, and fresh vectors each time cost page faults and
//! regrowth. The thread-local holds one pointer (the storage is boxed): a library loaded
//! at run time (the Python extension) must fit its thread-locals into the C library's
//! small static TLS reserve, which hundreds of bytes of inline storage overflow.

use std::cell::Cell;
use std::thread::LocalKey;

/// A thread's kept storage of type `T` (`None` until first used, or while in use).
pub(crate) type KeptSlot<T> = Cell<Option<Box<T>>>;

/// Runs `f` on the thread's kept storage in `slot` (new storage the first time, or when a
/// call on this thread is already using it), then keeps the storage for the next call
/// unless `keep` says it grew too large.
pub(crate) fn with_kept<T: Default, R>(
    slot: &'static LocalKey<KeptSlot<T>>,
    f: impl FnOnce(&mut T) -> R,
    keep: impl FnOnce(&T) -> bool,
) -> R {
    let mut kept = slot.with(Cell::take).unwrap_or_default();
    let result = f(&mut kept);
    if keep(&kept) {
        slot.with(|c| c.set(Some(kept)));
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    thread_local! {
        static SLOT: KeptSlot<Vec<u32>> = const { Cell::new(None) };
    }

    #[test]
    fn storage_is_kept_between_calls_unless_too_large_and_nested_calls_get_their_own() {
        with_kept(&SLOT, |v| v.push(1), |_| true);
        let seen = with_kept(
            &SLOT,
            |v| {
                // A nested call finds the slot empty and works on new storage.
                let inner = with_kept(&SLOT, |w| w.len(), |_| false);
                (v.clone(), inner)
            },
            |v| v.len() < 2,
        );
        assert_eq!(seen, (vec![1], 0));
        with_kept(&SLOT, |v| v.extend([2, 3]), |v| v.len() < 2);
        assert_eq!(with_kept(&SLOT, |v| v.clone(), |_| true), Vec::<u32>::new());
    }
}
