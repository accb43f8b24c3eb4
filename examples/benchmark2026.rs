//! The 2026 seven-code LDPM benchmark (benchmarks.md §1) on generated specimens of the
//! study's geometry and mix (d0 = 6, da = 12 mm, n_F = 0.5, cement 375 kg/m³, w/c 0.4, air 3 %)
//! with the `benchmark-2026` parameter set, explicit solver.
//!
//! ```text
//! cargo run --release --example benchmark2026 -- CASE [--seed N] [--mass-scaling S]
//!     [--target-dt DT] [--end-time T] [--out DIR]
//! CASE = uc | vibration | uniaxial-strain | dogbone | hydrostatic | triaxial | tpb
//! ```
//!
//! `--target-dt DT` (s): selective (nodal) mass scaling to the stable step DT
//! (`ExplicitOptions::target_time_step`, applied after the uniform scaling; docs/solver.md).
//!
//! Each case writes `curve.csv` and `summary.json` (and `curve.svg`; `spectrum.csv` for the
//! vibration) into `DIR` (default `out/benchmark2026/CASE-seedN`).
//!
//! Defaults (the runs recorded in `docs/validation.md`): `uc` s = 100 to 0.141 s (ε = 0.0035);
//! `dogbone` s = 100 to 0.1 s; `uniaxial-strain` s = 400 to 0.2 s; `vibration` s = 1 to 0.1 s
//! (the recorded run used `--end-time 0.025`). Seed 1.
//!
//! Demonstrations (issue 6, no seven-code reference): `hydrostatic` a 100 mm cube under a
//! pressure rising to 300 MPa over 0.1 s (s = 400); `triaxial` a Ø50×100 mm cylinder confined
//! at 0, 5 and 20 MPa (or `--confinement P`), then 20 mm/s axial loading for 0.1 s (s = 400).
//!
//! `tpb`: the study's rig (benchmarks.md §8): notched core (`notched-prism` [100, 200, 100, 5,
//! 100], depth along y) tied to the two condensed elastic arms (`ElasticArm::study`, span
//! 1126 mm), the study's load strip and protocol (15 mm/s after 2 ms, to 0.1 s) and CMOD;
//! default s = 1 (the arms' inertia forbids uniform mass scaling, docs/validation.md §10), which
//! makes the full record a multi-hour run. `--standalone`: supports directly on the core
//! (25 mm strips at span 75 mm, a deep-beam demonstration, s = 400). `--core-length L`: an LDPM
//! core L mm long (arms shortened to keep the span), to move the rigid face ties off the notch.

use std::path::{Path, PathBuf};
use std::time::Instant;

use ldpm::lab::axial::{run_axial, AxialTest, Direction, Platens};
use ldpm::lab::bending::{
    run_bending_observed, run_bending_with_arms_observed, BendingTest, ElasticArm, STUDY_OVERHANG,
    STUDY_SPAN,
};
use ldpm::lab::confined::{run_uniaxial_strain, stress_at_strain, UniaxialStrainTest};
use ldpm::lab::curve::{self, CurveRow};
use ldpm::lab::hydrostatic::{run_hydrostatic, HydrostaticTest};
use ldpm::lab::triaxial::{run_triaxial, TriaxialTest};
use ldpm::lab::vibration::{run_free_vibration, FreeVibrationTest};
use ldpm::law::{Elastic, Ldpm2011, Ldpm2011Params};
use ldpm::mesostructure::Mesostructure;
use ldpm::solver::{ExplicitOptions, Progress, ProgressReport};
use ldpm::specimen::SpecimenSpec;
use ldpm::{Error, Result};

struct Args {
    case: String,
    seed: u64,
    mass_scaling: Option<f64>,
    target_dt: Option<f64>,
    end_time: Option<f64>,
    confinement: Option<f64>,
    standalone: bool,
    core_length: Option<f64>,
    spacing: Option<f64>,
    out: Option<PathBuf>,
}

