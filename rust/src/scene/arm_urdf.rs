//! A serial arm read from a URDF file ([`ArmModel::from_urdf`]): parsed by the `urdf-rs` crate,
//! turned into the chain of revolute joints and link inertias the scene builds its f64 rapier
//! multibody from (`rapier3d-urdf` builds f32 worlds only, so the multibody is coopdmp's own).
//!
//! What is taken from the file: the chain from the root link to the tool link, each revolute
//! joint's `<origin>`, `<axis>` and `<limit lower upper>`, each link's `<inertial>`, and the
//! tool frame (the tool link's frame). Fixed joints are folded in: one before the first
//! revolute joint moves the base frame, one after the last moves the tool frame, one between
//! two revolute joints joins its child to the link before it, and the inertia of every link
//! hanging off the chain by fixed joints (a camera, a flange adapter) is added to the link it
//! hangs from (parallel-axis theorem). `<visual>` and `<collision>` are not used: the scene's
//! arm links carry no colliders. `<dynamics>` damping and friction are not used either: the
//! controller's damping is the only one, as for the built-in arm.
//!
//! A continuous joint on the chain is read as a revolute joint limited to one turn either way
//! (±2π). Links off the chain (a gripper, a camera) are merged into the link they hang from,
//! any moving joint among them (a finger, mimic or not) locked at its zero clamped into its
//! limits.
//!
//! Refused, with the element named: a closed chain (a link that is the child of two joints),
//! `<mimic>`, prismatic, planar, floating and spherical joints on the chain to the tool, a
//! revolute joint without finite limits, a moving link without an `<inertial>` (coopdmp does
//! not derive inertia from meshes), a negative mass, and a file that is not one tree.

use std::collections::{HashMap, HashSet};
use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};

use super::arm_model::{ArmJoint, ArmLink, ArmModel};
use crate::error::{Error, Result};

impl ArmModel {
    /// Reads a serial arm from URDF text. `tip` names the tool link the grip sits on; `None`
    /// takes the leaf link behind the most moving joints, and of those the one behind the most
    /// joints (a camera on a mid-arm link loses to the arm's end); a file where leaves still tie
    /// (two frames bolted to the last link, as ROS 1 UR descriptions have) needs `tip`.
    ///
    /// # Errors
    /// [`Error::InvalidArgument`] naming `urdf` and the element: XML that does not parse, a
    /// feature listed in the module docs, or a chain [`ArmModel::validate`] refuses.
    pub fn from_urdf(text: &str, tip: Option<&str>) -> Result<Self> {
        let robot = urdf_rs::read_from_string(text)
            .map_err(|e| Error::invalid("urdf", "a URDF document", format!("{e}")))?;
        build(&robot, tip)
    }

    /// [`ArmModel::from_urdf`] of the file at `path`.
    ///
    /// # Errors
    /// As [`ArmModel::from_urdf`], and `urdf` naming the path when it cannot be read.
    pub fn from_urdf_file(path: &Path, tip: Option<&str>) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            Error::invalid(
                "urdf",
                "a readable URDF file",
                format!("{}: {e}", path.display()),
            )
        })?;
        Self::from_urdf(&text, tip)
    }
}

fn refuse(element: String, expected: &str, got: impl std::fmt::Display) -> Error {
    Error::invalid(format!("urdf {element}"), expected, got)
}

/// URDF's `<origin xyz rpy>`: rotation `Rz(yaw) Ry(pitch) Rx(roll)` (fixed axes x, y, z).
fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = p.xyz.0;
    let [roll, pitch, yaw] = p.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    )
}

/// One body's mass, centre of mass and inertia in some link's frame, before merging.
struct Mass {
    mass: f64,
    com: Vector3<f64>,
    inertia: Matrix3<f64>,
}

/// The `<inertial>` of `link`, placed by `frame` (the link's frame in the frame it merges into).
fn mass_of(link: &urdf_rs::Link, frame: &Isometry3<f64>) -> Mass {
    let i = &link.inertial.inertia;
    let local = Matrix3::new(
        i.ixx, i.ixy, i.ixz, //
        i.ixy, i.iyy, i.iyz, //
        i.ixz, i.iyz, i.izz,
    );
    let at = frame * pose(&link.inertial.origin);
    let r = at.rotation.to_rotation_matrix();
    Mass {
        mass: link.inertial.mass.value,
        com: at.translation.vector,
        inertia: r.matrix() * local * r.matrix().transpose(),
    }
}

