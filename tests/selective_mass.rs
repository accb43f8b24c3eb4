//! Selective (nodal) mass scaling to a target time step (`ExplicitOptions::target_time_step`,
//! docs/solver.md "Selective mass scaling"), on a Kuhn box with one deliberately thin cell
//! layer (0.5 mm against 10 mm), whose nodes set the natural stable step.

#[path = "support/lattice.rs"]
mod lattice;
use lattice::*;
use ldpm::math::{Mat6, Vec3, Vec6};
use ldpm::mechanics::{BoundaryConditions, Model, ModelOptions, RigidTie};
use ldpm::solver::{
    gershgorin_omega_max, power_omega_max, stable_time_step, Explicit, ExplicitOptions, MassKind,
    Observer, StepContext,
};

/// 20 × 20 × 40.5 mm: 2×2×5 cubes of 10 mm with the first layer (z ∈ [0, 10]) squeezed to
/// 0.5 mm (an affine map per layer, so the Kuhn tets stay valid).
fn graded() -> Model<TestElastic> {
    let (mut pos, tets) = kuhn_box([2, 2, 5], 10.0, 0.0, 3);
    for p in &mut pos {
        p.z = if p.z <= 10.0 {
            0.05 * p.z
        } else {
            0.5 + (p.z - 10.0)
        };
    }
    elastic_model(pos, tets, ModelOptions::default())
}

/// The same box without the thin layer (all cubes 10 mm).
fn uniform() -> Model<TestElastic> {
    elastic_box([2, 2, 5], 10.0, 0.0, 3, ModelOptions::default())
}

fn velocities(model: &Model<TestElastic>, seed: u64) -> Vec<Vec6> {
    let mut r = Mix(seed);
    model
        .positions()
        .iter()
        .map(|_| {
            let mut v = Vec6::from_fn(|_, _| (2.0 * r.next() - 1.0) * 50.0); // mm/s
            for c in 3..6 {
                v[c] *= 0.1; // rad/s
            }
            v
        })
        .collect()
}

/// Worst relative drift of E_kin + E_el (no external work, no damping).
#[derive(Default)]
struct Drift {
    e0: Option<f64>,
    worst: f64,
}

impl<L: ldpm::law::FacetLaw> Observer<L> for Drift {
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        let e = ctx.energy.kinetic + ctx.energy.elastic;
        let e0 = *self.e0.get_or_insert(e);
        self.worst = self.worst.max((e - e0).abs() / e0);
    }
}

/// A target between the thin layer's step and the bulk's: 0.5 × the uniform box's estimate.
fn target() -> (f64, f64) {
    let natural = stable_time_step(&graded(), 0.85).unwrap();
    let bulk = stable_time_step(&uniform(), 0.85).unwrap();
    (natural, 0.5 * bulk)
}

#[test]
fn the_thin_layer_sets_a_much_shorter_step() {
    let (natural, target) = target();
    assert!(natural < 0.25 * target, "{natural} vs {target}");
}