fn parse_args() -> Result<Args> {
    let mut it = std::env::args().skip(1);
    let mut a = Args {
        case: String::new(),
        seed: 1,
        mass_scaling: None,
        target_dt: None,
        end_time: None,
        confinement: None,
        standalone: false,
        core_length: None,
        spacing: None,
        out: None,
    };
    let num = |k: &str, v: Option<String>| -> Result<f64> {
        let v = v.ok_or_else(|| Error::Invalid(format!("{k} needs a value")))?;
        v.parse::<f64>()
            .map_err(|_| Error::param(k, &v, "expected a number"))
    };
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--seed" => {
                let v = it.next().unwrap_or_default();
                a.seed = v
                    .parse()
                    .map_err(|_| Error::param("--seed", &v, "expected an unsigned integer"))?;
            }
            "--mass-scaling" => a.mass_scaling = Some(num("--mass-scaling", it.next())?),
            "--target-dt" => a.target_dt = Some(num("--target-dt", it.next())?),
            "--end-time" => a.end_time = Some(num("--end-time", it.next())?),
            "--confinement" => a.confinement = Some(num("--confinement", it.next())?),
            "--standalone" => a.standalone = true,
            "--spacing" => a.spacing = Some(num("--spacing", it.next())?),
            "--core-length" => a.core_length = Some(num("--core-length", it.next())?),
            "--out" => {
                a.out =
                    Some(PathBuf::from(it.next().ok_or_else(|| {
                        Error::Invalid("--out needs a directory".into())
                    })?))
            }
            s if s.starts_with("--") => {
                return Err(Error::Invalid(format!("unknown option {s}")));
            }
            s => a.case = s.to_string(),
        }
    }
    if a.case.is_empty() {
        return Err(Error::Invalid(
            "usage: benchmark2026 uc|vibration|uniaxial-strain|dogbone|hydrostatic|triaxial|tpb \
             [--seed N] [--mass-scaling S] [--target-dt DT] [--end-time T] [--confinement P] [--standalone] \
             [--core-length L] [--spacing H] [--out DIR]"
                .into(),
        ));
    }
    Ok(a)
}

fn spec(shape: &str, size: &[f64], spacing: Option<f64>) -> Result<SpecimenSpec> {
    let mut s = SpecimenSpec::benchmark_prism(100.0, 100.0, 200.0)?;
    s.shape = ldpm::domain::Shape::parse(shape, size, None)?;
    s.placement.surface_spacing = spacing;
    s.density = Ldpm2011Params::benchmark_2026().rho;
    Ok(s)
}

fn generate(args: &Args, shape: &str, size: &[f64]) -> Result<Mesostructure> {
    let t = Instant::now();
    let seed = args.seed;
    let (meso, g) = Mesostructure::generate(&spec(shape, size, args.spacing)?, seed)?;
    eprintln!(
        "generated {shape} {size:?} seed {seed}: {} nodes ({} particles, {} surface nodes at h = \
         {} mm), {} facets in {:.2} s",
        g.mesostructure.nodes,
        g.mesostructure.particles,
        g.generation.surface_nodes,
        g.generation.surface_spacing,
        g.mesostructure.facets,
        t.elapsed().as_secs_f64()
    );
    Ok(meso)
}

fn write_json(path: &Path, v: &serde_json::Value) -> Result<()> {
    let text = serde_json::to_string_pretty(v)
        .map_err(|e| Error::Invalid(format!("cannot serialise the summary: {e}")))?;
    std::fs::write(path, text + "\n").map_err(|e| Error::io(path, e))
}

/// Pre-peak kinetic energy as a fraction of the internal work (largest over the rows with
/// strain ≥ 0.2 × the strain at the peak, up to the peak).
fn kinetic_fraction(rows: &[CurveRow], strain_at_peak: f64) -> f64 {
    rows.iter()
        .filter(|r| r.strain >= 0.2 * strain_at_peak && r.strain <= strain_at_peak)
        .filter(|r| r.internal_work > 0.0)
        .map(|r| r.kinetic_energy / r.internal_work)
        .fold(0.0, f64::max)
}

