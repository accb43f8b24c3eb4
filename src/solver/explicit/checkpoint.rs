//! Checkpoints of an explicit run ([`ExplicitCheckpoint`], [`Explicit::checkpoint`],
//! [`Explicit::restore`]) and the continuation of an interrupted run ([`resume_from`]).

use super::Explicit;
use crate::error::{Error, Result};
use crate::law::FacetLaw;
use crate::mechanics::Model;

/// Version of the [`ExplicitCheckpoint`] layout that this build writes and reads. Format 1
/// (this one) added the version itself, the DOF roles and the DOFs of the last step; a
/// checkpoint without a version (format 0, written by an older `ldpm`) is refused.
pub const CHECKPOINT_FORMAT: u32 = 1;

/// A restart point of an explicit run: the solver state and the model's committed history.
/// A run restored from it ([`Explicit::restore`]) continues bit for bit like the uninterrupted
/// run.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
#[serde(bound = "S: serde::Serialize + serde::de::DeserializeOwned")]
pub struct ExplicitCheckpoint<S> {
    /// Layout version ([`CHECKPOINT_FORMAT`] when written by this build; 0 when absent).
    #[serde(default)]
    pub format: u32,
    /// Solver state (DOFs, velocities, forces of the last step, energies, options, BCs).
    pub solver: Explicit,
    /// Committed law state of every facet.
    pub states: Vec<S>,
    /// Committed strains of every facet.
    pub strains: Vec<[f64; 3]>,
    /// The model's accumulated facet internal work, N·mm.
    pub internal_work: f64,
    /// What the run's observers saved ([`crate::solver::Observer::save_state`]; empty in a
    /// checkpoint taken by [`Explicit::checkpoint`] outside a run).
    #[serde(default)]
    pub observers: crate::solver::ObserverState,
}

impl Explicit {
    /// Captures a restart point (between steps).
    pub fn checkpoint<L: FacetLaw>(
        &self,
        model: &Model<L>,
    ) -> Result<ExplicitCheckpoint<L::State>> {
        if model.has_trial() {
            return Err(Error::Invalid(
                "checkpoint: the model has an uncommitted trial state".into(),
            ));
        }
        Ok(ExplicitCheckpoint {
            format: CHECKPOINT_FORMAT,
            solver: self.clone(),
            states: model.committed_states().to_vec(),
            strains: model.committed_strains().into_owned(),
            internal_work: model.internal_work(),
            observers: Default::default(),
        })
    }

    /// Restores a run from a checkpoint into `model`, a model built like the original one
    /// (its masses either unscaled, then the checkpoint's uniform and selective mass scaling
    /// are applied, or already scaled). Errors if the checkpoint's format is not
    /// [`CHECKPOINT_FORMAT`] or the sizes or masses do not match.
    pub fn restore<L: FacetLaw>(
        model: &mut Model<L>,
        ckpt: ExplicitCheckpoint<L::State>,
    ) -> Result<Explicit> {
        check_format(ckpt.format)?;
        let solver = ckpt.solver;
        crate::error::check_len(
            "restore: the checkpoint's last-step DOF blocks",
            solver.q_prev.len(),
            solver.q.len(),
        )?;
        if model.n_nodes() != solver.q.len() || solver.mass.len() != 6 * model.n_nodes() {
            return Err(Error::Invalid(format!(
                "restore: checkpoint has {} nodes, model {}",
                solver.q.len(),
                model.n_nodes()
            )));
        }
        let s = solver.opts.mass_scaling;
        let m: Vec<f64> = model.masses().lumped_dofs();
        let fac = &solver.selective.factors;
        let node_f = |i: usize| if fac.is_empty() { 1.0 } else { fac[i / 6] };
        let same = |f: f64, sel: bool| {
            m.iter().zip(&solver.mass).enumerate().all(|(i, (a, b))| {
                let g = if sel { f * node_f(i) } else { f };
                (a * g - b).abs() <= 1e-12 * b.abs()
            })
        };
        if !fac.is_empty() && fac.len() != model.n_nodes() {
            return Err(Error::Invalid(
                "restore: the checkpoint's node mass factors do not match the model".into(),
            ));
        }
        if (s != 1.0 || !fac.is_empty()) && same(s, true) {
            if s != 1.0 {
                model.scale_masses(s)?;
            }
            if !fac.is_empty() {
                model.scale_node_masses(fac)?;
            }
        } else if !same(1.0, false) {
            return Err(Error::Invalid(
                "restore: the model's masses do not match the checkpoint".into(),
            ));
        }
        model.restore_history(ckpt.states, ckpt.strains, ckpt.internal_work)?;
        Ok(solver)
    }
}

/// Refuses a checkpoint layout other than [`CHECKPOINT_FORMAT`].
fn check_format(format: u32) -> Result<()> {
    if format == CHECKPOINT_FORMAT {
        return Ok(());
    }
    Err(Error::Invalid(format!(
        "resume: the checkpoint has format {format}{}, this ldpm reads format \
         {CHECKPOINT_FORMAT}; start the run again",
        if format == 0 {
            " (written by an older ldpm)"
        } else {
            ""
        }
    )))
}

/// The observer state ([`ExplicitCheckpoint::observers`]) of the checkpoint that a
/// [`resume_from`] has pending on this thread, without taking it: an experiment of several
/// runs reads from it which of its runs the checkpoint belongs to. `None` without a pending
/// checkpoint (or with an unreadable one, which the run itself then refuses).
pub fn pending_observer_state() -> Option<crate::solver::ObserverState> {
    #[derive(serde::Deserialize)]
    struct Head {
        #[serde(default)]
        observers: crate::solver::ObserverState,
    }
    RESUME.with(|r| {
        let b = r.borrow();
        let json = b.as_ref()?;
        serde_json::from_str::<Head>(json).ok().map(|h| h.observers)
    })
}

/// Parses the JSON of an [`ExplicitCheckpoint`]; its format is checked first, so that a
/// checkpoint of another layout is refused with [`check_format`]'s message.
pub(super) fn parse_checkpoint<S: serde::Serialize + serde::de::DeserializeOwned>(
    json: &str,
) -> Result<ExplicitCheckpoint<S>> {
    #[derive(serde::Deserialize)]
    struct Head {
        #[serde(default)]
        format: u32,
    }
    let unreadable =
        |e: serde_json::Error| Error::Invalid(format!("resume: unreadable checkpoint: {e}"));
    let head: Head = serde_json::from_str(json).map_err(unreadable)?;
    check_format(head.format)?;
    serde_json::from_str(json).map_err(unreadable)
}

thread_local! {
    /// The checkpoint a [`resume_from`] has pending on this thread.
    pub(super) static RESUME: std::cell::RefCell<Option<String>> = const { std::cell::RefCell::new(None) };
}

/// Runs `f` with the checkpoint `json` (of an [`ExplicitCheckpoint`], as handed to
/// [`crate::solver::Observer::on_checkpoint`]) pending on this thread: the first [`Explicit::run`] of `f` that
/// starts at step 0 restores its solver and model from it instead of starting, calls
/// `on_resume` instead of `on_start`, and runs only the steps the interrupted run had left.
/// The continuation is bit-identical to the uninterrupted run.
pub fn resume_from<T>(json: String, f: impl FnOnce() -> T) -> T {
    RESUME.with(|r| *r.borrow_mut() = Some(json));
    let out = f();
    RESUME.with(|r| *r.borrow_mut() = None);
    out
}
