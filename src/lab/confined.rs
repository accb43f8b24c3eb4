//! Uniaxial strain (confined compression) of a cylinder along z (benchmarks.md §4).
//!
//! The specimen is a cylinder with its axis on z (x = y = 0), `z ∈ [z_min, z_max]`:
//! - platens: every node of `z = z_min` has its axial translation fixed, every node of
//!   `z = z_max` follows the axial velocity history (constant-acceleration start over
//!   `ramp_time`, then `velocity` downward); on both, the tilting rotations θx, θy are fixed
//!   (axial displacement and tilt tied), in-plane translations and twist free;
//! - radial confinement: every surface node on the lateral surface (radius R within 1e-6 R) has
//!   its x and y translations fixed ([`LateralConfinement::Fixed`], the default), or only its
//!   radial translation ([`LateralConfinement::Normal`], a frictionless rigid sleeve: normal
//!   supports `n·u = 0` with the radial `n`, tangential sliding free); see
//!   [`run_uniaxial_strain_with`].
//!
//! Strain = platen displacement / height, stress = platen force / (π R²), both reported
//! positive in compression.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::axial::{model_from_mesostructure, TestResult};
use super::curve::{self, CurveRow};
use super::solve::{Prepared, TestSolver};
use crate::error::{check_positive, Error, Result};
use crate::law::FacetLaw;
use crate::mechanics::bc::{nodes_on_plane, resultant};
use crate::mechanics::{BoundaryConditions, Dof, History};
use crate::mesostructure::Mesostructure;
use crate::solver::{ExplicitOptions, Observer, StepContext};

/// A uniaxial-strain test. Velocity in mm/s, times in s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UniaxialStrainTest {
    /// Speed of the top platen (downward), mm/s.
    pub velocity: f64,
    /// Duration of the constant-acceleration start, s.
    pub ramp_time: f64,
    /// End time, s.
    pub end_time: f64,
    /// Curve rows to record over the run (≈).
    pub rows: usize,
}

impl UniaxialStrainTest {
    /// The 2026 benchmark protocol: 50 mm/s after a 2 ms ramp, to 0.2 s (ε ≈ 0.05 on a
    /// 200 mm cylinder).
    pub fn benchmark_2026() -> Self {
        UniaxialStrainTest {
            velocity: 50.0,
            ramp_time: 0.002,
            end_time: 0.2,
            rows: 1000,
        }
    }

    fn validate(&self) -> Result<()> {
        check_positive("velocity", self.velocity)?;
        check_positive("ramp_time", self.ramp_time)?;
        check_positive("end_time", self.end_time)?;
        if self.rows == 0 {
            return Err(Error::param("rows", 0, "must be >= 1"));
        }
        Ok(())
    }
}

/// How the lateral surface of the cylinder is confined.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum LateralConfinement {
    /// Both in-plane translations of the lateral nodes fixed (sticking sleeve; the default).
    #[default]
    Fixed,
    /// Only the radial translation fixed (frictionless sleeve: normal supports).
    Normal,
}

/// Stress (MPa) at strain `e` on the first pass of a curve through `e` (linear
/// interpolation), `None` if the curve does not reach it.
pub fn stress_at_strain(rows: &[CurveRow], e: f64) -> Option<f64> {
    rows.windows(2).find_map(|w| {
        let (a, b) = (w[0], w[1]);
        if (a.strain - e) * (b.strain - e) <= 0.0 && a.strain != b.strain {
            Some(a.stress + (e - a.strain) / (b.strain - a.strain) * (b.stress - a.stress))
        } else {
            None
        }
    })
}

struct Rec {
    every: usize,
    top: Vec<usize>,
    top_node: usize,
    length: f64,
    area: f64,
    rows: Vec<CurveRow>,
}

impl<L: FacetLaw> Observer<L> for Rec {
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        if !ctx.step.is_multiple_of(self.every) {
            return;
        }
        let force = -resultant(ctx.reactions, &self.top);
        let disp = -ctx.q[self.top_node][2];
        curve::record(
            &mut self.rows,
            CurveRow::new(ctx.time, disp, force, self.length, self.area, ctx.energy),
        );
    }

    fn on_resume(&mut self, _ctx: &StepContext<'_, L>) {
        self.rows = curve::take_restored_rows();
    }
}

/// Runs the uniaxial-strain test on a cylindrical mesostructure (axis z through x = y = 0)
/// with the explicit solver. The result's `summary.peak_stress` is the largest stress (the
/// last one, without softening); read the curve at given strains with [`stress_at_strain`].
pub fn run_uniaxial_strain<L: FacetLaw>(
    meso: &Mesostructure,
    law: L,
    test: &UniaxialStrainTest,
    solver: ExplicitOptions,
) -> Result<TestResult> {
    run_uniaxial_strain_with(meso, law, test, solver, LateralConfinement::Fixed)
}

/// As [`run_uniaxial_strain`] with the choice of lateral confinement.
pub fn run_uniaxial_strain_with<L: FacetLaw>(
    meso: &Mesostructure,
    law: L,
    test: &UniaxialStrainTest,
    solver: ExplicitOptions,
    lateral_confinement: LateralConfinement,
) -> Result<TestResult> {
    run_uniaxial_strain_observed(meso, law, test, solver, lateral_confinement, &mut ())
}

