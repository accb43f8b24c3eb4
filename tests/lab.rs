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
    assert!(out.summary.stopped_below_peak_at.is_none());

    // `[test] stop_below_peak = 0.9`: the same run ends at the first row below 0.9 × the peak,
    // its rows are those of the full run up to there.
    let dir2 = std::env::temp_dir().join(format!("ldpm-lab-dt-stop-{}", std::process::id()));
    let text2 = case_text(
        "direct-tension",
        "prism",
        "[30.0, 30.0, 60.0]",
        2.0,
        0.01,
        &dir2,
    )
    .replace("end_time = 0.01", "end_time = 0.01\nstop_below_peak = 0.9")
    .replace("vtu_every = 50", "vtu_every = 0");
    let case2 = Case::from_toml(&text2, Path::new("dt-stop.toml")).unwrap();
    let out2 = run_case(&case2, &text2, Path::new("dt-stop.toml")).unwrap();
    let (full, cut) = (out.result.curve(), out2.result.curve());
    let k = full
        .iter()
        .position(|r| {
            let peak = full
                .iter()
                .take_while(|q| q.time <= r.time)
                .fold(0.0f64, |p, q| p.max(q.stress));
            r.strain > 0.0 && r.stress < 0.9 * peak
        })
        .expect("the full run falls below 0.9 of its peak");
    assert_eq!(
        cut.len(),
        k + 1,
        "the run stops at the first row below 0.9 × the peak"
    );
    for (a, b) in full.iter().zip(cut) {
        assert_eq!(a.time.to_bits(), b.time.to_bits());
        assert_eq!(a.stress.to_bits(), b.stress.to_bits());
    }
    assert_eq!(out2.summary.stopped_below_peak_at, Some(cut[k].time));
    assert_eq!(out2.summary.status, "completed");
    assert!(out2.summary.steps < out.summary.steps);
}

#[test]
fn quasi_static_tension_stops_below_its_peak() {
    let dir = tmp("qs-stop");
    let text = case_with(
        "direct-tension",
        "prism",
        "[30.0, 30.0, 30.0]",
        "platens = \"sliding\"\nend_strain = 8e-4\nstop_below_peak = 0.8",
        "kind = \"quasi-static\"\nincrement = 1e-5",
        &dir,
    );
    let case = Case::from_toml(&text, Path::new("qs-stop.toml")).unwrap();
    let out = run_case(&case, &text, Path::new("qs-stop.toml")).unwrap();
    let rows = out.result.curve();
    let peak = out.summary.curve.as_ref().unwrap().peak_stress;
    let last = rows.last().unwrap();
    assert!(last.stress < 0.8 * peak, "{} vs {peak}", last.stress);
    // Every row before the last is at or above 0.8 × the peak reached by then.
    let mut p = 0.0f64;
    for r in &rows[..rows.len() - 1] {
        p = p.max(r.stress);
        assert!(r.strain <= 0.0 || r.stress >= 0.8 * p);
    }
    assert_eq!(out.summary.stopped_below_peak_at, Some(last.time));
    let q = out.summary.quasi_static.as_ref().unwrap();
    assert!(q.final_strain < 8e-4, "{}", q.final_strain);
}

#[test]
fn the_default_case_is_a_valid_case() {
    let c = Case::from_toml(DEFAULT_CASE, Path::new("<default>")).unwrap();
    assert_eq!(
        c.test.kind,
        ldpm::lab::case::TestKind::UnconfinedCompression
    );
    assert_eq!(c.test.kind.name(), "unconfined-compression");
}

#[test]
fn unavailable_tests_are_errors_naming_the_key() {
    let dir = std::env::temp_dir().join("ldpm-lab-none");
    let text = case_text(
        "uniaxial-strain",
        "prism",
        "[30.0, 30.0, 30.0]",
        1.0,
        0.01,
        &dir,
    );
    let case = Case::from_toml(&text, Path::new("t.toml")).unwrap();
    let e = run_case(&case, &text, Path::new("t.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("t.toml:"), "{e}");
    assert!(e.contains("uniaxial-strain"), "{e}");
}

/// A case of `kind` with extra `[test]` and `[solver]` lines.
fn case_with(kind: &str, shape: &str, size: &str, test: &str, solver: &str, dir: &Path) -> String {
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
{test}

[solver]
{solver}

[output]
dir = "{}"
vtu_every = 0
"#,
        dir.display()
    )
}

/// The 1-based line of `text` that starts with `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.starts_with(needle)).unwrap() + 1
}

fn tmp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("ldpm-lab-{name}-{}", std::process::id()))
}

