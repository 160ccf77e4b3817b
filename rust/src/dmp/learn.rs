//! Learning the forcing weights from demonstrations.
//!
//! A demonstration is positions `y(t)` of shape `(T, n)` (velocities and accelerations given, or
//! taken by finite differences, [`gradient`]). From it the *target forcing* is what the forcing
//! term must be for the transformation system to reproduce the demonstration exactly:
//!
//! ```text
//! forcing*(t) = tau^2 y'' - alpha (beta (g - y) - tau y')            (eq 1 solved for f)
//! ```
//!
//! The weights then solve a regression of that target on the basis features, per DoF:
//!
//! - [`Regression::Ridge`] (default): global least squares on the normalised features
//!   (`sum w psi / sum psi` is linear in w), with a small ridge `lambda` relative to the mean
//!   diagonal of the normal matrix. It reproduces smooth demonstrations best.
//! - [`Regression::Lwr`]: locally weighted regression, one independent weighted least-squares fit
//!   per kernel (Schaal and Atkeson; Ijspeert et al. 2013, eq 2.14). Cheaper and local, slightly
//!   less accurate because the normalisation couples neighbouring kernels.
//! - [`Regression::Lwpr`]: incremental LWPR (the paper's learner, [`super::lwpr`]), discrete DMPs
//!   only: the receptive fields replace the Gaussian basis (see [`super::ForcingModel`]). Periodic
//!   DMPs are batch-only (ridge or LWR).

use super::lwpr::LwprParams;
use crate::error::{check, Error, Result};
use nalgebra::{DMatrix, DVector};

/// Which regression fits the weights.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Regression {
    /// Global ridge regression; `lambda` (dimensionless, >= 0) is relative to the mean diagonal of
    /// the normal matrix. Default `1e-9`.
    Ridge {
        /// Relative ridge.
        lambda: f64,
    },
    /// Locally weighted regression per kernel.
    Lwr,
    /// LWPR, one pass over the samples in time order (discrete DMPs only).
    Lwpr(LwprParams),
}

impl Default for Regression {
    fn default() -> Self {
        Regression::Ridge { lambda: 1e-9 }
    }
}

impl Regression {
    /// Parses `"ridge"` (default lambda), `"lwr"` and `"lwpr"` (default parameters).
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "ridge" => Ok(Regression::default()),
            "lwr" => Ok(Regression::Lwr),
            "lwpr" => Ok(Regression::Lwpr(LwprParams::default())),
            other => Err(Error::invalid(
                "regression",
                "one of 'ridge', 'lwr', 'lwpr'",
                format!("'{other}'"),
            )),
        }
    }

    /// Validates lambda or the LWPR parameters.
    pub fn validate(&self) -> Result<()> {
        match self {
            Regression::Ridge { lambda } => {
                check::non_negative("lambda", *lambda)?;
            }
            Regression::Lwr => {}
            Regression::Lwpr(p) => p.validate()?,
        }
        Ok(())
    }
}

/// One demonstration: `t` (T samples, s, strictly increasing), `y` (T x n, m, row-major), and
/// optionally velocities and accelerations of the same shape.
#[derive(Debug, Clone, PartialEq)]
pub struct Demo {
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Positions, row-major `T x n`.
    pub y: Vec<f64>,
    /// Velocities (m/s); finite differences of `y` when not given.
    pub yd: Vec<f64>,
    /// Accelerations (m/s^2); finite differences of `yd` when not given.
    pub ydd: Vec<f64>,
    /// Number of DoFs n.
    pub n_dims: usize,
}

