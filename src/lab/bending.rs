//! Three-point bending of a notched beam (issue 6; the study's configuration in
//! benchmarks.md §8), explicit dynamics.
//!
//! **Frame.** The beam is the `notched-prism` specimen ([`crate::domain::NotchedPrism`]):
//! `[0, LX] × [0, LY] × [0, LZ]` mm with the beam axis x, the **depth along y** (the notch is cut
//! from the bottom face y = 0 at mid-span x = LX/2, through the thickness z) and the thickness
//! along z. The study's frame (benchmarks.md §8) has the depth along z and the thickness along
//! y: its core `100 (x) × 100 (y) × 200 (z)` with a 5 mm wide, 100 mm deep notch at x = 50 is
//! our `notched-prism` with size `[100, 200, 100, 5, 100]`, and its `u_z` is our `u_y`.
//!
//! **Standalone beam (this module).** The supports and the load act directly on the LDPM
//! nodes:
//! - supports: the bottom nodes (y = y_min) within `support_width/2` of `x = LX/2 ∓ span/2`,
//!   vertical translation held; the left support also holds x (a pin across the thickness),
//!   and the left-support node nearest mid-thickness holds z (rigid motion along z);
//! - load: the top nodes (y = y_max) with `|x − LX/2| ≤ load_width/2` follow the vertical
//!   velocity history (constant-acceleration start over `ramp_time`, then `velocity`
//!   downward): with 15 mm/s after 2 ms this is the study's `u = −3750 t²` for t ≤ 0.002 s,
//!   then `−0.015 − 15 (t − 0.002)` mm;
//! - CMOD: the change of the x distance between the bottom surface nodes nearest the two notch
//!   mouth corners `(LX/2 ∓ b/2, y_min, LZ/2)` (the study's nodes at x = 47.5 and 52.5), mm.
//!
//! **The study's rig** ([`run_bending_with_arms`]): the LDPM core's end faces are tied to rigid
//! bodies carrying the condensed elastic arms ([`ElasticArm`], closed-form Timoshenko stiffness
//! and rigid-body mass at the face centroid); the arms' pins (span 1126 mm) are the supports.
//! In the study's frame the arms are C3D4 elements tied to the core and resting on 25 mm plates;
//! here each arm is one condensed beam whose pin sits on the beam axis (the plates' 100 mm
//! offset below the axis is ignored: with one pin and one roller it carries no axial force).

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::axial::{facet_fields, model_from_mesostructure, normal_openings};
use super::curve::{self, CurveRow, CurveSummary};
use super::solve::{Follow, Prepared, QuasiStaticRun, TestSolver};
use crate::error::{check_positive, Error, Result};
use crate::law::FacetLaw;
use crate::math::{skew, Mat3, Mat6, Vec3};
use crate::mechanics::bc::{nodes_on_plane, resultant, select_nodes};
use crate::mechanics::{BoundaryConditions, Dof, History, Prescribed, RigidTie};
use crate::mesostructure::Mesostructure;
use crate::solver::quasi_static::QuasiStaticOptions;
use crate::solver::{ExplicitOptions, Observer, StepContext};

/// A three-point-bending test of a notched beam (see the module docs for the frame). Lengths
/// in mm, velocity in mm/s, times in s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BendingTest {
    /// Distance between the two support lines, mm (≤ LX).
    pub span: f64,
    /// Width of each support strip on the bottom face, mm.
    pub support_width: f64,
    /// Width of the loaded strip on the top face, centred at mid-span, mm.
    pub load_width: f64,
    /// Notch width b, mm (the CMOD nodes are those nearest x = LX/2 ∓ b/2 on the bottom face).
    pub notch_width: f64,
    /// Load-point speed (downward), mm/s.
    pub velocity: f64,
    /// Duration of the constant-acceleration start, s.
    pub ramp_time: f64,
    /// End time, s.
    pub end_time: f64,
    /// Curve rows to record over the run (≈).
    pub rows: usize,
    /// Stop once the load P has fallen below this fraction of its peak after the peak (0 = run
    /// to `end_time`; explicit runs, checked on every curve row). At physical mass the raw P
    /// oscillates by ±20 % about its mean (the rig's bending vibration), so a fraction near 1
    /// stops on an oscillation.
    #[serde(default)]
    pub stop_below_peak_fraction: f64,
}

impl BendingTest {
    /// The study's protocol (benchmarks.md §8) on a beam of span `span` mm: loaded strip 25 mm,
    /// support strips 25 mm (the study's plates), notch 5 mm, 15 mm/s after a 2 ms ramp, to
    /// t = 0.1 s (1.485 mm).
    pub fn benchmark_2026(span: f64) -> Self {
        BendingTest {
            span,
            support_width: 25.0,
            load_width: 25.0,
            notch_width: 5.0,
            velocity: 15.0,
            ramp_time: 0.002,
            end_time: 0.1,
            rows: 1000,
            stop_below_peak_fraction: 0.0,
        }
    }

