//! The assembled mechanical model: facets with their constant kinematic data, tets, masses and
//! per-facet law states, and the internal-force evaluation of formulation §5.1.

use super::kinematics::{signed_volume, volume_gradients, VolumetricStrain};
use crate::error::{check_positive, Error, Result};
use crate::geometry::{Facet, FacetNormal};
use crate::law::{FacetInfo, FacetLaw, FacetStrain};
use crate::math::{Mat6, Vec3, Vec6};
use nalgebra::SMatrix;
use std::borrow::Cow;

#[cfg(feature = "parallel")]
use rayon::prelude::*;

/// Facets per work unit of the parallel loops (fixed, so results never depend on the thread
/// count).
pub(crate) const CHUNK: usize = 2048;
/// Facets per batched law update inside a chunk of the internal-force loop: one block of
/// `Ldpm2011`'s batched update, whose scratch lanes are kept per thread (so small calls cost
/// no set-up), while the sub-block's strains stay in L1 (192 measured 3–7 % faster than 512).
const LAW_BLOCK: usize = 192;
/// How many CSR entries ahead the gather prefetches a group's force.
const PREFETCH: usize = 8;
/// Facet groups per work unit of the internal-force loop (≈ [`CHUNK`] facets; fixed, so
/// results never depend on the thread count).
const GROUP_CHUNK: usize = CHUNK / 12;

/// A hint to load the cache line of `p` (x86_64; nothing elsewhere). It changes no result.
#[inline(always)]
fn prefetch<T>(p: &T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch is only a hint; it never faults and reads nothing into the program.
    unsafe {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        _mm_prefetch::<_MM_HINT_T0>((p as *const T).cast::<i8>());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

/// Options of a [`Model`]; `Default` gives the reference choices of the formulation.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ModelOptions {
    /// Definition of the tet volumetric strain e_V (§4.3); default nonlinear.
    pub volumetric: VolumetricStrain,
    /// Facet normal and area used by the mechanics (§3.4); default projected.
    pub normal: FacetNormal,
    /// Mass density ρ, t/mm³ (only recorded; the masses are given explicitly). Default 2.4e-9.
    pub density: f64,
}

impl Default for ModelOptions {
    fn default() -> Self {
        ModelOptions {
            volumetric: VolumetricStrain::Nonlinear,
            normal: FacetNormal::Projected,
            density: 2.4e-9,
        }
    }
}

/// Node masses of the cells (formulation §5.2).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Masses {
    /// Lumped (diagonal) mass per node: `[m, m, m, J_xx, J_yy, J_zz]` in t and t·mm².
    pub lumped: Vec<Vec6>,
    /// Optional full 6×6 mass block per node (t, t·mm, t·mm²).
    pub block: Option<Vec<Mat6>>,
}

impl Masses {
    /// The lumped masses flattened per DOF, `[m, m, m, J_xx, J_yy, J_zz]` of node 0, then node
    /// 1, … (t and t·mm²).
    pub fn lumped_dofs(&self) -> Vec<f64> {
        self.lumped.iter().flat_map(|v| v.iter().copied()).collect()
    }
}

/// Constant kinematic data of one facet that the internal-force loop reads every step (§4.2):
/// the centroid `x_C`, the frame vectors `n`, `m` (`l = n × m`), 1/ℓ, and the positions of the
/// facet's nodes I and J among its group's node slots.
///
/// The strains are `e_α = α·Δ/ℓ`, α ∈ {n, m, l}, with the jump at the centroid
/// `Δ = u_J − u_I + θ_J × r_J − θ_I × r_I`, `r_N = x_C − x_N` (the rows of the 3×12 map `B`
/// of §4.2 applied to `[Q_I; Q_J]`, since `(r × α)·θ = α·(θ × r)`); the force on J is
/// `f = A* Σ_α σ_α α` (on I `−f`), the moments `r_J × f` on J and `−r_I × f` on I (§5.1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FacetKin {
    /// Centroid `x_C`, mm.
    pub c: Vec3,
    /// Normal `n`.
    pub n: Vec3,
    /// First tangent `m`.
    pub m: Vec3,
    /// 1/ℓ, 1/mm.
    pub inv: f64,
    /// Slots of I and J in the facet's group (`Group::nodes`).
    pub slots: [u8; 2],
}

impl FacetKin {
    /// Second tangent `l = n × m`.
    #[inline(always)]
    fn l(&self) -> Vec3 {
        self.n.cross(&self.m)
    }

    /// Strains `[e_N, e_M, e_L]` of the DOFs `qi`, `qj` of I and J at positions `xi`, `xj`.
    #[inline(always)]
    fn strain(&self, xi: &Vec3, xj: &Vec3, qi: &Vec6, qj: &Vec6) -> [f64; 3] {
        let ri = self.c - xi;
        let rj = self.c - xj;
        let ti = Vec3::new(qi[3], qi[4], qi[5]);
        let tj = Vec3::new(qj[3], qj[4], qj[5]);
        let du = Vec3::new(qj[0] - qi[0], qj[1] - qi[1], qj[2] - qi[2]);
        let d = du + tj.cross(&rj) - ti.cross(&ri);
        let l = self.l();
        [
            self.n.dot(&d) * self.inv,
            self.m.dot(&d) * self.inv,
            l.dot(&d) * self.inv,
        ]
    }
}

/// Facets that share one tet (a run of consecutive facets naming the same tet and at most four
/// distinct nodes): their forces are summed per node slot before the per-node gather.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Group {
    /// Global ids of the group's node slots (unused slots repeat slot 0).
    pub nodes: [u32; 4],
    /// The facets' tet.
    pub tet: u32,
}

