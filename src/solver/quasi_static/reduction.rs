//! The unknowns of a quasi-static analysis under [`BoundaryConditions`]: the node DOFs `Q` as a
//! linear map `Q = S z` of the solver's generalized coordinates `z`, with the rigid ties and
//! normal supports built into `S` (master–slave elimination) instead of being enforced by
//! penalties or multipliers.
//!
//! `z` has six entries per node and six per tie body (after the nodes, body `b` at "node"
//! `n_nodes + b`). Per node `i`, `Q_i = Σ_a A_{ia} z_a` over at most two targets:
//!
//! - a free node: `Q_i = z_i`;
//! - a node with normal supports `n_1..n_m` (m ≤ 3, linearly independent): its translations
//!   `u_i = R z_{i,u}` in an orthonormal frame `R = [t_1 … t_{3−m} | e_1 … e_m]` whose last `m`
//!   columns span the normals (Gram–Schmidt of `n_1..n_m`); those `m` entries of `z_i` are held
//!   at zero, so `n_k·u_i = 0` exactly and tangential sliding is free;
//! - a node of rigid tie `b` with the tied components `m` (mask): `Q_i = (I − M) z_i + M T_i z_b`
//!   (`M = diag(m)`, `T_i` the small-rotation rigid map of [`RigidTie::transform`]); the tied
//!   entries of `z_i` are held at zero.
//!
//! Then the internal forces are `f_z = Sᵀ f_Q` and the stiffness `K_z = Sᵀ K S`, assembled block
//! by block from the node-block stiffness in ascending node order (deterministic). A model
//! without ties and supports has `S = I`: `z = Q` and nothing is transformed.

use super::super::linear::BlockPattern;
use crate::error::{Error, Result};
use crate::math::{Mat3, Mat6, Vec3, Vec6};
use crate::mechanics::{BoundaryConditions, Dof, RefMotion};

/// How the DOFs of one node follow the generalized coordinates.
#[derive(Clone, Debug)]
enum NodeMap {
    /// `Q_i = z_i`.
    Identity,
    /// `u_i = R z_{i,u}`, `θ_i = z_{i,θ}`; the last translation entries (as many as the
    /// node's supports) are held.
    Frame { r: Mat3 },
    /// `Q_i = (I − M) z_i + M T z_b`, with `b` the body's coordinate block.
    Tied {
        body: usize,
        tied: [bool; 6],
        t: Box<Mat6>,
    },
}

/// The supports of one node: their indices and normals, and the inverse Gram matrix of the
/// normals (for the reactions).
#[derive(Clone, Debug)]
pub(super) struct NodeSupports {
    pub node: usize,
    pub items: Vec<(usize, Vec3)>,
    pub gram_inv: Mat3,
}

/// `Q = S z` for one set of boundary conditions (see the module docs).
#[derive(Clone, Debug)]
pub(super) struct Reduction {
    n_nodes: usize,
    n_bodies: usize,
    maps: Vec<NodeMap>,
    /// Generalized coordinates the map itself holds at zero (tied entries of tied nodes, the
    /// normal entries of supported ones).
    pub held: Vec<bool>,
    /// The supports, grouped by node (ascending).
    pub supports: Vec<NodeSupports>,
    /// The nodes of every tie, ascending.
    pub tie_nodes: Vec<Vec<usize>>,
    identity: bool,
}

