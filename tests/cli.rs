//! End-to-end tests of the `ldpm` command line.
#![cfg(feature = "cli")]

use std::path::{Path, PathBuf};
use std::process::Command;

fn ldpm() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ldpm"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ldpm-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn generate(out: &Path, seed: &str) -> std::process::Output {
    ldpm()
        .args([
            "generate", "--shape", "prism", "--size", "40,40,60", "--d0", "4", "--da", "8",
        ])
        .args(["--seed", seed, "--out"])
        .arg(out)
        .output()
        .unwrap()
}

#[test]
fn generate_writes_workbench_vtu_and_summary() {
    let out = tmp("gen");
    let o = generate(&out, "7");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "ldpm-data-particles.dat",
        "ldpm-data-nodes.dat",
        "ldpm-data-tets.dat",
        "ldpm-data-facets.dat",
        "ldpm-data-facetsVertices.dat",
        "ldpm-particles.vtu",
        "ldpm-tets.vtu",
        "ldpm-facets.vtu",
        "summary.json",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "particles",
        "surface_nodes",
        "specimen_volume",
        "aggregate_volume_fraction",
        "target_aggregate_volume",
        "placed_aggregate_volume",
        "min_gap",
        "seed",
        "seconds",
        "tets",
        "facets",
        "tet_volume_sum",
        "cell_volume_sum",
    ] {
        assert!(s.get(key).is_some(), "summary.json lacks {key}");
    }
    let v = 40.0 * 40.0 * 60.0;
    assert!((s["specimen_volume"].as_f64().unwrap() - v).abs() < 1e-9 * v);
    assert!((s["tet_volume_sum"].as_f64().unwrap() - v).abs() < 1e-9 * v);
    assert!((s["cell_volume_sum"].as_f64().unwrap() - v).abs() < 1e-9 * v);
    assert_eq!(
        s["facets"].as_u64().unwrap(),
        12 * s["tets"].as_u64().unwrap()
    );
    assert!(s["min_gap"].as_f64().unwrap() >= 0.2 * 4.0 - 1e-9);
    // The particle file lists the surface nodes first with d = 0.
    let p = std::fs::read_to_string(out.join("ldpm-data-particles.dat")).unwrap();
    let rows: Vec<Vec<f64>> = p
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#') && !l.starts_with("//"))
        .map(|l| l.split_whitespace().map(|t| t.parse().unwrap()).collect())
        .collect();
    let ns = s["surface_nodes"].as_u64().unwrap() as usize;
    assert_eq!(rows.len(), ns + s["particles"].as_u64().unwrap() as usize);
    assert!(rows[..ns].iter().all(|r| r[4] == 0.0));
    assert!(rows[ns..]
        .windows(2)
        .all(|w| w[0][4] >= w[1][4] && w[1][4] > 0.0));
}

#[test]
fn same_seed_same_bytes_other_seed_other_bytes() {
    let (a, b, c) = (tmp("a"), tmp("b"), tmp("c"));
    assert!(generate(&a, "3").status.success());
    assert!(generate(&b, "3").status.success());
    assert!(generate(&c, "4").status.success());
    for f in [
        "ldpm-data-particles.dat",
        "ldpm-data-tets.dat",
        "ldpm-data-facets.dat",
        "ldpm-facets.vtu",
    ] {
        let fa = std::fs::read(a.join(f)).unwrap();
        assert_eq!(
            fa,
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs for the same seed"
        );
        assert_ne!(
            fa,
            std::fs::read(c.join(f)).unwrap(),
            "{f} equal for another seed"
        );
    }
}

