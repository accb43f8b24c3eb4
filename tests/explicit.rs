//! Integration tests of the explicit central-difference solver (formulation §7.1).

#[path = "support/lattice.rs"]
mod lattice;
use lattice::*;
use ldpm::math::Vec6;
use ldpm::mechanics::{BoundaryConditions, Dof, History, Model, ModelOptions};
use ldpm::solver::{
    gershgorin_omega_max, power_omega_max, Explicit, ExplicitOptions, Observer, StepCheck,
    StepContext,
};

fn prism() -> Model<TestElastic> {
    // 20 × 20 × 50 mm, 2×2×5 cubes of 10 mm, 120 tets, 1440 facets.
    elastic_box([2, 2, 5], 10.0, 0.2, 3, ModelOptions::default())
}

fn initial_velocity(model: &Model<TestElastic>, seed: u64) -> Vec<Vec6> {
    let mut r = Mix(seed);
    model
        .positions()
        .iter()
        .map(|x| {
            let s = (std::f64::consts::PI * x.z / 50.0).sin();
            let mut v = Vec6::from_fn(|_, _| (2.0 * r.next() - 1.0) * 5.0);
            v[2] += 100.0 * s; // mm/s
            for c in 3..6 {
                v[c] *= 0.1; // rad/s
            }
            v
        })
        .collect()
}

/// Tracks the worst relative drift of E_kin + E_el from its initial value.
#[derive(Default)]
struct Conservation {
    e0: Option<f64>,
    worst: f64,
    worst_balance: f64,
    steps: usize,
}

impl<L: ldpm::law::FacetLaw> Observer<L> for Conservation {
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        let e = ctx.energy.kinetic + ctx.energy.elastic;
        let e0 = *self.e0.get_or_insert(e);
        self.worst = self.worst.max((e - e0).abs() / e0);
        self.worst_balance = self.worst_balance.max(ctx.energy.balance_error().abs());
        self.steps += 1;
    }
}

fn free_vibration(steps: usize) {
    let mut model = prism();
    let v0 = initial_velocity(&model, 1);
    let mut run = Explicit::new(
        &mut model,
        BoundaryConditions::new(),
        ExplicitOptions::default(),
    )
    .unwrap();
    let nn = model.n_nodes();
    run.set_initial(vec![Vec6::zeros(); nn], v0).unwrap();
    let mut obs = Conservation::default();
    let summary = run.run(&mut model, steps, &mut obs).unwrap();
    assert_eq!(summary.steps, steps);
    assert_eq!(obs.steps, steps);
    // Energy really moves between kinetic and elastic.
    assert!(summary.energy.elastic > 1e-3 * summary.energy.kinetic);
    assert!(obs.worst < 1e-3, "E_kin + E_el drift {}", obs.worst);
    assert!(obs.worst_balance < 1e-9, "balance {}", obs.worst_balance);
}

#[test]
fn free_vibration_conserves_energy() {
    free_vibration(10_000);
}

#[test]
#[ignore = "10^5 steps (issue 5 acceptance), ~10 s"]
fn free_vibration_conserves_energy_1e5_steps() {
    free_vibration(100_000);
}

