//! Incremental 3D Delaunay tetrahedralization on exact predicates (formulation §3.1).
//!
//! Bowyer–Watson insertion with
//!
//! * exact signs from [`super::predicates`] (one sign convention: right-handed = positive);
//! * a spatially coherent insertion order ([`super::hilbert::brio_order`]: BRIO rounds, each
//!   sorted along a Hilbert curve) and a visibility walk from the last created tetrahedron;
//! * an **infinite vertex** (ghost tetrahedra on every convex-hull face), so the convex hull is
//!   exact and no hull tetrahedron is lost;
//! * **symbolic perturbation** of the lifting: point `i` is lifted to `|x_i|² + δ_i`, with
//!   `δ_i > 0` infinitesimal and `δ_i ≫ δ_j` for `i > j`. The co-spherical ties that LDPM input is
//!   full of (surface nodes on planar faces, regular grids) are then resolved by the sign of the
//!   barycentric coordinate of the new point with respect to the highest-indexed vertex that has a
//!   non-zero one. The perturbation changes no coordinate, so the result is a Delaunay
//!   triangulation of the actual points, chosen consistently, and a tetrahedron with four exactly
//!   coplanar vertices can never be created: every output tetrahedron has an exactly positive
//!   orientation.
//!
//! The result does not depend on the insertion order (it is the unique Delaunay triangulation of
//! the perturbed set) and the output order is a pure function of the input: same points → same
//! tetrahedra in the same order, on any platform.
//!
//! Storage is a flat `Vec<[u32; 4]>` of vertices and one of neighbours, neighbour `i` opposite
//! vertex `i`. Coordinates are in mm.

#![allow(clippy::needless_range_loop)] // index loops over the 4 vertices read best here

use super::hilbert::brio_order;
use super::predicates::{insphere_raw, orient3d_raw, to_raw};
use crate::error::{Error, Result};
use crate::math::Vec3;

/// Marker of "no neighbour" (a convex-hull face) in [`Delaunay::neighbors`].
pub const NO_NEIGHBOR: u32 = u32::MAX;

/// The infinite vertex in the internal structure.
const INF: u32 = u32::MAX;
/// Unused slot marker.
const DEAD: u32 = u32::MAX - 1;

/// Internal triangulation data structure, with ghost tetrahedra.
#[derive(Debug, Clone)]
struct Tds {
    pts: Vec<[f64; 3]>,
    /// Vertices and neighbours of each slot, interleaved (one 32-byte record per tet, so a
    /// visit touches one cache line).
    cells: Vec<Cell>,
    mark: Vec<u32>,
    free: Vec<u32>,
    stamp: u32,
    last: u32,
    rng: u64,
    // Scratch buffers, reused across insertions.
    stack: Vec<u32>,
    cavity: Vec<u32>,
    boundary: Vec<(u32, u8, u32)>,
    table: EdgeTable,
}

/// One tetrahedron slot: vertices and neighbours (neighbour `i` opposite vertex `i`).
#[derive(Debug, Clone, Copy)]
#[repr(C, align(32))]
struct Cell {
    v: [u32; 4],
    n: [u32; 4],
}

/// Open-addressing table edge → (tet, face) used to link the new tetrahedra of one insertion.
#[derive(Debug, Clone, Default)]
struct EdgeTable {
    keys: Vec<u64>,
    vals: Vec<(u32, u8)>,
    gen: Vec<u32>,
    cur: u32,
    mask: usize,
    shift: u32,
}

impl EdgeTable {
    fn reset(&mut self, n_faces: usize) {
        let need = (4 * n_faces).next_power_of_two().max(64);
        if need > self.keys.len() {
            self.keys = vec![0; need];
            self.vals = vec![(0, 0); need];
            self.gen = vec![0; need];
            self.cur = 0;
            self.mask = need - 1;
            self.shift = 64 - need.trailing_zeros();
        }
        self.cur = self.cur.wrapping_add(1);
        if self.cur == 0 {
            self.gen.iter_mut().for_each(|g| *g = 0);
            self.cur = 1;
        }
    }

