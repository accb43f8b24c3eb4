//! Axial tests along z with the explicit solver: unconfined compression between sliding or
//! bonded platens, and direct tension between non-rotating grips.
//!
//! The specimen occupies `z ∈ [0, H]`; the nodes on `z = 0` form the fixed platen (or grip),
//! those on `z = H` the moving one. The moving platen follows a velocity history with the
//! constant-acceleration start of the benchmarks (ramp time `t0`, then constant velocity).
//!
//! - Sliding platens: axial translation prescribed and the tilting rotations θx, θy fixed;
//!   in-plane translations and the twist θz are free (frictionless). Two nodes of the fixed
//!   platen are also held in x, y (and twist) to remove the rigid in-plane motions.
//! - Bonded platens: all six DOFs of the platen nodes prescribed (axial motion, the rest fixed).
//! - Grips (tension): like bonded, with the twist θz left free.
//! - Sliding, tilting top platen (spherical seat): the top face is one rigid tie
//!   ([`crate::mechanics::RigidTie::sliding`]) about the face centroid: axial translation and
//!   the tilts θx, θy of all its nodes follow one body whose axial motion is prescribed and whose
//!   tilts are free; the bottom platen is sliding and non-tilting as above.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::curve::{self, CurveRow, CurveSummary};
use super::solve::{Prepared, TestSolver};
use crate::error::{check_positive, Error, Result};
use crate::io::vtu::VtuEncoding;
use crate::law::FacetLaw;
use crate::math::Vec3;
use crate::mechanics::bc::{nodes_on_plane, resultant};
use crate::mechanics::{
    BoundaryConditions, Dof, History, Model, ModelOptions, Prescribed, RefMotion, RigidTie,
};
use crate::mesostructure::Mesostructure;
use crate::solver::{ExplicitOptions, Observer, StepContext, VtuSeries};

/// How the platens hold the specimen's loaded faces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Platens {
    /// Frictionless, non-tilting platens: the face nodes' axial translation prescribed and
    /// their tilts `Rx`, `Ry` fixed (what `BoundaryConditions::sliding_platen` adds).
    Sliding,
    /// Platens bonded to the faces (no lateral motion, no rotation).
    Bonded,
    /// Non-rotating grips: bonded, twist about the load axis free (direct tension).
    Grips,
    /// Frictionless platens, the top one on a spherical seat at its face centroid: its nodes'
    /// axial translation and tilts follow one rigid body that may tilt freely.
    SlidingTilting,
}

/// Compression (platen moves toward the specimen) or tension.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Direction {
    /// The top platen moves down (−z); strain and stress are reported positive.
    Compression,
    /// The top grip moves up (+z).
    Tension,
}

/// An axial test.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxialTest {
    /// Compression or tension.
    pub direction: Direction,
    /// Platen type.
    pub platens: Platens,
    /// Speed of the moving platen, mm/s.
    pub velocity: f64,
    /// Duration of the constant-acceleration start, s.
    pub ramp_time: f64,
    /// End time, s.
    pub end_time: f64,
    /// Nominal cross-section for the stress, mm² (the neck for a dogbone).
    pub area: f64,
    /// Curve rows to record over the run (≈).
    pub rows: usize,
    /// Write a VTU frame every this many rows (0 = only the final frame).
    pub vtu_every: usize,
    /// Stop once the stress has fallen below this fraction of the peak after the peak
    /// (0 = run to `end_time`).
    pub stop_below_peak_fraction: f64,
}

impl AxialTest {
    fn validate(&self) -> Result<()> {
        check_positive("velocity", self.velocity)?;
        check_positive("ramp_time", self.ramp_time)?;
        check_positive("end_time", self.end_time)?;
        check_positive("area", self.area)?;
        if self.rows == 0 {
            return Err(Error::param("rows", 0, "must be >= 1"));
        }
        crate::error::check_range(
            "stop_below_peak_fraction",
            self.stop_below_peak_fraction,
            0.0,
            1.0,
        )
    }
}