#[test]
fn stable_at_estimate_and_diverges_at_1_5_critical() {
    let mut model = prism();
    let w_g = gershgorin_omega_max(&model);
    let w_p = power_omega_max(&model, 50_000, 1e-13).unwrap();
    // Gershgorin is an upper bound of the true ω_max.
    assert!(w_g >= w_p, "{w_g} < {w_p}");
    let dt_crit = 2.0 / w_p;
    let v0 = initial_velocity(&model, 2);
    let nn = model.n_nodes();

    // At the estimated step: stable, energy conserved.
    let mut m1 = model.clone();
    let mut run = Explicit::new(
        &mut m1,
        BoundaryConditions::new(),
        ExplicitOptions::default(),
    )
    .unwrap();
    assert!(run.dt() < dt_crit);
    run.set_initial(vec![Vec6::zeros(); nn], v0.clone())
        .unwrap();
    let mut obs = Conservation::default();
    run.run(&mut m1, 3000, &mut obs).unwrap();
    assert!(obs.worst < 1e-3);

    // At 1.5 × the true critical step: refused at construction by default (StepCheck::Critical)
    // and by StepCheck::Estimate, naming the step and the limits.
    for check in [StepCheck::Critical, StepCheck::Estimate] {
        let opts = ExplicitOptions {
            dt: Some(1.5 * dt_crit),
            step_check: check,
            ..Default::default()
        };
        match Explicit::new(&mut model.clone(), BoundaryConditions::new(), opts) {
            Err(ldpm::Error::InvalidParameter { name, reason, .. }) => {
                assert_eq!(name, "dt");
                let what = match check {
                    StepCheck::Critical => "critical step",
                    _ => "stable estimate",
                };
                assert!(reason.contains(what), "{reason}");
            }
            other => panic!("expected a refusal, got {:?}", other.map(|_| ())),
        }
    }
    // Between the Gershgorin estimate and the critical step: accepted by StepCheck::Critical
    // (the estimate is an upper bound on ω_max, the step is stable), refused by Estimate.
    let between = 0.5 * (2.0 / w_g + dt_crit);
    assert!(between > 2.0 / w_g && between < dt_crit);
    let opts = |check| ExplicitOptions {
        dt: Some(between),
        step_check: check,
        ..Default::default()
    };
    let mut m2 = model.clone();
    let mut run = Explicit::new(
        &mut m2,
        BoundaryConditions::new(),
        opts(StepCheck::Critical),
    )
    .unwrap();
    run.set_initial(vec![Vec6::zeros(); nn], v0.clone())
        .unwrap();
    run.run(&mut m2, 3000, &mut ()).unwrap();
    assert!(Explicit::new(
        &mut model.clone(),
        BoundaryConditions::new(),
        opts(StepCheck::Estimate)
    )
    .is_err());

    // Forced (StepCheck::Off): the blow-up guard stops it, long before the values overflow.
    let opts = ExplicitOptions {
        dt: Some(1.5 * dt_crit),
        step_check: StepCheck::Off,
        ..Default::default()
    };
    let mut run = Explicit::new(&mut model, BoundaryConditions::new(), opts).unwrap();
    run.set_initial(vec![Vec6::zeros(); nn], v0).unwrap();
    match run.run(&mut model, 5000, &mut ()) {
        Err(ldpm::Error::Diverged {
            step,
            message,
            facet,
            node,
            ..
        }) => {
            assert!(step < 5000);
            // The guard names the node it caught, not a facet.
            assert!(facet.is_none());
            let node = node.expect("the blow-up guard names a node");
            assert!(node < nn, "{node}");
            assert!(message.contains(&format!("node {node}")), "{message}");
            assert!(
                message.contains("kinetic energy") || message.contains("moved by"),
                "{message}"
            );
        }
        other => panic!("expected divergence, got {other:?}"),
    }
    let q_max = run
        .q()
        .iter()
        .map(|q| q.fixed_rows::<3>(0).amax())
        .fold(0.0, f64::max);
    let size = 2.0
        * model
            .positions()
            .iter()
            .map(|p| p.amax())
            .fold(0.0, f64::max);
    assert!(q_max < 2.0 * size, "stopped only at |q| = {q_max:e} mm");
}

#[test]
fn energy_error_sees_an_unstable_run_that_the_identity_does_not() {
    // Without the guard, at 1.2 × the critical step: the leapfrog identity (balance_error)
    // still holds to rounding while the admissible balance (energy_error) is off by O(1).
    let mut model = prism();
    let w_p = power_omega_max(&model, 50_000, 1e-13).unwrap();
    let opts = ExplicitOptions {
        dt: Some(1.2 * 2.0 / w_p),
        step_check: StepCheck::Off,
        blowup_guard: false,
        ..Default::default()
    };
    let nn = model.n_nodes();
    let v0 = initial_velocity(&model, 2);
    let mut run = Explicit::new(&mut model, BoundaryConditions::new(), opts).unwrap();
    run.set_initial(vec![Vec6::zeros(); nn], v0).unwrap();
    let mut worst: (f64, f64) = (0.0, 0.0);
    for _ in 0..400 {
        if run.step(&mut model, &mut ()).is_err() {
            break;
        }
        let e = run.energy();
        worst = (
            worst.0.max(e.balance_error().abs()),
            worst.1.max(e.energy_error().abs()),
        );
    }
    assert!(worst.0 < 1e-6, "identity {}", worst.0);
    assert!(worst.1 > 0.1, "admissible balance {}", worst.1);
}

