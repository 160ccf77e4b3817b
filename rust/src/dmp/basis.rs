//! Basis functions of the forcing terms: Gaussian kernels in the discrete phase `s` (eq 3) and
//! von Mises kernels in the periodic phase `phi` (eq 5).
//!
//! Both are *normalised* in the forcing term (`sum w psi / sum psi`), so only their shape and
//! overlap matter, not their height. Widths follow from one stated number, the **overlap**: the
//! value (0 < overlap < 1) at which neighbouring kernels cross. 0.5 (the default) means two
//! neighbours cross at half height.

use crate::error::{Error, Result};

/// Kernels whose exponent `h (s - c)^2` exceeds this are treated as exactly zero. `exp(-25)` is
/// 1.4e-11 of a kernel's peak: far below any fitting error (the forcing changes by at most that
/// fraction of the weights' spread where a kernel enters), while the evaluation touches only the
/// about six kernels nearest the phase (at overlap 0.5). 36 (2.3e-16) cost 7 % more per step.
pub const CUTOFF_EXPONENT: f64 = 25.0;

/// Default overlap of neighbouring kernels.
pub const DEFAULT_OVERLAP: f64 = 0.5;

fn check_overlap(overlap: f64) -> Result<f64> {
    if overlap.is_finite() && overlap > 0.0 && overlap < 1.0 {
        Ok(overlap)
    } else {
        Err(Error::invalid("overlap", "a value in (0, 1)", overlap))
    }
}

/// The most kernels per DoF: far above the usual 20-100, and small enough that the ridge
/// regression's `W x W` normal matrix (8 MB at 1000) is never an allocation that aborts.
pub const MAX_BASIS: usize = 1000;

fn check_n_basis(n_basis: usize) -> Result<usize> {
    if n_basis == 0 {
        Err(Error::invalid("n_basis", "an integer >= 1", 0))
    } else if n_basis > MAX_BASIS {
        Err(Error::invalid(
            "n_basis",
            format!("an integer <= {MAX_BASIS} (MAX_BASIS)"),
            n_basis,
        ))
    } else {
        Ok(n_basis)
    }
}

/// Gaussian kernels `psi_i(s) = exp(-h_i (s - b_i)^2)` of eq (3).
///
/// Centres are spaced evenly **in time** along the movement: for a phase decaying as
/// `s(t) = exp(-rate t)` over `[0, T]` the centres are `b_i = exp(-rate T i / (W - 1))`, i.e. evenly
/// spaced between `s = 1` and `s_min = s(T)` in `ln s`. They are stored in decreasing order (the
/// order the phase visits them).
#[derive(Debug, Clone, PartialEq)]
pub struct GaussianBasis {
    centres: Vec<f64>,
    widths: Vec<f64>,
    overlap: f64,
    s_min: f64,
    /// Upper end of each kernel's support `b_i + sqrt(CUTOFF / h_i)`; decreasing in i.
    upper: Vec<f64>,
    /// Running minimum over `j <= i` of the lower ends `b_j - sqrt(CUTOFF / h_j)`; non-increasing.
    lower_min: Vec<f64>,
}

impl GaussianBasis {
    /// `n_basis` kernels covering the phase range `[s_min, 1]`, neighbours crossing at `overlap`.
    pub fn new(n_basis: usize, s_min: f64, overlap: f64) -> Result<Self> {
        check_n_basis(n_basis)?;
        check_overlap(overlap)?;
        if !(s_min.is_finite() && s_min > 0.0 && s_min < 1.0) {
            return Err(Error::invalid("s_min", "a phase value in (0, 1)", s_min));
        }
        let w = n_basis;
        let log_min = s_min.ln();
        let centres: Vec<f64> = (0..w)
            .map(|i| {
                if w == 1 {
                    1.0
                } else {
                    (log_min * i as f64 / (w - 1) as f64).exp()
                }
            })
            .collect();
        // exp(-h (delta/2)^2) = overlap  =>  h = -4 ln(overlap) / delta^2, delta the gap to the
        // next centre (the last kernel reuses its left gap; a single kernel spans the range).
        let ln_o = overlap.ln();
        let widths: Vec<f64> = (0..w)
            .map(|i| {
                let delta = if w == 1 {
                    1.0 - s_min
                } else if i + 1 < w {
                    centres[i] - centres[i + 1]
                } else {
                    centres[i - 1] - centres[i]
                };
                -4.0 * ln_o / (delta * delta)
            })
            .collect();
        let radius = |i: usize| (CUTOFF_EXPONENT / widths[i]).sqrt();
        let upper = (0..w).map(|i| centres[i] + radius(i)).collect();
        let mut lower_min = Vec::with_capacity(w);
        let mut m = f64::INFINITY;
        for i in 0..w {
            m = m.min(centres[i] - radius(i));
            lower_min.push(m);
        }
        Ok(GaussianBasis {
            centres,
            widths,
            overlap,
            s_min,
            upper,
            lower_min,
        })
    }

