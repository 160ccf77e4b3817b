//! [`Lwpr`]: the set of receptive fields, sample-by-sample updates and prediction.

use super::field::{Field, CUTOFF_EXPONENT};
use super::params::LwprParams;
use crate::error::{check, Error, Result};

/// The most receptive fields one model may hold: a bound so that a runaway (a `w_gen` close to
/// 1 with noise-free data) is an error, not an allocation abort. A DMP needs tens.
pub const MAX_FIELDS: usize = 1 << 16;

/// Incremental locally weighted regression of `y(x)` for a scalar input and output.
///
/// Fields are kept sorted by centre, with the running maximum of their supports' upper ends and
/// the running minimum (from the right) of their lower ends (the support is where the activation
/// exponent is below the cutoff). Two binary searches in these give the fields that can be active
/// at `x`, so prediction costs the few fields near `x` whatever the model's size, and gives the
/// same bits as a sum over all fields.
#[derive(Debug, Clone, PartialEq)]
pub struct Lwpr {
    params: LwprParams,
    fields: Vec<Field>,
    /// `max_{j <= i} (c_j + r_j)`, non-decreasing; `r = sqrt(2 CUTOFF / D)`.
    upper_max: Vec<f64>,
    /// `min_{j >= i} (c_j - r_j)`, non-decreasing.
    lower_min: Vec<f64>,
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
            upper_max: Vec::with_capacity(capacity),
            lower_min: Vec::with_capacity(capacity),
            n_updates: 0,
        })
    }

    /// Rebuilds a model from saved parts (used by [`crate::io`]).
    pub(crate) fn from_parts(params: LwprParams, fields: Vec<Field>, n_updates: u64) -> Self {
        let k = fields.len();
        let mut m = Lwpr {
            params,
            fields,
            upper_max: Vec::with_capacity(k),
            lower_min: Vec::with_capacity(k),
            n_updates,
        };
        m.recompute_bounds();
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

    /// Rebuilds the support bounds after any change of a centre set or a D; O(fields), in place
    /// (within the preallocated capacity: no allocation).
    fn recompute_bounds(&mut self) {
        let k = self.fields.len();
        self.upper_max.resize(k, 0.0);
        self.lower_min.resize(k, 0.0);
        let radius = |f: &Field| (2.0 * CUTOFF_EXPONENT / f.d()).sqrt();
        let mut m = f64::NEG_INFINITY;
        for (i, f) in self.fields.iter().enumerate() {
            m = m.max(f.c + radius(f));
            self.upper_max[i] = m;
        }
        let mut m = f64::INFINITY;
        for (i, f) in self.fields.iter().enumerate().rev() {
            m = m.min(f.c - radius(f));
            self.lower_min[i] = m;
        }
    }

    /// Indices of the fields that can be active at the normalised input `xn`: every field
    /// before `lo` ends below `xn`, every field from `hi` on starts above it.
    #[inline]
    fn window(&self, xn: f64) -> std::ops::Range<usize> {
        let lo = self.upper_max.partition_point(|&u| u < xn);
        let hi = self.lower_min.partition_point(|&l| l <= xn);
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
        check::bounded("x", x)?;
        check::bounded("y", y)?;
        check::positive("rho", rho)?;
        self.update_unchecked(x / self.params.norm_in, y, rho)
            .map(|_| ())
    }

    /// Learns every sample of `x`, `y` (same length) in order.
    pub fn update_batch(&mut self, x: &[f64], y: &[f64]) -> Result<()> {
        check::len("y", y, x.len())?;
        check::all_bounded("x", x)?;
        check::all_bounded("y", y)?;
        for (&xi, &yi) in x.iter().zip(y) {
            self.update_unchecked(xi / self.params.norm_in, yi, 1.0)?;
        }
        Ok(())
    }

    /// One LWPR update; returns the index of the field this sample created, if it created one.
    pub(crate) fn update_unchecked(&mut self, xn: f64, y: f64, rho: f64) -> Result<Option<usize>> {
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
        }
        self.n_updates += 1;
        let mut created = None;
        if best.0 < p.w_gen {
            if self.fields.len() >= MAX_FIELDS {
                self.recompute_bounds();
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
            created = Some(at);
        } else if second.0 > p.w_prune {
            // Two fields cover this input almost equally: drop the narrower one (larger D).
            let (a, b) = (best.1, second.1);
            let drop = if self.fields[a].d() >= self.fields[b].d() {
                a
            } else {
                b
            };
            self.fields.remove(drop);
        }
        self.recompute_bounds();
        Ok(created)
    }

    /// Learns one sample `(x, y)` (input units) and returns the index of the field it created,
    /// if it created one; see [`Lwpr::teach_field`].
    pub(crate) fn update_created(&mut self, x: f64, y: f64) -> Result<Option<usize>> {
        self.update_unchecked(x / self.params.norm_in, y, 1.0)
    }

    /// Teaches field `i` alone one sample `(x, y)` (input units) that it would have seen had it
    /// existed; returns false (and learns nothing) where the sample lies outside the field's
    /// support. Used to back-fill a field created in the middle of time-ordered data (see
    /// `fit_lwpr` in `discrete.rs`): one pass over a demonstration in time order creates each
    /// field at the first sample it covers, so without this it learns only the samples after its
    /// centre and extrapolates its line backwards over the samples before it.
    pub(crate) fn teach_field(&mut self, i: usize, x: f64, y: f64) -> bool {
        let p = self.params;
        let xn = x / p.norm_in;
        let f = &mut self.fields[i];
        let a = f.activation(xn);
        if a <= 0.0 {
            return false;
        }
        f.update(
            xn,
            y,
            a,
            p.penalty,
            p.init_alpha,
            p.final_lambda,
            p.tau_lambda,
        );
        if p.init_alpha > 0.0 {
            self.recompute_bounds();
        }
        true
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

    /// [`Lwpr::predict`] for an input from outside: `x` finite and within [`crate::MAX_STATE`],
    /// and a result that is finite (the bound may be infinite only for an empty model), else an
    /// error naming `x`. `predict(1e155)` returned `(3.6e154, NaN)`: the leverage term squares x.
    pub fn predict_checked(&self, x: f64) -> Result<(f64, f64)> {
        check::bounded("x", x)?;
        let (y, c) = self.predict(x);
        let c_ok = c.is_finite() || (self.fields.is_empty() && c == f64::INFINITY);
        if y.is_finite() && c_ok {
            Ok((y, c))
        } else {
            Err(Error::invalid(
                "x",
                "an input where the model's prediction and bound are finite",
                format!("x = {x} (prediction {y}, bound {c})"),
            ))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The windowed sums visit a subset of the fields; every field left out has zero activation,
    /// so the prediction has the same bits as the sum over all fields.
    #[test]
    fn windowed_prediction_equals_the_sum_over_all_fields_bit_for_bit() {
        let mut m = Lwpr::new(LwprParams::default(), 64).unwrap();
        let mut state = 1u64;
        for _ in 0..20_000 {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1);
            let x = (state >> 11) as f64 / (1u64 << 53) as f64;
            m.update(x, (9.0 * x * x).sin()).unwrap();
        }
        assert!(m.n_fields() > 10);
        let mut narrower = 0;
        for i in 0..=2000 {
            let x = -0.5 + 2.0 * i as f64 / 2000.0;
            let (mut sw, mut swy) = (0.0, 0.0);
            for f in &m.fields {
                let a = f.activation(x);
                sw += a;
                swy += a * f.predict(x);
            }
            let w = m.window(x);
            if w.len() < m.n_fields() {
                narrower += 1;
            }
            if sw > 0.0 {
                // Same terms in the same order (zeros only added outside the window).
                assert_eq!((swy / sw).to_bits(), m.predict_mean(x).to_bits(), "x = {x}");
            }
        }
        assert!(
            narrower > 1500,
            "the window should skip fields almost everywhere: {narrower}"
        );
    }
}