#[test]
fn uniform_body_force_gives_exact_parabola() {
    // F_i = m_i g on every x translation: rigid motion, no internal force, x = ½ g t² exactly
    // (the leapfrog is exact for constant acceleration), W_ext = ΔE_kin.
    let mut model = prism();
    let g = 9810.0; // mm/s²
    let mut bc = BoundaryConditions::new();
    for (n, m) in model.masses().lumped.clone().iter().enumerate() {
        bc.force(n as u32, Dof::Ux, History::Constant(m[0] * g));
    }
    let opts = ExplicitOptions {
        dt: Some(1e-6),
        ..Default::default()
    };
    let mut run = Explicit::new(&mut model, bc, opts).unwrap();
    let s = run.run(&mut model, 200, &mut ()).unwrap();
    let t = s.time;
    for q in run.q() {
        assert!((q[0] - 0.5 * g * t * t).abs() < 1e-12 * (0.5 * g * t * t));
        assert!(q[1].abs() < 1e-18 && q[3].abs() < 1e-15);
    }
    let e = s.energy;
    assert!(e.internal_work.abs() < 1e-12 * e.external_work);
    assert!(e.balance_error().abs() < 1e-10);
}

#[test]
fn damping_decays_rigid_velocity_geometrically() {
    // Free rigid translation with mass-proportional damping c: V⁺ = (1 − cΔt) V⁻.
    let mut model = prism();
    let (c, dt, v0) = (1000.0, 1e-6, 50.0);
    let opts = ExplicitOptions {
        dt: Some(dt),
        damping_translation: c,
        ..Default::default()
    };
    let mut run = Explicit::new(&mut model, BoundaryConditions::new(), opts).unwrap();
    let nn = model.n_nodes();
    let v = vec![Vec6::new(0.0, v0, 0.0, 0.0, 0.0, 0.0); nn];
    run.set_initial(vec![Vec6::zeros(); nn], v).unwrap();
    let n = 100;
    let s = run.run(&mut model, n, &mut ()).unwrap();
    let expect = v0 * (1.0 - c * dt).powi(n as i32);
    for vel in run.velocities() {
        assert!((vel[1] - expect).abs() < 1e-10 * v0);
    }
    // All kinetic energy lost went into damping work.
    assert!(s.energy.damping_work > 0.0);
    assert!(s.energy.balance_error().abs() < 1e-10);
}

#[test]
fn velocity_ramp_and_reactions() {
    // Bottom face fixed, top face pulled along z with a constant-acceleration start: the top
    // follows ∫v exactly and, loaded slowly with damping, the reactions balance.
    let mut model = elastic_box([2, 2, 4], 10.0, 0.2, 5, ModelOptions::default());
    let mut bc = BoundaryConditions::new();
    let ramp = History::Ramp {
        value: 10.0,
        t0: 2e-4,
    };
    let (mut top, mut bottom) = (vec![], vec![]);
    for (n, x) in model.positions().iter().enumerate() {
        if x.z < 1e-9 {
            // fix_node returns the six constraints in the order of Dof::ALL.
            bottom.push(bc.fix_node(n as u32).start + Dof::Uz.index());
        } else if (x.z - 40.0).abs() < 1e-9 {
            top.push(bc.velocity(n as u32, Dof::Uz, ramp.clone()));
        }
    }
    let opts = ExplicitOptions {
        damping_translation: 1e5,
        damping_rotation: 1e5,
        ..Default::default()
    };
    let mut run = Explicit::new(&mut model, bc, opts).unwrap();
    let s = run.run_until(&mut model, 6e-4, &mut ()).unwrap();
    let u_top = ramp.integral(s.time);
    for (n, x) in model.positions().iter().enumerate() {
        if (x.z - 40.0).abs() < 1e-9 {
            assert!((run.q()[n][2] - u_top).abs() < 1e-12 * u_top);
        }
        if x.z < 1e-9 {
            assert_eq!(run.q()[n], Vec6::zeros());
        }
    }
    let r = run.reactions();
    let bc = run.boundary_conditions();
    let r_top: f64 = top.iter().map(|&c| r[c]).sum();
    assert!(bottom.iter().all(|&c| bc.constraints[c].dof == Dof::Uz));
    let r_bot: f64 = bottom.iter().map(|&c| r[c]).sum();
    assert!(r_top > 0.0, "pulling needs a positive force: {r_top}");
    assert!((r_top + r_bot).abs() < 0.02 * r_top, "{r_top} vs {r_bot}");
    // Order of magnitude: between the affine (uniform strain) and zero-ν estimates,
    // E ≈ E0 (2 + 3α)/(4 + α) (§6.1) over 20×20 mm, strain u/40.
    let e_affine = 30_000.0 * (2.0 + 0.75) / 4.25;
    let f_affine = e_affine * 400.0 * u_top / 40.0;
    assert!(
        r_top > 0.5 * f_affine && r_top < 1.5 * f_affine,
        "{r_top} vs {f_affine}"
    );
    assert!(s.energy.balance_error().abs() < 1e-9);
    assert!(s.energy.external_work > 0.0);
}

