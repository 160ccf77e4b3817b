//! What represents the shape function `F(s)` of a discrete DMP (eq 3): normalised RBF weights
//! (batch ridge or LWR) or LWPR models (batch or streamed). Either way the DMP steps through the
//! same code: [`super::DiscreteShape::shape_function`] dispatches on [`ForcingModel`].

use super::lwpr::Lwpr;
use super::params::Formulation;

/// The representation of `F(s)` in a [`super::DiscreteShape`].
#[derive(Debug, Clone, PartialEq, Default)]
pub enum ForcingModel {
    /// `F(s) = s sum_i w_i psi_i(s) / sum_i psi_i(s)` with the shape's Gaussian basis and weights
    /// (eq 3). Default; writing the weights selects it.
    #[default]
    Rbf,
    /// LWPR models, one per DoF (see [`LwprForcing`]).
    Lwpr(LwprForcing),
}

/// `F(s)` learned by LWPR, one model per DoF.
///
/// Each model learns `P_k(u)` over the *canonical time* `u = -ln(s) / gamma` (`t / tau` along an
/// unslowed movement; a monotone change of the phase variable that spaces the fields evenly in
/// time, as the Gaussian basis spaces its centres evenly in `ln s`). With `c(s) = 1 - s` for the
/// Pastor formulation and 1 otherwise:
///
/// ```text
/// F_k(s) = a_k P_k(u(s)) - b_k c(s)                        for s >= s_end
/// F_k(s) = F_k(s_end) s / s_end                            for s <  s_end (after the demonstration)
/// ```
///
/// A batch fit learns the target `F*` itself (`a = 1`, `b = 0`). A streamed demonstration does
/// not know its goal while it is recorded, so its models learn the goal-free part
/// `q = tau^2 y'' + alpha tau y' + alpha beta (y - x0)` of the target and the goal enters through
/// `a` and `b` when the stream ends (`b = alpha beta (g - x0)`; `a = 1/(g - x0)`, `b = alpha beta`
/// for the Ijspeert formulation). Past the last demonstrated phase `F` decays linearly in `s` to
/// 0, as the RBF forcing `s sum w psi / sum psi` does once the normalised sum has settled on its
/// last weight, so the DMP converges to its goal. (Learning `F/s` instead, as eq 3 is written,
/// would make the streamed target grow as `b / s`, an exponential in `u` that locally linear
/// fields fit poorly: 6 % path errors against 0.3 % in `tests/lwpr.rs`.)
#[derive(Debug, Clone, PartialEq)]
pub struct LwprForcing {
    pub(crate) models: Vec<Lwpr>,
    pub(crate) gain: Vec<f64>,
    pub(crate) offset: Vec<f64>,
    /// Whether the offset is shaped `1 - s` (Pastor) rather than constant.
    pub(crate) offset_decays: bool,
    /// `gamma` of the canonical system the models were learned with.
    pub(crate) gamma: f64,
    /// The phase of the last demonstrated sample.
    pub(crate) s_end: f64,
}

impl LwprForcing {
    pub(crate) fn new(
        models: Vec<Lwpr>,
        gain: Vec<f64>,
        offset: Vec<f64>,
        formulation: Formulation,
        gamma: f64,
        s_end: f64,
    ) -> Self {
        LwprForcing {
            models,
            gain,
            offset,
            offset_decays: formulation == Formulation::Pastor2009,
            gamma,
            s_end,
        }
    }

    /// The model of DoF `k`.
    pub fn model(&self, k: usize) -> &Lwpr {
        &self.models[k]
    }

    /// All models (one per DoF).
    pub fn models(&self) -> &[Lwpr] {
        &self.models
    }

    /// The phase below which `F` decays linearly (the end of the demonstration).
    pub fn s_end(&self) -> f64 {
        self.s_end
    }

    /// Gains `a_k` and offsets `b_k` of the formula above.
    pub fn gain_offset(&self) -> (&[f64], &[f64]) {
        (&self.gain, &self.offset)
    }

    /// `F_k(s)`: one logarithm and a few field evaluations (the fields near `u`).
    #[inline]
    pub fn shape_function(&self, k: usize, s: f64) -> f64 {
        if s >= self.s_end {
            self.inside(k, s)
        } else {
            self.inside(k, self.s_end) * (s / self.s_end)
        }
    }

    #[inline]
    fn inside(&self, k: usize, s: f64) -> f64 {
        let u = -s.ln() / self.gamma;
        let c = if self.offset_decays { 1.0 - s } else { 1.0 };
        self.gain[k] * self.models[k].predict_mean(u) - self.offset[k] * c
    }
}
