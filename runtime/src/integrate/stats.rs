//! [`Stats`], the counts of a run: apart from the solver so that its
//! errors, which carry them, depend on this file alone.

/// Counts of one run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (adaptive methods only).
    pub rejected_steps: u64,
    /// Right-hand-side evaluations, one per
    /// `System::accelerations_and_forces` call.
    pub rhs_evaluations: u64,
    /// Iterations of the implicit stage equations (implicit methods only).
    pub implicit_iterations: u64,
    /// Samples handed to the sink.
    pub outputs: u64,
    /// Evaluations of the Jacobian of the first-order system (Radau IIA
    /// only).
    pub jacobians: u64,
    /// LU decompositions of the iteration matrices (Radau IIA only; a real
    /// and a complex one counted together, as `radau5.f`'s `NDEC`).
    pub lu_decompositions: u64,
    /// Events located (see [`stepper`](super::stepper)).
    pub events: u64,
}
