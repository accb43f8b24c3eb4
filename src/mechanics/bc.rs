//! Boundary conditions and loads on node DOFs (formulation §7.1–7.2): prescribed velocities
//! (with the constant-acceleration start of the benchmarks), prescribed displacements and force
//! histories.

use super::tie::{NormalSupport, RigidTie};
use crate::error::{Error, Result};
use crate::math::Vec3;

/// One of the six DOFs of a node.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
pub enum Dof {
    /// Translation along x, mm.
    Ux,
    /// Translation along y, mm.
    Uy,
    /// Translation along z, mm.
    Uz,
    /// Rotation about x, rad.
    Rx,
    /// Rotation about y, rad.
    Ry,
    /// Rotation about z, rad.
    Rz,
}

impl Dof {
    /// All six DOFs in storage order.
    pub const ALL: [Dof; 6] = [Dof::Ux, Dof::Uy, Dof::Uz, Dof::Rx, Dof::Ry, Dof::Rz];

    /// Index 0..6 in a node's `[u; θ]` vector.
    pub fn index(self) -> usize {
        self as usize
    }

    /// Whether this is a rotation.
    pub fn is_rotation(self) -> bool {
        self.index() >= 3
    }
}

/// A scalar function of time `t ≥ 0` (s): a velocity (mm/s, rad/s), displacement (mm, rad) or
/// force (N, N·mm) history.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum History {
    /// The same value at all times.
    Constant(f64),
    /// Linear rise from 0 at t = 0 to `value` at `t0` (s), then constant. As a velocity history
    /// this is the constant-acceleration start of the benchmarks (§7.1).
    Ramp {
        /// Final value.
        value: f64,
        /// Rise time, s (> 0).
        t0: f64,
    },
    /// Piecewise-linear table of `(t, value)` with strictly increasing times (s), held
    /// constant before the first and after the last point.
    Table(Vec<(f64, f64)>),
    /// Proportional to time, `rate · t` without bound (the proportional loading of a
    /// quasi-static run, whose pseudo-time is its load factor λ): as a displacement history the
    /// rate is in mm/s (rad/s), as a force history N/s (N·mm/s).
    Linear {
        /// Value per unit time.
        rate: f64,
    },
}