    fn validate(&self) -> Result<()> {
        check_positive("span", self.span)?;
        check_positive("support_width", self.support_width)?;
        check_positive("load_width", self.load_width)?;
        check_positive("notch_width", self.notch_width)?;
        check_positive("velocity", self.velocity)?;
        check_positive("ramp_time", self.ramp_time)?;
        check_positive("end_time", self.end_time)?;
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

/// Peak and end figures of a bending curve.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BendingSummary {
    /// Largest load P, N.
    pub peak_force: f64,
    /// Time of the peak, s.
    pub time_at_peak: f64,
    /// Load-point displacement at the peak, mm.
    pub displacement_at_peak: f64,
    /// CMOD at the peak, mm.
    pub cmod_at_peak: f64,
    /// Load at the end of the record, N.
    pub final_force: f64,
    /// CMOD at the end of the record, mm.
    pub final_cmod: f64,
    /// Time at the end of the record, s.
    pub final_time: f64,
}

/// The result of a bending test.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BendingResult {
    /// Rows: `displacement` = load-point displacement δ (downward positive, mm), `force` = load
    /// P (N), `strain` = δ/span, `stress` = the nominal flexural stress `3 P S / (2 B D²)`
    /// (MPa; S span, B thickness, D depth).
    pub curve: Vec<CurveRow>,
    /// CMOD (mm), one per row of [`Self::curve`].
    pub cmod: Vec<f64>,
    /// Peak and end figures.
    pub bending: BendingSummary,
    /// Curve summary (peak nominal stress, energy error).
    pub summary: CurveSummary,
    /// The two CMOD nodes (left, right).
    pub cmod_nodes: [u32; 2],
    /// Nodes of the load strip.
    pub load_nodes: usize,
    /// Nodes of the two support strips.
    pub support_nodes: [usize; 2],
    /// Explicit steps taken.
    pub steps: usize,
    /// Time step, s.
    pub dt: f64,
    /// Mass-scaling factor used.
    pub mass_scaling: f64,
    /// Target time step of the selective mass scaling, s (`None` = none).
    #[serde(default)]
    pub target_time_step: Option<f64>,
    /// Translational mass added by the selective mass scaling, t.
    #[serde(default)]
    pub added_mass: f64,
    /// Added mass over the total translational mass (nodes and arms).
    #[serde(default)]
    pub added_mass_fraction: f64,
    /// Nodes whose mass the selective scaling raised.
    #[serde(default)]
    pub scaled_nodes: usize,
    /// Nodes of the model.
    pub nodes: usize,
    /// Facets of the model.
    pub facets: usize,
    /// Wall time, s.
    pub wall_seconds: f64,
    /// The law's named facet fields at the end ([`FacetLaw::fields`]).
    pub final_fields: Vec<(String, Vec<f64>)>,
    /// Normal crack opening of every facet at the end, mm (see
    /// [`super::axial::TestResult::final_normal_opening`]).
    pub final_normal_opening: Vec<f64>,
    /// Why a quasi-static run ended before the end time (a load step that did not converge).
    #[serde(default)]
    pub stopped: Option<String>,
    /// Quasi-static runs: the solver's totals (`None` for explicit runs).
    #[serde(default)]
    pub quasi_static: Option<crate::solver::quasi_static::Statistics>,
}

impl BendingResult {
    /// Writes `curve.csv` with the columns of [`curve::CURVE_HEADER`] plus `cmod` (mm), the
    /// format of the live curve of a three-point-bending `ldpm run`.
    pub fn write_csv(&self, path: &std::path::Path) -> Result<()> {
        curve::write_csv_with_columns(path, &self.curve, &CURVE_COLUMNS, &[&self.cmod])
    }
}

/// The extra columns of a bending curve after those of [`curve::CURVE_HEADER`]: the crack-mouth
/// opening, mm.
pub const CURVE_COLUMNS: [&str; 1] = ["cmod"];

/// Peak and end figures of rows with their CMOD.
pub fn bending_summary(rows: &[CurveRow], cmod: &[f64]) -> BendingSummary {
    let Some((i, pk)) = rows
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.force.total_cmp(&b.1.force))
    else {
        return BendingSummary::default();
    };
    let last = rows.len() - 1;
    BendingSummary {
        peak_force: pk.force,
        time_at_peak: pk.time,
        displacement_at_peak: pk.displacement,
        cmod_at_peak: cmod.get(i).copied().unwrap_or(0.0),
        final_force: rows[last].force,
        final_cmod: cmod.get(last).copied().unwrap_or(0.0),
        final_time: rows[last].time,
    }
}

struct Rec {
    every: usize,
    load: Vec<usize>,
    load_node: usize,
    cmod_nodes: [usize; 2],
    span: f64,
    area: f64,
    rows: Vec<CurveRow>,
    cmod: Vec<f64>,
    /// [`BendingTest::stop_below_peak_fraction`] and the peak stress so far, MPa.
    stop_fraction: f64,
    peak: f64,
}

