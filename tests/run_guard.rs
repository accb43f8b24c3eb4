//! Runs that cannot lie (issue 14, items 1–2): a fixed step above the stable estimate is refused,
//! a forced unstable run is stopped by the blow-up guard with its files written, curves are
//! streamed while the run goes, SIGINT/SIGTERM stop a run cleanly, and an output directory of
//! another run is not mixed with a new one.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

use ldpm::lab::case::Case;
use ldpm::lab::run::{run_case_controlled, RunControl};

fn ldpm() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ldpm"))
}

/// The directory [`tmp`] makes for `name` (not emptied).
fn tmp_path(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("ldpm-run-guard-{name}-{}", std::process::id()))
}

fn tmp(name: &str) -> PathBuf {
    let d = tmp_path(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A direct-tension case on a 30×30×60 mm prism (d0 = 6 mm) in `dir/case.toml`, output in
/// `dir/out`, with the given `[test]` and `[solver]` lines.
fn case_file(dir: &Path, test: &str, solver: &str, output: &str) -> PathBuf {
    let test = format!("kind = \"direct-tension\"\n{test}");
    kind_case(dir, "prism", "[30.0, 30.0, 60.0]", &test, solver, output)
}

/// A case of `kind` on a `shape` of `size` (benchmark mix, d0 = 6 mm, seed 2) in
/// `dir/case.toml` with the given `[test]`, `[solver]` and `[output]` lines, output in
/// `dir/out`.
fn kind_case(
    dir: &Path,
    shape: &str,
    size: &str,
    test: &str,
    solver: &str,
    output: &str,
) -> PathBuf {
    let text = format!(
        r#"[specimen]
shape = "{shape}"
size = {size}

[mix]
d0 = 6.0
da = 12.0
cement = 375.0
water_cement = 0.4
seed = 2

[material]
preset = "benchmark-2026"

[test]
{test}

[solver]
{solver}

[output]
dir = "{}"
{output}
"#,
        dir.join("out").display()
    );
    let p = dir.join("case.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("out/summary.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// Data lines of `out/curve.csv` (after the header), each checked to have the 10 columns.
fn curve_rows(dir: &Path) -> usize {
    let text = std::fs::read_to_string(dir.join("out/curve.csv")).unwrap_or_default();
    let mut lines = text.lines();
    match lines.next() {
        Some(h) => assert!(h.starts_with("time,displacement,force"), "{h}"),
        None => return 0,
    }
    lines
        .inspect(|l| assert_eq!(l.split(',').count(), 10, "incomplete row {l:?}"))
        .count()
}

const SHORT: &str = "velocity = 2.0\nramp_time = 0.001\nend_time = 0.002";

#[test]
fn fixed_time_step_above_the_estimate_is_refused_naming_both_steps() {
    let dir = tmp("refuse");
    let case = case_file(&dir, SHORT, "time_step = 1e-4\nmass_scaling = 400.0", "");
    let o = ldpm().arg("run").arg(&case).output().unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    for want in [
        "case.toml:",
        "solver.time_step = 0.0001",
        "stable estimate",
        "automatic step",
        "force_time_step = true",
    ] {
        assert!(err.contains(want), "missing {want:?} in {err}");
    }
    // Refused before any solve: no curve.
    assert_eq!(curve_rows(&dir), 0);
}

#[test]
fn forced_unstable_time_step_is_stopped_by_the_guard_with_a_diverged_summary() {
    let dir = tmp("diverge");
    let case = case_file(
        &dir,
        SHORT,
        "time_step = 1e-4\nmass_scaling = 400.0\nforce_time_step = true",
        "",
    );
    let o = ldpm().arg("run").arg(&case).output().unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("solver diverged at step"), "{err}");
    assert!(
        err.contains("kinetic energy") || err.contains("moved by"),
        "{err}"
    );
    let s = summary(&dir);
    assert_eq!(s["status"], "diverged", "{s}");
    assert!(s["error"].as_str().unwrap().contains("diverged"), "{s}");
    // The rows recorded before the guard fired are in curve.csv, all finite.
    let text = std::fs::read_to_string(dir.join("out/curve.csv")).unwrap();
    for l in text.lines().skip(1) {
        for v in l.split(',') {
            let x: f64 = v.parse().unwrap();
            assert!(x.is_finite() && x.abs() < 1e30, "{l}");
        }
    }
}

#[test]
fn rerun_into_a_run_directory_needs_overwrite_which_removes_stale_frames() {
    let dir = tmp("overwrite");
    let case = case_file(&dir, SHORT, "mass_scaling = 400.0", "vtu_every = 500");
    let o = ldpm().arg("run").arg(&case).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.join("out");
    let stale = out.join("vtu").join("stale_9999.vtu");
    std::fs::write(&stale, "old").unwrap();
    let mine = out.join("notes.txt");
    std::fs::write(&mine, "the user's").unwrap();
    // Again without --overwrite: refused, naming the files and the way out; nothing touched.
    let o = ldpm().arg("run").arg(&case).output().unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    for want in [
        "holds the files of another run",
        "summary.json",
        "--overwrite",
    ] {
        assert!(err.contains(want), "missing {want:?} in {err}");
    }
    assert!(stale.exists());
    // With --overwrite: the old run's files go (stale frame included), the user's file stays.
    let o = ldpm()
        .arg("run")
        .arg(&case)
        .arg("--overwrite")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!stale.exists());
    assert!(mine.exists());
    assert_eq!(summary(&dir)["status"], "completed");
    // An output path that is a file.
    let file_dir = dir.join("file");
    std::fs::write(&file_dir, "x").unwrap();
    let text = std::fs::read_to_string(&case)
        .unwrap()
        .replace(&out.display().to_string(), &file_dir.display().to_string());
    std::fs::write(&case, text).unwrap();
    let o = ldpm().arg("run").arg(&case).output().unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("must be a directory"), "{err}");
}

#[test]
fn stop_request_ends_the_run_as_interrupted_with_its_files() {
    let dir = tmp("stop");
    let case = case_file(&dir, SHORT, "mass_scaling = 400.0", "");
    let text = std::fs::read_to_string(&case).unwrap();
    let parsed = Case::from_toml(&text, &case).unwrap();
    let control = RunControl {
        overwrite: false,
        stop: Some(Arc::new(AtomicBool::new(true))),
        ..RunControl::default()
    };
    let out = run_case_controlled(&parsed, &text, &case, None, &control).unwrap();
    assert_eq!(out.summary.status, "interrupted");
    assert!(out.summary.steps <= 2, "{}", out.summary.steps);
    assert_eq!(summary(&dir)["status"], "interrupted");
    assert!(summary(&dir)["warnings"][0]
        .as_str()
        .unwrap()
        .contains("interrupted"));
    assert!(dir.join("out/curve.csv").exists());
}

/// Starts a long run in the background and waits until its streamed curve has rows.
#[cfg(unix)]
fn start_long_run(dir: &Path) -> std::process::Child {
    let case = case_file(
        dir,
        "velocity = 0.5\nramp_time = 0.001\nend_time = 10.0",
        "mass_scaling = 400.0",
        "",
    );
    let child = ldpm().arg("run").arg(&case).spawn().unwrap();
    let t0 = Instant::now();
    while curve_rows(dir) < 2 {
        assert!(t0.elapsed() < Duration::from_secs(120), "no rows streamed");
        std::thread::sleep(Duration::from_millis(200));
    }
    child
}

#[cfg(unix)]
fn signal(child: &std::process::Child, sig: &str) {
    // The shell's builtin `kill` (no procps needed on the CI machine).
    let ok = Command::new("sh")
        .arg("-c")
        .arg(format!("kill {sig} {}", child.id()))
        .status()
        .unwrap();
    assert!(ok.success());
}

#[cfg(unix)]
#[test]
fn sigint_and_sigterm_stop_the_run_with_status_interrupted() {
    for sig in ["-INT", "-TERM"] {
        let dir = tmp(&format!("sig{sig}"));
        let mut child = start_long_run(&dir);
        signal(&child, sig);
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(130), "{sig}");
        let s = summary(&dir);
        assert_eq!(s["status"], "interrupted", "{sig}: {s}");
        let rows = curve_rows(&dir);
        assert!(rows >= 2, "{sig}: {rows} rows");
        // The run stopped early: far from the 10 s end.
        let text = std::fs::read_to_string(dir.join("out/curve.csv")).unwrap();
        let last = text.lines().last().unwrap();
        let t: f64 = last.split(',').next().unwrap().parse().unwrap();
        assert!(t < 5.0, "{sig}: last row at t = {t}");
    }
}

