//! Cooperation that feels the load: a force coupling term in eq (16) and its iterative learning
//! over repetitions of one task (an extension of the paper; issue 18).
//!
//! With the coupling from measured positions, a rigid object keeps the measured distances at
//! their desired values, so `c = 0` and the DMPs never learn that their plans disagree with the
//! object; only the internal force shows it. The force coupling adds to eq (16)'s extra velocity
//! `v_ik` (m, see `law.rs`)
//!
//! ```text
//! b_ik = scale (kappa_F F_ik + psi_ik[step])
//! ```
//!
//! - `F_i` (N): the internal part of the force the object exerts on agent `i`'s grip, measured
//!   over the last step and held over this one ([`crate::grasp`]: for two grips `t u`, `t` the
//!   axial tension and `u` the unit vector towards the other grip). Under tension it points to
//!   the neighbours, so `kappa_F > 0` moves the plan towards them and relieves the load.
//! - `kappa_F` (m/N, >= 0, 0 = off): the compliance of the plan to the load. At rest a constant
//!   `b` shifts a DMP's equilibrium by `b / beta` (eq 15 with `tau x' = z + b`), so a pair under
//!   an impedance of stiffness `K` (N/m) carrying a length error `Delta` settles at
//!   `F = (K Delta / 2) / (1 + K kappa_F / beta)`: `kappa_F = beta / K` halves the force.
//! - `psi_i[k]` (m): a learned feedforward, one row per step since the last reset (the last row
//!   holds past its end), updated after each repetition by the P-type iterative learning law
//!
//! ```text
//! psi_(j+1)[k] = q (psi_j[k] + lambda F_j[min(k + lead, T - 1)])
//! ```
//!
//!   with learning gain `lambda` (m/N), forgetting factor `q` in (0, 1] and a phase lead of
//!   `lead` steps that compensates the lag from `b` to the force.
//!
//! The form follows the force coupling of Gams, Nemec, Ijspeert and Ude ("Coupling movement
//! primitives: interaction with the environment and bimanual tasks", IEEE T-RO 30(4), 2014): a
//! coupling term from the measured force, and its iterative learning over repetitions of the
//! task. We place it in eq (16)'s velocity-level slot, next to `kappa c`, so that it acts through
//! the same DMP dynamics as the formation coupling. `kappa_F = 0` with no feedforward leaves `b`
//! out altogether: the team then computes today's bits.

use crate::check;
use crate::error::{Error, Result};

/// Learning gain, lead and forgetting of one ILC update (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IlcGains {
    /// `lambda` (m/N, > 0): how much of the recorded force one repetition learns. About
    /// `beta / K` for a pair under stiffness `K`.
    pub gain: f64,
    /// Phase lead (steps, >= 0): the force `lead` steps later drives the update of step `k`.
    pub lead: usize,
    /// Forgetting factor `q` in (0, 1]: 1 keeps everything learned.
    pub forgetting: f64,
}

impl IlcGains {
    pub(crate) fn validate(&self) -> Result<()> {
        check::positive_gain("gain", self.gain)?;
        let q = self.forgetting;
        if !(q > 0.0 && q <= 1.0) {
            return Err(Error::invalid("forgetting", "a value in (0, 1]", q));
        }
        Ok(())
    }
}

/// One ILC update of `psi` (rows of `width` offsets, m) from `forces` (the same rows of internal
/// forces, N, recorded over one repetition). An empty `psi` starts from zero with the forces'
/// row count.
pub(crate) fn ilc_update(
    psi: &mut Vec<f64>,
    forces: &[f64],
    width: usize,
    gains: &IlcGains,
) -> Result<()> {
    gains.validate()?;
    if width == 0 || forces.is_empty() || forces.len() % width != 0 {
        return Err(Error::invalid(
            "forces",
            format!("rows of {width} internal forces (one per step)"),
            format!("{} values", forces.len()),
        ));
    }
    check::all_bounded("forces", forces)?;
    let rows = forces.len() / width;
    if psi.is_empty() {
        psi.resize(forces.len(), 0.0);
    } else if psi.len() != forces.len() {
        return Err(Error::invalid(
            "forces",
            format!(
                "{} rows, one per step of the learned feedforward",
                psi.len() / width
            ),
            format!("{rows} rows"),
        ));
    }
    for k in 0..rows {
        let src = (k + gains.lead).min(rows - 1);
        for d in 0..width {
            let p = &mut psi[k * width + d];
            *p = gains.forgetting * (*p + gains.gain * forces[src * width + d]);
        }
    }
    check::all_bounded("feedforward", psi)
}