#[test]
fn prescribed_displacement_is_followed() {
    let mut model = prism();
    let h = History::Table(vec![(0.0, 0.0), (1e-4, 1e-3), (2e-4, -5e-4)]);
    let mut bc = BoundaryConditions::new();
    bc.displacement(0, Dof::Ux, h.clone());
    bc.displacement(0, Dof::Rz, h.clone());
    let opts = ExplicitOptions {
        dt: Some(1e-6),
        ..Default::default()
    };
    let mut run = Explicit::new(&mut model, bc, opts).unwrap();
    for _ in 0..150 {
        run.step(&mut model, &mut ()).unwrap();
        let t = run.time();
        assert!((run.q()[0][0] - h.value(t)).abs() < 1e-15);
        assert!((run.q()[0][5] - h.value(t)).abs() < 1e-15);
    }
}

#[test]
fn mass_scaling_doubles_the_step_for_four() {
    let mut m1 = prism();
    let mut m4 = prism();
    let r1 = Explicit::new(
        &mut m1,
        BoundaryConditions::new(),
        ExplicitOptions::default(),
    )
    .unwrap();
    let opts = ExplicitOptions {
        mass_scaling: 4.0,
        ..Default::default()
    };
    let r4 = Explicit::new(&mut m4, BoundaryConditions::new(), opts).unwrap();
    assert!((r4.dt() / r1.dt() - 2.0).abs() < 1e-12);
    assert_eq!(r4.summary().mass_scaling, 4.0);
    assert!((m4.masses().lumped[0][0] / m1.masses().lumped[0][0] - 4.0).abs() < 1e-14);
    // Invalid options are rejected by name.
    let bad = ExplicitOptions {
        mass_scaling: 0.5,
        ..Default::default()
    };
    let err = Explicit::new(&mut m1, BoundaryConditions::new(), bad).unwrap_err();
    assert!(err.to_string().contains("mass_scaling"));
}

#[test]
fn observer_can_stop_the_run() {
    struct StopAt(usize, usize);
    impl<L: ldpm::law::FacetLaw> Observer<L> for StopAt {
        fn on_step(&mut self, _: &StepContext<'_, L>) {
            self.1 += 1;
        }
        fn should_stop(&mut self, ctx: &StepContext<'_, L>) -> bool {
            ctx.step == self.0
        }
    }
    let mut model = prism();
    let mut run = Explicit::new(
        &mut model,
        BoundaryConditions::new(),
        ExplicitOptions::default(),
    )
    .unwrap();
    let mut obs = StopAt(10, 0);
    let s = run.run(&mut model, 100, &mut obs).unwrap();
    assert_eq!(s.steps, 11);
    assert_eq!(obs.1, 11);
}

#[cfg(feature = "parallel")]
#[test]
fn explicit_run_bit_identical_for_1_and_2_threads() {
    let go = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            // 8×8×8 cubes: 36 864 facets, several chunks per thread.
            let mut model = elastic_box([8, 8, 8], 5.0, 0.2, 9, ModelOptions::default());
            let v0 = initial_velocity(&model, 4);
            let nn = model.n_nodes();
            let mut run = Explicit::new(
                &mut model,
                BoundaryConditions::new(),
                ExplicitOptions::default(),
            )
            .unwrap();
            run.set_initial(vec![Vec6::zeros(); nn], v0).unwrap();
            let s = run.run(&mut model, 50, &mut ()).unwrap();
            (run.q().to_vec(), s.energy)
        })
    };
    let (q1, e1) = go(1);
    let (q2, e2) = go(2);
    assert!(q1.iter().zip(&q2).all(|(a, b)| a
        .iter()
        .zip(b.iter())
        .all(|(x, y)| x.to_bits() == y.to_bits())));
    assert_eq!(e1.elastic.to_bits(), e2.elastic.to_bits());
    assert_eq!(e1.internal_work.to_bits(), e2.internal_work.to_bits());
}

