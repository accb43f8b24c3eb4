//! Refusals of nonsense inputs (issue 14): every one is a one-line `error: …` with a non-zero
//! status that names what is wrong in the user's terms, quickly and without a panic.
#![cfg(feature = "cli")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn ldpm() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ldpm"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ldpm-refusals-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts a refusal: failure status (not a panic's 101), one `error:` line; returns it.
fn refused(o: &Output, what: &str) -> String {
    let e = stderr(o);
    assert!(!o.status.success(), "{what} succeeded: {e}");
    assert_ne!(o.status.code(), Some(101), "{what} panicked: {e}");
    assert!(!e.contains("panicked"), "{what}: {e}");
    assert!(e.starts_with("error: "), "{what}: {e}");
    assert_eq!(e.trim_end().lines().count(), 1, "{what}: {e}");
    e
}

fn generate(args: &[&str], out: &Path) -> Output {
    ldpm()
        .arg("generate")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

/// A small prism mesostructure (`ldpm generate`, d0 = 4 mm) in `dir` with prefix `ldpm`.
fn small_mesostructure(dir: &Path, shape: &str, size: &str, d0: &str, da: &str) {
    let o = generate(
        &["--shape", shape, "--size", size, "--d0", d0, "--da", da],
        dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

/// Writes a case file running an imported mesostructure `wb` (dir/prefix) for a few steps.
fn import_case(dir: &Path, specimen: &str) -> PathBuf {
    let text = format!(
        r#"[specimen]
{specimen}

[material]
preset = "benchmark-2026"

[test]
kind = "unconfined-compression"
velocity = 2.0
ramp_time = 0.0001
end_time = 0.0002

[solver]
mass_scaling = 400.0

[output]
dir = "{}"
"#,
        dir.join("out").display()
    );
    let p = dir.join("case.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// Writes `dir/case.toml`: a generated specimen (`specimen` lines), the mix `mix` lines with
/// the benchmark's cement and w/c, the benchmark-2026 material, `test` lines, output in
/// `dir/out`; returns its path.
fn generated_case(dir: &Path, specimen: &str, mix: &str, test: &str) -> PathBuf {
    let text = format!(
        "[specimen]\n{specimen}\n\n[mix]\n{mix}\ncement = 375.0\nwater_cement = 0.4\n\n\
         [material]\npreset = \"benchmark-2026\"\n\n[test]\n{test}\n\n[output]\ndir = \"{}\"\n",
        dir.join("out").display()
    );
    let case = dir.join("case.toml");
    std::fs::write(&case, text).unwrap();
    case
}

fn run(case: &Path) -> Output {
    ldpm().arg("run").arg(case).output().unwrap()
}

// ------------------------------------------------------------------ 1. no particles

#[test]
fn generate_refuses_a_specimen_in_metres_with_no_particles() {
    let out = tmp("metres");
    let o = generate(&["--size", "0.1,0.1,0.2"], &out);
    let e = refused(&o, "--size 0.1,0.1,0.2");
    assert!(e.contains("no particle"), "{e}");
    assert!(e.contains("0.1 × 0.1 × 0.2"), "{e}");
    assert!(e.contains("d0 = 6"), "{e}");
    assert!(e.contains("mm"), "{e}");
    assert!(!out.join("summary.json").exists());
}

#[test]
fn run_refuses_a_mix_too_coarse_for_the_specimen() {
    // d0 = 30, da = 40 in a 50 mm cube: the mix calls for less aggregate than one particle.
    let dir = tmp("coarse");
    let case = generated_case(
        &dir,
        "shape = \"prism\"\nsize = [50.0, 50.0, 50.0]",
        "d0 = 30.0\nda = 40.0",
        "kind = \"unconfined-compression\"\nend_time = 0.0002",
    );
    let e = refused(&run(&case), "d0 = 30 in a 50 mm cube");
    assert!(e.contains("no particle"), "{e}");
    assert!(e.contains("d0 = 30") && e.contains("da = 40"), "{e}");
    assert!(e.contains("50 × 50 × 50"), "{e}");
}

#[test]
fn generate_warns_below_five_particles_across() {
    let out = tmp("coarse-warning");
    // 18 mm / d0 = 4 mm = 4.5 particles across the smallest dimension.
    let o = generate(&["--size", "18,30,30", "--d0", "4", "--da", "8"], &out);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.starts_with("warning: "), "{e}");
    assert!(e.contains("4.5 particles of d0 = 4 mm"), "{e}");
    // 5 across or more: no warning.
    let o = generate(&["--size", "20,30,30", "--d0", "4", "--da", "8"], &out);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stderr.is_empty(), "{}", stderr(&o));
}

#[test]
fn run_warns_below_five_particles_across() {
    // A 24 mm cube of d0 = 6 mm holds 4 particles across.
    let dir = tmp("run-coarse-warning");
    let text = format!(
        r#"[specimen]
shape = "prism"
size = [24.0, 24.0, 24.0]

[mix]
d0 = 6.0
da = 12.0
cement = 375.0
water_cement = 0.4
skip_unplaced = true

[material]
preset = "benchmark-2026"

[test]
kind = "unconfined-compression"
velocity = 2.0
ramp_time = 0.0001
end_time = 0.0002

[solver]
mass_scaling = 400.0

[output]
dir = "{}"
"#,
        dir.join("out").display()
    );
    let case = dir.join("case.toml");
    std::fs::write(&case, text).unwrap();
    let o = run(&case);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("warning: the specimen (24 × 24 × 24 mm) holds only 4.0 particles"),
        "{e}"
    );
}

// ------------------------------------------------------------------ 2. no panic on tiny sizes

#[test]
fn generate_refuses_underflowing_and_negative_sizes_without_panicking() {
    let out = tmp("tiny");
    for size in ["1e-200,1e-200,1e-200", "inf,50,50", "1e300,50,50"] {
        let e = refused(&generate(&["--size", size], &out), size);
        assert!(e.contains("LX"), "{size}: {e}");
        assert!(
            size.starts_with("inf") || e.contains("sizes are in mm"),
            "{size}: {e}"
        );
    }
    // A negative size reaches the size check (not clap's "unexpected argument '-5'").
    let e = refused(&generate(&["--size", "-50,50,50"], &out), "-50,50,50");
    assert!(e.contains("LX = -50") && e.contains("> 0"), "{e}");
}

// ------------------------------------------------------------------ 3. narrow notches

#[test]
fn notches_narrower_than_d0_over_6_are_refused_quickly() {
    let out = tmp("notch");
    for b in ["0.5", "0.01"] {
        let size = format!("60,60,60,{b},20");
        let t0 = Instant::now();
        let o = generate(&["--shape", "notched-prism", "--size", &size], &out);
        let e = refused(&o, &size);
        assert!(
            t0.elapsed() < Duration::from_secs(20),
            "{size}: {:?}",
            t0.elapsed()
        );
        assert!(e.contains(&format!("b = {b}")), "{e}");
        assert!(e.contains("d0/6"), "{e}");
    }
}

#[test]
fn a_bending_span_inside_the_core_is_refused_with_the_key() {
    // The supports sit on the elastic arms: a span not longer than the core cannot be built.
    let dir = tmp("span");
    let case = generated_case(
        &dir,
        "shape = \"notched-prism\"\nsize = [60.0, 30.0, 30.0, 3.0, 10.0]",
        "d0 = 6.0\nda = 12.0",
        "kind = \"three-point-bending\"\nspan = 50.0\nend_time = 0.0001",
    );
    let e = refused(&run(&case), "span 50 on a 60 mm core");
    assert!(e.contains("span") && e.contains("50"), "{e}");
    assert!(e.contains("60"), "{e}");
}

// ------------------------------------------------------------------ 4., 6. imported meshes

/// The tet rows of a Workbench tets file and its header lines.
fn tets_of(path: &Path) -> (Vec<String>, Vec<[u32; 4]>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut header = Vec::new();
    let mut tets = Vec::new();
    for l in text.lines() {
        let t: Vec<u32> = l
            .split_whitespace()
            .filter_map(|s| s.parse().ok())
            .collect();
        if t.len() == 4 && !l.starts_with("//") {
            tets.push([t[0], t[1], t[2], t[3]]);
        } else {
            header.push(l.to_string());
        }
    }
    (header, tets)
}

fn write_tets(path: &Path, header: &[String], tets: &[[u32; 4]]) {
    let mut s = header.join("\n");
    s.push('\n');
    for t in tets {
        s.push_str(&format!("{} {} {} {}\n", t[0], t[1], t[2], t[3]));
    }
    std::fs::write(path, s).unwrap();
}

fn tessellate(dir: &Path, tets: &Path) -> Output {
    ldpm()
        .args(["workbench", "tessellate", "--particles"])
        .arg(dir.join("ldpm-data-particles.dat"))
        .arg("--tets")
        .arg(tets)
        .args(["--d0", "4", "--out"])
        .arg(dir.join("re"))
        .output()
        .unwrap()
}

fn sorted(t: &[u32]) -> Vec<u32> {
    let mut v = t.to_vec();
    v.sort_unstable();
    v
}

#[test]
fn workbench_tessellate_refuses_broken_tet_files() {
    let dir = tmp("broken-tets");
    small_mesostructure(&dir, "prism", "24,24,24", "4", "8");
    let (header, tets) = tets_of(&dir.join("ldpm-data-tets.dat"));
    // The original passes.
    let o = tessellate(&dir, &dir.join("ldpm-data-tets.dat"));
    assert!(o.status.success(), "{}", stderr(&o));
    // Faces: which tets hold each face.
    let mut faces: std::collections::BTreeMap<Vec<u32>, Vec<usize>> = Default::default();
    for (t, v) in tets.iter().enumerate() {
        for skip in 0..4 {
            let f: Vec<u32> = (0..4).filter(|&k| k != skip).map(|k| v[k]).collect();
            faces.entry(sorted(&f)).or_default().push(t);
        }
    }
    let interior = |t: usize| {
        let v = tets[t];
        (0..4).all(|skip| {
            let f: Vec<u32> = (0..4).filter(|&k| k != skip).map(|k| v[k]).collect();
            faces[&sorted(&f)].len() == 2
        })
    };
    let hole = (0..tets.len()).find(|&t| interior(t)).unwrap();
    let p = dir.join("bad-tets.dat");

    // Empty.
    write_tets(&p, &header, &[]);
    let e = refused(&tessellate(&dir, &p), "empty tets");
    assert!(e.contains("holds no tets"), "{e}");

    // A duplicated tet.
    let mut dup = tets.clone();
    dup.push([tets[3][1], tets[3][0], tets[3][2], tets[3][3]]);
    write_tets(&p, &header, &dup);
    let e = refused(&tessellate(&dir, &p), "duplicated tet");
    assert!(
        e.contains(&format!("tets 3 and {} are the same tet", tets.len())),
        "{e}"
    );

    // A missing interior tet: a hole.
    let mut holed = tets.clone();
    holed.remove(hole);
    write_tets(&p, &header, &holed);
    let e = refused(&tessellate(&dir, &p), "missing tet");
    assert!(e.contains("hole"), "{e}");

    // An overlapping tet: a third tet on an interior face (apex: a node of neither tet).
    let (face, owners) = faces.iter().find(|(_, o)| o.len() == 2).unwrap();
    let used: Vec<u32> = owners.iter().flat_map(|&t| tets[t]).collect();
    let apex = tets
        .iter()
        .flatten()
        .copied()
        .find(|n| !used.contains(n))
        .unwrap();
    let mut tangled = tets.clone();
    tangled.push([face[0], face[1], face[2], apex]);
    write_tets(&p, &header, &tangled);
    let e = refused(&tessellate(&dir, &p), "overlapping tet");
    assert!(e.contains("tangled") && e.contains("overlap"), "{e}");
    assert!(
        e.contains(&tets.len().to_string()),
        "names the added tet: {e}"
    );
}

#[test]
fn run_refuses_an_empty_tets_file_and_a_wrong_d0_in_the_users_terms() {
    let dir = tmp("import-d0");
    small_mesostructure(&dir, "prism", "24,24,24", "4", "8");
    let wb = dir.join("ldpm");
    let spec = |d0: f64| {
        format!(
            "shape = \"prism\"\nsize = [24.0, 24.0, 24.0]\nworkbench = \"{}\"\nd0 = {d0:?}",
            wb.display()
        )
    };
    // The right d0 runs.
    let o = run(&import_case(&dir, &spec(4.0)));
    assert!(o.status.success(), "{}", stderr(&o));
    // d0 = 30 mm for a mesostructure of 4 mm particles.
    let case = import_case(&dir, &spec(30.0));
    let e = refused(&run(&case), "d0 = 30");
    assert!(!e.contains("masses.lumped"), "{e}");
    assert!(e.contains(&format!("{}:5:", case.display())), "{e}");
    assert!(
        e.contains("specimen.d0 = 30") && e.contains("smallest particle"),
        "{e}"
    );
    // An empty tets file.
    let tets = dir.join("ldpm-data-tets.dat");
    let (header, _) = tets_of(&tets);
    write_tets(&tets, &header, &[]);
    let e = refused(&run(&import_case(&dir, &spec(4.0))), "empty tets");
    assert!(!e.contains("masses.lumped"), "{e}");
    assert!(e.contains("ldpm-data-tets.dat holds no tets"), "{e}");
}

// ------------------------------------------------------------------ 5. shape on import

#[test]
fn import_checks_the_declared_shape_not_only_the_box() {
    // ldpm's own cylinder is accepted as the cylinder it is.
    let cyl = tmp("import-cylinder");
    small_mesostructure(&cyl, "cylinder", "50,50", "6", "12");
    let spec = |dir: &Path, shape: &str, size: &str| {
        format!(
            "shape = \"{shape}\"\nsize = {size}\nworkbench = \"{}\"\nd0 = 6.0",
            dir.join("ldpm").display()
        )
    };
    let o = run(&import_case(&cyl, &spec(&cyl, "cylinder", "[50.0, 50.0]")));
    assert!(o.status.success(), "{}", stderr(&o));
    // A cube declared as a cylinder of the same box is refused (its stress would be ×4/π).
    let cube = tmp("import-cube");
    small_mesostructure(&cube, "prism", "50,50,50", "6", "12");
    let case = import_case(&cube, &spec(&cube, "cylinder", "[50.0, 50.0]"));
    let e = refused(&run(&case), "cube as cylinder");
    assert!(e.contains(&format!("{}:3:", case.display())), "{e}");
    assert!(e.contains("Σ|V_tet| = 125000"), "{e}");
    assert!(e.contains("specimen.shape"), "{e}");
    // And a cylinder declared as a prism of its box.
    let case = import_case(&cyl, &spec(&cyl, "prism", "[50.0, 50.0, 50.0]"));
    refused(&run(&case), "cylinder as prism");
}

// ------------------------------------------------------------------ 7. mesh specimens

/// An ASCII STL of the box [0, a] × [0, a] × [0, h], outward normals.
fn box_stl(path: &Path, a: f64, h: f64) {
    let v = |i: usize| {
        [
            if i & 1 != 0 { a } else { 0.0 },
            if i & 2 != 0 { a } else { 0.0 },
            if i & 4 != 0 { h } else { 0.0 },
        ]
    };
    // Quads (counter-clockwise seen from outside), two triangles each.
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let mut s = String::from("solid box\n");
    for q in quads {
        for tri in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
            s.push_str("facet normal 0 0 0\nouter loop\n");
            for i in tri {
                let p = v(i);
                s.push_str(&format!("vertex {} {} {}\n", p[0], p[1], p[2]));
            }
            s.push_str("endloop\nendfacet\n");
        }
    }
    s.push_str("endsolid box\n");
    std::fs::write(path, s).unwrap();
}

#[test]
fn a_mesh_specimen_runs_with_the_area_of_its_platen_faces() {
    let dir = tmp("mesh-run");
    let stl = dir.join("box.stl");
    box_stl(&stl, 24.0, 30.0);
    let text = format!(
        r#"[specimen]
shape = "mesh"
mesh = "{}"

[mix]
d0 = 4.0
da = 8.0
cement = 375.0
water_cement = 0.4

[material]
preset = "benchmark-2026"

[test]
kind = "unconfined-compression"
velocity = 2.0
ramp_time = 0.0001
end_time = 0.0002

[solver]
mass_scaling = 400.0

[output]
dir = "{}"
"#,
        stl.display(),
        dir.join("out").display()
    );
    let case = dir.join("case.toml");
    std::fs::write(&case, &text).unwrap();
    let o = run(&case);
    assert!(o.status.success(), "{}", stderr(&o));
    // The same box as a prism gives the same stress for the same force: compare the
    // stress/force ratio of the last curve row with 1/(24·24).
    let csv = std::fs::read_to_string(dir.join("out/curve.csv")).unwrap();
    let last: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|s| s.parse().unwrap())
        .collect();
    let (force, stress) = (last[2], last[4]);
    assert!(force.abs() > 0.0, "{csv}");
    assert!(
        ((stress / force) * 576.0 - 1.0).abs() < 1e-9,
        "{stress} / {force}"
    );
}