impl Demo {
    /// Validates and completes a demonstration. `name` prefixes error messages (`"demos[1]"`).
    pub fn new(
        name: &str,
        t: &[f64],
        y: &[f64],
        n_dims: usize,
        yd: Option<&[f64]>,
        ydd: Option<&[f64]>,
    ) -> Result<Demo> {
        if n_dims == 0 {
            return Err(Error::invalid(
                format!("{name}.y"),
                "at least one column",
                0,
            ));
        }
        let len = t.len();
        if len < 3 {
            return Err(Error::invalid(
                format!("{name}.t"),
                "at least 3 samples",
                format!("{len} samples"),
            ));
        }
        check::all_finite(&format!("{name}.t"), t)?;
        if let Some(i) = t.windows(2).position(|w| w[1] <= w[0]) {
            return Err(Error::invalid(
                format!("{name}.t"),
                "strictly increasing times",
                format!("t[{}] = {} after t[{}] = {}", i + 1, t[i + 1], i, t[i]),
            ));
        }
        let shape_of = |v: &[f64]| format!("{} values for shape ({len}, {n_dims})", v.len());
        for (field, v) in [("y", Some(y)), ("yd", yd), ("ydd", ydd)] {
            if let Some(v) = v {
                if v.len() != len * n_dims {
                    return Err(Error::invalid(
                        format!("{name}.{field}"),
                        format!("shape ({len}, {n_dims})"),
                        shape_of(v),
                    ));
                }
                check::all_finite(&format!("{name}.{field}"), v)?;
            }
        }
        let yd = match yd {
            Some(v) => v.to_vec(),
            None => gradient(t, y, n_dims),
        };
        let ydd = match ydd {
            Some(v) => v.to_vec(),
            None => gradient(t, &yd, n_dims),
        };
        Ok(Demo {
            t: t.to_vec(),
            y: y.to_vec(),
            yd,
            ydd,
            n_dims,
        })
    }

    /// Number of samples T.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Always false (a demo has at least 3 samples).
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Duration `t[T-1] - t[0]` (s).
    pub fn duration(&self) -> f64 {
        self.t[self.t.len() - 1] - self.t[0]
    }

    /// Position of DoF `k` at sample `i`.
    pub fn at(&self, i: usize, k: usize) -> f64 {
        self.y[i * self.n_dims + k]
    }
}

/// The derivative of the parabola through `(0, a)`, `(h1, b)`, `(h1 + h2, c)` at its first
/// (`which = 0`), middle (1) or last (2) point: the three-point formulas on a non-uniform grid.
pub(crate) fn three_point(h1: f64, h2: f64, a: f64, b: f64, c: f64, which: usize) -> f64 {
    match which {
        0 => {
            -(2.0 * h1 + h2) / (h1 * (h1 + h2)) * a + (h1 + h2) / (h1 * h2) * b
                - h1 / (h2 * (h1 + h2)) * c
        }
        1 => -h2 / (h1 * (h1 + h2)) * a + (h2 - h1) / (h1 * h2) * b + h1 / (h2 * (h1 + h2)) * c,
        _ => {
            h2 / (h1 * (h1 + h2)) * a - (h1 + h2) / (h1 * h2) * b
                + (2.0 * h2 + h1) / (h2 * (h1 + h2)) * c
        }
    }
}

/// Finite differences on a possibly non-uniform grid, per column of a row-major `T x n` array:
/// the second-order three-point formula inside, **first-order** one-sided differences at both
/// ends (numpy's `gradient` with `edge_order=1`).
///
/// Why first order at the ends (docs/learning.md): the target forcing of a discrete DMP needs
/// `y''`, taken as the gradient of the gradient. On a uniform grid with white sensor noise of
/// standard deviation `sigma`, the second-order one-sided formulas give the first sample an
/// acceleration `(5 y0 - 11 y1 + 7 y2 - y3) / (4 h^2)`, noise `3.5 sigma / h^2`; first-order ends
/// give `(y0 - 2 y1 + y2) / (2 h^2)`, noise `1.2 sigma / h^2` (inside: `0.61 sigma / h^2`). The first
/// kernel of the basis (`s = 1`) is above half height only over the first 1 % of the movement at
/// 50 kernels (under one sample of a 1.2 s demonstration at 60 Hz, 14 at 500 Hz over 1.4 s), so
/// its weight, the DMP's initial acceleration, took that noise, and the replay integrated it
/// over the whole movement: on the hard set (`tests/demos_hard.py`) the worst relative RMS error of
/// a 50-kernel ridge fit fell from 10.5 % to 2.9 % with this change, the mean from 1.9 % to 0.95 %;
/// on the same strokes without noise both schemes give the same errors. The price is an O(h) bias
/// at the two end samples of a noise-free demonstration (their derivatives are those of the
/// neighbouring interval), which the fit does not see.
pub fn gradient(t: &[f64], y: &[f64], n: usize) -> Vec<f64> {
    let len = t.len();
    let mut out = vec![0.0; y.len()];
    for k in 0..n {
        let v = |i: usize| y[i * n + k];
        out[k] = (v(1) - v(0)) / (t[1] - t[0]);
        for i in 1..len - 1 {
            let (h1, h2) = (t[i] - t[i - 1], t[i + 1] - t[i]);
            out[i * n + k] = three_point(h1, h2, v(i - 1), v(i), v(i + 1), 1);
        }
        let last = len - 1;
        out[last * n + k] = (v(last) - v(last - 1)) / (t[last] - t[last - 1]);
    }
    out
}

