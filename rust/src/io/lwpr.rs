//! Saved LWPR models: meta-parameters, update count and every receptive field's state.

use super::reader::{relabel, Node};
use crate::dmp::lwpr::{Field, Lwpr, LwprParams};
use crate::error::Result;
use serde_json::{json, Value};

fn lwpr_params_to(p: &LwprParams) -> Value {
    json!({
        "w_gen": p.w_gen, "w_prune": p.w_prune, "penalty": p.penalty,
        "init_lambda": p.init_lambda, "final_lambda": p.final_lambda, "tau_lambda": p.tau_lambda,
        "init_d": p.init_d, "init_alpha": p.init_alpha, "norm_in": p.norm_in, "meta": p.meta,
    })
}

const LWPR_PARAM_KEYS: [&str; 10] = [
    "w_gen",
    "w_prune",
    "penalty",
    "init_lambda",
    "final_lambda",
    "tau_lambda",
    "init_d",
    "init_alpha",
    "norm_in",
    "meta",
];

fn lwpr_params_from(n: &Node) -> Result<LwprParams> {
    let m = n.object(&LWPR_PARAM_KEYS)?;
    let f = |k: &str| n.get(m, k).f64();
    let p = LwprParams {
        w_gen: f("w_gen")?,
        w_prune: f("w_prune")?,
        penalty: f("penalty")?,
        init_lambda: f("init_lambda")?,
        final_lambda: f("final_lambda")?,
        tau_lambda: f("tau_lambda")?,
        init_d: f("init_d")?,
        init_alpha: f("init_alpha")?,
        norm_in: f("norm_in")?,
        meta: n.get(m, "meta").bool()?,
    };
    p.validate().map_err(|e| relabel(&n.path, e))?;
    Ok(p)
}

/// An LWPR model: its parameters, update count and receptive fields (all quantities of `Field`,
/// in normalised input units, so a loaded model continues learning exactly where it stopped).
pub(crate) fn lwpr_to(model: &Lwpr) -> Value {
    let fields: Vec<Value> = model
        .fields()
        .iter()
        .map(|f| {
            json!({
                "c": f.c, "m": f.m, "beta": f.beta, "p": f.p, "lambda": f.lambda,
                "sum_w": f.sum_w, "sum_e2": f.sum_e2, "n_data": f.n_data,
            })
        })
        .collect();
    json!({
        "params": lwpr_params_to(model.params()),
        "n_updates": model.n_updates(),
        "fields": fields,
    })
}

/// A model saved on its own (kind `lwpr`, version 2 on).
pub(crate) fn lwpr_doc_from(n: &Node, _version: u64) -> Result<Lwpr> {
    lwpr_from(n)
}

pub(crate) fn lwpr_from(n: &Node) -> Result<Lwpr> {
    let m = n.object(&["params", "n_updates", "fields"])?;
    let params = lwpr_params_from(&n.get(m, "params"))?;
    let n_updates = n.get(m, "n_updates").u64()?;
    let fs = n.get(m, "fields");
    let items = fs.array(None)?;
    let mut fields: Vec<Field> = Vec::with_capacity(items.len());
    for i in 0..items.len() {
        let fnode = fs.at(items, i);
        let fm = fnode.object(&["c", "m", "beta", "p", "lambda", "sum_w", "sum_e2", "n_data"])?;
        let c = fnode.get(fm, "c").f64()?;
        if let Some(prev) = fields.last() {
            if c <= prev.c {
                return Err(fnode.get(fm, "c").fail(format!(
                    "a centre above the previous field's {} (fields sorted by centre)",
                    prev.c
                )));
            }
        }
        let beta = fnode.get(fm, "beta").f64s(Some(2))?;
        let pn = fnode.get(fm, "p");
        let p = pn.f64s(Some(4))?;
        // The inverse covariance of a field is symmetric positive definite by construction (a
        // prior of P0 I updated by rank-one downdates that keep it so); an edited one would give
        // NaN confidences and diverging updates.
        let det = p[0] * p[3] - p[1] * p[2];
        if !(p[0] > 0.0 && p[3] > 0.0 && det > 0.0 && det.is_finite()) {
            return Err(pn.fail("a positive definite 2 x 2 matrix [p00, p01, p10, p11]"));
        }
        let lambda = fnode.get(fm, "lambda").positive()?;
        if lambda > 1.0 {
            return Err(fnode
                .get(fm, "lambda")
                .fail("a forgetting factor in (0, 1]"));
        }
        let non_neg = |k: &str| {
            let node = fnode.get(fm, k);
            let v = node.f64()?;
            if v >= 0.0 {
                Ok(v)
            } else {
                Err(node.fail("a number >= 0"))
            }
        };
        fields.push(Field {
            c,
            m: fnode.get(fm, "m").positive()?,
            beta: [beta[0], beta[1]],
            p: [p[0], p[1], p[2], p[3]],
            lambda,
            sum_w: non_neg("sum_w")?,
            sum_e2: non_neg("sum_e2")?,
            n_data: non_neg("n_data")?,
        });
    }
    Ok(Lwpr::from_parts(params, fields, n_updates))
}
