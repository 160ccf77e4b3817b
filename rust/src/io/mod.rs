//! Saving and loading learned DMPs, formations and team configurations as JSON.
//!
//! Every file is one JSON object with a header and the object's own fields:
//!
//! ```text
//! {"format": "coopdmp", "kind": "<kind>", "version": 1, ...fields of the kind...}
//! ```
//!
//! | kind | Rust type | fields (version 1) |
//! |---|---|---|
//! | `discrete_dmp` | [`DiscreteDmp`] | `n_dims`, `transformation {alpha, beta, tau}`, `gamma`, `formulation`, `execution`, `basis {n_basis, s_min, overlap}`, `forcing`, `start`, `goal`, `state` |
//! | `periodic_dmp` | [`PeriodicDmp`] | `n_dims`, `transformation`, `execution`, `basis {n_basis, overlap}`, `weights`, `amplitude`, `start`, `goal`, `state` |
//! | `formation` | [`Formation`] | `n_agents`, `n_dims`, `edges [{i, j, distance, gain}]` |
//! | `discrete_team`, `periodic_team` | [`TeamConfig`] | `dmps [DMP fields without header]`, `formation [fields]`, `cooperation {kappa, eta, sync}`, `execution` |
//!
//! with `execution = {phase_mode: "per_dof" | "shared", feedback: {alpha_err, gamma_err}, step:
//! {scheme: "euler" | "rk4", substeps}}`, `weights` a list of `n_dims` lists of `n_basis` numbers,
//! `state = {x, z, phase, time, steps}` (the DMP's state when saved: a loaded DMP continues where
//! the saved one was; the feedback term of its last step is not kept) and `forcing` either
//! `{model: "rbf", weights}` or `{model: "lwpr", gamma, s_end, gain, offset, offset_decays, models}`
//! with one LWPR model per DoF: `{params: {w_gen, w_prune, penalty, init_lambda, final_lambda,
//! tau_lambda, init_d, init_alpha, norm_in, meta}, n_updates, fields: [{c, m, beta, p, lambda,
//! sum_w, sum_e2, n_data}]}` (a loaded model can keep learning where it stopped).
//!
//! Numbers are written in the shortest form that parses back to the same `f64` (serde_json with
//! `float_roundtrip`), so a loaded object replays the saved one bit for bit.
//!
//! Loading is strict: the header must match (another `version` is refused, not guessed at), every
//! field must be present and no unknown field may appear, numbers must be finite, and the object
//! is validated as its constructor would. Every failure is an [`Error::Config`] whose `field` is
//! the JSON path (`"forcing.models[1].fields[4].m"`, `"version"`), and nothing is returned half
//! loaded.
//!
//! ```
//! use coopdmp::dmp::{DiscreteDmp, DiscreteParams};
//! use coopdmp::io;
//!
//! let mut dmp = DiscreteDmp::new(&DiscreteParams::default())?;
//! dmp.set_goal(&[0.3])?;
//! let text = io::to_json(&dmp);
//! let mut back: DiscreteDmp = io::from_json(&text)?;
//! assert_eq!(back.rollout(1e-3, 500)?, dmp.rollout(1e-3, 500)?);
//! # Ok::<(), coopdmp::Error>(())
//! ```

mod dmp;
mod formation;
mod lwpr;
mod reader;
mod team;

pub use reader::MAX_ENTRIES;
pub use team::TeamConfig;

use crate::dmp::{DiscreteDmp, DiscreteShape, PeriodicDmp, PeriodicShape};
use crate::error::{Error, Result};
use crate::formation::Formation;
use reader::Node;
use serde_json::{Map, Value};

/// The `format` of every file.
pub const FORMAT: &str = "coopdmp";
/// The schema version this crate writes and reads.
pub const VERSION: u64 = 1;

