//! Feature-by-feature surface sampling (formulation §2.5): corners, then edges at equal
//! arc-length spacing, then faces by seeded dart throwing. See the module docs of
//! [`crate::domain`].

use crate::error::{Error, Result};
use crate::math::Vec3;
use crate::psd::unit_f64;
use rand::rngs::ChaCha8Rng;
use std::collections::HashMap;

/// Minimum distance between face nodes (and from face nodes to edge nodes), in units of `h`.
pub(crate) const FACE_RADIUS_FACTOR: f64 = 0.75;
/// Dart-throwing attempts per `r²` of face area (r = 0.75 h).
pub(crate) const DARTS_PER_AREA: f64 = 12.0;
/// Refuse surface samplings above this many expected nodes.
pub(crate) const MAX_SURFACE_NODES: f64 = 5.0e7;

/// A curve in space (an edge of the specimen).
#[derive(Clone, Debug)]
pub(crate) enum Curve {
    /// Straight segment from `a` to `b`.
    Line { a: Vec3, b: Vec3 },
    /// Circular arc `c + r (cos θ u + sin θ v)`, θ from `t0` over `sweep` (signed, rad).
    Arc {
        c: Vec3,
        u: Vec3,
        v: Vec3,
        r: f64,
        t0: f64,
        sweep: f64,
    },
    /// A polyline through the given points (mesh feature chains).
    Polyline { points: Vec<Vec3>, cum: Vec<f64> },
    /// Curves joined end to end, parametrised by total arc length.
    Chain { parts: Vec<Curve>, cum: Vec<f64> },
}

impl Curve {
    pub(crate) fn polyline(points: Vec<Vec3>) -> Self {
        let mut cum = vec![0.0];
        for w in points.windows(2) {
            let l = cum[cum.len() - 1] + (w[1] - w[0]).norm();
            cum.push(l);
        }
        Curve::Polyline { points, cum }
    }

    pub(crate) fn chain(parts: Vec<Curve>) -> Self {
        let mut cum = vec![0.0];
        for c in &parts {
            let l = cum[cum.len() - 1] + c.length();
            cum.push(l);
        }
        Curve::Chain { parts, cum }
    }

    pub(crate) fn length(&self) -> f64 {
        match self {
            Curve::Line { a, b } => (b - a).norm(),
            Curve::Arc { r, sweep, .. } => r * sweep.abs(),
            Curve::Polyline { cum, .. } | Curve::Chain { cum, .. } => cum[cum.len() - 1],
        }
    }

    /// The point at arc-length fraction `t ∈ [0, 1]`.
    pub(crate) fn point(&self, t: f64) -> Vec3 {
        match self {
            Curve::Line { a, b } => a + (b - a) * t,
            Curve::Arc {
                c,
                u,
                v,
                r,
                t0,
                sweep,
            } => {
                let th = t0 + sweep * t;
                c + (u * libm::cos(th) + v * libm::sin(th)) * *r
            }
            Curve::Polyline { points, cum } => {
                let s = t * cum[cum.len() - 1];
                let i = cum.partition_point(|&x| x <= s).clamp(1, cum.len() - 1) - 1;
                let len = cum[i + 1] - cum[i];
                let f = if len > 0.0 {
                    ((s - cum[i]) / len).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                points[i] + (points[i + 1] - points[i]) * f
            }
            Curve::Chain { parts, cum } => {
                let s = t * cum[cum.len() - 1];
                let i = cum.partition_point(|&x| x <= s).clamp(1, parts.len()) - 1;
                let len = cum[i + 1] - cum[i];
                let f = if len > 0.0 {
                    ((s - cum[i]) / len).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                parts[i].point(f)
            }
        }
    }
}

/// An edge: a curve with its end corners (`None` for closed curves).
pub(crate) struct Edge {
    pub curve: Curve,
    /// Corner indices at the start and end; `None` when the curve is closed.
    pub ends: Option<(usize, usize)>,
}

/// A face: its area (mm²), the edges bounding it, the faces it meets smoothly (no edge between
/// them), and a uniform sampler (which may reject).
pub(crate) struct Face<'a> {
    pub area: f64,
    pub edges: Vec<usize>,
    pub neighbours: Vec<usize>,
    pub sample: Sampler<'a>,
}

/// A uniform point sampler of a face; `None` when the draw is rejected.
pub(crate) type Sampler<'a> = Box<dyn Fn(&mut ChaCha8Rng) -> Option<Vec3> + 'a>;

/// Corners, edges and faces of a specimen surface.
#[derive(Default)]
pub(crate) struct Features<'a> {
    pub corners: Vec<Vec3>,
    pub edges: Vec<Edge>,
    pub faces: Vec<Face<'a>>,
}

/// A multiplicative hasher for integer cell keys (SipHash is several times slower here).
#[derive(Default, Clone, Copy)]
pub(crate) struct CellHasher(u64);

impl std::hash::Hasher for CellHasher {
    fn finish(&self) -> u64 {
        self.0 ^ (self.0 >> 31)
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(5) ^ b as u64).wrapping_mul(0x517c_c1b7_2722_0a95);
        }
    }
    fn write_i64(&mut self, i: i64) {
        self.0 = (self.0.rotate_left(5) ^ i as u64).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
}

type CellMap<V> = HashMap<(i64, i64, i64), V, std::hash::BuildHasherDefault<CellHasher>>;