/// The result of a lab test.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TestResult {
    /// The recorded curve.
    pub curve: Vec<CurveRow>,
    /// Peak, strain at peak, initial modulus, energy error.
    pub summary: CurveSummary,
    /// Explicit steps taken.
    pub steps: usize,
    /// Time step, s.
    pub dt: f64,
    /// Mass-scaling factor used.
    pub mass_scaling: f64,
    /// Selective mass scaling (`ExplicitOptions::target_time_step`): the added translational
    /// mass over the model's total (`None` without it or where the test does not report it).
    #[serde(default)]
    pub added_mass_fraction: Option<f64>,
    /// Selective mass scaling: the number of nodes whose mass was raised (`None` as above).
    #[serde(default)]
    pub scaled_nodes: Option<usize>,
    /// Nodes of the model.
    pub nodes: usize,
    /// Facets of the model.
    pub facets: usize,
    /// Wall time of the run, s.
    pub wall_seconds: f64,
    /// ParaView files written (VTU frames and the PVD index).
    pub vtu_files: Vec<PathBuf>,
    /// The law's named facet fields at the end of the run ([`FacetLaw::fields`]), one value
    /// per facet (e.g. `crack_opening` in mm).
    pub final_fields: Vec<(String, Vec<f64>)>,
    /// Normal crack opening of every facet at the end, `w_N = ℓ⟨e_N − σ_N/E_N⟩`, mm
    /// (formulation §5.3, tensile part only; frictional slip and compaction are excluded).
    pub final_normal_opening: Vec<f64>,
    /// Why a quasi-static run ended before the end of the test (a load step that did not
    /// converge); `None` for a run that reached it.
    #[serde(default)]
    pub stopped: Option<String>,
    /// Quasi-static runs: Newton corrections in total (0 for explicit runs).
    #[serde(default)]
    pub newton_iterations: usize,
    /// Quasi-static runs: halvings of the load step in total (0 for explicit runs).
    #[serde(default)]
    pub cuts: usize,
}

impl TestResult {
    /// The result of a run of [`Prepared`]: the recorded `curve`, the
    /// solver's [`Solved`](super::solve::Solved) numbers and the model's final fields; the
    /// wall time since `t_start`; no VTU files (the caller adds them).
    pub fn from_run<L: FacetLaw>(
        curve: Vec<CurveRow>,
        solved: super::solve::Solved,
        model: &Model<L>,
        t_start: Instant,
    ) -> Self {
        let summary = curve::summarize(&curve);
        TestResult {
            curve,
            summary,
            steps: solved.steps,
            dt: solved.dt,
            mass_scaling: solved.mass_scaling,
            added_mass_fraction: solved.selective().map(|s| s.0),
            scaled_nodes: solved.selective().map(|s| s.1),
            nodes: model.n_nodes(),
            facets: model.n_facets(),
            wall_seconds: t_start.elapsed().as_secs_f64(),
            vtu_files: Vec::new(),
            final_fields: facet_fields(model),
            final_normal_opening: normal_openings(model),
            newton_iterations: solved.statistics.map_or(0, |q| q.iterations),
            cuts: solved.statistics.map_or(0, |q| q.cuts),
            stopped: solved.stopped,
        }
    }
}

/// Builds the mechanical model of a mesostructure with its cell masses (lumped and block) and
/// the options that match it: [`Model::from_mesostructure`] with
/// [`ModelOptions::for_mesostructure`].
pub fn model_from_mesostructure<L: FacetLaw>(meso: &Mesostructure, law: L) -> Result<Model<L>> {
    Model::from_mesostructure(meso, law, ModelOptions::for_mesostructure(meso))
}

