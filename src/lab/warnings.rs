//! Warnings of a run that completes but may not mean what it seems to (issue 14, item 5): pure
//! functions of the case file, the recorded curve and the solver's numbers, each returning the
//! warning lines (empty when nothing is wrong). `ldpm run` prints them once and writes them to
//! `summary.json` under `warnings`.
//!
//! * [`case_warnings`]: static checks of a case file: `ramp_time > end_time`, a mass density
//!   outside the band of concrete ([`DENSITY_BAND`]) and keys that do not apply to the chosen
//!   test or solver (named with their line).
//! * [`curve_warnings`]: a quasi-static-intended explicit test whose kinetic energy before the
//!   peak exceeds [`MAX_KINETIC_FRACTION`] of the internal work (inertia, not the material,
//!   then shapes the curve).
//! * [`mass_scaling_warning`]: selective mass scaling that added more than
//!   [`MAX_ADDED_MASS_FRACTION`] of the specimen's mass.
//! * [`output_size_warning`]: VTU frames estimated above [`MAX_OUTPUT_BYTES`] in all
//!   (`output.vtu_every` too small for the specimen); `ldpm run` prints it with the cost
//!   estimate, before the run starts.
//!
//! Units: densities t/mm³, times s, energies N·mm, sizes bytes.

use super::case::{Case, SolverKind, TestKind};
use super::curve::CurveRow;

/// Mass densities of concrete, t/mm³: `[1.8e-9, 2.8e-9]` (normal-weight concrete is about
/// 2.4e-9; the band leaves room for light- and heavy-weight aggregate). A density outside it is
/// most likely a unit slip (kg/m³ or t/m³ instead of t/mm³) and gets a warning.
pub const DENSITY_BAND: (f64, f64) = (1.8e-9, 2.8e-9);

/// Largest kinetic energy before the peak, as a fraction of the internal work at the peak, of a
/// test meant to be quasi-static (0.05).
pub const MAX_KINETIC_FRACTION: f64 = 0.05;

/// Largest mass the selective mass scaling may add without a warning, as a fraction of the
/// model's total mass (0.05).
pub const MAX_ADDED_MASS_FRACTION: f64 = 0.05;

/// Estimated VTU output above which `ldpm run` warns before starting, bytes (2 GB).
pub const MAX_OUTPUT_BYTES: f64 = 2.0e9;

/// A warning when the VTU frames of a run are estimated above [`MAX_OUTPUT_BYTES`]:
/// `estimate` is the case's [`super::estimate::estimate_run`] (frames × bytes per frame from
/// the estimated node and facet counts in `output.vtu_encoding`), `source` the case text (for
/// the line of `output.vtu_every`). Nothing without a size estimate (an imported
/// mesostructure).
pub fn output_size_warning(
    case: &Case,
    source: &str,
    estimate: &super::estimate::RunEstimate,
) -> Option<String> {
    use super::estimate::bytes;
    let total = estimate.vtu_bytes?;
    if total.is_nan() || total <= MAX_OUTPUT_BYTES {
        return None;
    }
    let frames = estimate.vtu_frames;
    let every = case.output.vtu_every;
    let line = at(Case::key_line(source, "output", "vtu_every"), false);
    Some(format!(
        "output.vtu_every = {every}{line} writes about {frames:.0} VTU frames of {} each          ({} encoding), {} in all (more than {}): raise output.vtu_every{}",
        bytes(total / frames),
        case.output.vtu_encoding,
        bytes(total),
        bytes(MAX_OUTPUT_BYTES),
        if case.output.vtu_encoding == crate::io::vtu::VtuEncoding::Compressed {
            ""
        } else {
            " or use output.vtu_encoding = \"compressed\""
        }
    ))
}

