//! What a scene is built from: the gains of eq (11), the end-effectors (N >= 1; two or more
//! carry), the carried object (a beam for two, a plate for three or more), gravity, the time
//! step. Public fields, `Default`, one `validate` that names the bad field.

use nalgebra::Vector3;

use super::arm_config::Robot;
use super::plate::PlateConfig;
use crate::error::{check, Error, Result};
use crate::impedance::{ImpedanceGains, RotationalGains};

/// Number of end-effectors of the default scene (and of a beam, and of the arms): the paper's two
/// KUKA LWR arms. A scene with a plate has as many as the plate has grips
/// ([`SceneConfig::n_agents`]).
pub const END_EFFECTORS: usize = 2;

/// Standard gravity (m/s²), for `SceneConfig::gravity = Vector3::new(0.0, 0.0, -STANDARD_GRAVITY)`.
pub const STANDARD_GRAVITY: f64 = 9.81;

/// The carried object: a rigid beam of square cross-section whose two end points are held by the
/// end-effectors through rotationally free (spherical) joints, as in the paper's Section IV-D.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamConfig {
    /// Distance between the two grip points (m); the end-effectors start exactly this far apart.
    /// Typical 0.5 m.
    pub length: f64,
    /// Mass (kg). Its weight `m g` is what the grips carry when gravity is on. Typical 1 kg.
    pub mass: f64,
    /// Side of the square cross-section (m). Only enters the inertia: a box of `length x width x
    /// width` has `I_axis = m w² / 6` about its long axis and `m (L² + w²) / 12` across it; a
    /// non-zero width keeps the spin about the long axis well-posed. Typical 0.03 m.
    pub width: f64,
    /// Where the centre of mass sits along the beam (m, from the middle toward grip 1's end;
    /// within `(-length/2, length/2)`): a load off the middle. The inertia about it stays the
    /// box's. Default 0 (the middle).
    pub center_of_mass: f64,
}

impl Default for BeamConfig {
    /// A 0.5 m, 1 kg beam of 3 cm square section.
    fn default() -> Self {
        Self {
            length: 0.5,
            mass: 1.0,
            width: 0.03,
            center_of_mass: 0.0,
        }
    }
}

impl BeamConfig {
    /// Checks length, mass and width are finite and > 0, the mass within
    /// [`crate::MASS_RANGE`], the centre of mass finite and strictly between the grips.
    pub fn validate(&self) -> Result<()> {
        check::positive("beam.length", self.length)?;
        check::mass("beam.mass", self.mass)?;
        check::positive("beam.width", self.width)?;
        let c = self.center_of_mass;
        if !c.is_finite() || c.abs() >= self.length / 2.0 {
            return Err(Error::invalid(
                "beam.center_of_mass",
                format!(
                    "a finite offset (m) within (-{0}, {0}), between the grips",
                    self.length / 2.0
                ),
                c,
            ));
        }
        Ok(())
    }

    /// Principal moments of inertia (kg m²) about the beam's local x (long axis), y and z.
    pub fn principal_inertia(&self) -> Vector3<f64> {
        let (m, l, w) = (self.mass, self.length, self.width);
        let across = m * (l * l + w * w) / 12.0;
        Vector3::new(m * w * w / 6.0, across, across)
    }
}

/// How a grip holds the carried object.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Grip {
    /// A spherical joint: the grip point is held, the object turns freely about it (the paper's
    /// Section IV-D). The carriers' orientations play no part.
    #[default]
    Spherical,
    /// A fixed joint: the object is welded to the carrier, position and orientation. Each point
    /// carrier is then a rigid body of isotropic inertia `SceneConfig::rotation.inertia` under
    /// the 6-D impedance of eq (11) and [`RotationalGains`]; an arm (`Robot::Arm`, a beam only)
    /// tracks the desired orientation with `RotationalGains`' damping and stiffness and its own
    /// inertia in place of `I`. The object's wrench on each grip (force and moment) is recorded
    /// and split by the grasp matrix ([`crate::grasp::RigidGrasp`]).
    Rigid,
}