/// Affine elastic constants of the LDPM lattice (formulation §6.1): E = E0(2+3α)/(4+α),
/// ν = (1−α)/(4+α), for the benchmark E0 = 60 273 MPa, α = 0.25.
fn affine() -> (f64, f64) {
    let (e0, a) = (60273.0, 0.25);
    (e0 * (2.0 + 3.0 * a) / (4.0 + a), (1.0 - a) / (4.0 + a))
}

#[test]
fn free_vibration_smoke() {
    let dir = tmp("fv");
    let text = case_with(
        "free-vibration",
        "prism",
        "[30.0, 30.0, 60.0]",
        "force = 5.0\nramp_time = 0.0004\nrelease_time = 0.00041\nend_time = 0.0024\n\
         sample_interval = 2e-6\nmin_frequency = 1000.0\nmax_frequency = 40000.0",
        "mass_scaling = 4.0",
        &dir,
    );
    let text = text.replace("vtu_every = 0", "vtu_every = 250");
    let case = Case::from_toml(&text, Path::new("fv.toml")).unwrap();
    let out = run_case(&case, &text, Path::new("fv.toml")).unwrap();
    let v = out.summary.vibration.as_ref().unwrap();
    // Euler–Bernoulli cantilever with the affine (upper-bound) modulus: f1 = 1.875²/(2π L²)
    // √(EI/(ρA)); shear and rotary inertia of this stubby beam (L/h = 2) and the softer mesh
    // only lower it.
    let (e, _) = affine();
    let (h, l, rho) = (30.0f64, 60.0f64, 2.338e-9);
    let f_eb = 1.875f64.powi(2) / (2.0 * std::f64::consts::PI * l * l)
        * (e * h.powi(4) / 12.0 / (rho * h * h)).sqrt();
    assert!(
        v.first_frequency_hz < f_eb && v.first_frequency_hz > 0.5 * f_eb,
        "f1 = {} Hz, Euler–Bernoulli bound {f_eb} Hz",
        v.first_frequency_hz
    );
    // The mass scaling is compensated exactly: the scaled-clock frequency is f/√s.
    assert!((v.first_frequency_scaled_hz * 2.0 - v.first_frequency_hz).abs() < 1e-9 * f_eb);
    assert!(v.max_energy_error < 1e-6, "{}", v.max_energy_error);
    let csv = std::fs::read_to_string(&out.curve_csv).unwrap();
    assert!(
        csv.starts_with("time,ux,uy,uz,tip_ux,tip_uy,tip_uz,"),
        "{csv:.80}"
    );
    assert!(out.curve_svg.is_file() && dir.join("spectrum.csv").is_file());
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out.summary_json).unwrap()).unwrap();
    assert_eq!(json["test"], "free-vibration");
    assert!(json["first_frequency_hz"].as_f64().unwrap() > 0.0);
    assert!(json.get("peak_stress").is_none());
    // ParaView frames on the physical clock: about every 250 of ~1000 rows, and the end.
    let pvd = std::fs::read_to_string(out.vtu_files.last().unwrap()).unwrap();
    let times: Vec<f64> = pvd
        .lines()
        .filter_map(|l| {
            l.split("timestep=\"")
                .nth(1)?
                .split('"')
                .next()?
                .parse()
                .ok()
        })
        .collect();
    assert!(
        times.len() >= 8 && times.len().is_multiple_of(2),
        "{times:?}"
    );
    let last = *times.last().unwrap();
    assert!((last - 0.0024).abs() < 1e-6, "last frame at {last} s");
    assert!(times.windows(2).all(|w| w[1] >= w[0]));
}

#[test]
fn uniaxial_strain_smoke() {
    let dir = tmp("us");
    let text = case_with(
        "uniaxial-strain",
        "cylinder",
        "[40.0, 40.0]",
        "velocity = 10.0\nramp_time = 0.002\nend_time = 0.008",
        "mass_scaling = 400.0",
        &dir,
    );
    let case = Case::from_toml(&text, Path::new("us.toml")).unwrap();
    let out = run_case(&case, &text, Path::new("us.toml")).unwrap();
    let c = out.summary.curve.as_ref().unwrap();
    // Constrained modulus M = E(1−ν)/((1+ν)(1−2ν)) of the affine constants (an upper bound).
    let (e, nu) = affine();
    let m = e * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu));
    assert!(
        c.initial_modulus > 0.6 * m && c.initial_modulus < 1.05 * m,
        "initial modulus {} vs affine constrained modulus {m}",
        c.initial_modulus
    );
    // Confined: stiffer than unconfined (E < M), and the stress keeps rising.
    assert!(c.initial_modulus > 0.75 * e);
    let rows = out.result.curve();
    assert!(rows.last().unwrap().stress >= 0.99 * c.peak_stress);
    assert!(out.crack_map.as_ref().unwrap().is_file());
}