/// An object that can be saved as one JSON file of one `kind`.
pub trait Saved: Sized {
    /// The `kind` of its files.
    const KIND: &'static str;
    /// The object's fields (without the header).
    #[doc(hidden)]
    fn to_fields(&self) -> Value;
    /// The object from a document whose header was checked.
    #[doc(hidden)]
    fn from_fields(doc: &Map<String, Value>) -> Result<Self>;
}

/// The JSON text of `obj` (pretty-printed; keys in alphabetical order, the header among them).
pub fn to_json<T: Saved>(obj: &T) -> String {
    let mut out = Map::new();
    out.insert("format".into(), FORMAT.into());
    out.insert("kind".into(), T::KIND.into());
    out.insert("version".into(), VERSION.into());
    if let Value::Object(fields) = obj.to_fields() {
        out.extend(fields);
    }
    // Serialising a Value with string keys and finite numbers cannot fail.
    serde_json::to_string_pretty(&Value::Object(out)).unwrap_or_default()
}

/// Parses a document and checks its header; returns the object and its kind.
fn parse(text: &str) -> Result<(Value, String)> {
    let value: Value = serde_json::from_str(text).map_err(|e| {
        Error::config(
            "(document)",
            "a JSON document",
            format!(
                "invalid JSON at line {}, column {}: {e}",
                e.line(),
                e.column()
            ),
        )
    })?;
    let root = Node::root(&value);
    let map = value
        .as_object()
        .ok_or_else(|| root.fail("a JSON object"))?;
    let header = |key: &str| {
        map.get(key)
            .ok_or_else(|| Error::config(key, "a header field (missing)", "nothing"))
    };
    let format = header("format")?;
    if format.as_str() != Some(FORMAT) {
        return Err(root.get(map, "format").fail(format!("'{FORMAT}'")));
    }
    let version = header("version")?;
    if version.as_u64() != Some(VERSION) {
        return Err(root
            .get(map, "version")
            .fail(format!("{VERSION} (the schema version this coopdmp reads)")));
    }
    let kind = root.get(map, "kind");
    header("kind")?;
    let kind = kind.str()?.to_string();
    Ok((value, kind))
}

/// The `kind` of a saved document (after checking its header), e.g. to choose the type to load.
pub fn kind_of(text: &str) -> Result<String> {
    parse(text).map(|(_, k)| k)
}

/// Loads an object of type `T` from JSON text; see the module docs for what is checked.
pub fn from_json<T: Saved>(text: &str) -> Result<T> {
    let (value, kind) = parse(text)?;
    if kind != T::KIND {
        return Err(Error::config(
            "kind",
            format!("'{}'", T::KIND),
            format!("'{kind}'"),
        ));
    }
    let mut map = value.as_object().cloned().unwrap_or_default();
    for k in ["format", "kind", "version"] {
        map.remove(k);
    }
    T::from_fields(&map)
}

fn body<'a>(value: &'a Value) -> Node<'a> {
    Node::root(value)
}

macro_rules! saved {
    ($ty:ty, $kind:literal, $to:path, $from:path) => {
        impl Saved for $ty {
            const KIND: &'static str = $kind;
            fn to_fields(&self) -> Value {
                $to(self)
            }
            fn from_fields(doc: &Map<String, Value>) -> Result<Self> {
                let value = Value::Object(doc.clone());
                $from(&body(&value))
            }
        }
    };
}

saved!(
    DiscreteDmp,
    "discrete_dmp",
    dmp::discrete_to,
    dmp::discrete_from
);
saved!(
    PeriodicDmp,
    "periodic_dmp",
    dmp::periodic_to,
    dmp::periodic_from
);
saved!(
    Formation,
    "formation",
    formation::formation_to,
    formation::formation_from
);
saved!(
    TeamConfig<DiscreteShape>,
    "discrete_team",
    team::discrete_team_to,
    team::discrete_team_from
);
saved!(
    TeamConfig<PeriodicShape>,
    "periodic_team",
    team::periodic_team_to,
    team::periodic_team_from
);
