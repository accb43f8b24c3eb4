//! Rigid ties (multi-point constraints) and normal supports in the explicit solver
//! (formulation §4.1 rigid map, §7.1–7.2). Reference values are closed forms of the leapfrog
//! or equilibrium identities.

#[path = "support/lattice.rs"]
mod lattice;
use lattice::*;
use ldpm::math::{Mat6, Vec3, Vec6};
use ldpm::mechanics::{
    nodes_on_plane, resultant, BoundaryConditions, Dof, History, Model, ModelOptions, Prescribed,
    RefMotion, RigidTie,
};
use ldpm::solver::{Explicit, ExplicitOptions, Observer, StepContext};

fn centroid(model: &Model<TestElastic>, nodes: &[u32]) -> Vec3 {
    nodes
        .iter()
        .map(|&n| model.positions()[n as usize])
        .sum::<Vec3>()
        / nodes.len() as f64
}

fn damped() -> ExplicitOptions {
    ExplicitOptions {
        damping_translation: 1e5,
        damping_rotation: 1e5,
        ..Default::default()
    }
}

fn max_abs(q: &[Vec6]) -> f64 {
    q.iter().map(|v| v.amax()).fold(0.0, f64::max)
}

/// Worst |balance error| over the run.
#[derive(Default)]
struct Balance(f64);
impl<L: ldpm::law::FacetLaw> Observer<L> for Balance {
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        self.0 = self.0.max(ctx.energy.balance_error().abs());
    }
}

#[test]
fn tie_with_fixed_tilt_reproduces_the_per_node_platen() {
    // Top face: per-node Uz (velocity ramp) + Rx, Ry fixed, versus one sliding tie with the
    // body's Uz prescribed and its tilts fixed. Same motion, same resultant force and moment.
    let ramp = History::Ramp {
        value: -10.0,
        t0: 2e-4,
    };
    let go = |tied: bool| {
        let mut model = elastic_box([3, 3, 4], 10.0, 0.2, 2, ModelOptions::default());
        let bottom = nodes_on_plane(model.positions(), 2, 0.0, 1e-9);
        let top = nodes_on_plane(model.positions(), 2, 40.0, 1e-9);
        let c = centroid(&model, &top);
        let mut bc = BoundaryConditions::new();
        bc.fix_nodes(&bottom);
        let mut idx = vec![];
        if tied {
            let tie = RigidTie::sliding(top.clone(), c, Dof::Uz)
                .unwrap()
                .with_motion(
                    Dof::Uz,
                    RefMotion::Prescribed(Prescribed::Velocity(ramp.clone())),
                )
                .with_motion(Dof::Rx, RefMotion::Fixed)
                .with_motion(Dof::Ry, RefMotion::Fixed);
            bc.rigid_tie(tie);
        } else {
            for &n in &top {
                idx.push(bc.velocity(n, Dof::Uz, ramp.clone()));
                bc.fix(n, Dof::Rx);
                bc.fix(n, Dof::Ry);
            }
        }
        let mut run = Explicit::new(&mut model, bc, damped()).unwrap();
        let mut bal = Balance::default();
        run.run_until(&mut model, 6e-4, &mut bal).unwrap();
        // Resultant [F; M] about the centroid of the top face.
        let r = if tied {
            let off = run.boundary_conditions().tie_reaction_offset(0);
            assert_eq!(
                run.tie_reaction(0).unwrap().as_slice(),
                &run.reactions()[off..off + 6]
            );
            run.tie_reaction(0).unwrap()
        } else {
            let r = run.reactions();
            let mut out = Vec6::zeros();
            for (k, &n) in top.iter().enumerate() {
                let (fz, mx, my) = (r[idx[k]], r[idx[k] + 1], r[idx[k] + 2]);
                let f = Vec3::new(0.0, 0.0, fz);
                out += ldpm::mechanics::moment_about(&f, &model.positions()[n as usize], &c);
                out[3] += mx;
                out[4] += my;
            }
            out
        };
        (run.q().to_vec(), r, bal.0)
    };
    let (q_n, r_n, _) = go(false);
    let (q_t, r_t, bal) = go(true);
    let scale = max_abs(&q_n);
    let dq = q_n
        .iter()
        .zip(&q_t)
        .map(|(a, b)| (a - b).amax())
        .fold(0.0, f64::max);
    assert!(dq <= 1e-12 * scale, "max |Δq| = {dq:e} of {scale:e}");
    eprintln!(
        "tie vs per-node platen: max |Δq| = {dq:e}, |ΔR| = {:e} of {:e}",
        (r_n - r_t).amax(),
        r_n.amax()
    );
    assert!(r_n[2] < 0.0, "the platen pushes down: {}", r_n[2]);
    let rs = r_n.amax();
    assert!((r_n - r_t).amax() <= 1e-9 * rs, "{r_n} vs {r_t}");
    assert!(bal < 1e-9, "balance {bal}");
}