    /// Inserts `(key, val)`, or, if `key` is present, removes and returns its value.
    #[inline]
    fn pair(&mut self, key: u64, val: (u32, u8)) -> Option<(u32, u8)> {
        // Fibonacci hashing: the top bits of the product depend on every bit of the key.
        let mut h = (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> self.shift) as usize;
        loop {
            if self.gen[h] != self.cur {
                self.gen[h] = self.cur;
                self.keys[h] = key;
                self.vals[h] = val;
                return None;
            }
            if self.keys[h] == key {
                // Tombstone: a key is paired exactly once, so mark the slot with an impossible key.
                self.keys[h] = u64::MAX;
                return Some(self.vals[h]);
            }
            h = (h + 1) & self.mask;
        }
    }
}

#[inline(always)]
fn edge_key(a: u32, b: u32) -> u64 {
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    (u64::from(lo) << 32) | u64::from(hi)
}

impl Tds {
    fn new(pts: Vec<[f64; 3]>) -> Self {
        Tds {
            pts,
            cells: Vec::new(),
            mark: Vec::new(),
            free: Vec::new(),
            stamp: 0,
            last: 0,
            rng: 0x2545_F491_4F6C_DD1D,
            stack: Vec::new(),
            cavity: Vec::new(),
            boundary: Vec::new(),
            table: EdgeTable::default(),
        }
    }

    #[inline(always)]
    fn p(&self, v: u32) -> &[f64; 3] {
        &self.pts[v as usize]
    }

    #[inline]
    fn alloc(&mut self) -> u32 {
        if let Some(t) = self.free.pop() {
            t
        } else {
            self.cells.push(Cell {
                v: [DEAD; 4],
                n: [NO_NEIGHBOR; 4],
            });
            self.mark.push(0);
            (self.cells.len() - 1) as u32
        }
    }

