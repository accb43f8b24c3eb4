//! The single-tet laboratory against the OAS reference histories of the single-tet study
//! (tests/data/single_tet, see its README): regular tet cases 1–7, irregular tet case 1.
//!
//! Acceptance (issue 4): worst |Δσ_N|, |Δσ_T| over all facets and steps ≤ 1e-4 of the case's peak
//! stress, skipping instants where the reference |e_N| < 1e-10. With the linearised e_V (as OAS)
//! all eight histories are checked to ≤ 1e-5 of peak; with the default nonlinear e_V the regular
//! case 4 (near-hydrostatic, strains above 1 %) differs by ≈ 4e-3 of peak (formulation §4.3),
//! recorded below.
//!
//! Measured (worst stress difference / peak; `cargo test --test single_tet -- --nocapture`):
//! linear e_V — regular 1: 9.9e-6, 2: 7.3e-6, 3: 2.0e-10, 4: 1.7e-8, 5: 1.7e-10, 6: 2.0e-10,
//! 7: 3.5e-10, irregular 1: 3.9e-11; nonlinear e_V — the same except regular 4: 4.18e-3.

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

#[test]
fn run_files_writes_the_issue_tsv() {
    let opts = SingleTetOptions {
        volumetric: VolumetricStrain::Linear,
        ..SingleTetOptions::default()
    };
    let h = ldpm::lab::single_tet::run_files(
        format!("{DATA}/regular/geometry/LDPM_debugRegTet-data-particles.dat"),
        format!("{DATA}/regular/cases/case1.inp"),
        "tests/data/params/single_tet.jax.json",
        &opts,
    )
    .unwrap();
    assert_eq!(h.rows.len(), 480);
    let out = std::env::temp_dir().join(format!("ldpm_single_tet_{}.tsv", std::process::id()));
    h.write_tsv_file(&out).unwrap();
    let text = std::fs::read_to_string(&out).unwrap();
    std::fs::remove_file(&out).ok();
    let mut lines = text.lines();
    assert!(lines
        .next()
        .unwrap()
        .starts_with("step\ttime\tsN_0\tsT_0\teN_0\teT_0\tsN_1"));
    // step 1 (t = 0.01): facet 0 (edge 0-1, ℓ = 1) at e_N = 1e-3 is softened in one step to
    // σ_t exp(−H_t (1e-3 − σ_t/E0)/σ_t), H_t = 2E0/(l_t/ℓ − 1) (closed form, §6.2).
    let row: Vec<f64> = lines
        .next()
        .unwrap()
        .split('\t')
        .map(|s| s.parse().unwrap())
        .collect();
    let ht = 2.0 * 3e4 / (250.0 - 1.0);
    let cf = 3.0 * (-ht * (1e-3 - 1e-4) / 3.0f64).exp();
    assert!((row[2] - cf).abs() < 1e-9 * cf, "{} vs {cf}", row[2]);
    assert!((row[4] - 1e-3).abs() < 1e-15);
}