impl<L: FacetLaw> Observer<L> for Rec {
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        if !ctx.step.is_multiple_of(self.every) {
            return;
        }
        let force = -resultant(ctx.reactions, &self.load);
        let disp = -ctx.q[self.load_node][1];
        let [a, b] = self.cmod_nodes;
        let cmod = ctx.q[b][0] - ctx.q[a][0];
        curve::record_with_columns(
            &mut self.rows,
            CurveRow::new(ctx.time, disp, force, self.span, self.area, ctx.energy),
            &[cmod],
        );
        self.cmod.push(cmod);
        if let Some(r) = self.rows.last() {
            self.peak = self.peak.max(r.stress);
        }
    }

    fn on_resume(&mut self, _ctx: &StepContext<'_, L>) {
        self.rows = curve::take_restored_rows();
        self.cmod = curve::take_restored_columns()
            .into_iter()
            .next()
            .unwrap_or_default();
        // A curve without its CMOD column cannot continue this record.
        self.cmod.resize(self.rows.len(), f64::NAN);
        self.peak = self.rows.iter().fold(0.0, |p, r| p.max(r.stress));
    }

    fn should_stop(&mut self, _ctx: &StepContext<'_, L>) -> bool {
        self.rows
            .last()
            .is_some_and(|r| curve::fell_below_peak(r, self.peak, self.stop_fraction))
    }
}

/// Prescribes u_y of the load-strip nodes: −`velocity` (mm/s) after the constant-acceleration
/// `ramp_time` (s); returns the indices of those constraints (for the load reaction).
fn prescribe_load_strip(
    bcs: &mut BoundaryConditions,
    load: &[u32],
    test: &BendingTest,
) -> Vec<usize> {
    let motion = History::Ramp {
        value: -test.velocity,
        t0: test.ramp_time,
    };
    load.iter()
        .map(|&n| bcs.velocity(n, Dof::Uy, motion.clone()))
        .collect()
}

fn bounds(x: &[Vec3]) -> (Vec3, Vec3) {
    crate::math::bounding_box(x)
}

/// The bottom surface nodes nearest the notch-mouth corners `(xm ∓ b/2, y_min, zm)`, each on
/// its side of the notch.
fn cmod_nodes(
    meso: &Mesostructure,
    lo: Vec3,
    xm: f64,
    zm: f64,
    notch_width: f64,
    tol: f64,
) -> Result<[usize; 2]> {
    let x = &meso.nodes.positions;
    let ns = meso.nodes.n_surface.min(x.len());
    let nearest = |p: Vec3, among: &dyn Fn(&Vec3) -> bool| -> Option<usize> {
        (0..ns)
            .filter(|&i| among(&x[i]))
            .min_by(|&i, &j| (x[i] - p).norm().total_cmp(&(x[j] - p).norm()))
    };
    let hb = 0.5 * notch_width;
    let ca = nearest(Vec3::new(xm - hb, lo.y, zm), &|p| {
        p.x <= xm - hb + tol && (p.y - lo.y).abs() <= tol
    });
    let cb = nearest(Vec3::new(xm + hb, lo.y, zm), &|p| {
        p.x >= xm + hb - tol && (p.y - lo.y).abs() <= tol
    });
    match (ca, cb) {
        (Some(a), Some(b)) => Ok([a, b]),
        _ => Err(Error::Geometry(
            "bending: no bottom surface nodes beside the notch mouth for the CMOD".into(),
        )),
    }
}

/// What the two bending set-ups hand to [`finish`].
struct Setup {
    bcs: BoundaryConditions,
    load_idx: Vec<usize>,
    load_node: usize,
    cmod: [usize; 2],
    span: f64,
    size: Vec3,
    support_nodes: [usize; 2],
    t_start: Instant,
}

fn finish<L: FacetLaw, O: Observer<L>>(
    meso: &Mesostructure,
    law: L,
    test: &BendingTest,
    solver: TestSolver,
    su: Setup,
    observer: &mut O,
) -> Result<BendingResult> {
    let n_load = su.load_idx.len();
    let mut model = model_from_mesostructure(meso, law)?;
    let mut bcs = su.bcs;
    // CMOD control (quasi-static): the load strip moves down at the test's velocity in the
    // pseudo-time λ (no ramp: u = −v λ), λ is solved for and the CMOD is followed.
    let follows_cmod = matches!(
        &solver,
        TestSolver::QuasiStatic(QuasiStaticRun {
            follow: Follow::Opening { .. },
            ..
        })
    );
    if follows_cmod {
        for &k in &su.load_idx {
            bcs.constraints[k].motion = Prescribed::Displacement(History::Linear {
                rate: -test.velocity,
            });
        }
    }
    let cmod_combination = [(6 * su.cmod[1], 1.0), (6 * su.cmod[0], -1.0)];
    let mut run =
        Prepared::with_opening(&mut model, bcs, &solver, test.end_time, &cmod_combination)?;
    let mut rec = Rec {
        every: run.row_interval(test.rows),
        load: su.load_idx,
        load_node: su.load_node,
        cmod_nodes: su.cmod,
        span: su.span,
        // σ_N = 3 P S / (2 B D²) = P / area.
        area: 2.0 * su.size.z * su.size.y * su.size.y / (3.0 * su.span),
        rows: Vec::with_capacity(test.rows + 2),
        cmod: Vec::with_capacity(test.rows + 2),
        stop_fraction: test.stop_below_peak_fraction,
        peak: 0.0,
    };
    let solved = run.run(&mut model, &mut (&mut rec, observer))?;
    let s = solved.explicit.unwrap_or(crate::solver::ExplicitSummary {
        steps: solved.steps,
        time: 0.0,
        dt: 0.0,
        stable_dt: 0.0,
        mass_scaling: 1.0,
        target_time_step: None,
        added_mass: 0.0,
        added_mass_fraction: 0.0,
        scaled_nodes: 0,
        energy: crate::solver::Energy::default(),
    });
    Ok(BendingResult {
        stopped: solved.stopped,
        quasi_static: solved.statistics,
        bending: bending_summary(&rec.rows, &rec.cmod),
        summary: curve::summarize(&rec.rows),
        curve: rec.rows,
        cmod: rec.cmod,
        cmod_nodes: su.cmod.map(|n| n as u32),
        load_nodes: n_load,
        support_nodes: su.support_nodes,
        steps: s.steps,
        dt: s.dt,
        mass_scaling: s.mass_scaling,
        target_time_step: s.target_time_step,
        added_mass: s.added_mass,
        added_mass_fraction: s.added_mass_fraction,
        scaled_nodes: s.scaled_nodes,
        nodes: model.n_nodes(),
        facets: model.n_facets(),
        wall_seconds: su.t_start.elapsed().as_secs_f64(),
        final_fields: facet_fields(&model),
        final_normal_opening: normal_openings(&model),
    })
}

