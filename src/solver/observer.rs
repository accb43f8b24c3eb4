//! Observers: hooks through which the solvers report their steps (rapier-style: every method
//! has a default, `()` is the no-op observer).

use super::energy::Energy;
use crate::law::FacetLaw;
use crate::math::Vec6;
use crate::mechanics::Model;

/// What an observer sees at a step `n` (after the internal forces at `Q^n` are committed and the
/// velocities `V^{n+½}` are known).
pub struct StepContext<'a, L: FacetLaw> {
    /// Step index n.
    pub step: usize,
    /// Time t_n, s.
    pub time: f64,
    /// Time step, s.
    pub dt: f64,
    /// Uniform mass-scaling factor in use (1 = none).
    pub mass_scaling: f64,
    /// The model (states committed at `Q^n`).
    pub model: &'a Model<L>,
    /// DOFs `Q^n` per node (mm, rad).
    pub q: &'a [Vec6],
    /// Velocities `V^{n+½}` per node (mm/s, rad/s).
    pub v: &'a [Vec6],
    /// Internal forces `F_int(Q^n)` per node (N, N·mm).
    pub f_int: &'a [Vec6],
    /// Reaction of every constraint, in the order of
    /// [`crate::mechanics::BoundaryConditions::constraints`] (N or N·mm): the generalized force
    /// the constraint applies to the node.
    pub reactions: &'a [f64],
    /// Energies up to step n.
    pub energy: &'a Energy,
}

/// Hooks called by the solvers; all methods default to doing nothing.
pub trait Observer<L: FacetLaw> {
    /// Called once before the first step of a `run`.
    fn on_start(&mut self, _ctx: &StepContext<'_, L>) {}
    /// Called at every step.
    fn on_step(&mut self, _ctx: &StepContext<'_, L>) {}
    /// Return `true` to stop the run after this step (e.g. past the peak).
    fn should_stop(&mut self, _ctx: &StepContext<'_, L>) -> bool {
        false
    }
    /// Called once when a `run` ends normally.
    fn on_finish(&mut self, _ctx: &StepContext<'_, L>) {}
}

/// The no-op observer.
impl<L: FacetLaw> Observer<L> for () {}

/// Records `(step, time, energy)` every `every` steps.
#[derive(Clone, Debug, Default)]
pub struct EnergyRecorder {
    /// Sampling interval in steps (0 or 1: every step).
    pub every: usize,
    /// The recorded rows.
    pub rows: Vec<(usize, f64, Energy)>,
}

impl<L: FacetLaw> Observer<L> for EnergyRecorder {
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        if self.every <= 1 || ctx.step.is_multiple_of(self.every) {
            self.rows.push((ctx.step, ctx.time, *ctx.energy));
        }
    }
}
