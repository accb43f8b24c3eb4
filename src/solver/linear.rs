//! Sparse linear algebra for the quasi-static Newton solver: the node-block stiffness pattern of
//! a model and its parallel assembly, the restriction to the free DOFs, and the solves — faer
//! sparse Cholesky while the tangent is symmetric positive definite, sparse LU otherwise, with the
//! symbolic factorisations computed once per pattern and reused for every numeric factorisation;
//! block-Jacobi preconditioned conjugate gradients as an option for large SPD systems.
//!
//! The facet stiffness is `K_f = ℓA* Bᵀ D B` (formulation §5.1 with the strain map `B` of §4.2);
//! `D` is chosen by the caller per facet (elastic, secant or the law's tangent).
//!
//! Determinism: assembly sums each node's facets in ascending order (one node per task), and the
//! factorisations run with a fixed [`faer::Par`]; nothing depends on hash order or on atomics.

use crate::error::{Error, Result};
use crate::law::FacetLaw;
use crate::math::Mat3;
use crate::mechanics::Model;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuRef, NumericLu, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use nalgebra::{DMatrix, SMatrix};
use std::time::Instant;

#[cfg(feature = "parallel")]
use rayon::prelude::*;

/// Which linear solver the Newton iterations use.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum LinearSolverKind {
    /// Sparse direct: Cholesky `LLᵀ` while the (free-DOF) tangent is SPD, partial-pivoting LU
    /// when Cholesky fails (softening, non-symmetric friction coupling). Default.
    #[default]
    Direct,
    /// Conjugate gradients preconditioned by the inverse 6×6 node blocks (free DOFs only), for
    /// large models with SPD tangents (elastic or secant). A non-SPD tangent or no convergence
    /// within `max_iterations` is reported as an error (the Newton solver then falls back to a
    /// stiffer tangent or cuts the step).
    Cg {
        /// Relative residual `‖K x − b‖/‖b‖` to reach.
        tolerance: f64,
        /// Iteration cap.
        max_iterations: usize,
    },
}

/// Which factorisation the last [`FreeSystem::factor`] produced.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum FactorKind {
    /// Sparse Cholesky `LLᵀ`.
    Cholesky,
    /// Sparse LU with partial pivoting.
    Lu,
    /// No factorisation: preconditioned CG (block-Jacobi preconditioner prepared).
    Cg,
}

/// Which factorisations [`FreeSystem::factor`] may use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum FactorMode {
    /// Cholesky only: a matrix that is not positive definite is an error (elastic and secant
    /// tangents, which are SPD once the rigid-body motions are constrained).
    Spd,
    /// Cholesky first, LU when Cholesky fails (symmetric tangents that may be indefinite).
    Symmetric,
    /// LU directly (non-symmetric tangents).
    General,
}

/// The global stiffness pattern of a model: for every node a full 6×6 block per neighbour (the
/// nodes it shares a facet with, and itself), node-major rows in CSR form with sorted columns.
///
/// The values of a matrix on this pattern are stored node by node: the 6 rows of node `n` are
/// contiguous, so nodes are assembled in parallel without any scatter conflicts.
#[derive(Clone, Debug)]
pub struct BlockPattern {
    n_nodes: usize,
    /// Sorted neighbour node ids (including the node itself) of every node.
    nbrs: Vec<Vec<u32>>,
    /// CSR row offsets (length `6 n_nodes + 1`).
    row_ptr: Vec<usize>,
    /// CSR column of every entry.
    col_idx: Vec<usize>,
}

impl BlockPattern {
    /// The pattern of `model`.
    pub fn new<L: FacetLaw>(model: &Model<L>) -> Self {
        let nn = model.n_nodes();
        let (nbrs, row_ptr, col_idx) = model.block_pattern();
        BlockPattern {
            n_nodes: nn,
            nbrs,
            row_ptr,
            col_idx,
        }
    }

