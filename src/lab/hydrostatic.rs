//! Hydrostatic compression (issue 6): a specimen (cube, prism or cylinder) under a pressure
//! history `p(t)` (MPa, compressive positive) on its whole surface, explicit dynamics with a
//! slow (quasi-static) loading and optionally mass scaling and damping.
//!
//! - Loads: the consistent nodal forces of the pressure on the boundary triangles of the
//!   tetrahedral mesh ([`super::pressure`]).
//! - Restraint: statically determinate (3-2-1), so the stress state stays hydrostatic: the
//!   surface node nearest the centre of the bottom face `z = z_min` (node A) has its three
//!   translations fixed, the one nearest the point `(x_max, y_c, z_min)` (B) its y and z
//!   translations, the one nearest `(x_c, y_max, z_min)` (C) its z translation. For a uniform
//!   contraction about A these DOFs stay (nearly) at rest, so the restraint carries (almost) no
//!   force; [`HydrostaticResult::max_restraint_force`] reports what it carried.
//! - Volumetric strain: `ε_V = (V_0 − V)/V_0` (compaction positive) with `V` the volume enclosed
//!   by the boundary triangles in the displaced positions ([`super::pressure::enclosed_volume`]).
//!
//! For an isotropic elastic lattice the initial bulk modulus is `K = E/(3(1 − 2ν))`; for the
//! affine (uniform-strain) deformation of §6.1 a uniform volumetric strain gives every facet
//! `e_N = ε_V/3` and no shear, so `K_affine = E0/3` whatever α (the affine E0(2+3α)/(4+α) and
//! ν = (1−α)/(4+α) give the same). Pore collapse starts when the facet normal stress reaches
//! the compressive yield `σ_c0` of the law (formulation §6.3), i.e. near `p = σ_c0`.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::axial::model_from_mesostructure;
use super::curve::{self, CurveRow, CurveSummary};
use super::pressure::{boundary_faces, enclosed_volume, pressure_loads, surface_area};
use super::solve::{Prepared, TestSolver};
use crate::error::{check_positive, Error, Result};
use crate::law::FacetLaw;
use crate::math::Vec3;
use crate::mechanics::{BoundaryConditions, Dof, History};
use crate::mesostructure::Mesostructure;
use crate::solver::{ExplicitOptions, Observer, ObserverState, StepContext};

/// A hydrostatic compression test. Pressure in MPa, times in s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HydrostaticTest {
    /// Pressure history on the whole surface, MPa (compressive positive).
    pub pressure: History,
    /// End time, s.
    pub end_time: f64,
    /// Curve rows to record over the run (≈).
    pub rows: usize,
    /// Pressure range `[p_lo, p_hi]` (MPa) of the rising branch over which the initial bulk
    /// modulus is taken as the secant `Δp/Δε_V`.
    pub modulus_range: [f64; 2],
}

impl HydrostaticTest {
    /// The pressure rises linearly to `p_max` (MPa) at `end_time` (s) with a constant
    /// acceleration start over the first 5 % (smooth start: a quadratic rise, no jump in the
    /// loading rate); the bulk modulus is taken between 5 % and 25 % of `p_max`.
    pub fn linear(p_max: f64, end_time: f64, rows: usize) -> Result<Self> {
        check_positive("p_max", p_max)?;
        check_positive("end_time", end_time)?;
        let t1 = 0.05 * end_time;
        // p = a t²/2 on [0, t1], then linear with slope a t1, reaching p_max at end_time.
        let slope = p_max / (end_time - 0.5 * t1);
        let mut pts: Vec<(f64, f64)> = (0..=10)
            .map(|k| {
                let t = t1 * k as f64 / 10.0;
                (t, 0.5 * slope / t1 * t * t)
            })
            .collect();
        pts.push((end_time, p_max));
        let t = HydrostaticTest {
            pressure: History::Table(pts),
            end_time,
            rows,
            modulus_range: [0.05 * p_max, 0.25 * p_max],
        };
        t.validate()?;
        Ok(t)
    }

    fn validate(&self) -> Result<()> {
        self.pressure.validate("pressure")?;
        check_positive("end_time", self.end_time)?;
        if self.rows == 0 {
            return Err(Error::param("rows", 0, "must be >= 1"));
        }
        let [a, b] = self.modulus_range;
        if !(a.is_finite() && b.is_finite() && a >= 0.0 && b > a) {
            return Err(Error::param(
                "modulus_range",
                format!("[{a}, {b}]"),
                "needs 0 <= p_lo < p_hi",
            ));
        }
        Ok(())
    }
}

