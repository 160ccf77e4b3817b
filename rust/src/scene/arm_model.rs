//! What one serial arm *is*: its chain of revolute joints, the mass of each link and the tool
//! frame the grip sits on. The built-in LWR 4+-like arm ([`ArmModel::lwr`]) and any arm read
//! from a URDF file ([`ArmModel::from_urdf`], `arm_urdf.rs`) are values of this one type, and
//! the multibody build (`arm.rs`), the forward kinematics and the posture solver
//! (`arm_kinematics.rs`) read nothing else. Pure nalgebra, no rapier.
//!
//! Frames follow URDF: link `i` is the body joint `i` moves, and its frame *is* joint `i`'s
//! frame, placed at the zero posture by `origin_i` in the frame of link `i - 1` (the base for
//! `i = 0`), so that
//!
//! ```text
//! T_link_i(q) = T_link_{i-1}(q) * origin_i * Rot(axis_i, q_i)
//! ```
//!
//! and the grip sits at `T_link_{n-1}(q) * tool`.

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::error::{check, Error, Result};

/// One revolute joint of the chain.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmJoint {
    /// The joint's name (the URDF `<joint name>`; `"A1"`..`"A7"` for the built-in arm).
    pub name: String,
    /// Pose of the joint's frame in the previous link's frame at the zero posture (m, unit
    /// quaternion): URDF's `<origin xyz rpy>`.
    pub origin: Isometry3<f64>,
    /// The axis the joint turns about, in its own frame (unit vector).
    pub axis: Unit<Vector3<f64>>,
    /// Lower and upper joint limit (rad), `lower < upper`; rapier's joint-limit rows hold them.
    pub lower: f64,
    /// See `lower`.
    pub upper: f64,
}

/// The rigid body that one joint moves.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmLink {
    /// The link's name (the URDF `<link name>`).
    pub name: String,
    /// Mass (kg), > 0.
    pub mass: f64,
    /// Centre of mass in the link's frame (m).
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in the link's frame axes (kg m²): symmetric,
    /// positive definite.
    pub inertia: Matrix3<f64>,
}

/// A serial arm: `joints[i]` moves `links[i]`; the grip sits at `tool` in the last link's
/// frame. Build one with [`ArmModel::lwr`] or [`ArmModel::from_urdf`]; check a hand-made one
/// with [`ArmModel::validate`].
#[derive(Debug, Clone, PartialEq)]
pub struct ArmModel {
    /// The arm's name (`"lwr"` for the built-in arm, the URDF `<robot name>` otherwise).
    pub name: String,
    /// The revolute joints, base side first.
    pub joints: Vec<ArmJoint>,
    /// One link per joint, in the same order.
    pub links: Vec<ArmLink>,
    /// The grip's pose in the last link's frame (m, unit quaternion): URDF's tool link, or the
    /// last link's centre of mass on the flange for the built-in arm.
    pub tool: Isometry3<f64>,
}

/// Heights of the built-in arm's joints above the base at the zero posture (m): A2 at 0.31 m
/// (shoulder), A4 at 0.31 + 0.40 (elbow), A6 and A7 at 0.71 + 0.39 (wrist); A3 and A5 turn
/// about the link's own axis, so their height only splits the upper and lower arm into two
/// bodies.
pub(crate) const LWR_JOINT_HEIGHTS: [f64; 7] = [0.0, 0.31, 0.51, 0.71, 0.905, 1.10, 1.10];

/// Distance from the built-in arm's wrist (A6, A7) to the flange along the last link (m).
pub(crate) const LWR_FLANGE_OFFSET: f64 = 0.078;

/// Centre of mass of the built-in arm's link `i` on its own z axis (m from its joint):
/// mid-segment, except the last link, whose centre of mass *is* the grip point on the flange,
/// so the grip has no lever arm on it.
const LWR_COM_HEIGHTS: [f64; 7] = [0.155, 0.1, 0.1, 0.0975, 0.0975, 0.0, LWR_FLANGE_OFFSET];

/// Length of the cylinder each built-in link's inertia is computed for (m).
const LWR_INERTIA_LENGTHS: [f64; 7] = [0.31, 0.2, 0.2, 0.195, 0.195, 0.1, 0.1];

/// Radius of the built-in links' inertia cylinders (m); the LWR's links are about 12 cm thick.
const LWR_LINK_RADIUS: f64 = 0.06;