    /// The pattern with a full 6×6 block for every `(n, m)`, `m` in the sorted, duplicate-free
    /// list `nbrs[n]` (node-major rows; e.g. the generalized coordinates of a quasi-static
    /// analysis with rigid ties, whose bodies are extra "nodes").
    pub fn from_neighbours(nbrs: Vec<Vec<u32>>) -> Self {
        let n_nodes = nbrs.len();
        let mut row_ptr = Vec::with_capacity(6 * n_nodes + 1);
        row_ptr.push(0usize);
        let mut col_idx = Vec::new();
        for nb in &nbrs {
            for _ in 0..6 {
                for &m in nb {
                    col_idx.extend((0..6).map(|c| 6 * m as usize + c));
                }
                row_ptr.push(col_idx.len());
            }
        }
        BlockPattern {
            n_nodes,
            nbrs,
            row_ptr,
            col_idx,
        }
    }

    /// The sorted neighbour lists (block columns) of every node.
    pub fn neighbours(&self) -> &[Vec<u32>] {
        &self.nbrs
    }

    /// Number of rows (= columns) `6·n_nodes`.
    pub fn n_dofs(&self) -> usize {
        6 * self.n_nodes
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.col_idx.len()
    }

    /// CSR row offsets.
    pub fn row_ptr(&self) -> &[usize] {
        &self.row_ptr
    }

    /// CSR column indices.
    pub fn col_idx(&self) -> &[usize] {
        &self.col_idx
    }

    /// Assembles `K = Σ_f ℓA* Bᵀ D_f B` into `values` (length [`BlockPattern::nnz`]), with the
    /// 3×3 material matrix `D_f = d(f)` (MPa) of every facet. Each node's rows are a sum over its
    /// facets in ascending order, the same for any thread count.
    pub fn assemble<L: FacetLaw>(
        &self,
        model: &Model<L>,
        d: &(dyn Fn(usize) -> Mat3 + Sync),
        values: &mut Vec<f64>,
    ) {
        values.resize(self.nnz(), 0.0);
        // Split the value array into per-node slices (6 rows × 6·|nbrs| columns each).
        let mut slices: Vec<(usize, &mut [f64])> = Vec::with_capacity(self.n_nodes);
        let mut rest: &mut [f64] = values.as_mut_slice();
        for n in 0..self.n_nodes {
            let len = 36 * self.nbrs[n].len();
            let (a, b) = rest.split_at_mut(len);
            slices.push((n, a));
            rest = b;
        }
        let node = |(n, out): &mut (usize, &mut [f64])| {
            let n = *n;
            out.iter_mut().for_each(|v| *v = 0.0);
            let nb = &self.nbrs[n];
            let width = 6 * nb.len();
            for (k, side) in model.node_facets(n) {
                let b: SMatrix<f64, 3, 12> = model.strain_map(k);
                let info = model.facet_info(k);
                let w = info.weight();
                let bs = b.fixed_columns::<6>(6 * side).transpose();
                let m: SMatrix<f64, 6, 3> = bs * (d(k) * w);
                let rows: SMatrix<f64, 6, 12> = m * b;
                let fnodes = model.facet_nodes(k);
                for (half, &fnode) in fnodes.iter().enumerate() {
                    // fnode is a neighbour of n (or n itself) by construction.
                    let pos = nb.binary_search(&fnode).unwrap_or(0);
                    for r in 0..6 {
                        let start = r * width + 6 * pos;
                        for c in 0..6 {
                            out[start + c] += rows[(r, 6 * half + c)];
                        }
                    }
                }
            }
        };
        #[cfg(feature = "parallel")]
        slices.par_iter_mut().with_min_len(64).for_each(node);
        #[cfg(not(feature = "parallel"))]
        slices.iter_mut().for_each(node);
    }

    /// `y = K x` for values on this pattern (full DOF vectors).
    pub fn mul_vec(&self, values: &[f64], x: &[f64], y: &mut [f64]) {
        let row = |r: usize| -> f64 {
            let mut s = 0.0;
            for p in self.row_ptr[r]..self.row_ptr[r + 1] {
                s += values[p] * x[self.col_idx[p]];
            }
            s
        };
        #[cfg(feature = "parallel")]
        y.par_iter_mut()
            .with_min_len(256)
            .enumerate()
            .for_each(|(r, yr)| *yr = row(r));
        #[cfg(not(feature = "parallel"))]
        y.iter_mut().enumerate().for_each(|(r, yr)| *yr = row(r));
    }
}

const NONE: usize = usize::MAX;

