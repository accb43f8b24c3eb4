//! Observers: hooks through which the solvers report their steps (rapier-style: every method
//! has a default, `()` is the no-op observer). Observers compose: `(a, b)`, `(a, b, c)` and
//! `&mut o` are observers. Built-in ones: [`EnergyRecorder`] here, and
//! [`super::observers`]' [`super::CsvHistory`], [`super::VtuSeries`], [`super::Progress`].

use super::energy::Energy;
use crate::law::FacetLaw;
use crate::math::Vec6;
use crate::mechanics::Model;

/// What an observer sees: one consistent state of a run, that of step `n`.
///
/// - `on_step` (every step `n`): after the internal forces at `Q^n` are evaluated and their law
///   states committed and the velocities `V^{n+½}` and the reactions of step n are known,
///   before the positions move on to `Q^{n+1}`. `time` is t_n, `q` is `Q^n`, `v` is
///   `V^{n+½}`, `f_int` is `F_int(Q^n)`, `reactions` are those of step n, `model` holds the
///   states committed at `Q^n` (its tractions and law fields belong to `Q^n`), `energy` the
///   energies up to step n (works over `[0, t_n]`, kinetic `½ V^{n−½}·M V^{n+½}`; the facet
///   energies as of the last multiple of `energy_every`).
/// - `on_finish` (and `on_resume`, and the `on_start` of a [`crate::solver::Explicit::run`]
///   that continues an earlier one): the context of the last step taken, `n = steps − 1`,
///   identical field by field to what that step's `on_step` received (the solver has already
///   computed `Q^{n+1}`, which no context shows: it is [`crate::solver::Explicit::q`]). A run
///   stopped by an observer finishes with the step at which it asked to stop.
/// - `on_start` of a run at step 0: the initial state before the first step: `step` 0, `time`
///   0, `q` the initial DOFs `Q^0`, `v` the initial velocities `v_0` (not yet the half-step
///   `V^{−½}`), `f_int` and `reactions` zero (not evaluated yet), `model` with the states
///   committed before the run (the law's initial states for a new model), `energy` zero.
///
/// The quasi-static runs of `ldpm run` (`solver.kind = "quasi-static"`) write their VTU frames
/// from a context per converged load step: `step` and `time` the step number, `dt` 0, `q` the
/// converged DOFs, `f_int` and the committed states at them, `v` zero, `reactions` empty.
pub struct StepContext<'a, L: FacetLaw> {
    /// Step index n.
    pub step: usize,
    /// Time t_n, s.
    pub time: f64,
    /// Time step, s.
    pub dt: f64,
    /// Uniform mass-scaling factor in use (1 = none).
    pub mass_scaling: f64,
    /// The model (states committed at `Q^n`; at the `on_start` of step 0, as before the run).
    pub model: &'a Model<L>,
    /// DOFs `Q^n` per node (mm, rad).
    pub q: &'a [Vec6],
    /// Velocities `V^{n+½}` per node (mm/s, rad/s); the initial velocities at the `on_start`
    /// of step 0.
    pub v: &'a [Vec6],
    /// Internal forces `F_int(Q^n)` per node (N, N·mm); zero at the `on_start` of step 0.
    pub f_int: &'a [Vec6],
    /// Reactions (N or N·mm), [`crate::mechanics::BoundaryConditions::n_reactions`] of them:
    /// first one per constraint, in the order of
    /// [`crate::mechanics::BoundaryConditions::constraints`] (the generalized force the
    /// constraint applies to the node), then six `[F; M]` per rigid tie
    /// ([`crate::mechanics::BoundaryConditions::tie_reaction_offset`]), then one per normal
    /// support ([`crate::mechanics::BoundaryConditions::support_reaction_offset`]). Those of
    /// step n; zero at the `on_start` of step 0.
    pub reactions: &'a [f64],
    /// Energies up to step n.
    pub energy: &'a Energy,
}

