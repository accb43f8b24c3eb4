//! Smoke and closed-form checks of the pressure loads and of the hydrostatic, triaxial and
//! three-point-bending experiments on tiny specimens (the validation runs are in
//! `examples/benchmark2026.rs` and docs/validation.md).

use std::f64::consts::PI;

use ldpm::lab::hydrostatic::{run_hydrostatic, HydrostaticTest};
use ldpm::lab::pressure::{boundary_faces, enclosed_volume, surface_area, unit_pressure_forces};
use ldpm::law::{Elastic, Ldpm2011Params};
use ldpm::math::Vec3;
use ldpm::mesostructure::Mesostructure;
use ldpm::solver::ExplicitOptions;
use ldpm::specimen::SpecimenSpec;

fn generate(shape: &str, size: &[f64], seed: u64) -> Mesostructure {
    let mut s = SpecimenSpec::benchmark_prism(1.0, 1.0, 1.0).unwrap();
    s.shape = ldpm::domain::Shape::parse(shape, size, None).unwrap();
    Mesostructure::generate(&s, seed).unwrap().0
}

/// Σ F and Σ r × F of the unit-pressure nodal forces, and the largest |F| component.
fn resultants(meso: &Mesostructure) -> (Vec3, Vec3, f64) {
    let f = unit_pressure_forces(&boundary_faces(meso));
    let x = &meso.nodes.positions;
    let sum: Vec3 = f.iter().map(|e| e.1).sum();
    let mom: Vec3 = f.iter().map(|(n, g)| x[*n as usize].cross(g)).sum();
    let big = f.iter().map(|e| e.1.amax()).fold(0.0, f64::max);
    (sum, mom, big)
}

#[test]
fn pressure_on_a_prism_is_closed_and_exact() {
    let (a, b, c) = (30.0, 40.0, 50.0);
    let meso = generate("prism", &[a, b, c], 5);
    let faces = boundary_faces(&meso);
    let area = 2.0 * (a * b + b * c + c * a);
    assert!((surface_area(&faces) - area).abs() < 1e-9 * area);
    let x = &meso.nodes.positions;
    let v = enclosed_volume(&faces, |i| x[i as usize]);
    assert!((v - a * b * c).abs() < 1e-9 * a * b * c);
    let (sum, mom, big) = resultants(&meso);
    assert!(sum.norm() < 1e-9 * big, "Σ F = {sum:?}");
    assert!(mom.norm() < 1e-9 * big * c, "Σ r × F = {mom:?}");
    // Every face is a boundary face of the box: its normal is ± an axis.
    assert!(faces.iter().all(|f| (f.normal.amax() - 1.0).abs() < 1e-9));
}

#[test]
fn pressure_on_a_cylinder_within_the_faceting() {
    let (d, h) = (40.0, 50.0);
    let meso = generate("cylinder", &[d, h], 7);
    let faces = boundary_faces(&meso);
    let r = 0.5 * d;
    let exact = PI * d * h + 2.0 * PI * r * r;
    let got = surface_area(&faces);
    // Inscribed triangles: slightly less than the true area (chords of the circle).
    assert!(
        got <= exact * (1.0 + 1e-12) && got > 0.97 * exact,
        "{got} vs {exact}"
    );
    let (sum, mom, big) = resultants(&meso);
    assert!(sum.norm() < 1e-9 * big, "Σ F = {sum:?}");
    assert!(mom.norm() < 1e-9 * big * h, "Σ r × F = {mom:?}");
}

#[test]
fn hydrostatic_elastic_cube_has_the_affine_bulk_modulus() {
    let meso = generate("prism", &[40.0, 40.0, 40.0], 3);
    let p = Ldpm2011Params::benchmark_2026();
    let law = Elastic::new(p.e0, p.alpha).unwrap();
    let test = HydrostaticTest::linear(20.0, 0.01, 100).unwrap();
    let opts = ExplicitOptions {
        mass_scaling: 400.0,
        damping_translation: 200.0,
        ..ExplicitOptions::default()
    };
    let r = run_hydrostatic(&meso, law, &test, opts).unwrap();
    // Affine: a uniform volumetric strain gives e_N = ε_V/3 on every facet, K = E0/3
    // (formulation §6.1); the relaxed lattice is a few % softer (docs/validation.md §6).
    let k_aff = p.e0 / 3.0;
    assert!(
        r.bulk_modulus > 0.85 * k_aff && r.bulk_modulus < 1.02 * k_aff,
        "K = {} vs E0/3 = {k_aff}",
        r.bulk_modulus
    );
    assert!(r.knee_pressure.is_none());
    // Self-equilibrated load: the restraint carries almost nothing.
    let total = 20.0 * r.surface_area;
    assert!(
        r.max_restraint_force < 0.01 * total,
        "{}",
        r.max_restraint_force
    );
    eprintln!(
        "K = {:.0} MPa (E0/3 = {k_aff:.0}), {} steps, {} nodes",
        r.bulk_modulus, r.steps, r.nodes
    );
    let last = r.curve.last().unwrap();
    assert!((last.stress - 20.0).abs() < 0.5);
}