// ------------------------------------------------------------------ 9. other inputs

#[test]
fn output_directories_that_are_files_are_refused() {
    let dir = tmp("out-file");
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let e = refused(
        &generate(&["--size", "20,20,20", "--d0", "4", "--da", "8"], &file),
        "generate --out FILE",
    );
    assert!(
        e.contains("--out") && e.contains("must be a directory"),
        "{e}"
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");
}

// ------------------------------------------------------------------ 10. single-tet --out

#[test]
fn single_tet_refuses_to_overwrite_its_inputs() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let dir = tmp("single-tet-out");
    let particles = dir.join("p.dat");
    let params = dir.join("params.json");
    std::fs::copy(
        data.join("single_tet/regular/geometry/LDPM_debugRegTet-data-particles.dat"),
        &particles,
    )
    .unwrap();
    std::fs::copy(data.join("params/single_tet.jax.json"), &params).unwrap();
    let before = std::fs::read(&params).unwrap();
    for (out, flag) in [
        (params.clone(), "--params"),
        (dir.join(".").join("p.dat"), "--particles"),
    ] {
        let o = ldpm()
            .args(["single-tet", "--case", "1", "--particles"])
            .arg(&particles)
            .arg("--params")
            .arg(&params)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let e = refused(&o, &format!("--out {}", out.display()));
        assert!(e.contains("--out") && e.contains(flag), "{e}");
    }
    assert_eq!(std::fs::read(&params).unwrap(), before);
}