impl Reduction {
    /// The map for `bcs` on a model with the node positions `x` (mm). Errors on what the
    /// quasi-static solver does not support: a node in two ties, a node both tied and
    /// supported, a supported node with a prescribed translation, dependent support normals.
    pub fn new(bcs: &BoundaryConditions, x: &[Vec3]) -> Result<Self> {
        let nn = x.len();
        let nb = bcs.ties.len();
        let mut maps = vec![NodeMap::Identity; nn];
        let mut held = vec![false; 6 * (nn + nb)];
        let mut tie_nodes = Vec::with_capacity(nb);
        for (b, tie) in bcs.ties.iter().enumerate() {
            let mut nodes: Vec<usize> = tie.nodes.iter().map(|&n| n as usize).collect();
            nodes.sort_unstable();
            for &n in &nodes {
                if let NodeMap::Tied { body, .. } = maps[n] {
                    return Err(Error::Invalid(format!(
                        "quasi-static: node {n} is in ties[{body}] and ties[{b}]; the quasi-static \
                         solver ties a node to one body at most"
                    )));
                }
                maps[n] = NodeMap::Tied {
                    body: nn + b,
                    tied: tie.tied,
                    t: Box::new(tie.transform(&x[n])),
                };
                for c in (0..6).filter(|&c| tie.tied[c]) {
                    held[6 * n + c] = true;
                }
            }
            // Body DOFs that move no tied component and have no spring are held at zero (as
            // the explicit solver's inert DOFs); a load on one has nothing to act on.
            for k in 0..6 {
                let moves = nodes.iter().any(|&n| match &maps[n] {
                    NodeMap::Tied { t, tied, .. } => (0..6).any(|c| tied[c] && t[(c, k)] != 0.0),
                    _ => false,
                });
                let sprung = tie
                    .stiffness
                    .as_ref()
                    .is_some_and(|m| m.row(k).iter().any(|v| *v != 0.0));
                if moves || sprung {
                    continue;
                }
                match &tie.motion[k] {
                    RefMotion::Free => held[6 * (nn + b) + k] = true,
                    RefMotion::Force(_) => {
                        return Err(Error::param(
                            &format!("ties[{b}].motion[{:?}]", Dof::ALL[k]),
                            "Force",
                            "this body DOF moves no tied component and has no spring",
                        ))
                    }
                    RefMotion::Fixed | RefMotion::Prescribed(_) => {}
                }
            }
            tie_nodes.push(nodes);
        }
        // Supports grouped by node, in the order of the list within a node.
        let mut order: Vec<usize> = (0..bcs.supports.len()).collect();
        order.sort_by_key(|&k| (bcs.supports[k].node, k));
        let mut supports: Vec<NodeSupports> = Vec::new();
        for k in order {
            let s = &bcs.supports[k];
            let n = s.node as usize;
            match supports.last_mut() {
                Some(g) if g.node == n => g.items.push((k, s.normal)),
                _ => supports.push(NodeSupports {
                    node: n,
                    items: vec![(k, s.normal)],
                    gram_inv: Mat3::identity(),
                }),
            }
        }
        for g in &mut supports {
            let n = g.node;
            if let NodeMap::Tied { body, .. } = maps[n] {
                return Err(Error::Invalid(format!(
                    "quasi-static: node {n} has normal supports and is in ties[{}]; the \
                     quasi-static solver supports a node or ties it, not both",
                    body - nn
                )));
            }
            let m = g.items.len();
            // Orthonormal basis of span(n_k) by Gram–Schmidt, completed to a frame.
            let mut e: Vec<Vec3> = Vec::with_capacity(3);
            for (k, nrm) in &g.items {
                let mut v = *nrm;
                for u in &e {
                    v -= u * u.dot(&v);
                }
                let len = v.norm();
                if len < 1e-6 {
                    return Err(Error::Invalid(format!(
                        "quasi-static: the normal of supports[{k}] on node {n} depends on the \
                         node's other support normals"
                    )));
                }
                e.push(v / len);
            }
            let mut gram = Mat3::identity();
            for a in 0..m {
                for b in 0..m {
                    gram[(a, b)] = g.items[a].1.dot(&g.items[b].1);
                }
            }
            g.gram_inv = gram.try_inverse().unwrap_or_else(Mat3::identity);
            // Tangents: the coordinate axes least aligned with the normals, orthogonalized.
            let mut frame: Vec<Vec3> = Vec::with_capacity(3);
            for axis in 0..3 {
                if frame.len() + m == 3 {
                    break;
                }
                let mut v = Vec3::zeros();
                v[axis] = 1.0;
                for u in e.iter().chain(frame.iter()) {
                    v -= u * u.dot(&v);
                }
                let len = v.norm();
                if len > 1e-3 {
                    frame.push(v / len);
                }
            }
            frame.extend(e);
            let r = Mat3::from_columns(&frame);
            maps[n] = NodeMap::Frame { r };
            for c in (3 - m)..3 {
                held[6 * n + c] = true;
            }
        }
        for (i, c) in bcs.constraints.iter().enumerate() {
            let n = c.node as usize;
            if matches!(maps[n], NodeMap::Frame { .. }) && !c.dof.is_rotation() {
                return Err(Error::Invalid(format!(
                    "quasi-static: constraints[{i}] prescribes node {n} DOF {:?}, a node with \
                     normal supports; prescribe its translations or support it, not both",
                    c.dof
                )));
            }
        }
        let identity = nb == 0 && supports.is_empty();
        Ok(Reduction {
            n_nodes: nn,
            n_bodies: nb,
            maps,
            held,
            supports,
            tie_nodes,
            identity,
        })
    }