#[test]
fn scaled_step_reaches_the_target_and_bounds_the_true_omega() {
    let (_, target) = target();
    let original = graded();
    let mut model = original.clone();
    let opts = ExplicitOptions {
        target_time_step: Some(target),
        ..Default::default()
    };
    let run = Explicit::new(&mut model, BoundaryConditions::new(), opts).unwrap();
    // The estimate after scaling reaches the target (1e-12: the factors' rounding margin).
    assert!(
        run.dt() >= target * (1.0 - 1e-12),
        "{} < {target}",
        run.dt()
    );
    assert!(opts.safety * 2.0 / gershgorin_omega_max(&model) >= target * (1.0 - 1e-12));
    // The true ω_max of the scaled model: 2/ω_max ≥ target (the safety factor is spare).
    let w = power_omega_max(&model, 50_000, 1e-12).unwrap();
    assert!(2.0 / w >= target, "2/ω_max = {} < {target}", 2.0 / w);
    assert!(opts.safety * 2.0 / w >= target);
    // Only nodes of the thin layer (z ≤ 0.5 mm) are scaled; all others keep their masses bit
    // for bit; the scaled ones only gain mass, translations and rotations in one ratio.
    let s = run.summary();
    assert!(s.scaled_nodes > 0 && s.scaled_nodes < model.n_nodes());
    let mut added = 0.0;
    let mut count = 0;
    for (n, (a, b)) in original
        .masses()
        .lumped
        .iter()
        .zip(&model.masses().lumped)
        .enumerate()
    {
        if a == b {
            continue;
        }
        count += 1;
        assert!(model.positions()[n].z <= 0.5 + 1e-9, "node {n} scaled");
        let f = b[0] / a[0];
        assert!(f > 1.0);
        for c in 0..6 {
            assert!((b[c] / a[c] - f).abs() <= 1e-14 * f);
        }
        added += b[0] - a[0];
    }
    assert_eq!(count, s.scaled_nodes);
    assert!((s.added_mass - added).abs() <= 1e-12 * added);
    let total: f64 = original.masses().lumped.iter().map(|m| m[0]).sum();
    assert!((s.added_mass_fraction - added / total).abs() <= 1e-12);
    assert_eq!(s.target_time_step, Some(target));
}

#[test]
fn no_node_changes_when_the_natural_step_meets_the_target() {
    let original = uniform();
    let natural = stable_time_step(&original, 0.85).unwrap();
    for target in [0.999 * natural, 0.5 * natural] {
        let mut model = original.clone();
        let opts = ExplicitOptions {
            target_time_step: Some(target),
            ..Default::default()
        };
        let run = Explicit::new(&mut model, BoundaryConditions::new(), opts).unwrap();
        assert_eq!(run.scaled_nodes(), 0);
        assert_eq!(run.added_mass(), 0.0);
        assert!(model
            .masses()
            .lumped
            .iter()
            .zip(&original.masses().lumped)
            .all(|(a, b)| a
                .iter()
                .zip(b.iter())
                .all(|(x, y)| x.to_bits() == y.to_bits())));
        assert!((run.dt() - natural).abs() <= 1e-14 * natural);
    }
}

#[test]
fn stable_at_the_target_with_scaling_diverges_without() {
    let (_, target) = target();
    let v0 = |m: &Model<TestElastic>| velocities(m, 7);
    // With selective scaling, at dt = the target: stable, energy conserved.
    let mut model = graded();
    let nn = model.n_nodes();
    let opts = ExplicitOptions {
        dt: Some(target),
        target_time_step: Some(target),
        ..Default::default()
    };
    let mut run = Explicit::new(&mut model, BoundaryConditions::new(), opts).unwrap();
    run.set_initial(vec![Vec6::zeros(); nn], v0(&model))
        .unwrap();
    let mut drift = Drift::default();
    run.run(&mut model, 5000, &mut drift).unwrap();
    assert!(drift.worst < 1e-2, "E_kin + E_el drift {}", drift.worst);
    // The same step on the physical masses: refused at construction (above the critical
    // step) and, forced, stopped by the blow-up guard.
    let mut model = graded();
    let opts = ExplicitOptions {
        dt: Some(target),
        ..Default::default()
    };
    match Explicit::new(&mut model.clone(), BoundaryConditions::new(), opts) {
        Err(ldpm::Error::InvalidParameter { name, reason, .. }) => {
            assert_eq!(name, "dt");
            assert!(reason.contains("critical step"), "{reason}");
        }
        other => panic!("expected a refusal, got {:?}", other.map(|_| ())),
    }
    let opts = ExplicitOptions {
        step_check: ldpm::solver::StepCheck::Off,
        ..opts
    };
    let mut run = Explicit::new(&mut model, BoundaryConditions::new(), opts).unwrap();
    run.set_initial(vec![Vec6::zeros(); nn], v0(&model))
        .unwrap();
    match run.run(&mut model, 5000, &mut ()) {
        Err(ldpm::Error::Diverged { step, .. }) => assert!(step < 5000),
        other => panic!("expected divergence, got {other:?}"),
    }
}