/// One work unit of the internal-force loop: its groups `g0..g1`, and its facets' states,
/// strains (empty where the model keeps none) and its groups' forces.
type Unit<'a, S> = (
    usize,
    usize,
    &'a mut [S],
    &'a mut [[f64; 3]],
    &'a mut [GroupForce],
);

/// Most facets in one group (a tet has 12).
const MAX_GROUP: usize = 16;

/// The generalized forces `[f; m]` of a group on each of its node slots, N and N·mm.
pub(crate) type GroupForce = [[f64; 6]; 4];

/// The mechanical model of an LDPM mesostructure, generic over the facet law `L`.
///
/// Holds the node positions, the facets with their kinematic data (§4.2: centroid, frame, 1/ℓ),
/// the tets with their initial volumes (§4.3), the facet groups (the runs of facets of one tet),
/// node→facet and node→group CSR indices, the lumped (and optionally block) masses (§5.2), and
/// the committed and trial law states of every facet.
///
/// [`Model::internal_forces`] evaluates strains, the law trial update and the tractions in a
/// (parallel) loop over fixed work units of facet groups, each group summing its facets' forces
/// per node slot in facet order; then every node gathers its groups' slot forces in ascending
/// group order, so the result is bit-identical for any number of threads. The trial states
/// become the committed history only through [`Model::commit`]; [`Model::revert`] discards
/// them.
#[derive(Clone, Debug)]
pub struct Model<L: FacetLaw> {
    law: L,
    options: ModelOptions,
    positions: Vec<Vec3>,
    tets: Vec<[u32; 4]>,
    /// Signed initial volumes V0, mm³.
    tet_v0: Vec<f64>,
    /// For the linear e_V: ∂V/∂x_a /(3 V0), 1/mm.
    tet_grad: Vec<[Vec3; 4]>,
    kin: Vec<FacetKin>,
    info: Vec<FacetInfo>,
    /// Global node ids `[I, J]` per facet.
    facet_nodes: Vec<[u32; 2]>,
    /// Tet per facet.
    facet_tets: Vec<u32>,
    /// The facet groups (runs of facets of one tet).
    groups: Vec<Group>,
    /// First facet of each group, plus the number of facets at the end.
    group_start: Vec<u32>,
    /// Node → facet CSR index (for the stiffness assemblies).
    node_offsets: Vec<u32>,
    /// `(facet << 1) | side`, side 0 = first node I, 1 = second node J.
    node_entries: Vec<u32>,
    /// Node → group CSR index of the force gather.
    node_group_offsets: Vec<u32>,
    /// `(group << 2) | slot`, ascending group per node.
    node_group_entries: Vec<u32>,
    masses: Masses,
    committed: Vec<L::State>,
    trial: Vec<L::State>,
    /// Committed and trial facet strains, kept only for laws whose state does not record its
    /// strain ([`FacetLaw::strain`] `None`); empty otherwise.
    strain_committed: Vec<[f64; 3]>,
    strain_trial: Vec<[f64; 3]>,
    /// Per-chunk results of the last facet loop: the lowest non-finite facet and the chunk's
    /// trapezoidal internal work, N·mm.
    chunk_results: Vec<(Option<usize>, f64)>,
    /// Order in which [`Model::gather`] visits the nodes (ascending first group).
    gather_order: Vec<u32>,
    /// The gathered forces in `gather_order`.
    gather_buf: Vec<Vec6>,
    /// Per group, the summed forces on its node slots.
    forces: Vec<GroupForce>,
    ev: Vec<f64>,
    has_trial: bool,
    internal_work: f64,
    step: usize,
    time: f64,
    /// Whether [`Model::scale_masses`] or [`Model::scale_node_masses`] changed the masses.
    masses_scaled: bool,
}

