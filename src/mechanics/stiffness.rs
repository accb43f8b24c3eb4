//! Facet 12×12 stiffness and its sparse assembly (formulation §5.1, §7.1).
//!
//! With the strain map `B` of a facet (`e = B [Q_I; Q_J]`, §4.2) and the internal force
//! `F_f = ℓA* Bᵀ σ` (§5.1), the facet stiffness is `K_f = ℓA* Bᵀ D B` with `D = ∂σ/∂e`.

use super::model::Model;
use crate::error::Result;
use crate::law::FacetLaw;
use crate::math::{Mat3, Vec3};
use nalgebra::SMatrix;

/// Which material matrix `D` goes into the facet stiffness.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Tangent {
    /// Initial elastic moduli `diag(E_N, E_T, E_T)` ([`FacetLaw::elastic_moduli`]).
    #[default]
    Elastic,
    /// `diag(max(E_N, E_max), E_T, E_T)` with [`FacetLaw::max_normal_modulus`] (e.g. the
    /// densified modulus E_d); the bound used for stable time steps (§7.1).
    MaxNormal,
    /// The law's tangent ([`FacetLaw::tangent`]) at the current states ([`Model::states`]).
    Current,
}

/// A real sparse matrix in compressed sparse row form (0-based, columns sorted in every row).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CsrMatrix {
    /// Number of rows.
    pub nrows: usize,
    /// Number of columns.
    pub ncols: usize,
    /// Row start offsets into `col_idx` / `values` (length `nrows + 1`).
    pub row_ptr: Vec<usize>,
    /// Column index of every stored entry.
    pub col_idx: Vec<usize>,
    /// Value of every stored entry.
    pub values: Vec<f64>,
}

impl CsrMatrix {
    /// `y = A x`. Errors if the lengths do not match the matrix.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) -> Result<()> {
        crate::error::check_len("CsrMatrix::mul_vec: x", x.len(), self.ncols)?;
        crate::error::check_len("CsrMatrix::mul_vec: y", y.len(), self.nrows)?;
        for (r, yr) in y.iter_mut().enumerate() {
            let mut s = 0.0;
            for p in self.row_ptr[r]..self.row_ptr[r + 1] {
                s += self.values[p] * x[self.col_idx[p]];
            }
            *yr = s;
        }
        Ok(())
    }

    /// The stored value at `(r, c)` (0 where nothing is stored).
    pub fn get(&self, r: usize, c: usize) -> f64 {
        if r >= self.nrows {
            return 0.0;
        }
        let cols = &self.col_idx[self.row_ptr[r]..self.row_ptr[r + 1]];
        match cols.binary_search(&c) {
            Ok(p) => self.values[self.row_ptr[r] + p],
            Err(_) => 0.0,
        }
    }

    /// Iterates over the stored entries as `(row, col, value)` triplets.
    pub fn triplets(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        (0..self.nrows).flat_map(move |r| {
            (self.row_ptr[r]..self.row_ptr[r + 1])
                .map(move |p| (r, self.col_idx[p], self.values[p]))
        })
    }
}

impl<L: FacetLaw> Model<L> {
    fn material_matrix(&self, k: usize, tangent: Tangent) -> Mat3 {
        let (en, et) = self.law().elastic_moduli();
        match tangent {
            Tangent::Elastic => Mat3::from_diagonal(&Vec3::new(en, et, et)),
            Tangent::MaxNormal => {
                let em = self.law().max_normal_modulus().max(en);
                Mat3::from_diagonal(&Vec3::new(em, et, et))
            }
            Tangent::Current => self.law().tangent(self.facet_info(k), &self.states()[k]),
        }
    }

    /// The 12×12 stiffness `K_f = ℓA* Bᵀ D B` of facet `k` on `[Q_I; Q_J]` (N/mm, N, N·mm).
    pub fn facet_stiffness(&self, k: usize, tangent: Tangent) -> SMatrix<f64, 12, 12> {
        let b = self.strain_map(k);
        let d = self.material_matrix(k, tangent);
        let w = self.facet_weight(k);
        b.transpose() * (d * w) * b
    }

    /// Global DOF index of local DOF `c` (0..12) of facet `k`: `6·node + (c mod 6)`.
    pub fn facet_dof(&self, k: usize, c: usize) -> usize {
        6 * self.facet_nodes(k)[c / 6] as usize + c % 6
    }

    /// The block sparsity pattern of the global stiffness: the sorted neighbour node ids of
    /// every node (the nodes it shares a facet with, and itself), and the CSR row offsets and
    /// column indices of a full 6×6 block per neighbour, node-major rows.
    pub fn block_pattern(&self) -> (Vec<Vec<u32>>, Vec<usize>, Vec<usize>) {
        let nn = self.n_nodes();
        let mut nbrs: Vec<Vec<u32>> = Vec::with_capacity(nn);
        for n in 0..nn {
            let mut v: Vec<u32> = self
                .node_facets(n)
                .map(|(k, side)| self.facet_nodes(k)[1 - side])
                .collect();
            v.push(n as u32);
            v.sort_unstable();
            v.dedup();
            nbrs.push(v);
        }
        let mut row_ptr = Vec::with_capacity(6 * nn + 1);
        row_ptr.push(0usize);
        let mut col_idx = Vec::new();
        for nb in &nbrs {
            for _ in 0..6 {
                for &m in nb {
                    for c in 0..6 {
                        col_idx.push(6 * m as usize + c);
                    }
                }
                row_ptr.push(col_idx.len());
            }
        }
        (nbrs, row_ptr, col_idx)
    }

    /// Assembles the global stiffness (6 DOFs per node, node-major) in CSR form. The pattern
    /// holds a full 6×6 block for every pair of nodes joined by a facet; facets are summed in
    /// ascending order (deterministic).
    pub fn assemble_stiffness(&self, tangent: Tangent) -> CsrMatrix {
        let nn = self.n_nodes();
        let (nbrs, row_ptr, col_idx) = self.block_pattern();
        let mut values = vec![0.0; col_idx.len()];
        for k in 0..self.n_facets() {
            let kf = self.facet_stiffness(k, tangent);
            let nodes = self.facet_nodes(k);
            for a in 0..2 {
                let na = nodes[a] as usize;
                for b in 0..2 {
                    let nb = nodes[b];
                    // nb is always in the neighbour list of na.
                    let pos = nbrs[na].binary_search(&nb).unwrap_or(0);
                    for r in 0..6 {
                        let start = row_ptr[6 * na + r] + 6 * pos;
                        for c in 0..6 {
                            values[start + c] += kf[(6 * a + r, 6 * b + c)];
                        }
                    }
                }
            }
        }
        CsrMatrix {
            nrows: 6 * nn,
            ncols: 6 * nn,
            row_ptr,
            col_idx,
            values,
        }
    }
}