struct Recorder {
    every: usize,
    top: Vec<usize>,
    platen: PlatenDisplacement,
    sign: f64,
    length: f64,
    area: f64,
    rows: Vec<CurveRow>,
    stop_fraction: f64,
    peak: f64,
}

impl<L: FacetLaw> Observer<L> for Recorder {
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        if !ctx.step.is_multiple_of(self.every) {
            return;
        }
        let force = -self.sign * resultant(ctx.reactions, &self.top);
        let disp = -self.sign * self.platen.of(ctx.q);
        let row = CurveRow::new(ctx.time, disp, force, self.length, self.area, ctx.energy);
        self.peak = self.peak.max(row.stress);
        curve::record(&mut self.rows, row);
    }

    fn on_resume(&mut self, _ctx: &StepContext<'_, L>) {
        self.rows = curve::take_restored_rows();
        self.peak = self.rows.iter().fold(0.0, |p, r| p.max(r.stress));
    }

    fn should_stop(&mut self, _ctx: &StepContext<'_, L>) -> bool {
        self.rows
            .last()
            .is_some_and(|r| curve::fell_below_peak(r, self.peak, self.stop_fraction))
    }
}

/// Runs an axial test on a mesostructure with the explicit solver. VTU frames (nodes with
/// displacement and rotation, facets with the law's fields and tractions) and a `frames.pvd`
/// index go to `vtu_dir` when given ([`crate::solver::VtuSeries`], a frame every
/// `vtu_every` curve rows and one at the end; [`VtuEncoding::Compressed`] files).
pub fn run_axial<L: FacetLaw>(
    meso: &Mesostructure,
    law: L,
    test: &AxialTest,
    solver: ExplicitOptions,
    vtu_dir: Option<&Path>,
) -> Result<TestResult> {
    let vtu = vtu_dir.map(|d| (d, VtuEncoding::default()));
    run_axial_with(meso, law, test, solver, vtu, &mut ())
}

