//! Triaxial compression of a cylinder (axis z, issue 6): phase 1 hydrostatic compression to the
//! confining pressure `σ_c` (MPa) on the whole surface, phase 2 axial loading by a rigid
//! platen at a prescribed velocity with the confining pressure held on the surface.
//!
//! - Phase 1 is [`super::hydrostatic`]: consistent nodal forces of the pressure on the boundary
//!   triangles, 3-2-1 restraint; the pressure rises with a smooth start to `σ_c` over
//!   [`TriaxialTest::confinement_time`] and is then held for [`TriaxialTest::hold_time`].
//! - Phase 2 starts a second explicit run from the state at the end of phase 1 (same model with
//!   its facet histories, same DOFs and velocities, same time step and scaled masses, through
//!   the public [`Explicit::new`] / [`Explicit::set_initial`]; no solver change): every node of
//!   the bottom face `z = z_min` holds its axial translation and its tilting rotations θx, θy
//!   where phase 1 left them (frictionless seated platen), every node of the top face follows
//!   the axial velocity history (constant-acceleration start over `ramp_time`, then `velocity`
//!   downward) with θx, θy held; the two restraint nodes A, B of the bottom face keep holding the
//!   in-plane rigid motions. The pressure loads stay on (on the platen nodes they add to the
//!   platen force).
//! - Curve (phase 2): `strain` = axial strain since the start of phase 2 (top-platen
//!   displacement / H, compression positive), `stress` = the deviator `σ_a − σ_c` = the platen
//!   force beyond the confinement (the sum of the reactions of the top platen) over the area of
//!   the top face's boundary triangles, MPa; [`TriaxialResult::lateral_strain`] is the mean
//!   radial displacement of the lateral surface nodes since the start of phase 2 over the radius
//!   (extension positive).
//!
//! With `σ_c = 0` phase 1 is skipped and the test is an unconfined compression between
//! frictionless platens.
//!
//! The restart of phase 2 re-enters the leapfrog with the half-step start of
//! [`Explicit::step`] (`V^{−½} = v − ½Δt M⁻¹(F_ext − F_int)`), a perturbation of order
//! `Δt·|acceleration|` that vanishes in a quasi-static phase 1. Energies of phase 2 are counted
//! from its start.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::axial::{facet_fields, model_from_mesostructure};
use super::curve::{self, CurveRow, CurveSummary};
use super::hydrostatic::{add_three_two_one, three_two_one};
use super::pressure::{
    boundary_faces, enclosed_volume, pressure_loads, surface_area, BoundaryFace,
};
use crate::error::{check_non_negative, check_positive, Error, Result};
use crate::law::FacetLaw;
use crate::math::Vec3;
use crate::mechanics::bc::{nodes_on_plane, resultant};
use crate::mechanics::{BoundaryConditions, Dof, History};
use crate::mesostructure::Mesostructure;
use crate::solver::{Explicit, ExplicitOptions, Observer, ObserverState, StepContext};

/// A triaxial compression test. Pressure in MPa, velocity in mm/s, times in s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TriaxialTest {
    /// Confining pressure σ_c, MPa (≥ 0; 0 = unconfined, no phase 1).
    pub confinement: f64,
    /// Duration of the pressure rise of phase 1, s.
    pub confinement_time: f64,
    /// Time the pressure is held before the axial loading, s (≥ 0).
    pub hold_time: f64,
    /// Speed of the top platen in phase 2 (downward), mm/s.
    pub velocity: f64,
    /// Duration of the constant-acceleration start of the platen, s.
    pub ramp_time: f64,
    /// Duration of phase 2, s.
    pub end_time: f64,
    /// Curve rows to record over phase 2 (≈), and as many over phase 1.
    pub rows: usize,
}