/// The `[test]` keys that only some test kinds read, and of them those that `kind` reads (from
/// the `run_<kind>` functions of [`super::run`]); the keys every kind reads (`end_time`) and the
/// solver's (`end_strain`) are not listed.
fn kind_keys(kind: TestKind) -> &'static [&'static str] {
    match kind {
        TestKind::UnconfinedCompression => &["platens", "velocity", "ramp_time", "stop_below_peak"],
        TestKind::UniaxialStrain => &["velocity", "ramp_time"],
        TestKind::DirectTension => &["velocity", "ramp_time", "stop_below_peak"],
        TestKind::FreeVibration => &[
            "ramp_time",
            "force",
            "release_time",
            "load_point",
            "monitor_point",
            "sample_interval",
            "min_frequency",
            "max_frequency",
        ],
        TestKind::Hydrostatic => &["confinement"],
        TestKind::Triaxial => &[
            "confinement",
            "confinement_time",
            "hold_time",
            "velocity",
            "ramp_time",
        ],
        TestKind::ThreePointBending => &[
            "velocity",
            "ramp_time",
            "span",
            "overhang",
            "stop_below_peak",
            "end_cmod",
        ],
    }
}

/// Whether the `[test]` key `key` is one that only some test kinds read ([`kind_keys`]).
fn kind_specific(key: &str) -> bool {
    TestKind::ALL
        .into_iter()
        .any(|k| kind_keys(k).contains(&key))
}

/// Whether the kind-specific `[test]` key `key` is read by test kind `kind` (`false` for a key
/// that is not kind-specific, [`kind_keys`]).
pub(crate) fn test_key_applies(key: &str, kind: TestKind) -> bool {
    kind_keys(kind).contains(&key)
}

/// `[solver]` keys of the explicit solver only.
const EXPLICIT_ONLY: [&str; 3] = ["time_step", "mass_scaling", "target_time_step"];

/// `[solver]` keys of the quasi-static solver only.
const QUASI_STATIC_ONLY: [&str; 4] = ["increment", "tolerance", "tangent", "damping"];

/// Static warnings of a parsed case file; `source` is its text (for the keys given and their
/// lines, see [`Case::keys_present`]). Checks, each one line:
///
/// * `test.ramp_time > test.end_time` (as given, or with the kind's defaults where one of the
///   two is not given: 0.002 s ramp, and the end time of the kind);
/// * the density `rho` of `[material]` (the preset with its overrides) outside
///   [`DENSITY_BAND`];
/// * keys that the chosen test kind or solver does not read: `platens` outside unconfined
///   compression, the free-vibration keys in other tests, `confinement` outside hydrostatic
///   and triaxial tests, `velocity` in hydrostatic and free-vibration tests, the explicit keys
///   (`time_step`, `mass_scaling`, `target_time_step`) with the quasi-static solver and the
///   quasi-static ones (`increment`, `tolerance`, `tangent`, `damping`, `test.end_strain`) with the
///   explicit solver, `specimen.d0` without `specimen.workbench`, and `[mix]` keys other than
///   `d0` and `seed` with `specimen.workbench`.
///
/// A case that [`Case::from_toml`] accepted never makes this fail; a preset it cannot resolve
/// only skips the density check (the run reports that error).
pub fn case_warnings(case: &Case, source: &str) -> Vec<String> {
    let mut out = Vec::new();
    let kind = case.test.kind;
    let t = &case.test;
    let ramp_line = Case::key_line(source, "test", "ramp_time");
    let end_line = Case::key_line(source, "test", "end_time");
    let default_ramp = if kind == TestKind::FreeVibration {
        super::vibration::FreeVibrationTest::benchmark_2026().ramp_time
    } else {
        0.002
    };
    let ramp = t.ramp_time.unwrap_or(default_ramp);
    let end = t.end_time.unwrap_or_else(|| default_end_time(kind));
    let uses_ramp = test_key_applies("ramp_time", kind);
    if uses_ramp && ramp > end && (t.ramp_time.is_some() || t.end_time.is_some()) {
        out.push(format!(
            "test.ramp_time = {ramp} s{} exceeds test.end_time = {end} s{}: the load never \
             reaches its full rate",
            at(ramp_line, t.ramp_time.is_none()),
            at(end_line, t.end_time.is_none()),
        ));
    }
    if let Some(rho) = density_of(case) {
        let (lo, hi) = DENSITY_BAND;
        if !(lo..=hi).contains(&rho) {
            let given = match Case::key_line(source, "material", "rho") {
                Some(l) => format!("material.rho (line {l})"),
                None => format!("the density of preset \"{}\"", case.material.preset),
            };
            out.push(format!(
                "{given} = {rho:e} t/mm³ is far from concrete's (about 2.4e-9 t/mm³; expected \
                 {lo:e} to {hi:e}): check the units (t/mm³, not kg/m³)"
            ));
        }
    }
    // The `[solver]` keys the chosen solver does not read, and the solver as the warning names
    // it.
    let (other_solver_keys, solver_name): (&[&str], &str) = match case.solver.kind {
        SolverKind::Explicit => (&QUASI_STATIC_ONLY, "the explicit solver"),
        SolverKind::QuasiStatic => (&EXPLICIT_ONLY, "the quasi-static solver"),
    };
    let reads_end_strain = match case.solver.kind {
        SolverKind::Explicit => false,
        SolverKind::QuasiStatic => true,
    };
    let workbench = case.specimen.workbench.is_some();
    for k in Case::keys_present(source) {
        let reason = match (k.section.as_str(), k.key.as_str()) {
            ("test", key) => {
                if kind_specific(key) {
                    (!test_key_applies(key, kind)).then(|| format!("test.kind = \"{kind}\""))
                } else if key == "end_strain" {
                    (!reads_end_strain).then(|| solver_name.to_string())
                } else {
                    None
                }
            }
            ("solver", key) if other_solver_keys.contains(&key) => Some(solver_name.to_string()),
            ("specimen", "d0") if !workbench => {
                Some("a generated specimen (it is read with specimen.workbench)".to_string())
            }
            ("mix", key) if workbench && key != "d0" && key != "seed" => {
                Some("an imported mesostructure (specimen.workbench)".to_string())
            }
            _ => None,
        };
        if let Some(reason) = reason {
            out.push(format!(
                "{}.{} (line {}) does not apply to {reason} and is ignored",
                k.section, k.key, k.line
            ));
        }
    }
    out
}