/// The in-plane restraint of sliding platens and grips (the benchmark's, UC_free: the nodes at
/// the centres of the bottom and top faces held in x, y and twist; the platens carry u_z, θ_x,
/// θ_y only): for each face, the node nearest its centroid (ties: the lower id). When both lie
/// at their face's centroid (within `tol`, mm) both are pinned as in the benchmark; otherwise
/// only the bottom one, which is statically determinate (it removes the two in-plane
/// translations and the twist and restrains nothing else), so that the lateral expansion of
/// the faces is free. Sliding platens pin u_x, u_y and θ_z; grips (u_x, u_y already held on
/// every face node) pin θ_z. An empty `top` pins the bottom only.
fn in_plane_pins(
    x: &[Vec3],
    bottom: &[u32],
    top: &[u32],
    tol: f64,
    platens: Platens,
) -> Vec<(u32, Vec<Dof>)> {
    let nearest = |face: &[u32]| -> Option<(u32, f64)> {
        if face.is_empty() {
            return None;
        }
        let c = face.iter().map(|&n| x[n as usize]).sum::<Vec3>() / face.len() as f64;
        face.iter()
            .map(|&n| {
                let p = x[n as usize];
                (n, (p.x - c.x).hypot(p.y - c.y))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
    };
    let dofs = match platens {
        Platens::Grips => vec![Dof::Rz],
        _ => vec![Dof::Ux, Dof::Uy, Dof::Rz],
    };
    let mut out = Vec::new();
    let b = nearest(bottom);
    let t = nearest(top);
    if let Some((nb, db)) = b {
        out.push((nb, dofs.clone()));
        if let Some((nt, dt)) = t {
            if db <= tol && dt <= tol {
                out.push((nt, dofs));
            }
        }
    }
    out
}

/// The boundary conditions of an axial test along z ([`axial_boundary_conditions`]).
#[derive(Clone, Debug, PartialEq)]
pub struct AxialBoundaryConditions {
    /// Platens, in-plane pins and, for [`Platens::SlidingTilting`], the top face's rigid tie.
    pub bcs: BoundaryConditions,
    /// Indices of the reactions whose sum is the moving platen's axial force (N): its nodes'
    /// u_z constraints, or the tie body's `F_z`.
    pub platen_reactions: Vec<usize>,
    /// The node whose u_z is the platen displacement (mm), or — tilting platen — the nodes whose
    /// mean u_z is (the face centroid's, the body's reference point).
    pub platen_nodes: PlatenDisplacement,
    /// Specimen length along z, mm.
    pub length: f64,
}

/// Where an axial test reads its platen displacement.
#[derive(Clone, Debug, PartialEq)]
pub enum PlatenDisplacement {
    /// u_z of one node of the moving platen (all move alike).
    Node(usize),
    /// The mean u_z of the moving face's nodes (a tilting platen).
    Mean(Vec<usize>),
}

impl PlatenDisplacement {
    /// The platen's u_z (mm) in the node DOFs `q`.
    pub fn of(&self, q: &[crate::math::Vec6]) -> f64 {
        match self {
            PlatenDisplacement::Node(n) => q[*n][2],
            PlatenDisplacement::Mean(nodes) => {
                let sum: f64 = nodes.iter().map(|&n| q[n][2]).sum();
                sum / nodes.len() as f64
            }
        }
    }
}

/// The boundary conditions of an axial test along z with `platens` (module docs), the moving
/// platen (z = z_max) following `motion` along z (mm/s or mm, as histories of time) and the
/// base (z = z_min) held: one description for the explicit and the quasi-static solver (the
/// latter reads the histories at its pseudo-time). The sliding-tilting platen is a
/// [`RigidTie::sliding`] at the top face's centroid, free to tilt.
pub fn axial_boundary_conditions(
    x: &[Vec3],
    platens: Platens,
    motion: &Prescribed,
) -> Result<AxialBoundaryConditions> {
    let (zmin, zmax) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.z), b.max(p.z))
        });
    let length = zmax - zmin;
    check_positive("specimen length along z", length)?;
    let tol = 1e-6 * length;
    let bottom = nodes_on_plane(x, 2, zmin, tol);
    let top = nodes_on_plane(x, 2, zmax, tol);
    if bottom.len() < 3 || top.len() < 3 {
        return Err(Error::Geometry(format!(
            "platen faces need nodes: {} on z = {zmin}, {} on z = {zmax}",
            bottom.len(),
            top.len()
        )));
    }
    let still = Prescribed::Displacement(History::Constant(0.0));
    let mut bcs = BoundaryConditions::new();
    let mut top_idx = Vec::new();
    let tilting = platens == Platens::SlidingTilting;
    let dofs: &[Dof] = match platens {
        Platens::Sliding | Platens::SlidingTilting => &[Dof::Uz, Dof::Rx, Dof::Ry],
        Platens::Bonded => &Dof::ALL,
        Platens::Grips => &[Dof::Ux, Dof::Uy, Dof::Uz, Dof::Rx, Dof::Ry],
    };
    for (nodes, m, is_top) in [(&bottom, &still, false), (&top, motion, true)] {
        if is_top && tilting {
            continue; // a rigid tie, below
        }
        for &n in nodes.iter() {
            for &d in dofs {
                if d == Dof::Uz {
                    let k = match m {
                        Prescribed::Velocity(h) => bcs.velocity(n, d, h.clone()),
                        Prescribed::Displacement(h) => bcs.displacement(n, d, h.clone()),
                    };
                    if is_top {
                        top_idx.push(k);
                    }
                } else {
                    bcs.fix(n, d);
                }
            }
        }
    }
    if platens != Platens::Bonded {
        let pins = if tilting {
            // The top face is a rigid tie: pin at the bottom only.
            in_plane_pins(x, &bottom, &[], tol, Platens::Sliding)
        } else {
            in_plane_pins(x, &bottom, &top, tol, platens)
        };
        for (n, dofs) in pins {
            for d in dofs {
                bcs.fix(n, d);
            }
        }
    }
    let mut platen_nodes = PlatenDisplacement::Node(top[0] as usize);
    if tilting {
        let c = top.iter().map(|&n| x[n as usize]).sum::<Vec3>() / top.len() as f64;
        let tie = RigidTie::sliding(top.clone(), c, Dof::Uz)?
            .with_motion(Dof::Uz, RefMotion::Prescribed(motion.clone()));
        let t = bcs.rigid_tie(tie);
        top_idx = vec![bcs.tie_reaction_offset(t) + Dof::Uz.index()];
        // Centroid reference: the mean axial displacement of the face is the body's.
        platen_nodes = PlatenDisplacement::Mean(top.iter().map(|&n| n as usize).collect());
    }
    Ok(AxialBoundaryConditions {
        bcs,
        platen_reactions: top_idx,
        platen_nodes,
        length,
    })
}