/// The built-in arm's link masses (kg), base side first: 16 kg like the LWR 4+.
pub const LWR_LINK_MASSES: [f64; 7] = [2.7, 2.7, 2.6, 2.6, 2.0, 1.8, 1.6];

/// The built-in arm's joint limits (deg), symmetric: ±170°, ±120°, ... as the LWR 4+.
const LWR_LIMITS_DEG: [f64; 7] = [170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 170.0];

impl ArmModel {
    /// The built-in LWR 4+-like arm (the paper's robot, Section IV-A): seven revolute joints
    /// about z, y, z, y, z, y, z of the base at the zero posture (the LWR's A4 turns about -y;
    /// here every y joint turns about +y, which only flips the sign of `q_4`, its limits being
    /// symmetric), standing straight up at the zero posture; shoulder 0.31 m above the base,
    /// upper arm 0.40 m, forearm 0.39 m, flange 0.078 m beyond the wrist. Each link's inertia
    /// is a solid cylinder along its z axis, 6 cm in radius (`I_z = m r² / 2`, `I_x = I_y =
    /// m (3 r² + l²) / 12`); the masses are [`LWR_LINK_MASSES`]. Shipped as a URDF file too
    /// (`python/coopdmp/data/lwr.urdf`), which [`ArmModel::from_urdf`] reads back to this value.
    pub fn lwr() -> Self {
        Self::lwr_with_masses(&LWR_LINK_MASSES)
    }

    /// [`ArmModel::lwr`] with other link masses (kg).
    pub fn lwr_with_masses(masses: &[f64; 7]) -> Self {
        let z = Vector3::z_axis();
        let y = Vector3::y_axis();
        let axes = [z, y, z, y, z, y, z];
        let deg = std::f64::consts::PI / 180.0;
        let joints = (0..7)
            .map(|i| {
                let below = if i == 0 {
                    0.0
                } else {
                    LWR_JOINT_HEIGHTS[i - 1]
                };
                let limit = LWR_LIMITS_DEG[i] * deg;
                ArmJoint {
                    name: format!("A{}", i + 1),
                    origin: Translation3::new(0.0, 0.0, LWR_JOINT_HEIGHTS[i] - below).into(),
                    axis: axes[i],
                    lower: -limit,
                    upper: limit,
                }
            })
            .collect();
        let links = (0..7)
            .map(|i| {
                let (r, l, m) = (LWR_LINK_RADIUS, LWR_INERTIA_LENGTHS[i], masses[i]);
                let across = m * (3.0 * r * r + l * l) / 12.0;
                ArmLink {
                    name: format!("link{}", i + 1),
                    mass: m,
                    com: Vector3::new(0.0, 0.0, LWR_COM_HEIGHTS[i]),
                    inertia: Matrix3::from_diagonal(&Vector3::new(across, across, m * r * r / 2.0)),
                }
            })
            .collect();
        Self {
            name: "lwr".into(),
            joints,
            links,
            tool: Translation3::new(0.0, 0.0, LWR_FLANGE_OFFSET).into(),
        }
    }

