//! Meta-parameters of [`super::Lwpr`], with the defaults of Vijayakumar, D'Souza and Schaal 2005.

use crate::error::{check, Error, Result};

/// Meta-parameters of an LWPR model with a one-dimensional input.
///
/// The first six are the usual LWPR defaults (Vijayakumar, D'Souza, Schaal, *Incremental online
/// learning in high dimensions*, Neural Computation 17(12), 2005, and the LWPR library of Klanke,
/// Vijayakumar and Schaal, JMLR 9, 2008). `init_d` and `init_alpha` have no universal value (the
/// library asks users to tune `init_D`); ours are stated for an input normalised to about `[0, 1]`
/// (`norm_in`) and were tuned on the tests in `tests/lwpr.rs`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LwprParams {
    /// `w_gen`: a sample that activates no field above this creates a new field centred on it.
    /// In (0, 1); default 0.1. Larger values give more, more overlapping fields.
    pub w_gen: f64,
    /// `w_prune`: when a sample activates two fields above this, the narrower one (larger D) is
    /// removed. In (0, 1]; default 1.0, which never triggers (an activation is at most 1), as in
    /// LWPR; 0.9 prunes near-duplicates.
    pub w_prune: f64,
    /// `gamma` of the penalty `gamma D^2` added to each field's leave-one-out cost (a regulariser
    /// against fields shrinking onto single points). Dimensionless, >= 0; default 1e-6.
    pub penalty: f64,
    /// Forgetting factor `lambda` of a new field's recursive least squares (early samples, made
    /// with a poor distance metric, are forgotten). In (0, 1]; default 0.999.
    pub init_lambda: f64,
    /// Value `lambda` tends to. In (0, 1]; default 0.99999 (practically no forgetting).
    pub final_lambda: f64,
    /// Rate of the schedule `lambda <- tau_lambda lambda + (1 - tau_lambda) final_lambda`,
    /// applied at every update of a field. In [0, 1); default 0.99 (about 100 updates).
    pub tau_lambda: f64,
    /// Initial distance metric `D` of a new field, in 1/norm_in^2, > 0. The activation is
    /// `w = exp(-D (x - c)^2 / 2)`, so a field's half width at `w = 0.5` is `sqrt(2 ln 2 / D)`:
    /// default 1000 gives 0.037 of the normalised input range, and with `w_gen = 0.1` about 15
    /// fields over `[0, 1]` before the descent narrows or widens them. Too small a value (fields
    /// wider than the function's wiggles) can trap the descent in wide fields that average the
    /// wiggles out: start narrow.
    pub init_d: f64,
    /// Learning rate `alpha` of the gradient descent on `M` (`D = M^2`), dimensionless, >= 0
    /// (0 keeps every field at `init_d`). Default 2. The gradient is divided by the field's
    /// mean leave-one-out error so that this rate does not depend on the unit of `y` (our choice:
    /// LWPR normalises the output instead, `norm_out`).
    pub init_alpha: f64,
    /// Input normalisation: the model sees `x / norm_in`. > 0; default 1. Set it to the expected
    /// range of the input.
    pub norm_in: f64,
    /// Meta learning (second-order, incremental delta-bar-delta updates of `alpha`). LWPR's
    /// default is off; it is not implemented here, so this must stay `false`.
    pub meta: bool,
}

impl Default for LwprParams {
    fn default() -> Self {
        LwprParams {
            w_gen: 0.1,
            w_prune: 1.0,
            penalty: 1e-6,
            init_lambda: 0.999,
            final_lambda: 0.99999,
            tau_lambda: 0.99,
            init_d: 1000.0,
            init_alpha: 2.0,
            norm_in: 1.0,
            meta: false,
        }
    }
}

impl LwprParams {
    /// Defaults for the forcing term of a DMP whose kernel budget is `n_basis` (docs/learning.md):
    /// the input is the canonical time normalised by the demonstration's length (`norm_in`, set by
    /// the fit to the demonstration's duration in canonical time), and `init_d` places a new field
    /// wherever the nearest one has decayed to `w_gen`. With `exp(-D d^2 / 2) = w_gen` at the
    /// kernel spacing `d = 1 / (n_basis - 1)`, `D = 2 ln(1 / w_gen) (n_basis - 1)^2`: as many
    /// fields, as wide, as the Gaussian basis has kernels (`D = 11057` for 50 kernels). The
    /// distance metric is not adapted (`init_alpha = 0`): on the hard set (`tests/demos_hard.py`)
    /// the gradient descent on `D` narrowed fields onto the noise of the target forcing and
    /// raised the worst replay error; the kernel budget already fixes the resolution. The other
    /// fields keep the LWPR defaults.
    pub fn for_kernels(n_basis: usize) -> LwprParams {
        let d = n_basis.max(2) as f64 - 1.0;
        let base = LwprParams::default();
        LwprParams {
            init_d: 2.0 * (1.0 / base.w_gen).ln() * d * d,
            init_alpha: 0.0,
            ..base
        }
    }
}

fn in_open_closed(name: &str, v: f64, lo: f64, hi: f64) -> Result<()> {
    if v.is_finite() && v > lo && v <= hi {
        Ok(())
    } else {
        Err(Error::invalid(name, format!("a value in ({lo}, {hi}]"), v))
    }
}

impl LwprParams {
    /// Checks every field; errors name it (`"w_gen"`, `"init_d"`, ...).
    pub fn validate(&self) -> Result<()> {
        if !(self.w_gen.is_finite() && self.w_gen > 0.0 && self.w_gen < 1.0) {
            return Err(Error::invalid("w_gen", "a value in (0, 1)", self.w_gen));
        }
        in_open_closed("w_prune", self.w_prune, 0.0, 1.0)?;
        if self.w_prune <= self.w_gen {
            return Err(Error::invalid(
                "w_prune",
                format!("a value above w_gen = {}", self.w_gen),
                self.w_prune,
            ));
        }
        check::non_negative("penalty", self.penalty)?;
        in_open_closed("init_lambda", self.init_lambda, 0.0, 1.0)?;
        in_open_closed("final_lambda", self.final_lambda, 0.0, 1.0)?;
        if !(self.tau_lambda.is_finite() && self.tau_lambda >= 0.0 && self.tau_lambda < 1.0) {
            return Err(Error::invalid(
                "tau_lambda",
                "a value in [0, 1)",
                self.tau_lambda,
            ));
        }
        check::positive("init_d", self.init_d)?;
        check::non_negative("init_alpha", self.init_alpha)?;
        check::positive("norm_in", self.norm_in)?;
        if self.meta {
            return Err(Error::invalid(
                "meta",
                "false (meta learning is not implemented)",
                true,
            ));
        }
        Ok(())
    }
}
