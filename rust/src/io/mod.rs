//! Saving and loading learned DMPs, LWPR models, formations, teams, local agents and records as
//! JSON: the live state of each object, so a loaded one does exactly what the saved one would
//! have done next.
//!
//! Every file is one JSON object with a header and the object's own fields:
//!
//! ```text
//! {"format": "coopdmp", "kind": "<kind>", "version": 2, ...fields of the kind...}
//! ```
//!
//! | kind | Rust type | fields (version 2) |
//! |---|---|---|
//! | `discrete_dmp` | [`DiscreteDmp`] | `n_dims`, `transformation {alpha, beta, tau}`, `gamma`, `formulation`, `execution`, `basis {n_basis, s_min, overlap}`, `forcing`, `start`, `goal`, `state` |
//! | `periodic_dmp` | [`PeriodicDmp`] | `n_dims`, `transformation`, `execution`, `basis {n_basis, overlap}`, `weights`, `amplitude`, `start`, `goal`, `state` |
//! | `quaternion_dmp` | [`crate::orientation::QuaternionDmp`] | `transformation`, `gamma`, `formulation`, `feedback {alpha_err, gamma_err}`, `substeps`, `basis {n_basis, s_min, overlap}`, `weights` (3 rows), `start`, `goal` (w x y z), `state {q, eta, phase, extra, time, clock, steps}` |
//! | `periodic_quaternion_dmp` | [`crate::orientation::PeriodicQuaternionDmp`] | `transformation`, `feedback`, `substeps`, `basis {n_basis, overlap}`, `weights`, `amplitude` (3), `start`, `goal`, `state` |
//! | `pose_dmp` | [`crate::orientation::PoseDmp`] | `position` (the fields of a `discrete_dmp`), `orientation` (those of a `quaternion_dmp`), `substeps` |
//! | `lwpr` | [`Lwpr`] | `params`, `n_updates`, `fields` (as one model of an LWPR forcing) |
//! | `formation` | [`Formation`] | `n_agents`, `n_dims`, `edges [{i, j, distance, gain}]` |
//! | `discrete_team`, `periodic_team` | [`Team`] | `dmps [DMP fields]`, `formation [fields]`, `cooperation {kappa, eta, sync, switch}`, `execution`, `coupling` |
//! | `pose_team` | [`crate::pose_team::PoseTeam`] | `team` (the fields of a `discrete_team`: the position parts), `orientations` [the fields of a `quaternion_dmp`, one per agent], `orientation_coupling {kappa, length}`, `relative` (`E x 4`, w x y z, formation edge order) |
//! | `discrete_agent`, `periodic_agent` | [`LocalAgent`] | `id`, `dmp [DMP fields]`, `edges [{neighbour, distance, gain}]`, `cooperation {kappa, eta, sync}`, `execution`, `coupling`, `held`, `held_steps` |
//! | `rollout` | [`Rollout`] | `n_dims`, `t`, `x`, `v`, `a`, `phase` (rows of the record) |
//! | `team_rollout` | [`TeamRollout`] | `n_agents`, `n_dims`, `t`, `x`, `v`, `a`, `phase`, `coupling` (`T x N x n`), `formation_error` (`T`) |
//!
//! with `execution = {phase_mode: "per_dof" | "shared", feedback: {alpha_err, gamma_err}, step:
//! {scheme: "euler" | "rk4", substeps}}`, `weights` a list of `n_dims` lists of `n_basis` numbers,
//! `state = {x, z, phase, extra, time, clock {base, count, dt}, steps}` (the DMP's state when
//! saved, the extra velocity term `v_k` of its outputs (feedback, coupling) and its clock, so that
//! a loaded DMP continues where the saved one was, reported velocities and times included) and
//! `forcing` either `{model: "rbf", weights}` or `{model: "lwpr", gamma, s_end, gain, offset,
//! offset_decays, models}` with one LWPR model per DoF: `{params: {w_gen, w_prune, penalty,
//! init_lambda, final_lambda, tau_lambda, init_d, init_alpha, norm_in, meta}, n_updates, fields:
//! [{c, m, beta, p, lambda, sum_w, sum_e2, n_data}]}` (a loaded model can keep learning where it
//! stopped).
//!
//! A team is saved from the live object, never from what it was built from: `dmps[i]` is agent
//! `i`'s DMP as it stands in the team (its shape, tau, start, goal and state, with the team's
//! execution and clock), `cooperation.kappa` and `cooperation.eta` are `N x n` (the per-DoF values
//! set since), `cooperation.switch = {scale, target, rate}` is the cooperation switch with any
//! ramp in progress (`rate` in 1/s, `null` for a switch at once) and `coupling` (`N x n`, m) the
//! cooperation term the current outputs were computed with. A local agent likewise keeps its
//! per-DoF gains, its coupling and its hold.
//!
//! ## Versions
//!
//! Version 2 (this crate) writes the live state above. Version 1 files still load: a version 1
//! DMP has no `extra` and `clock` (0 and a clock reading `time`), a version 1 team has scalar
//! `kappa`, `eta` and `sync` and is rebuilt as [`Team::new`] builds it from its DMPs (that was
//! what version 1 promised). The kinds new in version 2 (`lwpr`, agents, records) need version 2.
//!
//! Numbers are written in the shortest form that parses back to the same `f64` (serde_json with
//! `float_roundtrip`), so a loaded object replays the saved one bit for bit.
//!
//! Loading is strict: the header must match (an unknown `version` is refused, not guessed at),
//! every field must be present and no unknown field may appear, numbers must be finite, and every
//! value passes the check of the setter that would set it (states and goals within
//! [`crate::integrate::MAX_STATE`], gains >= 0, phases of discrete DMPs in (0, 1], LWPR inverse
//! covariances positive definite, ...). Every failure is an [`Error::Config`] whose `field` is
//! the JSON path (`"forcing.models[1].fields[4].m"`, `"cooperation.kappa[1][0]"`, `"version"`),
//! and nothing is returned half loaded.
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