#[test]
fn eccentric_pivot_transmits_no_moment_and_tilts_by_beam_theory() {
    // A spherical seat at x_p = x_c + e on the top face (sliding tie: Uz, Rx, Ry tied; body Uz
    // pushed down, tilts free), bottom bonded. Statics: the bottom reactions balance a force
    // through the pivot, so their moment about the bottom centroid is M_y = F_z e (arm e). The
    // platen tilts toward the pivot side; beam theory (axial + bending of the same prism)
    // gives Θ_y / u_0 = e A/I = 12 e/b² with u_0 the axial displacement at the centroid.
    let (b, h) = (20.0, 80.0);
    let e = 5.0;
    let mut model = elastic_box([2, 2, 8], 10.0, 0.2, 7, ModelOptions::default());
    let bottom = nodes_on_plane(model.positions(), 2, 0.0, 1e-9);
    let top = nodes_on_plane(model.positions(), 2, h, 1e-9);
    let c_top = centroid(&model, &top);
    let c_bot = centroid(&model, &bottom);
    let pivot = c_top + Vec3::new(e, 0.0, 0.0);
    let push = History::Table(vec![(0.0, 0.0), (4e-4, -0.01), (1.0, -0.01)]);
    let mut bc = BoundaryConditions::new();
    let ib: Vec<usize> = (0..bottom.len()).map(|k| 6 * k).collect();
    bc.fix_nodes(&bottom);
    let tie = RigidTie::sliding(top.clone(), pivot, Dof::Uz)
        .unwrap()
        .with_motion(
            Dof::Uz,
            RefMotion::Prescribed(Prescribed::Displacement(push)),
        );
    let t = bc.rigid_tie(tie);
    let mut run = Explicit::new(&mut model, bc, damped()).unwrap();
    // The tilt mode is over-damped at c = 1e5/s: let it settle.
    run.run_until(&mut model, 8e-3, &mut ()).unwrap();
    let r = run.reactions();
    let fz = run.tie_reaction(t).unwrap()[2];
    let mut bot = Vec6::zeros();
    for (k, &n) in bottom.iter().enumerate() {
        let x = model.positions()[n as usize];
        let f = Vec3::new(r[ib[k]], r[ib[k] + 1], r[ib[k] + 2]);
        bot += ldpm::mechanics::moment_about(&f, &x, &c_bot);
        for a in 0..3 {
            bot[3 + a] += r[ib[k] + 3 + a];
        }
    }
    assert!(fz < 0.0, "the platen pushes down: {fz}");
    assert!((bot[2] + fz).abs() < 1e-3 * fz.abs(), "{} vs {fz}", bot[2]);
    // The platen's force (0, 0, fz) acts on the specimen at the pivot, (e, 0, h) from the
    // bottom centroid; the bottom balances its moment: M_y = −((e, 0, h) × (0, 0, fz))_y = e fz.
    let m_expected = e * fz;
    assert!(
        (bot[4] - m_expected).abs() < 1e-3 * m_expected.abs(),
        "bottom M_y {} vs F·e {m_expected}",
        bot[4]
    );
    // Tilt toward the pivot: the +x side goes down more, i.e. Θ_y > 0.
    let q = run.tie_q(t).unwrap();
    let (th_x, th_y) = (q[3], q[4]);
    assert!(th_y > 0.0, "Θy = {th_y}");
    assert!(th_x.abs() < 0.1 * th_y, "Θx = {th_x}, Θy = {th_y}");
    let u0 = -(q[2] + th_y * e); // axial shortening at the face centroid
    let ratio = th_y / u0;
    let beam = 12.0 * e / (b * b);
    eprintln!(
        "eccentric pivot: Θy/u0 = {ratio:.4}, beam theory {beam:.4}, bottom M_y/(F e) = {:.6}",
        bot[4] / m_expected
    );
    assert!(
        (ratio / beam - 1.0).abs() < 0.2,
        "Θy/u0 = {ratio} vs beam theory {beam}"
    );
}

/// All nodes of the prism tied to one body (rigid), body Uz on a spring, other DOFs fixed.
fn rigid_oscillator(
    k: f64,
    added: f64,
    load: Option<History>,
    opts: ExplicitOptions,
) -> (Model<TestElastic>, Explicit, f64) {
    let mut model = elastic_box([2, 2, 3], 10.0, 0.2, 3, ModelOptions::default());
    let all: Vec<u32> = (0..model.n_nodes() as u32).collect();
    let c = centroid(&model, &all);
    let mut ks = Mat6::zeros();
    ks[(2, 2)] = k;
    let mut ma = Mat6::zeros();
    ma[(2, 2)] = added;
    let mut tie = RigidTie::bonded(all, c).with_stiffness(ks).with_mass(ma);
    for d in Dof::ALL {
        tie.motion[d.index()] = RefMotion::Fixed;
    }
    tie.motion[2] = match load {
        Some(h) => RefMotion::Force(h),
        None => RefMotion::Free,
    };
    let m_total: f64 = model.masses().lumped.iter().map(|m| m[2]).sum::<f64>() + added;
    let mut bc = BoundaryConditions::new();
    bc.rigid_tie(tie);
    let run = Explicit::new(&mut model, bc, opts).unwrap();
    (model, run, m_total)
}

#[test]
fn spring_tie_is_an_exact_discrete_oscillator() {
    // Rigid body of mass M (+ added m_a) on a spring k: the leapfrog gives
    // u_n = Δt v0 sin(nΩΔt)/sin(ΩΔt) with sin(ΩΔt/2) = ωΔt/2, ω² = k/(M + m_a).
    let m_probe = rigid_oscillator(1.0, 0.0, None, ExplicitOptions::default()).2;
    let added = 0.5 * m_probe;
    let k = 1e3; // N/mm
    let dt = 1e-6;
    let opts = ExplicitOptions {
        dt: Some(dt),
        ..Default::default()
    };
    let (mut model, mut run, m) = rigid_oscillator(k, added, None, opts);
    assert!((run.tie_mass(0).unwrap()[(2, 2)] / m - 1.0).abs() < 1e-14);
    let v0 = 10.0;
    let nn = model.n_nodes();
    let v = vec![Vec6::new(0.0, 0.0, v0, 0.0, 0.0, 0.0); nn];
    run.set_initial(vec![Vec6::zeros(); nn], v).unwrap();
    assert!((run.tie_velocity(0).unwrap()[2] - v0).abs() < 1e-12 * v0);
    let w = (k / m).sqrt();
    let om = 2.0 * (w * dt / 2.0).asin() / dt;
    let mut bal = Balance::default();
    for n in 1..=3000usize {
        run.step(&mut model, &mut bal).unwrap();
        let u = dt * v0 * (n as f64 * om * dt).sin() / (om * dt).sin();
        let ub = run.tie_q(0).unwrap()[2];
        assert!(
            (ub - u).abs() < 1e-9 * dt * v0 / (om * dt).sin(),
            "step {n}: {ub} vs {u}"
        );
        // Every node follows the rigid body.
        assert!((run.q()[nn - 1][2] - ub).abs() < 1e-12 * ub.abs().max(1e-12));
    }
    // The spring carries F = −k u (at the step's displacement).
    assert!(bal.0 < 1e-10, "balance {}", bal.0);
    let s = run.tie_spring_force(0).unwrap();
    assert!(s[0] == 0.0 && s[2].abs() > 0.0);
}

