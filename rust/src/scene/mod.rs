//! The physics scene of the paper's Section IV: impedance-controlled end-effectors (eq 11) in a
//! rapier3d-f64 world, two carrying a rigid beam on rotationally free grips (Section IV-D), N >= 3
//! carrying a plate ([`PlateConfig`]), or moving free (Fig. 4), with scheduled pushes, holds and cooperation switches (Figs. 4, 5), and
//! every step recorded for plotting. [`Experiment`] closes the loop with a DMP planner (Fig. 1);
//! [`run_experiment_with`] runs it for a duration with a ramp and a planner trace, the one
//! driver of that loop (the Python `run_experiment` calls it).
//!
//! rapier is used in this folder only, and named in `world.rs` (beam, world), `point_mass.rs`
//! and `arm.rs` (the two end-effector models) only; the rest of the crate sees nalgebra vectors and flat
//! `f64` records. `SceneConfig::robot` picks the model: [`Robot::Point`] (the reference) or
//! [`Robot::Arm`], arms under Cartesian impedance control ([`ArmConfig`]): the built-in 7-DoF
//! LWR-like arm or any serial arm read from URDF ([`ArmModel::from_urdf`]).
//!
//! ```
//! use coopdmp::impedance::DesiredState;
//! use coopdmp::scene::{Scene, SceneConfig, Timeline};
//!
//! let config = SceneConfig::default(); // paper gains, 0.5 m beam, no gravity, dt = 1 ms
//! let desired: Vec<_> = config.start.iter().copied().map(DesiredState::at_rest).collect();
//! let mut scene = Scene::new(config, Timeline::default()).unwrap();
//! for _ in 0..100 {
//!     scene.step(&desired).unwrap();
//! }
//! assert_eq!(scene.records().len(), 100);
//! ```

mod arm;
mod arm_config;
mod arm_control;
mod arm_kinematics;
mod arm_model;
mod arm_urdf;
mod config;
mod end_effector;
mod experiment;
mod plate;
mod point_mass;
mod record;
mod run;
mod stepping;
mod timeline;
mod trace;
mod welded;
mod world;

pub use arm_config::{ArmConfig, Robot, ARM_JOINTS};
pub use arm_kinematics::arm_points;
pub use arm_model::{ArmJoint, ArmLink, ArmModel, LWR_LINK_MASSES, MAX_ARM_JOINTS};
pub use config::{BeamConfig, Grip, SceneConfig, END_EFFECTORS, STANDARD_GRAVITY};
pub use experiment::{DesiredSource, Experiment};
pub use plate::PlateConfig;
pub use record::{PoseRecord, Record, Records};
pub use run::{
    run_experiment, run_experiment_with, ExperimentError, ExperimentOptions, ExperimentRun,
};
pub use stepping::{Scene, MAX_GRIP_SPEED};
pub use timeline::{Hold, Push, Timeline};
pub use trace::PlannerTrace;

/// Re-exported for [`Experiment::set_coupling`]; defined with the team.
pub use crate::team::CouplingSource;

/// Re-exported for callers of [`Scene::step`] and [`Scene::step_pose`]; defined with the
/// impedance law.
pub use crate::impedance::{DesiredOrientation, DesiredState, RotationalGains};