#[test]
fn triaxial_confinement_raises_the_peak_deviator() {
    use ldpm::lab::triaxial::{run_triaxial, run_triaxial_observed, TriaxialTest};
    use ldpm::law::Ldpm2011;
    use ldpm::solver::{Observer, StepContext};
    /// What an observer of both phases sees: starts, finishes, (step, time) of every step.
    #[derive(Default)]
    struct Seen {
        starts: usize,
        finishes: usize,
        steps: Vec<(usize, f64)>,
    }
    impl Observer<Ldpm2011> for Seen {
        fn on_start(&mut self, _: &StepContext<'_, Ldpm2011>) {
            self.starts += 1;
        }
        fn on_step(&mut self, ctx: &StepContext<'_, Ldpm2011>) {
            self.steps.push((ctx.step, ctx.time));
        }
        fn on_finish(&mut self, _: &StepContext<'_, Ldpm2011>) {
            self.finishes += 1;
        }
    }
    let meso = generate("cylinder", &[40.0, 50.0], 4);
    let mut seen = Seen::default();
    let mut run = |sc: f64| {
        let test = TriaxialTest {
            confinement: sc,
            confinement_time: 0.005,
            hold_time: 0.001,
            velocity: 25.0,
            ramp_time: 0.002,
            end_time: 0.03,
            rows: 200,
        };
        let opts = ExplicitOptions {
            mass_scaling: 400.0,
            energy_every: 10,
            ..ExplicitOptions::default()
        };
        let law = Ldpm2011::new(Ldpm2011Params::benchmark_2026()).unwrap();
        if sc > 0.0 {
            let r = run_triaxial_observed(&meso, law, &test, opts, &mut seen).unwrap();
            (r, test.total_time())
        } else {
            (
                run_triaxial(&meso, law, &test, opts).unwrap(),
                test.total_time(),
            )
        }
    };
    let (free, _) = run(0.0);
    let (conf, total) = run(10.0);
    // The observer saw both phases on one clock: started and finished once, every step once,
    // in order, times increasing to the end of phase 2.
    assert_eq!((seen.starts, seen.finishes), (1, 1));
    assert_eq!(seen.steps.len(), conf.steps[0] + conf.steps[1]);
    for w in seen.steps.windows(2) {
        assert_eq!(w[1].0, w[0].0 + 1, "{w:?}");
        assert!(w[1].1 > w[0].1, "{w:?}");
    }
    let (_, t_end) = *seen.steps.last().unwrap();
    assert!((t_end - total).abs() < 3.0 * conf.dt, "{t_end} vs {total}");
    eprintln!(
        "peak deviator: σc = 0 → {:.1} MPa at ε {:.2e} (end/peak {:.2}), σc = 10 → {:.1} MPa at ε {:.2e} (end/peak {:.2}); steps {:?}",
        free.summary.peak_stress,
        free.summary.strain_at_peak,
        free.residual_ratio,
        conf.summary.peak_stress,
        conf.summary.strain_at_peak,
        conf.residual_ratio,
        conf.steps
    );
    assert!(free.confinement_curve.is_empty());
    let p_end = conf.confinement_curve.last().unwrap().stress;
    assert!((p_end - 10.0).abs() < 1e-9, "{p_end}");
    assert_eq!(conf.curve.len(), conf.lateral_strain.len());
    // The curve starts from the confined state: no deviator, no axial strain.
    assert!(conf.curve[0].stress.abs() < 1.0 && conf.curve[0].strain.abs() < 1e-9);
    assert!(free.summary.peak_stress > 10.0);
    assert!(conf.summary.peak_stress > free.summary.peak_stress);
    // Poisson expansion under axial compression.
    assert!(*free.lateral_strain.last().unwrap() > 0.0);
    // Not a cylinder on the z axis: rejected before any step.
    let prism = generate("prism", &[30.0, 30.0, 30.0], 1);
    let law = Ldpm2011::new(Ldpm2011Params::benchmark_2026()).unwrap();
    let test = TriaxialTest {
        confinement: 1.0,
        confinement_time: 0.001,
        hold_time: 0.0,
        velocity: 1.0,
        ramp_time: 0.001,
        end_time: 0.001,
        rows: 10,
    };
    let e = run_triaxial(&prism, law, &test, ExplicitOptions::default()).unwrap_err();
    assert!(e.to_string().contains("cylinder"), "{e}");
}