impl TriaxialTest {
    fn validate(&self) -> Result<()> {
        check_non_negative("confinement", self.confinement)?;
        if self.confinement > 0.0 {
            check_positive("confinement_time", self.confinement_time)?;
        }
        check_non_negative("hold_time", self.hold_time)?;
        check_positive("velocity", self.velocity)?;
        check_positive("ramp_time", self.ramp_time)?;
        check_positive("end_time", self.end_time)?;
        if self.rows == 0 {
            return Err(Error::param("rows", 0, "must be >= 1"));
        }
        Ok(())
    }

    /// Duration of phase 1 (the pressure rise and hold), s: `confinement_time + hold_time`, or 0
    /// when σ_c = 0 (no phase 1).
    pub fn confinement_phase_time(&self) -> f64 {
        if self.confinement > 0.0 {
            self.confinement_time + self.hold_time
        } else {
            0.0
        }
    }

    /// Duration of both phases, s: the clock an observer of [`run_triaxial_observed`] runs to
    /// (phase 1 ends at the first whole time step past [`Self::confinement_phase_time`], so
    /// that clock can pass this by less than a step).
    pub fn total_time(&self) -> f64 {
        self.confinement_phase_time() + self.end_time
    }

    /// The confining-pressure history: a smooth (quadratic over the first 10 %) rise to σ_c at
    /// `confinement_time`, then constant, MPa.
    pub fn pressure_history(&self) -> History {
        let (p, t) = (
            self.confinement,
            self.confinement_time.max(f64::MIN_POSITIVE),
        );
        let t1 = 0.1 * t;
        let slope = p / (t - 0.5 * t1);
        let mut pts: Vec<(f64, f64)> = (0..=10)
            .map(|k| {
                let s = t1 * k as f64 / 10.0;
                (s, 0.5 * slope / t1 * s * s)
            })
            .collect();
        pts.push((t, p));
        History::Table(pts)
    }
}

/// The result of a triaxial test.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TriaxialResult {
    /// Phase 1 as a hydrostatic curve (`stress` = pressure, `strain` = volumetric strain, see
    /// [`super::hydrostatic::HydrostaticResult::curve`]); empty when σ_c = 0.
    pub confinement_curve: Vec<CurveRow>,
    /// Phase 2: deviator `σ_a − σ_c` (MPa) against the axial strain since the start of phase 2
    /// (`displacement` = top-platen displacement, mm; `force` = platen force beyond the
    /// confinement, N).
    pub curve: Vec<CurveRow>,
    /// Lateral strain (mean radial displacement / R since the start of phase 2, extension
    /// positive), one per row of [`Self::curve`].
    pub lateral_strain: Vec<f64>,
    /// Summary of the phase-2 curve (peak deviator, strain at peak, modulus).
    pub summary: CurveSummary,
    /// Confining pressure, MPa.
    pub confinement: f64,
    /// Deviator at the end of the run over its peak (1 = no softening).
    pub residual_ratio: f64,
    /// Steps of phase 1 and phase 2.
    pub steps: [usize; 2],
    /// Time step, s.
    pub dt: f64,
    /// Mass-scaling factor used.
    pub mass_scaling: f64,
    /// Selective mass scaling (`ExplicitOptions::target_time_step`): the added translational
    /// mass over the model's total; `None` without it (the masses are scaled once, before
    /// phase 1; phase 2 keeps them).
    #[serde(default)]
    pub added_mass_fraction: Option<f64>,
    /// Selective mass scaling: nodes whose mass was raised; `None` without it.
    #[serde(default)]
    pub scaled_nodes: Option<usize>,
    /// Nodes of the model.
    pub nodes: usize,
    /// Facets of the model.
    pub facets: usize,
    /// Wall time, s.
    pub wall_seconds: f64,
    /// The law's named facet fields at the end ([`FacetLaw::fields`]).
    pub final_fields: Vec<(String, Vec<f64>)>,
}

struct Phase1<'a> {
    every: usize,
    faces: &'a [BoundaryFace],
    x0: &'a [Vec3],
    v0: f64,
    area: f64,
    pressure: &'a History,
    rows: Vec<CurveRow>,
}