fn axial(args: &Args, dir: &Path, dogbone: bool) -> Result<serde_json::Value> {
    let t0 = Instant::now();
    let (shape, size, test, default_s) = if dogbone {
        (
            "dogbone",
            vec![150.0, 150.0, 50.0, 10.0, 60.0],
            AxialTest {
                direction: Direction::Tension,
                platens: Platens::Grips,
                velocity: 1.0,
                ramp_time: 0.001,
                end_time: args.end_time.unwrap_or(0.1),
                area: 3000.0,
                rows: 1000,
                vtu_every: 0,
                stop_below_peak_fraction: 0.0,
            },
            100.0,
        )
    } else {
        (
            "prism",
            vec![100.0, 100.0, 200.0],
            AxialTest {
                direction: Direction::Compression,
                platens: Platens::Sliding,
                velocity: 5.0,
                ramp_time: 0.002,
                // ε = 0.0035 at t = (0.0035·200 + ½·5·0.002)/5 = 0.141 s.
                end_time: args.end_time.unwrap_or(0.141),
                area: 1e4,
                rows: 1000,
                vtu_every: 0,
                stop_below_peak_fraction: 0.0,
            },
            100.0,
        )
    };
    let meso = generate(args, shape, &size)?;
    let law = Ldpm2011::new(Ldpm2011Params::benchmark_2026())?;
    let s = args.mass_scaling.unwrap_or(default_s);
    let opts = ExplicitOptions {
        mass_scaling: s,
        energy_every: 10,
        target_time_step: args.target_dt,
        ..ExplicitOptions::default()
    };
    let r = run_axial(&meso, law, &test, opts, None)?;
    curve::write_csv(&dir.join("curve.csv"), &r.curve)?;
    curve::write_svg(&dir.join("curve.svg"), shape, &r.curve)?;
    let kin = kinetic_fraction(&r.curve, r.summary.strain_at_peak);
    Ok(serde_json::json!({
        "test": if dogbone { "dogbone direct tension (grips)" } else { "unconfined compression (sliding)" },
        "peak_stress": r.summary.peak_stress,
        "strain_at_peak": r.summary.strain_at_peak,
        "displacement_at_peak": r.summary.strain_at_peak * test_length(&meso),
        "initial_modulus": r.summary.initial_modulus,
        "max_energy_error": r.summary.max_energy_error,
        "max_prepeak_kinetic_over_internal_work": kin,
        "steps": r.steps,
        "time_step": r.dt,
        "mass_scaling": r.mass_scaling,
        "nodes": r.nodes,
        "facets": r.facets,
        "particles": meso.nodes.n_particles(),
        "seed": args.seed,
        "surface_spacing": args.spacing,
        "solve_seconds": r.wall_seconds,
        "wall_seconds": t0.elapsed().as_secs_f64(),
    }))
}

fn test_length(meso: &Mesostructure) -> f64 {
    let (a, b) = meso
        .nodes
        .positions
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.z), b.max(p.z))
        });
    b - a
}

fn vibration(args: &Args, dir: &Path) -> Result<serde_json::Value> {
    let t0 = Instant::now();
    let meso = generate(args, "prism", &[100.0, 100.0, 200.0])?;
    let p = Ldpm2011Params::benchmark_2026();
    let law = Elastic::new(p.e0, p.alpha)?;
    let s = args.mass_scaling.unwrap_or(1.0);
    let test = FreeVibrationTest {
        end_time: args.end_time.unwrap_or(0.1),
        ..FreeVibrationTest::benchmark_2026()
    };
    let opts = ExplicitOptions {
        mass_scaling: s,
        energy_every: 10,
        target_time_step: args.target_dt,
        ..ExplicitOptions::default()
    };
    let r = run_free_vibration(&meso, law, &test, opts)?;
    r.write_csv(&dir.join("curve.csv"))?;
    r.write_spectrum_csv(&dir.join("spectrum.csv"))?;
    Ok(serde_json::json!({
        "test": "free vibration (elastic cantilever)",
        "first_frequency_hz": r.first_frequency_hz,
        "first_frequency_scaled_hz": r.first_frequency_scaled_hz,
        "frequency_resolution_hz": r.frequency_resolution_hz,
        "monitor_node": r.monitor_node,
        "monitor_position": [r.monitor_position.x, r.monitor_position.y, r.monitor_position.z],
        "load_node": r.load_node,
        "load_position": [r.load_position.x, r.load_position.y, r.load_position.z],
        "static_deflection_at_release": r.deflection_at_release,
        "time_scale_sqrt_s": r.time_scale,
        "max_energy_error": r.max_energy_error,
        "max_energy_drift": r.max_energy_drift,
        "steps": r.steps,
        "time_step": r.dt,
        "mass_scaling": r.mass_scaling,
        "nodes": r.nodes,
        "facets": r.facets,
        "seed": args.seed,
        "surface_spacing": args.spacing,
        "solve_seconds": r.wall_seconds,
        "wall_seconds": t0.elapsed().as_secs_f64(),
    }))
}

