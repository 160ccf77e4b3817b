//! Canonical systems: the phase that drives the forcing term.
//!
//! - Discrete (eq 4): `tau s' = -gamma s`, so `s(t) = exp(-gamma t / tau)` runs from 1 towards 0.
//! - Periodic (eq 8): `phi' = Omega = 1/tau`, the phase angle grows without bound (it is not
//!   wrapped, so that phase differences between agents stay continuous; at Omega = 1 rad/s one
//!   hour is phi = 3600 rad, where f64 still resolves 5e-13 rad).
//!
//! Both are slowed by the same hook (eqs 14 and 17): the rate is divided by `1 + slowing`, where
//! `slowing = gamma_err e^2` for tracking feedback (eq 14) and `eta c^2` for the cooperation term
//! (eq 17), summed when both act.

/// Rate of the discrete phase, eq (4) with the slowing of eqs (14)/(17):
/// `s' = -(gamma / tau) s / (1 + slowing)`.
#[inline]
pub fn discrete_rate(s: f64, gamma: f64, tau: f64, slowing: f64) -> f64 {
    -gamma * s / (tau * (1.0 + slowing))
}

/// Rate of the periodic phase, eq (8) with the slowing: `phi' = (1 / tau) / (1 + slowing)`.
#[inline]
pub fn periodic_rate(tau: f64, slowing: f64) -> f64 {
    1.0 / (tau * (1.0 + slowing))
}

/// Closed form of the unslowed discrete phase at time `t` (s) from `s(0) = 1`.
pub fn discrete_phase_at(t: f64, gamma: f64, tau: f64) -> f64 {
    (-gamma * t / tau).exp()
}

/// Time (s) at which the unslowed discrete phase reaches `s` from 1.
pub fn discrete_time_of(s: f64, gamma: f64, tau: f64) -> f64 {
    -s.ln() * tau / gamma
}