/// Supports, load strip and CMOD nodes of the standalone set-up.
struct Standalone {
    size: Vec3,
    left: Vec<u32>,
    right: Vec<u32>,
    load: Vec<u32>,
    pin_z: u32,
    cmod: [usize; 2],
}

fn standalone(meso: &Mesostructure, test: &BendingTest) -> Result<Standalone> {
    test.validate()?;
    let x = &meso.nodes.positions;
    let (lo, hi) = bounds(x);
    let size = hi - lo;
    check_positive("beam length", size.x)?;
    check_positive("beam depth", size.y)?;
    check_positive("beam thickness", size.z)?;
    if test.span > size.x * (1.0 + 1e-9) {
        return Err(Error::param(
            "span",
            test.span,
            &format!("must not exceed the beam length {}", size.x),
        ));
    }
    let tol = 1e-6 * size.max();
    let xm = 0.5 * (lo.x + hi.x);
    let zm = 0.5 * (lo.z + hi.z);
    let strip = |y: f64, xc: f64, w: f64| {
        select_nodes(x, |p| {
            (p.y - y).abs() <= tol && (p.x - xc).abs() <= 0.5 * w + tol
        })
    };
    let left = strip(lo.y, xm - 0.5 * test.span, test.support_width);
    let right = strip(lo.y, xm + 0.5 * test.span, test.support_width);
    let load = strip(hi.y, xm, test.load_width);
    if left.is_empty() || right.is_empty() || load.is_empty() {
        return Err(Error::Geometry(format!(
            "bending needs support and load nodes: {} left, {} right, {} loaded",
            left.len(),
            right.len(),
            load.len()
        )));
    }
    let cmod = cmod_nodes(meso, lo, xm, zm, test.notch_width, tol)?;
    let pin_z = left
        .iter()
        .copied()
        .min_by(|&i, &j| {
            (x[i as usize].z - zm)
                .abs()
                .total_cmp(&(x[j as usize].z - zm).abs())
        })
        .unwrap_or(left[0]);
    Ok(Standalone {
        size,
        left,
        right,
        load,
        pin_z,
        cmod,
    })
}

/// Runs a three-point-bending test on a notched-beam mesostructure (frame of the module docs)
/// with the explicit solver, supports and load on the LDPM nodes.
pub fn run_bending<L: FacetLaw>(
    meso: &Mesostructure,
    law: L,
    test: &BendingTest,
    solver: ExplicitOptions,
) -> Result<BendingResult> {
    run_bending_observed(meso, law, test, solver, &mut ())
}

/// [`run_bending`] with an extra observer called after the test's recorder at every step (e.g.
/// a [`crate::solver::Progress`]).
pub fn run_bending_observed<L: FacetLaw, O: Observer<L>>(
    meso: &Mesostructure,
    law: L,
    test: &BendingTest,
    solver: impl Into<TestSolver>,
    observer: &mut O,
) -> Result<BendingResult> {
    let t_start = Instant::now();
    let Standalone {
        size,
        left,
        right,
        load,
        pin_z,
        cmod,
    } = standalone(meso, test)?;
    let mut bcs = standalone_supports(&left, &right, pin_z);
    let load_idx = prescribe_load_strip(&mut bcs, &load, test);
    let su = Setup {
        bcs,
        load_idx,
        load_node: load[0] as usize,
        cmod,
        span: test.span,
        size,
        support_nodes: [left.len(), right.len()],
        t_start,
    };
    finish(meso, law, test, solver.into(), su, observer)
}

/// The standalone rig's supports: the left support line pinned (u_x, u_y), the right one a
/// roller (u_y), and one node's u_z against the rigid-body motion along z.
fn standalone_supports(left: &[u32], right: &[u32], pin_z: u32) -> BoundaryConditions {
    let mut bcs = BoundaryConditions::new();
    for &n in left {
        bcs.fix(n, Dof::Uy);
        bcs.fix(n, Dof::Ux);
    }
    bcs.fix(pin_z, Dof::Uz);
    for &n in right {
        bcs.fix(n, Dof::Uy);
    }
    bcs
}

