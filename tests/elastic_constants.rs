//! Elastic constants of a generated 100 mm cube (2026 benchmark mix) by a quasi-static
//! small-strain compression between sliding platens, against formulation §6.1.

use ldpm::lab::axial::{run_axial, AxialTest, Direction, Platens};
use ldpm::lab::elastic_constants::{affine_estimate, measure_elastic_constants};
use ldpm::law::Elastic;
use ldpm::mesostructure::Mesostructure;
use ldpm::solver::ExplicitOptions;
use ldpm::specimen::SpecimenSpec;

const E0: f64 = 60273.0;
const ALPHA: f64 = 0.25;

#[test]
fn cube_e_and_nu_near_the_affine_estimates() {
    let (ea, nua) = affine_estimate(E0, ALPHA);
    let spec = SpecimenSpec::benchmark_prism(100.0, 100.0, 100.0).unwrap();
    let (meso, _) = Mesostructure::generate(&spec, 1).unwrap();
    let c = measure_elastic_constants(&meso, Elastic::new(E0, ALPHA).unwrap(), 1e-4).unwrap();
    // Issue 5: E within [0.93, 1.02]·E0(2+3α)/(4+α), ν within ±0.02 of (1−α)/(4+α).
    assert!(
        c.young >= 0.93 * ea && c.young <= 1.02 * ea,
        "E = {} vs affine {ea}",
        c.young
    );
    assert!(
        (c.poisson - nua).abs() <= 0.02,
        "nu = {} vs {nua}",
        c.poisson
    );
    // A linear law converges in one Newton iteration.
    assert_eq!(c.iterations, 1);
}

/// Explicit slow loading and the quasi-static solve agree on E within 1 % (50 mm cube).
#[test]
fn explicit_and_quasi_static_moduli_agree() {
    let spec = SpecimenSpec::benchmark_prism(50.0, 50.0, 50.0).unwrap();
    let (meso, _) = Mesostructure::generate(&spec, 1).unwrap();
    let law = Elastic::new(E0, ALPHA).unwrap();
    let qs = measure_elastic_constants(&meso, law, 1e-4).unwrap();
    let test = AxialTest {
        direction: Direction::Compression,
        platens: Platens::Sliding,
        velocity: 0.05,
        ramp_time: 0.02,
        end_time: 0.11,
        area: 2500.0,
        rows: 200,
        vtu_every: 0,
        stop_below_peak_fraction: 0.0,
    };
    let opts = ExplicitOptions {
        mass_scaling: 100.0,
        damping_translation: 200.0,
        damping_rotation: 200.0,
        ..ExplicitOptions::default()
    };
    let r = run_axial(&meso, Elastic::new(E0, ALPHA).unwrap(), &test, opts, None).unwrap();
    let last = r.curve.last().unwrap();
    let e_explicit = last.stress / last.strain;
    println!(
        "E quasi-static {:.1} MPa, explicit {:.1} MPa (strain {:.2e})",
        qs.young, e_explicit, last.strain
    );
    assert!(
        (e_explicit / qs.young - 1.0).abs() < 0.01,
        "{e_explicit} vs {}",
        qs.young
    );
}