#[test]
fn notched_beam_bends_cracks_and_opens_its_mouth() {
    use ldpm::lab::bending::{run_bending, BendingTest};
    use ldpm::law::Ldpm2011;
    let t0 = std::time::Instant::now();
    // LX × LY (depth) × LZ (thickness), notch b = 8, a = 15 at x = 75.
    let meso = generate("notched-prism", &[150.0, 50.0, 30.0, 8.0, 15.0], 2);
    let gen_s = t0.elapsed().as_secs_f64();
    let test = BendingTest {
        span: 120.0,
        support_width: 10.0,
        load_width: 10.0,
        notch_width: 8.0,
        velocity: 12.0,
        end_time: 0.009,
        rows: 300,
        ..BendingTest::benchmark_2026(120.0)
    };
    let opts = ExplicitOptions {
        mass_scaling: 1600.0,
        energy_every: 10,
        ..ExplicitOptions::default()
    };
    let law = Ldpm2011::new(Ldpm2011Params::benchmark_2026()).unwrap();
    let r = run_bending(&meso, law, &test, opts).unwrap();
    let b = r.bending;
    eprintln!(
        "generation {gen_s:.2} s; {} nodes, {} steps in {:.2} s: peak {:.0} N at δ {:.3} mm, CMOD {:.4}; end P {:.0} N, CMOD {:.4} mm",
        r.nodes, r.steps, r.wall_seconds, b.peak_force, b.displacement_at_peak, b.cmod_at_peak, b.final_force, b.final_cmod
    );
    assert_eq!(r.cmod.len(), r.curve.len());
    assert!(b.peak_force > 0.0);
    // Past the peak: softening and an opening mouth.
    assert!(b.final_force < 0.8 * b.peak_force);
    assert!(b.final_cmod > b.cmod_at_peak && b.cmod_at_peak > 0.0);

    // `stop_below_peak_fraction = 0.8`: the same run ends at its first row below 0.8 × the
    // peak load, its rows those of the full run up to there.
    let stopping = BendingTest {
        stop_below_peak_fraction: 0.8,
        ..test.clone()
    };
    let law = Ldpm2011::new(Ldpm2011Params::benchmark_2026()).unwrap();
    let s = run_bending(&meso, law, &stopping, opts).unwrap();
    let k = r
        .curve
        .iter()
        .enumerate()
        .position(|(i, row)| {
            let peak = r.curve[..=i].iter().fold(0.0f64, |p, q| p.max(q.stress));
            row.strain > 0.0 && row.stress < 0.8 * peak
        })
        .expect("the full run falls below 0.8 of its peak");
    assert_eq!(s.curve.len(), k + 1);
    for (a, c) in r.curve.iter().zip(&s.curve) {
        assert_eq!(a.force.to_bits(), c.force.to_bits());
    }
    assert!(s.steps < r.steps);
}