/// A softening tension run with the LDPM 2011 law: bottom fixed, top pulled fast enough to
/// crack within a few hundred steps.
fn tension_run() -> (
    Model<ldpm::law::Ldpm2011>,
    BoundaryConditions,
    ExplicitOptions,
) {
    use ldpm::law::{Ldpm2011, Ldpm2011Params};
    let law = Ldpm2011::new(Ldpm2011Params::benchmark_2026()).unwrap();
    let model = box_model(law, [2, 2, 4], 10.0, 0.2, 5, ModelOptions::default());
    let mut bc = BoundaryConditions::new();
    for (n, x) in model.positions().iter().enumerate() {
        if x.z < 1e-9 {
            bc.fix_node(n as u32);
        } else if (x.z - 40.0).abs() < 1e-9 {
            bc.velocity(
                n as u32,
                Dof::Uz,
                History::Ramp {
                    value: 2000.0,
                    t0: 2e-5,
                },
            );
        }
    }
    let opts = ExplicitOptions {
        damping_translation: 2e4,
        damping_rotation: 2e4,
        ..Default::default()
    };
    (model, bc, opts)
}

#[test]
fn restart_from_checkpoint_is_bit_identical() {
    let steps = 400;
    // Uninterrupted.
    let (mut m_a, bc, opts) = tension_run();
    let mut a = Explicit::new(&mut m_a, bc.clone(), opts).unwrap();
    a.run(&mut m_a, steps, &mut ()).unwrap();
    // Interrupted at half way, through JSON.
    let (mut m_b, _, _) = tension_run();
    let mut b = Explicit::new(&mut m_b, bc, opts).unwrap();
    b.run(&mut m_b, steps / 2, &mut ()).unwrap();
    let json = serde_json::to_string(&b.checkpoint(&m_b).unwrap()).unwrap();
    drop((b, m_b));
    let (mut m_c, _, _) = tension_run();
    let ckpt: ldpm::solver::ExplicitCheckpoint<_> = serde_json::from_str(&json).unwrap();
    let back = serde_json::to_string(&ckpt).unwrap();
    assert_eq!(back, json, "JSON round trip of the checkpoint is not exact");
    let mut c = Explicit::restore(&mut m_c, ckpt).unwrap();
    c.run(&mut m_c, steps - steps / 2, &mut ()).unwrap();
    assert_eq!(c.steps(), a.steps());
    assert!(a.q().iter().zip(c.q()).all(|(x, y)| x
        .iter()
        .zip(y.iter())
        .all(|(p, q)| p.to_bits() == q.to_bits())));
    assert_eq!(
        serde_json::to_string(m_a.committed_states()).unwrap(),
        serde_json::to_string(m_c.committed_states()).unwrap()
    );
    assert_eq!(
        serde_json::to_string(a.energy()).unwrap(),
        serde_json::to_string(c.energy()).unwrap()
    );
    // The run did crack (energy dissipated) and the balance holds.
    let e = a.energy();
    assert!(e.dissipated > 0.0, "no dissipation: {e:?}");
    assert!(e.balance_error().abs() < 5e-3, "{}", e.balance_error());
}