#[test]
fn quasi_static_compression_and_tension_smoke() {
    let (e, _) = affine();
    for (kind, platens, end, inc) in [
        ("unconfined-compression", "sliding", 4e-4, 1e-4),
        ("direct-tension", "sliding", 4e-5, 1e-5),
    ] {
        let dir = tmp(&format!("qs-{kind}"));
        let text = case_with(
            kind,
            "prism",
            "[30.0, 30.0, 30.0]",
            &format!("platens = \"{platens}\"\nend_strain = {end}"),
            &format!("kind = \"quasi-static\"\nincrement = {inc}"),
            &dir,
        )
        .replace("vtu_every = 0", "vtu_every = 2");
        let case = Case::from_toml(&text, Path::new("qs.toml")).unwrap();
        let out = run_case(&case, &text, Path::new("qs.toml")).unwrap();
        let s = &out.summary;
        let q = s.quasi_static.as_ref().unwrap();
        assert!(q.stopped.is_none(), "{kind}: {:?}", q.stopped);
        assert!(
            (q.final_strain - end).abs() < 1e-9 * end,
            "{kind}: {}",
            q.final_strain
        );
        assert!(s.time_step.is_none() && s.mass_scaling.is_none());
        let c = s.curve.as_ref().unwrap();
        // Below the facet strengths the response is elastic: between 0.75 and 1.05 of the affine
        // modulus (formulation §6.1; LDPM meshes are somewhat softer than affine).
        assert!(
            c.initial_modulus > 0.75 * e && c.initial_modulus < 1.05 * e,
            "{kind}: initial modulus {} vs affine {e}",
            c.initial_modulus
        );
        // Static equilibrium: the external work of the platen equals the internal work.
        let last = out.result.curve().last().unwrap();
        assert!(
            (last.external_work - last.internal_work).abs() < 1e-3 * last.internal_work,
            "{kind}: W_ext {} vs W_int {}",
            last.external_work,
            last.internal_work
        );
        assert_eq!(out.result.curve().len(), s.steps + 1);
        // Frames at load steps 0, 2, 4, … and the last one; two files each, then the PVD.
        let frames = s.steps / 2 + 1 + usize::from(s.steps % 2 == 1);
        assert_eq!(
            out.vtu_files.len(),
            2 * frames + 1,
            "{kind}: {:?}",
            out.vtu_files
        );
    }
}

#[test]
fn the_explicit_summary_keeps_its_keys() {
    // The default job's summary.json: the same keys in the same order as before the
    // per-kind summaries, then how the run ended (issue 14).
    let dir = tmp("keys");
    let text = case_text(
        "unconfined-compression",
        "prism",
        "[30.0, 30.0, 30.0]",
        10.0,
        0.002,
        &dir,
    );
    let case = Case::from_toml(&text, Path::new("k.toml")).unwrap();
    let out = run_case(&case, &text, Path::new("k.toml")).unwrap();
    let json = std::fs::read_to_string(&out.summary_json).unwrap();
    let keys: Vec<&str> = json
        .lines()
        .filter_map(|l| l.trim().strip_prefix('"')?.split('"').next())
        .collect();
    assert_eq!(
        keys,
        [
            "test",
            "peak_stress",
            "strain_at_peak",
            "initial_modulus",
            "max_energy_error",
            "steps",
            "time_step",
            "mass_scaling",
            "nodes",
            "facets",
            "particles",
            "min_node_distance",
            "recovery_added_nodes",
            "stable_time_step",
            "seed",
            "wall_seconds",
            "status"
        ]
    );
    assert!(json.contains("\"status\": \"completed\""), "{json}");
}

#[test]
fn sliding_tilting_platens_run_explicitly() {
    let dir = tmp("tilt");
    let text = case_text(
        "unconfined-compression",
        "prism",
        "[24.0, 24.0, 24.0]",
        10.0,
        0.002,
        &dir,
    )
    .replace("[test]", "[test]\nplatens = \"sliding-tilting\"");
    let case = Case::from_toml(&text, Path::new("t.toml")).unwrap();
    let out = run_case(&case, &text, Path::new("t.toml")).unwrap();
    let c = out.summary.curve.as_ref().unwrap();
    assert!(c.peak_stress > 0.0 && c.max_energy_error < 1e-3, "{c:?}");
}

