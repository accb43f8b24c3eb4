//! Issue 14, item 5, end to end: a free-vibration run whose spectral peak sits at the top of the
//! searched band is refused (the peak is the flank of a mode above the band), naming
//! `test.max_frequency` and its line; the case warnings of a real case file.

use std::path::Path;

use ldpm::lab::case::Case;
use ldpm::lab::run::run_case;
use ldpm::lab::warnings::case_warnings;

fn cantilever(max_frequency: f64, dir: &Path) -> String {
    format!(
        r#"[specimen]
shape = "prism"
size = [30.0, 30.0, 60.0]

[mix]
d0 = 6.0
da = 12.0
cement = 375.0
water_cement = 0.4
seed = 3

[material]
preset = "benchmark-2026"

[test]
kind = "free-vibration"
force = 5.0
ramp_time = 0.0004
release_time = 0.00041
end_time = 0.0024
sample_interval = 2e-6
min_frequency = 1000.0
max_frequency = {max_frequency}

[solver]
mass_scaling = 4.0

[output]
dir = "{}"
"#,
        dir.display().to_string().replace('\\', "/")
    )
}

#[test]
fn a_peak_at_the_top_of_the_band_is_not_reported_as_the_first_frequency() {
    // The 30×30×60 mm cantilever's first mode lies near 5 kHz (the Euler–Bernoulli bound with
    // the affine modulus is 6.5 kHz; tests/lab.rs finds it between half that and the bound).
    // Searched in [1000, 3000] Hz, with bins of 1/(2 ms) = 500 Hz, the largest amplitude in the
    // band is the mode's flank at 3000 Hz: refused.
    let dir = std::env::temp_dir().join(format!("ldpm-warn-fv-{}", std::process::id()));
    let text = cantilever(3000.0, &dir);
    let case = Case::from_toml(&text, Path::new("fv.toml")).unwrap();
    let e = run_case(&case, &text, Path::new("fv.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("fv.toml:23: test.max_frequency = 3000"),
        "{e}"
    );
    assert!(e.contains("max_frequency"), "{e}");
    assert!(e.contains("upper edge"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_benchmark_case_files_have_no_warnings() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/benchmark2026");
    for f in [
        "uc-sliding.toml",
        "uc-bonded.toml",
        "uniaxial-strain.toml",
        "vibration.toml",
        "dogbone.toml",
    ] {
        let path = dir.join(f);
        let text = std::fs::read_to_string(&path).unwrap();
        let case = Case::from_toml(&text, &path).unwrap();
        let w = case_warnings(&case, &text);
        assert!(w.is_empty(), "{f}: {w:?}");
    }
    // A pulled dogbone with a `platens` key (which tension does not read) is flagged at its line.
    let path = dir.join("dogbone.toml");
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "kind = \"direct-tension\"\n",
        "kind = \"direct-tension\"\nplatens = \"sliding\"\n",
    );
    let line = text.lines().position(|l| l.starts_with("platens")).unwrap() + 1;
    let case = Case::from_toml(&text, &path).unwrap();
    let w = case_warnings(&case, &text);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].starts_with(&format!("test.platens (line {line})")),
        "{w:?}"
    );
}

#[test]
fn vtu_output_above_two_gigabytes_is_warned_before_the_run() {
    use ldpm::io::vtu::VtuEncoding;
    use ldpm::lab::estimate::{estimate_run, vtu_frame_bytes};
    use ldpm::lab::run::DEFAULT_CASE;
    use ldpm::lab::warnings::{output_size_warning, MAX_OUTPUT_BYTES};
    let path = Path::new("job.toml");
    let check = |text: &str| {
        let case = Case::from_toml(text, path).unwrap();
        let est = estimate_run(&case, text, path).unwrap();
        (output_size_warning(&case, text, &est), est)
    };
    // The default job: 52 frames (1000/20 + 2) of the ~13 000-facet cube, compressed: tens of
    // MB, no warning.
    let (w, est) = check(DEFAULT_CASE);
    assert!(w.is_none(), "{w:?}");
    assert_eq!(est.vtu_frames, 52.0);
    let total = est.vtu_bytes.unwrap();
    assert!(total > 10e6 && total < 200e6, "{total}");
    // The frame size is the facet and node counts' values in the encoding.
    let m = est.mesh.unwrap();
    let frame = |e| vtu_frame_bytes(m.nodes(), m.facets, 3, e);
    assert_eq!(total, 52.0 * frame(VtuEncoding::Compressed));
    assert!(frame(VtuEncoding::Ascii) > 1.5 * frame(VtuEncoding::Binary));
    assert!(frame(VtuEncoding::Binary) > 2.0 * frame(VtuEncoding::Compressed));
    // A frame every row: about 1000 frames, past 2 GB in ASCII (and in compressed binary on a
    // larger specimen), named with its line.
    let every_row = DEFAULT_CASE.replace("vtu_every = 20", "vtu_every = 1");
    let line = every_row
        .lines()
        .position(|l| l.starts_with("vtu_every"))
        .unwrap()
        + 1;
    let ascii = every_row.replace("vtu_every = 1", "vtu_every = 1\nvtu_encoding = \"ascii\"");
    let (w, est) = check(&ascii);
    assert!(est.vtu_bytes.unwrap() > MAX_OUTPUT_BYTES);
    let w = w.expect("a warning for 1000 ASCII frames");
    assert!(
        w.starts_with(&format!(
            "output.vtu_every = 1 (line {line}) writes about 1002 VTU frames"
        )),
        "{w}"
    );
    assert!(w.contains("(ascii encoding)"), "{w}");
    assert!(w.contains("vtu_encoding = \"compressed\""), "{w}");
    let big = every_row.replace("[50.0, 50.0, 50.0]", "[100.0, 100.0, 100.0]");
    let (w, _) = check(&big);
    let w = w.expect("a warning for 1000 compressed frames of a 100 mm cube");
    assert!(
        w.contains("(compressed encoding)") && w.contains("GB in all"),
        "{w}"
    );
    assert!(!w.contains("vtu_encoding"), "{w}");
    // Without frames (a bending test writes none), nothing.
    let bend = big.replace(
        "kind = \"unconfined-compression\"",
        "kind = \"three-point-bending\"",
    );
    let (w, est) = check(&bend);
    assert!(w.is_none() && est.vtu_frames == 0.0, "{w:?}");
}