/// A design for the regression: per sample, the normalised activations times the feature scale
/// (`s` for discrete, 1 for periodic), and raw kernel values for LWR.
pub(crate) struct Design {
    /// Rows x W normalised features (already multiplied by the scale).
    pub features: Vec<f64>,
    /// Rows x W raw kernel values (LWR weights).
    pub kernels: Vec<f64>,
    /// Per-row scale `xi` (the input multiplying w in the forcing).
    pub scale: Vec<f64>,
    /// Kernels per row.
    pub width: usize,
}

/// Solves for `n_dims x W` weights given the design and targets `rows x n_dims`.
pub(crate) fn solve(
    design: &Design,
    targets: &[f64],
    n_dims: usize,
    regression: Regression,
) -> Result<Vec<f64>> {
    regression.validate()?;
    let w = design.width;
    let rows = design.scale.len();
    let mut weights = vec![0.0; n_dims * w];
    match regression {
        Regression::Ridge { lambda } => {
            let mut a = DMatrix::<f64>::zeros(w, w);
            let mut b = DMatrix::<f64>::zeros(w, n_dims);
            for r in 0..rows {
                let phi = &design.features[r * w..(r + 1) * w];
                // Features are sparse (the kernel cutoff); skip zeros to keep this near O(rows W).
                for i in 0..w {
                    if phi[i] == 0.0 {
                        continue;
                    }
                    for j in i..w {
                        a[(i, j)] += phi[i] * phi[j];
                    }
                    for k in 0..n_dims {
                        b[(i, k)] += phi[i] * targets[r * n_dims + k];
                    }
                }
            }
            for i in 0..w {
                for j in 0..i {
                    a[(i, j)] = a[(j, i)];
                }
            }
            let mean_diag = (0..w).map(|i| a[(i, i)]).sum::<f64>() / w as f64;
            // A kernel no sample activates would make the matrix singular; a tiny absolute floor
            // pins its weight to 0 instead.
            let ridge = lambda * mean_diag + 1e-300_f64.max(mean_diag * 1e-15);
            for i in 0..w {
                a[(i, i)] += ridge;
            }
            let chol = a.cholesky().ok_or_else(|| {
                Error::invalid(
                    "demos",
                    "a demonstration that excites the kernels (the normal matrix is singular)",
                    "a degenerate demonstration",
                )
            })?;
            let sol = chol.solve(&b);
            for k in 0..n_dims {
                for i in 0..w {
                    weights[k * w + i] = sol[(i, k)];
                }
            }
        }
        Regression::Lwpr(_) => {
            return Err(Error::invalid(
                "regression",
                "'ridge' or 'lwr' for a periodic DMP (LWPR is implemented for discrete DMPs)",
                "'lwpr'",
            ))
        }
        Regression::Lwr => {
            for i in 0..w {
                let mut den = 0.0;
                let mut num = DVector::<f64>::zeros(n_dims);
                for r in 0..rows {
                    let psi = design.kernels[r * w + i];
                    let xi = design.scale[r];
                    den += psi * xi * xi;
                    for k in 0..n_dims {
                        num[k] += psi * xi * targets[r * n_dims + k];
                    }
                }
                for k in 0..n_dims {
                    weights[k * w + i] = if den > 0.0 { num[k] / den } else { 0.0 };
                }
            }
        }
    }
    if let Some(i) = weights.iter().position(|v| !v.is_finite()) {
        return Err(Error::invalid(
            "demos",
            "a demonstration the regression can fit",
            format!("a non-finite weight at index {i}"),
        ));
    }
    Ok(weights)
}

