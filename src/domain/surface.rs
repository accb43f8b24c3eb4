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
    /// The edge's interior nodes when a structured face next to it prescribes them (the rows
    /// of a thin feature, see [`Face::fixed`]); `None` gives the equal arc-length spacing.
    pub nodes: Option<Vec<Vec3>>,
}

/// A face: its area (mm²), the edges bounding it, the faces it meets smoothly (no edge between
/// them), and a uniform sampler (which may reject).
pub(crate) struct Face<'a> {
    pub area: f64,
    pub edges: Vec<usize>,
    pub neighbours: Vec<usize>,
    pub sample: Sampler<'a>,
    /// Nodes of a structured (feature-aware) sampling, e.g. the matched rows of the two walls
    /// of a thin notch. A face with fixed nodes gets no darts, and is sampled before every
    /// dart-thrown face, so its neighbours keep their distance from it.
    pub fixed: Option<Vec<Vec3>>,
    /// For a face with a thin gap outside the specimen in front of it (a notch wall of a mesh
    /// specimen): the image of a face point on the facing surface and that surface's face,
    /// when there is one within `h`. Every dart accepted on such a face comes with its image.
    pub mirror: Option<Mirror<'a>>,
}

/// The image of a face point across a thin gap (see [`Face::mirror`]).
pub(crate) type Mirror<'a> = Box<dyn Fn(&Vec3) -> Option<(Vec3, usize)> + 'a>;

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
        match (&e.nodes, e.ends) {
            (Some(given), ends) => {
                if let Some((a, _)) = ends {
                    ids.push(a);
                }
                for p in given {
                    nodes.push(*p);
                    ids.push(nodes.len() - 1);
                }
                if let Some((_, b)) = ends {
                    ids.push(b);
                }
            }
            (None, Some((a, b))) => {
                let n = ((len / h).round() as usize).max(1);
                ids.push(a);
                for i in 1..n {
                    nodes.push(e.curve.point(i as f64 / n as f64));
                    ids.push(nodes.len() - 1);
                }
                ids.push(b);
            }
            (None, None) => {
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
    // Which faces' nodes each face's darts keep away from: its smooth neighbours and the faces
    // sharing one of its edges (a symmetric relation, itself included).
    let nf = features.faces.len();
    let mut sees: Vec<Vec<usize>> = vec![Vec::new(); nf];
    for (fi, f) in features.faces.iter().enumerate() {
        sees[fi].push(fi);
        for &nb in &f.neighbours {
            sees[fi].push(nb);
            sees[nb].push(fi);
        }
        for &e in &f.edges {
            sees[fi].extend(edge_faces[e].iter().copied());
        }
    }
    for s in &mut sees {
        s.sort_unstable();
        s.dedup();
    }
    // Face nodes by face (darts, fixed nodes and mirror images), and each face's dart grid
    // (its edges' nodes and the face nodes of the faces it sees), built when first needed and
    // kept up to date.
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); nf];
    let mut grids: Vec<Option<PointGrid>> = (0..nf).map(|_| None).collect();
    let ensure =
        |g: usize, grids: &mut Vec<Option<PointGrid>>, nodes: &[Vec3], members: &[Vec<usize>]| {
            if grids[g].is_none() {
                let mut grid = PointGrid::new(r);
                for &e in &features.faces[g].edges {
                    for &i in &edge_nodes[e] {
                        grid.insert(nodes[i]);
                    }
                }
                for &nb in &sees[g] {
                    for &i in &members[nb] {
                        grid.insert(nodes[i]);
                    }
                }
                grids[g] = Some(grid);
            }
        };
    let add = |x: usize,
               p: Vec3,
               grids: &mut Vec<Option<PointGrid>>,
               nodes: &mut Vec<Vec3>,
               members: &mut Vec<Vec<usize>>| {
        nodes.push(p);
        members[x].push(nodes.len() - 1);
        for &y in &sees[x] {
            if let Some(g) = grids[y].as_mut() {
                g.insert(p);
            }
        }
    };
    // Structured faces first, then the dart-thrown ones, each group in face order.
    let order: Vec<usize> = (0..nf)
        .filter(|&fi| features.faces[fi].fixed.is_some())
        .chain((0..nf).filter(|&fi| features.faces[fi].fixed.is_none()))
        .collect();
    for fi in order {
        let f = &features.faces[fi];
        if let Some(fixed) = &f.fixed {
            for &p in fixed {
                add(fi, p, &mut grids, &mut nodes, &mut members);
            }
            continue;
        }
        ensure(fi, &mut grids, &nodes, &members);
        // Thin faces (with a mirror) throw darts as dense as their smallest radius needs.
        let rb = if f.mirror.is_some() { 0.5 * h } else { r };
        let budget = (DARTS_PER_AREA * f.area / (rb * rb)).ceil() as usize;
        for _ in 0..budget {
            let Some(p) = (f.sample)(rng) else {
                continue;
            };
            let image = f.mirror.as_ref().and_then(|m| m(&p));
            match image {
                None => {
                    let free = grids[fi].as_ref().is_some_and(|g| !g.any_within(&p, r));
                    if free {
                        add(fi, p, &mut grids, &mut nodes, &mut members);
                    }
                }
                Some((q, g)) => {
                    // A dart on a thin wall and its mirror image on the facing wall, both or
                    // neither, at the radius that keeps the walls' Delaunay faces empty.
                    let rt = r.min(thin_wall_radius(h, (q - p).norm()));
                    ensure(g, &mut grids, &nodes, &members);
                    let free = grids[fi].as_ref().is_some_and(|gr| !gr.any_within(&p, rt))
                        && grids[g].as_ref().is_some_and(|gr| !gr.any_within(&q, rt));
                    if free {
                        add(fi, p, &mut grids, &mut nodes, &mut members);
                        add(g, q, &mut grids, &mut nodes, &mut members);
                    }
                }
            }
        }
    }
    nodes
}

/// Largest circumradius (mm) of a wall triangle on thin walls a gap `g` apart (mm) at surface
/// spacing `h` (mm), such that the sphere through the triangle and its mirror image keeps
/// particle centres out (docs/meshing.md, "Wall spacing"): particles keep `0.7·h` from surface
/// nodes, the sphere reaches `p = √(R² + g²/4) − g/2` into the material, and its deepest point
/// lies `√(R² + p²)` from the triangle's vertices, which must not exceed `0.7·h`. By bisection;
/// `≥ 0.495·h` for every gap.
pub(crate) fn thin_wall_radius(h: f64, g: f64) -> f64 {
    let reach = |r: f64| {
        let p = (r * r + 0.25 * g * g).sqrt() - 0.5 * g;
        (r * r + p * p).sqrt()
    };
    let limit = 0.7 * h;
    let (mut lo, mut hi) = (0.0, h);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if reach(mid) <= limit {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Uniform number in `[lo, hi)`.
#[inline]
pub(crate) fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * unit_f64(rng)
}
