//! Smoke tests of the free-vibration and uniaxial-strain experiments on small specimens (the
//! benchmark-size runs are in `examples/benchmark2026.rs`). Reference values are closed forms.

use ldpm::lab::confined::{run_uniaxial_strain, stress_at_strain, UniaxialStrainTest};
use ldpm::lab::vibration::{run_free_vibration, FreeVibrationTest};
use ldpm::law::{Elastic, Ldpm2011, Ldpm2011Params};
use ldpm::mesostructure::Mesostructure;
use ldpm::solver::ExplicitOptions;
use ldpm::specimen::SpecimenSpec;

const E0: f64 = 60273.0;
const ALPHA: f64 = 0.25;

fn meso(shape: &str, size: &[f64]) -> Mesostructure {
    let mut s = SpecimenSpec::benchmark_prism(1.0, 1.0, 1.0).unwrap();
    s.shape = ldpm::domain::Shape::parse(shape, size, None).unwrap();
    Mesostructure::generate(&s, 5).unwrap().0
}

fn cantilever_test() -> FreeVibrationTest {
    FreeVibrationTest {
        load_point: [30.0, 30.0, 90.0],
        monitor_point: [15.0, 15.0, 80.0],
        force: 50.0,
        ramp_time: 3e-4,
        release_time: 3.04e-4,
        end_time: 2e-3,
        sample_interval: 2e-6,
        min_frequency: 500.0,
        max_frequency: 10_000.0,
    }
}

#[test]
fn cantilever_frequency_is_below_euler_bernoulli_and_invariant_under_mass_scaling() {
    let m = meso("prism", &[30.0, 30.0, 90.0]);
    let law = Elastic::new(E0, ALPHA).unwrap();
    let opts = |s: f64| ExplicitOptions {
        mass_scaling: s,
        ..ExplicitOptions::default()
    };
    let r1 = run_free_vibration(&m, law, &cantilever_test(), opts(1.0)).unwrap();
    // Euler–Bernoulli first frequency of a square cantilever, side a, length L:
    // f = (1.8751²/2π) √(E I/(ρ A L⁴)), I/A = a²/12, E = E0 (2+3α)/(4+α) (formulation §6.1).
    // Shear and rotary inertia (L/a = 3) and the finite base stiffness lower it.
    let e = E0 * (2.0 + 3.0 * ALPHA) / (4.0 + ALPHA);
    let (a, l, rho) = (30.0f64, 90.0f64, 2.338e-9);
    let f_eb = 1.8751f64.powi(2) / (2.0 * std::f64::consts::PI)
        * (e * a * a / 12.0 / (rho * l.powi(4))).sqrt();
    let f = r1.first_frequency_hz;
    eprintln!(
        "f = {f:.1} Hz (EB {f_eb:.1}), deflection {:e}, drift {:e}, steps {}",
        r1.deflection_at_release, r1.max_energy_drift, r1.steps
    );
    assert!(
        f > 0.5 * f_eb && f < 1.02 * f_eb,
        "f = {f} Hz, Euler–Bernoulli {f_eb} Hz"
    );
    // Loaded in +x: the monitored node moves in +x at the release.
    assert!(r1.deflection_at_release > 0.0);
    // An undamped elastic run conserves energy.
    assert!(r1.max_energy_drift < 1e-2, "{}", r1.max_energy_drift);
    assert!(r1.max_energy_error < 1e-6, "{}", r1.max_energy_error);

    // Mass scaling by 4 with the load history on the clock scaled by √4 = 2 is the same
    // motion: same physical frequency and deflection.
    let r4 = run_free_vibration(&m, law, &cantilever_test(), opts(4.0)).unwrap();
    assert_eq!(r4.time_scale, 2.0);
    assert!(
        (r4.first_frequency_hz / f - 1.0).abs() < 1e-9,
        "{} vs {f}",
        r4.first_frequency_hz
    );
    assert!((r4.first_frequency_scaled_hz * 2.0 / f - 1.0).abs() < 1e-9);
    assert!((r4.deflection_at_release / r1.deflection_at_release - 1.0).abs() < 1e-9);
}

#[test]
fn uniaxial_strain_starts_at_the_confined_modulus() {
    let m = meso("cylinder", &[40.0, 40.0]);
    let law = Ldpm2011::new(Ldpm2011Params::benchmark_2026()).unwrap();
    let test = UniaxialStrainTest {
        end_time: 4e-3,
        rows: 200,
        ..UniaxialStrainTest::benchmark_2026()
    };
    let opts = ExplicitOptions {
        mass_scaling: 100.0,
        energy_every: 10,
        ..ExplicitOptions::default()
    };
    let r = run_uniaxial_strain(&m, law, &test, opts).unwrap();
    // Affine confined modulus of the lattice: C_zzzz = E0 (3 + 2α)/5 (isotropic facet normals,
    // Σ ℓA = 3V); generated meshes are a few per cent softer (benchmark: 40.2 vs 42.2 GPa).
    let c = E0 * (3.0 + 2.0 * ALPHA) / 5.0;
    let e = 1e-3;
    let s = stress_at_strain(&r.curve, e).expect("the run reaches ε = 0.001");
    let secant = s / e;
    eprintln!("secant {secant:.0} MPa vs affine {c:.0}, steps {}", r.steps);
    assert!(
        secant > 0.85 * c && secant < 1.03 * c,
        "secant {secant} MPa vs affine {c} MPa"
    );
    // Stiffer than the unconfined E = E0 (2+3α)/(4+α).
    assert!(secant > E0 * (2.0 + 3.0 * ALPHA) / (4.0 + ALPHA));
    assert!(
        r.summary.max_energy_error < 1e-2,
        "{}",
        r.summary.max_energy_error
    );
}

#[test]
fn the_benchmark_case_files_parse() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/benchmark2026");
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    names.sort();
    assert!(names.len() >= 3, "{names:?}");
    for p in names {
        let c = ldpm::lab::case::Case::read(&p).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(c.material.preset, "benchmark-2026", "{}", p.display());
        assert_eq!(c.mix.as_ref().map(|m| (m.d0, m.da)), Some((6.0, 12.0)));
    }
}