    #[inline]
    fn next_rand(&mut self) -> u64 {
        // xorshift64*
        self.rng ^= self.rng >> 12;
        self.rng ^= self.rng << 25;
        self.rng ^= self.rng >> 27;
        self.rng.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Orientation of tet `t` with vertex `j` replaced by point `p`.
    #[inline]
    fn orient_replaced(&self, v: &[u32; 4], j: usize, p: &[f64; 3]) -> f64 {
        let mut q = [
            self.p_or(v[0], p),
            self.p_or(v[1], p),
            self.p_or(v[2], p),
            self.p_or(v[3], p),
        ];
        q[j] = *p;
        orient3d_raw(&q[0], &q[1], &q[2], &q[3])
    }

    #[inline(always)]
    fn p_or(&self, v: u32, p: &[f64; 3]) -> [f64; 3] {
        if v == INF {
            *p
        } else {
            self.pts[v as usize]
        }
    }

    /// Builds the first tetrahedron `(a, b, c, d)` (positively oriented) and its 4 ghosts.
    fn init(&mut self, mut v: [u32; 4]) {
        if orient3d_raw(self.p(v[0]), self.p(v[1]), self.p(v[2]), self.p(v[3])) < 0.0 {
            v.swap(2, 3);
        }
        let t0 = self.alloc();
        self.cells[t0 as usize].v = v;
        let mut ghosts = [0u32; 4];
        for j in 0..4 {
            let g = self.alloc();
            let mut w = v;
            w[j] = INF;
            // Replacing v_j by an outside point flips the orientation: swap two other vertices.
            let (a, b) = match j {
                0 => (1, 2),
                1 => (0, 2),
                2 => (0, 1),
                _ => (0, 1),
            };
            w.swap(a, b);
            self.cells[g as usize].v = w;
            ghosts[j] = g;
        }
        // Link everything by brute-force face matching (5 tets).
        let all = [t0, ghosts[0], ghosts[1], ghosts[2], ghosts[3]];
        for &s in &all {
            for i in 0..4 {
                let fs = face_sorted(&self.cells[s as usize].v, i);
                for &u in &all {
                    if u == s {
                        continue;
                    }
                    for k in 0..4 {
                        if face_sorted(&self.cells[u as usize].v, k) == fs {
                            self.cells[s as usize].n[i] = u;
                        }
                    }
                }
            }
        }
        self.last = t0;
    }

    /// Perturbed conflict test: is point `pi` strictly inside the (perturbed) circumsphere of
    /// tetrahedron `t` (for a ghost: strictly beyond its hull face, or on its plane and inside
    /// its circumcircle)?
    fn in_conflict(&self, t: u32, pi: u32) -> bool {
        let v = self.cells[t as usize].v;
        let p = self.p(pi);
        let k = v.iter().position(|&x| x == INF);
        match k {
            None => {
                let s = insphere_raw(self.p(v[0]), self.p(v[1]), self.p(v[2]), self.p(v[3]), p);
                if s != 0.0 {
                    return s > 0.0;
                }
                // Co-spherical: the highest-ranked point among the five decides.
                let mut order = [(v[0], 0usize), (v[1], 1), (v[2], 2), (v[3], 3)];
                order.sort_unstable_by_key(|o| std::cmp::Reverse(o.0));
                for &(vi, j) in &order {
                    if vi < pi {
                        return false; // the new point has the largest perturbation: outside
                    }
                    let o = self.orient_replaced(&v, j, p);
                    if o != 0.0 {
                        return o > 0.0;
                    }
                }
                false
            }
            Some(k) => {
                let o = self.orient_replaced(&v, k, p);
                if o != 0.0 {
                    return o > 0.0;
                }
                // On the plane of the hull face: inside its circumcircle? Use the apex q of the
                // finite neighbour across the hull face (any point off the plane would do).
                let n = self.cells[t as usize].n[k];
                let nv = &self.cells[n as usize].v;
                let nb = &self.cells[n as usize].n;
                let jj = (0..4).find(|&j| nb[j] == t).unwrap_or(0);
                let q = nv[jj];
                let mut tq = v;
                tq[k] = q; // negatively oriented
                let s = insphere_raw(
                    self.p(tq[0]),
                    self.p(tq[1]),
                    self.p(tq[2]),
                    self.p(tq[3]),
                    p,
                );
                if s != 0.0 {
                    return s < 0.0;
                }
                let mut order = [(0u32, 0usize); 3];
                let mut m = 0;
                for (j, &vj) in v.iter().enumerate() {
                    if j != k {
                        order[m] = (vj, j);
                        m += 1;
                    }
                }
                order.sort_unstable_by_key(|o| std::cmp::Reverse(o.0));
                for &(vi, j) in &order {
                    if vi < pi {
                        return false;
                    }
                    let o = self.orient_replaced(&tq, j, p);
                    if o != 0.0 {
                        return o < 0.0;
                    }
                }
                false
            }
        }
    }

    /// Visibility walk to a tetrahedron in conflict with point `pi`.
    fn locate(&mut self, pi: u32) -> u32 {
        let p = *self.p(pi);
        let mut t = self.last;
        if self.cells[t as usize].v[0] == DEAD {
            t = (0..self.cells.len() as u32)
                .find(|&u| self.cells[u as usize].v[0] != DEAD)
                .unwrap_or(0);
        }
        if let Some(k) = self.cells[t as usize].v.iter().position(|&x| x == INF) {
            if self.in_conflict(t, pi) {
                return t;
            }
            t = self.cells[t as usize].n[k];
        }
        let max_steps = 64 + 4 * self.cells.len();
        let mut steps = 0usize;
        'walk: loop {
            steps += 1;
            if steps > max_steps {
                break;
            }
            let v = self.cells[t as usize].v;
            let start = (self.next_rand() >> 60) as usize;
            for jj in 0..4 {
                let j = (start + jj) & 3;
                if self.orient_replaced(&v, j, &p) < 0.0 {
                    t = self.cells[t as usize].n[j];
                    if self.cells[t as usize].v.contains(&INF) {
                        return t;
                    }
                    continue 'walk;
                }
            }
            return t;
        }
        // Fallback (never expected): exhaustive search.
        (0..self.cells.len() as u32)
            .find(|&u| self.cells[u as usize].v[0] != DEAD && self.in_conflict(u, pi))
            .unwrap_or(t)
    }