impl<L: FacetLaw> Observer<L> for Phase1<'_> {
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        if !ctx.step.is_multiple_of(self.every) {
            return;
        }
        let (q, x0) = (ctx.q, self.x0);
        let v = enclosed_volume(self.faces, |i| {
            let i = i as usize;
            x0[i] + Vec3::new(q[i][0], q[i][1], q[i][2])
        });
        let p = self.pressure.value(ctx.time);
        curve::record(
            &mut self.rows,
            CurveRow::new(
                ctx.time,
                (self.v0 - v) / self.area,
                p * self.area,
                self.v0 / self.area,
                self.area,
                ctx.energy,
            ),
        );
    }

    fn on_resume(&mut self, _ctx: &StepContext<'_, L>) {
        self.rows = curve::take_restored_rows();
    }
}

struct Phase2<'a> {
    every: usize,
    top: Vec<usize>,
    top_node: usize,
    lateral: &'a [u32],
    x0: &'a [Vec3],
    length: f64,
    radius: f64,
    area: f64,
    rows: Vec<CurveRow>,
    /// What phase 2 took from phase 1 and its lateral strains (saved with its checkpoints).
    st: Phase2State,
    /// After a resume in phase 2: phase 1's rows, taken back from the live curve.
    confinement_rows: Option<Vec<CurveRow>>,
}

/// Key of the phase-2 state in a checkpoint's observer state.
const PHASE2_KEY: &str = "triaxial_phase2";

/// What phase 2 takes from phase 1 and records beside the rows (kept in its checkpoints).
#[derive(Serialize, Deserialize)]
struct Phase2State {
    /// Rows of phase 1 before phase 2's in the live curve.
    phase1_rows: usize,
    /// Steps and time (s) of phase 1.
    steps1: usize,
    t_offset: f64,
    /// Top-platen displacement and mean radial displacement at the end of phase 1, mm.
    uz0: f64,
    ur0: f64,
    /// Lateral strain of every phase-2 row.
    lateral_strain: Vec<f64>,
}

fn mean_radial(lateral: &[u32], x0: &[Vec3], q: &[crate::math::Vec6]) -> f64 {
    if lateral.is_empty() {
        return 0.0;
    }
    let s: f64 = lateral
        .iter()
        .map(|&n| {
            let (p, u) = (x0[n as usize], q[n as usize]);
            let r = p.x.hypot(p.y);
            if r > 0.0 {
                (u[0] * p.x + u[1] * p.y) / r
            } else {
                0.0
            }
        })
        .sum();
    s / lateral.len() as f64
}

impl<L: FacetLaw> Observer<L> for Phase2<'_> {
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        if !ctx.step.is_multiple_of(self.every) {
            return;
        }
        let force = -resultant(ctx.reactions, &self.top);
        let disp = self.st.uz0 - ctx.q[self.top_node][2];
        curve::record(
            &mut self.rows,
            CurveRow::new(
                self.st.t_offset + ctx.time,
                disp,
                force,
                self.length,
                self.area,
                ctx.energy,
            ),
        );
        let ur = mean_radial(self.lateral, self.x0, ctx.q);
        self.st
            .lateral_strain
            .push((ur - self.st.ur0) / self.radius);
    }

    fn on_resume(&mut self, _ctx: &StepContext<'_, L>) {
        let mut rows = curve::take_restored_rows();
        let split = self.st.phase1_rows.min(rows.len());
        self.rows = rows.split_off(split);
        self.confinement_rows = Some(rows);
    }

    fn save_state(&self, state: &mut ObserverState) {
        if let Ok(v) = serde_json::to_value(&self.st) {
            state.insert(PHASE2_KEY.into(), v);
        }
    }
}

/// An observer of both phases on one clock: phase 2's steps and times continue phase 1's, the
/// observer is started once (by the first phase run) and finished once (by phase 2).
struct Phased<'o, O> {
    inner: &'o mut O,
    /// Steps and time (s) of the phases before this one.
    step0: usize,
    t0: f64,
    /// Whether this phase starts, and whether it finishes, the observer's run.
    first: bool,
    last: bool,
}