impl History {
    /// Checks the parameters; `name` is used in the error.
    pub fn validate(&self, name: &str) -> Result<()> {
        match self {
            History::Constant(v) if !v.is_finite() => Err(Error::param(name, v, "must be finite")),
            History::Linear { rate } if !rate.is_finite() => Err(Error::param(
                &format!("{name}.rate"),
                rate,
                "must be finite",
            )),
            History::Ramp { value, t0 } => {
                if !value.is_finite() {
                    return Err(Error::param(
                        &format!("{name}.value"),
                        value,
                        "must be finite",
                    ));
                }
                crate::error::check_positive(&format!("{name}.t0"), *t0)
            }
            History::Table(pts) => {
                if pts.is_empty() {
                    return Err(Error::param(name, "[]", "a table needs at least one point"));
                }
                for (i, &(t, v)) in pts.iter().enumerate() {
                    if !(t.is_finite() && v.is_finite()) {
                        return Err(Error::param(
                            &format!("{name}[{i}]"),
                            format!("({t}, {v})"),
                            "must be finite",
                        ));
                    }
                    if i > 0 && t <= pts[i - 1].0 {
                        return Err(Error::param(
                            &format!("{name}[{i}].t"),
                            t,
                            "times must increase strictly",
                        ));
                    }
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }

    /// Value at time `t` (s).
    pub fn value(&self, t: f64) -> f64 {
        match self {
            History::Constant(v) => *v,
            History::Linear { rate } => rate * t,
            History::Ramp { value, t0 } => value * (t / t0).clamp(0.0, 1.0),
            History::Table(pts) => {
                let (t_first, v_first) = pts[0];
                if t <= t_first {
                    return v_first;
                }
                for w in pts.windows(2) {
                    let ((ta, va), (tb, vb)) = (w[0], w[1]);
                    if t <= tb {
                        return va + (vb - va) * (t - ta) / (tb - ta);
                    }
                }
                pts[pts.len() - 1].1
            }
        }
    }

    /// The rate of change `d value/dt` just after `t` (s): the slope on the right of `t`, so
    /// that at a corner of a ramp or table it is the slope of the segment that starts there
    /// (0 before the first and after the last point of a table, and after a ramp's `t0`).
    pub fn rate(&self, t: f64) -> f64 {
        match self {
            History::Constant(_) => 0.0,
            History::Linear { rate } => *rate,
            History::Ramp { value, t0 } => {
                if (0.0..*t0).contains(&t) {
                    value / t0
                } else {
                    0.0
                }
            }
            History::Table(pts) => {
                for w in pts.windows(2) {
                    let ((ta, va), (tb, vb)) = (w[0], w[1]);
                    if t >= ta && t < tb {
                        return (vb - va) / (tb - ta);
                    }
                }
                0.0
            }
        }
    }

    /// Exact integral `∫₀ᵗ value(s) ds` (for a velocity history: the displacement).
    pub fn integral(&self, t: f64) -> f64 {
        match self {
            History::Constant(v) => v * t,
            History::Linear { rate } => 0.5 * rate * t * t,
            History::Ramp { value, t0 } => {
                if t <= *t0 {
                    0.5 * value * t * t / t0
                } else {
                    value * (t - 0.5 * t0)
                }
            }
            History::Table(pts) => {
                // ∫ from 0 of the held / interpolated function.
                let mut acc = 0.0;
                let mut s = 0.0f64; // current lower limit
                let (t_first, v_first) = pts[0];
                if t_first > 0.0 {
                    let e = t.min(t_first);
                    if e > 0.0 {
                        acc += v_first * e;
                        s = e;
                    }
                }
                for w in pts.windows(2) {
                    let ((ta, _), (tb, _)) = (w[0], w[1]);
                    let a = ta.max(s).max(0.0);
                    let b = tb.min(t);
                    if b > a {
                        acc += 0.5 * (self.value(a) + self.value(b)) * (b - a);
                        s = b;
                    }
                }
                let t_last = pts[pts.len() - 1].0.max(0.0).max(s);
                if t > t_last {
                    acc += pts[pts.len() - 1].1 * (t - t_last);
                }
                acc
            }
        }
    }
}

/// How a constrained DOF moves.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Prescribed {
    /// Velocity history (mm/s or rad/s); the DOF moves by its exact time integral from its
    /// initial value.
    Velocity(History),
    /// Total displacement history from the initial configuration (mm or rad).
    Displacement(History),
}

/// A prescribed DOF.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Constraint {
    /// Node id.
    pub node: u32,
    /// Which DOF.
    pub dof: Dof,
    /// Its motion.
    pub motion: Prescribed,
}

/// An external force (N) or moment (N·mm) history on one DOF.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Load {
    /// Node id.
    pub node: u32,
    /// Which DOF.
    pub dof: Dof,
    /// Force history.
    pub force: History,
}

/// Constraints and loads of a run.
///
/// The reactions a solver reports are laid out as: one per constraint (in order), then six per
/// rigid tie (force N and moment N·mm at its reference point, see
/// [`BoundaryConditions::tie_reaction_offset`]), then one per normal support (N along its
/// normal, see [`BoundaryConditions::support_reaction_offset`]).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BoundaryConditions {
    /// Prescribed DOFs (at most one per node and DOF).
    pub constraints: Vec<Constraint>,
    /// External loads (several on one DOF add up).
    pub loads: Vec<Load>,
    /// Rigid ties (multi-point constraints); a node component belongs to at most one tie and is
    /// then not constrained per node.
    #[serde(default)]
    pub ties: Vec<RigidTie>,
    /// Normal-only supports (at most three per node, on translations not tied).
    #[serde(default)]
    pub supports: Vec<NormalSupport>,
}

impl BoundaryConditions {
    /// No constraints, no loads.
    pub fn new() -> Self {
        Self::default()
    }

    // The builders return the indices of what they add: a constraint's index is its reaction's
    // index in `StepContext::reactions` (and `Explicit::reactions`), so a caller sums a
    // platen's reactions with [`resultant`] without counting constraints.

    /// Fixes one DOF at zero displacement; returns the constraint's index.
    pub fn fix(&mut self, node: u32, dof: Dof) -> usize {
        self.displacement(node, dof, History::Constant(0.0))
    }