#[test]
fn notched_core_on_elastic_arms_runs_and_opens() {
    use ldpm::lab::bending::{run_bending_with_arms, BendingTest, ElasticArm};
    use ldpm::law::Ldpm2011;
    // A small core (LX 60, depth 60, thickness 30, notch 8 × 20) between arms of its section.
    let meso = generate("notched-prism", &[60.0, 60.0, 30.0, 8.0, 20.0], 2);
    let arm = |left: bool| ElasticArm {
        length: 150.0,
        support: 140.0,
        depth: 60.0,
        thickness: 30.0,
        ..ElasticArm::study(left)
    };
    let test = BendingTest {
        load_width: 10.0,
        notch_width: 8.0,
        velocity: 20.0,
        end_time: 0.004,
        rows: 100,
        ..BendingTest::benchmark_2026(340.0)
    };
    let opts = ExplicitOptions {
        mass_scaling: 400.0,
        energy_every: 10,
        ..ExplicitOptions::default()
    };
    let law = Ldpm2011::new(Ldpm2011Params::benchmark_2026()).unwrap();
    let r = run_bending_with_arms(&meso, law, &test, [arm(true), arm(false)], opts).unwrap();
    let b = r.bending;
    eprintln!(
        "arms: {} nodes, {} steps in {:.2} s: peak {:.0} N at δ {:.4} mm; end P {:.0} N, CMOD {:.4} mm; face nodes {:?}",
        r.nodes, r.steps, r.wall_seconds, b.peak_force, b.displacement_at_peak, b.final_force, b.final_cmod, r.support_nodes
    );
    assert!(r.support_nodes[0] >= 3 && r.support_nodes[1] >= 3);
    assert!(b.peak_force > 0.0);
    // Bending opens the notch mouth.
    assert!(b.final_cmod > 0.0);
    assert!(r.summary.max_energy_error < 1e-6);
    // The load point has moved by the prescribed ½·v·t0 + v·(t − t0).
    let expect = 20.0 * (r.curve.last().unwrap().time - 0.001);
    assert!((r.curve.last().unwrap().displacement - expect).abs() < 1e-6 * expect.max(1.0));
}