/// Quasi-static three-point bending under **CMOD control** (the study's stretch protocol):
/// the standalone set-up of [`run_bending`] (same supports, load strip, CMOD nodes) run by
/// [`run_bending_observed`] with [`Follow::Opening`]: the indirect control
/// `τ = u_x(right mouth node) − u_x(left mouth node)` = CMOD ([`Control::Indirect`](crate::solver::quasi_static::Control::Indirect)) is
/// increased from 0 to `cmod_end` (mm) starting with `increment` (mm), and the load strip's
/// vertical displacement `−velocity·λ` (mm) is solved for at each step, so the softening branch
/// is followed past the peak. Rows: `time` = λ (s, the pseudo-time of the strip moving at
/// `test.velocity` without a ramp), `displacement` = the load-point displacement (mm), `force`
/// = P (N). `test.ramp_time` and `test.end_time` are not used.
pub fn run_bending_cmod_quasi_static<L: FacetLaw>(
    meso: &Mesostructure,
    law: L,
    test: &BendingTest,
    cmod_end: f64,
    increment: f64,
    options: QuasiStaticOptions,
) -> Result<BendingResult> {
    check_positive("cmod_end", cmod_end)?;
    check_positive("increment", increment)?;
    let solver = TestSolver::QuasiStatic(QuasiStaticRun {
        options,
        increment: 0.01 * test.end_time,
        follow: Follow::Opening {
            end: cmod_end,
            increment,
        },
    });
    run_bending_observed(meso, law, test, solver, &mut ())
}

/// The study's rig (benchmarks.md §8) around an LDPM core (frame of the module docs): the core's
/// end faces x = x_min and x = x_max are each tied to a rigid body ([`RigidTie::bonded`],
/// reference point the face centroid) that carries the condensed spring and the added mass of
/// an elastic arm ([`ElasticArm`]: `arms[0]` on the x_min face, `arms[1]` on the x_max face);
/// the arms' supports are the only supports. Load strip, protocol, CMOD and records are those of
/// [`run_bending`]; `test.span` and `test.support_width` are not used (the span is the core
/// length plus the two arms' support distances, 1126 mm for [`ElasticArm::study`]).
pub fn run_bending_with_arms<L: FacetLaw>(
    meso: &Mesostructure,
    law: L,
    test: &BendingTest,
    arms: [ElasticArm; 2],
    solver: ExplicitOptions,
) -> Result<BendingResult> {
    run_bending_with_arms_observed(meso, law, test, arms, solver, &mut ())
}

/// [`run_bending_with_arms`] with an extra observer called after the test's recorder at every
/// step (e.g. a [`crate::solver::Progress`]).
pub fn run_bending_with_arms_observed<L: FacetLaw, O: Observer<L>>(
    meso: &Mesostructure,
    law: L,
    test: &BendingTest,
    arms: [ElasticArm; 2],
    solver: impl Into<TestSolver>,
    observer: &mut O,
) -> Result<BendingResult> {
    test.validate()?;
    let t_start = Instant::now();
    let x = &meso.nodes.positions;
    let (lo, hi) = bounds(x);
    let size = hi - lo;
    check_positive("beam length", size.x)?;
    check_positive("beam depth", size.y)?;
    check_positive("beam thickness", size.z)?;
    if arms[0].direction > 0.0 || arms[1].direction < 0.0 {
        return Err(Error::param(
            "arms",
            format!("directions {} and {}", arms[0].direction, arms[1].direction),
            "arms[0] must extend towards −x (left face), arms[1] towards +x",
        ));
    }
    let tol = 1e-6 * size.max();
    let (xm, ym, zm) = (
        0.5 * (lo.x + hi.x),
        0.5 * (lo.y + hi.y),
        0.5 * (lo.z + hi.z),
    );
    let mut bcs = BoundaryConditions::new();
    let mut face_nodes = [0usize; 2];
    for (k, (arm, xf)) in arms.iter().zip([lo.x, hi.x]).enumerate() {
        let nodes = nodes_on_plane(x, 0, xf, tol);
        if nodes.len() < 3 {
            return Err(Error::Geometry(format!(
                "bending: {} nodes on the face x = {xf} for the arm",
                nodes.len()
            )));
        }
        face_nodes[k] = nodes.len();
        let tie = RigidTie::bonded(nodes, Vec3::new(xf, ym, zm))
            .with_stiffness(arm.stiffness()?)
            .with_mass(arm.mass()?);
        bcs.rigid_tie(tie);
    }
    let load = select_nodes(x, |p| {
        (p.y - hi.y).abs() <= tol && (p.x - xm).abs() <= 0.5 * test.load_width + tol
    });
    if load.is_empty() {
        return Err(Error::Geometry(
            "bending: no loaded nodes on the top face".into(),
        ));
    }
    let cmod = cmod_nodes(meso, lo, xm, zm, test.notch_width, tol)?;
    let load_idx = prescribe_load_strip(&mut bcs, &load, test);
    let su = Setup {
        bcs,
        load_idx,
        load_node: load[0] as usize,
        cmod,
        span: size.x + arms[0].support + arms[1].support,
        size,
        support_nodes: face_nodes,
        t_start,
    };
    finish(meso, law, test, solver.into(), su, observer)
}

/// The study's support span, mm (benchmarks.md §8).
pub const STUDY_SPAN: f64 = 1126.0;
/// The study's arm length beyond each support, mm: 525.5 mm arms with the supports 513 mm from
/// the faces of its 100 mm core.
pub const STUDY_OVERHANG: f64 = 12.5;