    /// The index range that can hold kernels active at `s` (exponent below the cutoff). Kernels
    /// outside it are below the cutoff for sure; inside it each is still tested, so evaluating only
    /// this range gives bit for bit the same sums as evaluating all kernels.
    #[inline]
    fn window(&self, s: f64) -> std::ops::Range<usize> {
        // upper is decreasing: kernels from `end` on end below s.
        let end = self.upper.partition_point(|&u| u > s);
        // lower_min is non-increasing: kernels before `start` all begin above s.
        let start = self.lower_min.partition_point(|&l| l >= s);
        start..end.max(start)
    }

    /// Number of kernels W.
    pub fn len(&self) -> usize {
        self.centres.len()
    }

    /// Always false: a basis has at least one kernel.
    pub fn is_empty(&self) -> bool {
        self.centres.is_empty()
    }

    /// Centres `b_i` (decreasing).
    pub fn centres(&self) -> &[f64] {
        &self.centres
    }

    /// Widths `h_i` (the "radii" of eq 3, 1/phase^2).
    pub fn widths(&self) -> &[f64] {
        &self.widths
    }

    /// The overlap the widths were built from.
    pub fn overlap(&self) -> f64 {
        self.overlap
    }

    /// The lowest phase the centres cover (the phase at the end of the movement).
    pub fn s_min(&self) -> f64 {
        self.s_min
    }

    /// Normalised weighted sum `sum_i w_i psi_i(s) / sum_i psi_i(s)`; 0 where every kernel is
    /// below the cutoff (far outside the covered range, where the nearest kernel then dominates
    /// anyway, see [`GaussianBasis::activations`]).
    #[inline]
    pub fn weighted_mean(&self, s: f64, weights: &[f64]) -> f64 {
        let mut num = 0.0;
        let mut den = 0.0;
        for i in self.window(s) {
            let d = s - self.centres[i];
            let e = self.widths[i] * d * d;
            if e < CUTOFF_EXPONENT {
                let psi = (-e).exp();
                num += weights[i] * psi;
                den += psi;
            }
        }
        if den > 0.0 {
            num / den
        } else {
            self.nearest_weight(s, weights)
        }
    }

    /// [`GaussianBasis::weighted_mean`] of several weight rows (`weights` holds `out.len()` rows
    /// of W) at one phase, each kernel evaluated once for all rows: the DoFs of a DMP whose
    /// phases coincide (one shared phase, or per-DoF phases that have not drifted apart). Each
    /// row's sums run over the same kernels in the same order as `weighted_mean`'s, so every
    /// result is bit for bit the one `weighted_mean` gives.
    #[inline]
    pub fn weighted_means(&self, s: f64, weights: &[f64], out: &mut [f64]) {
        let w = self.centres.len();
        out.iter_mut().for_each(|o| *o = 0.0);
        let mut den = 0.0;
        for i in self.window(s) {
            let d = s - self.centres[i];
            let e = self.widths[i] * d * d;
            if e < CUTOFF_EXPONENT {
                let psi = (-e).exp();
                for (r, o) in out.iter_mut().enumerate() {
                    *o += weights[r * w + i] * psi;
                }
                den += psi;
            }
        }
        for (r, o) in out.iter_mut().enumerate() {
            *o = if den > 0.0 {
                *o / den
            } else {
                self.nearest_weight(s, &weights[r * w..(r + 1) * w])
            };
        }
    }

    /// Outside every kernel's support the normalised sum tends to the nearest kernel's weight
    /// (the limit of the ratio); using that keeps the forcing continuous instead of dropping to 0.
    fn nearest_weight(&self, s: f64, weights: &[f64]) -> f64 {
        let last = self.centres.len() - 1;
        if s >= self.centres[0] {
            weights[0]
        } else if s <= self.centres[last] {
            weights[last]
        } else {
            // Unreachable for overlap-built widths (neighbours overlap), kept for safety.
            let i = self.centres.iter().position(|&c| c < s).unwrap_or(last);
            weights[i]
        }
    }

    /// Normalised activations `psi_i(s) / sum_j psi_j(s)` written into `out` (length W); the
    /// features of the regression.
    pub fn activations(&self, s: f64, out: &mut [f64]) {
        let mut den = 0.0;
        for i in 0..self.centres.len() {
            let d = s - self.centres[i];
            let e = self.widths[i] * d * d;
            out[i] = if e < CUTOFF_EXPONENT { (-e).exp() } else { 0.0 };
            den += out[i];
        }
        if den > 0.0 {
            for o in out.iter_mut() {
                *o /= den;
            }
        } else {
            let last = self.centres.len() - 1;
            let i = if s >= self.centres[0] { 0 } else { last };
            out[i] = 1.0;
        }
    }