    /// Fixes all six DOFs of a node (in the order of [`Dof::ALL`]); returns their constraint
    /// indices.
    pub fn fix_node(&mut self, node: u32) -> std::ops::Range<usize> {
        let start = self.constraints.len();
        for d in Dof::ALL {
            self.fix(node, d);
        }
        start..self.constraints.len()
    }

    /// Prescribes a velocity history (mm/s or rad/s) on a DOF; returns the constraint's
    /// index.
    pub fn velocity(&mut self, node: u32, dof: Dof, h: History) -> usize {
        self.constraints.push(Constraint {
            node,
            dof,
            motion: Prescribed::Velocity(h),
        });
        self.constraints.len() - 1
    }

    /// Prescribes a displacement history (mm or rad) on a DOF; returns the constraint's
    /// index.
    pub fn displacement(&mut self, node: u32, dof: Dof, h: History) -> usize {
        self.constraints.push(Constraint {
            node,
            dof,
            motion: Prescribed::Displacement(h),
        });
        self.constraints.len() - 1
    }

    /// Adds a force history (N or N·mm) on a DOF; returns the load's index in
    /// [`BoundaryConditions::loads`].
    pub fn force(&mut self, node: u32, dof: Dof, h: History) -> usize {
        self.loads.push(Load {
            node,
            dof,
            force: h,
        });
        self.loads.len() - 1
    }

    /// Fixes all six DOFs of every node in `nodes`; returns their constraint indices (six per
    /// node, in node order).
    pub fn fix_nodes(&mut self, nodes: &[u32]) -> std::ops::Range<usize> {
        let start = self.constraints.len();
        for &n in nodes {
            self.fix_node(n);
        }
        start..self.constraints.len()
    }

    /// Prescribes the same velocity history on one DOF of every node in `nodes`; returns their
    /// constraint indices (one per node, in node order).
    pub fn velocity_on(&mut self, nodes: &[u32], dof: Dof, h: &History) -> std::ops::Range<usize> {
        let start = self.constraints.len();
        for &n in nodes {
            self.velocity(n, dof, h.clone());
        }
        start..self.constraints.len()
    }

    /// Prescribes the same displacement history on one DOF of every node in `nodes`; returns
    /// their constraint indices (one per node, in node order).
    pub fn displacement_on(
        &mut self,
        nodes: &[u32],
        dof: Dof,
        h: &History,
    ) -> std::ops::Range<usize> {
        let start = self.constraints.len();
        for &n in nodes {
            self.displacement(n, dof, h.clone());
        }
        start..self.constraints.len()
    }

    /// A rigid platen bonded to the face nodes `nodes`, not tilting: the translation `axis`
    /// (one of `Ux`, `Uy`, `Uz`) follows `motion`, all other DOFs are fixed. Returns the
    /// constraint indices of the axial DOFs (sum their reactions with [`resultant`] for the
    /// platen force, N).
    pub fn bonded_platen(&mut self, nodes: &[u32], axis: Dof, motion: &Prescribed) -> Vec<usize> {
        let mut idx = Vec::with_capacity(nodes.len());
        for &n in nodes {
            for d in Dof::ALL {
                if d == axis {
                    idx.push(self.constraints.len());
                    self.constraints.push(Constraint {
                        node: n,
                        dof: d,
                        motion: motion.clone(),
                    });
                } else {
                    self.fix(n, d);
                }
            }
        }
        idx
    }

    /// A frictionless, non-tilting rigid platen on the face nodes `nodes`: the translation
    /// `axis` (one of `Ux`, `Uy`, `Uz`) follows `motion` and the two rotations about the
    /// in-plane axes are fixed (for `Uz`: `Rx`, `Ry`), as between the benchmark's sliding
    /// platens and the lab's `Platens::Sliding`; the in-plane translations and the
    /// twist about `axis` stay free. Returns the constraint indices of the axial DOFs.
    pub fn sliding_platen(&mut self, nodes: &[u32], axis: Dof, motion: &Prescribed) -> Vec<usize> {
        let tilts: &[Dof] = match axis {
            Dof::Ux => &[Dof::Ry, Dof::Rz],
            Dof::Uy => &[Dof::Rx, Dof::Rz],
            Dof::Uz => &[Dof::Rx, Dof::Ry],
            // A rotation as the platen's axis: that DOF only.
            _ => &[],
        };
        let mut idx = Vec::with_capacity(nodes.len());
        for &n in nodes {
            idx.push(self.constraints.len());
            self.constraints.push(Constraint {
                node: n,
                dof: axis,
                motion: motion.clone(),
            });
            for &d in tilts {
                self.fix(n, d);
            }
        }
        idx
    }