    /// Inserts point `pi` (not yet a vertex) by Bowyer–Watson.
    fn insert(&mut self, pi: u32) {
        let t0 = self.locate(pi);
        self.stamp = self.stamp.wrapping_add(2);
        if self.stamp < 2 {
            self.mark.iter_mut().for_each(|m| *m = 0);
            self.stamp = 2;
        }
        let (inside, outside) = (self.stamp, self.stamp + 1);
        self.cavity.clear();
        self.boundary.clear();
        self.stack.clear();
        self.mark[t0 as usize] = inside;
        self.cavity.push(t0);
        self.stack.push(t0);
        while let Some(t) = self.stack.pop() {
            for j in 0..4 {
                let n = self.cells[t as usize].n[j];
                let m = self.mark[n as usize];
                if m == inside {
                    continue;
                }
                if m != outside && self.in_conflict(n, pi) {
                    self.mark[n as usize] = inside;
                    self.cavity.push(n);
                    self.stack.push(n);
                } else {
                    self.mark[n as usize] = outside;
                    self.boundary.push((t, j as u8, n));
                }
            }
        }
        let nb = self.boundary.len();
        self.table.reset(nb);
        let mut last_finite = None;
        for bi in 0..nb {
            let (c, j, n) = self.boundary[bi];
            let j = j as usize;
            let mut v = self.cells[c as usize].v;
            v[j] = pi;
            let nt = self.alloc();
            self.cells[nt as usize].v = v;
            self.cells[nt as usize].n = [NO_NEIGHBOR; 4];
            self.cells[nt as usize].n[j] = n;
            let nn = &mut self.cells[n as usize].n;
            for x in nn.iter_mut() {
                if *x == c {
                    *x = nt;
                }
            }
            for i in 0..4 {
                if i == j {
                    continue;
                }
                // Face opposite v[i] contains pi and the edge of the other two vertices.
                let mut e = [0u32; 2];
                let mut m = 0;
                for (k, &vk) in v.iter().enumerate() {
                    if k != i && k != j {
                        e[m] = vk;
                        m += 1;
                    }
                }
                if let Some((ot, oi)) = self.table.pair(edge_key(e[0], e[1]), (nt, i as u8)) {
                    self.cells[nt as usize].n[i] = ot;
                    self.cells[ot as usize].n[oi as usize] = nt;
                }
            }
            if last_finite.is_none() && !v.contains(&INF) {
                last_finite = Some(nt);
            }
        }
        for ci in 0..self.cavity.len() {
            let c = self.cavity[ci];
            self.cells[c as usize].v = [DEAD; 4];
            self.free.push(c);
        }
        if let Some(t) = last_finite {
            self.last = t;
        }
    }
}

fn face_sorted(v: &[u32; 4], i: usize) -> [u32; 3] {
    let mut f = [0u32; 3];
    let mut m = 0;
    for (k, &x) in v.iter().enumerate() {
        if k != i {
            f[m] = x;
            m += 1;
        }
    }
    f.sort_unstable();
    f
}

/// A 3D Delaunay tetrahedralization of a point set (mm): finite tetrahedra only, each positively
/// oriented (`det[x1 − x0, x2 − x0, x3 − x0] > 0`, exactly).
///
/// ```
/// use ldpm::geometry::delaunay::Delaunay;
/// use ldpm::math::Vec3;
/// let pts: Vec<Vec3> = (0..8)
///     .map(|i| Vec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
///     .collect();
/// let dt = Delaunay::build(&pts).unwrap();
/// assert!((dt.volume() - 1.0).abs() < 1e-14); // the unit cube, exactly filled
/// ```
#[derive(Debug, Clone)]
pub struct Delaunay {
    tds: Tds,
    points: Vec<Vec3>,
    tets: Vec<[u32; 4]>,
    neighbors: Vec<[u32; 4]>,
}

/// Checks finiteness and exact duplicates of `points`; returns normalized raw coordinates.
fn prepare(points: &[Vec3], offset: usize) -> Result<Vec<[f64; 3]>> {
    let mut raw = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
            return Err(Error::Geometry(format!(
                "point {} has a non-finite coordinate ({}, {}, {})",
                i + offset,
                p.x,
                p.y,
                p.z
            )));
        }
        // `+ 0.0` maps −0.0 to +0.0 so that equal points have equal bits.
        let r = to_raw(p);
        raw.push([r[0] + 0.0, r[1] + 0.0, r[2] + 0.0]);
    }
    Ok(raw)
}