impl<L: FacetLaw> Model<L> {
    /// Builds a model from node positions (mm), tets (node ids), facets and masses.
    ///
    /// Every facet must name existing nodes (two distinct ones) and an existing tet, and have a
    /// finite positive length, a finite non-negative area and an orthonormal frame; every tet
    /// must have a non-zero volume; `masses.lumped` (and `masses.block` if given) must have one
    /// entry per node with positive finite diagonal. Otherwise an [`Error`] names the offender.
    pub fn new(
        law: L,
        positions: Vec<Vec3>,
        tets: Vec<[u32; 4]>,
        facets: &[Facet],
        masses: Masses,
        options: ModelOptions,
    ) -> Result<Self> {
        check_positive("density", options.density)?;
        let nn = positions.len();
        if let Some(p) = positions
            .iter()
            .position(|p| !p.iter().all(|v| v.is_finite()))
        {
            return Err(Error::Geometry(format!(
                "node {p} has a non-finite position"
            )));
        }
        crate::error::check_len("masses.lumped", masses.lumped.len(), nn)?;
        for (i, m) in masses.lumped.iter().enumerate() {
            if !m.iter().all(|v| v.is_finite() && *v > 0.0) {
                return Err(Error::param(
                    &format!("masses.lumped[{i}]"),
                    format!("{:?}", m.as_slice()),
                    "every entry must be finite and > 0",
                ));
            }
        }
        if let Some(b) = &masses.block {
            crate::error::check_len("masses.block", b.len(), nn)?;
        }
        let mut tet_v0 = Vec::with_capacity(tets.len());
        let mut tet_grad = Vec::with_capacity(tets.len());
        for (t, tet) in tets.iter().enumerate() {
            if let Some(&bad) = tet.iter().find(|&&v| v as usize >= nn) {
                return Err(Error::Geometry(format!(
                    "tet {t} names node {bad}, but there are {nn} nodes"
                )));
            }
            let x = tet.map(|v| positions[v as usize]);
            let v0 = signed_volume(&x);
            if !(v0.is_finite() && v0 != 0.0) {
                return Err(Error::Geometry(format!("tet {t} has volume {v0}")));
            }
            tet_v0.push(v0);
            tet_grad.push(volume_gradients(&x).map(|g| g / (3.0 * v0)));
        }
        let mut kin = Vec::with_capacity(facets.len());
        let mut info = Vec::with_capacity(facets.len());
        let mut facet_nodes = Vec::with_capacity(facets.len());
        let mut facet_tets = Vec::with_capacity(facets.len());
        let mut groups: Vec<Group> = Vec::with_capacity(facets.len() / 12 + 1);
        let mut group_start: Vec<u32> = Vec::with_capacity(facets.len() / 12 + 2);
        let mut used = 0usize;
        if facets.len() >= (1usize << 30) {
            return Err(Error::Invalid(format!("too many facets: {}", facets.len())));
        }
        for (k, f) in facets.iter().enumerate() {
            let [i, j] = f.nodes;
            if i as usize >= nn || j as usize >= nn || i == j {
                return Err(Error::Geometry(format!(
                    "facet {k} joins nodes {i} and {j} ({nn} nodes)"
                )));
            }
            if f.tet as usize >= tets.len() {
                return Err(Error::Geometry(format!(
                    "facet {k} names tet {}, but there are {} tets",
                    f.tet,
                    tets.len()
                )));
            }
            let area = f.mechanics_area(options.normal);
            if !(f.length.is_finite() && f.length > 0.0) {
                return Err(Error::Geometry(format!(
                    "facet {k} has length {}",
                    f.length
                )));
            }
            if !(area.is_finite() && area >= 0.0) {
                return Err(Error::Geometry(format!("facet {k} has area {area}")));
            }
            let (n, m, l) = frame(f, options.normal);
            // Frames read from files carry a few digits only: accept small deviations and
            // re-orthonormalise (n kept, m Gram–Schmidt, l = n × m).
            let tol = 1e-4;
            let ortho = (n.norm() - 1.0).abs() < tol
                && (m.norm() - 1.0).abs() < tol
                && n.dot(&m).abs() < tol
                && (n.cross(&m) - l).norm() < tol;
            if !ortho {
                return Err(Error::Geometry(format!(
                    "facet {k} has a frame (n, m, l) that is not right-handed orthonormal \
                     (n = {:?}, m = {:?}, l = {:?})",
                    n.as_slice(),
                    m.as_slice(),
                    l.as_slice()
                )));
            }
            let n = n.normalize();
            let m = (m - n * n.dot(&m)).normalize();
            // The facet joins the current group if it names the group's tet, the group has
            // room, and its nodes fit the group's four slots.
            let slot_of =
                |g: &Group, used: usize, v: u32| g.nodes[..used].iter().position(|&x| x == v);
            let fits = groups.last().is_some_and(|g| {
                let len = k - *group_start.last().unwrap() as usize;
                let new = [i, j]
                    .iter()
                    .filter(|&&v| slot_of(g, used, v).is_none())
                    .count();
                g.tet == f.tet && len < MAX_GROUP && used + new <= 4
            });
            if !fits {
                groups.push(Group {
                    nodes: [i; 4],
                    tet: f.tet,
                });
                group_start.push(k as u32);
                used = 0;
            }
            let g = groups.last_mut().expect("a group was just pushed");
            let mut slots = [0u8; 2];
            for (s, v) in slots.iter_mut().zip([i, j]) {
                *s = match slot_of(g, used, v) {
                    Some(p) => p as u8,
                    None => {
                        g.nodes[used] = v;
                        used += 1;
                        (used - 1) as u8
                    }
                };
            }
            kin.push(FacetKin {
                c: f.centroid,
                n,
                m,
                inv: 1.0 / f.length,
                slots,
            });
            info.push(FacetInfo {
                length: f.length,
                area,
            });
            facet_nodes.push(f.nodes);
            facet_tets.push(f.tet);
        }
        group_start.push(kin.len() as u32);
        // Node → facet CSR index, facets in ascending order for every node.
        let (node_offsets, node_entries) = csr(
            nn,
            facet_nodes
                .iter()
                .enumerate()
                .flat_map(|(k, p)| [(p[0], ((k as u32) << 1)), (p[1], ((k as u32) << 1) | 1)]),
        );
        // Node → group CSR index: the group's used slots, groups in ascending order.
        let (node_group_offsets, node_group_entries) = csr(
            nn,
            groups.iter().enumerate().flat_map(|(gi, g)| {
                let (a, b) = (group_start[gi] as usize, group_start[gi + 1] as usize);
                let used = kin[a..b]
                    .iter()
                    .flat_map(|k| k.slots)
                    .max()
                    .map_or(0, |s| s as usize + 1);
                (0..used).map(move |s| (g.nodes[s], ((gi as u32) << 2) | s as u32))
            }),
        );
        let nf = kin.len();
        let nt = tets.len();
        // Nodes by their first group (nodes without facets last, by index).
        let mut gather_order: Vec<u32> = (0..nn as u32).collect();
        gather_order.sort_by_key(|&n| {
            let (a, b) = (
                node_group_offsets[n as usize],
                node_group_offsets[n as usize + 1],
            );
            let first = if a < b {
                node_group_entries[a as usize] >> 2
            } else {
                u32::MAX
            };
            (first, n)
        });
        let ng = groups.len();
        Ok(Model {
            law,
            options,
            positions,
            tets,
            tet_v0,
            tet_grad,
            kin,
            info,
            facet_nodes,
            facet_tets,
            groups,
            group_start,
            node_offsets,
            node_entries,
            node_group_offsets,
            node_group_entries,
            masses,
            committed: vec![L::State::default(); nf],
            trial: Vec::new(),
            strain_committed: if keeps_strains::<L>() {
                vec![[0.0; 3]; nf]
            } else {
                Vec::new()
            },
            strain_trial: Vec::new(),
            chunk_results: Vec::new(),
            gather_order,
            gather_buf: Vec::new(),
            forces: vec![[[0.0; 6]; 4]; ng],
            ev: vec![0.0; nt],
            has_trial: false,
            internal_work: 0.0,
            step: 0,
            time: 0.0,
            masses_scaled: false,
        })
    }