#[test]
fn block_masses_free_vibration_conserves_energy_and_momentum() {
    use ldpm::solver::MassKind;
    let mut model = elastic_box_block([2, 2, 5], 10.0, 0.2, 3);
    // diag(block) = lumped (support masses), and the block is not diagonal.
    let b0 = model.masses().block.as_ref().unwrap()[13];
    let l0 = model.masses().lumped[13];
    assert!((b0.diagonal() - l0).norm() < 1e-12 * l0.norm());
    assert!(b0[(0, 4)].abs() > 1e-3 * (b0[(0, 0)] * b0[(4, 4)]).sqrt());
    let v0 = initial_velocity(&model, 6);
    let nn = model.n_nodes();
    let lumped = Explicit::new(
        &mut model.clone(),
        BoundaryConditions::new(),
        ExplicitOptions::default(),
    )
    .unwrap();
    let opts = ExplicitOptions {
        mass: MassKind::Block,
        ..Default::default()
    };
    let mut run = Explicit::new(&mut model, BoundaryConditions::new(), opts).unwrap();
    assert!(run.stable_dt() <= lumped.stable_dt());
    run.set_initial(vec![Vec6::zeros(); nn], v0).unwrap();
    let blocks = model.masses().block.clone().unwrap();
    let momentum = |v: &[Vec6]| -> ldpm::math::Vec3 {
        v.iter()
            .zip(&blocks)
            .map(|(v, m)| {
                let p = m * v;
                ldpm::math::Vec3::new(p[0], p[1], p[2])
            })
            .sum()
    };
    // Momentum after the half-step start (internal forces sum to zero, so it is unchanged).
    run.step(&mut model, &mut ()).unwrap();
    let p0 = momentum(run.velocities());
    let mut obs = Conservation::default();
    run.run(&mut model, 5000, &mut obs).unwrap();
    assert!(obs.worst < 1e-3, "E_kin + E_el drift {}", obs.worst);
    let p1 = momentum(run.velocities());
    assert!((p1 - p0).norm() < 1e-9 * p0.norm(), "{p0} → {p1}");
}

#[test]
fn block_masses_with_constraints_follow_the_motion() {
    use ldpm::mechanics::nodes_on_plane;
    use ldpm::solver::MassKind;
    let mut model = elastic_box_block([2, 2, 4], 10.0, 0.2, 5);
    let bottom = nodes_on_plane(model.positions(), 2, 0.0, 1e-9);
    let top = nodes_on_plane(model.positions(), 2, 40.0, 1e-9);
    let ramp = History::Ramp {
        value: 10.0,
        t0: 2e-4,
    };
    let mut bc = BoundaryConditions::new();
    bc.fix_nodes(&bottom);
    bc.velocity_on(&top, Dof::Uz, &ramp);
    let opts = ExplicitOptions {
        damping_translation: 1e5,
        damping_rotation: 1e5,
        mass: MassKind::Block,
        ..Default::default()
    };
    let mut run = Explicit::new(&mut model, bc, opts).unwrap();
    let s = run.run_until(&mut model, 6e-4, &mut ()).unwrap();
    let u = ramp.integral(s.time);
    for &n in &top {
        assert!((run.q()[n as usize][2] - u).abs() < 1e-12 * u);
    }
    for &n in &bottom {
        assert_eq!(run.q()[n as usize], Vec6::zeros());
    }
    let r = run.reactions();
    let nb = 6 * bottom.len();
    let r_bot: f64 = (0..bottom.len()).map(|k| r[6 * k + 2]).sum();
    let r_top: f64 = r[nb..].iter().sum();
    assert!(
        r_top > 0.0 && (r_top + r_bot).abs() < 0.02 * r_top,
        "{r_top} {r_bot}"
    );
    assert!(s.energy.balance_error().abs() < 1e-9);
    // Without block masses in the model, Block is refused by name.
    let mut plain = prism();
    let err = Explicit::new(&mut plain, BoundaryConditions::new(), opts).unwrap_err();
    assert!(err.to_string().contains("mass"), "{err}");
}

#[test]
fn softening_run_energy_balance_after_first_tenth() {
    // Issue 5: balance error < 0.5 % after the first 10 % of an explicit softening run.
    struct Balance {
        after: usize,
        worst: f64,
    }
    impl<L: ldpm::law::FacetLaw> Observer<L> for Balance {
        fn on_step(&mut self, ctx: &StepContext<'_, L>) {
            if ctx.step >= self.after {
                self.worst = self.worst.max(ctx.energy.balance_error().abs());
            }
        }
    }
    let (mut model, bc, opts) = tension_run();
    let mut run = Explicit::new(&mut model, bc, opts).unwrap();
    let steps = 600;
    let mut obs = Balance {
        after: steps / 10,
        worst: 0.0,
    };
    let s = run.run(&mut model, steps, &mut obs).unwrap();
    assert!(obs.worst < 5e-3, "balance {}", obs.worst);
    // Softening happened: energy dissipated, and W_int exceeds the stored elastic energy.
    assert!(s.energy.dissipated > 0.0);
    assert!(s.energy.internal_work > s.energy.elastic);
}