#[test]
fn experiment_cases_parse_and_run_through_ldpm_run() {
    use ldpm::lab::case::Case;
    use ldpm::lab::run::run_case_with;
    use std::path::Path;
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/experiments");
    for name in ["hydrostatic", "triaxial", "three-point-bending"] {
        let path = root.join(format!("{name}.toml"));
        let text = std::fs::read_to_string(&path).unwrap();
        let case = Case::from_toml(&text, &path).unwrap();
        assert_eq!(case.test.kind.name(), name);
    }
    // Tiny versions run end to end.
    let dir = std::env::temp_dir().join(format!("ldpm-lab-exp-{}", std::process::id()));
    for (name, size, extra) in [
        (
            "hydrostatic",
            "[40.0, 40.0, 40.0]",
            "confinement = 20.0\nend_time = 0.002",
        ),
        (
            "triaxial",
            "[40.0, 50.0]",
            "confinement = 5.0\nconfinement_time = 0.0004\nhold_time = 0.0001\nvelocity = 20.0\n\
             end_time = 0.001",
        ),
        (
            "three-point-bending",
            "[60.0, 60.0, 30.0, 8.0, 20.0]",
            "end_time = 0.0004",
        ),
    ] {
        let path = root.join(format!("{name}.toml"));
        let text = std::fs::read_to_string(&path).unwrap();
        let text = text
            .lines()
            .filter(|l| {
                !["size", "confinement", "end_time", "velocity", "dir"]
                    .iter()
                    .any(|k| l.starts_with(k))
            })
            .map(|l| {
                if l.starts_with("kind = \"") && l.contains(name) {
                    format!("{l}\n{extra}")
                } else if l.starts_with("shape") {
                    format!("{l}\nsize = {size}")
                } else if l == "[output]" {
                    format!("{l}\ndir = \"{}\"", dir.join(name).display())
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        let case = Case::from_toml(&text, &path).unwrap();
        let mut finished = false;
        let mut sink = |r: &ldpm::solver::ProgressReport| finished |= r.finished;
        let out = run_case_with(&case, &text, &path, Some(&mut sink)).unwrap();
        assert_eq!(out.summary.test.name(), name);
        if name != "triaxial" {
            assert!(finished, "the {name} run feeds the progress sink");
        }
        assert!(out.summary.steps > 0 && out.curve_csv.exists());
        if name == "triaxial" {
            // The case's confinement_time and hold_time are used: the axial loading starts at
            // 0.5 ms and the platen has moved by the end.
            let rows = out.result.curve();
            let last = rows.last().unwrap();
            assert!(last.displacement > 0.0, "{last:?}");
        }
        if name == "three-point-bending" {
            let csv = std::fs::read_to_string(&out.curve_csv).unwrap();
            assert!(csv.lines().next().unwrap().ends_with(",cmod"), "{csv:.200}");
            // Every row has its CMOD (the live curve and the final file agree on the columns).
            for l in csv.lines().skip(1) {
                let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
                assert_eq!(v.len(), 11, "{l}");
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn elastic_beam_on_arms_has_the_timoshenko_midspan_stiffness() {
    use ldpm::lab::bending::{run_bending_with_arms, BendingTest, ElasticArm};
    // An un-notched elastic core 60 × 60 (depth) × 30 between arms of its section and of the
    // lattice's own modulus: a uniform simply supported beam of span S = 60 + 2·140 = 340 mm.
    let meso = generate("prism", &[60.0, 60.0, 30.0], 2);
    let p = Ldpm2011Params::benchmark_2026();
    let e_aff = p.e0 * (2.0 + 3.0 * p.alpha) / (4.0 + p.alpha);
    let (e, nu) = (0.96 * e_aff, (1.0 - p.alpha) / (4.0 + p.alpha));
    let arm = |left: bool| ElasticArm {
        young: e,
        poisson: nu,
        length: 150.0,
        support: 140.0,
        depth: 60.0,
        thickness: 30.0,
        ..ElasticArm::study(left)
    };
    // Slow, damped loading (first bending mode ≈ 5.7e3 rad/s; ≈ 5 periods to the end).
    let test = BendingTest {
        load_width: 10.0,
        velocity: 0.5,
        ramp_time: 0.002,
        end_time: 0.006,
        rows: 50,
        ..BendingTest::benchmark_2026(340.0)
    };
    let opts = ExplicitOptions {
        damping_translation: 5000.0,
        damping_rotation: 5000.0,
        ..ExplicitOptions::default()
    };
    let law = Elastic::new(p.e0, p.alpha).unwrap();
    let r = run_bending_with_arms(&meso, law, &test, [arm(true), arm(false)], opts).unwrap();
    let last = r.curve.last().unwrap();
    let k = last.force / last.displacement;
    // Timoshenko, midspan point load: δ/P = S³/(48 E I) + S/(4 κ G A).
    let (s, b, h): (f64, f64, f64) = (340.0, 30.0, 60.0);
    let i = b * h.powi(3) / 12.0;
    let g = e / (2.0 * (1.0 + nu));
    let kappa = 10.0 * (1.0 + nu) / (12.0 + 11.0 * nu);
    let k_beam = 1.0 / (s.powi(3) / (48.0 * e * i) + s / (4.0 * kappa * g * b * h));
    eprintln!(
        "P/δ = {k:.0} N/mm vs Timoshenko {k_beam:.0} ({:.3}); {} steps, {:.1} s",
        k / k_beam,
        r.steps,
        r.wall_seconds
    );
    assert!(k > 0.9 * k_beam && k < 1.1 * k_beam, "{k} vs {k_beam}");
}

#[test]
fn cmod_controlled_quasi_static_bending_follows_the_softening_branch() {
    use ldpm::lab::bending::{run_bending_cmod_quasi_static, BendingTest};
    use ldpm::law::Ldpm2011;
    use ldpm::solver::quasi_static::QuasiStaticOptions;
    let meso = generate("notched-prism", &[150.0, 50.0, 30.0, 8.0, 15.0], 2);
    let test = BendingTest {
        span: 120.0,
        support_width: 10.0,
        load_width: 10.0,
        notch_width: 8.0,
        ..BendingTest::benchmark_2026(120.0)
    };
    let law = Ldpm2011::new(Ldpm2011Params::benchmark_2026()).unwrap();
    let r =
        run_bending_cmod_quasi_static(&meso, law, &test, 0.1, 0.002, QuasiStaticOptions::default())
            .unwrap();
    let b = r.bending;
    eprintln!(
        "CMOD control: {} steps in {:.2} s: peak {:.0} N at δ {:.4} mm, CMOD {:.4}; end P {:.0} N at δ {:.4}, CMOD {:.4}",
        r.steps, r.wall_seconds, b.peak_force, b.displacement_at_peak, b.cmod_at_peak, b.final_force,
        r.curve.last().unwrap().displacement, b.final_cmod
    );
    assert!((b.final_cmod - 0.1).abs() < 1e-9);
    // CMOD grows monotonically; the load peaks inside the record and softens after it.
    assert!(r.cmod.windows(2).all(|w| w[1] > w[0]));
    assert!(b.cmod_at_peak > 0.0 && b.cmod_at_peak < 0.1);
    assert!(b.final_force < 0.95 * b.peak_force);
}
