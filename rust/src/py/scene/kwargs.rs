//! The scene's keyword arguments (start aside): beam, gravity, impedance gains, dt, solver
//! iterations, formation distance, grip radius, robot and arm bases, read into a validated
//! [`SceneConfig`]. The list is written once, in [`scene_keywords`], for both functions that take
//! them.

use nalgebra::{Matrix3, Vector3};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict};

use super::grips::{rows, vector3};
use crate::impedance::{ImpedanceGains, RotationalGains};
use crate::py::conv;
use crate::py::errors::invalid;
use crate::scene::{
    ArmConfig, ArmModel, BeamConfig, Grip, PlateConfig, Robot, SceneConfig, STANDARD_GRAVITY,
};

/// A gain of eq (11): a scalar `s` (meaning `s I`) or a 3 x 3 matrix (row-major); `default`
/// when not given.
fn gain(
    obj: Option<&Bound<'_, PyAny>>,
    name: &str,
    default: Matrix3<f64>,
) -> PyResult<Matrix3<f64>> {
    let Some(obj) = obj else { return Ok(default) };
    if !obj.is_instance_of::<PyBool>() {
        if let Ok(s) = obj.extract::<f64>() {
            return Ok(Matrix3::identity() * s);
        }
    }
    let (v, _, _) = conv::matrix(obj, name, Some(3), Some(3))
        .map_err(|_| invalid(name, "a scalar or a 3 x 3 matrix", conv::repr(obj)))?;
    Ok(Matrix3::from_row_slice(&v))
}

/// `gravity`: True (standard gravity along -z), False (none) or a (3,) vector (m/s^2).
fn gravity(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vector3<f64>> {
    let Some(obj) = obj else {
        return Ok(Vector3::zeros());
    };
    if obj.is_instance_of::<PyBool>() {
        let on: bool = obj.extract()?;
        return Ok(if on {
            Vector3::new(0.0, 0.0, -STANDARD_GRAVITY)
        } else {
            Vector3::zeros()
        });
    }
    vector3(obj, "gravity").map_err(|_| {
        invalid(
            "gravity",
            "True, False or a vector of shape (3,) (m/s^2)",
            conv::repr(obj),
        )
    })
}

/// The `beam` keyword as given, so that an explicit None (no beam) differs from leaving it out
/// (a beam).
pub(super) enum BeamArg {
    /// Not given.
    Default,
    /// Given, possibly as None.
    Given(Py<PyAny>),
}

impl<'a, 'py> FromPyObject<'a, 'py> for BeamArg {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        Ok(BeamArg::Given(obj.to_owned().unbind()))
    }
}

/// `beam`: None/False (no beam), True (a 1 kg, 3 cm beam spanning the start positions) or a
/// mapping with any of `length`, `mass`, `width`, `center_of_mass`; a missing length is the start distance.
/// Not given: a beam (True).
fn beam(py: Python<'_>, arg: &BeamArg, span: f64) -> PyResult<Option<BeamConfig>> {
    let default = BeamConfig {
        length: span,
        ..BeamConfig::default()
    };
    let BeamArg::Given(obj) = arg else {
        return Ok(Some(default));
    };
    let obj = obj.bind(py);
    if obj.is_none() {
        return Ok(None);
    }
    if obj.is_instance_of::<PyBool>() {
        let on: bool = obj.extract()?;
        return Ok(on.then_some(default));
    }
    let expected = "None, True or a dict with keys 'length', 'mass', 'width', 'center_of_mass'";
    let dict = obj
        .cast::<PyDict>()
        .map_err(|_| invalid("beam", expected, conv::repr(obj)))?;
    let mut b = default;
    for (key, value) in dict.iter() {
        let key: String = key
            .extract()
            .map_err(|_| invalid("beam", expected, format!("key {}", conv::repr(&key))))?;
        let v: f64 = value
            .extract()
            .map_err(|_| invalid(&format!("beam.{key}"), "a number", conv::repr(&value)))?;
        match key.as_str() {
            "length" => b.length = v,
            "mass" => b.mass = v,
            "width" => b.width = v,
            "center_of_mass" => b.center_of_mass = v,
            other => return Err(invalid("beam", expected, format!("key '{other}'"))),
        }
    }
    Ok(Some(b))
}