/// A uniform hash grid of points for dart throwing (lookups only: no iteration order leaks).
pub(crate) struct PointGrid {
    cell: f64,
    map: CellMap<Vec<Vec3>>,
}

impl PointGrid {
    pub(crate) fn new(cell: f64) -> Self {
        Self {
            cell,
            map: CellMap::default(),
        }
    }
    fn key(&self, p: &Vec3) -> (i64, i64, i64) {
        // floor without the libm call.
        let f = |v: f64| {
            let t = v as i64;
            t - ((t as f64) > v) as i64
        };
        (f(p.x / self.cell), f(p.y / self.cell), f(p.z / self.cell))
    }
    pub(crate) fn insert(&mut self, p: Vec3) {
        let k = self.key(&p);
        self.map.entry(k).or_default().push(p);
    }
    /// True when some stored point lies closer than `r` (≤ cell) to `p` (nearest cells first).
    pub(crate) fn any_within(&self, p: &Vec3, r: f64) -> bool {
        let (i, j, k) = self.key(p);
        let r2 = r * r;
        for o in &NEIGHBOURS {
            if let Some(v) = self.map.get(&(i + o[0], j + o[1], k + o[2])) {
                if v.iter().any(|q| (q - p).norm_squared() < r2) {
                    return true;
                }
            }
        }
        false
    }
}

/// The 27 cell offsets, nearest first.
pub(crate) const NEIGHBOURS: [[i64; 3]; 27] = {
    let mut out = [[0i64; 3]; 27];
    let mut n = 0;
    let mut k = 0;
    while k <= 3 {
        let mut i = 0;
        while i < 27 {
            let o = [
                (i % 3) as i64 - 1,
                ((i / 3) % 3) as i64 - 1,
                (i / 9) as i64 - 1,
            ];
            if o[0].abs() + o[1].abs() + o[2].abs() == k {
                out[n] = o;
                n += 1;
            }
            i += 1;
        }
        k += 1;
    }
    out
};

/// Checks a spacing and the node count it would produce for `area` (mm²).
pub(crate) fn check_spacing(spacing: f64, area: f64) -> Result<()> {
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(Error::param(
            "surface spacing",
            spacing,
            "must be finite and > 0",
        ));
    }
    let n = 2.0 * area / (3f64.sqrt() * spacing * spacing);
    if n > MAX_SURFACE_NODES {
        return Err(Error::param(
            "surface spacing",
            spacing,
            &format!("would give about {n:.3e} surface nodes (limit {MAX_SURFACE_NODES:e})"),
        ));
    }
    Ok(())
}

/// Samples the features at spacing `h`: corners, edge nodes, then face darts.
pub(crate) fn sample(features: &Features<'_>, h: f64, rng: &mut ChaCha8Rng) -> Vec<Vec3> {
    let mut nodes: Vec<Vec3> = features.corners.clone();
    // Nodes of each edge, corners included.
    let mut edge_nodes: Vec<Vec<usize>> = Vec::with_capacity(features.edges.len());
    for e in &features.edges {
        let len = e.curve.length();
        let mut ids = Vec::new();
        match e.ends {
            Some((a, b)) => {
                let n = ((len / h).round() as usize).max(1);
                ids.push(a);
                for i in 1..n {
                    nodes.push(e.curve.point(i as f64 / n as f64));
                    ids.push(nodes.len() - 1);
                }
                ids.push(b);
            }
            None => {
                let n = ((len / h).round() as usize).max(3);
                for i in 0..n {
                    nodes.push(e.curve.point(i as f64 / n as f64));
                    ids.push(nodes.len() - 1);
                }
            }
        }
        edge_nodes.push(ids);
    }
    let r = FACE_RADIUS_FACTOR * h;
    let mut edge_faces: Vec<Vec<usize>> = vec![Vec::new(); features.edges.len()];
    for (fi, f) in features.faces.iter().enumerate() {
        for &e in &f.edges {
            edge_faces[e].push(fi);
        }
    }
    // Nodes of each face already sampled (index range into `nodes`).
    let mut face_nodes: Vec<std::ops::Range<usize>> = Vec::with_capacity(features.faces.len());
    for (fi, f) in features.faces.iter().enumerate() {
        let mut grid = PointGrid::new(r);
        for &e in &f.edges {
            for &i in &edge_nodes[e] {
                grid.insert(nodes[i]);
            }
        }
        // Faces sampled before that touch this one (sharing an edge or meeting smoothly).
        let mut seen: Vec<usize> = f.neighbours.iter().copied().filter(|&nb| nb < fi).collect();
        for &e in &f.edges {
            seen.extend(edge_faces[e].iter().copied().filter(|&nb| nb < fi));
        }
        seen.sort_unstable();
        seen.dedup();
        for nb in seen {
            for i in face_nodes[nb].clone() {
                grid.insert(nodes[i]);
            }
        }
        let start = nodes.len();
        let budget = (DARTS_PER_AREA * f.area / (r * r)).ceil() as usize;
        for _ in 0..budget {
            if let Some(p) = (f.sample)(rng) {
                if !grid.any_within(&p, r) {
                    grid.insert(p);
                    nodes.push(p);
                }
            }
        }
        face_nodes.push(start..nodes.len());
    }
    nodes
}

/// Uniform number in `[lo, hi)`.
#[inline]
pub(crate) fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * unit_f64(rng)
}
