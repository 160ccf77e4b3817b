//! [`ForcingCache`]: the forcing term at the current state, computed once per step.
//!
//! The forcing `f_k(phase_k)` (eqs 3, 5) is the expensive part of a DMP's derivative (a sum over
//! the kernels). Every stepper (a [`super::Dmp`], a [`crate::team::Team`], a
//! [`crate::agent::LocalAgent`]) evaluates it at the state a step ends in, for the outputs it
//! reports (the acceleration), and the next step's first derivative evaluation is at exactly that
//! state. The cache hands those values over, so a semi-implicit Euler step evaluates the kernels
//! once instead of twice. It is exact, not an approximation: the first evaluation would compute
//! the same function of the same inputs, so the bits are the same.
//!
//! The one rule that keeps it exact: a change of anything the forcing depends on (the phases, the
//! goal, the weights, the transformation gains) either recomputes it (`store`) or invalidates it.

/// The forcing at the current state (one value per DoF, agent-major for a team), valid until a
/// change of what it depends on (see the module docs).
#[derive(Debug, Clone)]
pub(crate) struct ForcingCache {
    values: Vec<f64>,
    valid: bool,
}

impl ForcingCache {
    /// An empty (invalid) cache for `len` DoFs.
    pub(crate) fn new(len: usize) -> Self {
        ForcingCache {
            values: vec![0.0; len],
            valid: false,
        }
    }

    /// The buffer to write the forcing at the current state into; the cache is valid afterwards.
    #[inline]
    pub(crate) fn store(&mut self) -> &mut [f64] {
        self.valid = true;
        &mut self.values
    }

    /// Marks the values stale (a phase or the goal changed without recomputing them).
    #[inline]
    pub(crate) fn invalidate(&mut self) {
        self.valid = false;
    }

    /// The values for the first derivative evaluation of the next step, if still valid.
    #[inline]
    pub(crate) fn first(&self) -> Option<&[f64]> {
        self.valid.then_some(&self.values[..])
    }
}