    /// The facet law.
    pub fn law(&self) -> &L {
        &self.law
    }

    /// The options the model was built with.
    pub fn options(&self) -> &ModelOptions {
        &self.options
    }

    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.positions.len()
    }

    /// Number of facets.
    pub fn n_facets(&self) -> usize {
        self.kin.len()
    }

    /// Number of tets.
    pub fn n_tets(&self) -> usize {
        self.tets.len()
    }

    /// Initial node positions, mm.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// Tets (global node ids).
    pub fn tets(&self) -> &[[u32; 4]] {
        &self.tets
    }

    /// Signed initial tet volumes V0, mm³.
    pub fn tet_volumes(&self) -> &[f64] {
        &self.tet_v0
    }

    /// Node masses.
    pub fn masses(&self) -> &Masses {
        &self.masses
    }

    /// Mass density ρ recorded in the options, t/mm³.
    pub fn density(&self) -> f64 {
        self.options.density
    }

    /// Whether the masses were scaled since the model was built ([`Model::scale_masses`] with
    /// a factor other than 1, or [`Model::scale_node_masses`]; e.g. by an
    /// [`crate::solver::Explicit::new`] with mass scaling).
    pub fn masses_scaled(&self) -> bool {
        self.masses_scaled
    }

    /// Multiplies every mass (lumped and block) by `factor` (uniform mass scaling, §7.1).
    pub fn scale_masses(&mut self, factor: f64) -> Result<()> {
        check_positive("mass_scaling", factor)?;
        self.masses_scaled |= factor != 1.0;
        for m in &mut self.masses.lumped {
            *m *= factor;
        }
        if let Some(b) = &mut self.masses.block {
            for m in b {
                *m *= factor;
            }
        }
        Ok(())
    }

    /// Multiplies the masses (lumped and block: translations and rotational inertias alike) of
    /// each node by its own factor `factors[node]` (selective mass scaling, docs/solver.md);
    /// every factor must be finite and > 0.
    pub fn scale_node_masses(&mut self, factors: &[f64]) -> Result<()> {
        crate::error::check_len(
            "scale_node_masses: factors",
            factors.len(),
            self.masses.lumped.len(),
        )?;
        for (n, f) in factors.iter().enumerate() {
            check_positive(&format!("mass factor of node {n}"), *f)?;
        }
        self.masses_scaled = true;
        for (m, f) in self.masses.lumped.iter_mut().zip(factors) {
            *m *= *f;
        }
        if let Some(b) = &mut self.masses.block {
            for (m, f) in b.iter_mut().zip(factors) {
                *m *= *f;
            }
        }
        Ok(())
    }

    /// Global node ids `[I, J]` of facet `k`.
    pub fn facet_nodes(&self, k: usize) -> [u32; 2] {
        self.facet_nodes[k]
    }

    /// Tet of facet `k`.
    pub fn facet_tet(&self, k: usize) -> u32 {
        self.facet_tets[k]
    }

    /// Constant law data (ℓ, A*) of facet `k`.
    pub fn facet_info(&self, k: usize) -> &FacetInfo {
        &self.info[k]
    }

    /// Facet centroid (where the jump is evaluated), mm.
    pub fn facet_centroid(&self, k: usize) -> Vec3 {
        self.kin[k].c
    }

    /// Mechanics frame `[n, m, l]` of facet `k` (orthonormal, right-handed).
    pub fn facet_frame(&self, k: usize) -> [Vec3; 3] {
        let g = &self.kin[k];
        [g.n, g.m, g.l()]
    }

    /// The weight ℓA* of facet `k` (its length times its mechanics area), mm³.
    pub fn facet_weight(&self, k: usize) -> f64 {
        self.info[k].weight()
    }

    /// The 3×12 strain map `B` of facet `k` (§4.2): `e = B [Q_I; Q_J]`, rows (N, M, L), 1/mm
    /// on translations and 1 on rotations: row α is `[−α/ℓ, −(r_I × α)/ℓ, α/ℓ, (r_J × α)/ℓ]`.
    pub fn strain_map(&self, k: usize) -> SMatrix<f64, 3, 12> {
        let g = &self.kin[k];
        let [i, j] = self.facet_nodes[k];
        let ri = g.c - self.positions[i as usize];
        let rj = g.c - self.positions[j as usize];
        let mut b = SMatrix::<f64, 3, 12>::zeros();
        for (r, al) in self.facet_frame(k).iter().enumerate() {
            let a = al * g.inv;
            let bi = ri.cross(al) * g.inv;
            let bj = rj.cross(al) * g.inv;
            for c in 0..3 {
                b[(r, c)] = -a[c];
                b[(r, 3 + c)] = -bi[c];
                b[(r, 6 + c)] = a[c];
                b[(r, 9 + c)] = bj[c];
            }
        }
        b
    }

    /// The facets of node `n` as `(facet, side)` with side 0 when `n` is the facet's first node
    /// I, 1 when it is J; ascending facet order.
    pub fn node_facets(&self, n: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        let (a, b) = (
            self.node_offsets[n] as usize,
            self.node_offsets[n + 1] as usize,
        );
        self.node_entries[a..b]
            .iter()
            .map(|&e| ((e >> 1) as usize, (e & 1) as usize))
    }

    /// Sets the step index and time (s) that a divergence error reports.
    pub fn set_clock(&mut self, step: usize, time: f64) {
        self.step = step;
        self.time = time;
    }

    /// Committed law states, one per facet.
    pub fn committed_states(&self) -> &[L::State] {
        &self.committed
    }

    /// The current states: the trial states of the last evaluation if it has not been committed
    /// or reverted, else the committed ones.
    pub fn states(&self) -> &[L::State] {
        if self.has_trial {
            &self.trial
        } else {
            &self.committed
        }
    }

    /// Current facet strains `[e_N, e_M, e_L]` (trial if pending, else committed): borrowed
    /// where the model keeps strain arrays, else read from the states ([`FacetLaw::strain`]).
    pub fn strains(&self) -> Cow<'_, [[f64; 3]]> {
        if keeps_strains::<L>() {
            Cow::Borrowed(self.strain_arrays())
        } else {
            Cow::Owned(self.states().iter().map(state_strain::<L>).collect())
        }
    }

    /// Current strain `[e_N, e_M, e_L]` of facet `k` (trial if pending, else committed).
    pub fn strain(&self, k: usize) -> [f64; 3] {
        strain_at::<L>(self.strain_arrays(), self.states(), k)
    }

    /// The current strain array (trial if pending, else committed); empty where the model
    /// keeps none.
    fn strain_arrays(&self) -> &[[f64; 3]] {
        if self.has_trial {
            &self.strain_trial
        } else {
            &self.strain_committed
        }
    }

    /// Current traction `[σ_N, σ_M, σ_L]` of facet `k`, MPa.
    pub fn traction(&self, k: usize) -> Vec3 {
        L::traction(&self.states()[k])
    }

    /// Volumetric strains of the tets at the last evaluation.
    pub fn tet_volumetric_strains(&self) -> &[f64] {
        &self.ev
    }

    /// Whether a trial evaluation is pending (neither committed nor reverted).
    pub fn has_trial(&self) -> bool {
        self.has_trial
    }

    /// Replaces the committed history (e.g. from a checkpoint): states and strains per facet and
    /// the accumulated facet internal work (N·mm); drops any trial. For a law whose state
    /// records its strain ([`FacetLaw::strain`]) the strains are read from the states and
    /// `strains` is only checked for its length.
    pub fn restore_history(
        &mut self,
        states: Vec<L::State>,
        strains: Vec<[f64; 3]>,
        internal_work: f64,
    ) -> Result<()> {
        crate::error::check_len("states", states.len(), self.n_facets())?;
        crate::error::check_len("strains", strains.len(), self.n_facets())?;
        self.committed = states;
        if keeps_strains::<L>() {
            self.strain_committed = strains;
        }
        self.internal_work = internal_work;
        self.has_trial = false;
        Ok(())
    }

    /// Committed facet strains `[e_N, e_M, e_L]` (borrowed or read from the states, as in
    /// [`Model::strains`]).
    pub fn committed_strains(&self) -> Cow<'_, [[f64; 3]]> {
        if keeps_strains::<L>() {
            Cow::Borrowed(&self.strain_committed)
        } else {
            Cow::Owned(self.committed.iter().map(state_strain::<L>).collect())
        }
    }

    /// Generalized internal forces `F_int` (§5.1) of the DOFs `q` (one `[u; θ]` per node, mm and
    /// rad) into `out` (one `[f; m]` per node, N and N·mm).
    ///
    /// `F_int,I = Σ_F s_IF ℓA* B_I^T σ` with the law's trial update from the committed states;
    /// `M Q̈ = F_ext − F_int`. The trial states are kept until [`Model::commit`] or
    /// [`Model::revert`]. A non-finite strain or traction stops with [`Error::Diverged`] naming
    /// the lowest such facet and the clock set by [`Model::set_clock`].
    pub fn internal_forces(&mut self, q: &[Vec6], out: &mut [Vec6]) -> Result<()> {
        self.evaluate(q, out, false)
    }

    /// [`Model::internal_forces`] followed by [`Model::commit`], fused: the law's update is
    /// written over the committed states in place (no trial copy is kept or allocated), which is
    /// what an explicit solver needs and reads about a third less memory per facet. Forces,
    /// states, strains and [`Model::internal_work`] are bit-identical to the two calls.
    ///
    /// On [`Error::Diverged`] the committed states hold the failed update (the history is lost):
    /// use the two-call form where the run must be able to retry.
    pub fn internal_forces_committed(&mut self, q: &[Vec6], out: &mut [Vec6]) -> Result<()> {
        self.evaluate(q, out, true)
    }

    fn evaluate(&mut self, q: &[Vec6], out: &mut [Vec6], in_place: bool) -> Result<()> {
        let nn = self.n_nodes();
        crate::error::check_len("internal_forces: q", q.len(), nn)?;
        crate::error::check_len("internal_forces: out", out.len(), nn)?;
        self.volumetric_strains(q);
        let bad = self.facet_loop(q, in_place);
        self.has_trial = !in_place;
        if in_place {
            self.internal_work += self.chunk_work();
        }
        if let Some(k) = bad {
            let e = self.strain(k);
            let s = if in_place {
                &self.committed[k]
            } else {
                &self.trial[k]
            };
            return Err(Error::Diverged {
                step: self.step,
                time: self.time,
                facet: Some(k),
                node: None,
                message: format!(
                    "non-finite facet strain or traction (strain {e:?}, traction {:?})",
                    L::traction(s).as_slice()
                ),
            });
        }
        self.gather(out);
        Ok(())
    }

    fn volumetric_strains(&mut self, q: &[Vec6]) {
        let mode = self.options.volumetric;
        let tets = &self.tets;
        let v0 = &self.tet_v0;
        let grad = &self.tet_grad;
        let pos = &self.positions;
        let f = |t: usize| -> f64 {
            let tet = &tets[t];
            let u = tet.map(|n| {
                let qn = &q[n as usize];
                Vec3::new(qn[0], qn[1], qn[2])
            });
            match mode {
                VolumetricStrain::Linear => {
                    let g = &grad[t];
                    g[0].dot(&u[0]) + g[1].dot(&u[1]) + g[2].dot(&u[2]) + g[3].dot(&u[3])
                }
                VolumetricStrain::Nonlinear => {
                    let x = [0, 1, 2, 3].map(|a| pos[tet[a] as usize] + u[a]);
                    (signed_volume(&x) - v0[t]) / (3.0 * v0[t])
                }
            }
        };
        #[cfg(feature = "parallel")]
        self.ev
            .par_iter_mut()
            .with_min_len(CHUNK)
            .enumerate()
            .for_each(|(t, e)| *e = f(t));
        #[cfg(not(feature = "parallel"))]
        self.ev.iter_mut().enumerate().for_each(|(t, e)| *e = f(t));
    }

    /// Strains, law update, tractions and the groups' summed forces, one chunk of
    /// [`GROUP_CHUNK`] groups a work unit; the chunks' trapezoidal internal work goes to
    /// `chunk_results` (summed in facet order within a chunk). `in_place`: the update
    /// overwrites the committed states and strains; else it goes to the trial arrays. Returns
    /// the lowest non-finite facet.
    fn facet_loop(&mut self, q: &[Vec6], in_place: bool) -> Option<usize> {
        let nf = self.kin.len();
        if !in_place && self.trial.len() != nf {
            // The trial arrays exist only for the callers of the two-call form.
            self.trial = vec![L::State::default(); nf];
            if keeps_strains::<L>() {
                self.strain_trial = vec![[0.0; 3]; nf];
            }
        }
        let law = &self.law;
        let kin = &self.kin;
        let info = &self.info;
        let ev = &self.ev;
        let pos = &self.positions;
        let groups = &self.groups;
        let gstart = &self.group_start;
        let (dst, sdst, src, ssrc) = if in_place {
            (&mut self.committed, &mut self.strain_committed, None, None)
        } else {
            (
                &mut self.trial,
                &mut self.strain_trial,
                Some(&self.committed[..]),
                Some(&self.strain_committed[..]),
            )
        };
        let keep = keeps_strains::<L>();
        // One work unit per GROUP_CHUNK groups: its facets' states and strains, its forces.
        let ng = groups.len();
        let mut units = Vec::with_capacity(ng.div_ceil(GROUP_CHUNK));
        {
            let (mut st, mut sn, mut fo): (&mut [L::State], &mut [[f64; 3]], &mut [GroupForce]) =
                (&mut dst[..], &mut sdst[..], &mut self.forces[..]);
            let mut g0 = 0;
            while g0 < ng {
                let g1 = ng.min(g0 + GROUP_CHUNK);
                let len = (gstart[g1] - gstart[g0]) as usize;
                let (a, b) = std::mem::take(&mut st).split_at_mut(len);
                let (c, d) = std::mem::take(&mut sn).split_at_mut(if keep { len } else { 0 });
                let (e, f) = std::mem::take(&mut fo).split_at_mut(g1 - g0);
                units.push((g0, g1, a, c, e));
                (st, sn, fo) = (b, d, f);
                g0 = g1;
            }
        }
        let chunk = |(g0, g1, states, strain, forces): Unit<'_, L::State>| -> (Option<usize>, f64) {
            let base = gstart[g0] as usize;
            let mut bad = None;
            let mut work = 0.0;
            // The strains of a sub-block of whole groups (≤ LAW_BLOCK facets) first, then one
            // batched law update (bit-identical to the per-facet `update`), then tractions and
            // the forces summed per group and node slot.
            let mut fs = [FacetStrain::default(); LAW_BLOCK];
            // The committed tractions of the sub-block (for the work; the in-place update
            // overwrites them).
            let mut tcs = [Vec3::zeros(); LAW_BLOCK];
            // … and their committed strains.
            let mut ecs = [[0.0; 3]; LAW_BLOCK];
            let mut b0 = g0;
            while b0 < g1 {
                let mut b1 = b0 + 1;
                while b1 < g1 && (gstart[b1 + 1] - gstart[b0]) as usize <= LAW_BLOCK {
                    b1 += 1;
                }
                let (o0, o1) = (gstart[b0] as usize - base, gstart[b1] as usize - base);
                for gi in b0..b1 {
                    let g = &groups[gi];
                    let x = g.nodes.map(|n| pos[n as usize]);
                    let qs = g.nodes.map(|n| q[n as usize]);
                    let e_v = ev[g.tet as usize];
                    for k in gstart[gi] as usize..gstart[gi + 1] as usize {
                        let f = &kin[k];
                        let [si, sj] = f.slots.map(|s| s as usize);
                        fs[k - base - o0] = FacetStrain {
                            e: f.strain(&x[si], &x[sj], &qs[si], &qs[sj]),
                            e_v,
                        };
                        let old = match src {
                            Some(c) => &c[k],
                            None => &states[k - base],
                        };
                        tcs[k - base - o0] = L::traction(old);
                        ecs[k - base - o0] = if keep {
                            match ssrc {
                                Some(c) => c[k],
                                None => strain[k - base],
                            }
                        } else {
                            state_strain::<L>(old)
                        };
                    }
                }
                let inf = &info[base + o0..base + o1];
                match src {
                    Some(c) => law.update_many(
                        inf,
                        &c[base + o0..base + o1],
                        &fs[..o1 - o0],
                        &mut states[o0..o1],
                    ),
                    None => law.update_many_in_place(inf, &fs[..o1 - o0], &mut states[o0..o1]),
                }
                for gi in b0..b1 {
                    let g = &groups[gi];
                    let x = g.nodes.map(|n| pos[n as usize]);
                    let mut acc: GroupForce = [[0.0; 6]; 4];
                    for k in gstart[gi] as usize..gstart[gi + 1] as usize {
                        let o = k - base;
                        let f = &kin[k];
                        let e = fs[o - o0].e;
                        let t = L::traction(&states[o]);
                        let tc = tcs[o - o0];
                        let ec = ecs[o - o0];
                        if keep {
                            strain[o] = e;
                        }
                        let inf = &info[k];
                        work += 0.5
                            * inf.weight()
                            * ((tc[0] + t[0]) * (e[0] - ec[0])
                                + (tc[1] + t[1]) * (e[1] - ec[1])
                                + (tc[2] + t[2]) * (e[2] - ec[2]));
                        let ff = (f.n * t[0] + f.m * t[1] + f.l() * t[2]) * inf.area;
                        let [si, sj] = f.slots.map(|s| s as usize);
                        let mi = (f.c - x[si]).cross(&ff);
                        let mj = (f.c - x[sj]).cross(&ff);
                        let ai = &mut acc[si];
                        for c in 0..3 {
                            ai[c] -= ff[c];
                            ai[3 + c] -= mi[c];
                        }
                        let aj = &mut acc[sj];
                        for c in 0..3 {
                            aj[c] += ff[c];
                            aj[3 + c] += mj[c];
                        }
                        if bad.is_none()
                            && !(e.iter().all(|v| v.is_finite()) && t.iter().all(|v| v.is_finite()))
                        {
                            bad = Some(k);
                        }
                    }
                    forces[gi - g0] = acc;
                }
                b0 = b1;
            }
            (bad, work)
        };
        let mut results = std::mem::take(&mut self.chunk_results);
        #[cfg(feature = "parallel")]
        units
            .into_par_iter()
            .with_max_len(1)
            .map(chunk)
            .collect_into_vec(&mut results);
        #[cfg(not(feature = "parallel"))]
        {
            results.clear();
            results.extend(units.into_iter().map(chunk));
        }
        let bad = results.iter().filter_map(|r| r.0).min();
        self.chunk_results = results;
        bad
    }

    /// Per-node sum of the groups' slot forces over the node → group CSR index, in ascending
    /// group order. The nodes are visited in [`Model::gather_order`] (by their first group, so
    /// that neighbours that share groups follow each other and their forces are read from
    /// cache); each node's sum is independent of that order.
    fn gather(&mut self, out: &mut [Vec6]) {
        let offs = &self.node_group_offsets;
        let ents = &self.node_group_entries;
        let forces = &self.forces;
        let order = &self.gather_order;
        let g = |n: usize, o: &mut Vec6| {
            let mut s = [0.0; 6];
            let (a, b) = (offs[n] as usize, offs[n + 1] as usize);
            for (j, &e) in ents[a..b].iter().enumerate() {
                // The groups are read in scattered order: ask for the one PREFETCH ahead.
                if let Some(&ahead) = ents[a..b].get(j + PREFETCH) {
                    prefetch(&forces[(ahead >> 2) as usize][(ahead & 3) as usize]);
                }
                let f = &forces[(e >> 2) as usize][(e & 3) as usize];
                for c in 0..6 {
                    s[c] += f[c];
                }
            }
            *o = Vec6::from(s);
        };
        let buf = &mut self.gather_buf;
        buf.resize(order.len(), Vec6::zeros());
        #[cfg(feature = "parallel")]
        buf.par_iter_mut()
            .with_min_len(CHUNK / 4)
            .enumerate()
            .for_each(|(i, o)| g(order[i] as usize, o));
        #[cfg(not(feature = "parallel"))]
        buf.iter_mut()
            .enumerate()
            .for_each(|(i, o)| g(order[i] as usize, o));
        for (&n, b) in order.iter().zip(buf.iter()) {
            out[n as usize] = *b;
        }
    }

    /// Accepts the pending trial states as the committed history and adds their trapezoidal
    /// internal work (§5.3) to [`Model::internal_work`]. No-op without a pending trial.
    pub fn commit(&mut self) {
        if !self.has_trial {
            return;
        }
        self.internal_work += self.chunk_work();
        std::mem::swap(&mut self.committed, &mut self.trial);
        std::mem::swap(&mut self.strain_committed, &mut self.strain_trial);
        self.has_trial = false;
    }

    /// Internal work of the last facet loop: the chunks' sums added in chunk order, N·mm.
    fn chunk_work(&self) -> f64 {
        self.chunk_results.iter().fold(0.0, |a, r| a + r.1)
    }

    /// Discards the pending trial states (the committed history is untouched).
    pub fn revert(&mut self) {
        self.has_trial = false;
    }

    /// Internal work done on the facets up to the last commit, `Σ ℓA* ½(σ_old + σ_new)·Δe`
    /// (§5.3), N·mm.
    pub fn internal_work(&self) -> f64 {
        self.internal_work
    }

    /// Elastic (stored) energy of the current states `½ Σ ℓA* σ·e` (§5.3, as in JAX-LDPM), N·mm.
    /// Exact for elastic laws; an estimate after inelastic loading.
    pub fn elastic_energy(&self) -> f64 {
        let st = if self.has_trial {
            &self.trial
        } else {
            &self.committed
        };
        let es = self.strain_arrays();
        let info = &self.info;
        det_sum(&mut Vec::new(), info.len(), |k| {
            let t = L::traction(&st[k]);
            let e = strain_at::<L>(es, st, k);
            0.5 * info[k].weight() * (t[0] * e[0] + t[1] * e[1] + t[2] * e[2])
        })
    }

    /// Energy dissipated by the facets of the current states, `Σ A* D_f` with
    /// [`FacetLaw::dissipated_energy`] per unit area, N·mm.
    pub fn dissipated_energy(&self) -> f64 {
        let st = if self.has_trial {
            &self.trial
        } else {
            &self.committed
        };
        let info = &self.info;
        det_sum(&mut Vec::new(), info.len(), |k| {
            info[k].area * L::dissipated_energy(&st[k])
        })
    }

    /// [`Model::elastic_energy`] and [`Model::dissipated_energy`] in one pass over the facets,
    /// N·mm (the same bits as the two separate calls).
    pub fn facet_energies(&self) -> (f64, f64) {
        let st = if self.has_trial {
            &self.trial
        } else {
            &self.committed
        };
        let es = self.strain_arrays();
        let kin = &self.kin;
        let info = &self.info;
        let n = kin.len();
        let nch = n.div_ceil(CHUNK);
        let part = |c: usize| -> (f64, f64) {
            let (mut a, mut b) = (0.0, 0.0);
            for k in c * CHUNK..((c + 1) * CHUNK).min(n) {
                let t = L::traction(&st[k]);
                let e = strain_at::<L>(es, st, k);
                a += 0.5 * info[k].weight() * (t[0] * e[0] + t[1] * e[1] + t[2] * e[2]);
                b += info[k].area * L::dissipated_energy(&st[k]);
            }
            (a, b)
        };
        let mut parts = Vec::new();
        #[cfg(feature = "parallel")]
        (0..nch)
            .into_par_iter()
            .map(part)
            .collect_into_vec(&mut parts);
        #[cfg(not(feature = "parallel"))]
        {
            parts.clear();
            parts.extend((0..nch).map(part));
        }
        let mut out = (0.0, 0.0);
        for p in &parts {
            out.0 += p.0;
            out.1 += p.1;
        }
        out
    }
}