#[test]
fn spring_tie_carries_f_equals_k_u() {
    // Same rigid body, loaded by a constant force F on the body, critically damped
    // (c = 2ω): it settles at u = F/k and the spring force balances F.
    let k = 2e3;
    let f = 50.0;
    let m = rigid_oscillator(k, 0.0, None, ExplicitOptions::default()).2;
    let w = (k / m).sqrt();
    let opts = ExplicitOptions {
        dt: Some(0.02 / w),
        damping_translation: 2.0 * w,
        damping_rotation: 2.0 * w,
        ..Default::default()
    };
    let (mut model, mut run, _) = rigid_oscillator(k, 0.0, Some(History::Constant(f)), opts);
    run.run(&mut model, 4000, &mut ()).unwrap();
    let u = run.tie_q(0).unwrap()[2];
    assert!(
        (u - f / k).abs() < 1e-9 * f / k,
        "u = {u} vs F/k = {}",
        f / k
    );
    let s = run.tie_spring_force(0).unwrap()[2];
    assert!((s + f).abs() < 1e-8 * f, "spring {s} vs {f}");
    // The reported reaction is what the ground applies: the spring on the free Uz, and the
    // fixed DOFs' reactions (zero here: the load is central).
    let r = run.tie_reaction(0).unwrap();
    assert_eq!(r[2], s);
    assert!(
        r.iter()
            .enumerate()
            .all(|(d, v)| d == 2 || v.abs() < 1e-9 * f),
        "{r}"
    );
    assert!(run.energy().balance_error().abs() < 1e-10);
}

#[test]
fn energy_balance_with_free_sprung_and_loaded_ties() {
    // Undamped elastic prism: a bonded top tie with all body DOFs free, a spring on every DOF
    // and an added mass; a sliding bottom tie with Uz fixed, Rx free and a moment history on
    // Ry. The balance W_ext − W_int − ΔE_kin (springs, loads and reactions in W_ext) is an
    // identity of the scheme; without loads E_kin + E_el + ½BᵀKB is conserved.
    let go = |loaded: bool| {
        let mut model = elastic_box([2, 2, 5], 10.0, 0.2, 3, ModelOptions::default());
        let bottom = nodes_on_plane(model.positions(), 2, 0.0, 1e-9);
        let top = nodes_on_plane(model.positions(), 2, 50.0, 1e-9);
        let m_top: f64 = top
            .iter()
            .map(|&n| model.masses().lumped[n as usize][0])
            .sum();
        let ks = Mat6::from_diagonal(&Vec6::new(5e4, 5e4, 1e5, 1e7, 1e7, 1e7));
        let ma = Mat6::from_diagonal(&Vec6::new(m_top, m_top, m_top, 0.0, 0.0, 10.0 * m_top));
        let mut bc = BoundaryConditions::new();
        bc.rigid_tie(
            RigidTie::bonded(top.clone(), centroid(&model, &top))
                .with_stiffness(ks)
                .with_mass(ma),
        );
        let mut bot = RigidTie::sliding(bottom.clone(), centroid(&model, &bottom), Dof::Uz)
            .unwrap()
            .with_motion(Dof::Uz, RefMotion::Fixed);
        if loaded {
            bot = bot.with_motion(
                Dof::Ry,
                RefMotion::Force(History::Table(vec![(0.0, 0.0), (1e-4, 2e3), (2e-4, 0.0)])),
            );
        }
        bc.rigid_tie(bot);
        // Hold the bottom against rigid in-plane motion.
        bc.fix(bottom[0], Dof::Ux);
        bc.fix(bottom[0], Dof::Uy);
        bc.fix(bottom[0], Dof::Rz);
        bc.fix(bottom[1], Dof::Uy);
        let mut run = Explicit::new(&mut model, bc, ExplicitOptions::default()).unwrap();
        let nn = model.n_nodes();
        let mut r = Mix(11);
        let v: Vec<Vec6> = (0..nn)
            .map(|_| Vec6::from_fn(|i, _| (2.0 * r.next() - 1.0) * if i < 3 { 20.0 } else { 0.5 }))
            .collect();
        if !loaded {
            run.set_initial(vec![Vec6::zeros(); nn], v).unwrap();
        }
        let k0 = ks;
        let mut bal = Balance::default();
        let mut e0 = None;
        let mut drift: f64 = 0.0;
        struct Last(f64);
        impl<L: ldpm::law::FacetLaw> Observer<L> for Last {
            fn on_step(&mut self, ctx: &StepContext<'_, L>) {
                self.0 = ctx.energy.kinetic + ctx.energy.elastic;
            }
        }
        for _ in 0..3000 {
            let b = run.tie_q(0).unwrap();
            let mut last = Last(0.0);
            run.step(&mut model, &mut last).unwrap();
            bal.0 = bal.0.max(run.energy().balance_error().abs());
            let e = last.0 + 0.5 * b.dot(&(k0 * b));
            let e0 = *e0.get_or_insert(e);
            drift = drift.max((e - e0).abs() / e0.max(1e-30));
        }
        (bal.0, drift, run.energy().external_work)
    };
    let (bal, drift, _) = go(false);
    assert!(bal < 1e-10, "balance {bal}");
    assert!(drift < 1e-3, "E_kin + E_el + E_spring drift {drift}");
    let (bal, _, w) = go(true);
    assert!(w != 0.0);
    assert!(bal < 1e-10, "balance with a loaded tie {bal}");
}