/// The whole scene. `Default`: the paper's gains, two end-effectors 0.5 m apart on the x axis
/// carrying the default beam, no gravity, dt = 1 ms. [`SceneConfig::with_plate`]: N >= 3
/// carriers holding a plate.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneConfig {
    /// Gains of eq (11). The mass must be isotropic, `M = m I`: the end-effector bodies get the
    /// mass `m`, so the closed loop realises (11) exactly. Paper: `M = 10 I`, `D = 120 I`,
    /// `K = 160 I`. Arms (`Robot::Arm`) use `D` and `K` and their own inertia for `M`.
    pub gains: ImpedanceGains,
    /// Initial positions of the grip points (m, world frame), one per end-effector (N >= 1, or >= 2 with an object);
    /// the end-effectors start at rest there. With a beam N = 2 and they must be `beam.length`
    /// apart; with a plate they must be its grip points moved rigidly (the same distances).
    pub start: Vec<Vector3<f64>>,
    /// The carried beam (two end-effectors), or `None` for free end-effectors (the paper's
    /// Fig. 4 run) or a plate.
    pub beam: Option<BeamConfig>,
    /// The carried plate (N >= 3 end-effectors, one per grip of the plate), or `None`. At most
    /// one of `beam` and `plate`.
    pub plate: Option<PlateConfig>,
    /// Gravity (m/s², world frame), e.g. `(0, 0, -9.81)`; zero turns it off. The end-effectors'
    /// own weight is compensated by the controller, only the beam's weight reaches the grips.
    pub gravity: Vector3<f64>,
    /// Fixed time step (s) of the physics and the recording. Typical 1e-3 s.
    pub dt: f64,
    /// Substeps per step, each of `dt / n` (rapier's `num_solver_iterations`, which is also its
    /// number of substeps). The recorded grip force is the mean over them (`world.rs`). More
    /// substeps: stiffer joints, a shorter ring after a force step, a force nearer the rigid
    /// beam's (first order in `dt / n`), at a cost about linear in `n`. Measured (point masses,
    /// error against the exact force; docs/architecture.md has the runs, and `tests/scene.rs`'s
    /// `accuracy_per_substep_count` prints the rows):
    ///
    /// | n  | stretch ring peak (of 2.4 N) | ring > 1 % for | steady  | hanging beam peak | spun beam (of 1.09 N) |
    /// |----|------------------------------|----------------|---------|-------------------|-----------------------|
    /// | 1  | 1.72 N                       | 23 ms          | 1.9e-4 N | 0.54 N           | 0.174 N               |
    /// | 2  | 1.30 N                       | 11 ms          | 4.8e-5 N | 0.081 N          | 0.087 N               |
    /// | 4  | 0.65 N                       | 6 ms           | 1.2e-5 N | 1.0e-3 N         | 0.043 N               |
    /// | 8  | 0.041 N                      | 2 ms           | 3.0e-6 N | 6.9e-6 N         | 0.021 N               |
    /// | 16 | 0.006 N                      | 0 ms           | 7.7e-7 N | 3.4e-6 N         | 0.011 N               |
    ///
    /// Default 8 for point masses ([`Robot::default_solver_iterations`],
    /// [`SceneConfig::for_robot`]): the fewest substeps whose ring after a force step stays
    /// within 2 % of the force and dies within 3 steps, and whose force on a turning beam is
    /// within 2 % of the rigid model's; a point-mass beam step costs about 1.5 times what it did
    /// at 4 (measured under load: 5.4, 6.2, 9.0, 13.2, 22.9 us at 1, 2, 4, 8, 16). Arms default
    /// to 2: most of an arm step is rapier rebuilding each arm's mass matrix once per substep,
    /// so its cost is about linear in `n` (under load: 50, 87, 161, 305 us at 1, 2, 4, 8); their
    /// stretch rings like the point masses' (1.12 N for 8 ms at 2, 0.056 N for 2 ms at 8), a
    /// fast turn's force at 2 is up to 0.70 N off 32 substeps' (0.91 N peak; 0.14 N at 8), and
    /// every arm test holds at 2 (`benches/arms.rs`). Raise it for arm runs whose forces matter
    /// during fast motion. Typical 8 (point masses), 2 (arms).
    pub solver_iterations: usize,
    /// Radius of the end-effector bodies (m); only sets their inertia, `2/5 m r²` (a solid ball).
    /// They carry no collider, so nothing collides in the scene. Typical 0.05 m. Unused by arms.
    pub end_effector_radius: f64,
    /// Desired grip distance `d12` (m) of the formation error `|x1 - x2| - d12`; `None` takes the
    /// beam length, or the start distance without a beam.
    pub desired_distance: Option<f64>,
    /// Number of steps the records are allocated for up front; stepping beyond grows them
    /// (one reallocation, amortised doubling). Typical `duration / dt`.
    pub capacity: usize,
    /// What carries each grip: the reference point masses (default) or articulated arms (the
    /// built-in 7-DoF arm or one from URDF) under Cartesian impedance control.
    pub robot: Robot,
    /// How the grips hold the object: spherical (default, the paper's) or rigid. Rigid grips
    /// need an object (a beam for arms) and take no holds.
    pub grip: Grip,
    /// The rotational impedance of rigid carriers (their inertia, damping and stiffness); unused
    /// with spherical grips. Default: the paper's translational dynamics about every axis.
    pub rotation: RotationalGains,
}