#[cfg(unix)]
#[test]
fn sigkill_leaves_the_streamed_curve_and_a_running_summary() {
    let dir = tmp("kill");
    let mut child = start_long_run(&dir);
    signal(&child, "-KILL");
    let _ = child.wait();
    assert_eq!(summary(&dir)["status"], "running");
    assert!(curve_rows(&dir) >= 2);
}

/// Files of `dir/out` (relative paths, sorted) with their bytes; `summary.json` without its
/// `wall_seconds`.
#[cfg(unix)]
fn outputs(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let out = dir.join("out");
    let mut files = Vec::new();
    let mut stack = vec![out.clone()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            let name = p.strip_prefix(&out).unwrap().display().to_string();
            let mut bytes = std::fs::read(&p).unwrap();
            if name == "summary.json" {
                let mut v: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
                v.as_object_mut().unwrap().remove("wall_seconds");
                bytes = v.to_string().into_bytes();
            }
            files.push((name, bytes));
        }
    }
    files.sort();
    files
}

/// Runs `case(dir)` to its end in one directory, and in another with checkpoints, killed with
/// SIGKILL after its first checkpoint and resumed: every file must be byte-identical.
#[cfg(unix)]
fn kill_and_resume_matches(name: &str, case: impl Fn(&Path) -> PathBuf) {
    kill_and_resume_matches_with(name, case, |_| true);
}