#[test]
fn stable_step_accounts_for_tie_springs() {
    // A bonded top tie whose Uz sits on a spring with k/M_zz = 100 ω_lattice²: the estimate
    // includes it (ω² ≤ ω_G² + k/M), the run is stable there, and diverges at 1.1 × 2/√(k/M)
    // (the true ω_max is at least √(k/M_zz) by the Rayleigh quotient of the body mode).
    let build = |k: f64, dt: Option<f64>| {
        let mut model = elastic_box([2, 2, 4], 10.0, 0.2, 5, ModelOptions::default());
        let w_g = ldpm::solver::gershgorin_omega_max(&model);
        let bottom = nodes_on_plane(model.positions(), 2, 0.0, 1e-9);
        let top = nodes_on_plane(model.positions(), 2, 40.0, 1e-9);
        let mzz: f64 = top
            .iter()
            .map(|&n| model.masses().lumped[n as usize][2])
            .sum();
        let mut ks = Mat6::zeros();
        ks[(2, 2)] = k * mzz * w_g * w_g;
        let mut bc = BoundaryConditions::new();
        bc.fix_nodes(&bottom);
        bc.rigid_tie(RigidTie::bonded(top.clone(), centroid(&model, &top)).with_stiffness(ks));
        let opts = ExplicitOptions {
            dt,
            ..Default::default()
        };
        let mut run = Explicit::new(&mut model, bc, opts).unwrap();
        let nn = model.n_nodes();
        let mut r = Mix(3);
        let v: Vec<Vec6> = (0..nn)
            .map(|_| Vec6::from_fn(|_, _| 2.0 * r.next() - 1.0))
            .collect();
        run.set_initial(vec![Vec6::zeros(); nn], v).unwrap();
        (model, run, w_g, (ks[(2, 2)] / mzz).sqrt())
    };
    let (mut model, mut run, w_g, w_s) = build(100.0, None);
    // Rank-one spring k e_z e_zᵀ: λ_max(K, M_B) = k (M_B⁻¹)_zz.
    let m_b = run.tie_mass(0).unwrap();
    let mzz = m_b[(2, 2)];
    let k = w_s * w_s * mzz;
    let w_s2 = k * m_b.try_inverse().unwrap()[(2, 2)];
    assert!(w_s2 >= w_s * w_s * (1.0 - 1e-12));
    let expect = 2.0 / (w_g * w_g + w_s2).sqrt();
    assert!(
        (run.stable_dt() / expect - 1.0).abs() < 1e-10,
        "{} vs {expect}",
        run.stable_dt()
    );
    let mut bal = Balance::default();
    run.run(&mut model, 3000, &mut bal).unwrap();
    assert!(bal.0 < 1e-9);
    let (mut model, mut run, _, _) = build(100.0, Some(1.1 * 2.0 / w_s));
    match run.run(&mut model, 3000, &mut ()) {
        Err(ldpm::Error::Diverged { .. }) => {}
        other => panic!("expected divergence, got {other:?}"),
    }
    // Without a spring the estimate is the lattice's.
    let (_, run, w_g, _) = build(0.0, None);
    assert!((run.stable_dt() - 2.0 / w_g).abs() < 1e-12 * run.stable_dt());
}

#[test]
fn set_initial_projects_tied_components_on_the_body() {
    let mut model = elastic_box([2, 2, 2], 10.0, 0.0, 1, ModelOptions::default());
    let top = nodes_on_plane(model.positions(), 2, 20.0, 1e-9);
    let c = centroid(&model, &top);
    let mut bc = BoundaryConditions::new();
    bc.rigid_tie(RigidTie::bonded(top.clone(), c));
    let mut run = Explicit::new(&mut model, bc, ExplicitOptions::default()).unwrap();
    let nn = model.n_nodes();
    // A rigid velocity field of the body plus noise on one node: the projection keeps the
    // body's momentum Σ m v_z.
    let b = Vec6::new(1.0, -2.0, 3.0, 0.1, 0.2, -0.3);
    let tie = RigidTie::bonded(top.clone(), c);
    let mut v: Vec<Vec6> = model
        .positions()
        .iter()
        .map(|x| tie.transform(x) * b)
        .collect();
    v[top[0] as usize][2] += 4.0;
    let m = &model.masses().lumped;
    let p_z: f64 = top
        .iter()
        .map(|&n| m[n as usize][2] * v[n as usize][2])
        .sum();
    run.set_initial(vec![Vec6::zeros(); nn], v).unwrap();
    let vb = run.tie_velocity(0).unwrap();
    let p_after: f64 = top
        .iter()
        .map(|&n| m[n as usize][2] * run.velocities()[n as usize][2])
        .sum();
    assert!((p_after - p_z).abs() < 1e-12 * p_z.abs());
    for &n in &top {
        let x = model.positions()[n as usize];
        let expect = tie.transform(&x) * vb;
        assert!((run.velocities()[n as usize] - expect).amax() < 1e-12);
    }
}