fn uniaxial_strain(args: &Args, dir: &Path) -> Result<serde_json::Value> {
    let t0 = Instant::now();
    let meso = generate(args, "cylinder", &[100.0, 200.0])?;
    let law = Ldpm2011::new(Ldpm2011Params::benchmark_2026())?;
    let s = args.mass_scaling.unwrap_or(400.0);
    let test = UniaxialStrainTest {
        end_time: args.end_time.unwrap_or(0.2),
        ..UniaxialStrainTest::benchmark_2026()
    };
    let opts = ExplicitOptions {
        mass_scaling: s,
        energy_every: 10,
        target_time_step: args.target_dt,
        ..ExplicitOptions::default()
    };
    let r = run_uniaxial_strain(&meso, law, &test, opts)?;
    curve::write_csv(&dir.join("curve.csv"), &r.curve)?;
    curve::write_svg(&dir.join("curve.svg"), "uniaxial strain", &r.curve)?;
    let at: Vec<serde_json::Value> = [0.0005, 0.001, 0.0025, 0.005, 0.01, 0.02, 0.03, 0.04]
        .iter()
        .map(|&e| serde_json::json!({"strain": e, "stress": stress_at_strain(&r.curve, e)}))
        .collect();
    Ok(serde_json::json!({
        "test": "uniaxial strain (confined cylinder)",
        "stress_at": at,
        "peak_stress": r.summary.peak_stress,
        "initial_modulus": r.summary.initial_modulus,
        "max_energy_error": r.summary.max_energy_error,
        "steps": r.steps,
        "time_step": r.dt,
        "mass_scaling": r.mass_scaling,
        "nodes": r.nodes,
        "facets": r.facets,
        "seed": args.seed,
        "surface_spacing": args.spacing,
        "solve_seconds": r.wall_seconds,
        "wall_seconds": t0.elapsed().as_secs_f64(),
    }))
}

fn hydrostatic(args: &Args, dir: &Path) -> Result<serde_json::Value> {
    let t0 = Instant::now();
    let meso = generate(args, "prism", &[100.0, 100.0, 100.0])?;
    let p = Ldpm2011Params::benchmark_2026();
    let law = Ldpm2011::new(p)?;
    let s = args.mass_scaling.unwrap_or(400.0);
    let test = HydrostaticTest::linear(300.0, args.end_time.unwrap_or(0.1), 1000)?;
    let opts = ExplicitOptions {
        mass_scaling: s,
        energy_every: 10,
        target_time_step: args.target_dt,
        ..ExplicitOptions::default()
    };
    let r = run_hydrostatic(&meso, law, &test, opts)?;
    curve::write_csv(&dir.join("curve.csv"), &r.curve)?;
    curve::write_svg(&dir.join("curve.svg"), "hydrostatic (p vs eps_V)", &r.curve)?;
    // Affine (formulation §6.1): K = E0/3; with the measured E/E_aff ≈ 0.96–0.97 and
    // ν ≈ ν_aff (docs/validation.md §6): K = E/(3(1 − 2ν)).
    let e_aff = p.e0 * (2.0 + 3.0 * p.alpha) / (4.0 + p.alpha);
    let nu_aff = (1.0 - p.alpha) / (4.0 + p.alpha);
    let k_lattice = 0.965 * e_aff / (3.0 * (1.0 - 2.0 * nu_aff));
    Ok(serde_json::json!({
        "test": "hydrostatic compression (cube, 3-2-1 restraint)",
        "bulk_modulus": r.bulk_modulus,
        "bulk_modulus_affine_e0_over_3": p.e0 / 3.0,
        "bulk_modulus_lattice_estimate": k_lattice,
        "ratio_to_affine": r.bulk_modulus / (p.e0 / 3.0),
        "ratio_to_lattice_estimate": r.bulk_modulus / k_lattice,
        "knee_pressure": r.knee_pressure,
        "sigma_c0": p.sigma_c0,
        "max_pressure": r.summary.peak_stress,
        "volumetric_strain_at_max_pressure": r.curve.last().map(|c| c.strain),
        "max_restraint_force": r.max_restraint_force,
        "surface_area": r.surface_area,
        "volume": r.volume,
        "max_energy_error": r.summary.max_energy_error,
        "steps": r.steps,
        "time_step": r.dt,
        "mass_scaling": r.mass_scaling,
        "nodes": r.nodes,
        "facets": r.facets,
        "seed": args.seed,
        "surface_spacing": args.spacing,
        "solve_seconds": r.wall_seconds,
        "wall_seconds": t0.elapsed().as_secs_f64(),
    }))
}