/// An elastic arm of the study's bending rig (benchmarks.md §8): a prismatic Timoshenko beam of
/// the core's section continuing the beam axis x from a core face, with a support (pin) at
/// `support` mm from the face and a free end at `length` mm. Its effect on the core is condensed
/// to the face's reference point (the face centroid) as a 6×6 spring to ground
/// ([`ElasticArm::stiffness`]) and a 6×6 added mass ([`ElasticArm::mass`]), to be carried by
/// a rigid tie of the face nodes. Units: MPa, mm, t/mm³.
///
/// **Stiffness, closed form.** DOFs `[Ux, Uy, Uz, Rx, Ry, Rz]` at the reference point, `d` the
/// signed x distance from the face to the support (`L = |d|`), `A = B D`, `I_z = B D³/12`
/// (bending in x–y), `I_y = D B³/12` (x–z), `G = E/(2(1+ν))`, Cowper's shear coefficient
/// `κ = 10(1+ν)/(12+11ν)`, `J = D B³ [1/3 − 0.21 (B/D)(1 − B⁴/(12 D⁴))]` (B ≤ D; Roark's
/// rectangle). The support holds the translations v, w at the beam axis (and u for a pin), the
/// twist, and leaves the bending rotations free. Condensing the far-end rotation of the
/// Timoshenko element (`Φ = 12 E I/(κ G A L²)`)
///
/// ```text
/// K₄ = E I/((1+Φ) L³) [ 12  6L  −12  6L ; 6L (4+Φ)L² −6L (2−Φ)L² ; … ]   (v₁, θ₁, v₂, θ₂)
/// v₂ = 0, M₂ = 0  ⇒  K_c = 3 E I/(L³ (1 + Φ/4)) [ 1  −s ; −s  s² ]          (v₁, θ₁)
/// ```
///
/// with `s = −d` for (Uy, Rz) (θ_z = dv/dx) and `s = d` for (Uz, Ry) (θ_y = −dw/dx): rank one,
/// the rigid rotation about the pin costs nothing, and `1/k = L³/(3EI) + L/(κGA)` is the
/// Timoshenko cantilever flexibility. Axial `E A/L` (pin only), torsion `G J/L`.
///
/// **Mass.** The rigid-body mass of the whole arm (`ρ B D length`) about the reference point,
/// `[m I, −[S]×; [S]×, J_ref]` with `S = m c` (c the arm's centroid) as for the cells
/// (formulation §5.2): exact for every rigid motion of the arm, in particular the rotation
/// about the support that dominates its motion.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ElasticArm {
    /// Young's modulus, MPa.
    pub young: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Density, t/mm³.
    pub density: f64,
    /// Length from the face to the free end, mm.
    pub length: f64,
    /// Distance from the face to the support, mm (0 < support ≤ length).
    pub support: f64,
    /// Section depth D (along y), mm.
    pub depth: f64,
    /// Section thickness B (along z), mm.
    pub thickness: f64,
    /// +1: the arm extends towards +x from the face, −1 towards −x.
    pub direction: f64,
    /// Whether the support also holds the axial translation (pin) or not (roller).
    pub pinned: bool,
}

impl ElasticArm {
    /// The study's arms (benchmarks.md §8): E 39 000 MPa, ν 0.2, ρ 2.338e-9 t/mm³, 525.5 mm
    /// long, section 200 (depth) × 100 (thickness) mm, supports at 1126/2 mm from mid-span,
    /// i.e. 513 mm from the core faces x = 0 (left, pinned) and x = 100 (right, roller).
    pub fn study(left: bool) -> Self {
        let support = 0.5 * STUDY_SPAN - 50.0;
        ElasticArm {
            young: 39000.0,
            poisson: 0.2,
            density: 2.338e-9,
            length: support + STUDY_OVERHANG,
            support,
            depth: 200.0,
            thickness: 100.0,
            direction: if left { -1.0 } else { 1.0 },
            pinned: left,
        }
    }

    /// The study's arms for a core of length `core` (mm, along x) and section `depth` ×
    /// `thickness` (mm): the supports `span` mm apart (centred on the core), each arm reaching
    /// `overhang` mm beyond its support. `ElasticArm::for_core(left, 100, 200, 100, 1126, 12.5)`
    /// is [`ElasticArm::study`]. A core longer than the study's 100 mm moves the rigid face ties
    /// away from the notch (docs/validation.md §10.1) at the same span. Errors: `span ≤ core`,
    /// a non-positive size or overhang.
    pub fn for_core(
        left: bool,
        core: f64,
        depth: f64,
        thickness: f64,
        span: f64,
        overhang: f64,
    ) -> Result<Self> {
        check_positive("core length", core)?;
        check_positive("span", span)?;
        check_positive("overhang", overhang)?;
        if span <= core {
            return Err(Error::param(
                "span",
                span,
                &format!("must exceed the core's length {core} mm (the supports are on the arms)"),
            ));
        }
        let support = 0.5 * (span - core);
        let arm = ElasticArm {
            depth,
            thickness,
            support,
            length: support + overhang,
            ..ElasticArm::study(left)
        };
        arm.validate()?;
        Ok(arm)
    }