/// ` (line N)` for a key given on line N, ` (default)` for a default value.
fn at(line: Option<usize>, default: bool) -> String {
    match (line, default) {
        (_, true) => " (default)".to_string(),
        (Some(l), false) => format!(" (line {l})"),
        (None, false) => String::new(),
    }
}

/// The end time (s) `ldpm run` uses for `kind` when `test.end_time` is not given (the
/// defaults of the `run_<kind>` functions of [`super::run`]).
pub fn default_end_time(kind: TestKind) -> f64 {
    match kind {
        TestKind::UnconfinedCompression | TestKind::DirectTension => 0.2,
        TestKind::UniaxialStrain => super::confined::UniaxialStrainTest::benchmark_2026().end_time,
        TestKind::FreeVibration => super::vibration::FreeVibrationTest::benchmark_2026().end_time,
        TestKind::Hydrostatic | TestKind::Triaxial | TestKind::ThreePointBending => 0.1,
    }
}

/// The density `rho` (t/mm³) of the case's material: the preset with the overrides applied;
/// `None` when the preset or an override is invalid.
fn density_of(case: &Case) -> Option<f64> {
    let p = case.material_params("", std::path::Path::new("")).ok()?;
    Some(p.rho)
}

/// Warnings of the curve of an explicit test meant to be quasi-static (compression, tension,
/// uniaxial strain, triaxial, hydrostatic, bending; not free vibration): when the largest
/// kinetic energy recorded up to the peak (the row of the largest `|force|`, the first on a
/// tie) exceeds [`MAX_KINETIC_FRACTION`] of the internal work at the peak, the loading is too
/// fast for the curve to be a material response. Nothing for fewer than 2 rows or a peak with
/// no positive internal work.
pub fn curve_warnings(rows: &[CurveRow]) -> Vec<String> {
    let mut out = Vec::new();
    if rows.len() < 2 {
        return out;
    }
    let mut peak = 0;
    for (k, r) in rows.iter().enumerate() {
        if r.force.abs() > rows[peak].force.abs() {
            peak = k;
        }
    }
    let w = rows[peak].internal_work;
    if !(w.is_finite() && w > 0.0) {
        return out;
    }
    let (k_max, e_kin) = rows[..=peak]
        .iter()
        .enumerate()
        .map(|(k, r)| (k, r.kinetic_energy))
        .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
    let ratio = e_kin / w;
    if ratio > MAX_KINETIC_FRACTION {
        out.push(format!(
            "the kinetic energy reached {:.1} % of the internal work at the peak ({e_kin:.4e} \
             N·mm at t = {:.4e} s against {w:.4e} N·mm at the peak, t = {:.4e} s; more than \
             {:.0} %): the loading is too fast for a quasi-static test and inertia shapes the \
             curve; lower test.velocity or lengthen test.ramp_time",
            100.0 * ratio,
            rows[k_max].time,
            rows[peak].time,
            100.0 * MAX_KINETIC_FRACTION
        ));
    }
    out
}