/// [`run_uniaxial_strain_with`] with an extra observer called after the recorder at every step
/// (e.g. a [`crate::solver::Progress`] or [`crate::solver::VtuSeries`]), and either solver
/// ([`TestSolver`]: explicit options, or the quasi-static solver with the test's time as
/// pseudo-time).
pub fn run_uniaxial_strain_observed<L: FacetLaw, O: Observer<L>>(
    meso: &Mesostructure,
    law: L,
    test: &UniaxialStrainTest,
    solver: impl Into<TestSolver>,
    lateral_confinement: LateralConfinement,
    observer: &mut O,
) -> Result<TestResult> {
    test.validate()?;
    let t_start = Instant::now();
    let x = &meso.nodes.positions;
    let zmin = x.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    let zmax = x.iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max);
    let length = zmax - zmin;
    check_positive("specimen length along z", length)?;
    let radius = x.iter().map(|p| p.x.hypot(p.y)).fold(0.0, f64::max);
    check_positive("specimen radius", radius)?;
    let tol = 1e-6 * length;
    let bottom = nodes_on_plane(x, 2, zmin, tol);
    let top = nodes_on_plane(x, 2, zmax, tol);
    let n_surface = meso.nodes.n_surface;
    let lateral: Vec<u32> = (0..n_surface.min(x.len()))
        .filter(|&i| (x[i].x.hypot(x[i].y) - radius).abs() <= 1e-6 * radius)
        .map(|i| i as u32)
        .collect();
    if bottom.len() < 3 || top.len() < 3 || lateral.len() < 3 {
        return Err(Error::Geometry(format!(
            "uniaxial strain needs platen and lateral nodes: {} on z = {zmin}, {} on z = {zmax}, \
             {} on r = {radius}",
            bottom.len(),
            top.len(),
            lateral.len()
        )));
    }
    let mut bcs = BoundaryConditions::new();
    let motion = History::Ramp {
        value: -test.velocity,
        t0: test.ramp_time,
    };
    let mut top_idx = Vec::with_capacity(top.len());
    for &n in &bottom {
        for d in [Dof::Uz, Dof::Rx, Dof::Ry] {
            bcs.fix(n, d);
        }
    }
    for &n in &top {
        top_idx.push(bcs.velocity(n, Dof::Uz, motion.clone()));
        bcs.fix(n, Dof::Rx);
        bcs.fix(n, Dof::Ry);
    }
    match lateral_confinement {
        LateralConfinement::Fixed => {
            for &n in &lateral {
                bcs.fix(n, Dof::Ux);
                bcs.fix(n, Dof::Uy);
            }
        }
        LateralConfinement::Normal => {
            let normals: Vec<crate::math::Vec3> = lateral
                .iter()
                .map(|&n| crate::math::Vec3::new(x[n as usize].x, x[n as usize].y, 0.0))
                .collect();
            // Remove the rigid twist about the axis: hold the tangential (y) translation of
            // the bottom rim node farthest along +x (its support then acts on x only).
            let pin = bottom
                .iter()
                .copied()
                .filter(|n| lateral.binary_search(n).is_ok())
                .max_by(|&a, &b| x[a as usize].x.total_cmp(&x[b as usize].x));
            let (nodes, normals): (Vec<u32>, Vec<crate::math::Vec3>) = match pin {
                Some(p) => {
                    bcs.fix(p, Dof::Uy);
                    lateral
                        .iter()
                        .zip(normals)
                        .map(|(&n, v)| {
                            if n == p {
                                (n, crate::math::Vec3::new(v.x, 0.0, 0.0))
                            } else {
                                (n, v)
                            }
                        })
                        .unzip()
                }
                None => (lateral.clone(), normals),
            };
            bcs.normal_support(&nodes, &normals)?;
        }
    }
    let mut model = model_from_mesostructure(meso, law)?;
    let mut run = Prepared::new(&mut model, bcs, &solver.into(), test.end_time)?;
    let mut rec = Rec {
        every: run.row_interval(test.rows),
        top: top_idx,
        top_node: top[0] as usize,
        length,
        area: std::f64::consts::PI * radius * radius,
        rows: Vec::with_capacity(test.rows + 2),
    };
    let solved = run.run(&mut model, &mut (&mut rec, observer))?;
    Ok(TestResult::from_run(rec.rows, solved, &model, t_start))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stress_at_strain_interpolates_the_first_pass() {
        let rows: Vec<CurveRow> = [(0.0, 0.0), (1e-3, 40.0), (2e-3, 60.0), (1e-3, 10.0)]
            .iter()
            .map(|&(strain, stress)| CurveRow {
                strain,
                stress,
                ..CurveRow::default()
            })
            .collect();
        assert_eq!(stress_at_strain(&rows, 5e-4), Some(20.0));
        assert_eq!(stress_at_strain(&rows, 1.5e-3), Some(50.0));
        assert_eq!(stress_at_strain(&rows, 3e-3), None);
    }

    #[test]
    fn bad_protocols_are_rejected_by_name() {
        let mut t = UniaxialStrainTest::benchmark_2026();
        t.velocity = -1.0;
        assert!(t.validate().unwrap_err().to_string().contains("velocity"));
        let mut t = UniaxialStrainTest::benchmark_2026();
        t.rows = 0;
        assert!(t.validate().unwrap_err().to_string().contains("rows"));
    }
}
