//! [`Lwpr`]: the set of receptive fields, sample-by-sample updates and prediction.

use super::field::{Field, CUTOFF_EXPONENT};
use super::params::LwprParams;
use crate::error::{check, Error, Result};

/// The most receptive fields one model may hold: a bound so that a runaway (a `w_gen` close to
/// 1 with noise-free data) is an error, not an allocation abort. A DMP needs tens.
pub const MAX_FIELDS: usize = 1 << 16;

/// Incremental locally weighted regression of `y(x)` for a scalar input and output.
///
/// Fields are kept sorted by centre; prediction visits only the fields whose support (activation
/// exponent below the cutoff) can contain `x`, found by binary search with the largest support
/// radius, so it costs a few field evaluations whatever the model's size.
#[derive(Debug, Clone, PartialEq)]
pub struct Lwpr {
    params: LwprParams,
    fields: Vec<Field>,
    /// A lower bound of every field's D: the support radius `sqrt(2 CUTOFF / d_min)` bounds all
    /// supports. Lowered when a field widens, recomputed when fields are created or pruned.
    d_min: f64,
    n_updates: u64,
}

/// A receptive field as reported to users, in the caller's (unnormalised) input units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldInfo {
    /// Centre.
    pub centre: f64,
    /// Distance metric `D` (1/input^2): activation `exp(-D (x - c)^2 / 2)`.
    pub d: f64,
    /// Local slope (output per input unit).
    pub slope: f64,
    /// Offset: the local model's value at the centre.
    pub offset: f64,
    /// Discounted sum of weights seen.
    pub sum_w: f64,
    /// Samples seen.
    pub n_data: f64,
}

impl Lwpr {
    /// An empty model; `capacity` fields are preallocated, so updates stay allocation-free until
    /// the model holds more.
    pub fn new(params: LwprParams, capacity: usize) -> Result<Self> {
        params.validate()?;
        if capacity > MAX_FIELDS {
            return Err(Error::invalid(
                "capacity",
                format!("at most {MAX_FIELDS} fields"),
                capacity,
            ));
        }
        Ok(Lwpr {
            params,
            fields: Vec::with_capacity(capacity),
            d_min: f64::INFINITY,
            n_updates: 0,
        })
    }

    /// Rebuilds a model from saved parts (used by [`crate::io`]).
    pub(crate) fn from_parts(params: LwprParams, fields: Vec<Field>, n_updates: u64) -> Self {
        let mut m = Lwpr {
            params,
            fields,
            d_min: f64::INFINITY,
            n_updates,
        };
        m.recompute_d_min();
        m
    }

    /// The meta-parameters.
    pub fn params(&self) -> &LwprParams {
        &self.params
    }

    /// Number of receptive fields.
    pub fn n_fields(&self) -> usize {
        self.fields.len()
    }

    /// Samples seen by [`Lwpr::update`].
    pub fn n_updates(&self) -> u64 {
        self.n_updates
    }

    pub(crate) fn fields(&self) -> &[Field] {
        &self.fields
    }

    /// The fields in input units, sorted by centre.
    pub fn field_info(&self) -> Vec<FieldInfo> {
        let s = self.params.norm_in;
        self.fields
            .iter()
            .map(|f| FieldInfo {
                centre: f.c * s,
                d: f.d() / (s * s),
                slope: f.beta[0] / s,
                offset: f.beta[1],
                sum_w: f.sum_w,
                n_data: f.n_data,
            })
            .collect()
    }

    fn recompute_d_min(&mut self) {
        self.d_min = self
            .fields
            .iter()
            .map(Field::d)
            .fold(f64::INFINITY, f64::min);
    }

    /// Indices of the fields that can be active at the normalised input `xn`.
    #[inline]
    fn window(&self, xn: f64) -> std::ops::Range<usize> {
        if self.fields.is_empty() {
            return 0..0;
        }
        let radius = (2.0 * CUTOFF_EXPONENT / self.d_min).sqrt();
        let lo = self.fields.partition_point(|f| f.c < xn - radius);
        let hi = self.fields.partition_point(|f| f.c <= xn + radius);
        lo..hi.max(lo)
    }

    /// Learns one sample `(x, y)`.
    pub fn update(&mut self, x: f64, y: f64) -> Result<()> {
        self.update_weighted(x, y, 1.0)
    }

    /// Learns one sample with importance `rho` (> 0): every field weighs it by `rho` times its
    /// activation, so the model minimises `sum rho_i w_i (y_i - y(x_i))^2` locally. A DMP uses
    /// `rho = s^2` to learn `F(s)/s` with the errors of `F(s)`. Field creation ignores `rho`.
    pub fn update_weighted(&mut self, x: f64, y: f64, rho: f64) -> Result<()> {
        check::finite("x", x)?;
        check::finite("y", y)?;
        check::positive("rho", rho)?;
        self.update_unchecked(x / self.params.norm_in, y, rho)
    }