/// A warning when the selective mass scaling added more than [`MAX_ADDED_MASS_FRACTION`] of
/// the model's mass: `added_mass_fraction` is the added translational mass over the total
/// (`RunSummary::added_mass_fraction`; `None` without selective scaling). A non-finite
/// fraction is also warned about.
pub fn mass_scaling_warning(added_mass_fraction: Option<f64>) -> Option<String> {
    let f = added_mass_fraction?;
    if f.is_finite() && f <= MAX_ADDED_MASS_FRACTION {
        return None;
    }
    Some(format!(
        "selective mass scaling added {:.3} % of the specimen's mass (more than {:.0} %): the \
         dynamics are no longer those of the specimen; lower solver.target_time_step",
        100.0 * f,
        100.0 * MAX_ADDED_MASS_FRACTION
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    const BASE: &str = r#"[specimen]
shape = "prism"
size = [50.0, 50.0, 50.0]

[mix]
d0 = 6.0
da = 12.0
cement = 375.0
water_cement = 0.4

[material]
preset = "benchmark-2026"

[test]
kind = "unconfined-compression"
velocity = 2.5
end_time = 0.09
"#;

    fn warnings(text: &str) -> Vec<String> {
        let case = Case::from_toml(text, Path::new("c.toml")).unwrap();
        case_warnings(&case, text)
    }

    #[test]
    fn a_plain_case_has_no_warnings() {
        assert!(warnings(BASE).is_empty(), "{:?}", warnings(BASE));
    }

    #[test]
    fn ramp_longer_than_the_run_is_warned() {
        let text = BASE.replace("end_time = 0.09", "end_time = 0.09\nramp_time = 0.1");
        let w = warnings(&text);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].contains("ramp_time = 0.1 s (line 18)"), "{w:?}");
        assert!(w[0].contains("end_time = 0.09 s (line 17)"), "{w:?}");
        // Equal is fine.
        let text = BASE.replace("end_time = 0.09", "end_time = 0.09\nramp_time = 0.09");
        assert!(warnings(&text).is_empty());
        // A short end time against the default ramp (0.002 s).
        let text = BASE.replace("end_time = 0.09", "end_time = 0.001");
        let w = warnings(&text);
        assert!(w[0].contains("ramp_time = 0.002 s (default)"), "{w:?}");
    }

    #[test]
    fn densities_outside_the_band_are_warned() {
        let with = |rho: &str| {
            BASE.replace(
                "preset = \"benchmark-2026\"",
                &format!("preset = \"benchmark-2026\"\nrho = {rho}"),
            )
        };
        assert!(warnings(&with("2.4e-9")).is_empty());
        assert!(warnings(&with("1.8e-9")).is_empty());
        assert!(warnings(&with("2.8e-9")).is_empty());
        // kg/m³ read as t/mm³, and t/m³.
        for rho in ["2400.0", "2.4", "1.7e-9", "2.9e-9"] {
            let w = warnings(&with(rho));
            assert_eq!(w.len(), 1, "{rho}: {w:?}");
            assert!(w[0].starts_with("material.rho (line 13)"), "{w:?}");
        }
    }

    #[test]
    fn keys_that_do_not_apply_are_named_with_their_line() {
        let text = BASE.replace(
            "kind = \"unconfined-compression\"",
            "kind = \"direct-tension\"\nplatens = \"bonded\"\nmax_frequency = 5000.0",
        );
        let w = warnings(&text);
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(w[0].starts_with("test.platens (line 16)"), "{w:?}");
        assert!(w[0].contains("direct-tension"), "{w:?}");
        assert!(w[1].starts_with("test.max_frequency (line 17)"), "{w:?}");

        let qs = format!("{BASE}\n[solver]\nkind = \"quasi-static\"\nmass_scaling = 100.0\ntangent = \"secant\"\n");
        let w = warnings(&qs);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].starts_with("solver.mass_scaling (line 21)"), "{w:?}");
        assert!(w[0].contains("quasi-static"), "{w:?}");

        let ex = format!("{BASE}\n[solver]\ntangent = \"secant\"\n");
        let w = warnings(&ex);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].starts_with("solver.tangent (line 20)"), "{w:?}");
        assert!(w[0].contains("explicit"), "{w:?}");

        let text = BASE.replace("velocity = 2.5", "end_strain = 0.01");
        let w = warnings(&text);
        assert!(w[0].starts_with("test.end_strain (line 16)"), "{w:?}");

        let text = BASE.replace(
            "size = [50.0, 50.0, 50.0]",
            "size = [50.0, 50.0, 50.0]\nd0 = 6.0",
        );
        let w = warnings(&text);
        assert!(w[0].starts_with("specimen.d0 (line 4)"), "{w:?}");

        // stop_below_peak: compression, tension and bending only.
        let text = BASE.replace("velocity = 2.5", "velocity = 2.5\nstop_below_peak = 0.5");
        assert!(warnings(&text).is_empty(), "{:?}", warnings(&text));
        let text = text.replace(
            "kind = \"unconfined-compression\"",
            "kind = \"hydrostatic\"",
        );
        let w = warnings(&text);
        assert!(
            w.iter()
                .any(|w| w.starts_with("test.stop_below_peak (line 17)")
                    && w.contains("hydrostatic")),
            "{w:?}"
        );
    }

    fn row(time: f64, force: f64, kinetic_energy: f64, internal_work: f64) -> CurveRow {
        CurveRow {
            time,
            force,
            kinetic_energy,
            internal_work,
            ..CurveRow::default()
        }
    }

    #[test]
    fn kinetic_energy_before_the_peak_is_compared_with_the_internal_work() {
        // Peak at row 2 (|force| 30) with 100 N·mm of internal work.
        let rows = |ek: f64| {
            vec![
                row(0.0, 0.0, 0.0, 0.0),
                row(1.0, 10.0, ek, 20.0),
                row(2.0, -30.0, 1.0, 100.0),
                // After the peak the kinetic energy does not count.
                row(3.0, 5.0, 500.0, 120.0),
            ]
        };
        assert!(curve_warnings(&rows(4.9)).is_empty());
        assert!(curve_warnings(&rows(5.0)).is_empty());
        let w = curve_warnings(&rows(6.0));
        assert_eq!(w.len(), 1);
        assert!(w[0].contains("6.0 %"), "{w:?}");
        assert!(w[0].contains("t = 1.0000e0 s"), "{w:?}");
        assert!(curve_warnings(&rows(6.0)[..1]).is_empty());
        assert!(curve_warnings(&[row(0.0, 0.0, 1.0, 0.0), row(1.0, 1.0, 1.0, 0.0)]).is_empty());
    }

    #[test]
    fn added_mass_above_five_percent_is_warned() {
        assert_eq!(mass_scaling_warning(None), None);
        assert_eq!(mass_scaling_warning(Some(0.0)), None);
        assert_eq!(mass_scaling_warning(Some(0.05)), None);
        let w = mass_scaling_warning(Some(0.051)).unwrap();
        assert!(w.contains("5.100 %"), "{w}");
        // target_time_step = 1.0 of the issue: 3e12 %.
        assert!(mass_scaling_warning(Some(3e10))
            .unwrap()
            .contains("3000000000000.000 %"));
        assert!(mass_scaling_warning(Some(f64::NAN)).is_some());
    }
}