#[test]
fn run_errors_name_the_key_and_the_line() {
    let dir = tmp("errs");
    let base = case_with(
        "free-vibration",
        "prism",
        "[30.0, 30.0, 30.0]",
        "force = 5.0",
        "kind = \"quasi-static\"",
        &dir,
    );
    // Refused when the case is read (material parameters since issue 14) or when it runs.
    let run = |text: &str| match Case::from_toml(text, Path::new("e.toml")) {
        Err(e) => e.to_string(),
        Ok(case) => run_case(&case, text, Path::new("e.toml"))
            .unwrap_err()
            .to_string(),
    };
    // Quasi-static free vibration: the solver's kind line, not the test's.
    let e = run(&base);
    let l = line_of(&base, "kind = \"quasi-static\"");
    assert!(e.starts_with(&format!("e.toml:{l}:")), "{e}");
    assert!(e.contains("quasi-static"), "{e}");
    // Uniaxial strain needs a cylinder: the shape line.
    let text = base
        .replace("free-vibration", "uniaxial-strain")
        .replace("kind = \"quasi-static\"", "");
    let e = run(&text);
    assert!(
        e.starts_with(&format!("e.toml:{}:", line_of(&text, "shape"))),
        "{e}"
    );
    // An unknown material parameter: its line.
    let text = base.replace("kind = \"quasi-static\"", "").replace(
        "preset = \"benchmark-2026\"",
        "preset = \"benchmark-2026\"\nE9 = 1.0",
    );
    let e = run(&text);
    assert!(
        e.starts_with(&format!("e.toml:{}:", line_of(&text, "E9"))),
        "{e}"
    );
    // A protocol error found by the experiment (release before the end of the ramp): its line.
    let text = base.replace("kind = \"quasi-static\"", "").replace(
        "force = 5.0",
        "force = 5.0\nramp_time = 0.001\nrelease_time = 0.0005",
    );
    let e = run(&text);
    assert!(
        e.starts_with(&format!("e.toml:{}:", line_of(&text, "release_time"))),
        "{e}"
    );
    assert!(e.contains("test.release_time = 0.0005"), "{e}");
    // Kinds without a quasi-static runner: the solver's kind line, naming the kind.
    let text = base.replace("free-vibration", "triaxial");
    let e = run(&text);
    assert!(
        e.starts_with(&format!(
            "e.toml:{}:",
            line_of(&text, "kind = \"quasi-static\"")
        )),
        "{e}"
    );
    assert!(e.contains("triaxial"), "{e}");
}

