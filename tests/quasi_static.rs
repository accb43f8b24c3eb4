//! Integration tests of the quasi-static Newton solver (formulation §5.1 static form, §7.2).
//!
//! References: a linear law must converge in one Newton correction per step, to the solution
//! of `K_ff u_f = F_f − K_fp u_p` by an independent dense solve of the stiffness assembled by
//! `Model::assemble_stiffness`; the softening runs are checked against identities (global
//! equilibrium, internal work = external work of the reactions, monotone control value), not
//! against numbers printed by the solver.

mod common;
use common::*;

use ldpm::law::{Elastic, Ldpm2011, Ldpm2011Params};
use ldpm::math::Vec6;
use ldpm::mechanics::{resultant, BoundaryConditions, Dof, History, Model, Tangent};
use ldpm::solver::linear::{BlockPattern, FactorKind, FactorMode, FreeSystem, LinearSolverKind};
use ldpm::solver::quasi_static::*;
use ldpm::Error;
use nalgebra::{DMatrix, DVector};

const H: f64 = 4.0;

/// A prescribed DOF in the form these tests were written in: `Q[dof] = λ · value`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Prescribed {
    dof: usize,
    value: f64,
}

impl Prescribed {
    fn new(node: usize, component: usize, value: f64) -> Self {
        Prescribed {
            dof: 6 * node + component,
            value,
        }
    }

    fn fixed(node: usize, component: usize) -> Self {
        Self::new(node, component, 0.0)
    }
}

/// Proportional loading (prescribed DOFs and forces at λ = 1), translated to the solver's
/// [`BoundaryConditions`]: constraint `i` is `prescribed[i]` (so reaction `i` is its reaction),
/// a displacement `λ·value` ([`History::Linear`]), and the forces `λ·F`.
#[derive(Clone, Debug, Default)]
struct Loading {
    prescribed: Vec<Prescribed>,
    force: Option<Vec<Vec6>>,
}

impl Loading {
    fn bcs(&self) -> BoundaryConditions {
        let mut bcs = BoundaryConditions::new();
        for p in &self.prescribed {
            let h = if p.value == 0.0 {
                History::Constant(0.0)
            } else {
                History::Linear { rate: p.value }
            };
            bcs.displacement((p.dof / 6) as u32, Dof::ALL[p.dof % 6], h);
        }
        if let Some(f) = &self.force {
            for (n, fv) in f.iter().enumerate() {
                for c in 0..6 {
                    if fv[c] != 0.0 {
                        bcs.force(n as u32, Dof::ALL[c], History::Linear { rate: fv[c] });
                    }
                }
            }
        }
        bcs
    }
}

/// The solver with the model it drives (the solver borrows the model in every call).
#[derive(Debug)]
struct Solver<L: ldpm::law::FacetLaw> {
    qs: QuasiStatic,
    model: Model<L>,
    loading: Loading,
}

impl<L: ldpm::law::FacetLaw> Solver<L> {
    fn new(
        mut model: Model<L>,
        loading: Loading,
        control: Control,
        opts: QuasiStaticOptions,
    ) -> ldpm::Result<Self> {
        let qs = QuasiStatic::new(&mut model, loading.bcs(), control, opts)?;
        Ok(Solver { qs, model, loading })
    }
    fn run_to(&mut self, end: f64, inc: f64) -> ldpm::Result<Vec<StepResult>> {
        self.qs.run_to(&mut self.model, end, inc)
    }
    fn run_to_with(
        &mut self,
        end: f64,
        inc: f64,
        f: impl FnMut(&StepResult) -> bool,
    ) -> ldpm::Result<usize> {
        self.qs.run_to_with(&mut self.model, end, inc, f)
    }
    fn advance(&mut self, inc: f64) -> ldpm::Result<StepResult> {
        self.qs.advance(&mut self.model, inc)
    }
    fn model(&self) -> &Model<L> {
        &self.model
    }
    fn into_model(self) -> Model<L> {
        self.model
    }
    fn dofs(&self) -> Vec<f64> {
        self.qs.dofs()
    }
    fn lambda(&self) -> f64 {
        self.qs.lambda()
    }
    fn steps(&self) -> usize {
        self.qs.steps()
    }
    fn reactions(&self) -> Vec<f64> {
        self.qs.reactions()
    }
    fn set_options(&mut self, o: QuasiStaticOptions) -> ldpm::Result<()> {
        self.qs.set_options(o)
    }
    fn loading(&self) -> &Loading {
        &self.loading
    }
    fn statistics(&self) -> Statistics {
        self.qs.statistics()
    }
    fn displacements(&self) -> Vec<Vec6> {
        self.qs.displacements()
    }
    fn internal_forces(&self) -> &[f64] {
        self.qs.internal_forces()
    }
    fn checkpoint(&self) -> ldpm::Result<QuasiStaticCheckpoint<L::State>> {
        self.qs.checkpoint(&self.model)
    }
    fn restore(&mut self, ck: QuasiStaticCheckpoint<L::State>) -> ldpm::Result<()> {
        self.qs.restore(&mut self.model, ck)
    }
}

fn elastic_law() -> Elastic {
    Elastic::new(30_000.0, 0.25).unwrap()
}

fn softening_law() -> Ldpm2011 {
    Ldpm2011::new(Ldpm2011Params::benchmark_2026()).unwrap()
}

/// Bottom (z = 0) nodes fixed in all 6 DOFs; top (z = L) nodes: u_z = λ·1 mm, the other 5 DOFs
/// fixed (bonded grips). Returns the loading and the indices (in `prescribed`) of the top u_z.
fn grips<L: ldpm::law::FacetLaw>(model: &Model<L>, length: f64) -> (Loading, Vec<usize>) {
    let mut prescribed = Vec::new();
    for n in nodes_at(model, 2, 0.0) {
        for c in 0..6 {
            prescribed.push(Prescribed::fixed(n, c));
        }
    }
    let mut top = Vec::new();
    for n in nodes_at(model, 2, length) {
        for c in 0..6 {
            if c == 2 {
                top.push(prescribed.len());
                prescribed.push(Prescribed::new(n, 2, 1.0));
            } else {
                prescribed.push(Prescribed::fixed(n, c));
            }
        }
    }
    (
        Loading {
            prescribed,
            force: None,
        },
        top,
    )
}

fn top_force(steps: &[StepResult], top: &[usize]) -> Vec<f64> {
    steps
        .iter()
        .map(|s| top.iter().map(|&i| s.reactions[i]).sum())
        .collect()
}

fn dense(k: &ldpm::mechanics::CsrMatrix) -> DMatrix<f64> {
    let mut d = DMatrix::zeros(k.nrows, k.ncols);
    for (r, c, v) in k.triplets() {
        d[(r, c)] += v;
    }
    d
}

#[test]
fn elastic_converges_in_one_iteration_to_the_dense_solution() {
    let n = [2, 2, 3];
    let len = 3.0 * H;
    let model = box_model(elastic_law(), n, H, 0.2, 7);
    let (mut loading, _) = grips(&model, len);
    // Free the top x translations and load one top node laterally as well.
    let top = nodes_at(&model, 2, len);
    loading
        .prescribed
        .retain(|p| !(top.contains(&(p.dof / 6)) && p.dof % 6 == 0));
    let mut force = vec![Vec6::zeros(); model.n_nodes()];
    force[top[1]][0] = 25.0;
    force[13][4] = -40.0; // a moment about y on the interior node (1, 1, 1), N·mm
    loading.prescribed[0].value = 0.0;
    for p in loading.prescribed.iter_mut() {
        if p.value != 0.0 {
            p.value = 0.004;
        }
    }
    loading.force = Some(force.clone());
    let k = dense(&model.assemble_stiffness(Tangent::Elastic));
    let nd = 6 * model.n_nodes();
    let mut fixed = vec![false; nd];
    let mut up = DVector::zeros(nd);
    for p in &loading.prescribed {
        fixed[p.dof] = true;
        up[p.dof] = p.value;
    }
    let free: Vec<usize> = (0..nd).filter(|&g| !fixed[g]).collect();
    let kf = DMatrix::from_fn(free.len(), free.len(), |i, j| k[(free[i], free[j])]);
    let ku = &k * &up;
    let rhs = DVector::from_fn(free.len(), |i, _| {
        force[free[i] / 6][free[i] % 6] - ku[free[i]]
    });
    let uf = kf.lu().solve(&rhs).expect("regular K_ff");
    let mut u = up.clone();
    for (i, &g) in free.iter().enumerate() {
        u[g] = uf[i];
    }
    let reactions_ref = &k * &u;

    for tangent in [
        NewtonTangent::Consistent,
        NewtonTangent::Secant,
        NewtonTangent::Elastic,
    ] {
        let opts = QuasiStaticOptions {
            tangent,
            ..Default::default()
        };
        let mut qs = Solver::new(
            box_model(elastic_law(), n, H, 0.2, 7),
            loading.clone(),
            Control::LoadFactor,
            opts,
        )
        .unwrap();
        let steps = qs.run_to(1.0, 0.25).unwrap();
        assert!(steps.len() >= 3, "{}", steps.len());
        for s in &steps {
            eprintln!("{tangent:?} step {}: residuals {:?}", s.step, s.residuals);
            assert_eq!(
                s.iterations, 1,
                "{tangent:?}: step {} {:?}",
                s.step, s.residuals
            );
            assert_eq!(s.cuts, 0);
        }
        assert_eq!(qs.lambda(), 1.0);
        let umax = u.amax();
        for (g, &v) in qs.dofs().iter().enumerate() {
            assert!(
                (v - u[g]).abs() <= 1e-9 * umax,
                "{tangent:?} dof {g}: {v} vs {}",
                u[g]
            );
        }
        let last = steps.last().unwrap();
        let rmax = reactions_ref.amax();
        for (i, p) in loading.prescribed.iter().enumerate() {
            assert!(
                (last.reactions[i] - reactions_ref[p.dof]).abs() <= 1e-8 * rmax,
                "reaction {i}: {} vs {}",
                last.reactions[i],
                reactions_ref[p.dof]
            );
        }
    }
}