/// The stiffness restricted to the free DOFs, with its factorisation.
///
/// Built once per constraint set from a [`BlockPattern`]: the gather maps from the global values
/// to the lower triangle (Cholesky) and to the full free block (LU, CG) are computed once, and so
/// are the symbolic factorisations (AMD / COLAMD orderings, elimination trees, supernodes) the
/// first time each is needed; every [`FreeSystem::factor`] then only gathers values and runs a
/// numeric factorisation.
pub struct FreeSystem {
    n: usize,
    /// Global DOF of every free DOF (ascending).
    free: Vec<usize>,
    /// Free index of every global DOF, or `NONE`.
    g2f: Vec<usize>,
    kind: LinearSolverKind,
    par: Par,
    // Lower triangle of K_ff in CSC (= upper triangle of the CSR rows).
    low_ptr: Vec<usize>,
    low_idx: Vec<usize>,
    low_gather: Vec<usize>,
    low_vals: Vec<f64>,
    // Full K_ff: CSR rows of K_ff, read by faer as the CSC of K_ffᵀ.
    full_ptr: Vec<usize>,
    full_idx: Vec<usize>,
    full_gather: Vec<usize>,
    full_vals: Vec<f64>,
    sym_llt: Option<SymbolicCholesky<usize>>,
    sym_lu: Option<SymbolicLu<usize>>,
    llt_vals: Vec<f64>,
    lu: NumericLu<usize, f64>,
    /// Inverse diagonal blocks (per node, its free DOFs) for the CG preconditioner.
    precond: Vec<(Vec<usize>, DMatrix<f64>)>,
    current: Option<FactorKind>,
    /// Wall time spent in numeric factorisations and solves so far, s.
    pub(crate) time: f64,
    /// Number of numeric factorisations so far.
    pub(crate) factorizations: usize,
    /// CG iterations of the last solve.
    pub(crate) cg_iterations: usize,
}

impl std::fmt::Debug for FreeSystem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FreeSystem")
            .field("n", &self.n)
            .field("kind", &self.kind)
            .field("current", &self.current)
            .finish()
    }
}

impl FreeSystem {
    /// The free-DOF system of `pattern` with the DOFs flagged `fixed` removed.
    ///
    /// `parallel` selects the faer parallelism of the factorisations and solves (rayon over the
    /// current pool) or a sequential run; without the crate's `parallel` feature the run is
    /// always sequential.
    pub fn new(
        pattern: &BlockPattern,
        fixed: &[bool],
        kind: LinearSolverKind,
        parallel: bool,
    ) -> Result<Self> {
        let nd = pattern.n_dofs();
        crate::error::check_len("FreeSystem: fixed", fixed.len(), nd)?;
        if let LinearSolverKind::Cg {
            tolerance,
            max_iterations,
        } = kind
        {
            if !(tolerance.is_finite() && tolerance > 0.0 && tolerance < 1.0) {
                return Err(Error::param("cg.tolerance", tolerance, "must be in (0, 1)"));
            }
            if max_iterations == 0 {
                return Err(Error::param("cg.max_iterations", 0, "must be >= 1"));
            }
        }
        let mut g2f = vec![NONE; nd];
        let mut free = Vec::new();
        for (g, &f) in fixed.iter().enumerate() {
            if !f {
                g2f[g] = free.len();
                free.push(g);
            }
        }
        let n = free.len();
        let (rp, ci) = (pattern.row_ptr(), pattern.col_idx());
        let mut low_ptr = Vec::with_capacity(n + 1);
        let mut low_idx = Vec::new();
        let mut low_gather = Vec::new();
        let mut full_ptr = Vec::with_capacity(n + 1);
        let mut full_idx = Vec::new();
        let mut full_gather = Vec::new();
        low_ptr.push(0);
        full_ptr.push(0);
        for (j, &g) in free.iter().enumerate() {
            for p in rp[g]..rp[g + 1] {
                let i = g2f[ci[p]];
                if i == NONE {
                    continue;
                }
                full_idx.push(i);
                full_gather.push(p);
                if i >= j {
                    low_idx.push(i);
                    low_gather.push(p);
                }
            }
            low_ptr.push(low_idx.len());
            full_ptr.push(full_idx.len());
        }
        #[cfg(feature = "parallel")]
        let par = if parallel { Par::rayon(0) } else { Par::Seq };
        // Without the `parallel` feature faer is built without rayon: always sequential.
        #[cfg(not(feature = "parallel"))]
        let par = {
            let _ = parallel;
            Par::Seq
        };
        Ok(FreeSystem {
            n,
            free,
            g2f,
            kind,
            par,
            low_vals: vec![0.0; low_idx.len()],
            low_ptr,
            low_idx,
            low_gather,
            full_vals: vec![0.0; full_idx.len()],
            full_ptr,
            full_idx,
            full_gather,
            sym_llt: None,
            sym_lu: None,
            llt_vals: Vec::new(),
            lu: NumericLu::new(),
            precond: Vec::new(),
            current: None,
            time: 0.0,
            factorizations: 0,
            cg_iterations: 0,
        })
    }

