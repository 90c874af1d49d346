//! Counts of the work done on this thread, for tests that bound how much an
//! expansion or a plan does without timing it (a wall-clock bound fails on a
//! loaded machine; a count of work does not). Not part of the API.

use std::cell::Cell;

thread_local! {
    static INTERNED: Cell<u64> = const { Cell::new(0) };
    static PLAN_STEPS: Cell<u64> = const { Cell::new(0) };
}

/// Expression nodes asked for on this thread so far ([`crate::expr::Graph`]'s
/// hash-consing calls, memo hits included): every symbolic operation of a
/// derivation goes through one.
pub fn interned() -> u64 {
    INTERNED.with(Cell::get)
}

/// Elementary steps of [`crate::solve::SpdSolve::plan_bounded`] on this thread
/// so far: one per pivot, per pair of a pivot's neighbours joined in the
/// elimination graph and per product of two entries of a column of L.
pub fn plan_steps() -> u64 {
    PLAN_STEPS.with(Cell::get)
}

pub(crate) fn count_interned() {
    INTERNED.with(|c| c.set(c.get().wrapping_add(1)));
}

pub(crate) fn count_plan_steps(k: usize) {
    PLAN_STEPS.with(|c| c.set(c.get().wrapping_add(k as u64)));
}