#[test]
fn assembly_and_linear_solvers_agree() {
    let model = box_model(elastic_law(), [3, 3, 3], H, 0.25, 3);
    let pattern = BlockPattern::new(&model);
    let law = elastic_law();
    let (en, et) = (law.e_n, law.e_t);
    let d = nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(en, et, et));
    let mut vals = Vec::new();
    pattern.assemble(&model, &|_| d, &mut vals);
    let reference = model.assemble_stiffness(Tangent::Elastic);
    assert_eq!(reference.row_ptr, pattern.row_ptr());
    assert_eq!(reference.col_idx, pattern.col_idx());
    let scale = reference.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (a, b) in vals.iter().zip(&reference.values) {
        assert!((a - b).abs() <= 1e-12 * scale, "{a} vs {b}");
    }
    // Fix the bottom face; solve K_ff x = b with Cholesky, LU and CG.
    let nd = pattern.n_dofs();
    let mut fixed = vec![false; nd];
    for n in nodes_at(&model, 2, 0.0) {
        for c in 0..6 {
            fixed[6 * n + c] = true;
        }
    }
    let b: Vec<f64> = (0..nd - fixed.iter().filter(|&&f| f).count())
        .map(|i| ((i * 7919) % 13) as f64 - 6.0)
        .collect();
    let mut sols = Vec::new();
    for (kind, mode, expect) in [
        (
            LinearSolverKind::Direct,
            FactorMode::Spd,
            FactorKind::Cholesky,
        ),
        (
            LinearSolverKind::Direct,
            FactorMode::General,
            FactorKind::Lu,
        ),
        (
            LinearSolverKind::Cg {
                tolerance: 1e-12,
                max_iterations: 5000,
            },
            FactorMode::Spd,
            FactorKind::Cg,
        ),
    ] {
        let mut sys = FreeSystem::new(&pattern, &fixed, kind, true).unwrap();
        assert_eq!(sys.factor(&vals, mode).unwrap(), expect);
        let mut x = b.clone();
        sys.solve(&mut x).unwrap();
        // Residual check with the CSR product.
        let mut xf = vec![0.0; nd];
        for (i, &g) in sys.free_dofs().iter().enumerate() {
            xf[g] = x[i];
        }
        let mut y = vec![0.0; nd];
        reference.mul_vec(&xf, &mut y).unwrap();
        let err = sys
            .free_dofs()
            .iter()
            .enumerate()
            .map(|(i, &g)| (y[g] - b[i]).abs())
            .fold(0.0, f64::max);
        let bmax = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(err <= 1e-8 * bmax, "{expect:?}: residual {err}");
        sols.push(x);
    }
    let xmax = sols[0].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for s in &sols[1..] {
        for (a, b) in s.iter().zip(&sols[0]) {
            assert!((a - b).abs() <= 1e-8 * xmax);
        }
    }
    // Sequential and parallel factorisations give the same bits.
    let mut s1 = FreeSystem::new(&pattern, &fixed, LinearSolverKind::Direct, false).unwrap();
    let mut s2 = FreeSystem::new(&pattern, &fixed, LinearSolverKind::Direct, true).unwrap();
    s1.factor(&vals, FactorMode::Spd).unwrap();
    s2.factor(&vals, FactorMode::Spd).unwrap();
    let (mut x1, mut x2) = (b.clone(), b.clone());
    s1.solve(&mut x1).unwrap();
    s2.solve(&mut x2).unwrap();
    assert_eq!(x1, x2);
    // A right-hand side of the wrong length is a SizeMismatch naming it.
    let mut short = vec![0.0; b.len() - 1];
    match s1.solve(&mut short) {
        Err(Error::SizeMismatch { expected, got, .. }) => {
            assert_eq!((expected, got), (b.len(), b.len() - 1));
        }
        other => panic!("expected SizeMismatch, got {other:?}"),
    }
    // A zero tangent is singular: refused by the factorisation or by the solve, as a
    // SingularTangent, for every factorisation mode of the direct solver.
    for mode in [FactorMode::Spd, FactorMode::General] {
        let mut s = FreeSystem::new(&pattern, &fixed, LinearSolverKind::Direct, false).unwrap();
        let zeros = vec![0.0; vals.len()];
        let mut x = b.clone();
        let r = s.factor(&zeros, mode).and_then(|_| s.solve(&mut x));
        assert!(
            matches!(r, Err(Error::SingularTangent(_))),
            "{mode:?}: {r:?}"
        );
    }
}

/// Displacement-controlled tension of a softening bar (2×2×6 cubes of 4 mm, bonded grips),
/// followed past the peak. Returns the steps and the solver.
fn softening_bar(
    control: Control,
    tangent: NewtonTangent,
    growth: f64,
    end: f64,
    max_iterations: usize,
) -> (Vec<StepResult>, Solver<Ldpm2011>, Vec<usize>) {
    let len = 6.0 * H;
    let model = box_model(softening_law(), [2, 2, 6], H, 0.2, 11);
    let (loading, top) = grips(&model, len);
    let opts = QuasiStaticOptions {
        tangent,
        growth,
        max_iterations,
        ..Default::default()
    };
    let mut qs = Solver::new(model, loading, control, opts).unwrap();
    let steps = qs.run_to(end, 5e-4).unwrap();
    (steps, qs, top)
}

fn iteration_report(name: &str, steps: &[StepResult], force: &[f64]) -> (f64, f64, usize) {
    let peak = (0..force.len())
        .max_by(|&a, &b| force[a].total_cmp(&force[b]))
        .unwrap();
    let avg = |s: &[StepResult]| {
        s.iter().map(|x| x.iterations as f64).sum::<f64>() / s.len().max(1) as f64
    };
    let (pre, post) = (avg(&steps[..=peak]), avg(&steps[peak + 1..]));
    let cuts: usize = steps.iter().map(|s| s.cuts).sum();
    eprintln!(
        "{name}: {} steps, peak {:.3} N at step {} (u = {:.5} mm); average Newton iterations \
         {pre:.2} before and at the peak, {post:.2} after; {cuts} cuts; max {}",
        steps.len(),
        force[peak],
        peak + 1,
        steps[peak].lambda,
        steps.iter().map(|s| s.iterations).max().unwrap()
    );
    (pre, post, peak)
}

