//! Smoke tests of the virtual laboratory (small, fast cases; the validation runs are examples).

use std::path::Path;

use ldpm::lab::case::Case;
use ldpm::lab::run::{run_case, DEFAULT_CASE};

fn case_text(kind: &str, shape: &str, size: &str, velocity: f64, end: f64, dir: &Path) -> String {
    format!(
        r#"
[specimen]
shape = "{shape}"
size = {size}

[mix]
d0 = 6.0
da = 12.0
cement = 375.0
water_cement = 0.4
seed = 3

[material]
preset = "benchmark-2026"

[test]
kind = "{kind}"
velocity = {velocity}
ramp_time = 0.002
end_time = {end}

[solver]
mass_scaling = 400.0

[output]
dir = "{}"
vtu_every = 50
"#,
        dir.display()
    )
}

#[test]
fn unconfined_compression_smoke() {
    let dir = std::env::temp_dir().join(format!("ldpm-lab-uc-{}", std::process::id()));
    let text = case_text(
        "unconfined-compression",
        "prism",
        "[40.0, 40.0, 40.0]",
        10.0,
        0.02,
        &dir,
    );
    let case = Case::from_toml(&text, Path::new("uc.toml")).unwrap();
    let out = run_case(&case, &text, Path::new("uc.toml")).unwrap();
    let s = out.summary.curve.as_ref().unwrap();
    // Affine estimate E = E0 (2 + 3α)/(4 + α) (formulation §6.1); LDPM meshes are somewhat softer.
    let (e0, alpha) = (60273.0, 0.25);
    let affine = e0 * (2.0 + 3.0 * alpha) / (4.0 + alpha);
    assert!(
        s.initial_modulus > 0.75 * affine && s.initial_modulus < 1.05 * affine,
        "initial modulus {} vs affine {affine}",
        s.initial_modulus
    );
    // Compressive strength well above the facet tensile strength and below σ_c0 = 150 MPa.
    assert!(
        s.peak_stress > 20.0 && s.peak_stress < 150.0,
        "{}",
        s.peak_stress
    );
    assert!(s.max_energy_error < 1e-3);
    for p in [&out.curve_csv, &out.curve_svg, &out.summary_json] {
        assert!(p.is_file(), "{} missing", p.display());
    }
    let csv = std::fs::read_to_string(&out.curve_csv).unwrap();
    assert!(csv.starts_with(
        "time,displacement,force,strain,stress,kinetic_energy,external_work,internal_work,dissipated_energy,energy_error\n"
    ));
    assert!(out.vtu_files.last().unwrap().ends_with("frames.pvd"));
    assert!(out.vtu_files.len() > 2);
}

#[test]
fn direct_tension_smoke() {
    let dir = std::env::temp_dir().join(format!("ldpm-lab-dt-{}", std::process::id()));
    let text = case_text(
        "direct-tension",
        "prism",
        "[30.0, 30.0, 60.0]",
        2.0,
        0.01,
        &dir,
    );
    let case = Case::from_toml(&text, Path::new("dt.toml")).unwrap();
    let out = run_case(&case, &text, Path::new("dt.toml")).unwrap();
    let s = out.summary.curve.as_ref().unwrap();
    // Tensile strength of the order of the facet strength σ_t = 3.44 MPa.
    assert!(
        s.peak_stress > 1.5 && s.peak_stress < 6.0,
        "{}",
        s.peak_stress
    );
    // Softening: the last stress is below the peak.
    let last = out.result.curve().last().unwrap();
    assert!(
        last.stress < 0.9 * s.peak_stress,
        "{} vs {}",
        last.stress,
        s.peak_stress
    );
}

#[test]
fn the_default_case_is_a_valid_case() {
    let c = Case::from_toml(DEFAULT_CASE, Path::new("<default>")).unwrap();
    assert_eq!(c.test.kind, "unconfined-compression");
}

#[test]
fn unavailable_tests_are_errors_naming_the_key() {
    let dir = std::env::temp_dir().join("ldpm-lab-none");
    let text = case_text("triaxial", "prism", "[30.0, 30.0, 30.0]", 1.0, 0.01, &dir);
    let case = Case::from_toml(&text, Path::new("t.toml")).unwrap();
    let e = run_case(&case, &text, Path::new("t.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("t.toml:"), "{e}");
    assert!(e.contains("triaxial"), "{e}");
}