    /// Learns every sample of `x`, `y` (same length) in order.
    pub fn update_batch(&mut self, x: &[f64], y: &[f64]) -> Result<()> {
        check::len("y", y, x.len())?;
        check::all_finite("x", x)?;
        check::all_finite("y", y)?;
        for (&xi, &yi) in x.iter().zip(y) {
            self.update_unchecked(xi / self.params.norm_in, yi, 1.0)?;
        }
        Ok(())
    }

    pub(crate) fn update_unchecked(&mut self, xn: f64, y: f64, rho: f64) -> Result<()> {
        let p = self.params;
        let mut best = (0.0_f64, usize::MAX);
        let mut second = (0.0_f64, usize::MAX);
        for i in self.window(xn) {
            let f = &mut self.fields[i];
            let a = f.activation(xn);
            if a <= 0.0 {
                continue;
            }
            if a > best.0 {
                second = best;
                best = (a, i);
            } else if a > second.0 {
                second = (a, i);
            }
            f.update(
                xn,
                y,
                a * rho,
                p.penalty,
                p.init_alpha,
                p.final_lambda,
                p.tau_lambda,
            );
            self.d_min = self.d_min.min(f.d());
        }
        self.n_updates += 1;
        if best.0 < p.w_gen {
            if self.fields.len() >= MAX_FIELDS {
                return Err(Error::invalid(
                    "x",
                    format!("an input covered by the {MAX_FIELDS} fields a model may hold"),
                    format!(
                        "a sample at x = {} that needs another field",
                        xn * p.norm_in
                    ),
                ));
            }
            let mut f = Field::new(xn, p.init_d, p.init_lambda);
            f.update(
                xn,
                y,
                rho,
                p.penalty,
                p.init_alpha,
                p.final_lambda,
                p.tau_lambda,
            );
            let at = self.fields.partition_point(|g| g.c < xn);
            self.fields.insert(at, f);
            self.recompute_d_min();
        } else if second.0 > p.w_prune {
            // Two fields cover this input almost equally: drop the narrower one (larger D).
            let (a, b) = (best.1, second.1);
            let drop = if self.fields[a].d() >= self.fields[b].d() {
                a
            } else {
                b
            };
            self.fields.remove(drop);
            self.recompute_d_min();
        }
        Ok(())
    }

    /// Prediction at `x`: the activation-weighted mean of the local models, and a confidence
    /// bound (one standard deviation, output units).
    ///
    /// ```text
    /// y(x)      = sum_k w_k y_k(x) / sum_k w_k
    /// sigma^2   = sum_k w_k^2 s_k^2 (1 + x~^T P_k x~) / (sum_k w_k)^2     local model uncertainty
    ///           + sum_k w_k (y_k(x) - y(x))^2 / sum_k w_k                 disagreement of fields
    /// ```
    ///
    /// with `s_k^2 = E_k / W_k` each field's mean leave-one-out error. Where no field is active
    /// (far outside the data) the nearest field's line is used and its own bound returned. An
    /// empty model predicts 0 with an infinite bound.
    pub fn predict(&self, x: f64) -> (f64, f64) {
        let xn = x / self.params.norm_in;
        let (mut sw, mut swy) = (0.0, 0.0);
        for i in self.window(xn) {
            let f = &self.fields[i];
            let a = f.activation(xn);
            sw += a;
            swy += a * f.predict(xn);
        }
        if sw > 0.0 {
            let y = swy / sw;
            let (mut var, mut dis) = (0.0, 0.0);
            for i in self.window(xn) {
                let f = &self.fields[i];
                let a = f.activation(xn);
                if a > 0.0 {
                    var += a * a * f.mean_error() * (1.0 + f.leverage_factor(xn));
                    let d = f.predict(xn) - y;
                    dis += a * d * d;
                }
            }
            (y, (var / (sw * sw) + dis / sw).sqrt())
        } else {
            match self.nearest(xn) {
                Some(f) => (
                    f.predict(xn),
                    (f.mean_error() * (1.0 + f.leverage_factor(xn))).sqrt(),
                ),
                None => (0.0, f64::INFINITY),
            }
        }
    }

    /// Prediction alone, the hot path of a DMP step (no confidence bound).
    #[inline]
    pub fn predict_mean(&self, x: f64) -> f64 {
        let xn = x / self.params.norm_in;
        let (mut sw, mut swy) = (0.0, 0.0);
        for i in self.window(xn) {
            let f = &self.fields[i];
            let a = f.activation(xn);
            sw += a;
            swy += a * f.predict(xn);
        }
        if sw > 0.0 {
            swy / sw
        } else {
            self.nearest(xn).map_or(0.0, |f| f.predict(xn))
        }
    }

    fn nearest(&self, xn: f64) -> Option<&Field> {
        let i = self.fields.partition_point(|f| f.c < xn);
        match (i.checked_sub(1), self.fields.get(i)) {
            (Some(l), Some(r)) => {
                let fl = &self.fields[l];
                Some(if xn - fl.c <= r.c - xn { fl } else { r })
            }
            (Some(l), None) => Some(&self.fields[l]),
            (None, r) => r,
        }
    }
}