/// Returns the first exactly duplicated pair (by sorted position), if any.
fn find_duplicate(raw: &[[f64; 3]]) -> Option<(usize, usize)> {
    let mut idx: Vec<u32> = (0..raw.len() as u32).collect();
    idx.sort_unstable_by(|&a, &b| {
        let (pa, pb) = (&raw[a as usize], &raw[b as usize]);
        pa[0]
            .total_cmp(&pb[0])
            .then(pa[1].total_cmp(&pb[1]))
            .then(pa[2].total_cmp(&pb[2]))
            .then(a.cmp(&b))
    });
    idx.windows(2)
        .find(|w| raw[w[0] as usize] == raw[w[1] as usize])
        .map(|w| (w[0] as usize, w[1] as usize))
}

fn collinear(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3]) -> bool {
    use robust::{orient2d, Coord};
    let pr = |p: &[f64; 3], i: usize, j: usize| Coord { x: p[i], y: p[j] };
    [(0, 1), (1, 2), (2, 0)]
        .iter()
        .all(|&(i, j)| orient2d(pr(a, i, j), pr(b, i, j), pr(c, i, j)) == 0.0)
}

impl Delaunay {
    /// Delaunay tetrahedralization of `points` (mm).
    ///
    /// # Errors
    /// [`Error::Geometry`] when a coordinate is not finite, two points are equal (the message
    /// names both indices), there are fewer than 4 points, or all points are coplanar.
    pub fn build(points: &[Vec3]) -> Result<Self> {
        let raw = prepare(points, 0)?;
        let n = raw.len();
        if n < 4 {
            return Err(Error::Geometry(format!(
                "Delaunay tetrahedralization needs at least 4 points, got {n}"
            )));
        }
        if n >= INF as usize - 1 {
            return Err(Error::Geometry(format!(
                "too many points for u32 indices: {n}"
            )));
        }
        if let Some((i, j)) = find_duplicate(&raw) {
            let p = &raw[i];
            return Err(Error::Geometry(format!(
                "duplicated points {i} and {j} at ({}, {}, {})",
                p[0], p[1], p[2]
            )));
        }
        let order = brio_order(&raw, 128);
        // First non-degenerate tetrahedron along the insertion order.
        let i0 = order[0];
        let i1 = order[1];
        let i2 = order[2..]
            .iter()
            .copied()
            .find(|&i| !collinear(&raw[i0 as usize], &raw[i1 as usize], &raw[i as usize]));
        let Some(i2) = i2 else {
            return Err(Error::Geometry(format!("all {n} points are collinear")));
        };
        let i3 = order[2..].iter().copied().find(|&i| {
            orient3d_raw(
                &raw[i0 as usize],
                &raw[i1 as usize],
                &raw[i2 as usize],
                &raw[i as usize],
            ) != 0.0
        });
        let Some(i3) = i3 else {
            return Err(Error::Geometry(format!("all {n} points are coplanar")));
        };
        let mut tds = Tds::new(raw);
        tds.cells.reserve(7 * n);
        tds.mark.reserve(7 * n);
        tds.init([i0, i1, i2, i3]);
        for &i in &order {
            if i != i0 && i != i1 && i != i2 && i != i3 {
                tds.insert(i);
            }
        }
        let mut dt = Delaunay {
            tds,
            points: points.to_vec(),
            tets: Vec::new(),
            neighbors: Vec::new(),
        };
        dt.compact();
        Ok(dt)
    }