    /// Checks the parameters.
    pub fn validate(&self) -> Result<()> {
        check_positive("arm.young", self.young)?;
        crate::error::check_range("arm.poisson", self.poisson, -0.99, 0.49)?;
        check_positive("arm.density", self.density)?;
        check_positive("arm.length", self.length)?;
        check_positive("arm.support", self.support)?;
        check_positive("arm.depth", self.depth)?;
        check_positive("arm.thickness", self.thickness)?;
        if self.support > self.length {
            return Err(Error::param(
                "arm.support",
                self.support,
                &format!("must not exceed arm.length = {}", self.length),
            ));
        }
        if self.direction.abs() != 1.0 {
            return Err(Error::param(
                "arm.direction",
                self.direction,
                "must be +1 or -1",
            ));
        }
        Ok(())
    }

    /// Condensed stiffness at the face's reference point (see the type docs), N/mm, N, N·mm.
    pub fn stiffness(&self) -> Result<Mat6> {
        self.validate()?;
        let (e, nu) = (self.young, self.poisson);
        let (b, h, l) = (self.thickness, self.depth, self.support);
        let d = self.direction * l;
        let g = e / (2.0 * (1.0 + nu));
        let kappa = 10.0 * (1.0 + nu) / (12.0 + 11.0 * nu);
        let a = b * h;
        let bend = |i: f64| {
            let phi = 12.0 * e * i / (kappa * g * a * l * l);
            3.0 * e * i / (l * l * l * (1.0 + 0.25 * phi))
        };
        let (kv, kw) = (bend(b * h * h * h / 12.0), bend(h * b * b * b / 12.0));
        let (t, w) = (b.min(h), b.max(h));
        let j =
            w * t.powi(3) * (1.0 / 3.0 - 0.21 * (t / w) * (1.0 - t.powi(4) / (12.0 * w.powi(4))));
        let mut k = Mat6::zeros();
        if self.pinned {
            k[(0, 0)] = e * a / l;
        }
        k[(3, 3)] = g * j / l;
        // (Uy, Rz): zero mode v = −d θz.
        k[(1, 1)] = kv;
        k[(1, 5)] = d * kv;
        k[(5, 1)] = d * kv;
        k[(5, 5)] = d * d * kv;
        // (Uz, Ry): zero mode w = d θy.
        k[(2, 2)] = kw;
        k[(2, 4)] = -d * kw;
        k[(4, 2)] = -d * kw;
        k[(4, 4)] = d * d * kw;
        Ok(k)
    }

