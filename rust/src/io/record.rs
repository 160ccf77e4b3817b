//! Saved records: a DMP's [`Rollout`] and a team's [`TeamRollout`], row by row (so records can be
//! pickled and sent between processes through the same versioned format as the models).

use super::dmp::rows_to;
use super::reader::Node;
use crate::dmp::Rollout;
use crate::error::Result;
use crate::team::TeamRollout;
use serde_json::{json, Value};

fn dims(n: &Node, m: &serde_json::Map<String, Value>, key: &str) -> Result<usize> {
    let node = n.get(m, key);
    match node.usize()? {
        0 => Err(node.fail("an integer >= 1")),
        k => Ok(k),
    }
}

pub(crate) fn rollout_to(r: &Rollout) -> Value {
    let n = r.n_dims;
    json!({
        "n_dims": n, "t": r.t,
        "x": rows_to(&r.x, n), "v": rows_to(&r.v, n), "a": rows_to(&r.a, n),
        "phase": rows_to(&r.phase, n),
    })
}

pub(crate) fn rollout_from(n: &Node, _version: u64) -> Result<Rollout> {
    let m = n.object(&["n_dims", "t", "x", "v", "a", "phase"])?;
    let k = dims(n, m, "n_dims")?;
    let t = n.get(m, "t").f64s(None)?;
    let rows = t.len();
    let col = |key: &str| n.get(m, key).rows(rows, k, |v| v.f64());
    Ok(Rollout {
        n_dims: k,
        x: col("x")?,
        v: col("v")?,
        a: col("a")?,
        phase: col("phase")?,
        t,
    })
}

/// `T x N x n` nested lists of a flat agent-major record.
fn cube_to(values: &[f64], agents: usize, n: usize) -> Value {
    Value::Array(
        values
            .chunks((agents * n).max(1))
            .map(|row| rows_to(row, n))
            .collect(),
    )
}

fn cube_from(node: &Node, rows: usize, agents: usize, n: usize) -> Result<Vec<f64>> {
    let a = node.array(Some(rows))?;
    let mut out = Vec::with_capacity(rows * agents * n);
    for i in 0..rows {
        out.extend(node.at(a, i).rows(agents, n, |v| v.f64())?);
    }
    Ok(out)
}

pub(crate) fn team_rollout_to(r: &TeamRollout) -> Value {
    let (na, n) = (r.n_agents, r.n_dims);
    json!({
        "n_agents": na, "n_dims": n, "t": r.t,
        "x": cube_to(&r.x, na, n), "v": cube_to(&r.v, na, n), "a": cube_to(&r.a, na, n),
        "phase": cube_to(&r.phase, na, n), "coupling": cube_to(&r.coupling, na, n),
        "formation_error": r.formation_error,
    })
}

pub(crate) fn team_rollout_from(n: &Node, _version: u64) -> Result<TeamRollout> {
    let m = n.object(&[
        "n_agents",
        "n_dims",
        "t",
        "x",
        "v",
        "a",
        "phase",
        "coupling",
        "formation_error",
    ])?;
    let na = dims(n, m, "n_agents")?;
    let k = dims(n, m, "n_dims")?;
    let t = n.get(m, "t").f64s(None)?;
    let rows = t.len();
    let col = |key: &str| cube_from(&n.get(m, key), rows, na, k);
    Ok(TeamRollout {
        n_agents: na,
        n_dims: k,
        x: col("x")?,
        v: col("v")?,
        a: col("a")?,
        phase: col("phase")?,
        coupling: col("coupling")?,
        formation_error: n.get(m, "formation_error").f64s(Some(rows))?,
        t,
    })
}
