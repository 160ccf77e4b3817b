//! Saved formations: agents, dimension, edges with desired distances and gains.

use super::reader::{relabel, Node};
use crate::error::Result;
use crate::formation::Formation;
use serde_json::{json, Value};

pub(crate) const KEYS: [&str; 3] = ["n_agents", "n_dims", "edges"];

pub(crate) fn formation_to(f: &Formation) -> Value {
    let edges: Vec<Value> = f
        .edges()
        .iter()
        .map(|e| json!({"i": e.i, "j": e.j, "distance": e.distance, "gain": e.gain}))
        .collect();
    json!({"n_agents": f.n_agents(), "n_dims": f.n_dims(), "edges": edges})
}

/// A formation saved on its own (the same fields in every version).
pub(crate) fn formation_doc_from(n: &Node, _version: u64) -> Result<Formation> {
    formation_from(n)
}

/// Reads a formation; [`Formation::from_edges`] checks indices, duplicates, distances and gains,
/// and its errors (`edges[3].gain`) are reported under this node's path.
pub(crate) fn formation_from(n: &Node) -> Result<Formation> {
    let m = n.object(&KEYS)?;
    let n_agents = n.get(m, "n_agents").usize()?;
    let n_dims = n.get(m, "n_dims").usize()?;
    let en = n.get(m, "edges");
    let items = en.array(None)?;
    let mut edges = Vec::with_capacity(items.len());
    for k in 0..items.len() {
        let e = en.at(items, k);
        let em = e.object(&["i", "j", "distance", "gain"])?;
        edges.push((
            e.get(em, "i").usize()?,
            e.get(em, "j").usize()?,
            e.get(em, "distance").f64()?,
            e.get(em, "gain").f64()?,
        ));
    }
    Formation::from_edges(n_agents, n_dims, &edges).map_err(|e| relabel(&n.path, e))
}