    /// Adds a rigid tie; returns its index (see [`BoundaryConditions::tie_reaction_offset`]).
    pub fn rigid_tie(&mut self, tie: RigidTie) -> usize {
        self.ties.push(tie);
        self.ties.len() - 1
    }

    /// Adds normal supports `n_k · u_{node_k} = 0`, one per pair of `nodes` and `normals` (any
    /// non-zero length; normalised here). Returns the range of their indices in
    /// [`BoundaryConditions::supports`]. Errors on a length mismatch or a zero or non-finite
    /// normal.
    pub fn normal_support(
        &mut self,
        nodes: &[u32],
        normals: &[Vec3],
    ) -> Result<std::ops::Range<usize>> {
        if nodes.len() != normals.len() {
            return Err(Error::param(
                "normals",
                normals.len(),
                &format!("need one normal per node ({} nodes)", nodes.len()),
            ));
        }
        let start = self.supports.len();
        for (k, (&node, n)) in nodes.iter().zip(normals).enumerate() {
            let len = n.norm();
            if !(len.is_finite() && len > 0.0) {
                self.supports.truncate(start);
                return Err(Error::param(
                    &format!("normals[{k}]"),
                    format!("{:?}", n.as_slice()),
                    "must be finite and non-zero",
                ));
            }
            self.supports.push(NormalSupport {
                node,
                normal: n / len,
            });
        }
        Ok(start..self.supports.len())
    }

    /// Index of the first of the six reactions `[F; M]` of tie `tie` in a solver's reaction
    /// list (after all constraints).
    pub fn tie_reaction_offset(&self, tie: usize) -> usize {
        self.constraints.len() + 6 * tie
    }

    /// Index of the reaction of normal support `k` in a solver's reaction list (after all
    /// constraints and ties).
    pub fn support_reaction_offset(&self, k: usize) -> usize {
        self.constraints.len() + 6 * self.ties.len() + k
    }

    /// Length of a solver's reaction list: constraints, 6 per tie, supports.
    pub fn n_reactions(&self) -> usize {
        self.constraints.len() + 6 * self.ties.len() + self.supports.len()
    }

    /// Checks node ids against `n_nodes`, the histories, that no DOF is constrained twice, that
    /// no node component is tied twice or both tied and constrained per node (or supported),
    /// and the supports (unit normals, at most three per node).
    pub fn validate(&self, n_nodes: usize) -> Result<()> {
        self.validate_nodal(n_nodes)?;
        // (node, component) → owning tie.
        let mut tied: Vec<(u32, usize, usize)> = Vec::new();
        for (i, t) in self.ties.iter().enumerate() {
            t.validate(i, n_nodes)?;
            for &n in &t.nodes {
                for c in (0..6).filter(|&c| t.tied[c]) {
                    tied.push((n, c, i));
                }
            }
        }
        tied.sort_unstable();
        for w in tied.windows(2) {
            if w[0].0 == w[1].0 && w[0].1 == w[1].1 {
                return Err(Error::Invalid(format!(
                    "ties[{}] and ties[{}] overlap: both tie node {} DOF {:?}",
                    w[0].2,
                    w[1].2,
                    w[0].0,
                    Dof::ALL[w[0].1]
                )));
            }
        }
        let owner = |n: u32, c: usize| {
            tied.binary_search_by(|p| (p.0, p.1).cmp(&(n, c)))
                .ok()
                .map(|k| tied[k].2)
        };
        for (i, c) in self.constraints.iter().enumerate() {
            if let Some(t) = owner(c.node, c.dof.index()) {
                return Err(Error::Invalid(format!(
                    "constraints[{i}] prescribes node {} DOF {:?}, which ties[{t}] ties",
                    c.node, c.dof
                )));
            }
        }
        let mut per_node: Vec<(u32, usize)> = Vec::with_capacity(self.supports.len());
        for (k, s) in self.supports.iter().enumerate() {
            s.validate(k, n_nodes)?;
            for c in 0..3 {
                if let Some(t) = owner(s.node, c).filter(|_| s.normal[c] != 0.0) {
                    return Err(Error::Invalid(format!(
                        "supports[{k}] acts on node {} DOF {:?}, which ties[{t}] ties",
                        s.node,
                        Dof::ALL[c]
                    )));
                }
            }
            per_node.push((s.node, k));
        }
        per_node.sort_unstable();
        for w in per_node.windows(4) {
            if w[0].0 == w[3].0 {
                return Err(Error::Invalid(format!(
                    "supports[{}], [{}], [{}] and [{}]: more than three normal supports on \
                     node {}",
                    w[0].1, w[1].1, w[2].1, w[3].1, w[0].0
                )));
            }
        }
        Ok(())
    }