    /// Inserts further points (mm) into the triangulation; they get indices
    /// `n_points()..n_points() + new.len()`, in the given order. The result is the same
    /// triangulation a [`build`](Self::build) of all points would give (up to tet order).
    ///
    /// # Errors
    /// [`Error::Geometry`] when a new point is not finite or coincides with another point (the
    /// message names both indices). On error the triangulation is unchanged.
    pub fn insert(&mut self, new: &[Vec3]) -> Result<std::ops::Range<usize>> {
        let n0 = self.points.len();
        let raw = prepare(new, n0)?;
        if n0 + raw.len() >= INF as usize - 1 {
            return Err(Error::Geometry("too many points for u32 indices".into()));
        }
        let mut all = self.tds.pts.clone();
        all.extend_from_slice(&raw);
        if let Some((i, j)) = find_duplicate(&all) {
            let p = &all[i];
            return Err(Error::Geometry(format!(
                "duplicated points {i} and {j} at ({}, {}, {})",
                p[0], p[1], p[2]
            )));
        }
        drop(all);
        self.tds.pts.extend_from_slice(&raw);
        let order = brio_order(&raw, 128);
        for &i in &order {
            self.tds.insert(n0 as u32 + i);
        }
        self.points.extend_from_slice(new);
        self.compact();
        Ok(n0..self.points.len())
    }

    /// Rebuilds the finite tet list and neighbour table (slot order: deterministic).
    fn compact(&mut self) {
        let nt = self.tds.cells.len();
        let mut id = vec![NO_NEIGHBOR; nt];
        self.tets.clear();
        for (t, v) in self.tds.cells.iter().map(|c| &c.v).enumerate() {
            if v[0] != DEAD && !v.contains(&INF) {
                id[t] = self.tets.len() as u32;
                self.tets.push(*v);
            }
        }
        self.neighbors.clear();
        self.neighbors.reserve(self.tets.len());
        for (t, v) in self.tds.cells.iter().map(|c| &c.v).enumerate() {
            if id[t] != NO_NEIGHBOR {
                let _ = v;
                let nb = self.tds.cells[t].n;
                self.neighbors.push([
                    id[nb[0] as usize],
                    id[nb[1] as usize],
                    id[nb[2] as usize],
                    id[nb[3] as usize],
                ]);
            }
        }
    }

    /// The finite tetrahedra (indices into the input points), each positively oriented.
    pub fn tets(&self) -> &[[u32; 4]] {
        &self.tets
    }

    /// Neighbours: `neighbors()[t][i]` is the tetrahedron sharing the face opposite vertex `i`
    /// of tet `t`, or [`NO_NEIGHBOR`] on the convex hull.
    pub fn neighbors(&self) -> &[[u32; 4]] {
        &self.neighbors
    }

    /// Number of points (all of them are vertices of the triangulation).
    pub fn n_points(&self) -> usize {
        self.points.len()
    }

    /// The points (mm), in input order.
    pub fn points(&self) -> &[Vec3] {
        &self.points
    }

    /// Consumes the triangulation, returning `(tets, neighbors)` and freeing the internal
    /// insertion structure (about half the memory).
    pub fn into_parts(self) -> (Vec<[u32; 4]>, Vec<[u32; 4]>) {
        (self.tets, self.neighbors)
    }

    /// Convex-hull faces `[a, b, c]`, oriented with the outward normal `(b − a) × (c − a)`,
    /// in tet order.
    pub fn hull_faces(&self) -> Vec<[u32; 3]> {
        let mut out = Vec::new();
        for (t, nb) in self.neighbors.iter().enumerate() {
            for i in 0..4 {
                if nb[i] == NO_NEIGHBOR {
                    out.push(outward_face(&self.tets[t], i));
                }
            }
        }
        out
    }

    /// Σ tet volumes (mm³), in floating point.
    pub fn volume(&self) -> f64 {
        self.tets
            .iter()
            .map(|t| {
                let p = |i: usize| &self.points[t[i] as usize];
                super::predicates::tet_volume(p(0), p(1), p(2), p(3))
            })
            .sum()
    }
}

/// Face of tet `v` opposite vertex `i`, ordered so that `(b − a) × (c − a)` points away from
/// vertex `i` (outward for a positively oriented tet).
pub fn outward_face(v: &[u32; 4], i: usize) -> [u32; 3] {
    // For a positive tet (v0, v1, v2, v3), orient3d(v0, v1, v2, v3) > 0 puts v3 on the side of
    // (v1 − v0) × (v2 − v0), so the outward faces are (1,2,3), (0,3,2), (0,1,3), (0,2,1).
    match i {
        0 => [v[1], v[2], v[3]],
        1 => [v[0], v[3], v[2]],
        2 => [v[0], v[1], v[3]],
        _ => [v[0], v[2], v[1]],
    }
}