#[test]
fn combines_with_uniform_scaling_applied_first() {
    let (_, target) = target();
    let original = graded();
    let mut model = original.clone();
    let opts = ExplicitOptions {
        mass_scaling: 4.0,
        target_time_step: Some(target),
        ..Default::default()
    };
    let run = Explicit::new(&mut model, BoundaryConditions::new(), opts).unwrap();
    assert!(run.dt() >= target * (1.0 - 1e-12));
    // Uniform × 4 doubles the step of every node, so fewer nodes need the selective factor
    // than without it; the unscaled ones carry exactly 4 × their mass.
    let mut m1 = original.clone();
    let alone = Explicit::new(
        &mut m1,
        BoundaryConditions::new(),
        ExplicitOptions {
            target_time_step: Some(target),
            ..Default::default()
        },
    )
    .unwrap();
    assert!(run.scaled_nodes() <= alone.scaled_nodes());
    let mut plain = 0;
    for (a, b) in original.masses().lumped.iter().zip(&model.masses().lumped) {
        if b[0] == 4.0 * a[0] {
            plain += 1;
        } else {
            assert!(b[0] > 4.0 * a[0]);
        }
    }
    assert_eq!(plain + run.scaled_nodes(), model.n_nodes());
}

#[test]
fn tie_spring_is_counted_and_the_run_is_stable() {
    let (_, target) = target();
    let mut model = graded();
    let nn = model.n_nodes();
    // Top face (z = 40.5 mm) tied to a body with a spring to ground and an added mass: the
    // spring's own frequency on the body is a fair share of the target's, 2·0.85/target.
    let top: Vec<u32> = (0..nn as u32)
        .filter(|&n| (model.positions()[n as usize].z - 40.5).abs() < 1e-9)
        .collect();
    let m_add = 1e-7; // t
    let w_t = 2.0 * 0.85 / target;
    let k = 0.5 * w_t * w_t * m_add; // N/mm, ω_spring² ≤ 0.5 ω_t² on the added mass alone
    let mut km = Mat6::zeros();
    for d in 0..3 {
        km[(d, d)] = k;
    }
    let mut mm = Mat6::zeros();
    for d in 0..6 {
        mm[(d, d)] = m_add;
    }
    let mut bcs = BoundaryConditions::new();
    bcs.rigid_tie(
        RigidTie::bonded(top, Vec3::new(10.0, 10.0, 40.5))
            .with_stiffness(km)
            .with_mass(mm),
    );
    let opts = ExplicitOptions {
        target_time_step: Some(target),
        ..Default::default()
    };
    let mut run = Explicit::new(&mut model, bcs.clone(), opts).unwrap();
    // The spring-inclusive estimate still meets the target.
    assert!(run.dt() >= target * (1.0 - 1e-12), "{}", run.dt());
    let total: f64 = graded().masses().lumped.iter().map(|m| m[0]).sum::<f64>() + m_add;
    assert!(
        (run.added_mass_fraction() - run.added_mass() / total).abs() <= 1e-12,
        "the fraction counts the tie's added mass"
    );
    run.set_initial(vec![Vec6::zeros(); nn], velocities(&model, 3))
        .unwrap();
    let mut drift = Drift::default();
    run.run(&mut model, 3000, &mut drift).unwrap();
    let e = run.energy();
    assert!(
        e.balance_error().abs() < 1e-2,
        "balance error {}",
        e.balance_error()
    );
    // A spring that alone needs a shorter step than the target: refused, naming the key.
    let mut km2 = Mat6::zeros();
    for d in 0..3 {
        km2[(d, d)] = 4.0 * w_t * w_t * m_add;
    }
    let mut bcs2 = BoundaryConditions::new();
    let top: Vec<u32> = bcs.ties[0].nodes.clone();
    let mut mm2 = Mat6::zeros();
    for d in 0..6 {
        mm2[(d, d)] = 1e3 * m_add; // so heavy that the tied nodes do not matter
    }
    bcs2.rigid_tie(
        RigidTie::bonded(top, Vec3::new(10.0, 10.0, 40.5))
            .with_stiffness(km2 * 1e3)
            .with_mass(mm2),
    );
    match Explicit::new(&mut graded(), bcs2, opts) {
        Err(ldpm::Error::InvalidParameter { name, .. }) => assert_eq!(name, "target_time_step"),
        other => panic!("expected a refusal, got {:?}", other.map(|r| r.dt())),
    }
}