    fn validate_nodal(&self, n_nodes: usize) -> Result<()> {
        let mut seen: Vec<(u32, usize, usize)> = Vec::with_capacity(self.constraints.len());
        for (i, c) in self.constraints.iter().enumerate() {
            if c.node as usize >= n_nodes {
                return Err(Error::param(
                    &format!("constraints[{i}].node"),
                    c.node,
                    &format!("must be < {n_nodes}"),
                ));
            }
            match &c.motion {
                Prescribed::Velocity(h) | Prescribed::Displacement(h) => {
                    h.validate(&format!("constraints[{i}]"))?
                }
            }
            seen.push((c.node, c.dof.index(), i));
        }
        seen.sort_unstable();
        for w in seen.windows(2) {
            if w[0].0 == w[1].0 && w[0].1 == w[1].1 {
                return Err(Error::Invalid(format!(
                    "constraints[{}] and constraints[{}] both prescribe node {} DOF {:?}",
                    w[0].2,
                    w[1].2,
                    w[0].0,
                    Dof::ALL[w[0].1]
                )));
            }
        }
        for (i, l) in self.loads.iter().enumerate() {
            if l.node as usize >= n_nodes {
                return Err(Error::param(
                    &format!("loads[{i}].node"),
                    l.node,
                    &format!("must be < {n_nodes}"),
                ));
            }
            l.force.validate(&format!("loads[{i}].force"))?;
        }
        Ok(())
    }
}

/// Sum of the reactions (N or N·mm) of the constraints `indices` (e.g. a platen force).
pub fn resultant(reactions: &[f64], indices: &[usize]) -> f64 {
    indices.iter().filter_map(|&i| reactions.get(i)).sum()
}

/// Ids of the nodes whose initial position (mm) satisfies `pred`, ascending.
pub fn select_nodes(
    positions: &[crate::math::Vec3],
    pred: impl Fn(&crate::math::Vec3) -> bool,
) -> Vec<u32> {
    positions
        .iter()
        .enumerate()
        .filter(|(_, x)| pred(x))
        .map(|(i, _)| i as u32)
        .collect()
}

/// Ids of the nodes within `tol` (mm) of the plane `x[axis] = value` (axis 0, 1, 2 = x, y, z).
pub fn nodes_on_plane(
    positions: &[crate::math::Vec3],
    axis: usize,
    value: f64,
    tol: f64,
) -> Vec<u32> {
    select_nodes(positions, |x| axis < 3 && (x[axis] - value).abs() <= tol)
}