/// [`kill_and_resume_matches`], killing the run once its checkpoint is one that `ready`
/// accepts (e.g. one taken in a given phase), which the resumed checkpoint must then be.
#[cfg(unix)]
fn kill_and_resume_matches_with(
    name: &str,
    case: impl Fn(&Path) -> PathBuf,
    ready: impl Fn(&str) -> bool,
) {
    let reference = tmp(&format!("{name}-ref"));
    let path = case(&reference);
    let o = ldpm().arg("run").arg(&path).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let dir = tmp(name);
    let path = case(&dir);
    let mut child = ldpm()
        .arg("run")
        .arg(&path)
        .args(["--checkpoint-every", "0.2"])
        .spawn()
        .unwrap();
    let ck = dir.join("out/checkpoint.json");
    let t0 = Instant::now();
    // Wait for a checkpoint that `ready` accepts (or the end of the run).
    while child.try_wait().unwrap().is_none() {
        if std::fs::read_to_string(&ck).is_ok_and(|t| ready(&t)) {
            break;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "no suitable checkpoint written"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    signal(&child, "-KILL");
    let killed = child.wait().unwrap();
    if killed.success() {
        // The run finished before the kill: it must still match, but say so.
        eprintln!("note: the run ended before SIGKILL; nothing was resumed");
    } else {
        assert_eq!(summary(&dir)["status"], "running");
        assert!(ready(&std::fs::read_to_string(&ck).unwrap()));
        let o = ldpm()
            .arg("run")
            .arg(&path)
            .arg("--resume")
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    assert!(!ck.exists(), "a completed run leaves no checkpoint");
    let (a, b) = (outputs(&reference), outputs(&dir));
    let names = |v: &[(String, Vec<u8>)]| v.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(names(&a), names(&b));
    for ((name, x), (_, y)) in a.iter().zip(&b) {
        assert!(x == y, "{name} differs after the resume");
    }
}

#[cfg(unix)]
#[test]
fn sigkill_then_resume_gives_the_files_of_the_uninterrupted_run() {
    let test = "velocity = 2.0\nramp_time = 0.001\nend_time = 0.03";
    kill_and_resume_matches("resume", |dir| {
        case_file(dir, test, "mass_scaling = 400.0", "")
    });
}

/// A three-point-bending case of a 60×60×30 mm notched core (notch 8 mm wide, 20 mm deep) on
/// the study's arms, in `dir/case.toml`, output in `dir/out`.
fn bending_case(dir: &Path) -> PathBuf {
    kind_case(
        dir,
        "notched-prism",
        "[60.0, 60.0, 30.0, 8.0, 20.0]",
        "kind = \"three-point-bending\"\nvelocity = 200.0\nramp_time = 0.0002\nend_time = 0.004",
        "mass_scaling = 100.0",
        "",
    )
}

#[cfg(unix)]
#[test]
fn a_bending_run_resumes_with_its_cmod_column() {
    kill_and_resume_matches("resume-bending", bending_case);
    // The resumed curve keeps the CMOD of every row.
    let text = std::fs::read_to_string(tmp_path("resume-bending").join("out/curve.csv")).unwrap();
    let mut lines = text.lines();
    assert!(lines.next().unwrap().ends_with(",cmod"));
    let mut n = 0;
    for l in lines {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(v.len(), 11, "{l}");
        assert!(v[10].is_finite(), "{l}");
        n += 1;
    }
    assert!(n > 10, "{n} rows");
}

#[cfg(unix)]
#[test]
fn a_run_with_vtu_frames_resumes_its_series() {
    // Frames every 100 curve rows: the resumed series keeps the frames before the checkpoint,
    // numbers on and rewrites those the killed run wrote after it.
    kill_and_resume_matches("resume-vtu", |dir| {
        kind_case(
            dir,
            "prism",
            "[30.0, 30.0, 60.0]",
            "kind = \"direct-tension\"\nvelocity = 2.0\nramp_time = 0.001\nend_time = 0.03",
            "mass_scaling = 400.0",
            "vtu_every = 100",
        )
    });
    assert!(tmp_path("resume-vtu")
        .join("out/vtu/frame-00009.vtu")
        .exists());
}

#[cfg(unix)]
#[test]
fn hydrostatic_and_uniaxial_strain_runs_resume() {
    kill_and_resume_matches("resume-hydrostatic", |dir| {
        kind_case(
            dir,
            "prism",
            "[40.0, 40.0, 40.0]",
            "kind = \"hydrostatic\"\nconfinement = 20.0\nend_time = 0.004",
            "mass_scaling = 100.0",
            "",
        )
    });
    kill_and_resume_matches("resume-uniaxial-strain", |dir| {
        kind_case(
            dir,
            "cylinder",
            "[40.0, 50.0]",
            "kind = \"uniaxial-strain\"\nvelocity = 20.0\nend_time = 0.004",
            "mass_scaling = 100.0",
            "vtu_every = 100",
        )
    });
}

#[cfg(unix)]
#[test]
fn a_triaxial_run_resumes_in_either_phase() {
    let triaxial = |confinement_time: &str, end_time: &str| {
        let test = format!(
            "kind = \"triaxial\"\nconfinement = 5.0\nconfinement_time = {confinement_time}\n\
             hold_time = 0.00001\nvelocity = 20.0\nramp_time = 0.0002\nend_time = {end_time}"
        );
        move |dir: &Path| {
            kind_case(
                dir,
                "cylinder",
                "[40.0, 50.0]",
                &test,
                "mass_scaling = 100.0",
                "",
            )
        }
    };
    // A short confinement phase: killed after a checkpoint of the axial phase, whose resume
    // skips the confinement and takes what it needs of it from the checkpoint.
    kill_and_resume_matches_with("resume-triaxial-2", triaxial("0.00005", "0.004"), |ck| {
        ck.contains("triaxial_phase2")
    });
    // A long one: killed after a checkpoint of the confinement phase.
    kill_and_resume_matches_with("resume-triaxial-1", triaxial("0.004", "0.0005"), |ck| {
        !ck.contains("triaxial_phase2")
    });
}

#[cfg(unix)]
#[test]
fn a_free_vibration_run_resumes_from_the_rows_in_its_checkpoint() {
    kill_and_resume_matches("resume-vibration", |dir| {
        kind_case(
            dir,
            "prism",
            "[30.0, 30.0, 60.0]",
            "kind = \"free-vibration\"\nforce = 100.0\nramp_time = 0.001\n\
             release_time = 0.00104\nend_time = 0.004",
            // s = 4: the run's clock is scaled by 2 and so are the frame times.
            "mass_scaling = 4.0",
            "vtu_every = 200",
        )
    });
}

#[cfg(unix)]
#[test]
fn a_quasi_static_run_resumes_with_its_frames() {
    // Direct tension past the peak in load steps, a VTU frame every 5 steps.
    kill_and_resume_matches("resume-quasi-static", |dir| {
        kind_case(
            dir,
            "prism",
            "[30.0, 30.0, 60.0]",
            "kind = \"direct-tension\"\nend_strain = 0.0003",
            "kind = \"quasi-static\"\nincrement = 0.000005",
            "vtu_every = 5",
        )
    });
}

#[test]
fn resume_is_refused_where_the_run_cannot_continue() {
    let dir = tmp("resume-refused");
    let case = case_file(&dir, SHORT, "mass_scaling = 400.0", "");
    let o = ldpm()
        .arg("run")
        .arg(&case)
        .arg("--resume")
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no checkpoint to continue from"), "{err}");
    let case = case_file(&dir, SHORT, "mass_scaling = 400.0", "");
    let o = ldpm()
        .arg("run")
        .arg(&case)
        .args(["--checkpoint-every", "nan"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("checkpoint_every"), "{err}");
}