// ------------------------------------------------------------------ 8. the user guide

fn user_guide() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/user-guide.md"))
        .unwrap()
}

/// The fenced code blocks of `lang` in the user guide.
fn guide_blocks(lang: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut current: Option<String> = None;
    for l in user_guide().lines() {
        match (&mut current, l.trim_start().strip_prefix("```")) {
            (None, Some(tag)) if tag.trim() == lang => current = Some(String::new()),
            (Some(_), Some(_)) => out.extend(current.take()),
            (Some(b), None) => {
                b.push_str(l);
                b.push('\n');
            }
            _ => {}
        }
    }
    out
}

#[test]
fn user_guide_case_files_parse_and_run() {
    use ldpm::lab::case::Case;
    let blocks = guide_blocks("toml");
    assert!(!blocks.is_empty(), "no toml example in the user guide");
    for (k, text) in blocks.iter().enumerate() {
        let path = PathBuf::from(format!("docs/user-guide.md (toml example {k})"));
        let mut case = Case::from_toml(text, &path).unwrap_or_else(|e| panic!("example {k}: {e}"));
        // Run it as written, but only over its first 0.2 ms, into a temporary directory.
        case.output.dir = tmp(&format!("guide-{k}"));
        case.test.ramp_time = Some(1e-4);
        case.test.end_time = Some(2e-4);
        let out = ldpm::lab::run::run_case(&case, text, &path)
            .unwrap_or_else(|e| panic!("example {k}: {e}"));
        assert!(out.summary_json.is_file(), "example {k}");
    }
}