impl<O> Phased<'_, O> {
    fn shift<'a, L: FacetLaw>(&self, ctx: &StepContext<'a, L>) -> StepContext<'a, L> {
        StepContext {
            step: ctx.step + self.step0,
            time: ctx.time + self.t0,
            ..*ctx
        }
    }
}

impl<L: FacetLaw, O: Observer<L>> Observer<L> for Phased<'_, O> {
    fn on_start(&mut self, ctx: &StepContext<'_, L>) {
        if self.first {
            let c = self.shift(ctx);
            self.inner.on_start(&c);
        }
    }
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        let c = self.shift(ctx);
        self.inner.on_step(&c);
    }
    fn should_stop(&mut self, ctx: &StepContext<'_, L>) -> bool {
        // Phase 1 always reaches σ_c; the observer may end phase 2.
        let c = self.shift(ctx);
        self.last && self.inner.should_stop(&c)
    }
    fn on_finish(&mut self, ctx: &StepContext<'_, L>) {
        if self.last {
            let c = self.shift(ctx);
            self.inner.on_finish(&c);
        }
    }
    fn wants_checkpoint(&mut self, ctx: &StepContext<'_, L>) -> bool {
        let c = self.shift(ctx);
        self.inner.wants_checkpoint(&c)
    }
    fn on_checkpoint(&mut self, step: usize, json: &str) {
        self.inner.on_checkpoint(step, json);
    }
    fn on_resume(&mut self, ctx: &StepContext<'_, L>) {
        let c = self.shift(ctx);
        self.inner.on_resume(&c);
    }
    fn save_state(&self, state: &mut ObserverState) {
        self.inner.save_state(state);
    }
    fn restore_state(&mut self, state: &ObserverState) {
        self.inner.restore_state(state);
    }
}

/// Runs a triaxial compression test on a cylindrical mesostructure (axis z through
/// x = y = 0) with the explicit solver; see the module docs.
pub fn run_triaxial<L: FacetLaw>(
    meso: &Mesostructure,
    law: L,
    test: &TriaxialTest,
    solver: ExplicitOptions,
) -> Result<TriaxialResult> {
    run_triaxial_observed(meso, law, test, solver, &mut ())
}