/// [`run_axial`] with an extra observer (e.g. a [`crate::solver::Progress`]) called after the
/// test's own recorder at every step, the VTU frames' directory with their encoding, and
/// either solver ([`TestSolver`]: explicit options, or the quasi-static solver with the test's
/// time as pseudo-time; its rows are one per converged load step).
pub fn run_axial_with<L: FacetLaw, O: Observer<L>>(
    meso: &Mesostructure,
    law: L,
    test: &AxialTest,
    solver: impl Into<TestSolver>,
    vtu: Option<(&Path, VtuEncoding)>,
    observer: &mut O,
) -> Result<TestResult> {
    test.validate()?;
    let t_start = Instant::now();
    let sign = match test.direction {
        Direction::Compression => 1.0,
        Direction::Tension => -1.0,
    };
    let motion = Prescribed::Velocity(History::Ramp {
        value: -sign * test.velocity,
        t0: test.ramp_time,
    });
    let ax = axial_boundary_conditions(&meso.nodes.positions, test.platens, &motion)?;
    let mut model = model_from_mesostructure(meso, law)?;
    let mut run = Prepared::new(&mut model, ax.bcs, &solver.into(), test.end_time)?;
    let every = run.row_interval(test.rows);
    let mut series = match vtu {
        Some((d, encoding)) => Some(
            VtuSeries::new(d, &meso.nodes, &meso.facets, every * test.vtu_every)?
                .encoding(encoding),
        ),
        None => None,
    };
    let mut rec = Recorder {
        every,
        top: ax.platen_reactions,
        platen: ax.platen_nodes,
        sign,
        length: ax.length,
        area: test.area,
        rows: Vec::new(),
        stop_fraction: test.stop_below_peak_fraction,
        peak: 0.0,
    };
    let solved = run.run(&mut model, &mut (&mut rec, &mut series, &mut *observer))?;
    let vtu_files = match series {
        Some(v) => v.finish()?,
        None => Vec::new(),
    };
    let mut out = TestResult::from_run(rec.rows, solved, &model, t_start);
    out.vtu_files = vtu_files;
    Ok(out)
}

/// `w_N = ℓ⟨e_N − σ_N/E_N⟩` per facet, mm.
pub(crate) fn normal_openings<L: FacetLaw>(model: &Model<L>) -> Vec<f64> {
    let e_n = model.law().elastic_moduli().0;
    model
        .strains()
        .iter()
        .enumerate()
        .map(|(k, e)| {
            let w = model.facet_info(k).length * (e[0] - model.traction(k)[0] / e_n);
            if e[0] > 0.0 {
                w.max(0.0)
            } else {
                0.0
            }
        })
        .collect()
}

/// The law's named fields of every facet in the committed states.
pub(crate) fn facet_fields<L: FacetLaw>(model: &Model<L>) -> Vec<(String, Vec<f64>)> {
    crate::solver::observers::law_fields(model)
}