#[test]
fn invalid_ties_are_rejected_by_name() {
    let mut model = elastic_box([2, 2, 2], 10.0, 0.0, 1, ModelOptions::default());
    let nn = model.n_nodes() as u32;
    let top = nodes_on_plane(model.positions(), 2, 20.0, 1e-9);
    let c = centroid(&model, &top);
    let err = |bc: BoundaryConditions, model: &mut Model<TestElastic>| {
        Explicit::new(model, bc, ExplicitOptions::default())
            .unwrap_err()
            .to_string()
    };
    // Unknown node id.
    let mut bc = BoundaryConditions::new();
    bc.rigid_tie(RigidTie::bonded(vec![0, nn + 3], c));
    let e = err(bc, &mut model);
    assert!(
        e.contains("ties[0].nodes") && e.contains(&(nn + 3).to_string()),
        "{e}"
    );
    // Overlapping ties.
    let mut bc = BoundaryConditions::new();
    bc.rigid_tie(RigidTie::bonded(top.clone(), c));
    bc.rigid_tie(RigidTie::sliding(vec![top[2]], c, Dof::Uz).unwrap());
    let e = err(bc, &mut model);
    assert!(
        e.contains("ties[0]") && e.contains("ties[1]") && e.contains(&top[2].to_string()),
        "{e}"
    );
    // A tied DOF also prescribed per node.
    let mut bc = BoundaryConditions::new();
    bc.rigid_tie(RigidTie::sliding(top.clone(), c, Dof::Uz).unwrap());
    bc.fix(top[1], Dof::Ux); // not tied by a sliding tie: fine
    bc.fix(top[1], Dof::Rx); // tied
    let e = err(bc, &mut model);
    assert!(
        e.contains("constraints[1]") && e.contains("ties[0]") && e.contains("Rx"),
        "{e}"
    );
    // A load on a body DOF that moves nothing.
    let mut bc = BoundaryConditions::new();
    bc.rigid_tie(
        RigidTie::sliding(top.clone(), c, Dof::Uz)
            .unwrap()
            .with_motion(Dof::Ux, RefMotion::Force(History::Constant(1.0))),
    );
    let e = err(bc, &mut model);
    assert!(e.contains("ties[0].motion[Ux]"), "{e}");
    // Block masses are not supported with ties.
    let mut bc = BoundaryConditions::new();
    bc.rigid_tie(RigidTie::bonded(top.clone(), c));
    let mut blk = elastic_box_block([2, 2, 2], 10.0, 0.0, 1);
    let opts = ExplicitOptions {
        mass: ldpm::solver::MassKind::Block,
        ..Default::default()
    };
    let e = Explicit::new(&mut blk, bc, opts).unwrap_err().to_string();
    assert!(e.contains("mass"), "{e}");
    // A sprung free body DOF without mass.
    let mut bc = BoundaryConditions::new();
    let mut k = Mat6::zeros();
    k[(5, 5)] = 1.0;
    bc.rigid_tie(
        RigidTie::sliding(top.clone(), c, Dof::Uz)
            .unwrap()
            .with_stiffness(k),
    );
    let e = err(bc, &mut model);
    assert!(e.contains("ties[0].motion[Rz]"), "{e}");
    // The reaction layout.
    let mut bc = BoundaryConditions::new();
    bc.fix(0, Dof::Ux);
    bc.fix(0, Dof::Uy);
    let t = bc.rigid_tie(RigidTie::bonded(top.clone(), c));
    assert_eq!(bc.tie_reaction_offset(t), 2);
    assert_eq!(bc.n_reactions(), 8);
    let _ = resultant(&[], &[]);
}

/// A tension run (LDPM 2011 law) with the top face on a bonded tie whose Uz is pulled and whose
/// tilts are free, a spring on Rz, and normal supports on one side face.
fn tied_tension_run() -> (
    Model<ldpm::law::Ldpm2011>,
    BoundaryConditions,
    ExplicitOptions,
) {
    use ldpm::law::{Ldpm2011, Ldpm2011Params};
    let law = Ldpm2011::new(Ldpm2011Params::benchmark_2026()).unwrap();
    let model = box_model(law, [2, 2, 4], 10.0, 0.2, 5, ModelOptions::default());
    let x = model.positions();
    let bottom = nodes_on_plane(x, 2, 0.0, 1e-9);
    let top = nodes_on_plane(x, 2, 40.0, 1e-9);
    let c: Vec3 = top.iter().map(|&n| x[n as usize]).sum::<Vec3>() / top.len() as f64;
    let mut bc = BoundaryConditions::new();
    bc.fix_nodes(&bottom);
    let mut k = Mat6::zeros();
    k[(5, 5)] = 1e6;
    let mut tie = RigidTie::bonded(top, c).with_stiffness(k);
    tie.motion = [
        RefMotion::Fixed,
        RefMotion::Fixed,
        RefMotion::Prescribed(Prescribed::Velocity(History::Ramp {
            value: 2000.0,
            t0: 2e-5,
        })),
        RefMotion::Free,
        RefMotion::Free,
        RefMotion::Free,
    ];
    bc.rigid_tie(tie);
    let side: Vec<u32> = nodes_on_plane(x, 0, 20.0, 1e-9)
        .into_iter()
        .filter(|&n| x[n as usize].z > 1e-9 && x[n as usize].z < 40.0 - 1e-9)
        .collect();
    let normals = vec![Vec3::new(1.0, 0.0, 0.0); side.len()];
    bc.normal_support(&side, &normals).unwrap();
    let opts = ExplicitOptions {
        damping_translation: 2e4,
        damping_rotation: 2e4,
        ..Default::default()
    };
    (model, bc, opts)
}

#[test]
fn restart_with_ties_is_bit_identical() {
    let steps = 300;
    let (mut m_a, bc, opts) = tied_tension_run();
    let mut a = Explicit::new(&mut m_a, bc.clone(), opts).unwrap();
    a.run(&mut m_a, steps, &mut ()).unwrap();
    let (mut m_b, _, _) = tied_tension_run();
    let mut b = Explicit::new(&mut m_b, bc, opts).unwrap();
    b.run(&mut m_b, steps / 2, &mut ()).unwrap();
    let json = serde_json::to_string(&b.checkpoint(&m_b).unwrap()).unwrap();
    drop((b, m_b));
    let (mut m_c, _, _) = tied_tension_run();
    let ckpt: ldpm::solver::ExplicitCheckpoint<_> = serde_json::from_str(&json).unwrap();
    let mut c = Explicit::restore(&mut m_c, ckpt).unwrap();
    c.run(&mut m_c, steps - steps / 2, &mut ()).unwrap();
    let bits = |v: &[Vec6]| -> Vec<u64> {
        v.iter()
            .flat_map(|x| x.iter().map(|y| y.to_bits()))
            .collect()
    };
    assert_eq!(bits(a.q()), bits(c.q()));
    assert_eq!(bits(&[a.tie_q(0).unwrap()]), bits(&[c.tie_q(0).unwrap()]));
    assert_eq!(
        a.reactions()
            .iter()
            .map(|x| x.to_bits())
            .collect::<Vec<_>>(),
        c.reactions()
            .iter()
            .map(|x| x.to_bits())
            .collect::<Vec<_>>()
    );
    assert_eq!(
        serde_json::to_string(a.energy()).unwrap(),
        serde_json::to_string(c.energy()).unwrap()
    );
    assert!(a.energy().dissipated > 0.0);
    // The tie pulls (positive Uz reaction) and the run balances.
    assert!(a.tie_reaction(0).unwrap()[2] > 0.0);
    assert!(a.energy().balance_error().abs() < 5e-3);
}

