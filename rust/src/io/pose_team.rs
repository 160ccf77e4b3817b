//! Saved pose teams: the live [`PoseTeam`], its position team saved as a `discrete_team` is
//! (members with their states, per-DoF gains, switch, coupling) and each orientation part as a
//! `quaternion_dmp` is (its state), with the orientation coupling and the edges' relative
//! orientations (and, where the team couples relative positions, those). A loaded team steps as
//! the saved one would, bit for bit.

use super::dmp::{rows_from, rows_to};
use super::orientation::{quat_from, quaternion_from, quaternion_to};
use super::reader::{relabel, Node};
use super::team::{discrete_team_from, discrete_team_to};
use crate::cooperative::OrientationCoupling;
use crate::error::Result;
use crate::pose_team::PoseTeam;
use serde_json::{json, Value};

const KEYS: [&str; 4] = ["team", "orientations", "orientation_coupling", "relative"];

pub(crate) fn pose_team_to(t: &PoseTeam) -> Value {
    let c = t.orientation_coupling();
    let mut v = json!({
        "team": discrete_team_to(t.team()),
        "orientations": t.orientation_parts().iter().map(quaternion_to).collect::<Vec<_>>(),
        "orientation_coupling": {"kappa": c.kappa, "length": c.length},
        "relative": rows_to(&t.relative_orientations().concat(), 4),
    });
    if let Some(p) = t.relative_positions() {
        v["relative_positions"] = rows_to(&p.concat(), 3);
    }
    v
}

pub(crate) fn pose_team_from(n: &Node, version: u64) -> Result<PoseTeam> {
    let m = n.object_with(&KEYS, &["relative_positions"])?;
    let team = discrete_team_from(&n.get(m, "team"), version)?;
    let on = n.get(m, "orientations");
    let items = on.array(None)?;
    let orient = (0..items.len())
        .map(|i| quaternion_from(&on.at(items, i), version))
        .collect::<Result<Vec<_>>>()?;
    let cn = n.get(m, "orientation_coupling");
    let cm = cn.object(&["kappa", "length"])?;
    let coupling = OrientationCoupling {
        kappa: cn.get(cm, "kappa").non_negative()?,
        length: cn.get(cm, "length").non_negative()?,
    };
    let rn = n.get(m, "relative");
    let rel_items = rn.array(None)?;
    let relative = (0..rel_items.len())
        .map(|i| quat_from(&rn.at(rel_items, i)))
        .collect::<Result<Vec<_>>>()?;
    let mut team =
        PoseTeam::assemble(team, orient, coupling, relative).map_err(|e| relabel(&n.path, e))?;
    if m.contains_key("relative_positions") {
        let edges = team.formation().edges().len();
        let p = rows_from(&n.get(m, "relative_positions"), edges, 3)?;
        team.set_relative_positions(Some(&p))
            .map_err(|e| relabel(&n.path, e))?;
    }
    Ok(team)
}