fn triaxial(args: &Args, dir: &Path) -> Result<serde_json::Value> {
    let t0 = Instant::now();
    let meso = generate(args, "cylinder", &[50.0, 100.0])?;
    let s = args.mass_scaling.unwrap_or(400.0);
    let levels = match args.confinement {
        Some(c) => vec![c],
        None => vec![0.0, 5.0, 20.0],
    };
    let mut runs = Vec::new();
    let mut plot = ldpm::io::svg::Plot::new(
        "triaxial: deviator vs axial strain",
        "axial strain [-]",
        "sigma_a - sigma_c [MPa]",
    );
    let colours = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd"];
    for (i, &sc) in levels.iter().enumerate() {
        let test = TriaxialTest {
            confinement: sc,
            confinement_time: 0.01,
            hold_time: 0.002,
            velocity: 20.0,
            ramp_time: 0.002,
            end_time: args.end_time.unwrap_or(0.1),
            rows: 1000,
        };
        let opts = ExplicitOptions {
            mass_scaling: s,
            energy_every: 10,
            target_time_step: args.target_dt,
            ..ExplicitOptions::default()
        };
        let law = Ldpm2011::new(Ldpm2011Params::benchmark_2026())?;
        let r = run_triaxial(&meso, law, &test, opts)?;
        curve::write_csv(&dir.join(format!("curve-sc{sc}.csv")), &r.curve)?;
        plot.series.push(ldpm::io::svg::Series::new(
            &format!("sigma_c = {sc} MPa"),
            r.curve.iter().map(|c| (c.strain, c.stress)).collect(),
            colours[i % colours.len()],
        ));
        let lat_at_peak = r
            .curve
            .iter()
            .position(|c| c.stress == r.summary.peak_stress)
            .map(|k| r.lateral_strain[k]);
        eprintln!(
            "sigma_c = {sc}: peak deviator {:.2} MPa at eps {:.3e}, end/peak {:.2}, {:.0} s",
            r.summary.peak_stress, r.summary.strain_at_peak, r.residual_ratio, r.wall_seconds
        );
        runs.push(serde_json::json!({
            "confinement": sc,
            "peak_deviator": r.summary.peak_stress,
            "axial_strain_at_peak": r.summary.strain_at_peak,
            "lateral_strain_at_peak": lat_at_peak,
            "initial_modulus": r.summary.initial_modulus,
            "end_over_peak": r.residual_ratio,
            "final_axial_strain": r.curve.last().map(|c| c.strain),
            "final_lateral_strain": r.lateral_strain.last(),
            "max_energy_error": r.summary.max_energy_error,
            "steps": r.steps,
            "time_step": r.dt,
            "nodes": r.nodes,
            "solve_seconds": r.wall_seconds,
        }));
    }
    plot.write(&dir.join("curve.svg"))?;
    Ok(serde_json::json!({
        "test": "triaxial compression (cylinder 50 x 100, hydrostatic then axial)",
        "runs": runs,
        "mass_scaling": s,
        "particles": meso.nodes.n_particles(),
        "facets": meso.facets.len(),
        "seed": args.seed,
        "wall_seconds": t0.elapsed().as_secs_f64(),
    }))
}

