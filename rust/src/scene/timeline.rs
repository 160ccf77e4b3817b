//! Scheduled disturbances of the paper's Section IV: a push on one end-effector (Fig. 4), a
//! person holding one end-effector still (Fig. 5, t = 18..22 s), cooperation switched off and on
//! (Fig. 5, t = 8 s and 26 s).
//!
//! Intervals are half-open, `[t0, t1)`, and the scene asks at the start time `t = k dt` of each
//! step, so an event covers the steps that start inside it. The timeline only stores events; the
//! scene turns pushes and holds into rapier forces and body types, and the closed loop reads
//! [`Timeline::cooperation_on`] to switch the DMP coupling.

use nalgebra::Vector3;

use crate::error::{check, Error, Result};

/// A constant force on one end-effector over `[t0, t1)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Push {
    /// End-effector index, below the scene's N (checked by `Scene::new`).
    pub agent: usize,
    /// Start (s).
    pub t0: f64,
    /// End (s), `>= t0`.
    pub t1: f64,
    /// Force (N, world frame). It enters eq (11) as `zeta`: at rest it deflects the end-effector
    /// by `K^-1 force` (6 cm for 10 N with the paper's `K = 160 N/m`).
    pub force: Vector3<f64>,
}

/// One end-effector held fixed where it is over `[t0, t1)`, as by a person's hand; released at
/// rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hold {
    /// End-effector index, below the scene's N (checked by `Scene::new`).
    pub agent: usize,
    /// Start (s).
    pub t0: f64,
    /// End (s), `>= t0`.
    pub t1: f64,
}

/// The schedule of one run. `Default`: nothing happens and cooperation is on throughout.
#[derive(Debug, Clone, PartialEq)]
pub struct Timeline {
    pushes: Vec<Push>,
    holds: Vec<Hold>,
    /// Cooperation switches `(t, on)`, sorted by time; equal times keep their insertion order.
    switches: Vec<(f64, bool)>,
    initial_cooperation: bool,
}

impl Default for Timeline {
    fn default() -> Self {
        Self::new(true)
    }
}

fn check_interval(t0: f64, t1: f64) -> Result<()> {
    check::finite("t0", t0)?;
    check::finite("t1", t1)?;
    if t1 < t0 {
        return Err(Error::invalid("t1", format!("a time >= t0 = {t0} s"), t1));
    }
    Ok(())
}

impl Timeline {
    /// Whether cooperation is on before the first switch.
    pub fn initial_cooperation(&self) -> bool {
        self.initial_cooperation
    }

    /// An empty timeline whose cooperation starts `on` (the paper's runs start cooperating).
    pub fn new(initial_cooperation: bool) -> Self {
        Self {
            pushes: Vec::new(),
            holds: Vec::new(),
            switches: Vec::new(),
            initial_cooperation,
        }
    }

    /// Adds a push of `force` (N) on end-effector `agent` over `[t0, t1)` (s). Overlapping pushes
    /// add up.
    pub fn push(
        &mut self,
        agent: usize,
        t0: f64,
        t1: f64,
        force: Vector3<f64>,
    ) -> Result<&mut Self> {
        check_interval(t0, t1)?;
        check::all_finite("force", force.as_slice())?;
        self.pushes.push(Push {
            agent,
            t0,
            t1,
            force,
        });
        Ok(self)
    }

    /// Holds end-effector `agent` fixed over `[t0, t1)` (s).
    pub fn hold(&mut self, agent: usize, t0: f64, t1: f64) -> Result<&mut Self> {
        check_interval(t0, t1)?;
        self.holds.push(Hold { agent, t0, t1 });
        Ok(self)
    }

    /// Switches cooperation `on` or off from time `t` (s) on.
    pub fn cooperation(&mut self, t: f64, on: bool) -> Result<&mut Self> {
        check::finite("t", t)?;
        // Keep sorted; a stable insertion after equal times makes the last call win.
        let at = self.switches.partition_point(|&(ts, _)| ts <= t);
        self.switches.insert(at, (t, on));
        Ok(self)
    }

    /// The pushes, in insertion order.
    pub fn pushes(&self) -> &[Push] {
        &self.pushes
    }

    /// The holds, in insertion order.
    pub fn holds(&self) -> &[Hold] {
        &self.holds
    }

    /// The cooperation switches `(t, on)`, sorted by time.
    pub fn switches(&self) -> &[(f64, bool)] {
        &self.switches
    }

    /// Sum of the pushes on `agent` active at `t` (N). Zero for an unknown index.
    pub fn push_force(&self, agent: usize, t: f64) -> Vector3<f64> {
        self.pushes
            .iter()
            .filter(|p| p.agent == agent && p.t0 <= t && t < p.t1)
            .fold(Vector3::zeros(), |sum, p| sum + p.force)
    }

    /// Whether `agent` is held at `t`.
    pub fn is_held(&self, agent: usize, t: f64) -> bool {
        self.holds
            .iter()
            .any(|h| h.agent == agent && h.t0 <= t && t < h.t1)
    }

    /// Checks that every push and hold names one of `agents` end-effectors (a timeline is made
    /// before the scene that knows N; `Scene::new` calls this).
    pub fn check_agents(&self, agents: usize) -> Result<()> {
        let events = self.pushes.iter().map(|p| ("pushes", p.agent));
        let events = events.chain(self.holds.iter().map(|h| ("holds", h.agent)));
        for (what, agent) in events {
            if agent >= agents {
                return Err(Error::invalid(
                    format!("timeline.{what}.agent"),
                    format!("an end-effector index < {agents}"),
                    agent,
                ));
            }
        }
        Ok(())
    }

    /// Whether cooperation (the coupling of eqs 16-17) is on at `t`: the last switch at or
    /// before `t`, else the initial state.
    pub fn cooperation_on(&self, t: f64) -> bool {
        let n = self.switches.partition_point(|&(ts, _)| ts <= t);
        if n == 0 {
            self.initial_cooperation
        } else {
            self.switches[n - 1].1
        }
    }
}
