//! The single-tet laboratory against the OAS reference histories of the single-tet study
//! (tests/data/single_tet, see its README): regular tet cases 1–7, irregular tet case 1.
//!
//! Acceptance (issue 4): worst |Δσ_N|, |Δσ_T| over all facets and steps ≤ 1e-4 of the case's peak
//! stress, skipping instants where the reference |e_N| < 1e-10. With the linearised e_V (as OAS)
//! all eight histories are checked to ≤ 1e-5 of peak; with the default nonlinear e_V the regular
//! case 4 (near-hydrostatic, strains above 1 %) differs by ≈ 4e-3 of peak (formulation §4.3),
//! recorded below.

use ldpm::lab::single_tet::{
    compare_histories, read_oas_history, read_particles, run_single_tet, HistoryDifference,
    SingleTetCase, SingleTetOptions,
};
use ldpm::law::{Ldpm2011, Ldpm2011Params};
use ldpm::mechanics::kinematics::VolumetricStrain;

const DATA: &str = "tests/data/single_tet";

fn run_case(tet: &str, case: usize, volumetric: VolumetricStrain) -> HistoryDifference {
    let prefix = if tet == "regular" {
        "LDPM_debugRegTet"
    } else {
        "LDPM_debugIrregTet"
    };
    let ppath = format!("{DATA}/{tet}/geometry/{prefix}-data-particles.dat");
    let (x, d) = read_particles(&std::fs::read_to_string(&ppath).unwrap(), &ppath).unwrap();
    let deck = SingleTetCase::from_file(format!("{DATA}/{tet}/cases/case{case}.inp")).unwrap();
    deck.check_nodes(&x, 1e-6).unwrap();
    let params = Ldpm2011Params::from_json_any(
        &std::fs::read_to_string("tests/data/params/single_tet.jax.json").unwrap(),
    )
    .unwrap();
    let law = Ldpm2011::new(params).unwrap();
    let opts = SingleTetOptions {
        dt: 0.01,
        volumetric,
        ..SingleTetOptions::default()
    };
    let ours = run_single_tet(&law, &x, &d, &deck, &opts).unwrap();
    let rpath = format!("{DATA}/{tet}/oas/elemental_stress_strain_case{case}.txt");
    let reference = read_oas_history(&std::fs::read_to_string(&rpath).unwrap(), &rpath).unwrap();
    assert_eq!(ours.steps, reference.steps);
    let diff = compare_histories(&ours, &reference, 1e-10).unwrap();
    eprintln!(
        "{tet} case {case} {volumetric:?}: {diff:?} relative {:.3e}",
        diff.relative()
    );
    diff
}

const CASES: [(&str, usize); 8] = [
    ("regular", 1),
    ("regular", 2),
    ("regular", 3),
    ("regular", 4),
    ("regular", 5),
    ("regular", 6),
    ("regular", 7),
    ("irregular", 1),
];

#[test]
fn all_histories_with_linear_volumetric_strain() {
    for (tet, case) in CASES {
        let d = run_case(tet, case, VolumetricStrain::Linear);
        assert!(d.relative() <= 1e-5, "{tet} case {case}: {d:?}");
        assert!(
            d.strain <= 1e-9,
            "{tet} case {case}: strains differ by {}",
            d.strain
        );
    }
}

#[test]
fn nonlinear_volumetric_strain() {
    for (tet, case) in CASES {
        let d = run_case(tet, case, VolumetricStrain::Nonlinear);
        if (tet, case) == ("regular", 4) {
            // the recorded discrepancy of formulation §4.3 (≈ 4e-3 of peak)
            assert!(d.relative() > 1e-4 && d.relative() < 1e-2, "{d:?}");
        } else {
            assert!(d.relative() <= 1e-4, "{tet} case {case}: {d:?}");
        }
    }
}