#[cfg(feature = "parallel")]
#[test]
fn ties_bit_identical_for_1_and_2_threads() {
    let go = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let (mut m, bc, opts) = tied_tension_run();
            let mut r = Explicit::new(&mut m, bc, opts).unwrap();
            r.run(&mut m, 200, &mut ()).unwrap();
            let mut out: Vec<u64> = r
                .q()
                .iter()
                .flat_map(|x| x.iter().map(|y| y.to_bits()))
                .collect();
            out.extend(r.reactions().iter().map(|x| x.to_bits()));
            out.push(r.energy().external_work.to_bits());
            out
        })
    };
    assert_eq!(go(1), go(2));
}

#[test]
fn normal_supports_block_normal_motion_and_let_nodes_slide() {
    // Compressed prism; the x = 20 face slides on a skew plane (normal at 30° in x–y), the
    // y = 20 face on y = const; the edge between them carries both supports (joint projection).
    let mut model = elastic_box([2, 2, 4], 10.0, 0.2, 5, ModelOptions::default());
    let x = model.positions().to_vec();
    let bottom = nodes_on_plane(&x, 2, 0.0, 1e-9);
    let top = nodes_on_plane(&x, 2, 40.0, 1e-9);
    let inner = |n: &u32| x[*n as usize].z > 1e-9 && x[*n as usize].z < 40.0 - 1e-9;
    let fx: Vec<u32> = nodes_on_plane(&x, 0, 20.0, 1e-9)
        .into_iter()
        .filter(inner)
        .collect();
    let fy: Vec<u32> = nodes_on_plane(&x, 1, 20.0, 1e-9)
        .into_iter()
        .filter(inner)
        .collect();
    let a = 30f64.to_radians();
    let nx = Vec3::new(a.cos(), a.sin(), 0.0);
    let ny = Vec3::new(0.0, 1.0, 0.0);
    let mut bc = BoundaryConditions::new();
    bc.fix_nodes(&bottom);
    bc.velocity_on(
        &top,
        Dof::Uz,
        &History::Ramp {
            value: -10.0,
            t0: 2e-4,
        },
    );
    let rx = bc.normal_support(&fx, &vec![nx * 3.0; fx.len()]).unwrap();
    let ry = bc.normal_support(&fy, &vec![ny; fy.len()]).unwrap();
    assert_eq!(bc.supports[rx.start].normal, nx);
    let mut run = Explicit::new(&mut model, bc, damped()).unwrap();
    let mut bal = Balance::default();
    run.run_until(&mut model, 6e-4, &mut bal).unwrap();
    let u = |n: u32| {
        let q = run.q()[n as usize];
        Vec3::new(q[0], q[1], q[2])
    };
    let scale = max_abs(run.q());
    let tx = Vec3::new(-a.sin(), a.cos(), 0.0);
    let mut slide: f64 = 0.0;
    for &n in &fx {
        assert!(
            u(n).dot(&nx).abs() < 1e-12 * scale,
            "node {n}: n·u = {}",
            u(n).dot(&nx)
        );
        slide = slide.max(u(n).dot(&tx).abs());
    }
    for &n in &fy {
        assert!(u(n).dot(&ny).abs() < 1e-12 * scale);
    }
    assert!(
        slide > 1e-3 * scale,
        "tangential sliding {slide} of {scale}"
    );
    // Compression: lateral expansion pushes out, the supports push back (λ < 0 along n).
    let bcs = run.boundary_conditions();
    let lam: f64 = rx
        .clone()
        .chain(ry.clone())
        .map(|k| run.support_reaction(k).unwrap())
        .sum();
    assert!(lam < 0.0, "total normal reaction {lam}");
    assert_eq!(
        run.support_reaction(ry.end - 1).unwrap(),
        run.reactions()[bcs.support_reaction_offset(ry.end - 1)]
    );
    assert!(bal.0 < 1e-9, "balance {}", bal.0);
}