fn tpb(args: &Args, dir: &Path) -> Result<serde_json::Value> {
    let t0 = Instant::now();
    // The LDPM core's length along the beam axis: the study's 100 mm, or longer with the arms
    // shortened by the same amount so that the span stays 1126 mm (moves the rigid face ties
    // away from the notch; docs/validation.md §10.1).
    let core = args.core_length.unwrap_or(100.0);
    if !(100.0..STUDY_SPAN).contains(&core) {
        return Err(Error::param(
            "--core-length",
            core,
            "must be in [100, 1126) mm",
        ));
    }
    let meso = generate(args, "notched-prism", &[core, 200.0, 100.0, 5.0, 100.0])?;
    let law = Ldpm2011::new(Ldpm2011Params::benchmark_2026())?;
    let s = args
        .mass_scaling
        .unwrap_or(if args.standalone { 400.0 } else { 1.0 });
    let test = BendingTest {
        end_time: args.end_time.unwrap_or(0.1),
        ..BendingTest::benchmark_2026(if args.standalone { 75.0 } else { STUDY_SPAN })
    };
    let opts = ExplicitOptions {
        mass_scaling: s,
        energy_every: 10,
        target_time_step: args.target_dt,
        ..ExplicitOptions::default()
    };
    // A line on stderr every 30 s (the run takes hours at the study's mass).
    let mut progress = Progress::new(test.end_time, 30_000, |r: &ProgressReport| {
        eprintln!("tpb: {r}")
    })?;
    let r = if args.standalone {
        run_bending_observed(&meso, law, &test, opts, &mut progress)?
    } else {
        let arm =
            |left: bool| ElasticArm::for_core(left, core, 200.0, 100.0, STUDY_SPAN, STUDY_OVERHANG);
        let arms = [arm(true)?, arm(false)?];
        run_bending_with_arms_observed(&meso, law, &test, arms, opts, &mut progress)?
    };
    r.write_csv(&dir.join("curve.csv"))?;
    let mut plot = ldpm::io::svg::Plot::new("three-point bending", "CMOD [mm]", "P [N]");
    plot.series.push(ldpm::io::svg::Series::new(
        if args.standalone {
            "ldpm (supports on the core)"
        } else {
            "ldpm (core on elastic arms)"
        },
        r.cmod
            .iter()
            .zip(&r.curve)
            .map(|(c, row)| (*c, row.force))
            .collect(),
        "#1f77b4",
    ));
    plot.write(&dir.join("curve.svg"))?;
    let b = r.bending;
    Ok(serde_json::json!({
        "test": if args.standalone {
            "three-point bending, notched core, supports on the core (span 75 mm)"
        } else {
            "three-point bending, notched core on condensed elastic arms (span 1126 mm)"
        },
        "peak_force": b.peak_force,
        "time_at_peak": b.time_at_peak,
        "displacement_at_peak": b.displacement_at_peak,
        "cmod_at_peak": b.cmod_at_peak,
        "final_force": b.final_force,
        "final_cmod": b.final_cmod,
        "final_time": b.final_time,
        "max_energy_error": r.summary.max_energy_error,
        "cmod_nodes": r.cmod_nodes,
        "load_nodes": r.load_nodes,
        "support_nodes": r.support_nodes,
        "steps": r.steps,
        "time_step": r.dt,
        "mass_scaling": r.mass_scaling,
        "target_time_step": r.target_time_step,
        "added_mass": r.added_mass,
        "added_mass_fraction": r.added_mass_fraction,
        "scaled_nodes": r.scaled_nodes,
        "nodes": r.nodes,
        "facets": r.facets,
        "particles": meso.nodes.n_particles(),
        "seed": args.seed,
        "core_length": core,
        "solve_seconds": r.wall_seconds,
        "wall_seconds": t0.elapsed().as_secs_f64(),
    }))
}

fn main() {
    if let Err(e) = real_main() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn real_main() -> Result<()> {
    let args = parse_args()?;
    let dir = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!("out/benchmark2026/{}-seed{}", args.case, args.seed))
    });
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let summary = match args.case.as_str() {
        "uc" => axial(&args, &dir, false)?,
        "dogbone" => axial(&args, &dir, true)?,
        "vibration" => vibration(&args, &dir)?,
        "uniaxial-strain" => uniaxial_strain(&args, &dir)?,
        "hydrostatic" => hydrostatic(&args, &dir)?,
        "triaxial" => triaxial(&args, &dir)?,
        "tpb" => tpb(&args, &dir)?,
        other => {
            return Err(Error::Invalid(format!(
                "unknown case {other} (expected uc, vibration, uniaxial-strain, dogbone, \
                 hydrostatic, triaxial, tpb)"
            )))
        }
    };
    let path = dir.join("summary.json");
    write_json(&path, &summary)?;
    println!(
        "{}",
        serde_json::to_string_pretty(&summary).unwrap_or_default()
    );
    println!("wrote {}", dir.display());
    Ok(())
}