impl Default for SceneConfig {
    fn default() -> Self {
        let beam = BeamConfig::default();
        Self {
            gains: ImpedanceGains::paper(),
            start: vec![
                Vector3::new(-beam.length / 2.0, 0.0, 0.0),
                Vector3::new(beam.length / 2.0, 0.0, 0.0),
            ],
            beam: Some(beam),
            plate: None,
            gravity: Vector3::zeros(),
            dt: 1e-3,
            solver_iterations: Robot::Point.default_solver_iterations(),
            end_effector_radius: 0.05,
            desired_distance: None,
            capacity: 10_000,
            robot: Robot::Point,
            grip: Grip::Spherical,
            rotation: RotationalGains::default(),
        }
    }
}

/// The most solver iterations (= rapier substeps) per step: a bound so that a mistyped count is
/// an error, not a step that runs for hours (each iteration is a full constraint solve).
pub const MAX_SOLVER_ITERATIONS: usize = 1000;

impl SceneConfig {
    /// The defaults with `robot` and its number of substeps
    /// ([`Robot::default_solver_iterations`]).
    pub fn for_robot(robot: Robot) -> Self {
        Self {
            solver_iterations: robot.default_solver_iterations(),
            robot,
            ..Self::default()
        }
    }

    /// Free end-effectors (no beam, no plate) at `start` (N >= 1), otherwise the defaults.
    pub fn without_beam(start: impl Into<Vec<Vector3<f64>>>) -> Self {
        Self {
            start: start.into(),
            beam: None,
            ..Self::default()
        }
    }

    /// One point-mass end-effector per grip of `plate`, the plate lying flat with its area
    /// centroid at `center` (m, [`PlateConfig::grip_positions`]), otherwise the defaults.
    pub fn with_plate(plate: PlateConfig, center: Vector3<f64>) -> Self {
        Self {
            start: plate.grip_positions(&center),
            beam: None,
            plate: Some(plate),
            ..Self::default()
        }
    }