mod agent;
mod dmp;
mod formation;
mod lwpr;
mod orientation;
mod pose_team;
mod reader;
mod record;
mod team;

pub use reader::MAX_ENTRIES;
pub use team::TeamConfig;

use crate::agent::LocalAgent;
use crate::dmp::lwpr::Lwpr;
use crate::dmp::{DiscreteDmp, DiscreteShape, PeriodicDmp, PeriodicShape, Rollout};
use crate::error::{Error, Result};
use crate::formation::Formation;
use crate::team::{Team, TeamRollout};
use reader::Node;
use serde_json::{Map, Value};

/// The `format` of every file.
pub const FORMAT: &str = "coopdmp";
/// The schema version this crate writes.
pub const VERSION: u64 = 2;
/// The oldest schema version this crate reads.
pub const MIN_VERSION: u64 = 1;

/// An object that can be saved as one JSON file of one `kind`.
pub trait Saved: Sized {
    /// The `kind` of its files.
    const KIND: &'static str;
    /// The first schema version with this kind.
    #[doc(hidden)]
    const SINCE: u64 = MIN_VERSION;
    /// The object's fields (without the header), in the current [`VERSION`].
    #[doc(hidden)]
    fn to_fields(&self) -> Value;
    /// The object from a document of schema `version` whose header was checked.
    #[doc(hidden)]
    fn from_fields(doc: &Value, version: u64) -> Result<Self>;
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
    let sum = checksum(&out);
    out.insert(CHECKSUM.into(), sum.into());
    // Serialising a Value with string keys and finite numbers cannot fail.
    serde_json::to_string_pretty(&Value::Object(out)).unwrap_or_default()
}

/// The largest document [`from_json`], [`kind_of`] and [`version_of`] read: 64 MiB, about
/// 1.3 million formation edges or 4 million saved numbers. Reading a document costs up to about
/// 16 times its size in memory (a parsed number takes 32 bytes, and `"0,"` is 2); the cap keeps
/// a crafted or corrupted file from taking the machine's memory. Larger files load through
/// [`from_json_limited`] (in Python, the `max_bytes` keyword of `load` and `from_json`).
pub const MAX_DOCUMENT_BYTES: usize = 64 << 20;