    /// Number of free DOFs.
    pub fn n_free(&self) -> usize {
        self.n
    }

    /// Global DOF of every free DOF, ascending.
    pub fn free_dofs(&self) -> &[usize] {
        &self.free
    }

    /// Free index of global DOF `g`, if it is free.
    pub fn free_index(&self, g: usize) -> Option<usize> {
        self.g2f.get(g).copied().filter(|&i| i != NONE)
    }

    /// The factorisation in use, if any.
    pub fn current(&self) -> Option<FactorKind> {
        self.current
    }

    fn low_ref(&self) -> SparseColMatRef<'_, usize, f64> {
        // The pattern is valid by construction (sorted, in range).
        let sym = SymbolicSparseColMatRef::new_checked(
            self.n,
            self.n,
            &self.low_ptr,
            None,
            &self.low_idx,
        );
        SparseColMatRef::new(sym, &self.low_vals)
    }

    fn full_ref(&self) -> SparseColMatRef<'_, usize, f64> {
        let sym = SymbolicSparseColMatRef::new_checked(
            self.n,
            self.n,
            &self.full_ptr,
            None,
            &self.full_idx,
        );
        SparseColMatRef::new(sym, &self.full_vals)
    }

    /// Factorises the free block of the global matrix `values` (on the pattern this system was
    /// built from) as `mode` allows. For [`LinearSolverKind::Cg`] only the block-Jacobi
    /// preconditioner is prepared (the matrix must then be SPD).
    pub fn factor(&mut self, values: &[f64], mode: FactorMode) -> Result<FactorKind> {
        if values.len()
            < self
                .low_gather
                .iter()
                .chain(&self.full_gather)
                .max()
                .map_or(0, |m| m + 1)
        {
            return Err(Error::Invalid(format!(
                "FreeSystem::factor: {} values for the pattern",
                values.len()
            )));
        }
        let t0 = Instant::now();
        self.current = None;
        let r = self.factor_inner(values, mode);
        self.time += t0.elapsed().as_secs_f64();
        let k = r?;
        self.factorizations += 1;
        self.current = Some(k);
        Ok(k)
    }

    fn factor_inner(&mut self, values: &[f64], mode: FactorMode) -> Result<FactorKind> {
        if self.n == 0 {
            return Ok(FactorKind::Cholesky);
        }
        if let LinearSolverKind::Cg { .. } = self.kind {
            for (v, &p) in self.full_vals.iter_mut().zip(&self.full_gather) {
                *v = values[p];
            }
            self.prepare_preconditioner()?;
            return Ok(FactorKind::Cg);
        }
        if mode != FactorMode::General {
            for (v, &p) in self.low_vals.iter_mut().zip(&self.low_gather) {
                *v = values[p];
            }
            if self.sym_llt.is_none() {
                let sym = factorize_symbolic_cholesky(
                    self.low_ref().symbolic(),
                    Side::Lower,
                    SymmetricOrdering::Amd,
                    CholeskySymbolicParams::default(),
                )
                .map_err(|e| Error::Invalid(format!("symbolic Cholesky failed: {e:?}")))?;
                self.sym_llt = Some(sym);
            }
            let sym = self.sym_llt.as_ref().expect("set above");
            self.llt_vals.resize(sym.len_val(), 0.0);
            let req = sym.factorize_numeric_llt_scratch::<f64>(self.par, Default::default());
            let mut buf = MemBuffer::try_new(req).map_err(|_| {
                Error::Invalid("out of memory in the Cholesky factorisation".into())
            })?;
            let a = {
                let sym_a = SymbolicSparseColMatRef::new_checked(
                    self.n,
                    self.n,
                    &self.low_ptr,
                    None,
                    &self.low_idx,
                );
                SparseColMatRef::new(sym_a, &self.low_vals)
            };
            let ok = sym
                .factorize_numeric_llt::<f64>(
                    &mut self.llt_vals,
                    a,
                    Side::Lower,
                    Default::default(),
                    self.par,
                    MemStack::new(&mut buf),
                    Default::default(),
                )
                .is_ok();
            if ok {
                return Ok(FactorKind::Cholesky);
            }
            if mode == FactorMode::Spd {
                return Err(Error::SingularTangent(
                    "not positive definite (Cholesky failed); are all rigid-body motions \
                     constrained?"
                        .into(),
                ));
            }
        }
        for (v, &p) in self.full_vals.iter_mut().zip(&self.full_gather) {
            *v = values[p];
        }
        if self.sym_lu.is_none() {
            let sym = factorize_symbolic_lu(self.full_ref().symbolic(), Default::default())
                .map_err(|e| Error::Invalid(format!("symbolic LU failed: {e:?}")))?;
            self.sym_lu = Some(sym);
        }
        let sym = self.sym_lu.as_ref().expect("set above");
        let req = sym.factorize_numeric_lu_scratch::<f64>(self.par, Default::default());
        let mut buf = MemBuffer::try_new(req)
            .map_err(|_| Error::Invalid("out of memory in the LU factorisation".into()))?;
        let a = {
            let sym_a = SymbolicSparseColMatRef::new_checked(
                self.n,
                self.n,
                &self.full_ptr,
                None,
                &self.full_idx,
            );
            SparseColMatRef::new(sym_a, &self.full_vals)
        };
        sym.factorize_numeric_lu::<f64>(
            &mut self.lu,
            a,
            self.par,
            MemStack::new(&mut buf),
            Default::default(),
        )
        .map_err(|e| {
            Error::SingularTangent(format!(
                "LU failed ({e:?}); are all rigid-body motions constrained?"
            ))
        })?;
        Ok(FactorKind::Lu)
    }

    /// Solves `K_ff x = b` in place (`rhs` = b on entry, x on exit; free-DOF order) with the last
    /// factorisation. A non-finite solution (singular tangent) is an error.
    pub fn solve(&mut self, rhs: &mut [f64]) -> Result<()> {
        crate::error::check_len("FreeSystem::solve: rhs", rhs.len(), self.n)?;
        if self.n == 0 {
            return Ok(());
        }
        let t0 = Instant::now();
        let r = self.solve_inner(rhs);
        self.time += t0.elapsed().as_secs_f64();
        r?;
        if !rhs.iter().all(|v| v.is_finite()) {
            return Err(Error::SingularTangent(
                "the linear solve gave non-finite values; are all rigid-body motions \
                 constrained?"
                    .into(),
            ));
        }
        Ok(())
    }

    fn solve_inner(&mut self, rhs: &mut [f64]) -> Result<()> {
        match self.current {
            None => Err(Error::Invalid("FreeSystem::solve before factor".into())),
            Some(FactorKind::Cholesky) => {
                let sym = self.sym_llt.as_ref().expect("factored");
                let req = sym.solve_in_place_scratch::<f64>(1, self.par);
                let mut buf = MemBuffer::new(req);
                LltRef::new(sym, &self.llt_vals).solve_in_place_with_conj(
                    Conj::No,
                    MatMut::from_column_major_slice_mut(rhs, self.n, 1),
                    self.par,
                    MemStack::new(&mut buf),
                );
                Ok(())
            }
            Some(FactorKind::Lu) => {
                let sym = self.sym_lu.as_ref().expect("factored");
                let req = sym.solve_transpose_in_place_scratch::<f64>(1, self.par);
                let mut buf = MemBuffer::new(req);
                // faer holds K_ffᵀ (our CSR rows read as CSC): solve with its transpose.
                LuRef::new_unchecked(sym, &self.lu).solve_transpose_in_place_with_conj(
                    Conj::No,
                    MatMut::from_column_major_slice_mut(rhs, self.n, 1),
                    self.par,
                    MemStack::new(&mut buf),
                );
                Ok(())
            }
            Some(FactorKind::Cg) => self.cg(rhs),
        }
    }

    /// `y = K_ff x` (free-DOF vectors) with the values of the last factorisation.
    fn mul_free(&self, x: &[f64], y: &mut [f64]) {
        let row = |r: usize| -> f64 {
            let mut s = 0.0;
            for p in self.full_ptr[r]..self.full_ptr[r + 1] {
                s += self.full_vals[p] * x[self.full_idx[p]];
            }
            s
        };
        #[cfg(feature = "parallel")]
        y.par_iter_mut()
            .with_min_len(256)
            .enumerate()
            .for_each(|(r, yr)| *yr = row(r));
        #[cfg(not(feature = "parallel"))]
        y.iter_mut().enumerate().for_each(|(r, yr)| *yr = row(r));
    }

    fn prepare_preconditioner(&mut self) -> Result<()> {
        self.precond.clear();
        let mut i = 0;
        while i < self.n {
            let node = self.free[i] / 6;
            let mut idx = vec![i];
            while i + idx.len() < self.n && self.free[i + idx.len()] / 6 == node {
                idx.push(i + idx.len());
            }
            let m = idx.len();
            let mut blk = DMatrix::<f64>::zeros(m, m);
            for (a, &r) in idx.iter().enumerate() {
                for p in self.full_ptr[r]..self.full_ptr[r + 1] {
                    let c = self.full_idx[p];
                    if c >= idx[0] && c <= idx[m - 1] {
                        blk[(a, c - idx[0])] = self.full_vals[p];
                    }
                }
            }
            let inv = match blk.clone().cholesky() {
                Some(ch) => ch.inverse(),
                None => {
                    return Err(Error::Invalid(format!(
                        "CG: the diagonal block of node {node} is not positive definite"
                    )))
                }
            };
            i += m;
            self.precond.push((idx, inv));
        }
        Ok(())
    }

    fn apply_preconditioner(&self, r: &[f64], z: &mut [f64]) {
        for (idx, inv) in &self.precond {
            for (a, &ia) in idx.iter().enumerate() {
                let mut s = 0.0;
                for (b, &ib) in idx.iter().enumerate() {
                    s += inv[(a, b)] * r[ib];
                }
                z[ia] = s;
            }
        }
    }

    fn cg(&mut self, rhs: &mut [f64]) -> Result<()> {
        let (tol, max_it) = match self.kind {
            LinearSolverKind::Cg {
                tolerance,
                max_iterations,
            } => (tolerance, max_iterations),
            LinearSolverKind::Direct => unreachable!("cg only with the Cg kind"),
        };
        let n = self.n;
        let dot = |a: &[f64], b: &[f64]| -> f64 { a.iter().zip(b).map(|(x, y)| x * y).sum() };
        let bnorm = dot(rhs, rhs).sqrt();
        let mut x = vec![0.0; n];
        if bnorm == 0.0 {
            rhs.copy_from_slice(&x);
            self.cg_iterations = 0;
            return Ok(());
        }
        let mut r = rhs.to_vec();
        let mut z = vec![0.0; n];
        self.apply_preconditioner(&r, &mut z);
        let mut p = z.clone();
        let mut rz = dot(&r, &z);
        let mut ap = vec![0.0; n];
        for it in 1..=max_it {
            self.mul_free(&p, &mut ap);
            let pap = dot(&p, &ap);
            if pap.is_nan() || pap <= 0.0 {
                return Err(Error::Invalid(format!(
                    "CG: the tangent is not positive definite (pᵀKp = {pap:e} at iteration {it})"
                )));
            }
            let alpha = rz / pap;
            for k in 0..n {
                x[k] += alpha * p[k];
                r[k] -= alpha * ap[k];
            }
            let rn = dot(&r, &r).sqrt();
            if rn <= tol * bnorm {
                self.cg_iterations = it;
                rhs.copy_from_slice(&x);
                return Ok(());
            }
            self.apply_preconditioner(&r, &mut z);
            let rz_new = dot(&r, &z);
            let beta = rz_new / rz;
            rz = rz_new;
            for k in 0..n {
                p[k] = z[k] + beta * p[k];
            }
        }
        Err(Error::Invalid(format!(
            "CG did not reach the relative residual {tol:e} in {max_it} iterations"
        )))
    }
}