#[test]
fn invalid_supports_are_rejected() {
    let mut model = elastic_box([2, 2, 2], 10.0, 0.0, 1, ModelOptions::default());
    let mut bc = BoundaryConditions::new();
    assert!(bc.normal_support(&[1, 2], &[Vec3::x()]).is_err());
    let e = bc
        .normal_support(&[1], &[Vec3::zeros()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("normals[0]"), "{e}");
    assert!(bc.supports.is_empty());
    // Parallel normals on one node: singular.
    bc.normal_support(&[4, 4], &[Vec3::x(), -Vec3::x()])
        .unwrap();
    let e = Explicit::new(&mut model, bc, ExplicitOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("node 4"), "{e}");
    // Four on one node.
    let mut bc = BoundaryConditions::new();
    bc.normal_support(&[3; 4], &[Vec3::x(), Vec3::y(), Vec3::z(), Vec3::x()])
        .unwrap();
    assert!(bc
        .validate(model.n_nodes())
        .unwrap_err()
        .to_string()
        .contains("node 3"));
    // On a constrained translation only.
    let mut bc = BoundaryConditions::new();
    bc.fix(5, Dof::Ux);
    bc.normal_support(&[5], &[Vec3::x()]).unwrap();
    assert!(Explicit::new(&mut model, bc, ExplicitOptions::default()).is_err());
    // On a tied translation, and an unknown node.
    let mut bc = BoundaryConditions::new();
    bc.rigid_tie(RigidTie::bonded(vec![6], Vec3::zeros()));
    bc.normal_support(&[6], &[Vec3::y()]).unwrap();
    let e = bc.validate(model.n_nodes()).unwrap_err().to_string();
    assert!(e.contains("supports[0]") && e.contains("ties[0]"), "{e}");
    let mut bc = BoundaryConditions::new();
    bc.normal_support(&[999], &[Vec3::y()]).unwrap();
    let e = bc.validate(model.n_nodes()).unwrap_err().to_string();
    assert!(e.contains("supports[0].node") && e.contains("999"), "{e}");
}

#[test]
fn cylinder_twist_slides_on_radial_normal_supports() {
    // A generated cylinder (d = h = 40 mm), bottom bonded, top on a bonded tie twisted by Θz;
    // the lateral surface on radial normal supports. Torsion of a circular shaft is
    // u_θ = Θ z r/h with no radial motion: the supports hold n·u = 0 exactly and let the
    // surface slide tangentially by about Θ z r/h.
    use ldpm::lab::axial::model_from_mesostructure;
    use ldpm::law::Elastic;
    use ldpm::mesostructure::Mesostructure;
    use ldpm::specimen::SpecimenSpec;
    let mut s = SpecimenSpec::benchmark_prism(1.0, 1.0, 1.0).unwrap();
    s.shape = ldpm::domain::Shape::Cylinder { d: 40.0, h: 40.0 };
    let meso = Mesostructure::generate(&s, 5).unwrap().0;
    let x = meso.nodes.positions.clone();
    let zmin = x.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    let zmax = x.iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max);
    let h = zmax - zmin;
    let radius = x.iter().map(|p| p.x.hypot(p.y)).fold(0.0, f64::max);
    let bottom = nodes_on_plane(&x, 2, zmin, 1e-6 * h);
    let top = nodes_on_plane(&x, 2, zmax, 1e-6 * h);
    let lateral: Vec<u32> = (0..meso.nodes.n_surface as u32)
        .filter(|&i| {
            let p = x[i as usize];
            (p.x.hypot(p.y) - radius).abs() <= 1e-6 * radius
                && p.z > zmin + 1e-6 * h
                && p.z < zmax - 1e-6 * h
        })
        .collect();
    assert!(lateral.len() > 20);
    let normals: Vec<Vec3> = lateral
        .iter()
        .map(|&i| Vec3::new(x[i as usize].x, x[i as usize].y, 0.0))
        .collect();
    let theta = 1e-3;
    let mut bc = BoundaryConditions::new();
    bc.fix_nodes(&bottom);
    let mut tie = RigidTie::bonded(top.clone(), Vec3::new(0.0, 0.0, zmax));
    tie.motion = std::array::from_fn(|_| RefMotion::Fixed);
    tie.motion[5] = RefMotion::Prescribed(Prescribed::Displacement(History::Table(vec![
        (0.0, 0.0),
        (2e-4, theta),
    ])));
    let t = bc.rigid_tie(tie);
    bc.normal_support(&lateral, &normals).unwrap();
    let mut model = model_from_mesostructure(&meso, Elastic::new(60_000.0, 0.25).unwrap()).unwrap();
    let mut run = Explicit::new(&mut model, bc, damped()).unwrap();
    let mut bal = Balance::default();
    run.run_until(&mut model, 1e-3, &mut bal).unwrap();
    let scale = theta * radius;
    let (mut ratio_sum, mut cnt) = (0.0, 0);
    for (&i, n) in lateral.iter().zip(&normals) {
        let p = x[i as usize];
        let q = run.q()[i as usize];
        let u = Vec3::new(q[0], q[1], q[2]);
        let nn = n / n.norm();
        assert!(
            u.dot(&nn).abs() < 1e-12 * scale,
            "node {i}: radial {}",
            u.dot(&nn)
        );
        let zeta = (p.z - zmin) / h;
        if (0.25..=0.75).contains(&zeta) {
            let tangential = Vec3::z().cross(&nn);
            ratio_sum += u.dot(&tangential) / (theta * zeta * radius);
            cnt += 1;
        }
    }
    let ratio = ratio_sum / cnt as f64;
    eprintln!("cylinder twist: u_θ/(Θ z r/h) = {ratio:.4} over {cnt} lateral nodes");
    assert!(
        (ratio - 1.0).abs() < 0.15,
        "u_θ / (Θ z r/h) = {ratio} over {cnt} nodes"
    );
    assert!(
        run.tie_reaction(t).unwrap()[5] > 0.0,
        "the twist needs a positive torque"
    );
    assert!(bal.0 < 1e-9, "balance {}", bal.0);
}

#[test]
fn lab_tilting_platen_and_frictionless_sleeve() {
    // Elastic continuum: on a centred, homogeneous specimen a free tilt and a frictionless
    // sleeve change nothing (uniform strain states), so the moduli must agree closely; fewer
    // constraints can only lower the quasi-static stiffness.
    use ldpm::lab::axial::{run_axial, AxialTest, Direction, Platens};
    use ldpm::lab::confined::{run_uniaxial_strain_with, LateralConfinement, UniaxialStrainTest};
    use ldpm::law::Elastic;
    use ldpm::mesostructure::Mesostructure;
    use ldpm::specimen::SpecimenSpec;
    let law = Elastic::new(60_000.0, 0.25).unwrap();
    let opts = ExplicitOptions {
        mass_scaling: 400.0,
        damping_translation: 200.0,
        damping_rotation: 200.0,
        ..ExplicitOptions::default()
    };
    let spec = SpecimenSpec::benchmark_prism(40.0, 40.0, 40.0).unwrap();
    let (meso, _) = Mesostructure::generate(&spec, 2).unwrap();
    let modulus = |platens: Platens| {
        let test = AxialTest {
            direction: Direction::Compression,
            platens,
            velocity: 0.05,
            ramp_time: 0.01,
            end_time: 0.025,
            area: 1600.0,
            rows: 25,
            vtu_every: 0,
            stop_below_peak_fraction: 0.0,
        };
        let r = run_axial(&meso, law, &test, opts, None).unwrap();
        let last = r.curve.last().unwrap();
        assert!(
            r.summary.max_energy_error < 1e-6,
            "{}",
            r.summary.max_energy_error
        );
        last.stress / last.strain
    };
    let (e_flat, e_tilt) = (modulus(Platens::Sliding), modulus(Platens::SlidingTilting));
    eprintln!("axial: E sliding {e_flat:.1} MPa, sliding-tilting {e_tilt:.1} MPa");
    assert!(
        e_tilt <= e_flat * (1.0 + 1e-3) && e_tilt > 0.97 * e_flat,
        "{e_tilt} vs {e_flat}"
    );

    let mut cyl = SpecimenSpec::benchmark_prism(1.0, 1.0, 1.0).unwrap();
    cyl.shape = ldpm::domain::Shape::Cylinder { d: 40.0, h: 40.0 };
    let (meso, _) = Mesostructure::generate(&cyl, 5).unwrap();
    let test = UniaxialStrainTest {
        velocity: 0.05,
        ramp_time: 0.01,
        end_time: 0.025,
        rows: 25,
    };
    let confined = |lat: LateralConfinement| {
        let r = run_uniaxial_strain_with(&meso, law, &test, opts, lat).unwrap();
        let last = r.curve.last().unwrap();
        last.stress / last.strain
    };
    let (c_fix, c_slide) = (
        confined(LateralConfinement::Fixed),
        confined(LateralConfinement::Normal),
    );
    eprintln!("uniaxial strain: M fixed sleeve {c_fix:.1} MPa, frictionless {c_slide:.1} MPa");
    assert!(
        c_slide <= c_fix * (1.0 + 1e-3) && c_slide > 0.97 * c_fix,
        "{c_slide} vs {c_fix}"
    );
    // Still confined: stiffer than the unconfined E = E0 (2+3α)/(4+α) (§6.1).
    assert!(c_slide > 60_000.0 * 2.75 / 4.25);
}