/// `plate`: None/False (no plate), True (the default triangle, [`PlateConfig::default`]) or a
/// mapping with any of `sides` and `side` (a regular polygon), `vertices` (V, 2), `thickness`,
/// `mass`, `grips` (N, 2), `inertia` (3, 3).
fn plate(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<PlateConfig>> {
    let Some(obj) = obj else { return Ok(None) };
    if obj.is_none() {
        return Ok(None);
    }
    if obj.is_instance_of::<PyBool>() {
        let on: bool = obj.extract()?;
        return Ok(on.then(PlateConfig::default));
    }
    let expected = "None, True or a dict with keys 'sides', 'side', 'vertices', 'thickness', \
                    'mass', 'grips', 'inertia'";
    let dict = obj
        .cast::<PyDict>()
        .map_err(|_| invalid("plate", expected, conv::repr(obj)))?;
    let mut p = PlateConfig::default();
    let number = |key: &str, value: &Bound<'_, PyAny>| -> PyResult<f64> {
        value
            .extract()
            .map_err(|_| invalid(&format!("plate.{key}"), "a number", conv::repr(value)))
    };
    let points = |key: &str, value: &Bound<'_, PyAny>| -> PyResult<Vec<[f64; 2]>> {
        let (v, _, _) = conv::matrix(value, &format!("plate.{key}"), None, Some(2))?;
        Ok(v.chunks_exact(2).map(|c| [c[0], c[1]]).collect())
    };
    let (mut sides, mut side) = (None, None);
    for (key, value) in dict.iter() {
        let key: String = key
            .extract()
            .map_err(|_| invalid("plate", expected, format!("key {}", conv::repr(&key))))?;
        match key.as_str() {
            "sides" => {
                let n: i64 = value
                    .extract()
                    .map_err(|_| invalid("plate.sides", "an integer >= 3", conv::repr(&value)))?;
                sides = Some(
                    usize::try_from(n)
                        .ok()
                        .filter(|&n| (3..=crate::grasp::MAX_GRIPS).contains(&n))
                        .ok_or_else(|| invalid("plate.sides", "an integer from 3 to 64", n))?,
                );
            }
            "side" => side = Some(number("side", &value)?),
            "vertices" => p.vertices = points("vertices", &value)?,
            "thickness" => p.thickness = number("thickness", &value)?,
            "mass" => p.mass = number("mass", &value)?,
            "grips" => p.grips = Some(points("grips", &value)?),
            "inertia" => {
                let (v, _, _) = conv::matrix(&value, "plate.inertia", Some(3), Some(3))?;
                p.inertia = Some(Matrix3::from_row_slice(&v));
            }
            other => return Err(invalid("plate", expected, format!("key '{other}'"))),
        }
    }
    if sides.is_some() || side.is_some() {
        if dict.contains("vertices")? {
            return Err(invalid(
                "plate",
                "either 'sides'/'side' or 'vertices'",
                "both",
            ));
        }
        let side = side.unwrap_or(0.5);
        if !(side.is_finite() && side > 0.0) {
            return Err(invalid("plate.side", "a finite length > 0 (m)", side));
        }
        p.vertices = PlateConfig::regular(sides.unwrap_or(3), side, p.mass, p.thickness).vertices;
    }
    Ok(Some(p))
}

/// `grip`: `"spherical"` (the paper's rotationally free grips) or `"rigid"`.
fn grip(name: &str) -> PyResult<Grip> {
    match name {
        "spherical" => Ok(Grip::Spherical),
        "rigid" => Ok(Grip::Rigid),
        other => Err(invalid(
            "grip",
            "\"spherical\" or \"rigid\"",
            format!("'{other}'"),
        )),
    }
}

