//! [`LawOde`]: eqs (15)-(17) for a block of agents as one [`OdeSystem`], the one the team (all
//! its agents) and a local agent (itself) integrate. What differs between the two is only where
//! each stage's cooperation term comes from ([`StageCoupling`]); the law is [`agent_derivative`],
//! called once per agent.

use super::law::{agent_derivative, agent_outputs, agent_velocity, AgentLaw, Common};
use crate::dmp::{Shape, Transformation};
use crate::integrate::OdeSystem;

/// Where the cooperation term of an integration stage comes from.
pub(crate) trait StageCoupling {
    /// Writes `c` (m, eq 10) for the stage positions `x` (the block's agents, flat) into `c`, or
    /// leaves the term held over the step there.
    fn stage(&mut self, x: &[f64], c: &mut [f64]);
}

/// A block of agents, `n` DoFs each, agent-major, under the cooperative law. The state is
/// `[x | z | phase]`, each block `N n` long.
pub(crate) struct LawOde<'a, S: Shape, C: StageCoupling> {
    /// DoFs per agent.
    pub n: usize,
    /// One shape and one transformation per agent.
    pub shapes: &'a [S],
    pub trs: &'a [Transformation],
    /// Goals, `kappa`, `eta`, flat `N n`.
    pub goal: &'a [f64],
    pub kappa: &'a [f64],
    pub eta: &'a [f64],
    /// The offsets `b` of `v` (flat `N n`, m; see `law.rs`), if any.
    pub bias: Option<&'a [f64]>,
    /// Per agent (`N` values), the phase slowing added after the DoFs are combined (see
    /// `law.rs`), if any: a pose team's orientation error.
    pub load: Option<&'a [f64]>,
    pub common: Common<'a>,
    /// Measured positions (flat `N n`, m) in the measured mode: the tracking feedback's `x~`.
    pub measured: Option<&'a [f64]>,
    pub coupling: C,
    /// The stage's cooperation term, written by `coupling`.
    pub c: &'a mut [f64],
    /// `v` and `q` of the last evaluation (see [`agent_derivative`]).
    pub extra: &'a mut [f64],
    pub slow: &'a mut [f64],
    /// Forcing at the state the step starts from; used by the first derivative evaluation only.
    pub first_forcing: Option<&'a [f64]>,
}

impl<'a, S: Shape, C: StageCoupling> LawOde<'a, S, C> {
    /// Agent `i`'s share of the law (borrowing what `self` borrows, not `self`).
    #[inline]
    fn law(&self, i: usize) -> AgentLaw<'a, S> {
        let r = i * self.n..(i + 1) * self.n;
        let (shapes, trs, goal, kappa, eta) =
            (self.shapes, self.trs, self.goal, self.kappa, self.eta);
        AgentLaw {
            shape: &shapes[i],
            tr: &trs[i],
            goal: &goal[r.clone()],
            kappa: &kappa[r.clone()],
            eta: &eta[r.clone()],
            bias: self.bias.map(|b| &b[r]),
            load: self.load.map_or(0.0, |l| l[i]),
        }
    }

    /// The outputs at the state `y` (see [`agent_outputs`]): the stage's coupling first, then per
    /// agent the forcing, commanded velocity and acceleration, flat `N n`.
    pub(crate) fn outputs(
        &mut self,
        y: &[f64],
        forcing: &mut [f64],
        vel: &mut [f64],
        acc: &mut [f64],
    ) {
        let (len, n) = (self.goal.len(), self.n);
        let (x, rest) = y.split_at(len);
        let (z, ph) = rest.split_at(len);
        self.coupling.stage(x, self.c);
        for i in 0..self.shapes.len() {
            let r = i * n..(i + 1) * n;
            agent_outputs(
                &self.law(i),
                &self.common,
                &self.c[r.clone()],
                self.measured.map(|m| &m[r.clone()]),
                [&x[r.clone()], &z[r.clone()], &ph[r.clone()]],
                &mut self.extra[r.clone()],
                &mut self.slow[r.clone()],
                &mut forcing[r.clone()],
                &mut vel[r.clone()],
                &mut acc[r],
            );
        }
    }
}

impl<S: Shape, C: StageCoupling> OdeSystem for LawOde<'_, S, C> {
    fn n_positions(&self) -> usize {
        self.goal.len()
    }

    fn derivative(&mut self, y: &[f64], dy: &mut [f64]) {
        let (len, n) = (self.goal.len(), self.n);
        let (x, rest) = y.split_at(len);
        let (z, ph) = rest.split_at(len);
        let (dx, drest) = dy.split_at_mut(len);
        let (dz, dph) = drest.split_at_mut(len);
        self.coupling.stage(x, self.c);
        let cached = self.first_forcing.take();
        for i in 0..self.shapes.len() {
            let r = i * n..(i + 1) * n;
            agent_derivative(
                &self.law(i),
                &self.common,
                &self.c[r.clone()],
                self.measured.map(|m| &m[r.clone()]),
                [&x[r.clone()], &z[r.clone()], &ph[r.clone()]],
                cached.map(|f| &f[r.clone()]),
                &mut self.extra[r.clone()],
                &mut self.slow[r.clone()],
                [&mut dx[r.clone()], &mut dz[r.clone()], &mut dph[r]],
            );
        }
    }

    fn position_derivative(&mut self, y: &[f64], dpos: &mut [f64]) {
        let (len, n) = (self.goal.len(), self.n);
        for (i, tr) in self.trs.iter().enumerate() {
            let r = i * n..(i + 1) * n;
            let z = &y[len..][r.clone()];
            agent_velocity(tr, z, &self.extra[r.clone()], &mut dpos[r]);
        }
    }
}
