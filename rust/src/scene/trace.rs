//! The planner's side of a closed-loop run, step by step: its phases and the coupling term it
//! used, beside the scene's [`super::Records`] (which hold what the robots did).
//!
//! Row `k` belongs to scene step `k`: the phases at its start `t_k` (read before the planner
//! advances) and the coupling `c` of eq (10) the planner used over `[t_k, t_k + dt)` (read after
//! it advanced, also when that step failed, because the scene has recorded the row already).

use super::config::END_EFFECTORS;

/// Phases and coupling terms of a planner, one row of `N n` values each per scene step (flat,
/// agent-major: agent `i`'s coordinate `d` is entry `i n + d` of a row).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlannerTrace {
    agents: usize,
    dims: usize,
    phase: Vec<f64>,
    coupling: Vec<f64>,
}

impl PlannerTrace {
    /// An empty trace of a two-agent planner with `dims` coordinates per agent, with room for
    /// `steps` rows.
    pub fn with_capacity(dims: usize, steps: usize) -> Self {
        Self::for_agents(END_EFFECTORS, dims, steps)
    }

    /// An empty trace of a planner of `agents` agents with `dims` coordinates each, with room
    /// for `steps` rows.
    pub fn for_agents(agents: usize, dims: usize, steps: usize) -> Self {
        let len = agents * dims;
        Self {
            agents,
            dims,
            phase: Vec::with_capacity(steps * len),
            coupling: Vec::with_capacity(steps * len),
        }
    }

    /// Appends the phases at the start of a step (`N n` values).
    pub(crate) fn push_phase(&mut self, phase: &[f64]) {
        self.phase.extend_from_slice(phase);
    }

    /// Appends the coupling used over a step (`N n` values).
    pub(crate) fn push_coupling(&mut self, coupling: &[f64]) {
        self.coupling.extend_from_slice(coupling);
    }

    /// Number of agents N.
    pub fn agents(&self) -> usize {
        self.agents
    }

    /// Coordinates per agent, `n`.
    pub fn dims(&self) -> usize {
        self.dims
    }

    /// Number of rows `T` (steps traced).
    pub fn len(&self) -> usize {
        self.coupling.len() / (self.agents * self.dims).max(1)
    }

    /// Whether no step was traced.
    pub fn is_empty(&self) -> bool {
        self.coupling.is_empty()
    }

    /// The planner's phases at `t_k`, `(T, N, n)` row-major.
    pub fn phase(&self) -> &[f64] {
        &self.phase
    }

    /// The coupling terms c (m, eq 10) used over each step, `(T, N, n)` row-major.
    pub fn coupling(&self) -> &[f64] {
        &self.coupling
    }
}