/// Hooks called by the solvers; all methods default to doing nothing.
pub trait Observer<L: FacetLaw> {
    /// Called once before the first step of a `run` (the initial state, or the last step of
    /// an earlier `run` of the same solver; see [`StepContext`]).
    fn on_start(&mut self, _ctx: &StepContext<'_, L>) {}
    /// Called at every step.
    fn on_step(&mut self, _ctx: &StepContext<'_, L>) {}
    /// Return `true` to stop the run after this step (e.g. past the peak).
    fn should_stop(&mut self, _ctx: &StepContext<'_, L>) -> bool {
        false
    }
    /// Called once when a `run` ends normally, with the context of its last step (the one
    /// `on_step` received; see [`StepContext`]).
    fn on_finish(&mut self, _ctx: &StepContext<'_, L>) {}
    /// Return `true` to be handed a checkpoint of the run after this step
    /// ([`Self::on_checkpoint`]; explicit runs).
    fn wants_checkpoint(&mut self, _ctx: &StepContext<'_, L>) -> bool {
        false
    }
    /// Receives the JSON of the run's [`crate::solver::ExplicitCheckpoint`] taken after step
    /// `step` − 1 (the run continues at `step`), after a step for which
    /// [`Self::wants_checkpoint`] returned `true`.
    fn on_checkpoint(&mut self, _step: usize, _json: &str) {}
    /// Called once, instead of `on_start`, by a run that continues from a checkpoint
    /// ([`crate::solver::explicit::resume_from`]), after [`Self::restore_state`].
    fn on_resume(&mut self, _ctx: &StepContext<'_, L>) {}
    /// Adds what this observer needs to continue a run from a checkpoint and cannot find in
    /// the solver's state (a peak seen between recorded rows, the values of the phase before)
    /// to `state`, under a key of its own; called when a checkpoint is taken. The map is
    /// saved in the checkpoint ([`crate::solver::ExplicitCheckpoint::observers`]). Composite
    /// observers must forward it.
    fn save_state(&self, _state: &mut ObserverState) {}
    /// Receives the map [`Self::save_state`] filled at the checkpoint a run continues from,
    /// just before [`Self::on_resume`]. Composite observers must forward it.
    fn restore_state(&mut self, _state: &ObserverState) {}
}

/// What the observers of a run saved in a checkpoint ([`Observer::save_state`]): JSON values
/// by key.
pub type ObserverState = serde_json::Map<String, serde_json::Value>;

/// The no-op observer.
impl<L: FacetLaw> Observer<L> for () {}

/// A mutable reference to an observer is an observer (so that a caller keeps its observer).
impl<L: FacetLaw, O: Observer<L> + ?Sized> Observer<L> for &mut O {
    fn on_start(&mut self, ctx: &StepContext<'_, L>) {
        (**self).on_start(ctx)
    }
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        (**self).on_step(ctx)
    }
    fn should_stop(&mut self, ctx: &StepContext<'_, L>) -> bool {
        (**self).should_stop(ctx)
    }
    fn on_finish(&mut self, ctx: &StepContext<'_, L>) {
        (**self).on_finish(ctx)
    }
    fn wants_checkpoint(&mut self, ctx: &StepContext<'_, L>) -> bool {
        (**self).wants_checkpoint(ctx)
    }
    fn on_checkpoint(&mut self, step: usize, json: &str) {
        (**self).on_checkpoint(step, json)
    }
    fn on_resume(&mut self, ctx: &StepContext<'_, L>) {
        (**self).on_resume(ctx)
    }
    fn save_state(&self, state: &mut ObserverState) {
        (**self).save_state(state)
    }
    fn restore_state(&mut self, state: &ObserverState) {
        (**self).restore_state(state)
    }
}

/// An optional observer: `None` does nothing.
impl<L: FacetLaw, O: Observer<L>> Observer<L> for Option<O> {
    fn on_start(&mut self, ctx: &StepContext<'_, L>) {
        if let Some(o) = self {
            o.on_start(ctx)
        }
    }
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        if let Some(o) = self {
            o.on_step(ctx)
        }
    }
    fn should_stop(&mut self, ctx: &StepContext<'_, L>) -> bool {
        self.as_mut().is_some_and(|o| o.should_stop(ctx))
    }
    fn on_finish(&mut self, ctx: &StepContext<'_, L>) {
        if let Some(o) = self {
            o.on_finish(ctx)
        }
    }
    fn wants_checkpoint(&mut self, ctx: &StepContext<'_, L>) -> bool {
        self.as_mut().is_some_and(|o| o.wants_checkpoint(ctx))
    }
    fn on_checkpoint(&mut self, step: usize, json: &str) {
        if let Some(o) = self {
            o.on_checkpoint(step, json)
        }
    }
    fn on_resume(&mut self, ctx: &StepContext<'_, L>) {
        if let Some(o) = self {
            o.on_resume(ctx)
        }
    }
    fn save_state(&self, state: &mut ObserverState) {
        if let Some(o) = self {
            o.save_state(state)
        }
    }
    fn restore_state(&mut self, state: &ObserverState) {
        if let Some(o) = self {
            o.restore_state(state)
        }
    }
}

/// Two observers in turn (`a` first); the run stops when either asks (both are asked).
/// Nest tuples for more: `(a, (b, c))`.
impl<L: FacetLaw, A: Observer<L>, B: Observer<L>> Observer<L> for (A, B) {
    fn on_start(&mut self, ctx: &StepContext<'_, L>) {
        self.0.on_start(ctx);
        self.1.on_start(ctx);
    }
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        self.0.on_step(ctx);
        self.1.on_step(ctx);
    }
    fn should_stop(&mut self, ctx: &StepContext<'_, L>) -> bool {
        let a = self.0.should_stop(ctx);
        let b = self.1.should_stop(ctx);
        a || b
    }
    fn on_finish(&mut self, ctx: &StepContext<'_, L>) {
        self.0.on_finish(ctx);
        self.1.on_finish(ctx);
    }
    fn wants_checkpoint(&mut self, ctx: &StepContext<'_, L>) -> bool {
        let a = self.0.wants_checkpoint(ctx);
        let b = self.1.wants_checkpoint(ctx);
        a || b
    }
    fn on_checkpoint(&mut self, step: usize, json: &str) {
        self.0.on_checkpoint(step, json);
        self.1.on_checkpoint(step, json);
    }
    fn on_resume(&mut self, ctx: &StepContext<'_, L>) {
        self.0.on_resume(ctx);
        self.1.on_resume(ctx);
    }
    fn save_state(&self, state: &mut ObserverState) {
        self.0.save_state(state);
        self.1.save_state(state);
    }
    fn restore_state(&mut self, state: &ObserverState) {
        self.0.restore_state(state);
        self.1.restore_state(state);
    }
}

/// Three observers in turn.
impl<L: FacetLaw, A: Observer<L>, B: Observer<L>, C: Observer<L>> Observer<L> for (A, B, C) {
    fn on_start(&mut self, ctx: &StepContext<'_, L>) {
        self.0.on_start(ctx);
        self.1.on_start(ctx);
        self.2.on_start(ctx);
    }
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        self.0.on_step(ctx);
        self.1.on_step(ctx);
        self.2.on_step(ctx);
    }
    fn should_stop(&mut self, ctx: &StepContext<'_, L>) -> bool {
        let a = self.0.should_stop(ctx);
        let b = self.1.should_stop(ctx);
        let c = self.2.should_stop(ctx);
        a || b || c
    }
    fn on_finish(&mut self, ctx: &StepContext<'_, L>) {
        self.0.on_finish(ctx);
        self.1.on_finish(ctx);
        self.2.on_finish(ctx);
    }
    fn wants_checkpoint(&mut self, ctx: &StepContext<'_, L>) -> bool {
        let a = self.0.wants_checkpoint(ctx);
        let b = self.1.wants_checkpoint(ctx);
        let c = self.2.wants_checkpoint(ctx);
        a || b || c
    }
    fn on_checkpoint(&mut self, step: usize, json: &str) {
        self.0.on_checkpoint(step, json);
        self.1.on_checkpoint(step, json);
        self.2.on_checkpoint(step, json);
    }
    fn on_resume(&mut self, ctx: &StepContext<'_, L>) {
        self.0.on_resume(ctx);
        self.1.on_resume(ctx);
        self.2.on_resume(ctx);
    }
    fn save_state(&self, state: &mut ObserverState) {
        self.0.save_state(state);
        self.1.save_state(state);
        self.2.save_state(state);
    }
    fn restore_state(&mut self, state: &ObserverState) {
        self.0.restore_state(state);
        self.1.restore_state(state);
        self.2.restore_state(state);
    }
}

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