/// Parses a document of at most `max_bytes` bytes and checks its header; returns the object,
/// its kind and its version.
fn parse(text: &str, max_bytes: usize) -> Result<(Value, String, u64)> {
    if text.len() > max_bytes {
        return Err(Error::config(
            "(document)",
            format!(
                "a document of at most {max_bytes} bytes (MAX_DOCUMENT_BYTES = \
                 {MAX_DOCUMENT_BYTES}; pass max_bytes to read a larger one)"
            ),
            format!("{} bytes", text.len()),
        ));
    }
    let value = reader::parse_checked(text)?;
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
    let version = match version.as_u64() {
        Some(v) if (MIN_VERSION..=VERSION).contains(&v) => v,
        _ => {
            return Err(root.get(map, "version").fail(format!(
                "{MIN_VERSION} to {VERSION} (the schema versions this coopdmp reads)"
            )))
        }
    };
    let kind = root.get(map, "kind");
    header("kind")?;
    let kind = kind.str()?.to_string();
    Ok((value, kind, version))
}

/// The `kind` of a saved document (after checking its header), e.g. to choose the type to load.
pub fn kind_of(text: &str) -> Result<String> {
    kind_of_limited(text, MAX_DOCUMENT_BYTES)
}

/// [`kind_of`] for a document of at most `max_bytes` bytes.
pub fn kind_of_limited(text: &str, max_bytes: usize) -> Result<String> {
    parse(text, max_bytes).map(|(_, k, _)| k)
}

/// The schema `version` of a saved document (after checking its header).
pub fn version_of(text: &str) -> Result<u64> {
    parse(text, MAX_DOCUMENT_BYTES).map(|(_, _, v)| v)
}

/// Loads an object of type `T` from JSON text; see the module docs for what is checked.
pub fn from_json<T: Saved>(text: &str) -> Result<T> {
    from_json_limited(text, MAX_DOCUMENT_BYTES)
}

/// [`from_json`] for a document of at most `max_bytes` bytes instead of
/// [`MAX_DOCUMENT_BYTES`].
pub fn from_json_limited<T: Saved>(text: &str, max_bytes: usize) -> Result<T> {
    let (mut value, kind, version) = parse(text, max_bytes)?;
    // The integrity check is computed before the fields are read but reported after them: a
    // value the setters refuse is named as such, and an edit they accept is caught here.
    let integrity = match &mut value {
        Value::Object(map) => match map.remove(CHECKSUM) {
            None => None,
            Some(Value::String(claimed)) => Some((claimed, checksum(map))),
            Some(other) => {
                return Err(Error::config(
                    CHECKSUM,
                    "a string 'fnv1a64:<16 hex digits>'",
                    other,
                ))
            }
        },
        _ => None,
    };
    let obj = from_value(value, &kind, version)?;
    match integrity {
        Some((claimed, actual)) if claimed != actual => Err(Error::config(
            CHECKSUM,
            format!(
                "the checksum of the document's content ({actual}): the file was edited or \
                 corrupted after it was saved (delete the checksum field to load an edited \
                 file deliberately)"
            ),
            format!("'{}'", claimed.chars().take(40).collect::<String>()),
        )),
        _ => Ok(obj),
    }
}

/// The field holding the integrity check of a saved document.
pub const CHECKSUM: &str = "checksum";