    /// Raw (unnormalised) kernel value `psi_i(s)`, used by locally weighted regression.
    pub fn kernel(&self, i: usize, s: f64) -> f64 {
        let d = s - self.centres[i];
        (-self.widths[i] * d * d).exp()
    }
}

/// Von Mises kernels `Gamma_i(phi) = exp(h (cos(phi - b_i) - 1))` of eq (5), centres evenly spaced
/// over one period, `b_i = 2 pi i / W`, one common width `h`.
#[derive(Debug, Clone, PartialEq)]
pub struct VonMisesBasis {
    centres: Vec<f64>,
    width: f64,
    overlap: f64,
}

impl VonMisesBasis {
    /// `n_basis` kernels over `[0, 2 pi)`, neighbours crossing at `overlap`.
    pub fn new(n_basis: usize, overlap: f64) -> Result<Self> {
        check_n_basis(n_basis)?;
        check_overlap(overlap)?;
        let w = n_basis as f64;
        let centres = (0..n_basis)
            .map(|i| 2.0 * std::f64::consts::PI * i as f64 / w)
            .collect();
        // exp(h (cos(delta/2) - 1)) = overlap  =>  h = ln(overlap) / (cos(delta/2) - 1).
        // A single kernel (delta = 2 pi) gets cos(pi) - 1 = -2.
        let delta = 2.0 * std::f64::consts::PI / w;
        let width = overlap.ln() / ((0.5 * delta).cos() - 1.0);
        Ok(VonMisesBasis {
            centres,
            width,
            overlap,
        })
    }

    /// Number of kernels W.
    pub fn len(&self) -> usize {
        self.centres.len()
    }

    /// Always false.
    pub fn is_empty(&self) -> bool {
        self.centres.is_empty()
    }

    /// Centres `b_i` in rad.
    pub fn centres(&self) -> &[f64] {
        &self.centres
    }

    /// The common width `h` (dimensionless).
    pub fn width(&self) -> f64 {
        self.width
    }

    /// The overlap the width was built from.
    pub fn overlap(&self) -> f64 {
        self.overlap
    }

    /// Raw (unnormalised) kernel value `Gamma_i(phi)`, used by locally weighted regression.
    pub fn kernel(&self, i: usize, phi: f64) -> f64 {
        let e = self.width * (1.0 - (phi - self.centres[i]).cos());
        (-e).exp()
    }

    /// `sum_i w_i Gamma_i(phi) / sum_i Gamma_i(phi)`. The maximum kernel is 1 (cos = 1), so the
    /// denominator never vanishes and no cutoff fallback is needed.
    #[inline]
    pub fn weighted_mean(&self, phi: f64, weights: &[f64]) -> f64 {
        let mut num = 0.0;
        let mut den = 0.0;
        for i in 0..self.centres.len() {
            let e = self.width * (1.0 - (phi - self.centres[i]).cos());
            if e < CUTOFF_EXPONENT {
                let g = (-e).exp();
                num += weights[i] * g;
                den += g;
            }
        }
        num / den
    }

    /// [`VonMisesBasis::weighted_mean`] of several weight rows at one phase, each kernel
    /// evaluated once (see [`GaussianBasis::weighted_means`]); bit for bit the same results.
    #[inline]
    pub fn weighted_means(&self, phi: f64, weights: &[f64], out: &mut [f64]) {
        let w = self.centres.len();
        out.iter_mut().for_each(|o| *o = 0.0);
        let mut den = 0.0;
        for i in 0..w {
            let e = self.width * (1.0 - (phi - self.centres[i]).cos());
            if e < CUTOFF_EXPONENT {
                let g = (-e).exp();
                for (r, o) in out.iter_mut().enumerate() {
                    *o += weights[r * w + i] * g;
                }
                den += g;
            }
        }
        out.iter_mut().for_each(|o| *o /= den);
    }

    /// Normalised activations into `out` (length W).
    pub fn activations(&self, phi: f64, out: &mut [f64]) {
        let mut den = 0.0;
        for i in 0..self.centres.len() {
            let e = self.width * (1.0 - (phi - self.centres[i]).cos());
            out[i] = if e < CUTOFF_EXPONENT { (-e).exp() } else { 0.0 };
            den += out[i];
        }
        for o in out.iter_mut() {
            *o /= den;
        }
    }
}