mod props {
    use super::*;
    use proptest::prelude::*;

    fn motion(k: u8) -> RefMotion {
        match k % 4 {
            0 => RefMotion::Free,
            1 => RefMotion::Fixed,
            2 => RefMotion::Prescribed(Prescribed::Displacement(History::Table(vec![
                (0.0, 0.0),
                (1e-4, 1e-4),
            ]))),
            _ => RefMotion::Force(History::Ramp {
                value: 50.0,
                t0: 5e-5,
            }),
        }
    }

    /// One random tie of [`any_tie_balances_energy_and_stays_rigid`] (`Ok` when it is refused
    /// at construction).
    #[allow(clippy::too_many_arguments)]
    fn check_tie(
        seed: u64,
        tied: [bool; 6],
        kinds: [u8; 6],
        pivot: (f64, f64, f64),
        k: f64,
        added: f64,
        damping: f64,
    ) -> Result<(), TestCaseError> {
        let mut model = elastic_box([2, 2, 2], 10.0, 0.2, seed, ModelOptions::default());
        let x = model.positions().to_vec();
        let bottom = nodes_on_plane(&x, 2, 0.0, 1e-9);
        let top = nodes_on_plane(&x, 2, 20.0, 1e-9);
        let mut tie = RigidTie::new(top.clone(), Vec3::new(pivot.0, pivot.1, pivot.2), tied);
        tie.motion = kinds.map(motion);
        let ks = Mat6::from_diagonal(&Vec6::new(k, k, k, 1e2 * k, 1e2 * k, 1e2 * k));
        let ma = Mat6::from_diagonal(&Vec6::new(added, added, added, 0.0, 0.0, 0.0));
        tie = tie.with_stiffness(ks).with_mass(ma);
        let mut bc = BoundaryConditions::new();
        bc.fix_nodes(&bottom);
        bc.rigid_tie(tie.clone());
        let opts = ExplicitOptions {
            damping_translation: damping,
            damping_rotation: damping,
            ..Default::default()
        };
        let Ok(mut run) = Explicit::new(&mut model, bc, opts) else {
            return Ok(()); // e.g. a load on a body DOF that moves nothing
        };
        let nn = model.n_nodes();
        let mut r = Mix(seed + 1);
        let v: Vec<Vec6> = (0..nn)
            .map(|_| Vec6::from_fn(|_, _| 2.0 * r.next() - 1.0))
            .collect();
        run.set_initial(vec![Vec6::zeros(); nn], v).unwrap();
        let mut bal = Balance::default();
        run.run(&mut model, 300, &mut bal).unwrap();
        prop_assert!(bal.0 < 1e-9, "balance {}", bal.0);
        let b = run.tie_q(0).unwrap();
        let scale = b.amax().max(1e-12);
        for &n in &top {
            let qn = tie.transform(&x[n as usize]) * b;
            for c in (0..6).filter(|&c| tied[c]) {
                let d = (run.q()[n as usize][c] - qn[c]).abs();
                prop_assert!(d <= 1e-9 * scale, "node {} DOF {}: {}", n, c, d);
            }
        }
        Ok(())
    }

    /// The case proptest once shrank a failure to (formerly `ties.proptest-regressions`): a
    /// body tied in x only, fixed in rotation about x, with an added mass and no spring.
    #[test]
    fn regression_tie_in_x_only_with_added_mass() {
        check_tie(
            207,
            [true, false, false, false, false, false],
            [0, 0, 0, 1, 0, 0],
            (0.0, 0.0, 15.0),
            0.0,
            1.2719345810020782e-7,
            0.0,
        )
        .unwrap();
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        /// Any tie (random tied components, pivot, body motions, spring, added mass) either is
        /// refused at construction or runs with an energy balance at round-off, its tied
        /// components following the rigid map of the body exactly.
        #[test]
        fn any_tie_balances_energy_and_stays_rigid(
            seed in 0u64..1000,
            tied in proptest::array::uniform6(any::<bool>()),
            kinds in proptest::array::uniform6(0u8..4),
            pivot in (-10.0..30.0f64, -10.0..30.0f64, 15.0..40.0f64),
            k in 0.0..1e5f64,
            added in 0.0..1e-6f64,
            damping in prop_oneof![Just(0.0), Just(1e4)],
        ) {
            prop_assume!(tied.iter().any(|&t| t));
            check_tie(seed, tied, kinds, pivot, k, added, damping)?;
        }
    }
}