/// The integrity check of a document: FNV-1a (64 bit) over its compact JSON text without the
/// `checksum` field, as `"fnv1a64:<16 hex digits>"`. It detects edits and corruption, not
/// tampering (anyone can recompute it). The compact text of a parsed document is the text it
/// was computed from: keys are sorted and numbers are written in their shortest round-trip form.
fn checksum(doc: &Map<String, Value>) -> String {
    struct Fnv(u64);
    impl std::io::Write for Fnv {
        fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
            for &b in bytes {
                self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
            }
            Ok(bytes.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    let skipped = doc.iter().filter(|(k, _)| k.as_str() != CHECKSUM);
    // The map written key by key (a Map holding the checksum is never cloned to drop it).
    let _ = std::io::Write::write_all(&mut h, b"{");
    for (n, (k, v)) in skipped.enumerate() {
        if n > 0 {
            let _ = std::io::Write::write_all(&mut h, b",");
        }
        // Writing strings and finite numbers into a hasher cannot fail.
        let _ = serde_json::to_writer(&mut h, k);
        let _ = std::io::Write::write_all(&mut h, b":");
        let _ = serde_json::to_writer(&mut h, v);
    }
    let _ = std::io::Write::write_all(&mut h, b"}");
    format!("fnv1a64:{:016x}", h.0)
}

/// Loads an object of type `T` from a parsed document of `kind` and `version`.
fn from_value<T: Saved>(value: Value, kind: &str, version: u64) -> Result<T> {
    if kind != T::KIND {
        return Err(Error::config(
            "kind",
            format!("'{}'", T::KIND),
            format!("'{kind}'"),
        ));
    }
    if version < T::SINCE {
        return Err(Error::config(
            "version",
            format!("{} or later for kind '{kind}'", T::SINCE),
            version,
        ));
    }
    let mut value = value;
    if let Value::Object(map) = &mut value {
        for k in ["format", "kind", "version"] {
            map.remove(k);
        }
    }
    T::from_fields(&value, version)
}

fn body(value: &Value) -> Node<'_> {
    Node::root(value)
}

macro_rules! saved {
    ($ty:ty, $kind:literal, $since:expr, $to:path, $from:path) => {
        impl Saved for $ty {
            const KIND: &'static str = $kind;
            const SINCE: u64 = $since;
            fn to_fields(&self) -> Value {
                $to(self)
            }
            fn from_fields(doc: &Value, version: u64) -> Result<Self> {
                $from(&body(doc), version)
            }
        }
    };
}

saved!(
    DiscreteDmp,
    "discrete_dmp",
    1,
    dmp::discrete_to,
    dmp::discrete_from
);
saved!(
    crate::pose_team::PoseTeam,
    "pose_team",
    2,
    pose_team::pose_team_to,
    pose_team::pose_team_from
);
saved!(
    crate::orientation::QuaternionDmp,
    "quaternion_dmp",
    2,
    orientation::quaternion_to,
    orientation::quaternion_from
);
saved!(
    crate::orientation::PeriodicQuaternionDmp,
    "periodic_quaternion_dmp",
    2,
    orientation::periodic_quaternion_to,
    orientation::periodic_quaternion_from
);
saved!(
    crate::orientation::PoseDmp,
    "pose_dmp",
    2,
    orientation::pose_to,
    orientation::pose_from
);
saved!(
    PeriodicDmp,
    "periodic_dmp",
    1,
    dmp::periodic_to,
    dmp::periodic_from
);
saved!(Lwpr, "lwpr", 2, lwpr::lwpr_to, lwpr::lwpr_doc_from);
saved!(
    Formation,
    "formation",
    1,
    formation::formation_to,
    formation::formation_doc_from
);
saved!(
    Team<DiscreteShape>,
    "discrete_team",
    1,
    team::discrete_team_to,
    team::discrete_team_from
);
saved!(
    Team<PeriodicShape>,
    "periodic_team",
    1,
    team::periodic_team_to,
    team::periodic_team_from
);
saved!(
    LocalAgent<DiscreteShape>,
    "discrete_agent",
    2,
    agent::discrete_agent_to,
    agent::discrete_agent_from
);
saved!(
    LocalAgent<PeriodicShape>,
    "periodic_agent",
    2,
    agent::periodic_agent_to,
    agent::periodic_agent_from
);
saved!(
    Rollout,
    "rollout",
    2,
    record::rollout_to,
    record::rollout_from
);
saved!(
    TeamRollout,
    "team_rollout",
    2,
    record::team_rollout_to,
    record::team_rollout_from
);