    /// Number of generalized coordinates, `6·(n_nodes + n_ties)`.
    pub fn n_z(&self) -> usize {
        6 * (self.n_nodes + self.n_bodies)
    }

    /// The generalized coordinate of node DOF `dof` (`6·node + c`) where the node owns it
    /// (`z_i[c]`): free nodes, rotations of supported nodes, untied components of tied nodes.
    pub fn own_coordinate(&self, node: usize, dof: Dof) -> usize {
        6 * node + dof.index()
    }

    /// The targets `(z-node, A)` of node `i`, `Q_i = Σ A z_a`.
    fn targets(&self, i: usize, out: &mut Vec<(usize, Mat6)>) {
        out.clear();
        match &self.maps[i] {
            NodeMap::Identity => out.push((i, Mat6::identity())),
            NodeMap::Frame { r, .. } => {
                let mut a = Mat6::identity();
                a.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
                out.push((i, a));
            }
            NodeMap::Tied { body, tied, t } => {
                let mut own = Mat6::zeros();
                let mut via = Mat6::zeros();
                for c in 0..6 {
                    if tied[c] {
                        via.set_row(c, &t.row(c));
                    } else {
                        own[(c, c)] = 1.0;
                    }
                }
                out.push((i, own));
                out.push((*body, via));
            }
        }
    }

    /// Coefficients on `z` of the node-DOF combination `Σ w Q[dof]` (`dof = 6·node + c`),
    /// merged and sorted by coordinate.
    pub fn combination(&self, c: &[(usize, f64)]) -> Vec<(usize, f64)> {
        if self.identity {
            return c.to_vec();
        }
        let mut out: Vec<(usize, f64)> = Vec::new();
        let mut t = Vec::new();
        for &(dof, w) in c {
            let (i, comp) = (dof / 6, dof % 6);
            self.targets(i, &mut t);
            for (a, m) in &t {
                for k in 0..6 {
                    let v = m[(comp, k)];
                    if v != 0.0 {
                        out.push((6 * a + k, w * v));
                    }
                }
            }
        }
        out.sort_by_key(|p| p.0);
        let mut merged: Vec<(usize, f64)> = Vec::with_capacity(out.len());
        for (d, w) in out {
            match merged.last_mut() {
                Some(last) if last.0 == d => last.1 += w,
                _ => merged.push((d, w)),
            }
        }
        merged
    }

    /// `Q = S z` per node.
    pub fn expand(&self, z: &[f64], q: &mut [Vec6]) {
        for (i, qi) in q.iter_mut().enumerate() {
            let zi = &z[6 * i..6 * i + 6];
            match &self.maps[i] {
                NodeMap::Identity => *qi = Vec6::from_column_slice(zi),
                NodeMap::Frame { r, .. } => {
                    let u = r * Vec3::new(zi[0], zi[1], zi[2]);
                    *qi = Vec6::new(u[0], u[1], u[2], zi[3], zi[4], zi[5]);
                }
                NodeMap::Tied { body, tied, t } => {
                    let zb = Vec6::from_column_slice(&z[6 * body..6 * body + 6]);
                    let via = **t * zb;
                    for c in 0..6 {
                        qi[c] = if tied[c] { via[c] } else { zi[c] };
                    }
                }
            }
        }
    }