/// The result of a hydrostatic test.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct HydrostaticResult {
    /// Rows with `stress` = pressure p (MPa), `strain` = volumetric strain ε_V (compaction
    /// positive), `displacement` = −ΔV/A_s (mean inward surface displacement, mm) and `force`
    /// = p·A_s (N), A_s the surface area.
    pub curve: Vec<CurveRow>,
    /// Summary of the curve (peak = largest pressure, initial modulus = 10–40 % secant).
    pub summary: CurveSummary,
    /// Initial bulk modulus, the secant over [`HydrostaticTest::modulus_range`], MPa.
    pub bulk_modulus: f64,
    /// First pressure at which the secant modulus `p/ε_V` has fallen 10 % below
    /// [`Self::bulk_modulus`] (onset of pore collapse), MPa; `None` if it does not.
    pub knee_pressure: Option<f64>,
    /// Largest |force| carried by the 3-2-1 restraint over the run, N.
    pub max_restraint_force: f64,
    /// Initial enclosed volume, mm³.
    pub volume: f64,
    /// Surface area loaded, mm².
    pub surface_area: f64,
    /// Boundary triangles loaded.
    pub faces: usize,
    /// Explicit steps taken.
    pub steps: usize,
    /// Time step, s.
    pub dt: f64,
    /// Mass-scaling factor used.
    pub mass_scaling: f64,
    /// Selective mass scaling (`ExplicitOptions::target_time_step`): the added translational
    /// mass over the model's total; `None` without it.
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
    /// Why a quasi-static run ended before the end time (a load step that did not converge).
    #[serde(default)]
    pub stopped: Option<String>,
    /// Quasi-static runs: the solver's totals (`None` for explicit runs).
    #[serde(default)]
    pub quasi_static: Option<crate::solver::quasi_static::Statistics>,
}

/// The 3-2-1 restraint of the module docs on the surface nodes: returns `[A, B, C]`.
pub(crate) fn three_two_one(meso: &Mesostructure) -> Result<[u32; 3]> {
    let x = &meso.nodes.positions;
    let ns = meso.nodes.n_surface.min(x.len());
    if ns < 3 {
        return Err(Error::Geometry(format!(
            "3-2-1 restraint needs surface nodes, got {ns}"
        )));
    }
    let (lo, hi) = crate::math::bounding_box(&x[..ns]);
    let c = 0.5 * (lo + hi);
    let nearest = |p: Vec3| -> u32 {
        (0..ns)
            .min_by(|&i, &j| (x[i] - p).norm().total_cmp(&(x[j] - p).norm()))
            .unwrap_or(0) as u32
    };
    let a = nearest(Vec3::new(c.x, c.y, lo.z));
    let b = nearest(Vec3::new(hi.x, c.y, lo.z));
    let cc = nearest(Vec3::new(c.x, hi.y, lo.z));
    if a == b || a == cc || b == cc {
        return Err(Error::Geometry(
            "3-2-1 restraint: the specimen has too few surface nodes".into(),
        ));
    }
    Ok([a, b, cc])
}

/// Adds the 3-2-1 restraint `[A, B, C]` as zero-velocity constraints (each DOF held where it
/// is: at rest at t = 0, so the same as fixed).
pub(crate) fn add_three_two_one(bcs: &mut BoundaryConditions, abc: [u32; 3]) {
    let hold = History::Constant(0.0);
    for d in [Dof::Ux, Dof::Uy, Dof::Uz] {
        bcs.velocity(abc[0], d, hold.clone());
    }
    for d in [Dof::Uy, Dof::Uz] {
        bcs.velocity(abc[1], d, hold.clone());
    }
    bcs.velocity(abc[2], Dof::Uz, hold);
}

struct Rec<'a> {
    every: usize,
    faces: &'a [super::pressure::BoundaryFace],
    x0: &'a [Vec3],
    v0: f64,
    area: f64,
    pressure: &'a History,
    rows: Vec<CurveRow>,
    max_reaction: f64,
}

impl<L: FacetLaw> Observer<L> for Rec<'_> {
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        let r = ctx.reactions.iter().fold(0.0f64, |m, r| m.max(r.abs()));
        self.max_reaction = self.max_reaction.max(r);
        if !ctx.step.is_multiple_of(self.every) {
            return;
        }
        let q = ctx.q;
        let x0 = self.x0;
        let v = enclosed_volume(self.faces, |i| {
            let i = i as usize;
            x0[i] + Vec3::new(q[i][0], q[i][1], q[i][2])
        });
        let p = self.pressure.value(ctx.time);
        let length = self.v0 / self.area;
        curve::record(
            &mut self.rows,
            CurveRow::new(
                ctx.time,
                (self.v0 - v) / self.area,
                p * self.area,
                length,
                self.area,
                ctx.energy,
            ),
        );
    }

    fn on_resume(&mut self, _ctx: &StepContext<'_, L>) {
        self.rows = curve::take_restored_rows();
    }

    fn save_state(&self, state: &mut ObserverState) {
        state.insert("hydrostatic_max_reaction".into(), self.max_reaction.into());
    }

    fn restore_state(&mut self, state: &ObserverState) {
        if let Some(m) = state
            .get("hydrostatic_max_reaction")
            .and_then(|v| v.as_f64())
        {
            self.max_reaction = m;
        }
    }
}