#[test]
fn bad_input_is_one_line_error_and_failure_status() {
    let out = tmp("bad");
    let cases: &[&[&str]] = &[
        &["--shape", "prism", "--size", "100,-1,200"],
        &["--shape", "blob", "--size", "1"],
        &["--size", "100,100,200", "--d0", "12", "--da", "6"],
        &["--size", "100,100,200", "--fuller", "3"],
        &["--size", "100,100,200", "--wc", "3"],
        &["--shape", "mesh", "--mesh", "/nonexistent/part.stl"],
        &["--shape", "prism", "--size", "100,100"],
    ];
    for args in cases {
        let o = ldpm()
            .arg("generate")
            .args(*args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(!o.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("error: "), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn workbench_tessellate_reproduces_the_shared_irregular_tet() {
    let data =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/single_tet/irregular/geometry");
    let out = tmp("wb");
    let o = ldpm()
        .args(["workbench", "tessellate", "--particles"])
        .arg(data.join("LDPM_debugIrregTet-data-particles.dat"))
        .arg("--tets")
        .arg(data.join("LDPM_debugIrregTet-data-tets.dat"))
        .args(["--d0", "0.6", "--prefix", "irr", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let num = |p: &Path| -> Vec<Vec<f64>> {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .filter(|l| !l.trim().is_empty() && !l.starts_with("//") && !l.starts_with('#'))
            .map(|l| l.split_whitespace().map(|t| t.parse().unwrap()).collect())
            .collect()
    };
    let ours = num(&out.join("irr-data-facets.dat"));
    let refr = num(&data.join("LDPM_debugIrregTet-data-facets.dat"));
    assert_eq!(ours.len(), 12);
    assert_eq!(refr.len(), 12);
    for (a, b) in ours.iter().zip(&refr) {
        // Vol, pArea, centroid, normal (columns 4..12); tangents may differ.
        for c in 4..12 {
            assert!(
                (a[c] - b[c]).abs() < 1e-8,
                "column {c}: {} vs {}",
                a[c],
                b[c]
            );
        }
    }
    let vo = num(&out.join("irr-data-facetsVertices.dat"));
    let vr = num(&data.join("LDPM_debugIrregTet-data-facetsVertices.dat"));
    assert_eq!(vo.len(), vr.len());
    for (a, b) in vo.iter().zip(&vr) {
        for c in 0..3 {
            assert!((a[c] - b[c]).abs() < 1e-8);
        }
    }
}

#[test]
fn single_tet_builtin_case_matches_oas_history() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let out = tmp("st").join("case1.tsv");
    let o = ldpm()
        .args(["single-tet", "--particles"])
        .arg(data.join("single_tet/regular/geometry/LDPM_debugRegTet-data-particles.dat"))
        .args(["--case", "1", "--volumetric", "linear", "--params"])
        .arg(data.join("params/single_tet.jax.json"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ours = std::fs::read_to_string(&out).unwrap();
    let oas = std::fs::read_to_string(
        data.join("single_tet/regular/oas/elemental_stress_strain_case1.txt"),
    )
    .unwrap();
    let rows = |t: &str| -> Vec<Vec<f64>> {
        t.lines()
            .skip(1)
            .filter(|l| !l.trim().is_empty())
            .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
            .collect()
    };
    let (a, b) = (rows(&ours), rows(&oas));
    assert_eq!(a.len(), b.len());
    let header = ours.lines().next().unwrap();
    assert!(header.starts_with("step\ttime\tsN_0\tsT_0\teN_0\teT_0"));
    // OAS: per facet stress_f_{0,1,2} (Pa) then strain_f_{0,1,2}; ours: sN sT eN eT (MPa).
    let mut peak = 0.0f64;
    let mut worst = 0.0f64;
    for (ra, rb) in a.iter().zip(&b) {
        for f in 0..12 {
            let s = &rb[2 + 6 * f..2 + 6 * f + 6];
            let (sn, st) = (s[0] * 1e-6, (s[1] * 1e-6).hypot(s[2] * 1e-6));
            peak = peak.max(sn.abs()).max(st.abs());
            if s[3].abs() < 1e-10 {
                continue;
            }
            worst = worst
                .max((ra[2 + 4 * f] - sn).abs())
                .max((ra[3 + 4 * f] - st).abs());
        }
    }
    assert!(worst <= 1e-4 * peak, "worst {worst} MPa vs peak {peak} MPa");
}

/// A small case file of `kind` in `dir`; returns its path.
fn case_file(dir: &Path, kind: &str, test: &str, solver: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let text = format!(
        r#"[specimen]
shape = "prism"
size = [30.0, 30.0, 60.0]

[mix]
d0 = 6.0
da = 12.0
cement = 375.0
water_cement = 0.4
seed = 2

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
        dir.join("out").display()
    );
    let p = dir.join("case.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn run_reports_progress_only_when_asked() {
    let dir = tmp("run-progress");
    let case = case_file(
        &dir,
        "direct-tension",
        "velocity = 2.0\nramp_time = 0.001\nend_time = 0.002",
        "mass_scaling = 400.0",
    );
    let o = ldpm().arg("run").arg(&case).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // stderr is not a terminal here: no bar, no lines.
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("direct-tension: peak stress"), "{stdout}");
    assert!(stdout.contains("summary:"), "{stdout}");
    let o = ldpm()
        .arg("run")
        .arg(&case)
        .arg("--progress")
        .arg("--overwrite")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    // The generation phases first, then the solver's progress.
    let phases: Vec<&str> = err
        .lines()
        .take_while(|l| l.starts_with("generation: "))
        .collect();
    assert!(phases.len() >= 4, "{err}");
    assert!(phases[0].contains("placement"), "{err}");
    assert!(phases.last().unwrap().contains("generated,"), "{err}");
    let lines: Vec<&str> = err.lines().skip(phases.len()).collect();
    assert!(
        !lines.is_empty() && lines.iter().all(|l| l.starts_with("progress: ")),
        "{err}"
    );
    assert!(lines.last().unwrap().contains("100.0 %") && lines.last().unwrap().ends_with("done"));
    assert!(dir.join("out/summary.json").is_file());
}

#[test]
fn run_free_vibration_prints_the_first_frequency() {
    let dir = tmp("run-fv");
    let case = case_file(
        &dir,
        "free-vibration",
        "force = 5.0\nramp_time = 0.0004\nrelease_time = 0.00041\nend_time = 0.002\n\
         sample_interval = 2e-6\nmin_frequency = 1000.0\nmax_frequency = 40000.0",
        "mass_scaling = 1.0",
    );
    let o = ldpm().arg("run").arg(&case).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("free-vibration: first frequency"),
        "{stdout}"
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/summary.json")).unwrap())
            .unwrap();
    assert!(s["first_frequency_hz"].as_f64().unwrap() > 1000.0);
    assert!(dir.join("out/curve.csv").is_file() && dir.join("out/curve.svg").is_file());
}

#[test]
fn run_errors_are_one_line_with_file_and_line() {
    let dir = tmp("run-bad");
    let case = case_file(
        &dir,
        "direct-tension",
        "velocity = -2.0",
        "mass_scaling = 400.0",
    );
    let o = ldpm().arg("run").arg(&case).output().unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    // `velocity = -2.0` is line 17 of the file written by case_file.
    assert!(
        err.starts_with(&format!("error: {}:17:", case.display())),
        "{err}"
    );
    assert!(err.contains("test.velocity"), "{err}");
}

#[test]
fn run_with_target_time_step_reports_the_added_mass() {
    let dir = tmp("run-target-dt");
    let run = |solver: &str| -> serde_json::Value {
        let case = case_file(
            &dir,
            "direct-tension",
            "velocity = 2.0\nramp_time = 0.0002\nend_time = 0.0005",
            solver,
        );
        let o = ldpm()
            .arg("run")
            .arg(&case)
            .arg("--overwrite")
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/summary.json")).unwrap())
            .unwrap()
    };
    let plain = run("mass_scaling = 400.0");
    assert!(plain.get("added_mass_fraction").is_none());
    let dt0 = plain["time_step"].as_f64().unwrap();
    // A target above the natural step: some nodes are scaled, the step reaches the target.
    let s = run(&format!(
        "mass_scaling = 400.0\ntarget_time_step = {:e}",
        1.5 * dt0
    ));
    assert!(s["time_step"].as_f64().unwrap() >= 1.5 * dt0 * (1.0 - 1e-9));
    assert!(s["scaled_nodes"].as_u64().unwrap() > 0);
    let f = s["added_mass_fraction"].as_f64().unwrap();
    assert!(f > 0.0 && f <= 1.25, "{f}"); // factors ≤ 1.5² (per node), so ≤ 1.5² − 1 in all
    assert_eq!(s["target_time_step"].as_f64().unwrap(), 1.5 * dt0);
    // A target below it: nothing changes.
    let s = run(&format!(
        "mass_scaling = 400.0\ntarget_time_step = {:e}",
        0.5 * dt0
    ));
    assert_eq!(s["scaled_nodes"].as_u64().unwrap(), 0);
    assert_eq!(s["added_mass_fraction"].as_f64().unwrap(), 0.0);
    assert_eq!(s["time_step"].as_f64().unwrap(), dt0);
}