    /// `f_z = Sᵀ f_Q` (flat node forces in, flat generalized forces out; bodies summed over
    /// their nodes in ascending order).
    pub fn contract(&self, f: &[f64], fz: &mut [f64]) {
        if self.identity {
            fz.copy_from_slice(f);
            return;
        }
        fz.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..self.n_nodes {
            let fi = &f[6 * i..6 * i + 6];
            match &self.maps[i] {
                NodeMap::Identity => fz[6 * i..6 * i + 6].copy_from_slice(fi),
                NodeMap::Frame { r, .. } => {
                    let u = r.transpose() * Vec3::new(fi[0], fi[1], fi[2]);
                    fz[6 * i..6 * i + 3].copy_from_slice(u.as_slice());
                    fz[6 * i + 3..6 * i + 6].copy_from_slice(&fi[3..6]);
                }
                NodeMap::Tied { .. } => {}
            }
        }
        for nodes in &self.tie_nodes {
            for &i in nodes {
                let fi = &f[6 * i..6 * i + 6];
                if let NodeMap::Tied { body, tied, t } = &self.maps[i] {
                    for c in 0..6 {
                        if tied[c] {
                            for k in 0..6 {
                                fz[6 * body + k] += t[(c, k)] * fi[c];
                            }
                        } else {
                            fz[6 * i + c] = fi[c];
                        }
                    }
                }
            }
        }
    }

    /// The pattern of `K_z = Sᵀ K S` for the node-block pattern `k` (`None` for `S = I`).
    pub fn pattern(&self, k: &BlockPattern) -> Option<BlockPattern> {
        if self.identity {
            return None;
        }
        let nz = self.n_nodes + self.n_bodies;
        let mut nbrs: Vec<Vec<u32>> = vec![Vec::new(); nz];
        let (mut ti, mut tj) = (Vec::new(), Vec::new());
        for (i, row) in k.neighbours().iter().enumerate() {
            self.targets(i, &mut ti);
            for &j in row {
                self.targets(j as usize, &mut tj);
                for (a, _) in &ti {
                    for (b, _) in &tj {
                        nbrs[*a].push(*b as u32);
                    }
                }
            }
        }
        for (a, v) in nbrs.iter_mut().enumerate() {
            v.push(a as u32);
            v.sort_unstable();
            v.dedup();
        }
        Some(BlockPattern::from_neighbours(nbrs))
    }

    /// `K_z = Sᵀ K S` into `zvals` (on the pattern `zp` of [`Self::pattern`]) from the values
    /// `kvals` on the node-block pattern `kp`. Node rows in ascending order, each row's blocks
    /// in ascending column order (deterministic).
    pub fn transform(
        &self,
        kp: &BlockPattern,
        kvals: &[f64],
        zp: &BlockPattern,
        zvals: &mut Vec<f64>,
    ) {
        zvals.clear();
        zvals.resize(zp.nnz(), 0.0);
        let (krp, zrp) = (kp.row_ptr(), zp.row_ptr());
        let znb = zp.neighbours();
        let (mut ti, mut tj) = (Vec::new(), Vec::new());
        for (i, row) in kp.neighbours().iter().enumerate() {
            self.targets(i, &mut ti);
            for (pos, &j) in row.iter().enumerate() {
                let j = j as usize;
                self.targets(j, &mut tj);
                let kij = Mat6::from_fn(|r, c| kvals[krp[6 * i + r] + 6 * pos + c]);
                for (a, am) in &ti {
                    let akt = am.transpose() * kij;
                    for (b, bm) in &tj {
                        let m = akt * bm;
                        let zpos = znb[*a].binary_search(&(*b as u32)).unwrap_or(0);
                        for r in 0..6 {
                            let start = zrp[6 * a + r] + 6 * zpos;
                            for c in 0..6 {
                                zvals[start + c] += m[(r, c)];
                            }
                        }
                    }
                }
            }
        }
    }

    /// Adds the 6×6 block `m` to the body block `(b, b)` of `zvals` (the ties' springs).
    pub fn add_body_block(&self, zp: &BlockPattern, zvals: &mut [f64], b: usize, m: &Mat6) {
        let a = self.n_nodes + b;
        let zpos = zp.neighbours()[a].binary_search(&(a as u32)).unwrap_or(0);
        for r in 0..6 {
            let start = zp.row_ptr()[6 * a + r] + 6 * zpos;
            for c in 0..6 {
                zvals[start + c] += m[(r, c)];
            }
        }
    }

    /// The first generalized coordinate of tie body `b`.
    pub fn body_offset(&self, b: usize) -> usize {
        6 * (self.n_nodes + b)
    }

    /// The tie map `M T_i` rows of a tied node (for the reactions): `(body index, tied, T)`.
    pub fn tie_of(&self, i: usize) -> Option<(&[bool; 6], &Mat6)> {
        match &self.maps[i] {
            NodeMap::Tied { tied, t, .. } => Some((tied, t)),
            _ => None,
        }
    }
}