/// Estimates the fundamental angular frequency (rad/s) of a periodic demonstration.
///
/// A coarse period comes from the autocorrelation of the mean-free signal summed over DoFs (the
/// highest peak after the first zero crossing). The autocorrelation's peak is biased by the
/// window's ends, so the frequency is then refined by golden-section search on the residual of a
/// least-squares Fourier series (6 harmonics) fitted to the whole demonstration: for a periodic
/// signal that residual is smallest at the true frequency. Needs at least about 1.5 cycles.
pub fn estimate_frequency(demo: &Demo) -> Result<f64> {
    let n = demo.n_dims;
    let m = demo.len().min(4096);
    let t0 = demo.t[0];
    let h = demo.duration() / (m - 1) as f64;
    // Uniform resampling by linear interpolation.
    let mut u = vec![0.0; m * n];
    let mut j = 0;
    for i in 0..m {
        let ti = t0 + i as f64 * h;
        while j + 2 < demo.len() && demo.t[j + 1] < ti {
            j += 1;
        }
        let (ta, tb) = (demo.t[j], demo.t[j + 1]);
        let a = ((ti - ta) / (tb - ta)).clamp(0.0, 1.0);
        for k in 0..n {
            u[i * n + k] = (1.0 - a) * demo.at(j, k) + a * demo.at(j + 1, k);
        }
    }
    for k in 0..n {
        let mean = (0..m).map(|i| u[i * n + k]).sum::<f64>() / m as f64;
        (0..m).for_each(|i| u[i * n + k] -= mean);
    }
    let max_lag = (2 * m) / 3;
    let mut r = vec![0.0; max_lag + 1];
    for (lag, rl) in r.iter_mut().enumerate() {
        let mut acc = 0.0;
        for i in 0..m - lag {
            for k in 0..n {
                acc += u[i * n + k] * u[(i + lag) * n + k];
            }
        }
        *rl = acc / (m - lag) as f64;
    }
    let fail = || {
        Error::invalid(
            "omega",
            "a given frequency, or a demonstration of at least 1.5 cycles to estimate it from",
            "a demonstration whose period could not be found",
        )
    };
    if r[0] <= 0.0 {
        return Err(fail());
    }
    let first_neg = r.iter().position(|&v| v < 0.0).ok_or_else(fail)?;
    let (mut best, mut best_v) = (0, f64::NEG_INFINITY);
    for lag in first_neg..max_lag {
        if r[lag] > best_v && r[lag] >= r[lag - 1] && r[lag] >= r[lag + 1] {
            best = lag;
            best_v = r[lag];
        }
    }
    if best == 0 || best_v <= 0.0 {
        return Err(fail());
    }
    let coarse = 2.0 * std::f64::consts::PI / (best as f64 * h);
    let times: Vec<f64> = (0..m).map(|i| i as f64 * h).collect();
    let cost = |omega: f64| fourier_residual(&times, &u, n, omega, 6);
    // Golden-section search over +-10 % of the coarse estimate (its error is a few per cent).
    let inv_phi = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (0.9 * coarse, 1.1 * coarse);
    let mut c = b - inv_phi * (b - a);
    let mut d = a + inv_phi * (b - a);
    let (mut fc, mut fd) = (cost(c), cost(d));
    for _ in 0..60 {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - inv_phi * (b - a);
            fc = cost(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + inv_phi * (b - a);
            fd = cost(d);
        }
    }
    Ok(0.5 * (a + b))
}

/// Sum of squared residuals of the least-squares fit of `1, cos(h w t), sin(h w t)` (h = 1..H) to
/// every column of the row-major `m x n` signal `u`.
fn fourier_residual(times: &[f64], u: &[f64], n: usize, omega: f64, harmonics: usize) -> f64 {
    let p = 2 * harmonics + 1;
    let mut ata = DMatrix::<f64>::zeros(p, p);
    let mut atb = DMatrix::<f64>::zeros(p, n);
    let mut row = vec![0.0; p];
    for (i, &t) in times.iter().enumerate() {
        row[0] = 1.0;
        for h in 1..=harmonics {
            let (s, c) = (h as f64 * omega * t).sin_cos();
            row[2 * h - 1] = c;
            row[2 * h] = s;
        }
        for a in 0..p {
            for b in a..p {
                ata[(a, b)] += row[a] * row[b];
            }
            for k in 0..n {
                atb[(a, k)] += row[a] * u[i * n + k];
            }
        }
    }
    for a in 0..p {
        for b in 0..a {
            ata[(a, b)] = ata[(b, a)];
        }
    }
    let total: f64 = u.iter().map(|v| v * v).sum();
    match ata.cholesky() {
        // residual = |u|^2 - b^T (A^T A)^-1 b, summed over columns
        Some(ch) => {
            let sol = ch.solve(&atb);
            let explained: f64 = (0..p)
                .map(|a| (0..n).map(|k| sol[(a, k)] * atb[(a, k)]).sum::<f64>())
                .sum();
            total - explained
        }
        None => total,
    }
}