/// The bodies of `parts` as one (parallel-axis theorem); one part is returned as it is, bit
/// for bit.
fn merge(name: &str, mut parts: Vec<Mass>) -> ArmLink {
    let (mass, com, inertia) = if parts.len() == 1 {
        let p = parts.pop().expect("one part");
        (p.mass, p.com, p.inertia)
    } else {
        let mass: f64 = parts.iter().map(|p| p.mass).sum();
        let com = if mass > 0.0 {
            parts.iter().map(|p| p.com * p.mass).sum::<Vector3<f64>>() / mass
        } else {
            Vector3::zeros()
        };
        let inertia = parts
            .iter()
            .map(|p| {
                let d = p.com - com;
                p.inertia + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * p.mass
            })
            .sum();
        (mass, com, inertia)
    };
    ArmLink {
        name: name.to_string(),
        mass,
        com,
        inertia,
    }
}

/// Where joint `j`'s child sits relative to the joint's frame when the joint is locked at its
/// zero (clamped into its limits): turned about the axis (revolute, continuous) or moved along
/// it (prismatic); fixed, floating, planar and spherical joints as at their origin.
fn locked(j: &urdf_rs::Joint) -> Isometry3<f64> {
    let axis = Vector3::from(j.axis.xyz.0);
    let (lower, upper) = (j.limit.lower, j.limit.upper);
    let q = if lower.is_finite() && upper.is_finite() && lower <= upper {
        0.0_f64.clamp(lower, upper)
    } else {
        0.0
    };
    if q == 0.0 || axis.norm().is_nan() || axis.norm() <= 1e-12 {
        return Isometry3::identity();
    }
    let axis = axis.normalize();
    match j.joint_type {
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_scaled_axis(axis * q),
        ),
        urdf_rs::JointType::Prismatic => Translation3::from(axis * q).into(),
        _ => Isometry3::identity(),
    }
}