    /// Rigid-body mass of the arm about the face's reference point (see the type docs), t,
    /// t·mm, t·mm².
    pub fn mass(&self) -> Result<Mat6> {
        self.validate()?;
        let (b, h, l) = (self.thickness, self.depth, self.length);
        let m = self.density * b * h * l;
        let c = Vec3::new(0.5 * self.direction * l, 0.0, 0.0);
        let jc = Mat3::from_diagonal(&Vec3::new(
            m * (h * h + b * b) / 12.0,
            m * (l * l + b * b) / 12.0,
            m * (l * l + h * h) / 12.0,
        ));
        let j = jc + (Mat3::identity() * c.norm_squared() - c * c.transpose()) * m;
        let sk = skew(&(c * m));
        let mut out = Mat6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Mat3::identity() * m));
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-sk));
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&sk);
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&j);
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn benchmark_protocol_matches_the_study() {
        // u = 3750 t² for t ≤ 2 ms, then 0.015 + 15 (t − 0.002) (benchmarks.md §8).
        let t = BendingTest::benchmark_2026(1126.0);
        let h = History::Ramp {
            value: t.velocity,
            t0: t.ramp_time,
        };
        assert!((h.integral(0.001) - 3750.0 * 1e-6).abs() < 1e-15);
        assert!((h.integral(0.1) - 1.485).abs() < 1e-12);
        assert!(t.validate().is_ok());
        let mut bad = t.clone();
        bad.span = -1.0;
        assert!(bad.validate().unwrap_err().to_string().contains("span"));
    }

    #[test]
    fn arms_for_a_longer_core_keep_the_span_and_the_beam_length() {
        // The study's rig: 525.5 mm arms, supports 513 mm from the faces of the 100 mm core
        // (benchmarks.md §8: span 1126 mm, beam 1151 mm).
        for left in [true, false] {
            let a = ElasticArm::for_core(left, 100.0, 200.0, 100.0, 1126.0, 12.5).unwrap();
            assert_eq!(a, ElasticArm::study(left));
            let b = ElasticArm::for_core(left, 300.0, 200.0, 100.0, 1126.0, 12.5).unwrap();
            assert_eq!(300.0 + 2.0 * b.support, 1126.0);
            assert_eq!(300.0 + 2.0 * b.length, 1151.0);
            assert_eq!(b.direction, a.direction);
            assert_eq!(b.pinned, left);
        }
        let e = ElasticArm::for_core(true, 1200.0, 200.0, 100.0, 1126.0, 12.5).unwrap_err();
        assert!(
            e.to_string().contains("span") && e.to_string().contains("1200"),
            "{e}"
        );
        let e = ElasticArm::for_core(true, 300.0, 200.0, 100.0, 1126.0, -1.0).unwrap_err();
        assert!(e.to_string().contains("overhang"), "{e}");
    }

    #[test]
    fn summary_picks_the_peak_and_the_end() {
        let rows: Vec<CurveRow> = [(0.0, 0.0), (0.01, 3.0), (0.02, 1.0)]
            .iter()
            .map(|&(time, force)| CurveRow {
                time,
                force,
                displacement: 10.0 * time,
                ..CurveRow::default()
            })
            .collect();
        let s = bending_summary(&rows, &[0.0, 0.1, 0.5]);
        assert_eq!(s.peak_force, 3.0);
        assert_eq!(s.cmod_at_peak, 0.1);
        assert_eq!(s.final_cmod, 0.5);
        assert_eq!(s.final_time, 0.02);
        assert_eq!(bending_summary(&[], &[]).peak_force, 0.0);
    }

    #[test]
    fn arm_stiffness_is_the_condensed_timoshenko_element() {
        use nalgebra::{Matrix2, Matrix4};
        for left in [true, false] {
            let arm = ElasticArm::study(left);
            let k = arm.stiffness().unwrap();
            let (e, nu, l) = (arm.young, arm.poisson, arm.support);
            let (b, h) = (arm.thickness, arm.depth);
            let g = e / (2.0 * (1.0 + nu));
            let kappa = 10.0 * (1.0 + nu) / (12.0 + 11.0 * nu);
            let i = b * h.powi(3) / 12.0;
            let phi = 12.0 * e * i / (kappa * g * b * h * l * l);
            let c = e * i / ((1.0 + phi) * l.powi(3));
            // The textbook 4×4 Timoshenko element (v1, θ1, v2, θ2), element from the face
            // (x = 0) to the support at x = d; for the left arm the element runs backwards,
            // which flips the sign of the rotations' coupling: use the local coordinate
            // ξ = x·direction, θ_ξ = θz·direction.
            let k4 = Matrix4::new(
                12.0,
                6.0 * l,
                -12.0,
                6.0 * l,
                6.0 * l,
                (4.0 + phi) * l * l,
                -6.0 * l,
                (2.0 - phi) * l * l,
                -12.0,
                -6.0 * l,
                12.0,
                -6.0 * l,
                6.0 * l,
                (2.0 - phi) * l * l,
                -6.0 * l,
                (4.0 + phi) * l * l,
            ) * c;
            // Condense θ2 (free) with v2 = 0.
            let kaa = Matrix2::new(k4[(0, 0)], k4[(0, 1)], k4[(1, 0)], k4[(1, 1)]);
            let kab = nalgebra::Vector2::new(k4[(0, 3)], k4[(1, 3)]);
            let kc = kaa - kab * kab.transpose() / k4[(3, 3)];
            // Local (v, θ_ξ) → global (Uy, Rz): θz = direction·θ_ξ.
            let s = arm.direction;
            let rel = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
            // The element's end 1 is the face; the element runs from the face to the support.
            assert!(
                rel(k[(1, 1)], kc[(0, 0)]),
                "{} vs {}",
                k[(1, 1)],
                kc[(0, 0)]
            );
            assert!(
                rel(k[(1, 5)], s * kc[(0, 1)]),
                "{} vs {}",
                k[(1, 5)],
                s * kc[(0, 1)]
            );
            assert!(rel(k[(5, 5)], kc[(1, 1)]));
            // Rigid rotation about the support: no force, no moment.
            let d = arm.direction * arm.support;
            let q = crate::math::Vec6::new(0.0, -d * 1e-3, 0.0, 0.0, 0.0, 1e-3);
            assert!((k * q).norm() <= 1e-9 * k.norm() * 1e-3);
            let q = crate::math::Vec6::new(0.0, 0.0, d * 1e-3, 0.0, 1e-3, 0.0);
            assert!((k * q).norm() <= 1e-9 * k.norm() * 1e-3);
            // With the rotation held, the Timoshenko cantilever flexibility.
            let flex = l.powi(3) / (3.0 * e * i) + l / (kappa * g * b * h);
            assert!(rel(k[(1, 1)], 1.0 / flex));
            assert_eq!(k[(0, 0)] > 0.0, left);
        }
    }

    #[test]
    fn arm_mass_gives_the_kinetic_energy_of_a_rotation_about_the_support() {
        let arm = ElasticArm::study(true);
        let m = arm.mass().unwrap();
        // Rotation ω about z through the support at x = −513 (face at x = 0): the face point
        // moves with U = ω × (0 − x_s), Θ = ω e_z.
        let w = 2.0;
        let xs = Vec3::new(-arm.support, 0.0, 0.0);
        let u = Vec3::new(0.0, 0.0, w).cross(&(-xs));
        let q = crate::math::Vec6::new(u.x, u.y, u.z, 0.0, 0.0, w);
        let ke = 0.5 * q.dot(&(m * q));
        // Closed form: ½ ω² J_s, J_s = mass·((L² + D²)/12 + (L/2 − L_s)²).
        let mass = arm.density * arm.length * arm.depth * arm.thickness;
        let js = mass
            * ((arm.length.powi(2) + arm.depth.powi(2)) / 12.0
                + (0.5 * arm.length - arm.support).powi(2));
        assert!((ke - 0.5 * w * w * js).abs() <= 1e-12 * ke);
        assert!((m - m.transpose()).norm() <= 1e-15 * m.norm());
        let mut bad = arm;
        bad.support = 600.0;
        assert!(bad
            .stiffness()
            .unwrap_err()
            .to_string()
            .contains("arm.support"));
    }
}