/// Ids of the nodes inside the closed box `[lo, hi]` (mm).
pub fn nodes_in_box(
    positions: &[crate::math::Vec3],
    lo: &crate::math::Vec3,
    hi: &crate::math::Vec3,
) -> Vec<u32> {
    select_nodes(positions, |x| {
        (0..3).all(|a| x[a] >= lo[a] && x[a] <= hi[a])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builders_return_the_indices_of_what_they_add() {
        let mut bc = BoundaryConditions::new();
        assert_eq!(bc.fix(3, Dof::Uz), 0);
        assert_eq!(bc.velocity(4, Dof::Ux, History::Constant(1.0)), 1);
        assert_eq!(bc.displacement(4, Dof::Ry, History::Constant(0.0)), 2);
        let r = bc.fix_node(5);
        assert_eq!(r, 3..9);
        for (k, d) in r.zip(Dof::ALL) {
            assert_eq!((bc.constraints[k].node, bc.constraints[k].dof), (5, d));
        }
        assert_eq!(bc.fix_nodes(&[6, 7]), 9..21);
        assert_eq!(
            bc.velocity_on(&[8, 9], Dof::Uz, &History::Constant(2.0)),
            21..23
        );
        assert_eq!(
            bc.displacement_on(&[], Dof::Uz, &History::Constant(2.0)),
            23..23
        );
        assert_eq!(bc.constraints[22].node, 9);
        assert_eq!(bc.force(1, Dof::Uy, History::Constant(5.0)), 0);
        assert_eq!(bc.force(2, Dof::Uy, History::Constant(5.0)), 1);
        assert_eq!(bc.loads.len(), 2);
    }

    #[test]
    fn ramp_integral_is_exact() {
        let h = History::Ramp {
            value: 2.0,
            t0: 0.5,
        };
        assert_eq!(h.value(0.25), 1.0);
        assert_eq!(h.value(3.0), 2.0);
        assert!((h.integral(0.5) - 0.5).abs() < 1e-15);
        assert!((h.integral(1.5) - 2.5).abs() < 1e-15);
    }

    #[test]
    fn rates_are_the_right_hand_slopes_and_linear_is_unbounded() {
        // Central differences of value() away from the corners.
        let histories = [
            History::Constant(3.0),
            History::Linear { rate: -2.5 },
            History::Ramp {
                value: 2.0,
                t0: 0.5,
            },
            History::Table(vec![(0.1, 1.0), (0.3, 3.0), (0.4, -1.0)]),
        ];
        for h in &histories {
            for t in [0.05, 0.2, 0.35, 0.45, 2.0] {
                let e = 1e-6;
                let fd = (h.value(t + e) - h.value(t - e)) / (2.0 * e);
                assert!(
                    (h.rate(t) - fd).abs() < 1e-6,
                    "{h:?} at {t}: {} vs {fd}",
                    h.rate(t)
                );
            }
        }
        // At a corner: the slope of the segment that starts there.
        let table = &histories[3];
        assert!((table.rate(0.1) - 10.0).abs() < 1e-12);
        assert!((table.rate(0.3) + 40.0).abs() < 1e-12);
        assert_eq!(table.rate(0.4), 0.0);
        assert_eq!(histories[2].rate(0.5), 0.0);
        // Linear: rate·t without bound, its integral rate·t²/2.
        let lin = History::Linear { rate: 4.0 };
        assert_eq!(lin.value(1e6), 4e6);
        assert_eq!(lin.integral(3.0), 18.0);
        assert!(History::Linear { rate: f64::NAN }.validate("h").is_err());
    }

    #[test]
    fn table_integral_matches_trapezoids() {
        let h = History::Table(vec![(0.1, 1.0), (0.3, 3.0), (0.4, -1.0)]);
        assert!((h.value(0.2) - 2.0).abs() < 1e-15);
        // ∫0^0.1 1 + ∫0.1^0.3 (1→3) + ∫0.3^0.4 (3→−1) + 0.6·(−1)
        let expect = 0.1 + 0.4 + 0.1 - 0.6;
        assert!((h.integral(1.0) - expect).abs() < 1e-14);
        assert!((h.integral(0.2) - (0.1 + 0.15)).abs() < 1e-15);
        assert!(History::Table(vec![(0.1, 1.0), (0.1, 2.0)])
            .validate("h")
            .is_err());
        assert!(History::Ramp {
            value: 1.0,
            t0: 0.0
        }
        .validate("h")
        .is_err());
    }

    #[test]
    fn node_selection() {
        use crate::math::Vec3;
        let p = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 2.0),
            Vec3::new(0.5, 0.5, 2.0),
        ];
        assert_eq!(nodes_on_plane(&p, 2, 2.0, 1e-9), vec![1, 2]);
        assert_eq!(
            nodes_in_box(&p, &Vec3::new(0.4, 0.0, 0.0), &Vec3::new(1.0, 1.0, 3.0)),
            vec![1, 2]
        );
        assert!(nodes_on_plane(&p, 3, 0.0, 1.0).is_empty());
    }

    #[test]
    fn duplicate_constraints_rejected() {
        let mut bc = BoundaryConditions::new();
        bc.fix(0, Dof::Ux);
        bc.velocity(0, Dof::Ux, History::Constant(1.0));
        assert!(bc.validate(2).is_err());
        let mut bc = BoundaryConditions::new();
        bc.fix_node(1);
        assert!(bc.validate(2).is_ok());
        assert!(bc.validate(1).is_err());
    }
}