fn build(robot: &urdf_rs::Robot, tip: Option<&str>) -> Result<ArmModel> {
    let links: HashMap<&str, &urdf_rs::Link> =
        robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    // The tree: every joint's links exist, no link is the child of two joints.
    let mut parent_of: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
    let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    for j in &robot.joints {
        let at = format!("joint '{}'", j.name);
        for end in [&j.parent.link, &j.child.link] {
            if !links.contains_key(end.as_str()) {
                return Err(refuse(
                    at.clone(),
                    "parent and child links defined in the file",
                    end,
                ));
            }
        }
        if let Some(first) = parent_of.insert(&j.child.link, j) {
            return Err(refuse(
                format!("{at} <child link='{}'>", j.child.link),
                "a tree (closed chains are not supported)",
                format!(
                    "link '{}' is also the child of joint '{}'",
                    j.child.link, first.name
                ),
            ));
        }
        children.entry(&j.parent.link).or_default().push(j);
    }
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|l| !parent_of.contains_key(l))
        .collect();
    let [root] = roots[..] else {
        return Err(refuse(
            "<link>".into(),
            "one tree: exactly one link that is no joint's child",
            format!("{} such links {:?}", roots.len(), roots),
        ));
    };
    // Walk down from the root: every link reachable (no cycle through the root either).
    let mut seen = HashSet::from([root]);
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        for j in children.get(l).into_iter().flatten() {
            if seen.insert(&j.child.link) {
                stack.push(&j.child.link);
            }
        }
    }
    if seen.len() != robot.links.len() {
        return Err(refuse(
            "<joint>".into(),
            "one tree (closed chains are not supported)",
            "a cycle of joints",
        ));
    }

    let tip = match tip {
        Some(t) if links.contains_key(t) => t,
        Some(t) => {
            return Err(Error::invalid(
                "tip",
                "the name of a link of the URDF",
                format!(
                    "'{t}' (links: {:?})",
                    robot.links.iter().map(|l| &l.name).collect::<Vec<_>>()
                ),
            ))
        }
        None => {
            // The leaf behind the most moving joints, then the most joints: a camera hanging
            // off a mid-arm link is behind fewer moving joints, a flange -> tool0 pair beside a
            // sensor frame on the last link behind more joints.
            let depth = |leaf: &str| {
                let (mut moving, mut all) = (0, 0);
                let mut at = leaf;
                while let Some(j) = parent_of.get(at) {
                    moving += usize::from(j.joint_type != urdf_rs::JointType::Fixed);
                    all += 1;
                    at = &j.parent.link;
                }
                (moving, all)
            };
            let leaves: Vec<(&str, (usize, usize))> = robot
                .links
                .iter()
                .map(|l| l.name.as_str())
                .filter(|l| children.get(l).is_none_or(|c| c.is_empty()))
                .map(|l| (l, depth(l)))
                .collect();
            let most = leaves.iter().map(|l| l.1).max().unwrap_or((0, 0));
            let deepest: Vec<&str> = leaves.iter().filter(|l| l.1 == most).map(|l| l.0).collect();
            match deepest[..] {
                [one] => one,
                _ => {
                    return Err(Error::invalid(
                        "tip",
                        "the tool link's name (several leaf links end the longest chain)",
                        format!("none; leaves {deepest:?}"),
                    ))
                }
            }
        }
    };
    // The chain, root to tip.
    let mut chain = vec![];
    let mut at = tip;
    while let Some(j) = parent_of.get(at) {
        chain.push(*j);
        at = &j.parent.link;
    }
    chain.reverse();
    let on_chain: HashSet<&str> = std::iter::once(root)
        .chain(chain.iter().map(|j| j.child.link.as_str()))
        .collect();

    // Where each chain link's frame sits in the frame of the moving link it belongs to (the
    // base for those before the first revolute joint), and which moving link that is.
    let mut joints = vec![];
    let mut owner: HashMap<&str, (Option<usize>, Isometry3<f64>)> =
        HashMap::from([(root, (None, Isometry3::identity()))]);
    let mut pending = Isometry3::identity();
    let mut current: Option<usize> = None;
    for j in &chain {
        let at = format!("joint '{}'", j.name);
        if let Some(mimic) = &j.mimic {
            return Err(refuse(
                format!("{at} <mimic>"),
                "independent joints on the chain to the tool (mimic joints are not supported)",
                format!("mimics '{}'", mimic.joint),
            ));
        }
        let origin = pending * pose(&j.origin);
        match j.joint_type {
            urdf_rs::JointType::Fixed => {
                pending = origin;
                owner.insert(&j.child.link, (current, pending));
            }
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                // A continuous joint turns one full turn either way from its zero.
                let (lower, upper) = if j.joint_type == urdf_rs::JointType::Continuous {
                    (-std::f64::consts::TAU, std::f64::consts::TAU)
                } else {
                    (j.limit.lower, j.limit.upper)
                };
                if !(lower.is_finite() && upper.is_finite() && lower < upper) {
                    return Err(refuse(
                        format!("{at} <limit>"),
                        "finite lower < upper (rad)",
                        format!("lower={lower}, upper={upper}"),
                    ));
                }
                let axis = Vector3::from(j.axis.xyz.0);
                if !(axis.iter().all(|a| a.is_finite()) && axis.norm() > 1e-12) {
                    return Err(refuse(
                        format!("{at} <axis>"),
                        "a non-zero axis",
                        format!("{:?}", j.axis.xyz.0),
                    ));
                }
                joints.push(ArmJoint {
                    name: j.name.clone(),
                    origin,
                    axis: Unit::new_normalize(axis),
                    lower,
                    upper,
                });
                pending = Isometry3::identity();
                current = Some(joints.len() - 1);
                owner.insert(&j.child.link, (current, pending));
            }
            ref other => {
                return Err(refuse(
                    format!("{at} type='{}'", format!("{other:?}").to_lowercase()),
                    "revolute, continuous or fixed joints on the chain to the tool",
                    "a joint type coopdmp does not model",
                ))
            }
        }
    }
    if joints.is_empty() {
        return Err(refuse(
            format!("chain to '{tip}'"),
            "at least one revolute joint between the root and the tool link",
            "none",
        ));
    }
    // Links off the chain (a hand, a camera): merged into the link they hang from, any moving
    // joint among them locked where its zero is (clamped into its limits) - fingers at rest.
    let mut order = vec![root];
    let mut k = 0;
    while k < order.len() {
        let l = order[k];
        k += 1;
        for j in children.get(l).into_iter().flatten() {
            let child = j.child.link.as_str();
            if on_chain.contains(child) {
                order.push(child);
                continue;
            }
            let (moving, frame) = owner[l];
            owner.insert(child, (moving, frame * pose(&j.origin) * locked(j)));
            order.push(child);
        }
    }
    let mut parts: Vec<Vec<Mass>> = (0..joints.len()).map(|_| vec![]).collect();
    let mut names: Vec<&str> = vec![""; joints.len()];
    for l in &order {
        if let (Some(i), frame) = owner[l] {
            if names[i].is_empty() {
                names[i] = l;
            }
            let m = mass_of(links[l], &frame);
            if m.mass.is_nan() || m.mass < 0.0 {
                return Err(refuse(
                    format!("link '{l}' <inertial> <mass>"),
                    "a mass >= 0 (kg)",
                    m.mass,
                ));
            }
            if m.mass > 0.0 || parts[i].is_empty() {
                parts[i].push(m);
            }
        }
    }
    let arm_links: Vec<ArmLink> = parts
        .into_iter()
        .zip(&names)
        .map(|(p, name)| merge(name, p))
        .collect();
    for (link, j) in arm_links.iter().zip(&joints) {
        if link.mass.is_nan() || link.mass <= 0.0 {
            return Err(refuse(
                format!("link '{}' <inertial>", link.name),
                "a mass > 0 for every link a joint moves (coopdmp does not derive inertia from meshes)",
                format!("no mass behind joint '{}'", j.name),
            ));
        }
    }
    let model = ArmModel {
        name: robot.name.clone(),
        joints,
        links: arm_links,
        tool: owner[tip].1,
    };
    model
        .validate()
        .map_err(|e| refuse(format!("'{}'", robot.name), "a valid arm", e))?;
    Ok(model)
}