#[test]
fn placement_options_of_the_mix_section() {
    let dir = tmp("placement");
    // A notched prism whose last particle does not fit (20 mm thick, notch 30 of 40 mm).
    let base = case_text(
        "unconfined-compression",
        "notched-prism",
        "[80.0, 40.0, 20.0, 3.0, 30.0]",
        10.0,
        2e-5,
        &dir,
    )
    .replace("seed = 3", "seed = 5");
    // Invalid values are rejected at parse time, naming the key's line.
    for (key, bad) in [
        ("gap", "gap = -1.0"),
        ("surface_spacing", "surface_spacing = 0.0"),
    ] {
        let text = base.replace("seed = 5", &format!("seed = 5\n{bad}"));
        let e = Case::from_toml(&text, Path::new("p.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with(&format!("p.toml:{}:", line_of(&text, key))),
            "{e}"
        );
        assert!(e.contains(&format!("mix.{key}")), "{e}");
    }
    // Without skipping, the placement fails and says how to accept the deficit.
    let case = Case::from_toml(&base, Path::new("p.toml")).unwrap();
    let e = run_case(&case, &base, Path::new("p.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("placement failed") && e.contains("skip_unplaced"),
        "{e}"
    );
    // With skip_unplaced the run goes on and reports what was skipped.
    let text = base.replace("seed = 5", "seed = 5\nskip_unplaced = true");
    let case = Case::from_toml(&text, Path::new("p.toml")).unwrap();
    let out = run_case(&case, &text, Path::new("p.toml")).unwrap();
    let s = &out.summary;
    let n = s.skipped_particles.expect("skipped particles reported");
    let (v, target) = (
        s.skipped_volume.unwrap(),
        s.target_aggregate_volume.unwrap(),
    );
    assert!(n >= 1 && v > 0.0 && v < 0.1 * target, "{n} {v} {target}");
    assert!(
        out.warnings.iter().any(|w| w.contains("skipped")),
        "{:?}",
        out.warnings
    );
    let json = std::fs::read_to_string(&out.summary_json).unwrap();
    assert!(json.contains("\"skipped_particles\""), "{json}");
    // The gap is honoured: with gap = 0 the same mix places every particle.
    let text = base.replace("seed = 5", "seed = 5\ngap = 0.0");
    let case = Case::from_toml(&text, Path::new("p.toml")).unwrap();
    let out = run_case(&case, &text, Path::new("p.toml")).unwrap();
    assert_eq!(out.summary.skipped_particles, None);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_imported_workbench_mesostructure_runs_like_the_generated_one() {
    use ldpm::law::Ldpm2011Params;
    use ldpm::mesostructure::Mesostructure;
    use ldpm::psd::MixDesign;
    use ldpm::specimen::SpecimenSpec;
    let dir = tmp("workbench");
    let generated = case_text(
        "unconfined-compression",
        "prism",
        "[40.0, 40.0, 40.0]",
        10.0,
        0.004,
        &dir.join("gen"),
    );
    // The same mesostructure (same mix, seed and density as the case), as Workbench files.
    let spec = SpecimenSpec {
        density: Ldpm2011Params::benchmark_2026().rho,
        mix: MixDesign::new(375.0, 0.4, 0.03).unwrap(),
        ..SpecimenSpec::benchmark_prism(40.0, 40.0, 40.0).unwrap()
    };
    let (meso, _) = Mesostructure::generate(&spec, 3).unwrap();
    let files = dir.join("files");
    meso.write_workbench(&files, "wb").unwrap();
    let mix = "[mix]\nd0 = 6.0\nda = 12.0\ncement = 375.0\nwater_cement = 0.4\nseed = 3\n";
    assert!(generated.contains(mix));
    let imported = generated
        .replace(mix, "")
        .replace(
            "size = [40.0, 40.0, 40.0]",
            &format!(
                "size = [40.0, 40.0, 40.0]\nworkbench = \"{}\"\nd0 = 6.0",
                files.join("wb").display()
            ),
        )
        .replace(
            &dir.join("gen").display().to_string(),
            &dir.join("imp").display().to_string(),
        );
    let run = |text: &str| {
        let case = Case::from_toml(text, Path::new("w.toml")).unwrap();
        run_case(&case, text, Path::new("w.toml"))
    };
    let a = run(&generated).unwrap();
    let b = run(&imported).unwrap();
    // The Workbench files round-trip exactly, so the runs agree bit for bit.
    let (ca, cb) = (a.result.curve(), b.result.curve());
    assert!(ca.len() > 10);
    assert_eq!(ca.len(), cb.len());
    for (x, y) in ca.iter().zip(cb) {
        assert_eq!(x.force.to_bits(), y.force.to_bits(), "{x:?} vs {y:?}");
        assert_eq!(x.displacement.to_bits(), y.displacement.to_bits());
    }
    assert_eq!(
        (a.summary.nodes, a.summary.facets),
        (b.summary.nodes, b.summary.facets)
    );
    assert_eq!(b.summary.seed, 0);
    // A size that does not match the nodes' extent: an error at the size line.
    let wrong = imported.replace("size = [40.0, 40.0, 40.0]", "size = [40.0, 40.0, 50.0]");
    let e = run(&wrong).unwrap_err().to_string();
    let line = line_of(&wrong, "size");
    assert!(e.starts_with(&format!("w.toml:{line}:")), "{e}");
    assert!(e.contains("extent"), "{e}");
    // No d0 anywhere: rejected when the case is read, at the workbench line.
    let no_d0 = imported.replace("\nd0 = 6.0", "");
    let e = Case::from_toml(&no_d0, Path::new("w.toml"))
        .unwrap_err()
        .to_string();
    let line = line_of(&no_d0, "workbench");
    assert!(
        e.starts_with(&format!("w.toml:{line}:")) && e.contains("d0"),
        "{e}"
    );
    // Missing files: an I/O error naming the file.
    let missing = imported.replace("wb\"", "nope\"");
    let e = run(&missing).unwrap_err().to_string();
    assert!(e.contains("nope-data-particles.dat"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn selective_mass_scaling_is_reported_by_every_explicit_kind() {
    let dir = tmp("selective");
    let solver = "kind = \"explicit\"\nmass_scaling = 1.0\ntarget_time_step = 2e-6";
    for (kind, shape, size, test) in [
        (
            "hydrostatic",
            "prism",
            "[30.0, 30.0, 30.0]",
            "confinement = 5.0\nend_time = 1e-4",
        ),
        (
            "triaxial",
            "cylinder",
            "[40.0, 40.0]",
            "confinement = 2.0\nconfinement_time = 5e-5\nhold_time = 1e-5\nend_time = 5e-5",
        ),
        ("triaxial", "cylinder", "[40.0, 40.0]", "end_time = 5e-5"),
    ] {
        let text = case_with(kind, shape, size, test, solver, &dir);
        let case = Case::from_toml(&text, Path::new("s.toml")).unwrap();
        let out = run_case(&case, &text, Path::new("s.toml")).unwrap();
        let s = &out.summary;
        assert_eq!(s.target_time_step, Some(2e-6), "{kind}");
        let (f, n) = (s.added_mass_fraction.unwrap(), s.scaled_nodes.unwrap());
        // The physical step of these meshes is well below 2e-6 s: some nodes get mass.
        assert!(n > 0 && f > 0.0 && f.is_finite(), "{kind}: {n} nodes, {f}");
        assert!(s.time_step.unwrap() <= 2e-6 * (1.0 + 1e-12), "{kind}");
        let json = std::fs::read_to_string(&out.summary_json).unwrap();
        assert!(json.contains("\"added_mass_fraction\""), "{kind}: {json}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn zero_confinement_and_hold_are_valid_for_triaxial_only() {
    let dir = tmp("zero-confinement");
    let solver = "kind = \"explicit\"\nmass_scaling = 400.0";
    // An unconfined triaxial test written out (σ_c = 0, no hold): accepted and run.
    let text = case_with(
        "triaxial",
        "cylinder",
        "[40.0, 40.0]",
        "confinement = 0.0\nhold_time = 0.0\nend_time = 2e-4",
        solver,
        &dir,
    );
    let case = Case::from_toml(&text, Path::new("z.toml")).unwrap();
    let out = run_case(&case, &text, Path::new("z.toml")).unwrap();
    assert!(out.summary.steps > 0);
    // Negative values are still rejected at their line.
    let bad = text.replace("confinement = 0.0", "confinement = -1.0");
    let e = Case::from_toml(&bad, Path::new("z.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with(&format!("z.toml:{}:", line_of(&bad, "confinement"))),
        "{e}"
    );
    // A hydrostatic test needs a pressure: σ = 0 is an error at its line.
    let hydro = case_with(
        "hydrostatic",
        "prism",
        "[30.0, 30.0, 30.0]",
        "confinement = 0.0\nend_time = 1e-4",
        solver,
        &dir,
    );
    let case = Case::from_toml(&hydro, Path::new("z.toml")).unwrap();
    let e = run_case(&case, &hydro, Path::new("z.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with(&format!("z.toml:{}:", line_of(&hydro, "confinement"))),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn model_from_mesostructure_takes_the_cell_masses_and_checks_the_density() {
    use ldpm::law::Elastic;
    use ldpm::mechanics::{Model, ModelOptions};
    use ldpm::mesostructure::Mesostructure;
    use ldpm::specimen::SpecimenSpec;
    let spec = SpecimenSpec::benchmark_prism(30.0, 30.0, 30.0).unwrap();
    let (meso, _) = Mesostructure::generate(&spec, 3).unwrap();
    let law = Elastic::new(30_000.0, 0.25).unwrap();
    let opts = ModelOptions::for_mesostructure(&meso);
    let model = Model::from_mesostructure(&meso, law, opts).unwrap();
    assert_eq!(model.n_nodes(), meso.nodes.len());
    assert_eq!(model.n_facets(), meso.facets.len());
    assert_eq!(model.masses().lumped, meso.cells.mass_lumped);
    assert_eq!(
        model.masses().block.as_deref(),
        Some(&meso.cells.mass_block[..])
    );
    assert_eq!(
        (model.density(), model.options().normal),
        (meso.density, meso.normal)
    );
    assert!(!model.masses_scaled());
    // The lab's helper is the same model.
    let lab = ldpm::lab::axial::model_from_mesostructure(&meso, law).unwrap();
    assert_eq!(lab.masses(), model.masses());
    // A density other than the one the cell masses were computed with is refused by name.
    let wrong = ModelOptions {
        density: 2.0 * meso.density,
        ..opts
    };
    let err = Model::from_mesostructure(&meso, law, wrong).unwrap_err();
    assert!(err.to_string().contains("density"), "{err}");
}

/// Quasi-static runs of every kind `ldpm run` solves statically agree with the explicit run of
/// the same small case before its peak: at every converged load step whose pseudo-time lies
/// before the explicit peak and whose explicit value is at least a quarter of the peak (past the
/// start-up transient of the explicit run), the stress (the volumetric strain for the
/// hydrostatic test, whose stress is the applied pressure) is within 1 % of the explicit curve
/// interpolated at that time. The explicit runs are slow enough to be nearly static (the
/// reference); the time column of both is the time of the same boundary-condition histories.
#[test]
fn quasi_static_runs_agree_with_explicit_ones_before_the_peak() {
    let cube = "[30.0, 30.0, 30.0]";
    let uc = |platens: &str| {
        format!(
            "platens = \"{platens}\"\nvelocity = 20.0\nramp_time = 0.0005\nend_time = 0.005\n\
             end_strain = 2.0e-3"
        )
    };
    let cases: Vec<(&str, &str, &str, String, &str, bool)> = vec![
        (
            "unconfined-compression",
            "prism",
            cube,
            uc("sliding"),
            "2e-5",
            false,
        ),
        (
            "unconfined-compression",
            "prism",
            cube,
            uc("bonded"),
            "2e-5",
            false,
        ),
        (
            "unconfined-compression",
            "prism",
            cube,
            uc("sliding-tilting"),
            "2e-5",
            false,
        ),
        (
            "direct-tension",
            "prism",
            cube,
            "velocity = 2.0\nramp_time = 0.0005\nend_time = 0.005\nend_strain = 2.0e-4".into(),
            "5e-6",
            false,
        ),
        (
            "uniaxial-strain",
            "cylinder",
            "[30.0, 40.0]",
            "velocity = 20.0\nramp_time = 0.0005\nend_time = 0.004".into(),
            "0.02",
            false,
        ),
        (
            "hydrostatic",
            "prism",
            cube,
            "confinement = 50.0\nend_time = 0.004".into(),
            "0.02",
            true,
        ),
        (
            "three-point-bending",
            "notched-prism",
            "[60.0, 60.0, 30.0, 8.0, 20.0]",
            "span = 100.0\nvelocity = 2.0\nend_time = 0.01".into(),
            "0.01",
            false,
        ),
    ];
    for (i, (kind, shape, size, test, inc, by_strain)) in cases.iter().enumerate() {
        let run = |solver: &str, tag: &str| {
            let dir = tmp(&format!("qs-vs-ex-{i}-{tag}"));
            let text = case_with(kind, shape, size, test, solver, &dir);
            let case = Case::from_toml(&text, Path::new("c.toml")).unwrap();
            let out = run_case(&case, &text, Path::new("c.toml")).unwrap();
            let _ = std::fs::remove_dir_all(&dir);
            out
        };
        let ex = run("mass_scaling = 10.0", "ex");
        let qs = run(&format!("kind = \"quasi-static\"\nincrement = {inc}"), "qs");
        let label = format!("{kind} {test:?}");
        assert!(qs.warnings.is_empty(), "{label}: {:?}", qs.warnings);
        assert!(qs.summary.quasi_static.is_some(), "{label}");
        let value = |r: &ldpm::lab::curve::CurveRow| if *by_strain { r.strain } else { r.stress };
        let er = ex.result.curve();
        let (ipk, peak) = er
            .iter()
            .enumerate()
            .map(|(k, r)| (k, value(r).abs()))
            .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        let t_peak = er[ipk].time;
        let mut checked = 0;
        for r in qs.result.curve() {
            if !(r.time > 0.0 && r.time < t_peak) {
                continue;
            }
            let k = er.partition_point(|e| e.time < r.time);
            let (a, b) = (&er[k - 1], &er[k]);
            let w = (r.time - a.time) / (b.time - a.time);
            let reference = value(a) + w * (value(b) - value(a));
            if reference.abs() < 0.25 * peak {
                continue;
            }
            let rel = (value(r) - reference).abs() / reference.abs();
            assert!(
                rel <= 0.01,
                "{label}: t = {} s: quasi-static {} vs explicit {reference} ({rel:.4})",
                r.time,
                value(r)
            );
            checked += 1;
        }
        assert!(checked >= 3, "{label}: only {checked} load steps compared");
    }
}

/// Three-point bending under CMOD control (`test.end_cmod`, quasi-static): the CMOD column
/// grows step by step to `end_cmod`, the load passes a peak and falls on the softening branch,
/// and before the peak the load–displacement curve is the static path of the time-controlled
/// quasi-static run of the same case (the same equilibrium states, reached by another control):
/// the load at each CMOD-controlled step within 1 % of the time-controlled curve interpolated at
/// that load-point displacement, while the load is above a quarter of the peak.
#[test]
fn bending_under_cmod_control_follows_the_softening_branch() {
    let size = "[60.0, 60.0, 30.0, 8.0, 20.0]";
    let run = |test: &str, solver: &str, tag: &str| {
        let dir = tmp(&format!("cmod-{tag}"));
        let text = case_with(
            "three-point-bending",
            "notched-prism",
            size,
            test,
            solver,
            &dir,
        );
        let case = Case::from_toml(&text, Path::new("c.toml")).unwrap();
        let out = run_case(&case, &text, Path::new("c.toml")).unwrap();
        let csv = std::fs::read_to_string(dir.join("curve.csv")).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        (out, csv)
    };
    let (cm, csv) = run(
        "span = 100.0\nvelocity = 2.0\nend_cmod = 0.15",
        "kind = \"quasi-static\"\nincrement = 0.0015",
        "cmod",
    );
    let (tc, _) = run(
        "span = 100.0\nvelocity = 2.0\nend_time = 0.01",
        "kind = \"quasi-static\"\nincrement = 0.01",
        "time",
    );
    assert!(cm.summary.quasi_static.is_some());
    let rows = cm.result.curve();
    // The CMOD column of curve.csv: increasing, and at end_cmod at the last step.
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header
        .iter()
        .position(|h| h.trim() == "cmod")
        .expect("cmod column");
    let cmod: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(col).unwrap().trim().parse().unwrap())
        .collect();
    assert_eq!(cmod.len(), rows.len());
    assert!(cmod.windows(2).all(|w| w[1] > w[0]), "{cmod:?}");
    assert!((cmod.last().unwrap() - 0.15).abs() < 1e-9, "{cmod:?}");
    // A peak inside the run and a softening branch after it.
    let (ipk, peak) = rows
        .iter()
        .enumerate()
        .map(|(k, r)| (k, r.force))
        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    assert!(
        ipk > 2 && ipk + 2 < rows.len(),
        "peak at row {ipk} of {}",
        rows.len()
    );
    let last = rows.last().unwrap().force;
    assert!(last < 0.8 * peak, "load {last} N at the end, peak {peak} N");
    // The time column is the pseudo-time of the load strip moving at `velocity`.
    for r in rows.iter().skip(1) {
        assert!((r.displacement - 2.0 * r.time).abs() <= 1e-9 * r.displacement.abs().max(1e-6));
    }
    // Before the peak: the static path of the time-controlled run.
    let tr = tc.result.curve();
    let mut checked = 0;
    for r in &rows[1..ipk] {
        let k = tr.partition_point(|e| e.displacement < r.displacement);
        if k == 0 || k == tr.len() || r.force < 0.25 * peak {
            continue;
        }
        let (a, b) = (&tr[k - 1], &tr[k]);
        let w = (r.displacement - a.displacement) / (b.displacement - a.displacement);
        let reference = a.force + w * (b.force - a.force);
        let rel = (r.force - reference).abs() / reference;
        assert!(
            rel <= 0.01,
            "δ = {} mm: CMOD control {} N vs time control {reference} N",
            r.displacement,
            r.force
        );
        checked += 1;
    }
    assert!(checked >= 3, "only {checked} load steps compared");
}

/// `[solver] damping` (quasi-static Levenberg–Marquardt damping) is read into the case and
/// refused below 0 at its line; a key the solver does not know is still refused.
#[test]
fn solver_damping_is_read_and_checked() {
    let dir = tmp("damping");
    let text = case_with(
        "unconfined-compression",
        "prism",
        "[30.0, 30.0, 30.0]",
        "end_strain = 1e-3",
        "kind = \"quasi-static\"\ndamping = 0.01",
        &dir,
    );
    let case = Case::from_toml(&text, Path::new("d.toml")).unwrap();
    assert_eq!(case.solver.damping, Some(0.01));
    let bad = text.replace("damping = 0.01", "damping = -1.0");
    let e = Case::from_toml(&bad, Path::new("d.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with(&format!("d.toml:{}:", line_of(&bad, "damping"))) && e.contains("damping"),
        "{e}"
    );
    let unknown = text.replace("damping = 0.01", "dampening = 0.01");
    assert!(Case::from_toml(&unknown, Path::new("d.toml")).is_err());
}

/// `test.end_cmod` is refused at its line below or at 0 and with the explicit solver.
#[test]
fn end_cmod_is_checked_at_its_line() {
    let dir = tmp("end-cmod");
    let text = case_with(
        "three-point-bending",
        "notched-prism",
        "[60.0, 60.0, 30.0, 8.0, 20.0]",
        "span = 100.0\nend_cmod = 0.1",
        "kind = \"quasi-static\"",
        &dir,
    );
    let case = Case::from_toml(&text, Path::new("e.toml")).unwrap();
    assert_eq!(case.test.end_cmod, Some(0.1));
    for bad in [
        text.replace("end_cmod = 0.1", "end_cmod = -1.0"),
        text.replace("end_cmod = 0.1", "end_cmod = 0.0"),
        text.replace("kind = \"quasi-static\"", "kind = \"explicit\""),
    ] {
        let e = Case::from_toml(&bad, Path::new("e.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with(&format!("e.toml:{}:", line_of(&bad, "end_cmod")))
                && e.contains("end_cmod"),
            "{e}"
        );
    }
}
