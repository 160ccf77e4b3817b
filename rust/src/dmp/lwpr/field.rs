//! One receptive field: a locally linear model, its recursive least squares and the gradient
//! descent of its distance metric (RFWR, Schaal and Atkeson 1998, Sec. 2-3, for one input; with
//! one input LWPR's projection directions are the input itself, so LWPR reduces to this).
//!
//! Equations, for a sample `(x, y)` with activation `w` and `x~ = [x - c, 1]`:
//!
//! ```text
//! w       = exp(-D (x - c)^2 / 2),  D = M^2                  activation, M > 0 keeps D > 0
//! e_cv    = y - beta^T x~                                     prediction error before the update
//!                                                              (the leave-one-out error of RLS)
//! P      <- (P - P x~ x~^T P / (lambda / w + x~^T P x~)) / lambda     weighted RLS
//! beta   <- beta + w P x~ e_cv
//! W      <- lambda W + w,   E <- lambda E + w e_cv^2           sufficient statistics of the
//!                                                              weighted leave-one-out cost J1 = E/W
//! dJ1/dw ~= (e_cv^2 - E/W) / W                                 first-order derivative
//! dw/dlnM = -D (x - c)^2 w                                    (dw/dM times M)
//! ln M   <- ln M - alpha (dJ1/dw dw/dlnM / (E/W) + 4 gamma D^2 w / W)
//! ```
//!
//! This is the stochastic gradient descent of RFWR and LWPR (Schaal and Atkeson 1998;
//! Vijayakumar et al. 2005) on the penalised cost `J = J1 + gamma D^2`, written here for one input:
//! a sample whose leave-one-out error is above the field's mean pulls the field narrower if it
//! lies in the field's flank, wider if near the centre. The penalty's gradient (`4 gamma D^2`
//! with respect to `ln M`) is spread over the samples by `w / W`, as in LWPR's incremental form.
//! Our own choices, each for a reason:
//!
//! - RFWR's derivative has two more terms (statistics `H` and `R`) for how the local fit itself
//!   moves with `w`. We drop them: with `lambda -> 0.99999` they remember the large errors of a
//!   field's first samples, and on noise-free ordered data they drove fields to widen without
//!   bound (D from 1000 to 0.2, the example of `mod.rs`); without them every test in
//!   `tests/lwpr.rs` was as accurate or better (nMSE over seven seeds 0.0033-0.0053 against
//!   0.0038-0.0063 with them).
//! - The descent runs on `ln M` and the cost gradient is divided by `E/W`, the field's mean
//!   leave-one-out error, so `alpha` is free of the units of `x` and `y` and `M` stays > 0.
//! - The step of `ln M` is capped at 0.1 per update, against bursts on the first samples.
//! - The statistics `W, E` start after the field's first two samples (until then it is fitting
//!   its two parameters: errors against the prior `beta = 0` are no leave-one-out errors, and
//!   with `lambda -> 0.99999` they would never be forgotten), and `D` adapts only once the field
//!   has seen [`MIN_DATA_FOR_D`] samples.

/// Prior `P0 = diag(P0_SLOPE, P0_OFFSET)` of the inverse covariance: a weak ridge prior of
/// `1 / P0` on the local slope and offset (in normalised units), so the first samples are fitted
/// almost exactly without a singular start.
pub const P0_SLOPE: f64 = 1e4;
/// See [`P0_SLOPE`].
pub const P0_OFFSET: f64 = 1e4;

/// Samples a field must have seen before its distance metric adapts.
pub const MIN_DATA_FOR_D: f64 = 50.0;

/// Samples (the number of local parameters) before a field's error statistics start.
const STATS_AFTER: f64 = 2.0;

/// Largest change of `ln M` per update.
const MAX_LN_M_STEP: f64 = 0.1;

/// A receptive field; all quantities in the normalised input `x / norm_in`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Field {
    /// Centre `c`.
    pub(crate) c: f64,
    /// `M`, the Cholesky factor of the distance metric, `D = M^2`.
    pub(crate) m: f64,
    /// Local model `y = beta[0] (x - c) + beta[1]`.
    pub(crate) beta: [f64; 2],
    /// Inverse weighted covariance of `x~`, row-major 2 x 2 (symmetric).
    pub(crate) p: [f64; 4],
    /// Forgetting factor of this field.
    pub(crate) lambda: f64,
    /// `W`, the discounted sum of weights.
    pub(crate) sum_w: f64,
    /// `E`, the discounted sum of weighted squared leave-one-out errors.
    pub(crate) sum_e2: f64,
    /// Samples seen (activation above the cutoff).
    pub(crate) n_data: f64,
}