/// What [`remove_flat_tets`] did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FlatRemoval {
    /// Flat tets peeled off the boundary.
    pub removed: usize,
    /// Flat tets left because removing them would pinch the boundary or orphan a vertex.
    pub remaining: usize,
}

/// Peels flat boundary tets (`V < rel_tol · ℓ³`, ℓ the tet's longest edge; formulation §3.1:
/// "flat or zero-volume tets between coplanar surface nodes are removed").
///
/// With exactly coplanar surface nodes the Delaunay has no flat tets; they appear where surface
/// nodes are coplanar only up to round-off (a rotated or tilted planar face), as slivers on the
/// convex hull. A flat tet is removed only when it touches the boundary in a disk (one boundary
/// face whose opposite vertex is interior, or two boundary faces whose other edge is interior),
/// so the complex stays a ball and no node is lost; this is repeated until nothing changes.
///
/// With `allow_pinch`, any flat tet with a boundary face is removed (repeatedly, so flat tets
/// beneath become exposed and go too) as long as each of its vertices keeps another tet: no
/// flat tet is left except where it is a node's last tet, but the boundary may then touch itself
/// at vertices or edges (zero-volume pinches), so [`super::validate::TopologyReport::is_ball`]
/// need not hold any more. Volumes, positivity and coverage are unaffected.
///
/// Returns the kept tets (input order) and counts.
pub fn remove_flat_tets(
    points: &[Vec3],
    tets: &[[u32; 4]],
    rel_tol: f64,
    allow_pinch: bool,
) -> (Vec<[u32; 4]>, FlatRemoval) {
    use std::collections::HashMap;
    let is_flat = |t: &[u32; 4]| {
        let p = |i: usize| &points[t[i] as usize];
        let v = super::predicates::tet_volume(p(0), p(1), p(2), p(3));
        let mut l2 = 0.0f64;
        for i in 0..4 {
            for j in i + 1..4 {
                l2 = l2.max((p(i) - p(j)).norm_squared());
            }
        }
        let lim = rel_tol * l2 * l2.sqrt();
        v.is_nan() || v < lim
    };
    let flat: Vec<usize> = (0..tets.len()).filter(|&t| is_flat(&tets[t])).collect();
    if flat.is_empty() {
        return (tets.to_vec(), FlatRemoval::default());
    }
    let mut nb = super::validate::neighbors_from_tets(tets);
    let mut alive = vec![true; tets.len()];
    let mut vcount = vec![0u32; points.len()];
    let mut ecount: HashMap<u64, u32> = HashMap::new();
    let face_of = |t: &[u32; 4], i: usize| {
        let mut f = [0u32; 3];
        let mut m = 0;
        for (k, &x) in t.iter().enumerate() {
            if k != i {
                f[m] = x;
                m += 1;
            }
        }
        f
    };
    let touch = |f: [u32; 3], d: i32, vcount: &mut Vec<u32>, ecount: &mut HashMap<u64, u32>| {
        for &v in &f {
            vcount[v as usize] = (vcount[v as usize] as i32 + d) as u32;
        }
        for (a, b) in [(f[0], f[1]), (f[1], f[2]), (f[0], f[2])] {
            let e = ecount.entry(edge_key(a, b)).or_insert(0);
            *e = (*e as i32 + d) as u32;
        }
    };
    for (t, n) in nb.iter().enumerate() {
        for i in 0..4 {
            if n[i] == NO_NEIGHBOR {
                touch(face_of(&tets[t], i), 1, &mut vcount, &mut ecount);
            }
        }
    }
    let mut tcount = vec![0u32; points.len()];
    for t in tets {
        for &x in t {
            tcount[x as usize] += 1;
        }
    }
    let mut removed = 0usize;
    // Sweeps that peel two-face slivers first (they never expose a vertex), then one-face ones.
    let mut allow_one = false;
    loop {
        let mut changed = false;
        for &t in &flat {
            if !alive[t] {
                continue;
            }
            let v = tets[t];
            let bf: Vec<usize> = (0..4).filter(|&i| nb[t][i] == NO_NEIGHBOR).collect();
            let ok = match bf.len() {
                0 => false,
                _ if allow_pinch => allow_one && v.iter().all(|&x| tcount[x as usize] > 1),
                1 => allow_one && vcount[v[bf[0]] as usize] == 0,
                2 => {
                    let (i, j) = (bf[0], bf[1]);
                    ecount.get(&edge_key(v[i], v[j])).copied().unwrap_or(0) == 0
                }
                _ => false,
            };
            if !ok {
                continue;
            }
            for &x in &v {
                tcount[x as usize] -= 1;
            }
            alive[t] = false;
            removed += 1;
            changed = true;
            for i in 0..4 {
                let f = face_of(&v, i);
                let n = nb[t][i];
                if n == NO_NEIGHBOR {
                    touch(f, -1, &mut vcount, &mut ecount);
                } else {
                    for x in nb[n as usize].iter_mut() {
                        if *x == t as u32 {
                            *x = NO_NEIGHBOR;
                        }
                    }
                    touch(f, 1, &mut vcount, &mut ecount);
                }
                nb[t][i] = NO_NEIGHBOR;
            }
        }
        if changed {
            allow_one = false;
        } else if !allow_one {
            allow_one = true;
        } else {
            break;
        }
    }
    let remaining = flat.iter().filter(|&&t| alive[t]).count();
    let kept = (0..tets.len())
        .filter(|&t| alive[t])
        .map(|t| tets[t])
        .collect();
    (kept, FlatRemoval { removed, remaining })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::predicates::orient3d;

    fn cube_corners() -> Vec<Vec3> {
        (0..8)
            .map(|i| Vec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
            .collect()
    }

    #[test]
    fn single_tet() {
        let pts = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
        ];
        let dt = Delaunay::build(&pts).unwrap();
        assert_eq!(dt.tets().len(), 1);
        let t = dt.tets()[0];
        let p = |i: usize| &pts[t[i] as usize];
        assert!(orient3d(p(0), p(1), p(2), p(3)) > 0.0);
        assert_eq!(dt.neighbors()[0], [NO_NEIGHBOR; 4]);
        assert_eq!(dt.hull_faces().len(), 4);
    }

    #[test]
    fn cube_is_filled_without_flat_tets() {
        let pts = cube_corners();
        let dt = Delaunay::build(&pts).unwrap();
        // 8 co-spherical points: a cube is split into 5 or 6 tets, never a flat one.
        assert!(
            dt.tets().len() == 5 || dt.tets().len() == 6,
            "{}",
            dt.tets().len()
        );
        for t in dt.tets() {
            let p = |i: usize| &pts[t[i] as usize];
            assert!(orient3d(p(0), p(1), p(2), p(3)) > 0.0);
        }
        assert!((dt.volume() - 1.0).abs() < 1e-14);
        // 6 square faces → 12 hull triangles.
        assert_eq!(dt.hull_faces().len(), 12);
    }

    #[test]
    fn errors() {
        let mut pts = cube_corners();
        pts.push(pts[3]);
        let e = Delaunay::build(&pts).unwrap_err().to_string();
        assert!(e.contains("3") && e.contains("8"), "{e}");
        assert!(Delaunay::build(&cube_corners()[..3]).is_err());
        let flat: Vec<Vec3> = (0..10)
            .map(|i| Vec3::new(i as f64, (i * i) as f64, 0.0))
            .collect();
        assert!(Delaunay::build(&flat)
            .unwrap_err()
            .to_string()
            .contains("coplanar"));
        let mut nan = cube_corners();
        nan[2].y = f64::NAN;
        assert!(Delaunay::build(&nan).is_err());
        // −0.0 equals 0.0.
        let mut z = cube_corners();
        z.push(Vec3::new(-0.0, 0.0, 0.0));
        assert!(Delaunay::build(&z).is_err());
    }
}