#[test]
fn invalid_targets_are_rejected_with_name_and_value() {
    for bad in [0.0, -1e-6, f64::NAN, f64::INFINITY] {
        let opts = ExplicitOptions {
            target_time_step: Some(bad),
            ..Default::default()
        };
        let e = opts.validate().unwrap_err();
        match &e {
            ldpm::Error::InvalidParameter { name, value, .. } => {
                assert_eq!(name, "target_time_step");
                assert_eq!(value, &bad.to_string());
            }
            other => panic!("{other:?}"),
        }
        assert!(Explicit::new(&mut graded(), BoundaryConditions::new(), opts).is_err());
    }
    // The 6×6 block masses are refused with the key named.
    let mut model = elastic_box_block([2, 2, 2], 10.0, 0.0, 1);
    let opts = ExplicitOptions {
        mass: MassKind::Block,
        target_time_step: Some(1e-6),
        ..Default::default()
    };
    match Explicit::new(&mut model, BoundaryConditions::new(), opts) {
        Err(ldpm::Error::InvalidParameter { name, reason, .. }) => {
            assert_eq!(name, "target_time_step");
            assert!(reason.contains("Lumped"), "{reason}");
        }
        other => panic!("expected a refusal, got {:?}", other.map(|r| r.dt())),
    }
}

#[test]
fn restart_from_checkpoint_reapplies_the_node_factors() {
    let (_, target) = target();
    let mut model = graded();
    let nn = model.n_nodes();
    let opts = ExplicitOptions {
        target_time_step: Some(target),
        ..Default::default()
    };
    let mut run = Explicit::new(&mut model, BoundaryConditions::new(), opts).unwrap();
    run.set_initial(vec![Vec6::zeros(); nn], velocities(&model, 5))
        .unwrap();
    run.run(&mut model, 100, &mut ()).unwrap();
    let ckpt = run.checkpoint(&model).unwrap();
    run.run(&mut model, 100, &mut ()).unwrap();
    // A fresh model with physical masses: the restore applies the factors.
    let mut fresh = graded();
    let mut again = Explicit::restore(&mut fresh, ckpt).unwrap();
    again.run(&mut fresh, 100, &mut ()).unwrap();
    assert!(run.q().iter().zip(again.q()).all(|(a, b)| a
        .iter()
        .zip(b.iter())
        .all(|(x, y)| x.to_bits() == y.to_bits())));
}

#[cfg(feature = "parallel")]
#[test]
fn factors_and_run_do_not_depend_on_the_thread_count() {
    let (_, target) = target();
    let go = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut model = graded();
            let nn = model.n_nodes();
            let opts = ExplicitOptions {
                target_time_step: Some(target),
                ..Default::default()
            };
            let mut run = Explicit::new(&mut model, BoundaryConditions::new(), opts).unwrap();
            run.set_initial(vec![Vec6::zeros(); nn], velocities(&model, 11))
                .unwrap();
            run.run(&mut model, 50, &mut ()).unwrap();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            (
                bits(run.node_mass_factors()),
                run.dt().to_bits(),
                run.q()
                    .iter()
                    .flat_map(|q| q.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
                    .collect::<Vec<_>>(),
            )
        })
    };
    assert_eq!(go(1), go(2));
}