/// Activation exponents `D (x - c)^2 / 2` above this count as zero activation: `exp(-18)` =
/// 1.5e-8, far below LWPR's usual prediction cutoff of 1e-3, so the jump where a field leaves
/// the sum is at most 1.5e-8 of the difference of two local predictions (invisible in a DMP's
/// forcing), while a field's support is 6 standard deviations wide instead of the 8.5 of the
/// Gaussian basis's `exp(-36)`, which halves the fields a prediction visits.
pub const CUTOFF_EXPONENT: f64 = 18.0;

impl Field {
    /// A new field at `c` with distance metric `d` and forgetting factor `lambda`.
    pub(crate) fn new(c: f64, d: f64, lambda: f64) -> Self {
        Field {
            c,
            m: d.sqrt(),
            beta: [0.0, 0.0],
            p: [P0_SLOPE, 0.0, 0.0, P0_OFFSET],
            lambda,
            sum_w: 0.0,
            sum_e2: 0.0,
            n_data: 0.0,
        }
    }

    /// Distance metric `D = M^2`.
    #[inline]
    pub fn d(&self) -> f64 {
        self.m * self.m
    }

    /// Activation at `x`; exactly 0 beyond the cutoff, so windowed and full sums agree.
    #[inline]
    pub fn activation(&self, x: f64) -> f64 {
        let dx = x - self.c;
        let e = 0.5 * self.d() * dx * dx;
        if e < CUTOFF_EXPONENT {
            (-e).exp()
        } else {
            0.0
        }
    }

    /// Local prediction `beta^T x~`.
    #[inline]
    pub fn predict(&self, x: f64) -> f64 {
        self.beta[0] * (x - self.c) + self.beta[1]
    }

    /// Variance factor `x~^T P x~` of the local prediction (the prediction's variance is this
    /// times the noise variance).
    #[inline]
    pub fn leverage_factor(&self, x: f64) -> f64 {
        let (a, b) = (x - self.c, 1.0);
        let p = &self.p;
        a * (p[0] * a + p[1] * b) + b * (p[2] * a + p[3] * b)
    }

    /// Weighted mean squared leave-one-out error `E / W` (0 before any data).
    #[inline]
    pub fn mean_error(&self) -> f64 {
        if self.sum_w > 0.0 {
            self.sum_e2 / self.sum_w
        } else {
            0.0
        }
    }

    /// One update with sample `(x, y)`, effective weight `w = activation * rho` (> 0), the
    /// schedule and descent settings. No allocation.
    pub(crate) fn update(
        &mut self,
        x: f64,
        y: f64,
        w: f64,
        penalty: f64,
        alpha: f64,
        final_lambda: f64,
        tau_lambda: f64,
    ) {
        let lambda = self.lambda;
        let xt = [x - self.c, 1.0];
        let e_cv = y - (self.beta[0] * xt[0] + self.beta[1]);
        let p = self.p;
        let px = [p[0] * xt[0] + p[1], p[2] * xt[0] + p[3]];
        let xpx = xt[0] * px[0] + px[1];
        let denom = lambda / w + xpx;
        let inv_l = 1.0 / lambda;
        let mut np = [
            (p[0] - px[0] * px[0] / denom) * inv_l,
            (p[1] - px[0] * px[1] / denom) * inv_l,
            (p[2] - px[1] * px[0] / denom) * inv_l,
            (p[3] - px[1] * px[1] / denom) * inv_l,
        ];
        // Keep P exactly symmetric against rounding drift over millions of updates.
        let off = 0.5 * (np[1] + np[2]);
        np[1] = off;
        np[2] = off;
        self.p = np;
        let pxn = [np[0] * xt[0] + np[1], np[2] * xt[0] + np[3]];
        self.beta[0] += w * pxn[0] * e_cv;
        self.beta[1] += w * pxn[1] * e_cv;
        self.n_data += 1.0;
        if self.n_data > STATS_AFTER {
            self.sum_w = lambda * self.sum_w + w;
            self.sum_e2 = lambda * self.sum_e2 + w * e_cv * e_cv;
            if alpha > 0.0 && self.n_data >= MIN_DATA_FOR_D && self.sum_e2 > 0.0 {
                let (sw, se) = (self.sum_w, self.sum_e2);
                let mean_e2 = se / sw;
                let dj_dw = (e_cv * e_cv - mean_e2) / sw;
                let d = self.d();
                let dw_dlnm = -d * xt[0] * xt[0] * w;
                let grad = dj_dw * dw_dlnm / mean_e2 + 4.0 * penalty * d * d * w / sw;
                let step = (alpha * grad).clamp(-MAX_LN_M_STEP, MAX_LN_M_STEP);
                self.m *= (-step).exp();
            }
        }
        self.lambda = tau_lambda * lambda + (1.0 - tau_lambda) * final_lambda;
    }
}