#[test]
fn sliding_and_bonded_platens() {
    use ldpm::mechanics::{nodes_on_plane, resultant, Prescribed};
    let go = |bonded: bool| {
        let mut model = elastic_box([3, 3, 4], 10.0, 0.2, 2, ModelOptions::default());
        let bottom = nodes_on_plane(model.positions(), 2, 0.0, 1e-9);
        let top = nodes_on_plane(model.positions(), 2, 40.0, 1e-9);
        let down = Prescribed::Velocity(History::Ramp {
            value: -10.0,
            t0: 2e-4,
        });
        let still = Prescribed::Displacement(History::Constant(0.0));
        let mut bc = BoundaryConditions::new();
        let (it, ib) = if bonded {
            (
                bc.bonded_platen(&top, Dof::Uz, &down),
                bc.bonded_platen(&bottom, Dof::Uz, &still),
            )
        } else {
            let it = bc.sliding_platen(&top, Dof::Uz, &down);
            let ib = bc.sliding_platen(&bottom, Dof::Uz, &still);
            // Remove rigid-body modes of the sliding specimen: one bottom corner pinned in x, y,
            // a second one in y.
            bc.fix(bottom[0], Dof::Ux);
            bc.fix(bottom[0], Dof::Uy);
            bc.fix(bottom[3], Dof::Uy);
            (it, ib)
        };
        let opts = ExplicitOptions {
            damping_translation: 1e5,
            damping_rotation: 1e5,
            ..Default::default()
        };
        let mut run = Explicit::new(&mut model, bc, opts).unwrap();
        run.run_until(&mut model, 6e-4, &mut ()).unwrap();
        let r = run.reactions();
        let (ft, fb) = (resultant(r, &it), resultant(r, &ib));
        // Lateral expansion: mean outward x displacement of the x = 30 face at mid-height.
        let side = nodes_on_plane(model.positions(), 0, 30.0, 1e-9);
        let ux: f64 = side.iter().map(|&n| run.q()[n as usize][0]).sum::<f64>()
            - nodes_on_plane(model.positions(), 0, 0.0, 1e-9)
                .iter()
                .map(|&n| run.q()[n as usize][0])
                .sum::<f64>();
        (ft, fb, ux / side.len() as f64)
    };
    let (ft_s, fb_s, ux_s) = go(false);
    let (ft_b, fb_b, _) = go(true);
    // Compression: the top platen pushes down (negative reaction), the bottom one balances it.
    assert!(ft_s < 0.0 && ft_b < 0.0);
    assert!((ft_s + fb_s).abs() < 0.02 * ft_s.abs());
    assert!((ft_b + fb_b).abs() < 0.02 * ft_b.abs());
    // Bonded platens restrain the lateral expansion: stiffer than sliding ones.
    assert!(ft_b.abs() > ft_s.abs(), "{ft_b} vs {ft_s}");
    // Sliding platens let the specimen expand laterally (ν > 0 for α < 1, §6.1).
    assert!(ux_s > 0.0, "{ux_s}");
}

#[test]
fn a_second_explicit_new_does_not_compound_the_mass_scaling() {
    let mut model = prism();
    let m0 = model.masses().lumped[0][0];
    let opts = ExplicitOptions {
        mass_scaling: 100.0,
        ..Default::default()
    };
    let first = Explicit::new(&mut model, BoundaryConditions::new(), opts).unwrap();
    assert!(model.masses_scaled());
    // Again with scaling: refused, the masses stay ×100 (not ×10 000).
    let err = Explicit::new(&mut model, BoundaryConditions::new(), opts).unwrap_err();
    assert!(err.to_string().contains("already scaled"), "{err}");
    let selective = ExplicitOptions {
        target_time_step: Some(2.0 * first.dt()),
        ..Default::default()
    };
    assert!(Explicit::new(&mut model, BoundaryConditions::new(), selective).is_err());
    assert_eq!(model.masses().lumped[0][0], 100.0 * m0);
    // Without scaling: the scaled masses as they are, the same step.
    let second = Explicit::new(
        &mut model,
        BoundaryConditions::new(),
        ExplicitOptions::default(),
    )
    .unwrap();
    assert_eq!(second.dt(), first.dt());
    assert_eq!(model.masses().lumped[0][0], 100.0 * m0);
}