    /// Number of end-effectors N (the length of `start`).
    pub fn n_agents(&self) -> usize {
        self.start.len()
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<()> {
        self.gains.validate()?;
        let m = self.gains.scalar_mass().ok_or_else(|| {
            Error::invalid(
                "gains.mass",
                "an isotropic mass m I (one rigid body has one mass)",
                format!("{:?}", self.gains.mass.as_slice()),
            )
        })?;
        check::mass("gains.mass", m)?;
        let n = self.start.len();
        // One free end-effector is a robot for a single DMP; an object needs two grips or more.
        let fewest = if self.beam.is_none() && self.plate.is_none() {
            1
        } else {
            2
        };
        if !(fewest..=crate::grasp::MAX_GRIPS).contains(&n) {
            return Err(Error::invalid(
                "start",
                format!(
                    "{fewest} to {} grip positions{}",
                    crate::grasp::MAX_GRIPS,
                    if fewest == 1 {
                        ""
                    } else {
                        " (one per grip of the object)"
                    }
                ),
                format!("{n}"),
            ));
        }
        for (k, x) in self.start.iter().enumerate() {
            check::all_finite(&format!("start[{k}]"), x.as_slice())?;
        }
        check::all_finite("gravity", self.gravity.as_slice())?;
        check::positive("dt", self.dt)?;
        if self.solver_iterations == 0 {
            return Err(Error::invalid("solver_iterations", "an integer >= 1", 0));
        }
        // Regression: 1e9 iterations were accepted and the first step never ended.
        if self.solver_iterations > MAX_SOLVER_ITERATIONS {
            return Err(Error::invalid(
                "solver_iterations",
                format!("an integer <= {MAX_SOLVER_ITERATIONS} (MAX_SOLVER_ITERATIONS)"),
                self.solver_iterations,
            ));
        }
        check::positive("end_effector_radius", self.end_effector_radius)?;
        if self.beam.is_some() && self.plate.is_some() {
            return Err(Error::invalid(
                "plate",
                "None with a beam (one carried object)",
                "a plate and a beam",
            ));
        }
        if let Some(beam) = &self.beam {
            if n != 2 {
                return Err(Error::invalid(
                    "beam",
                    "a beam for two end-effectors (a plate for three or more)",
                    format!("{n} end-effectors"),
                ));
            }
            let span = (self.start[1] - self.start[0]).norm();
            beam.validate()?;
            // The joints would otherwise snap the grips together in the first step.
            if (span - beam.length).abs() > 1e-9 * beam.length {
                return Err(Error::invalid(
                    "start",
                    format!("grips beam.length = {} m apart", beam.length),
                    format!("{span} m"),
                ));
            }
        } else if let Some(plate) = &self.plate {
            plate.validate()?;
            let grips = plate.body().grips;
            if grips.len() != n {
                return Err(Error::invalid(
                    "start",
                    format!("{} grip positions, one per plate grip", grips.len()),
                    format!("{n}"),
                ));
            }
            let size = grips.iter().map(|g| g.norm()).fold(0.0, f64::max);
            for i in 0..n {
                for j in i + 1..n {
                    let (want, got) = (
                        (grips[i] - grips[j]).norm(),
                        (self.start[i] - self.start[j]).norm(),
                    );
                    if (want - got).abs() > 1e-9 * size {
                        return Err(Error::invalid(
                            "start",
                            format!("the plate's grips {i} and {j} {want} m apart (a rigid motion of plate.grips)"),
                            format!("{got} m"),
                        ));
                    }
                }
            }
        } else if n == 2 {
            if (self.start[1] - self.start[0]).norm() == 0.0 {
                return Err(Error::invalid(
                    "start",
                    "two distinct grip positions",
                    "both at the same point",
                ));
            }
        } else {
            for i in 0..n {
                for j in i + 1..n {
                    if (self.start[i] - self.start[j]).norm() == 0.0 {
                        return Err(Error::invalid(
                            format!("start[{i}], start[{j}]"),
                            "distinct grip positions",
                            "the same point",
                        ));
                    }
                }
            }
        }
        if self.grip == Grip::Rigid {
            self.rotation.validate()?;
            if self.beam.is_none() && self.plate.is_none() {
                return Err(Error::invalid(
                    "grip",
                    "Grip::Spherical without an object (a rigid grip holds a beam or a plate)",
                    "Grip::Rigid and no object",
                ));
            }
            if matches!(self.robot, Robot::Arm(_)) && self.beam.is_none() {
                return Err(Error::invalid(
                    "grip",
                    "a beam for arms to grip rigidly",
                    "Grip::Rigid with Robot::Arm and no beam",
                ));
            }
        }
        if let Some(d) = self.desired_distance {
            check::positive("desired_distance", d)?;
            if n != 2 {
                return Err(Error::invalid(
                    "desired_distance",
                    "None with N != 2 end-effectors (the start distances are the formation's)",
                    d,
                ));
            }
        }
        if let Robot::Arm(arm) = &self.robot {
            if n != 2 && self.plate.is_none() {
                return Err(Error::invalid(
                    "robot",
                    "point masses with N != 2 end-effectors and no plate (the arms come in \
                     pairs, or three or more around a plate)",
                    format!("{} arms with {n} end-effectors", self.robot.name()),
                ));
            }
            if let Some(bases) = arm.bases.as_ref().filter(|b| b.len() != n) {
                return Err(Error::invalid(
                    "arm.bases",
                    format!("{n} bases, one per arm"),
                    bases.len(),
                ));
            }
            arm.validate()?;
            for k in 0..n {
                if super::arm_kinematics::inward(&self.start, k).xy().norm() < 1e-6 {
                    let why = if n == 2 {
                        "grips apart horizontally (the arm bases sit on the line between them)"
                    } else {
                        "each grip apart horizontally from the grips' centroid (the arm bases \
                         stand outboard of it)"
                    };
                    return Err(Error::invalid(
                        "start",
                        why,
                        format!("grip {k} above the others' centre"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// `d12` of the formation error of the first two end-effectors: `desired_distance`, else the
    /// beam length, else their start distance (m). With N != 2 the formation error uses the
    /// start distance of every pair ([`super::Record::formation_error`]).
    pub fn formation_distance(&self) -> f64 {
        self.desired_distance.unwrap_or_else(|| match &self.beam {
            Some(beam) => beam.length,
            None => (self.start[1] - self.start[0]).norm(),
        })
    }
}