#[test]
fn softening_bar_followed_past_peak_with_displacement_control() {
    let (steps, qs, top) = softening_bar(
        Control::LoadFactor,
        NewtonTangent::Consistent,
        1.5,
        0.05,
        25,
    );
    let force = top_force(&steps, &top);
    let (pre, _post, peak) = iteration_report("displacement control", &steps, &force);
    assert!(
        peak > 0 && peak + 5 < steps.len(),
        "peak at {peak} of {}",
        steps.len()
    );
    let fpeak = force[peak];
    assert!(*force.last().unwrap() < 0.8 * fpeak, "{:?}", force);
    assert!(pre <= 5.0, "average pre-peak iterations {pre}");
    // Nominal strength: facets fail at σ_t = 3.44 MPa; the bar is 8×8 mm².
    let sigma = fpeak / 64.0;
    assert!(
        sigma > 0.5 * 3.44 && sigma < 2.0 * 3.44,
        "peak stress {sigma}"
    );
    // Global equilibrium: the bottom reactions balance the top ones (no external forces).
    let last = steps.last().unwrap();
    let loading = qs.loading();
    let bottom: f64 = loading
        .prescribed
        .iter()
        .zip(&last.reactions)
        .filter(|(p, _)| p.dof % 6 == 2 && !top.iter().any(|&i| loading.prescribed[i].dof == p.dof))
        .map(|(_, r)| r)
        .sum();
    assert!(
        (bottom + force.last().unwrap()).abs() <= 1e-5 * fpeak,
        "{bottom} vs {}",
        force.last().unwrap()
    );
    // Internal work (trapezoidal, §5.3) = external work of the reactions on the grip motion.
    let mut w_ext = 0.0;
    let (mut f0, mut u0) = (0.0, 0.0);
    for (s, f) in steps.iter().zip(&force) {
        w_ext += 0.5 * (f0 + f) * (s.lambda - u0);
        f0 = *f;
        u0 = s.lambda;
    }
    let w_int = qs.model().internal_work();
    assert!(
        (w_int - w_ext).abs() <= 1e-4 * w_ext,
        "W_int {w_int} vs W_ext {w_ext}"
    );
    let m = qs.into_model();
    let diss = m.dissipated_energy();
    assert!(
        diss > 0.0 && diss < w_int,
        "dissipated {diss}, work {w_int}"
    );
}

#[test]
fn secant_and_elastic_tangents_reach_the_same_curve() {
    // Up to 0.012 mm (before the peak at about 0.015 mm), fixed increments.
    let (s_cons, _, top) = softening_bar(
        Control::LoadFactor,
        NewtonTangent::Consistent,
        1.0,
        0.012,
        25,
    );
    let f_cons = top_force(&s_cons, &top);
    let fmax = f_cons.iter().cloned().fold(0.0, f64::max);
    iteration_report("consistent, fixed increments", &s_cons, &f_cons);
    for t in [NewtonTangent::Secant, NewtonTangent::Elastic] {
        let (s, _, _) = softening_bar(Control::LoadFactor, t, 1.0, 0.012, 400);
        let f = top_force(&s, &top);
        iteration_report(&format!("{t:?}"), &s, &f);
        assert_eq!(s.len(), s_cons.len());
        for (i, (a, b)) in f.iter().zip(&f_cons).enumerate() {
            assert!((a - b).abs() <= 1e-3 * fmax, "{t:?} step {i}: {a} vs {b}");
        }
    }
}

#[test]
fn indirect_control_on_the_grip_reproduces_displacement_control() {
    let len = 6.0 * H;
    let m = box_model(softening_law(), [2, 2, 6], H, 0.2, 11);
    let (loading, top) = grips(&m, len);
    let dof = loading.prescribed[top[0]].dof;
    let (s_ind, _, _) = softening_bar(
        Control::Indirect(vec![(dof, 1.0)]),
        NewtonTangent::Consistent,
        1.0,
        0.03,
        25,
    );
    let (s_dc, _, _) = softening_bar(
        Control::LoadFactor,
        NewtonTangent::Consistent,
        1.0,
        0.03,
        25,
    );
    let (fi, fd) = (top_force(&s_ind, &top), top_force(&s_dc, &top));
    let fmax = fd.iter().cloned().fold(0.0, f64::max);
    iteration_report("indirect on the grip", &s_ind, &fi);
    assert_eq!(s_ind.len(), s_dc.len());
    for (i, (a, b)) in fi.iter().zip(&fd).enumerate() {
        assert!((s_ind[i].lambda - s_dc[i].lambda).abs() <= 1e-12);
        assert!((a - b).abs() <= 1e-4 * fmax, "step {i}: {a} vs {b}");
    }
}

/// The bar loaded by forces on its top nodes (u_x, u_y and rotations of the top fixed, u_z free):
/// load control cannot pass the peak, the indirect control on the mean top u_z can.
fn force_loaded_bar(control: Control, max_cuts: usize) -> (Solver<Ldpm2011>, Vec<usize>) {
    let len = 6.0 * H;
    let model = box_model(softening_law(), [2, 2, 6], H, 0.2, 11);
    let (mut loading, _) = grips(&model, len);
    let top = nodes_at(&model, 2, len);
    loading
        .prescribed
        .retain(|p| !(top.contains(&(p.dof / 6)) && p.dof % 6 == 2));
    let mut force = vec![Vec6::zeros(); model.n_nodes()];
    for &n in &top {
        force[n][2] = 1.0;
    }
    loading.force = Some(force);
    let opts = QuasiStaticOptions {
        max_cuts,
        ..Default::default()
    };
    (Solver::new(model, loading, control, opts).unwrap(), top)
}

#[test]
fn indirect_control_follows_softening_that_load_control_cannot() {
    let (probe, top) = force_loaded_bar(Control::LoadFactor, 3);
    let c: Vec<(usize, f64)> = top
        .iter()
        .map(|&n| (6 * n + 2, 1.0 / top.len() as f64))
        .collect();
    drop(probe);
    let (mut qs, _) = force_loaded_bar(Control::Indirect(c.clone()), 8);
    let steps = qs.run_to(0.05, 1e-3).unwrap();
    let lam: Vec<f64> = steps.iter().map(|s| s.lambda).collect();
    let peak = (0..lam.len())
        .max_by(|&a, &b| lam[a].total_cmp(&lam[b]))
        .unwrap();
    let total: Vec<f64> = lam.iter().map(|l| l * top.len() as f64).collect();
    iteration_report("indirect on the mean top displacement", &steps, &total);
    assert!(
        peak > 0 && peak + 5 < lam.len(),
        "peak at {peak} of {}",
        lam.len()
    );
    assert!(*lam.last().unwrap() < 0.8 * lam[peak]);
    // The controlled value increases monotonically and equals c·Q at every step.
    let mut prev = 0.0;
    for s in &steps {
        assert!(s.control > prev);
        prev = s.control;
    }
    let q = qs.dofs();
    let cq: f64 = c.iter().map(|&(d, w)| w * q[d]).sum();
    assert!((cq - 0.05).abs() < 1e-12, "{cq}");
    // Load control beyond the peak load fails with NoConvergence and a residual history.
    let (mut lc, _) = force_loaded_bar(Control::LoadFactor, 3);
    match lc.run_to(1.05 * lam[peak], 0.1 * lam[peak]) {
        Err(Error::NoConvergence { residuals, .. }) => assert!(!residuals.is_empty()),
        other => panic!("expected NoConvergence, got {other:?}"),
    }
    assert!(lc.lambda() <= lam[peak] * 1.0000001);
}

#[test]
fn failed_iterations_leave_the_committed_history_unchanged() {
    let len = 6.0 * H;
    let model = box_model(softening_law(), [2, 2, 6], H, 0.2, 11);
    let (loading, _) = grips(&model, len);
    let mut qs = Solver::new(
        model,
        loading,
        Control::LoadFactor,
        QuasiStaticOptions::default(),
    )
    .unwrap();
    // Load into the nonlinear range first, then allow only 2 iterations and 1 cut.
    qs.run_to(0.004, 5e-4).unwrap();
    qs.set_options(QuasiStaticOptions {
        max_iterations: 2,
        max_cuts: 1,
        fallback: vec![],
        line_search: 0,
        ..Default::default()
    })
    .unwrap();
    let states = serde_json::to_string(qs.model().committed_states()).unwrap();
    let strains = format!("{:?}", qs.model().strains());
    let q = qs.dofs().to_vec();
    let lam = qs.lambda();
    let work = qs.model().internal_work();
    let err = qs.advance(0.02).unwrap_err();
    match &err {
        Error::NoConvergence {
            residuals, step, ..
        } => {
            assert!(!residuals.is_empty());
            assert_eq!(*step, qs.steps() + 1);
        }
        e => panic!("expected NoConvergence, got {e}"),
    }
    assert!(!qs.model().has_trial());
    assert_eq!(
        serde_json::to_string(qs.model().committed_states()).unwrap(),
        states
    );
    assert_eq!(format!("{:?}", qs.model().strains()), strains);
    assert_eq!(qs.dofs(), q);
    assert_eq!(qs.lambda(), lam);
    assert_eq!(qs.model().internal_work(), work);
}