/// Secant modulus `Δσ/Δε` between the first rows reaching `lo` and `hi` (MPa) on the rising
/// branch, 0 if the curve does not reach them.
pub(crate) fn secant_between(rows: &[CurveRow], lo: f64, hi: f64) -> f64 {
    let a = rows.iter().find(|r| r.stress >= lo);
    let b = rows.iter().find(|r| r.stress >= hi);
    match (a, b) {
        (Some(a), Some(b)) if b.strain > a.strain => (b.stress - a.stress) / (b.strain - a.strain),
        _ => 0.0,
    }
}

/// Runs a hydrostatic compression test on a mesostructure (any closed convex or non-convex
/// specimen) with the explicit solver; see the module docs.
pub fn run_hydrostatic<L: FacetLaw>(
    meso: &Mesostructure,
    law: L,
    test: &HydrostaticTest,
    solver: ExplicitOptions,
) -> Result<HydrostaticResult> {
    run_hydrostatic_observed(meso, law, test, solver, &mut ())
}

/// [`run_hydrostatic`] with an extra observer called after the test's recorder at every step
/// (e.g. a [`crate::solver::Progress`]), and either solver ([`TestSolver`]; the quasi-static
/// one follows the pressure history with the test's time as pseudo-time, load-controlled).
pub fn run_hydrostatic_observed<L: FacetLaw, O: Observer<L>>(
    meso: &Mesostructure,
    law: L,
    test: &HydrostaticTest,
    solver: impl Into<TestSolver>,
    observer: &mut O,
) -> Result<HydrostaticResult> {
    test.validate()?;
    let t_start = Instant::now();
    let faces = boundary_faces(meso);
    let x0 = &meso.nodes.positions;
    let area = surface_area(&faces);
    let v0 = enclosed_volume(&faces, |i| x0[i as usize]);
    check_positive("enclosed volume of the boundary faces", v0)?;
    let mut bcs = BoundaryConditions::new();
    add_three_two_one(&mut bcs, three_two_one(meso)?);
    pressure_loads(&faces, &test.pressure, &mut bcs)?;
    let mut model = model_from_mesostructure(meso, law)?;
    let mut run = Prepared::new(&mut model, bcs, &solver.into(), test.end_time)?;
    let mut rec = Rec {
        every: run.row_interval(test.rows),
        faces: &faces,
        x0,
        v0,
        area,
        pressure: &test.pressure,
        rows: Vec::with_capacity(test.rows + 2),
        max_reaction: 0.0,
    };
    let s = run.run(&mut model, &mut (&mut rec, observer))?;
    let [lo, hi] = test.modulus_range;
    let k = secant_between(&rec.rows, lo, hi);
    let knee_pressure = if k > 0.0 {
        rec.rows
            .iter()
            .find(|r| r.stress > hi && r.strain > 0.0 && r.stress / r.strain < k / 1.1)
            .map(|r| r.stress)
    } else {
        None
    };
    Ok(HydrostaticResult {
        summary: curve::summarize(&rec.rows),
        curve: rec.rows,
        bulk_modulus: k,
        knee_pressure,
        max_restraint_force: rec.max_reaction,
        volume: v0,
        surface_area: area,
        faces: faces.len(),
        steps: s.steps,
        dt: s.dt,
        mass_scaling: s.mass_scaling,
        added_mass_fraction: s.selective().map(|x| x.0),
        scaled_nodes: s.selective().map(|x| x.1),
        nodes: model.n_nodes(),
        facets: model.n_facets(),
        wall_seconds: t_start.elapsed().as_secs_f64(),
        stopped: s.stopped,
        quasi_static: s.statistics,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_protocol_is_smooth_and_reaches_p_max() {
        let t = HydrostaticTest::linear(300.0, 0.1, 100).unwrap();
        assert!((t.pressure.value(0.1) - 300.0).abs() < 1e-9);
        assert_eq!(t.pressure.value(0.0), 0.0);
        // Continuous slope at the end of the start: p(t1) = slope·t1/2.
        let slope = 300.0 / (0.1 - 0.0025);
        assert!((t.pressure.value(0.005) - 0.5 * slope * 0.005).abs() < 1e-9);
        assert!(HydrostaticTest::linear(-1.0, 0.1, 10).is_err());
        let mut bad = t.clone();
        bad.modulus_range = [5.0, 1.0];
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("modulus_range"));
    }

    #[test]
    fn secant_of_a_line() {
        let rows: Vec<CurveRow> = (0..10)
            .map(|k| CurveRow {
                strain: k as f64 * 1e-4,
                stress: k as f64 * 2.0,
                ..CurveRow::default()
            })
            .collect();
        assert!((secant_between(&rows, 2.0, 10.0) - 2e4).abs() < 1e-6);
        assert_eq!(secant_between(&rows, 2.0, 100.0), 0.0);
    }
}