    /// Number of joints (degrees of freedom).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Total mass of the moving links (kg).
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.mass).sum()
    }

    /// Checks the chain: at least one joint, as many links as joints (at most
    /// [`MAX_ARM_JOINTS`]); finite origins, unit axes, finite limits with `lower < upper`;
    /// masses > 0, finite centres of mass, symmetric positive definite inertia tensors; a finite
    /// tool frame. Errors name the element, e.g. `arm.links[2].inertia`.
    pub fn validate(&self) -> Result<()> {
        let n = self.joints.len();
        if n == 0 || n > MAX_ARM_JOINTS {
            return Err(Error::invalid(
                "arm.joints",
                format!("1 to {MAX_ARM_JOINTS} revolute joints"),
                n,
            ));
        }
        if self.links.len() != n {
            return Err(Error::invalid(
                "arm.links",
                format!("{n} links, one per joint"),
                self.links.len(),
            ));
        }
        for (i, j) in self.joints.iter().enumerate() {
            let at = |field: &str| format!("arm.joints[{i}].{field}");
            check_pose(&at("origin"), &j.origin)?;
            check::all_finite(&at("axis"), j.axis.as_slice())?;
            if (j.axis.norm() - 1.0).abs() > 1e-9 {
                return Err(Error::invalid(at("axis"), "a unit vector", j.axis.norm()));
            }
            check::finite(&at("lower"), j.lower)?;
            check::finite(&at("upper"), j.upper)?;
            if j.lower >= j.upper {
                return Err(Error::invalid(
                    at("upper"),
                    format!("a limit above lower = {} rad", j.lower),
                    j.upper,
                ));
            }
        }
        for (i, l) in self.links.iter().enumerate() {
            let at = |field: &str| format!("arm.links[{i}].{field}");
            check::positive(&at("mass"), l.mass)?;
            check::all_finite(&at("com"), l.com.as_slice())?;
            check::all_finite(&at("inertia"), l.inertia.as_slice())?;
            let asymmetry = (l.inertia - l.inertia.transpose()).amax();
            let definite = l.inertia.symmetric_eigenvalues().min() > 0.0;
            if asymmetry > 1e-12 * l.inertia.amax() || !definite {
                return Err(Error::invalid(
                    at("inertia"),
                    "a symmetric positive definite tensor (kg m²)",
                    format!("{:?}", l.inertia.as_slice()),
                ));
            }
        }
        check_pose("arm.tool", &self.tool)
    }

    /// Poses of the link frames at posture `q` (rad, one per joint), relative to the base.
    pub(crate) fn link_frames(&self, q: &[f64]) -> Vec<Isometry3<f64>> {
        let mut frame = Isometry3::identity();
        self.joints
            .iter()
            .zip(q)
            .map(|(j, &angle)| {
                frame = frame
                    * j.origin
                    * UnitQuaternion::from_scaled_axis(j.axis.into_inner() * angle);
                frame
            })
            .collect()
    }

    /// Pose of the grip (the tool frame) at posture `q` (rad), relative to the base.
    pub(crate) fn grip_pose(&self, q: &[f64]) -> Isometry3<f64> {
        let frames = self.link_frames(q);
        frames[frames.len() - 1] * self.tool
    }

    /// The joints' lower limits (rad).
    pub fn lower_limits(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.lower).collect()
    }

    /// The joints' upper limits (rad).
    pub fn upper_limits(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.upper).collect()
    }
}

/// The JSON form of a model ([`ArmModel::to_json`]): poses as `[x, y, z, qw, qx, qy, qz]`,
/// inertia tensors row by row, every number as its shortest round-trip decimal, so a model
/// read back is the same bit for bit.
#[derive(serde::Serialize, serde::Deserialize)]
struct ModelJson {
    name: String,
    joints: Vec<JointJson>,
    links: Vec<LinkJson>,
    tool: [f64; 7],
}

#[derive(serde::Serialize, serde::Deserialize)]
struct JointJson {
    name: String,
    origin: [f64; 7],
    axis: [f64; 3],
    lower: f64,
    upper: f64,
}

#[derive(serde::Serialize, serde::Deserialize)]
struct LinkJson {
    name: String,
    mass: f64,
    com: [f64; 3],
    inertia: [f64; 9],
}

fn pose_array(p: &Isometry3<f64>) -> [f64; 7] {
    let (t, q) = (p.translation.vector, p.rotation);
    [t.x, t.y, t.z, q.w, q.i, q.j, q.k]
}

fn array_pose(a: &[f64; 7]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(a[0], a[1], a[2]),
        UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(a[3], a[4], a[5], a[6])),
    )
}

impl ArmModel {
    /// The model as JSON (how scene records keep the arm they were recorded with).
    pub fn to_json(&self) -> String {
        let json = ModelJson {
            name: self.name.clone(),
            joints: self
                .joints
                .iter()
                .map(|j| JointJson {
                    name: j.name.clone(),
                    origin: pose_array(&j.origin),
                    axis: [j.axis.x, j.axis.y, j.axis.z],
                    lower: j.lower,
                    upper: j.upper,
                })
                .collect(),
            links: self
                .links
                .iter()
                .map(|l| LinkJson {
                    name: l.name.clone(),
                    mass: l.mass,
                    com: [l.com.x, l.com.y, l.com.z],
                    inertia: std::array::from_fn(|k| l.inertia[(k / 3, k % 3)]),
                })
                .collect(),
            tool: pose_array(&self.tool),
        };
        serde_json::to_string(&json).expect("a model of plain numbers serialises")
    }