/// [`run_triaxial`] with an extra observer (e.g. a [`crate::solver::Progress`] to
/// [`TriaxialTest::total_time`]) called after the test's recorders at every step of both
/// phases, on one clock: phase 2's step indices and times (s) continue phase 1's. The observer
/// is started once and finished once; [`Observer::should_stop`] is asked in phase 2 only (phase
/// 1 always reaches σ_c).
pub fn run_triaxial_observed<L: FacetLaw, O: Observer<L>>(
    meso: &Mesostructure,
    law: L,
    test: &TriaxialTest,
    solver: ExplicitOptions,
    observer: &mut O,
) -> Result<TriaxialResult> {
    test.validate()?;
    let t_start = Instant::now();
    let x0 = &meso.nodes.positions;
    let zmin = x0.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    let zmax = x0.iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max);
    let length = zmax - zmin;
    check_positive("specimen length along z", length)?;
    let radius = x0.iter().map(|p| p.x.hypot(p.y)).fold(0.0, f64::max);
    check_positive("specimen radius", radius)?;
    let (xlo, xhi, ylo, yhi) = x0.iter().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(a, b, c, d), p| (a.min(p.x), b.max(p.x), c.min(p.y), d.max(p.y)),
    );
    let off = (0.5 * (xlo + xhi)).hypot(0.5 * (ylo + yhi));
    if off > 0.05 * radius || (xhi - xlo) < 1.9 * radius {
        return Err(Error::Geometry(format!(
            "triaxial needs a cylinder with its axis on z (x = y = 0): the specimen's centre is \
             {off} mm off the axis, its width {} mm for a radius {radius} mm",
            xhi - xlo
        )));
    }
    let tol = 1e-6 * length;
    let bottom = nodes_on_plane(x0, 2, zmin, tol);
    let top = nodes_on_plane(x0, 2, zmax, tol);
    let ns = meso.nodes.n_surface.min(x0.len());
    let lateral: Vec<u32> = (0..ns)
        .filter(|&i| (x0[i].x.hypot(x0[i].y) - radius).abs() <= 1e-6 * radius)
        .map(|i| i as u32)
        .collect();
    if bottom.len() < 3 || top.len() < 3 || lateral.len() < 3 {
        return Err(Error::Geometry(format!(
            "triaxial needs platen and lateral nodes: {} on z = {zmin}, {} on z = {zmax}, \
             {} on r = {radius}",
            bottom.len(),
            top.len(),
            lateral.len()
        )));
    }
    let faces = boundary_faces(meso);
    let top_area: f64 = faces
        .iter()
        .filter(|f| f.normal.z > 0.999 && (f.centroid.z - zmax).abs() <= tol)
        .map(|f| f.area)
        .sum();
    check_positive("area of the top face", top_area)?;
    let abc = three_two_one(meso)?;
    let pressure = test.pressure_history();
    let confined = test.confinement > 0.0;
    let mut model = model_from_mesostructure(meso, law)?;

    // Phase 1: hydrostatic to σ_c.
    let mut bcs1 = BoundaryConditions::new();
    add_three_two_one(&mut bcs1, abc);
    if confined {
        pressure_loads(&faces, &pressure, &mut bcs1)?;
    }
    let mut run1 = Explicit::new(&mut model, bcs1, solver)?;
    let dt = run1.dt();
    let t1 = test.confinement_phase_time();
    let n1 = crate::solver::explicit::step_count(t1, dt)?;
    let area_s = surface_area(&faces);
    let mut rec1 = Phase1 {
        every: (n1 / test.rows).max(1),
        faces: &faces,
        x0,
        v0: enclosed_volume(&faces, |i| x0[i as usize]),
        area: area_s,
        pressure: &pressure,
        rows: Vec::new(),
    };
    // The masses are scaled (uniformly and selectively) once, when phase 1's run is set up
    // (also when phase 1 has no steps); phase 2 keeps them.
    let scaling = solver
        .target_time_step
        .map(|_| (run1.added_mass_fraction(), run1.scaled_nodes()));
    // A run resumed from a checkpoint of phase 2 does not run phase 1 again: the checkpoint
    // holds the state, and its observer state what phase 2 took from phase 1.
    let resumed2: Option<Phase2State> = crate::solver::explicit::pending_observer_state()
        .and_then(|mut s| s.remove(PHASE2_KEY))
        .and_then(|v| serde_json::from_value(v).ok());
    if n1 > 0 && resumed2.is_none() {
        let mut obs1 = Phased {
            inner: &mut *observer,
            step0: 0,
            t0: 0.0,
            first: true,
            last: false,
        };
        run1.run(&mut model, n1, &mut (&mut rec1, &mut obs1))?;
    }

    // Phase 2: axial loading with the pressure held.
    let mut bcs2 = BoundaryConditions::new();
    let hold = History::Constant(0.0);
    let motion = History::Ramp {
        value: -test.velocity,
        t0: test.ramp_time,
    };
    for &n in &bottom {
        for d in [Dof::Uz, Dof::Rx, Dof::Ry] {
            bcs2.velocity(n, d, hold.clone());
        }
    }
    let mut top_idx = Vec::with_capacity(top.len());
    for &n in &top {
        top_idx.push(bcs2.velocity(n, Dof::Uz, motion.clone()));
        bcs2.velocity(n, Dof::Rx, hold.clone());
        bcs2.velocity(n, Dof::Ry, hold.clone());
    }
    let [a, b, _] = abc;
    let on_bottom = |n: u32| bottom.binary_search(&n).is_ok();
    for (n, dofs) in [(a, &[Dof::Ux, Dof::Uy][..]), (b, &[Dof::Uy][..])] {
        for &d in dofs {
            bcs2.velocity(n, d, hold.clone());
        }
        if !on_bottom(n) {
            bcs2.velocity(n, Dof::Uz, hold.clone());
        }
    }
    if confined {
        // Held at σ_c: the pressure history shifted to phase 2's clock is constant.
        pressure_loads(&faces, &History::Constant(test.confinement), &mut bcs2)?;
    }
    let q = run1.q().to_vec();
    let v = run1.velocities().to_vec();
    let opts2 = ExplicitOptions {
        dt: Some(dt),
        // The model's masses are already scaled (uniformly and selectively) by phase 1.
        mass_scaling: 1.0,
        target_time_step: None,
        ..solver
    };
    let mut run2 = Explicit::new(&mut model, bcs2, opts2)?;
    run2.set_initial(q.clone(), v)?;
    let n2 = crate::solver::explicit::step_count(test.end_time, dt)?;
    let top_node = top[0] as usize;
    let st = resumed2.unwrap_or_else(|| Phase2State {
        phase1_rows: rec1.rows.len(),
        steps1: run1.steps(),
        t_offset: run1.time(),
        uz0: q[top_node][2],
        ur0: mean_radial(&lateral, x0, &q),
        lateral_strain: Vec::with_capacity(test.rows + 2),
    });
    let (steps1, t_offset) = (st.steps1, st.t_offset);
    let mut rec2 = Phase2 {
        every: (n2 / test.rows).max(1),
        top: top_idx,
        top_node,
        lateral: &lateral,
        x0,
        length,
        radius,
        area: top_area,
        rows: Vec::with_capacity(test.rows + 2),
        st,
        confinement_rows: None,
    };
    let mut obs2 = Phased {
        inner: observer,
        step0: steps1,
        t0: t_offset,
        first: n1 == 0,
        last: true,
    };
    let s2 = run2.run(&mut model, n2 + 1, &mut (&mut rec2, &mut obs2))?;
    if let Some(rows) = rec2.confinement_rows.take() {
        rec1.rows = rows;
    }
    let summary = curve::summarize(&rec2.rows);
    let residual_ratio = match rec2.rows.last() {
        Some(r) if summary.peak_stress > 0.0 => r.stress / summary.peak_stress,
        _ => 0.0,
    };
    Ok(TriaxialResult {
        confinement_curve: rec1.rows,
        curve: rec2.rows,
        lateral_strain: rec2.st.lateral_strain,
        summary,
        confinement: test.confinement,
        residual_ratio,
        steps: [n1, s2.steps],
        dt,
        mass_scaling: solver.mass_scaling,
        added_mass_fraction: scaling.map(|s| s.0),
        scaled_nodes: scaling.map(|s| s.1),
        nodes: model.n_nodes(),
        facets: model.n_facets(),
        wall_seconds: t_start.elapsed().as_secs_f64(),
        final_fields: facet_fields(&model),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn test() -> TriaxialTest {
        TriaxialTest {
            confinement: 10.0,
            confinement_time: 0.01,
            hold_time: 0.002,
            velocity: 5.0,
            ramp_time: 0.002,
            end_time: 0.05,
            rows: 100,
        }
    }

    #[test]
    fn confinement_history_is_smooth_and_held() {
        let t = test();
        let h = t.pressure_history();
        assert_eq!(h.value(0.0), 0.0);
        assert!((h.value(0.01) - 10.0).abs() < 1e-12);
        assert!((h.value(1.0) - 10.0).abs() < 1e-12);
        assert!(h.validate("p").is_ok());
    }

    #[test]
    fn bad_protocols_are_rejected_by_name() {
        let mut t = test();
        t.confinement = -1.0;
        assert!(t
            .validate()
            .unwrap_err()
            .to_string()
            .contains("confinement"));
        let mut t = test();
        t.velocity = 0.0;
        assert!(t.validate().unwrap_err().to_string().contains("velocity"));
        let mut t = test();
        t.confinement = 0.0;
        t.confinement_time = 0.0;
        assert!(t.validate().is_ok());
    }
}