#[test]
fn inconsistent_constraints_are_rejected() {
    let model = || box_model(elastic_law(), [1, 1, 1], H, 0.0, 1);
    let new = |loading: Loading, control: Control| {
        Solver::new(model(), loading, control, QuasiStaticOptions::default())
    };
    let nn = model().n_nodes();
    // Prescribed and loaded: allowed (the load is part of the constraint's reaction).
    let mut force = vec![Vec6::zeros(); nn];
    force[2][1] = 5.0;
    assert!(new(
        Loading {
            prescribed: vec![Prescribed::fixed(2, 1)],
            force: Some(force),
        },
        Control::LoadFactor,
    )
    .is_ok());
    // Out of range.
    let e = new(
        Loading {
            prescribed: vec![Prescribed {
                dof: 6 * nn,
                value: 1.0,
            }],
            force: None,
        },
        Control::LoadFactor,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("constraints[0].node") && e.contains(&format!("{nn}")),
        "{e}"
    );
    // Twice.
    let e = new(
        Loading {
            prescribed: vec![Prescribed::fixed(0, 3), Prescribed::new(0, 3, 1.0)],
            force: None,
        },
        Control::LoadFactor,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("both prescribe node 0"), "{e}");
    // A non-finite value.
    assert!(new(
        Loading {
            prescribed: vec![Prescribed::new(0, 0, f64::NAN)],
            force: None,
        },
        Control::LoadFactor
    )
    .is_err());
    // Indirect control: out of range, no load pattern.
    let fixed = Loading {
        prescribed: vec![Prescribed::fixed(0, 0)],
        force: None,
    };
    assert!(
        new(fixed.clone(), Control::Indirect(vec![(6 * nn + 1, 1.0)]))
            .unwrap_err()
            .to_string()
            .contains("control[0].dof")
    );
    assert!(new(fixed, Control::Indirect(vec![(7, 1.0)]))
        .unwrap_err()
        .to_string()
        .contains("load pattern"));
    // Options.
    let e = Solver::new(
        model(),
        Loading::default(),
        Control::LoadFactor,
        QuasiStaticOptions {
            residual_tolerance: -1.0,
            ..Default::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("residual_tolerance"), "{e}");
}

#[test]
fn unconstrained_model_reports_a_singular_tangent() {
    let model = box_model(elastic_law(), [1, 1, 1], H, 0.0, 1);
    let mut force = vec![Vec6::zeros(); model.n_nodes()];
    force[0][0] = 1.0;
    let mut qs = Solver::new(
        model,
        Loading {
            prescribed: vec![],
            force: Some(force),
        },
        Control::LoadFactor,
        QuasiStaticOptions {
            max_cuts: 0,
            ..Default::default()
        },
    )
    .unwrap();
    let e = qs.advance(1.0).unwrap_err();
    assert!(matches!(e, Error::NoConvergence { .. }), "{e}");
    assert!(e.to_string().contains("rigid-body"), "{e}");
    assert!(qs.advance(0.0).is_err());
}

#[test]
fn runs_are_reproducible_with_sequential_and_parallel_factorisations() {
    let len = 6.0 * H;
    let run = |parallel_linear: bool| {
        let model = box_model(softening_law(), [2, 2, 6], H, 0.2, 11);
        let (loading, _) = grips(&model, len);
        let opts = QuasiStaticOptions {
            parallel_linear,
            ..Default::default()
        };
        let mut qs = Solver::new(model, loading, Control::LoadFactor, opts).unwrap();
        let steps = qs.run_to(0.02, 5e-4).unwrap();
        let its: Vec<usize> = steps.iter().map(|s| s.iterations).collect();
        (qs.dofs().to_vec(), its, qs.reactions())
    };
    assert_eq!(run(false), run(true));
}

/// What [`sliding_compression`] returns: (strain, stress) per step, the steps, the solver, the
/// top u_z indices and the outcome.
type SlidingRun = (
    Vec<(f64, f64)>,
    Vec<StepResult>,
    Solver<Ldpm2011>,
    Vec<usize>,
    ldpm::Result<usize>,
);

/// Unconfined compression of a generated benchmark-2026 prism of `size` mm (seed 1) between
/// sliding platens (as `lab::axial`: u_z, θx, θy of the platen nodes prescribed, two bottom
/// nodes held in x, y and twist), the law with `LawVariants::crossing_band = 0.1`, indirect
/// control on the mean lateral expansion of the side faces, tol_r = 1e-4. Stops after
/// `post_peak_steps` steps with a stress below the running peak or when the stress falls under
/// `stop_fraction` × peak. Returns (strain, stress MPa) per step, the steps, the solver and the
/// indices of the top u_z in the loading.
fn sliding_compression(
    size: [f64; 3],
    post_peak_steps: usize,
    stop_fraction: f64,
    verbose: bool,
) -> SlidingRun {
    let [lx, ly, lz] = size;
    let spec = ldpm::specimen::SpecimenSpec::benchmark_prism(lx, ly, lz).unwrap();
    let (meso, _) = ldpm::mesostructure::Mesostructure::generate(&spec, 1).unwrap();
    let law = Ldpm2011::with_variants(
        Ldpm2011Params::benchmark_2026(),
        ldpm::law::LawVariants {
            crossing_band: 0.1,
            ..Default::default()
        },
    )
    .unwrap();
    let model = ldpm::lab::axial::model_from_mesostructure(&meso, law).unwrap();
    let x = model.positions().to_vec();
    let on = |axis: usize, v: f64| -> Vec<usize> {
        (0..x.len())
            .filter(|&n| (x[n][axis] - v).abs() < 1e-6 * lz)
            .collect()
    };
    let (bottom, top) = (on(2, 0.0), on(2, lz));
    let mut prescribed = Vec::new();
    let mut top_uz = Vec::new();
    for (nodes, is_top) in [(&bottom, false), (&top, true)] {
        for &n in nodes.iter() {
            for c in [2, 3, 4] {
                if c == 2 && is_top {
                    top_uz.push(prescribed.len());
                    prescribed.push(Prescribed::new(n, 2, -1.0));
                } else {
                    prescribed.push(Prescribed::fixed(n, c));
                }
            }
        }
    }
    let n0 = bottom[0];
    let n1 = *bottom
        .iter()
        .max_by(|&&i, &&j| (x[i] - x[n0]).norm().total_cmp(&(x[j] - x[n0]).norm()))
        .unwrap();
    for n in [n0, n1] {
        for c in [0, 1, 5] {
            prescribed.push(Prescribed::fixed(n, c));
        }
    }
    let mut lateral = Vec::new();
    for (axis, len) in [(0usize, lx), (1, ly)] {
        let (lo, hi) = (on(axis, 0.0), on(axis, len));
        hi.iter()
            .for_each(|&n| lateral.push((6 * n + axis, 0.5 / hi.len() as f64)));
        lo.iter()
            .for_each(|&n| lateral.push((6 * n + axis, -0.5 / lo.len() as f64)));
    }
    let opts = QuasiStaticOptions {
        residual_tolerance: 1e-4,
        ..Default::default()
    };
    let loading = Loading {
        prescribed,
        force: None,
    };
    let mut qs = Solver::new(model, loading, Control::Indirect(lateral), opts).unwrap();
    let area = lx * ly;
    let mut curve = Vec::new();
    let mut steps = Vec::new();
    let (mut peak, mut after) = (0.0f64, 0);
    let r = qs.run_to_with(1.0 * lx.max(ly), 1e-3 * lx.max(ly) / 50.0, |s| {
        let f: f64 = -top_uz.iter().map(|&i| s.reactions[i]).sum::<f64>();
        let (eps, sig) = (s.lambda / lz, f / area);
        if verbose {
            eprintln!(
                "step {:3} ε {:.6} σ {:7.3} MPa  iterations {:2} cuts {} ({:.2} s)",
                s.step, eps, sig, s.iterations, s.cuts, s.wall_time
            );
        }
        if sig < peak {
            after += 1;
        }
        peak = peak.max(sig);
        curve.push((eps, sig));
        steps.push(s.clone());
        after < post_peak_steps && sig >= stop_fraction * peak
    });
    (curve, steps, qs, top_uz, r)
}

/// Iteration statistics of a compression curve: (peak index, mean iterations up to and at the
/// peak, mean after, max, cuts).
fn compression_report(name: &str, curve: &[(f64, f64)], steps: &[StepResult]) -> (usize, f64, f64) {
    let ip = (0..curve.len())
        .max_by(|&a, &b| curve[a].1.total_cmp(&curve[b].1))
        .unwrap();
    let mean = |s: &[StepResult]| {
        s.iter().map(|x| x.iterations as f64).sum::<f64>() / s.len().max(1) as f64
    };
    let (pre, post) = (mean(&steps[..=ip]), mean(&steps[ip + 1..]));
    eprintln!(
        "{name}: {} steps, peak {:.3} MPa at ε = {:.4e} (step {}), last {:.3} MPa; Newton \
         iterations per step {pre:.2} up to the peak, {post:.2} after; max {}; cuts {} ({} \
         before the peak)",
        steps.len(),
        curve[ip].1,
        curve[ip].0,
        ip + 1,
        curve.last().unwrap().1,
        steps.iter().map(|s| s.iterations).max().unwrap(),
        steps.iter().map(|s| s.cuts).sum::<usize>(),
        steps[..=ip].iter().map(|s| s.cuts).sum::<usize>(),
    );
    (ip, pre, post)
}

#[test]
fn small_prism_in_unconfined_compression_past_the_peak() {
    let (curve, steps, qs, top_uz, r) = sliding_compression([40.0, 40.0, 40.0], 6, 0.0, false);
    r.unwrap();
    let (ip, pre, _post) = compression_report("40 mm cube, sliding platens", &curve, &steps);
    // The criterion: on average at most 5 Newton iterations per step before the peak.
    assert!(pre <= 5.0, "average pre-peak iterations {pre}");
    // Past the peak: 6 steps with a stress below the peak, the last one below it.
    assert!(
        ip > 5 && steps.len() >= ip + 6,
        "peak at {ip} of {}",
        steps.len()
    );
    assert!(curve.last().unwrap().1 < curve[ip].1);
    // The controlled lateral expansion increases at every step; the platen shortening passes
    // through the peak and keeps increasing here (no snap-back of this specimen).
    for w in steps.windows(2) {
        assert!(w[1].control > w[0].control);
    }
    // Equilibrium: the bottom platen reactions balance the top ones (no external force).
    let last = steps.last().unwrap();
    let loading = qs.loading();
    let total_z: f64 = loading
        .prescribed
        .iter()
        .zip(&last.reactions)
        .filter(|(p, _)| p.dof % 6 == 2)
        .map(|(_, r)| r)
        .sum();
    let ftop: f64 = top_uz.iter().map(|&i| last.reactions[i]).sum();
    assert!(total_z.abs() <= 1e-3 * ftop.abs(), "{total_z} vs {ftop}");
    // Internal work (§5.3, trapezoidal) = work of the top platen reactions on its shortening
    // (every other prescribed DOF is fixed, the side faces are free).
    let mut w_ext = 0.0;
    let (mut f0, mut u0) = (0.0, 0.0);
    for s in &steps {
        let f: f64 = -top_uz.iter().map(|&i| s.reactions[i]).sum::<f64>();
        w_ext += 0.5 * (f0 + f) * (s.lambda - u0);
        f0 = f;
        u0 = s.lambda;
    }
    let w_int = qs.model().internal_work();
    assert!(
        (w_int - w_ext).abs() <= 1e-3 * w_ext,
        "W_int {w_int} vs W_ext {w_ext}"
    );
}

/// The acceptance run: the 100×100×200 prism (or `QS_PRISM=lx,ly,lz`) in unconfined
/// compression past its peak, 10 steps onto the softening branch (or to 80 % of the peak).
/// Long (about 15 min on 2 shared cores):
/// `cargo test --test quasi_static unconfined -- --ignored --nocapture`.
#[test]
#[ignore]
fn benchmark_prism_in_unconfined_compression_past_the_peak() {
    let size: Vec<f64> = std::env::var("QS_PRISM")
        .unwrap_or_else(|_| "100,100,200".into())
        .split(',')
        .map(|v| v.trim().parse().unwrap())
        .collect();
    let (curve, steps, _qs, _, r) = sliding_compression([size[0], size[1], size[2]], 10, 0.8, true);
    if let Err(e) = &r {
        eprintln!("run ended with {e}");
    }
    let (ip, pre, _) = compression_report("benchmark prism, sliding platens", &curve, &steps);
    assert!(pre <= 5.0, "average pre-peak iterations {pre}");
    assert!(steps.len() > ip + 1, "no converged step past the peak");
}

/// Compression of a generated benchmark-2026 prism between bonded platens (bottom nodes fixed,
/// top nodes u_z = −λ with the other DOFs fixed), displacement control, until it stalls (near the
/// peak), then diagnostics of F_int and of the tangent at the last committed state. Run with
/// `QS_TOL=1e-4 QS_BAND=0.1 cargo test --release --test quasi_static generated -- --ignored
/// --nocapture` (`QS_PRISM=lx,ly,lz`, default a 50 mm cube; `QS_BAND` the crossing band, 0 =
/// the spec's law).
#[test]
#[ignore]
fn generated_prism_in_compression_bonded_diagnostics() {
    let size: Vec<f64> = std::env::var("QS_PRISM")
        .unwrap_or_else(|_| "50,50,50".into())
        .split(',')
        .map(|v| v.trim().parse().unwrap())
        .collect();
    let spec = ldpm::specimen::SpecimenSpec::benchmark_prism(size[0], size[1], size[2]).unwrap();
    let (meso, _) = ldpm::mesostructure::Mesostructure::generate(&spec, 1).unwrap();
    let band: f64 = std::env::var("QS_BAND").map_or(0.0, |v| v.parse().unwrap());
    let law = Ldpm2011::with_variants(
        Ldpm2011Params::benchmark_2026(),
        ldpm::law::LawVariants {
            crossing_band: band,
            ..Default::default()
        },
    )
    .unwrap();
    let model = ldpm::lab::axial::model_from_mesostructure(&meso, law).unwrap();
    let lz = size[2];
    let tol = 1e-6 * lz;
    let mut prescribed = Vec::new();
    let mut top = Vec::new();
    for (n, p) in model.positions().iter().enumerate() {
        if p.z.abs() < tol {
            (0..6).for_each(|c| prescribed.push(Prescribed::fixed(n, c)));
        } else if (p.z - lz).abs() < tol {
            for c in 0..6 {
                if c == 2 {
                    top.push(prescribed.len());
                    prescribed.push(Prescribed::new(n, 2, -1.0));
                } else {
                    prescribed.push(Prescribed::fixed(n, c));
                }
            }
        }
    }
    eprintln!(
        "{} nodes, {} facets, {} top nodes",
        model.n_nodes(),
        model.n_facets(),
        top.len()
    );
    let loading = Loading {
        prescribed,
        force: None,
    };
    let tol: f64 = std::env::var("QS_TOL").map_or(1e-6, |v| v.parse().unwrap());
    let opts = QuasiStaticOptions {
        residual_tolerance: tol,
        ..Default::default()
    };
    let mut qs = Solver::new(model, loading, Control::LoadFactor, opts).unwrap();
    let area = size[0] * size[1];
    let t0 = std::time::Instant::now();
    let mut steps = Vec::new();
    // run_to by hand, keeping the DOFs before the last converged step.
    let (end, inc0) = (0.008 * lz, 1e-4 * lz);
    let mut inc = inc0;
    let mut q_before = qs.dofs().to_vec();
    let r = loop {
        if qs.lambda() >= end {
            break Ok(());
        }
        let before = qs.dofs().to_vec();
        let s = match qs.advance(inc.min(end - qs.lambda())) {
            Ok(s) => s,
            Err(e) => break Err(e),
        };
        q_before = before;
        if s.cuts > 0 {
            inc = s.increment;
        } else if s.iterations <= 4 {
            inc = (inc * 1.5).min(4.0 * inc0);
        }
        let f: f64 = -top.iter().map(|&i| s.reactions[i]).sum::<f64>();
        eprintln!(
            "strain {:.5} stress {:8.3} MPa  iterations {:2} cuts {} ({:.2} s)",
            s.lambda / lz,
            f / area,
            s.iterations,
            s.cuts,
            s.wall_time
        );
        steps.push(s);
    };
    eprintln!(
        "{:?} after {:.1} s; {:?}",
        r.as_ref().err(),
        t0.elapsed().as_secs_f64(),
        qs.statistics()
    );
    let f: Vec<f64> = top_force(&steps, &top).iter().map(|v| -v).collect();
    iteration_report("generated prism, bonded compression", &steps, &f);
    // Diagnostics of F_int near the last committed state: idempotence of the trial update at
    // the committed strains, and continuity along a random direction.
    let q = qs.displacements();
    let qs_q = qs.dofs().to_vec();
    let fc = qs.internal_forces().to_vec();
    let mut m = qs.into_model();
    let nn = m.n_nodes();
    let mut f0 = vec![Vec6::zeros(); nn];
    m.internal_forces(&q, &mut f0).unwrap();
    m.revert();
    let fnorm = fc.iter().map(|v| v * v).sum::<f64>().sqrt();
    let idem = f0
        .iter()
        .flat_map(|v| v.iter().copied())
        .zip(&fc)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt();
    eprintln!(
        "‖F_int(trial at committed Q) − F_int(committed)‖ / ‖F‖ = {:e}",
        idem / fnorm
    );
    let mut rng = lattice::Mix(5);
    let d: Vec<Vec6> = (0..nn)
        .map(|_| Vec6::from_fn(|i, _| if i < 3 { 2.0 * rng.next() - 1.0 } else { 0.0 }))
        .collect();
    for eps in [1e-5, 1e-7, 1e-9, 1e-11, 1e-13] {
        let q2: Vec<Vec6> = q.iter().zip(&d).map(|(a, b)| a + b * eps).collect();
        let mut f2 = vec![Vec6::zeros(); nn];
        m.internal_forces(&q2, &mut f2).unwrap();
        m.revert();
        let diff = f2
            .iter()
            .zip(&f0)
            .map(|(a, b)| (a - b).norm_squared())
            .sum::<f64>()
            .sqrt();
        eprintln!(
            "eps {eps:e}: ‖ΔF‖/‖F‖ = {:e}, ‖ΔF‖/eps = {:e}",
            diff / fnorm,
            diff / eps
        );
    }
    // Tangent check per facet: σ(e + h Δe) − σ(e) against D(e)·Δe, grouped by regime.
    {
        use ldpm::law::FacetLaw;
        let mut f2 = vec![Vec6::zeros(); nn];
        m.internal_forces(&q, &mut f2).unwrap();
        let s0: Vec<_> = m.states().to_vec();
        let e0: Vec<[f64; 3]> = m.strains().to_vec();
        m.revert();
        // Along the last converged increment (the loading direction), scaled by h.
        let d_load: Vec<Vec6> = (0..nn)
            .map(|n| Vec6::from_fn(|i, _| qs_q[6 * n + i] - q_before[6 * n + i]))
            .collect();
        for h in [1e-2, 1e-4] {
            let q2: Vec<Vec6> = q.iter().zip(&d_load).map(|(a, b)| a + b * h).collect();
            m.internal_forces(&q2, &mut f2).unwrap();
            let s1: Vec<_> = m.states().to_vec();
            let e1: Vec<[f64; 3]> = m.strains().to_vec();
            m.revert();
            let mut groups: std::collections::BTreeMap<String, (usize, f64, f64)> =
                Default::default();
            let mut worst: Vec<(f64, usize)> = Vec::new();
            for k in 0..s0.len() {
                let dk = m.law().tangent(m.facet_info(k), &s0[k]);
                let de = nalgebra::Vector3::from_fn(|i, _| e1[k][i] - e0[k][i]);
                let pred = dk * de;
                let fd = nalgebra::Vector3::from_fn(|i, _| s1[k].sigma[i] - s0[k].sigma[i]);
                let a = m.facet_info(k).area;
                let err = (fd - pred).norm() * a;
                let key = format!(
                    "{:?}{}",
                    s0[k].regime,
                    if s0[k].e[0] > 0.0 { "+" } else { "" }
                );
                let g = groups.entry(key).or_default();
                g.0 += 1;
                g.1 += err;
                g.2 += fd.norm() * a;
                worst.push((err, k));
            }
            eprintln!("h = {h:e}: Σ A|Δσ − DΔe| / Σ A|Δσ| by regime:");
            for (k, v) in &groups {
                eprintln!("  {k}: {} facets, {:e} / {:e}", v.0, v.1, v.2);
            }
            worst.sort_by(|x, y| y.0.total_cmp(&x.0));
            for &(err, k) in worst.iter().take(4) {
                eprintln!("  facet {k}: {err:e}; {:?} -> {:?}", s0[k], s1[k].sigma);
            }
        }
    }
    // The facets whose traction jumps most between two tiny perturbations.
    let snap = |m: &mut Model<Ldpm2011>, eps: f64| {
        let q2: Vec<Vec6> = q.iter().zip(&d).map(|(a, b)| a + b * eps).collect();
        let mut f2 = vec![Vec6::zeros(); nn];
        m.internal_forces(&q2, &mut f2).unwrap();
        let st: Vec<_> = m.states().to_vec();
        m.revert();
        st
    };
    let (a, b) = (snap(&mut m, 1e-9), snap(&mut m, 1e-7));
    let c = m.committed_states().to_vec();
    let mut jumps: Vec<(f64, usize)> = (0..a.len())
        .map(|k| {
            let ds = (0..3)
                .map(|i| (a[k].sigma[i] - b[k].sigma[i]).powi(2))
                .sum::<f64>();
            (ds.sqrt(), k)
        })
        .collect();
    jumps.sort_by(|x, y| y.0.total_cmp(&x.0));
    for &(j, k) in jumps.iter().take(3) {
        eprintln!(
            "facet {k}: |Δσ| = {j:e} MPa; committed {:?}\n  trial(1e-9) {:?}\n  trial(1e-7) {:?}",
            c[k], a[k], b[k]
        );
    }
}

#[test]
fn restart_from_a_quasi_static_checkpoint_is_bit_identical() {
    // The softening bar, with and without a stop at half way through a JSON checkpoint into a
    // freshly built solver: every later step's λ and reactions agree bit for bit.
    let len = 6.0 * H;
    let build = || {
        let model = box_model(softening_law(), [2, 2, 6], H, 0.2, 11);
        let (loading, top) = grips(&model, len);
        let qs = Solver::new(
            model,
            loading,
            Control::LoadFactor,
            QuasiStaticOptions::default(),
        )
        .unwrap();
        (qs, top)
    };
    let (mut a, top) = build();
    let mut whole = Vec::new();
    for _ in 0..48 {
        whole.push(a.advance(5e-4).unwrap());
    }
    let (mut b, _) = build();
    for _ in 0..24 {
        b.advance(5e-4).unwrap();
    }
    let json = serde_json::to_string(&b.checkpoint().unwrap()).unwrap();
    let (mut c, _) = build();
    c.restore(serde_json::from_str(&json).unwrap()).unwrap();
    assert_eq!(c.steps(), 24);
    for w in &whole[24..] {
        let r = c.advance(5e-4).unwrap();
        assert_eq!(r.step, w.step);
        assert_eq!(r.lambda.to_bits(), w.lambda.to_bits());
        assert_eq!(r.reactions, w.reactions);
        assert_eq!(r.iterations, w.iterations);
    }
    assert_eq!(c.dofs(), a.dofs());
    // The bar is softening after the restart: the check covers damaged states.
    let force = top_force(&whole, &top);
    let peak = force.iter().copied().fold(0.0, f64::max);
    assert!(force[47] < 0.9 * peak, "{force:?}");
    // A checkpoint of another model size is refused.
    let small = box_model(softening_law(), [2, 2, 2], H, 0.2, 11);
    let (loading, _) = grips(&small, 2.0 * H);
    let mut d = Solver::new(
        small,
        loading,
        Control::LoadFactor,
        QuasiStaticOptions::default(),
    )
    .unwrap();
    assert!(d.restore(serde_json::from_str(&json).unwrap()).is_err());
}

// ---------------------------------------------------------------------------------------------
// One boundary-condition vocabulary: rigid ties, normal supports, histories of λ, observers.

use ldpm::math::Vec3;
use ldpm::mechanics::{Prescribed as Motion, RefMotion, RigidTie};

/// An elastic 2×2×3 box of 4 mm cubes (jittered) with its bottom face fixed, and the top face's
/// node ids.
fn clamped_box() -> (Model<Elastic>, BoundaryConditions, Vec<u32>) {
    let model = box_model(elastic_law(), [2, 2, 3], H, 0.2, 5);
    let mut bcs = BoundaryConditions::new();
    let bottom: Vec<u32> = nodes_at(&model, 2, 0.0).iter().map(|&n| n as u32).collect();
    bcs.fix_nodes(&bottom);
    let top = nodes_at(&model, 2, 3.0 * H)
        .iter()
        .map(|&n| n as u32)
        .collect();
    (model, bcs, top)
}

fn centroid(model: &Model<Elastic>, nodes: &[u32]) -> Vec3 {
    nodes
        .iter()
        .map(|&n| model.positions()[n as usize])
        .sum::<Vec3>()
        / nodes.len() as f64
}

fn solve(model: &mut Model<Elastic>, bcs: BoundaryConditions) -> (QuasiStatic, StepResult) {
    let mut qs = QuasiStatic::new(
        model,
        bcs,
        Control::LoadFactor,
        QuasiStaticOptions::default(),
    )
    .unwrap();
    let s = qs.advance(model, 1.0).unwrap();
    (qs, s)
}

/// Net force and moment about the origin of every reaction of `bcs` (constraints per DOF, tie
/// `[F; M]` at their reference points, supports along their normals) plus the loads at λ.
fn net_wrench(
    model: &Model<Elastic>,
    bcs: &BoundaryConditions,
    reactions: &[f64],
    lambda: f64,
) -> Vec6 {
    let x = model.positions();
    let mut w = Vec6::zeros();
    let add = |w: &mut Vec6, node: usize, c: usize, f: f64| {
        let mut g = Vec6::zeros();
        g[c] = f;
        if c < 3 {
            let fv = Vec3::new(g[0], g[1], g[2]);
            let m = x[node].cross(&fv);
            g[3] = m[0];
            g[4] = m[1];
            g[5] = m[2];
        }
        *w += g;
    };
    for (i, c) in bcs.constraints.iter().enumerate() {
        add(&mut w, c.node as usize, c.dof.index(), reactions[i]);
    }
    for l in &bcs.loads {
        add(
            &mut w,
            l.node as usize,
            l.dof.index(),
            l.force.value(lambda),
        );
    }
    for (b, t) in bcs.ties.iter().enumerate() {
        let o = bcs.tie_reaction_offset(b);
        let f = Vec3::new(reactions[o], reactions[o + 1], reactions[o + 2]);
        let m =
            Vec3::new(reactions[o + 3], reactions[o + 4], reactions[o + 5]) + t.reference.cross(&f);
        w += Vec6::new(f[0], f[1], f[2], m[0], m[1], m[2]);
    }
    for (k, s) in bcs.supports.iter().enumerate() {
        let r = reactions[bcs.support_reaction_offset(k)];
        for c in 0..3 {
            add(&mut w, s.node as usize, c, r * s.normal[c]);
        }
    }
    w
}

#[test]
fn a_bonded_tie_equals_the_same_motion_prescribed_per_node() {
    let delta = -0.01;
    // Per node: every top DOF fixed, u_z = λ δ.
    let (mut m_a, mut bcs_a, top) = clamped_box();
    let uz = bcs_a.bonded_platen(
        &top,
        Dof::Uz,
        &Motion::Displacement(History::Linear { rate: delta }),
    );
    let (qa, sa) = solve(&mut m_a, bcs_a.clone());
    // A bonded rigid tie whose body has u_z = λ δ and every other DOF fixed.
    let (mut m_b, mut bcs_b, _) = clamped_box();
    let reference = centroid(&m_b, &top);
    let mut tie = RigidTie::bonded(top.clone(), reference);
    for d in Dof::ALL {
        tie = tie.with_motion(d, RefMotion::Fixed);
    }
    tie = tie.with_motion(
        Dof::Uz,
        RefMotion::Prescribed(Motion::Displacement(History::Linear { rate: delta })),
    );
    let t = bcs_b.rigid_tie(tie);
    let (qb, sb) = solve(&mut m_b, bcs_b.clone());
    assert_eq!(sb.iterations, 1);
    let (ua, ub) = (qa.dofs(), qb.dofs());
    let scale = delta.abs();
    for (g, (a, b)) in ua.iter().zip(&ub).enumerate() {
        assert!((a - b).abs() <= 1e-9 * scale, "DOF {g}: {a} vs {b}");
    }
    // The tie's axial reaction is the platen force; its reaction list follows the layout.
    assert_eq!(sb.reactions.len(), bcs_b.n_reactions());
    let fa = resultant(&sa.reactions, &uz);
    let fb = sb.reactions[bcs_b.tie_reaction_offset(t) + 2];
    assert!((fa - fb).abs() <= 1e-8 * fa.abs(), "{fa} vs {fb}");
    // The reaction is the force on the specimen: the platen pushes it down.
    assert!(fa < 0.0, "{fa}");
    // Global equilibrium of the reactions in both descriptions.
    for (m, bcs, s) in [(&m_a, &bcs_a, &sa), (&m_b, &bcs_b, &sb)] {
        let w = net_wrench(m, bcs, &s.reactions, 1.0);
        assert!(w.norm() <= 1e-8 * fa.abs() * 20.0, "{w:?}");
    }
}

#[test]
fn axis_normal_supports_equal_fixed_translations_and_skew_ones_slide() {
    let delta = -0.01;
    // Reference: the bottom face held in u_z only (plus the rigid in-plane motions), the top
    // face pushed down.
    let build = |support: Option<Vec3>| {
        let model = box_model(elastic_law(), [2, 2, 3], H, 0.2, 5);
        let mut bcs = BoundaryConditions::new();
        let bottom: Vec<u32> = nodes_at(&model, 2, 0.0).iter().map(|&n| n as u32).collect();
        let top: Vec<u32> = nodes_at(&model, 2, 3.0 * H)
            .iter()
            .map(|&n| n as u32)
            .collect();
        match support {
            None => {
                for &n in &bottom {
                    bcs.fix(n, Dof::Uz);
                }
            }
            Some(n) => {
                bcs.normal_support(&bottom, &vec![n; bottom.len()]).unwrap();
            }
        }
        for d in [Dof::Ux, Dof::Uy, Dof::Rz] {
            bcs.fix(top[0], d);
        }
        bcs.fix(top[1], Dof::Ux);
        bcs.fix(top[1], Dof::Uy);
        let push = bcs.displacement_on(&top, Dof::Uz, &History::Linear { rate: delta });
        (model, bcs, push, bottom)
    };
    let (mut ma, bcs_a, push_a, _) = build(None);
    let (mut mb, bcs_b, push_b, bottom) = build(Some(Vec3::new(0.0, 0.0, 1.0)));
    let (qa, sa) = solve(&mut ma, bcs_a);
    let (qb, sb) = solve(&mut mb, bcs_b.clone());
    for (a, b) in qa.dofs().iter().zip(&qb.dofs()) {
        assert!((a - b).abs() <= 1e-9 * delta.abs(), "{a} vs {b}");
    }
    let fa = resultant(&sa.reactions, &push_a.collect::<Vec<_>>());
    let fb = resultant(&sb.reactions, &push_b.clone().collect::<Vec<_>>());
    assert!((fa - fb).abs() <= 1e-8 * fa.abs());
    // The supports' reactions carry the load to ground: Σ (normal reactions) = −Σ top force.
    let ns = bcs_b.supports.len();
    let rs: f64 = (0..ns)
        .map(|k| sb.reactions[bcs_b.support_reaction_offset(k)])
        .sum();
    assert!((rs + fb).abs() <= 1e-8 * fb.abs(), "{rs} vs {fb}");
    // Skew normals: n·u = 0 holds exactly at every supported node, the tangential motion is
    // free (the nodes slide), and the reactions balance the platen.
    let n = Vec3::new(0.3, 0.0, 1.0).normalize();
    let (mut mc, bcs_c, push_c, _) = build(Some(n));
    let (qc, sc) = solve(&mut mc, bcs_c.clone());
    let u = qc.displacements();
    let mut slide = 0.0f64;
    for &b in &bottom {
        let ub = Vec3::new(u[b as usize][0], u[b as usize][1], u[b as usize][2]);
        assert!(
            n.dot(&ub).abs() <= 1e-15 + 1e-12 * ub.norm(),
            "n·u = {}",
            n.dot(&ub)
        );
        slide = slide.max(ub.norm());
    }
    assert!(
        slide > 1e-4 * delta.abs(),
        "the supported face slides: {slide}"
    );
    let w = net_wrench(&mc, &bcs_c, &sc.reactions, 1.0);
    let fc = resultant(&sc.reactions, &push_c.collect::<Vec<_>>());
    assert!(w.norm() <= 1e-7 * fc.abs() * 20.0, "{w:?}");
}

#[test]
fn a_tilting_platen_is_softer_than_a_flat_one_and_carries_no_moment() {
    // The top face tied to a sliding platen whose body is pushed down; flat (tilts fixed) or
    // on a spherical seat (tilts free) at the face centroid. A released constraint cannot
    // stiffen: the seat's force is at most the flat platen's; its moments are zero.
    let delta = -0.01;
    let run = |tilting: bool| {
        let (mut m, mut bcs, top) = clamped_box();
        let reference = centroid(&m, &top);
        let mut tie = RigidTie::sliding(top.clone(), reference, Dof::Uz)
            .unwrap()
            .with_motion(
                Dof::Uz,
                RefMotion::Prescribed(Motion::Displacement(History::Linear { rate: delta })),
            );
        if !tilting {
            tie = tie
                .with_motion(Dof::Rx, RefMotion::Fixed)
                .with_motion(Dof::Ry, RefMotion::Fixed);
        }
        let t = bcs.rigid_tie(tie);
        // The sliding tie leaves the top nodes' in-plane translations and twist free; the
        // clamped bottom holds the specimen.
        let (qs, s) = solve(&mut m, bcs.clone());
        let o = bcs.tie_reaction_offset(t);
        (
            s.reactions[o..o + 6].to_vec(),
            qs.tie_displacement(t).unwrap(),
        )
    };
    let (flat, b_flat) = run(false);
    let (seat, b_seat) = run(true);
    assert!(flat[2] < 0.0 && seat[2] < 0.0);
    assert!(
        seat[2].abs() <= flat[2].abs() * (1.0 + 1e-12),
        "{} vs {}",
        seat[2],
        flat[2]
    );
    assert!(
        seat[3] == 0.0 && seat[4] == 0.0,
        "free tilts carry no moment: {seat:?}"
    );
    assert!(b_flat[3] == 0.0 && b_flat[4] == 0.0);
    // The jittered specimen is not symmetric: the seat tilts.
    assert!(b_seat[3].abs() + b_seat[4].abs() > 0.0, "{b_seat:?}");
    assert_eq!(b_seat[2], delta);
}

#[test]
fn a_loaded_tie_on_a_spring_shares_the_load_with_the_specimen() {
    // Closed form for a linear model: a body on a spring k to ground, bonded to the top face
    // (its other DOFs fixed), loaded by F along z. The specimen's axial stiffness K_s comes from
    // the prescribed-motion run: F = (k + K_s) U, the spring carries −k U.
    let delta = -0.01;
    let (mut m, mut bcs, top) = clamped_box();
    let reference = centroid(&m, &top);
    let fixed_tie = |t: RigidTie| {
        let mut t = t;
        for d in Dof::ALL {
            t = t.with_motion(d, RefMotion::Fixed);
        }
        t
    };
    let t = bcs.rigid_tie(
        fixed_tie(RigidTie::bonded(top.clone(), reference)).with_motion(
            Dof::Uz,
            RefMotion::Prescribed(Motion::Displacement(History::Linear { rate: delta })),
        ),
    );
    let (_, s) = solve(&mut m, bcs.clone());
    // The reaction on the specimen is K_s δ.
    let ks = s.reactions[bcs.tie_reaction_offset(t) + 2] / delta;
    assert!(ks > 0.0);
    let k = 0.5 * ks;
    let f = -100.0;
    let (mut m2, mut bcs2, _) = clamped_box();
    let mut spring = nalgebra::SMatrix::<f64, 6, 6>::zeros();
    spring[(2, 2)] = k;
    let t2 = bcs2.rigid_tie(
        fixed_tie(RigidTie::bonded(top, reference))
            .with_motion(Dof::Uz, RefMotion::Force(History::Linear { rate: f }))
            .with_stiffness(spring),
    );
    let (qs2, s2) = solve(&mut m2, bcs2.clone());
    let u = qs2.tie_displacement(t2).unwrap()[2];
    let expected = f / (k + ks);
    assert!(
        (u - expected).abs() <= 1e-9 * expected.abs(),
        "{u} vs {expected}"
    );
    let r = s2.reactions[bcs2.tie_reaction_offset(t2) + 2];
    assert!(
        (r + k * u).abs() <= 1e-9 * (k * u).abs(),
        "spring force {r} vs {}",
        -k * u
    );
}

#[test]
fn boundary_conditions_are_histories_of_the_pseudo_time() {
    // A table history of the top displacement: up to 0.01 mm at λ = 1, back to 0.004 at λ = 2.
    // Each converged step sits on the history (u_z of a top node = d(λ)), and the linear model
    // answers proportionally: reaction(λ) / d(λ) is one stiffness.
    let (mut m, mut bcs, top) = clamped_box();
    let d = History::Table(vec![(0.0, 0.0), (1.0, -0.01), (2.0, -0.004)]);
    let push = bcs.bonded_platen(&top, Dof::Uz, &Motion::Displacement(d.clone()));
    let mut qs = QuasiStatic::new(
        &mut m,
        bcs,
        Control::LoadFactor,
        QuasiStaticOptions::default(),
    )
    .unwrap();
    let steps = qs.run_to(&mut m, 2.0, 0.25).unwrap();
    assert!(steps.len() >= 4);
    let mut stiffness = Vec::new();
    for s in &steps {
        let f = resultant(&s.reactions, &push);
        stiffness.push(f / d.value(s.lambda));
    }
    let u = qs.dofs();
    assert!((u[6 * top[0] as usize + 2] - d.value(2.0)).abs() <= 1e-15);
    for k in &stiffness {
        assert!(
            (k - stiffness[0]).abs() <= 1e-9 * stiffness[0].abs(),
            "{stiffness:?}"
        );
    }
    assert_eq!(steps.last().unwrap().lambda, 2.0);
}

#[test]
fn quasi_static_runs_report_through_the_observer_trait() {
    use ldpm::solver::{Observer, StepContext};
    #[derive(Default)]
    struct Seen {
        start: Option<(usize, f64)>,
        steps: Vec<(usize, f64, f64, f64)>,
        finish: Option<(usize, f64, f64)>,
    }
    impl Observer<Ldpm2011> for Seen {
        fn on_start(&mut self, c: &StepContext<'_, Ldpm2011>) {
            self.start = Some((c.step, c.time));
        }
        fn on_step(&mut self, c: &StepContext<'_, Ldpm2011>) {
            let top_uz: f64 = c.q.iter().map(|q| q[2]).fold(f64::MIN, f64::max);
            self.steps.push((c.step, c.time, c.dt, top_uz));
            assert!(c.v.iter().all(|v| v.norm() == 0.0));
            assert_eq!(c.mass_scaling, 1.0);
        }
        fn should_stop(&mut self, c: &StepContext<'_, Ldpm2011>) -> bool {
            c.step >= 6
        }
        fn on_finish(&mut self, c: &StepContext<'_, Ldpm2011>) {
            let top_uz: f64 = c.q.iter().map(|q| q[2]).fold(f64::MIN, f64::max);
            self.finish = Some((c.step, c.time, top_uz));
        }
    }
    let len = 6.0 * H;
    let mut model = box_model(softening_law(), [2, 2, 6], H, 0.2, 11);
    let (loading, _) = grips(&model, len);
    let mut qs = QuasiStatic::new(
        &mut model,
        loading.bcs(),
        Control::LoadFactor,
        QuasiStaticOptions::default(),
    )
    .unwrap();
    let mut seen = Seen::default();
    let sum = qs.run_observed(&mut model, 0.01, 5e-4, &mut seen).unwrap();
    assert!(sum.stopped_by_observer);
    assert_eq!(sum.steps, 6);
    assert_eq!(seen.start, Some((0, 0.0)));
    assert_eq!(seen.steps.len(), 6);
    let mut prev = 0.0;
    for (i, &(step, time, dt, uz)) in seen.steps.iter().enumerate() {
        assert_eq!(step, i + 1);
        assert!((time - prev - dt).abs() <= 1e-15, "{time} {prev} {dt}");
        // The grips move the top by λ mm: the context's DOFs are the converged ones.
        assert!((uz - time).abs() <= 1e-15, "{uz} vs {time}");
        prev = time;
    }
    let last = seen.steps.last().unwrap();
    assert_eq!(seen.finish, Some((last.0, last.1, last.3)));
    // The energies: internal work of the facets = work of the converged node forces.
    let e = qs.energy(&model);
    assert!(e.internal_work > 0.0);
    assert!(
        (e.external_work - e.internal_work).abs() <= 1e-6 * e.internal_work,
        "{e:?}"
    );
}