/// Mechanics frame (n, m, l) of a facet for the chosen normal definition (§3.4).
fn frame(f: &Facet, normal: FacetNormal) -> (Vec3, Vec3, Vec3) {
    match normal {
        FacetNormal::Projected => (f.n, f.m, f.l),
        FacetNormal::Actual => {
            let mut n = f.triangle_normal;
            if n.dot(&f.n) < 0.0 {
                n = -n;
            }
            let mut m = f.m - n * n.dot(&f.m);
            if m.norm() < 1e-6 {
                m = f.l - n * n.dot(&f.l);
            }
            let m = m.normalize();
            (n, m, n.cross(&m))
        }
    }
}

/// Sum of `f(0..n)` in fixed chunks of [`CHUNK`] summed in order: the same bits for any thread
/// count.
pub(crate) fn det_sum(scratch: &mut Vec<f64>, n: usize, f: impl Fn(usize) -> f64 + Sync) -> f64 {
    let nch = n.div_ceil(CHUNK);
    let part = |c: usize| -> f64 {
        let mut s = 0.0;
        for k in c * CHUNK..((c + 1) * CHUNK).min(n) {
            s += f(k);
        }
        s
    };
    #[cfg(feature = "parallel")]
    (0..nch).into_par_iter().map(part).collect_into_vec(scratch);
    #[cfg(not(feature = "parallel"))]
    {
        scratch.clear();
        scratch.extend((0..nch).map(part));
    }
    let mut total = 0.0;
    for p in scratch.iter() {
        total += p;
    }
    total
}