#[test]
fn user_guide_command_lines_use_existing_options() {
    let blocks = guide_blocks("sh");
    assert!(blocks.len() >= 4, "{} sh examples", blocks.len());
    for block in blocks {
        let words: Vec<&str> = block
            .split_whitespace()
            .map(|w| w.trim_matches(|c| c == '[' || c == ']'))
            .collect();
        assert_eq!(words.first(), Some(&"ldpm"), "{block}");
        // The subcommand words (up to the first option or argument in capitals).
        let sub: Vec<&str> = words[1..]
            .iter()
            .take_while(|w| {
                !w.starts_with('-') && w.chars().all(|c| c.is_ascii_lowercase() || c == '-')
            })
            .copied()
            .collect();
        let o = ldpm().args(&sub).arg("--help").output().unwrap();
        assert!(o.status.success(), "{sub:?}: {}", stderr(&o));
        let help = String::from_utf8_lossy(&o.stdout);
        for w in words.iter().filter(|w| w.starts_with("--")) {
            let flag = w.split(['=', '|']).next().unwrap();
            assert!(
                help.contains(&format!("{flag} ")) || help.contains(&format!("{flag}\n")),
                "`ldpm {}` has no option {flag} (user guide: {block})",
                sub.join(" ")
            );
        }
    }
}
