//! Cost estimates on the command line (issue 14, item 4): `ldpm generate` and `ldpm run` print an
//! estimate before starting and refuse a job above the available memory; `single-tet` refuses
//! a history that cannot fit.
#![cfg(feature = "cli")]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn ldpm() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ldpm"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ldpm-estimate-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Whether this machine reports its available memory (Linux `/proc/meminfo`).
fn memory_known() -> bool {
    ldpm::lab::estimate::available_memory().is_some()
}

#[test]
fn a_metre_cube_at_d0_2_is_refused_before_generating() {
    if !memory_known() {
        return;
    }
    let out = tmp("big");
    let t0 = Instant::now();
    let o = ldpm()
        .args(["generate", "--size", "1000,1000,1000", "--d0", "2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let took = t0.elapsed();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    // A 1 m cube of d0 = 2, da = 12 mm concrete holds ~10⁸ particles, ~10⁹ facets: about
    // a terabyte, not the gigabytes of a test machine. The message names the estimate and the available memory.
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("estimate: about"), "{stdout}");
    assert!(err.contains("ldpm generate needs an estimated"), "{err}");
    assert!(err.contains("B of memory, more than the"), "{err}");
    assert!(err.contains("available (MemAvailable)"), "{err}");
    assert!(err.contains("--no-memory-check"), "{err}");
    assert!(took < Duration::from_secs(10), "{took:?}");
    assert!(!out.exists(), "nothing is written");
}

#[test]
fn generate_prints_the_estimate_and_the_phases() {
    let out = tmp("small");
    let o = ldpm()
        .args([
            "generate",
            "--size",
            "40,40,60",
            "--d0",
            "4",
            "--da",
            "8",
            "--progress",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("estimate: about"), "{stdout}");
    let phases = [
        "placement (diameters, surface nodes, particles)",
        "tetrahedralization of",
        "facets and cells of",
        "generated,",
    ];
    let mut at = 0;
    for p in phases {
        let i = err[at..]
            .find(p)
            .unwrap_or_else(|| panic!("{p:?} missing or out of order in {err}"));
        at += i + p.len();
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn single_tet_with_a_tiny_step_is_refused() {
    if !memory_known() {
        return;
    }
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let out = tmp("st").join("case1.tsv");
    let t0 = Instant::now();
    let o = ldpm()
        .args(["single-tet", "--particles"])
        .arg(data.join("single_tet/regular/geometry/LDPM_debugRegTet-data-particles.dat"))
        .args(["--case", "1", "--dt", "1e-9", "--params"])
        .arg(data.join("params/single_tet.jax.json"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(err.contains("single-tet history of"), "{err}");
    assert!(err.contains("more than the"), "{err}");
    assert!(t0.elapsed() < Duration::from_secs(10));
    assert!(!out.exists());
}

const CASE: &str = r#"[specimen]
shape = "prism"
size = [SIZE]

[mix]
d0 = 6.0
da = 12.0
cement = 375.0
water_cement = 0.4

[material]
preset = "benchmark-2026"
MATERIAL
[test]
kind = "unconfined-compression"
velocity = 2.5
end_time = 0.09

[output]
dir = "OUT"
"#;

fn case_file(name: &str, size: &str, material: &str) -> (PathBuf, PathBuf) {
    let dir = tmp(name);
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("out");
    let text = CASE
        .replace("SIZE", size)
        .replace("MATERIAL", material)
        .replace("OUT", &out.display().to_string().replace('\\', "/"));
    let path = dir.join("case.toml");
    std::fs::write(&path, text).unwrap();
    (path, out)
}

#[test]
fn run_refuses_a_specimen_above_the_memory() {
    if !memory_known() {
        return;
    }
    let (path, out) = case_file("run-big", "3000.0, 3000.0, 3000.0", "");
    let t0 = Instant::now();
    let o = ldpm().arg("run").arg(&path).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(err.contains("this run needs an estimated"), "{err}");
    assert!(t0.elapsed() < Duration::from_secs(10));
    assert!(!out.exists());
}

#[test]
fn run_warns_about_a_long_run_before_starting() {
    // e0 = 1e12 MPa: the stable step shrinks by √(1e12/60273) ≈ 4000, and the 50 mm cube's
    // 0.09 s (~1.9e5 steps of ~1.3e4 facets, ~4 min at 1e7 facet updates/s) become ~8e8
    // steps, days. The estimate alone is checked (the run is not started).
    let (path, _out) = case_file("run-long", "50.0, 50.0, 50.0", "e0 = 1e12\n");
    let text = std::fs::read_to_string(&path).unwrap();
    let case = ldpm::lab::case::Case::from_toml(&text, &path).unwrap();
    let est = ldpm::lab::estimate::estimate_run(&case, &text, &path).unwrap();
    let w = est.long_run_warning().expect("a long-run warning");
    assert!(w.contains(" h ("), "{w}");
    let plain = text.replace("e0 = 1e12\n", "");
    let case = ldpm::lab::case::Case::from_toml(&plain, &path).unwrap();
    let est = ldpm::lab::estimate::estimate_run(&case, &plain, &path).unwrap();
    assert!(est.long_run_warning().is_none(), "{est}");
}

#[test]
fn an_imported_workbench_mesostructure_is_estimated_from_its_files() {
    // `ldpm generate` writes the Workbench files; a case importing them gets the exact
    // particle, surface-node and facet counts (from the files, before the import) and hence a
    // memory, step and wall-time estimate, as a generated specimen does.
    let dir = tmp("workbench");
    let o = ldpm()
        .args([
            "generate", "--size", "40,40,60", "--d0", "6", "--da", "12", "--seed", "3", "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let text = format!(
        "[specimen]\nshape = \"prism\"\nsize = [40.0, 40.0, 60.0]\nworkbench = \"{}\"\nd0 = 6.0\n\n\
         [material]\npreset = \"benchmark-2026\"\n\n[test]\nkind = \"unconfined-compression\"\n\
         velocity = 2.5\nend_time = 0.01\n\n[solver]\nmass_scaling = 100.0\n\n[output]\ndir = \"{}\"\n",
        dir.join("ldpm").display().to_string().replace('\\', "/"),
        dir.join("out").display().to_string().replace('\\', "/")
    );
    let path = dir.join("case.toml");
    std::fs::write(&path, &text).unwrap();
    let case = ldpm::lab::case::Case::from_toml(&text, &path).unwrap();
    let est = ldpm::lab::estimate::estimate_run(&case, &text, &path).unwrap();
    let m = est.mesh.expect("counted from the files");
    assert_eq!(
        m.particles,
        summary["particles"].as_f64().unwrap(),
        "{summary}"
    );
    assert_eq!(m.facets, summary["facets"].as_f64().unwrap(), "{summary}");
    assert_eq!(
        m.surface_nodes,
        summary["surface_nodes"].as_f64().unwrap(),
        "{summary}"
    );
    assert_eq!(m.tets, summary["tets"].as_f64().unwrap(), "{summary}");
    assert!(
        est.memory_bytes.is_some() && est.wall_seconds.is_some(),
        "{est}"
    );
    // Missing files: no counts (the import then names the file).
    let missing = text.replace("/ldpm\"", "/nothing\"");
    let case = ldpm::lab::case::Case::from_toml(&missing, &path).unwrap();
    assert!(ldpm::lab::estimate::estimate_run(&case, &missing, &path)
        .unwrap()
        .mesh
        .is_none());
}

#[test]
fn a_quasi_static_run_is_estimated_in_load_steps() {
    let (path, _out) = case_file("qs", "50.0, 50.0, 50.0", "");
    let text = std::fs::read_to_string(&path).unwrap();
    let qs = text.replace(
        "[output]\n",
        "[solver]\nkind = \"quasi-static\"\n\n[output]\n",
    );
    assert_ne!(qs, text, "the case has an [output] table");
    let case = ldpm::lab::case::Case::from_toml(&qs, &path).unwrap();
    let est = ldpm::lab::estimate::estimate_run(&case, &qs, &path).unwrap();
    assert_eq!(est.load_steps, Some(100.0), "{est}");
    assert!(est.steps.is_none() && est.wall_seconds.is_none(), "{est}");
    assert!(
        est.to_string()
            .contains("about 100 quasi-static load steps"),
        "{est}"
    );
    let with_inc = qs
        .replace(
            "kind = \"quasi-static\"\n",
            "kind = \"quasi-static\"\nincrement = 0.0001\n",
        )
        .replace("velocity = 2.5\n", "end_strain = 0.003\n");
    let case = ldpm::lab::case::Case::from_toml(&with_inc, &path).unwrap();
    let est = ldpm::lab::estimate::estimate_run(&case, &with_inc, &path).unwrap();
    assert_eq!(est.load_steps, Some(30.0), "{est}");
    let case = ldpm::lab::case::Case::from_toml(&text, &path).unwrap();
    let est = ldpm::lab::estimate::estimate_run(&case, &text, &path).unwrap();
    assert!(est.load_steps.is_none() && est.steps.is_some(), "{est}");
}