/// A CSR index of `n` rows from `(row, entry)` pairs: the entries of each row in the order
/// given. Returns `(offsets, entries)`, `offsets` of length `n + 1`.
fn csr(n: usize, pairs: impl Iterator<Item = (u32, u32)> + Clone) -> (Vec<u32>, Vec<u32>) {
    let mut offsets = vec![0u32; n + 1];
    for (r, _) in pairs.clone() {
        offsets[r as usize + 1] += 1;
    }
    for i in 0..n {
        offsets[i + 1] += offsets[i];
    }
    let mut fill = offsets.clone();
    let mut entries = vec![0u32; offsets[n] as usize];
    for (r, e) in pairs {
        entries[fill[r as usize] as usize] = e;
        fill[r as usize] += 1;
    }
    (offsets, entries)
}

/// Whether the model keeps strain arrays for law `L` (its state does not record the strain).
fn keeps_strains<L: FacetLaw>() -> bool {
    L::strain(&L::State::default()).is_none()
}

/// Strain of facet `k` from the model's strain array `es` where it keeps one, else from its
/// state in `states` (no allocation, unlike [`Model::strains`]).
#[inline(always)]
fn strain_at<L: FacetLaw>(es: &[[f64; 3]], states: &[L::State], k: usize) -> [f64; 3] {
    if keeps_strains::<L>() {
        es[k]
    } else {
        state_strain::<L>(&states[k])
    }
}

/// The strain a state records (laws without [`FacetLaw::strain`] are never asked).
#[inline(always)]
fn state_strain<L: FacetLaw>(s: &L::State) -> [f64; 3] {
    L::strain(s).unwrap_or([0.0; 3])
}