    /// The model [`ArmModel::to_json`] wrote, checked ([`ArmModel::validate`]; quaternions
    /// within 1e-9 of unit norm).
    ///
    /// # Errors
    /// [`Error::InvalidArgument`] naming `arm_model` for text that is not such a model.
    pub fn from_json(text: &str) -> Result<Self> {
        let json: ModelJson = serde_json::from_str(text)
            .map_err(|e| Error::invalid("arm_model", "an arm model's JSON", e.to_string()))?;
        let unit = |what: &str, a: &[f64; 7]| {
            let norm = (a[3] * a[3] + a[4] * a[4] + a[5] * a[5] + a[6] * a[6]).sqrt();
            if (norm - 1.0).abs() > 1e-9 {
                return Err(Error::invalid(what, "a unit quaternion", norm));
            }
            Ok(array_pose(a))
        };
        let model = Self {
            name: json.name,
            joints: json
                .joints
                .into_iter()
                .map(|j| {
                    Ok(ArmJoint {
                        origin: unit("arm_model.joints.origin", &j.origin)?,
                        axis: Unit::new_unchecked(Vector3::from(j.axis)),
                        name: j.name,
                        lower: j.lower,
                        upper: j.upper,
                    })
                })
                .collect::<Result<_>>()?,
            links: json
                .links
                .into_iter()
                .map(|l| ArmLink {
                    name: l.name,
                    mass: l.mass,
                    com: Vector3::from(l.com),
                    inertia: Matrix3::from_row_slice(&l.inertia),
                })
                .collect(),
            tool: unit("arm_model.tool", &json.tool)?,
        };
        model.validate()?;
        Ok(model)
    }
}

/// Most joints one arm may have: a controller's 6 x n Jacobian and n x n mass matrix are
/// rebuilt every step, and no serial manipulator in use has more.
pub const MAX_ARM_JOINTS: usize = 12;

fn check_pose(what: &str, pose: &Isometry3<f64>) -> Result<()> {
    check::all_finite(what, pose.translation.vector.as_slice())?;
    check::all_finite(what, pose.rotation.coords.as_slice())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_arm_stands_straight_up_at_the_zero_posture() {
        let arm = ArmModel::lwr();
        arm.validate().unwrap();
        let grip = arm.grip_pose(&[0.0; 7]);
        let expected = LWR_JOINT_HEIGHTS[6] + LWR_FLANGE_OFFSET;
        assert!((grip.translation.vector - Vector3::z() * expected).norm() < 1e-15);
        assert!((arm.total_mass() - 16.0).abs() < 1e-12);
    }

    #[test]
    fn the_shoulder_tilts_the_arm_towards_plus_x() {
        // Joint 2 turns about +y: a positive angle tips the upper arm towards +x.
        let mut q = [0.0; 7];
        q[1] = std::f64::consts::FRAC_PI_2;
        let grip = ArmModel::lwr().grip_pose(&q).translation.vector;
        let length = LWR_JOINT_HEIGHTS[6] + LWR_FLANGE_OFFSET - LWR_JOINT_HEIGHTS[1];
        assert!((grip - Vector3::new(length, 0.0, LWR_JOINT_HEIGHTS[1])).norm() < 1e-12);
    }

    #[test]
    fn a_model_survives_json_bit_for_bit() {
        let mut model = ArmModel::lwr();
        model.joints[3].origin.rotation = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3);
        model.links[2].inertia[(0, 1)] = 1e-3;
        model.links[2].inertia[(1, 0)] = 1e-3;
        model.tool = Isometry3::new(Vector3::new(0.01, 0.02, 0.1), Vector3::new(0.3, 0.0, 0.1));
        let back = ArmModel::from_json(&model.to_json()).unwrap();
        assert_eq!(back, model);
        assert!(ArmModel::from_json("{}").is_err());
    }

    #[test]
    fn validate_names_the_bad_element() {
        type Spoil = fn(&mut ArmModel);
        let cases: [(&str, Spoil); 6] = [
            ("arm.joints", |m| m.joints.clear()),
            ("arm.links", |m| {
                m.links.pop();
            }),
            ("arm.joints[2].upper", |m| {
                m.joints[2].upper = m.joints[2].lower
            }),
            ("arm.links[3].mass", |m| m.links[3].mass = 0.0),
            ("arm.links[1].inertia", |m| m.links[1].inertia[(0, 1)] = 1.0),
            ("arm.joints[0].origin", |m| {
                m.joints[0].origin.translation.x = f64::NAN
            }),
        ];
        for (what, spoil) in cases {
            let mut model = ArmModel::lwr();
            spoil(&mut model);
            let message = model.validate().unwrap_err().to_string();
            assert!(message.starts_with(what), "{what}: {message}");
        }
    }
}
