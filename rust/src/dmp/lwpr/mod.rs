//! Locally Weighted Projection Regression for a one-dimensional input: the learner the paper
//! uses for the forcing term (eq 3: "weights, centres and radii ... determined during the
//! learning process using LWPR \[14\]").
//!
//! LWPR (Vijayakumar, D'Souza, Schaal, Neural Computation 17(12), 2005) covers the input with
//! receptive fields, each a locally linear model learned incrementally by recursive least squares
//! with forgetting, whose width (distance metric `D`) is adapted by gradient descent on a
//! penalised leave-one-out cost. With one input its projection regression has a single direction,
//! the input itself, so the model is Schaal and Atkeson's RFWR (Neural Computation 10(8), 1998);
//! this module implements that from the papers' equations (see `field.rs`).
//!
//! - A sample that activates no field above `w_gen` creates a field centred on it.
//! - Every active field updates its local model and its `D`; narrow fields gather where the
//!   function curves more than the noise hides, so fields are denser there.
//! - Two fields activated above `w_prune` by one sample are merged by dropping the narrower.
//! - The prediction is the activation-weighted mean of the local models, with a confidence bound.
//!
//! Updates do not allocate once the fields exist ([`Lwpr::new`] preallocates; creating a field
//! may). Prediction visits only the fields near the input (binary search over sorted centres),
//! so a DMP step stays cheap whatever the number of fields.
//!
//! In a DMP the input is the *canonical time* `u = -ln(s) / gamma` (equal to `t / tau` along an
//! unslowed movement), a monotone change of the phase variable that spreads the samples of a
//! uniformly sampled demonstration evenly, as the Gaussian basis spaces its centres evenly in
//! `ln s` (see [`super::ForcingModel`]).
//!
//! ```
//! use coopdmp::dmp::lwpr::{Lwpr, LwprParams};
//!
//! let mut model = Lwpr::new(LwprParams::default(), 64)?;
//! for i in 0..2000 {
//!     let x = (i % 200) as f64 / 199.0;
//!     model.update(x, (6.0 * x).sin())?;
//! }
//! let (y, conf) = model.predict(0.5);
//! assert!((y - 3f64.sin()).abs() < 0.02 && conf < 0.05);
//! # Ok::<(), coopdmp::Error>(())
//! ```

mod field;
mod model;
mod params;

pub use field::{Field, CUTOFF_EXPONENT, MIN_DATA_FOR_D, P0_OFFSET, P0_SLOPE};
pub use model::{FieldInfo, Lwpr, MAX_FIELDS};
pub use params::LwprParams;
