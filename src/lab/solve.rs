//! One experiment, either solver: the explicit central-difference solver or the quasi-static
//! Newton solver run the same [`BoundaryConditions`] and report to the same observers.
//!
//! An experiment builds its boundary conditions as histories of time t (s) and its recorder
//! (an [`Observer`] that reads `StepContext::time`, `q` and `reactions`), then hands both to
//! [`Prepared`]: the explicit solver integrates to `end_time` in steps of its Δt; the
//! quasi-static one follows the static solution with λ = t as its pseudo-time, in load steps
//! starting at [`QuasiStaticRun::increment`]. A load step that does not converge (past a peak
//! the displacement control cannot follow) ends a quasi-static run early: the rows up to the
//! last converged step are kept and [`Solved::stopped`] says why.

use crate::error::{Error, Result};
use crate::law::FacetLaw;
use crate::mechanics::{BoundaryConditions, Model};
use crate::solver::quasi_static::{Control, QuasiStatic, QuasiStaticOptions, Statistics};
use crate::solver::{Explicit, ExplicitOptions, ExplicitSummary, Observer};

/// The quasi-static solver's settings for an experiment.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct QuasiStaticRun {
    /// Newton options.
    pub options: QuasiStaticOptions,
    /// Pseudo-time increment of the first load step, s (later steps grow and shrink with the
    /// iterations, up to [`QuasiStaticOptions::max_increment_factor`] times it); not used
    /// under [`Follow::Opening`].
    pub increment: f64,
    /// What the load steps follow (default the time).
    #[serde(default)]
    pub follow: Follow,
}

/// What the load steps of a quasi-static experiment follow.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Follow {
    /// The time of the boundary conditions (displacement or load control).
    #[default]
    Time,
    /// The experiment's opening measure (the CMOD of three-point bending), mm, by indirect
    /// control ([`Control::Indirect`]): increased step by step to `end` starting with
    /// `increment`, the load solved for, so that the softening branch is followed past the
    /// peak. The experiment then drives its load by a displacement proportional to λ.
    Opening {
        /// Opening at the end, mm.
        end: f64,
        /// Opening increment of the first load step, mm.
        increment: f64,
    },
}

/// Which solver runs an experiment.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum TestSolver {
    /// Explicit dynamics (the default of every experiment).
    Explicit(ExplicitOptions),
    /// The static solution, the boundary conditions' time as pseudo-time.
    QuasiStatic(QuasiStaticRun),
}

impl From<ExplicitOptions> for TestSolver {
    fn from(o: ExplicitOptions) -> Self {
        TestSolver::Explicit(o)
    }
}

impl From<QuasiStaticRun> for TestSolver {
    fn from(o: QuasiStaticRun) -> Self {
        TestSolver::QuasiStatic(o)
    }
}

/// What a run of [`Prepared::run`] reports besides its observers' records.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Solved {
    /// Steps (explicit) or converged load steps (quasi-static) taken.
    pub steps: usize,
    /// Explicit time step, s (0 for the quasi-static solver).
    pub dt: f64,
    /// Uniform mass scaling (1 for the quasi-static solver).
    pub mass_scaling: f64,
    /// The explicit solver's summary (`None` for the quasi-static solver).
    pub explicit: Option<ExplicitSummary>,
    /// The quasi-static solver's totals (`None` for the explicit solver).
    pub statistics: Option<Statistics>,
    /// Why a quasi-static run ended before `end_time` (a load step that did not converge).
    pub stopped: Option<String>,
}

/// A solver set up on a model, ready to run to the experiment's end time.
#[derive(Debug)]
pub enum Prepared {
    /// The explicit solver and its step count to the end time.
    Explicit(Box<Explicit>, usize),
    /// The quasi-static solver, its end (s) and first increment (s).
    QuasiStatic(Box<QuasiStatic>, f64, f64),
}

impl Solved {
    /// The selective mass scaling's added-mass fraction and scaled nodes, where it was used.
    pub fn selective(&self) -> Option<(f64, usize)> {
        self.explicit
            .as_ref()
            .filter(|e| e.target_time_step.is_some())
            .map(|e| (e.added_mass_fraction, e.scaled_nodes))
    }
}