/// `rotation`: None (the defaults) or a dict with any of `inertia` (kg m²), `damping`
/// (N m s/rad) and `stiffness` (N m/rad) of the rigid carriers' rotational impedance.
fn rotation(obj: Option<&Bound<'_, PyAny>>) -> PyResult<RotationalGains> {
    let mut gains = RotationalGains::default();
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(gains);
    };
    let expected = "None or a dict with keys 'inertia', 'damping', 'stiffness'";
    let dict = obj
        .cast::<PyDict>()
        .map_err(|_| invalid("rotation", expected, conv::repr(obj)))?;
    for (key, value) in dict.iter() {
        let key: String = key
            .extract()
            .map_err(|_| invalid("rotation", expected, format!("key {}", conv::repr(&key))))?;
        let v: f64 = value
            .extract()
            .map_err(|_| invalid(&format!("rotation.{key}"), "a number", conv::repr(&value)))?;
        match key.as_str() {
            "inertia" => gains.inertia = v,
            "damping" => gains.damping = v,
            "stiffness" => gains.stiffness = v,
            other => return Err(invalid("rotation", expected, format!("key '{other}'"))),
        }
    }
    gains.validate()?;
    Ok(gains)
}

/// The scene's keywords, shared by `BeamScene(...)` and `run_experiment(...)`, written once:
/// name, Rust type (as pyo3 extracts it: `'py` the GIL lifetime, `'a` a borrow for the call)
/// and default (pyo3 signature syntax). Both functions and [`SceneKwargs`] are generated from this list, so a keyword
/// added here reaches both signatures and the struct; the stub (`_core.pyi`, `SceneKeywords`)
/// is held to them by `tests/test_scene.py::test_the_stub_matches_the_runtime_signatures`.
///
/// Use: `scene_keywords! { struct SceneKwargs; }` (the struct, once, here), or a
/// `#[pyfunction]` / a `#[pymethods]` block whose first method reads
///
/// ```text
/// fn name(own params) -> Ret, signature(own signature), scene keywords: kw { body }
/// ```
///
/// which becomes `fn name<'a, 'py>(own params, <the keywords>) -> Ret` with
/// `#[pyo3(signature = (own signature, <the keywords with their defaults>))]`, the body seeing
/// the keywords as `kw: SceneKwargs<'a, 'py>`. The own signature ends where the keywords begin
/// (usually with `*`, making them keyword-only).
macro_rules! scene_keywords {
    (@with [$($(#[$doc:meta])* $k:ident: [$($t:tt)+] = [$($d:tt)+]),* $(,)?]
        struct $name:ident;
    ) => {
        /// The scene keywords as given (None = the default); see [`scene_keywords`].
        pub(super) struct $name<'a, 'py> {
            $($(#[$doc])* pub(super) $k: $($t)+,)*
        }
    };
    (@with [$($(#[$doc:meta])* $k:ident: [$($t:tt)+] = [$($d:tt)+]),* $(,)?]
        $(#[$attr:meta])*
        $vis:vis fn $name:ident($($params:tt)*) -> $ret:ty, signature($($sig:tt)*), scene keywords: $kw:ident
        $body:block
    ) => {
        $(#[$attr])*
        #[pyo3(signature = ($($sig)*, $($k = $($d)+),*))]
        $vis fn $name<'a, 'py>($($params)*, $($k: $($t)+),*) -> $ret {
            let $kw = SceneKwargs { $($k),* };
            $body
        }
    };
    (@with [$($(#[$doc:meta])* $k:ident: [$($t:tt)+] = [$($d:tt)+]),* $(,)?]
        #[pymethods]
        impl $cls:ident {
            $(#[$attr:meta])*
            fn $name:ident($($params:tt)*) -> $ret:ty, signature($($sig:tt)*), scene keywords: $kw:ident
            $body:block
            $($rest:tt)*
        }
    ) => {
        #[pymethods]
        impl $cls {
            $(#[$attr])*
            #[pyo3(signature = ($($sig)*, $($k = $($d)+),*))]
            fn $name<'a, 'py>($($params)*, $($k: $($t)+),*) -> $ret {
                let $kw = SceneKwargs { $($k),* };
                $body
            }
            $($rest)*
        }
    };
    ($($input:tt)*) => {
        scene_keywords! { @with [
            /// `beam`: not given (a beam for two grips), None/False, True or a dict ([`beam`]).
            beam: [BeamArg] = [BeamArg::Default],
            /// `plate`: None/False, True or a dict ([`plate`]); None = no plate.
            plate: [Option<Bound<'py, PyAny>>] = [None],
            /// True, False or a (3,) vector (m/s^2); None = False.
            gravity: [Option<Bound<'py, PyAny>>] = [None],
            /// M of eq (11), a scalar or 3 x 3 (kg); None = Table I.
            mass: [Option<Bound<'py, PyAny>>] = [None],
            /// D of eq (11) (N s/m); None = Table I.
            damping: [Option<Bound<'py, PyAny>>] = [None],
            /// K of eq (11) (N/m); None = Table I.
            stiffness: [Option<Bound<'py, PyAny>>] = [None],
            /// Fixed time step (s).
            dt: [f64] = [0.001],
            /// rapier's solver iterations (= substeps); None = the robot's default.
            solver_iterations: [Option<Bound<'py, PyAny>>] = [None],
            /// d12 of the recorded formation error (m); None = beam length or start distance.
            desired_distance: [Option<f64>] = [None],
            /// Sets the end-effectors' rotational inertia only (m).
            end_effector_radius: [f64] = [0.05],
            /// `"point"`, `"lwr"` ([`Robot::from_name`]) or the path of a URDF file (a `str`
            /// ending in `.urdf` or an `os.PathLike`); None = `"point"`.
            robot: [Option<Bound<'py, PyAny>>] = [None],
            /// With a URDF `robot`: the tool link the grip sits on; None = the leaf behind the
            /// most moving joints ([`ArmModel::from_urdf`]).
            arm_tip: [Option<&'a str>] = [None],
            /// (2, 3) base positions of the arms, or None for the default placement.
            arm_bases: [Option<Bound<'py, PyAny>>] = [None],
            /// (J,) rest posture of every arm (rad), or None for `ArmConfig`'s.
            arm_posture: [Option<Bound<'py, PyAny>>] = [None],
            /// (J,) reflected rotor inertia of each joint (kg m²), or None for none.
            arm_armature: [Option<Bound<'py, PyAny>>] = [None],
            /// `"spherical"` or `"rigid"` ([`grip`]).
            grip: [&'a str] = ["spherical"],
            /// A dict of any of `inertia`, `damping`, `stiffness` ([`rotation`]); None = the
            /// defaults.
            rotation: [Option<Bound<'py, PyAny>>] = [None],
        ] $($input)* }
    };
}
pub(super) use scene_keywords;

scene_keywords! { struct SceneKwargs; }

impl SceneKwargs<'_, '_> {
    /// The robot model of `robot`, `arm_tip`: the built-in models by name, a URDF arm by path.
    fn model(&self) -> PyResult<Robot> {
        let no_tip = || match self.arm_tip {
            Some(tip) => Err(invalid(
                "arm_tip",
                "None unless robot is a URDF file",
                format!("'{tip}'"),
            )),
            None => Ok(()),
        };
        let Some(obj) = &self.robot else {
            no_tip()?;
            return Ok(Robot::Point);
        };
        let name: Option<String> = obj.extract().ok();
        if let Some(name) = name.as_deref().filter(|n| !n.ends_with(".urdf")) {
            no_tip()?;
            return Robot::from_name(name).map_err(|_| {
                invalid(
                    "robot",
                    "\"point\", \"lwr\" or the path of a .urdf file",
                    conv::repr(obj),
                )
            });
        }
        let path: std::path::PathBuf = obj.extract().map_err(|_| {
            invalid(
                "robot",
                "\"point\", \"lwr\" or the path of a .urdf file",
                conv::repr(obj),
            )
        })?;
        let model = ArmModel::from_urdf_file(&path, self.arm_tip)?;
        Ok(Robot::Arm(ArmConfig::for_model(model)))
    }

    /// The robot model of `robot`, `arm_tip`, `arm_bases` and `arm_posture`.
    fn robot(&self) -> PyResult<Robot> {
        let mut robot = self.model()?;
        if let Some(obj) = &self.arm_posture {
            match &mut robot {
                Robot::Arm(arm) => {
                    let posture = conv::vector(obj, "arm_posture", arm.dof())?;
                    crate::error::check::all_bounded("arm_posture", &posture)?;
                    // The core checks each angle against its limit (`arm.rest_posture[i]`).
                    arm.rest_posture = posture;
                }
                Robot::Point => {
                    return Err(invalid(
                        "arm_posture",
                        "None with robot=\"point\" (point masses have no joints)",
                        conv::repr(obj),
                    ))
                }
            }
        }
        if let Some(obj) = &self.arm_armature {
            match &mut robot {
                Robot::Arm(arm) => {
                    let armature = conv::vector(obj, "arm_armature", arm.dof())?;
                    // Named as the caller wrote it (the core would say `arm.armature[i]`).
                    for (i, &a) in armature.iter().enumerate() {
                        crate::error::check::non_negative(&format!("arm_armature[{i}]"), a)?;
                    }
                    arm.armature = armature;
                }
                Robot::Point => {
                    return Err(invalid(
                        "arm_armature",
                        "None with robot=\"point\" (point masses have no joints)",
                        conv::repr(obj),
                    ))
                }
            }
        }
        if let Some(obj) = &self.arm_bases {
            let bases = rows(obj, "arm_bases", None)?;
            // Named as the caller wrote it (the core would say `arm.bases[k]`).
            for (k, b) in bases.iter().enumerate() {
                crate::error::check::all_bounded(&format!("arm_bases[{k}]"), b.as_slice())?;
            }
            match &mut robot {
                Robot::Arm(arm) => arm.bases = Some(bases),
                Robot::Point => {
                    return Err(invalid(
                        "arm_bases",
                        "None with robot=\"point\" (point masses have no bases)",
                        conv::repr(obj),
                    ))
                }
            }
        }
        Ok(robot)
    }

    /// The scene configuration starting at `start` (with a plate and no start, at the grips
    /// `plate_start` gives), validated by the core. The beam's default (a beam) holds for two
    /// grips without a plate only.
    pub(super) fn config(
        &self,
        py: Python<'_>,
        start: Option<Vec<Vector3<f64>>>,
        plate_start: impl FnOnce(&PlateConfig) -> Vec<Vector3<f64>>,
    ) -> PyResult<SceneConfig> {
        let plate = plate(self.plate.as_ref())?;
        let start = match (start, &plate) {
            (Some(s), _) => s,
            (None, Some(p)) => {
                p.validate()?;
                plate_start(p)
            }
            (None, None) => SceneConfig::default().start,
        };
        let beam = match (&self.beam, start.len(), &plate) {
            (BeamArg::Default, 2, None) => beam(py, &self.beam, (start[1] - start[0]).norm())?,
            (BeamArg::Default, _, _) => None,
            (given, _, _) => {
                let span = if start.len() >= 2 {
                    (start[1] - start[0]).norm()
                } else {
                    0.0
                };
                beam(py, given, span)?
            }
        };
        let robot = self.robot()?;
        if let Robot::Arm(ArmConfig {
            bases: Some(bases), ..
        }) = &robot
        {
            if bases.len() != start.len() {
                return Err(invalid(
                    "arm_bases",
                    format!("shape ({}, 3), one base per arm", start.len()),
                    format!("({}, 3)", bases.len()),
                ));
            }
        }
        let defaults = SceneConfig::for_robot(robot.clone());
        let solver_iterations = match &self.solver_iterations {
            None => defaults.solver_iterations,
            Some(obj) => {
                let n: i64 = obj.extract().map_err(|_| {
                    invalid("solver_iterations", "an integer >= 1", conv::repr(obj))
                })?;
                usize::try_from(n)
                    .ok()
                    .filter(|&n| n >= 1)
                    .ok_or_else(|| invalid("solver_iterations", "an integer >= 1", n))?
            }
        };
        let paper = ImpedanceGains::paper();
        let config = SceneConfig {
            gains: ImpedanceGains {
                mass: gain(self.mass.as_ref(), "mass", paper.mass)?,
                damping: gain(self.damping.as_ref(), "damping", paper.damping)?,
                stiffness: gain(self.stiffness.as_ref(), "stiffness", paper.stiffness)?,
            },
            start,
            beam,
            plate,
            gravity: gravity(self.gravity.as_ref())?,
            dt: self.dt,
            solver_iterations,
            end_effector_radius: self.end_effector_radius,
            desired_distance: self.desired_distance,
            robot,
            grip: grip(self.grip)?,
            rotation: rotation(self.rotation.as_ref())?,
            ..defaults
        };
        config.validate()?;
        Ok(config)
    }
}
