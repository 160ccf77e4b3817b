//! Single-robot Dynamic Movement Primitives: discrete (eqs 1-4) and periodic (eqs 5-8), with
//! tracking feedback (eqs 12-14), learned from demonstrations.
//!
//! - [`canonical`]: the phases `s` and `phi` and their slowing hook.
//! - [`basis`]: Gaussian and von Mises kernels.
//! - [`DiscreteDmp`], [`PeriodicDmp`]: one robot's DMPs over n DoFs, both a [`Dmp`] over a
//!   [`Shape`].
//! - [`DemoStream`]: learning a discrete DMP by LWPR while its demonstration is recorded.
//! - [`learn`]: demonstrations, finite differences, regressions, frequency estimation.
//! - [`lwpr`]: incremental locally weighted regression of the forcing term (the paper's learner).

pub mod basis;
mod cache;
pub mod canonical;
pub(crate) mod discrete;
mod forcing;
pub mod learn;
pub mod lwpr;
mod params;
mod periodic;
mod primitive;
mod rollout;
mod shape;
mod stream;

pub(crate) use cache::ForcingCache;
pub(crate) use discrete::{check_fit, residual_rms};
pub use discrete::{DiscreteDmp, DiscreteParams, FitOptions, FitReport, POOR_FIT};
pub use forcing::{ForcingModel, LwprForcing};
pub use learn::{Demo, Regression};
pub use params::{Execution, Feedback, Formulation, PhaseMode, Transformation};
pub use periodic::{PeriodicDmp, PeriodicFitOptions, PeriodicParams};
pub use primitive::Dmp;
pub(crate) use primitive::{combine_slowing, dmp_derivative};
// The cooperative parts once kept here, at their old paths for code written against them; they
// live in `crate::cooperative` (the cooperative law builds on this module, not the reverse).
#[allow(unused_imports)]
pub(crate) use crate::cooperative::phase_sync;
pub use rollout::{
    check_record_every, check_record_size, check_recording, is_recorded, recorded_rows, Rollout,
    MAX_RECORD_EVERY, MAX_RECORD_VALUES,
};
pub use shape::{DiscreteShape, PeriodicShape, Shape};
pub use stream::{DemoStream, StreamOptions};
// Live state for saving (io)
pub(crate) use primitive::LiveState;