impl Prepared {
    /// Sets up `solver` on `model` under `bcs` for a run to `end_time` (s).
    pub fn new<L: FacetLaw>(
        model: &mut Model<L>,
        bcs: BoundaryConditions,
        solver: &TestSolver,
        end_time: f64,
    ) -> Result<Self> {
        Self::with_opening(model, bcs, solver, end_time, &[])
    }

    /// As [`Prepared::new`], with the experiment's opening measure `Σ c·Q[dof]` (mm) for a
    /// quasi-static run under [`Follow::Opening`] (an error there when it is empty).
    pub fn with_opening<L: FacetLaw>(
        model: &mut Model<L>,
        bcs: BoundaryConditions,
        solver: &TestSolver,
        end_time: f64,
        opening: &[(usize, f64)],
    ) -> Result<Self> {
        if let TestSolver::QuasiStatic(QuasiStaticRun {
            options,
            follow: Follow::Opening { end, increment },
            ..
        }) = solver
        {
            crate::error::check_positive("opening end", *end)?;
            if !(increment.is_finite() && *increment > 0.0 && increment <= end) {
                return Err(Error::param(
                    "opening increment",
                    increment,
                    &format!("must be in (0, end = {end} mm]"),
                ));
            }
            if opening.is_empty() {
                return Err(Error::Invalid(
                    "this experiment has no opening measure to follow".into(),
                ));
            }
            let s = QuasiStatic::new(
                model,
                bcs,
                Control::Indirect(opening.to_vec()),
                options.clone(),
            )?;
            return Ok(Prepared::QuasiStatic(Box::new(s), *end, *increment));
        }
        match solver {
            TestSolver::Explicit(o) => {
                let s = Explicit::new(model, bcs, *o)?;
                let n = crate::solver::explicit::step_count(end_time, s.dt())?;
                Ok(Prepared::Explicit(Box::new(s), n))
            }
            TestSolver::QuasiStatic(q) => {
                if !(q.increment.is_finite() && q.increment > 0.0 && q.increment <= end_time) {
                    return Err(Error::param(
                        "increment",
                        q.increment,
                        &format!("must be in (0, end_time = {end_time:e} s]"),
                    ));
                }
                let s = QuasiStatic::new(model, bcs, Control::LoadFactor, q.options.clone())?;
                Ok(Prepared::QuasiStatic(Box::new(s), end_time, q.increment))
            }
        }
    }

    /// The steps between two recorded rows for about `rows` rows over the run (explicit), or 1
    /// (every converged load step).
    pub fn row_interval(&self, rows: usize) -> usize {
        match self {
            Prepared::Explicit(_, n) => (n / rows.max(1)).max(1),
            Prepared::QuasiStatic(..) => 1,
        }
    }

    /// The explicit solver, if that is the one.
    pub fn explicit(&self) -> Option<&Explicit> {
        match self {
            Prepared::Explicit(s, _) => Some(s),
            Prepared::QuasiStatic(..) => None,
        }
    }

    /// Runs to the end time, reporting to `observer`.
    pub fn run<L: FacetLaw, O: Observer<L>>(
        &mut self,
        model: &mut Model<L>,
        observer: &mut O,
    ) -> Result<Solved> {
        match self {
            Prepared::Explicit(s, n) => {
                let r = s.run(model, *n + 1, observer)?;
                Ok(Solved {
                    steps: r.steps,
                    dt: r.dt,
                    mass_scaling: r.mass_scaling,
                    explicit: Some(r),
                    statistics: None,
                    stopped: None,
                })
            }
            Prepared::QuasiStatic(s, end, inc) => {
                let stopped = match s.run_observed(model, *end, *inc, observer) {
                    Ok(_) => None,
                    Err(e @ Error::NoConvergence { .. }) => {
                        // The observers saw every converged step; close them at the last one.
                        Some(e.to_string())
                    }
                    Err(e) => return Err(e),
                };
                Ok(Solved {
                    steps: s.steps(),
                    dt: 0.0,
                    mass_scaling: 1.0,
                    explicit: None,
                    statistics: Some(s.statistics()),
                    stopped,
                })
            }
        }
    }
}
