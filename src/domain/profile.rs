//! Extruded planar profiles: the common geometry of the prism, cylinder, dogbone and notched
//! prism. A profile is a region of a plane (coordinates `(s, t)`, mm) bounded by a loop of line
//! segments and circular arcs; the specimen is that region swept over `[0, L]` along the third
//! axis. Inside tests and clearances are closed-form; closest points go through the boundary
//! pieces. Trigonometry goes through the pure-Rust `libm` for bit-identical nodes everywhere.

use super::surface::{uniform, Curve, Edge, Face, Features};
use crate::math::Vec3;
use libm::{atan2, cos, sin};
use std::f64::consts::PI;

pub(crate) type P2 = [f64; 2];

/// One boundary piece of a profile.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Piece {
    /// Segment from `a` to `b`.
    Seg { a: P2, b: P2 },
    /// Arc of centre `c`, radius `r`, from angle `t0` over `sweep` (signed, rad).
    Arc { c: P2, r: f64, t0: f64, sweep: f64 },
}

impl Piece {
    pub(crate) fn length(&self) -> f64 {
        match *self {
            // hypot: no underflow of the squares for tiny profiles (a 1e-200 mm prism).
            Piece::Seg { a, b } => (b[0] - a[0]).hypot(b[1] - a[1]),
            Piece::Arc { r, sweep, .. } => r * sweep.abs(),
        }
    }

    fn point(&self, f: f64) -> P2 {
        match *self {
            Piece::Seg { a, b } => [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f],
            Piece::Arc { c, r, t0, sweep } => {
                let th = t0 + sweep * f;
                [c[0] + r * cos(th), c[1] + r * sin(th)]
            }
        }
    }

    pub(crate) fn start(&self) -> P2 {
        self.point(0.0)
    }

    /// Unit tangent (direction of travel) at fraction `f`.
    fn tangent(&self, f: f64) -> P2 {
        match *self {
            Piece::Seg { a, b } => {
                let l = self.length();
                [(b[0] - a[0]) / l, (b[1] - a[1]) / l]
            }
            Piece::Arc { t0, sweep, .. } => {
                let th = t0 + sweep * f;
                let s = sweep.signum();
                [-sin(th) * s, cos(th) * s]
            }
        }
    }

    /// The piece at sweep position `e` as a curve in space.
    fn curve(&self, ext: &Extrusion, e: f64) -> Curve {
        match *self {
            Piece::Seg { a, b } => Curve::Line {
                a: ext.to3(a, e),
                b: ext.to3(b, e),
            },
            Piece::Arc { c, r, t0, sweep } => Curve::Arc {
                c: ext.to3(c, e),
                u: ext.dir3(1.0, 0.0),
                v: ext.dir3(0.0, 1.0),
                r,
                t0,
                sweep,
            },
        }
    }

    fn closest(&self, p: P2) -> P2 {
        match *self {
            Piece::Seg { a, b } => {
                let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                let l2 = dx * dx + dy * dy;
                let f = if l2 > 0.0 {
                    (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                [a[0] + dx * f, a[1] + dy * f]
            }
            Piece::Arc { c, r, t0, sweep } => {
                let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
                if dx == 0.0 && dy == 0.0 {
                    return self.point(0.0);
                }
                let phi = atan2(dy, dx);
                let rel = if sweep >= 0.0 { phi - t0 } else { t0 - phi };
                let rel = rel.rem_euclid(2.0 * PI);
                if rel <= sweep.abs() {
                    let n = (dx * dx + dy * dy).sqrt();
                    [c[0] + r * dx / n, c[1] + r * dy / n]
                } else {
                    let (s, e) = (self.point(0.0), self.point(1.0));
                    if d2(s, p) <= d2(e, p) {
                        s
                    } else {
                        e
                    }
                }
            }
        }
    }
}

fn d2(a: P2, b: P2) -> f64 {
    let (x, y) = (a[0] - b[0], a[1] - b[1]);
    x * x + y * y
}

/// Distance from `p` to the segment `a`–`b`.
fn dist_seg(p: P2, a: P2, b: P2) -> f64 {
    d2(Piece::Seg { a, b }.closest(p), p).sqrt()
}

/// A cut-out: all points within `r` of the segment `a`–`b` (a capsule) are removed.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Capsule {
    pub a: P2,
    pub b: P2,
    pub r: f64,
}

/// The region of a profile, for closed-form inside tests and clearances.
#[derive(Clone, Debug)]
pub(crate) enum Region {
    /// `[0, a] × [0, b]` minus capsules.
    Rect { a: f64, b: f64, cuts: Vec<Capsule> },
    /// Disc of radius `r` centred at the origin.
    Disc { r: f64 },
}

impl Region {
    /// Distance to the complement for inside points, ≤ 0 outside.
    fn clearance(&self, p: P2) -> f64 {
        match self {
            Region::Rect { a, b, cuts } => {
                let mut c = p[0].min(a - p[0]).min(p[1]).min(b - p[1]);
                for k in cuts {
                    c = c.min(dist_seg(p, k.a, k.b) - k.r);
                }
                c
            }
            Region::Disc { r } => r - (p[0] * p[0] + p[1] * p[1]).sqrt(),
        }
    }

    fn bbox(&self) -> (P2, P2) {
        match self {
            Region::Rect { a, b, .. } => ([0.0, 0.0], [*a, *b]),
            Region::Disc { r } => ([-r, -r], [*r, *r]),
        }
    }
}

/// Which 3D axis the profile is swept along; the profile coordinates `(s, t)` are the other two
/// in cyclic-free order: along z, `(s, t) = (x, y)`; along y, `(s, t) = (x, z)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Axis {
    Y,
    Z,
}

/// A profile swept over `[0, length]`.
#[derive(Clone, Debug)]
pub(crate) struct Extrusion {
    pub region: Region,
    /// Boundary loop.
    pub pieces: Vec<Piece>,
    /// Does piece `i` start at a vertex (a sharp corner of the profile, where the tangent
    /// jumps)? Tangent junctions (an arc running into a segment) are not vertices.
    pub vertex: Vec<bool>,
    /// Profile area, mm².
    pub area: f64,
    pub axis: Axis,
    pub length: f64,
}

impl Extrusion {
    /// Builds an extrusion; drops zero-length pieces and marks the sharp junctions.
    pub(crate) fn new(
        region: Region,
        pieces: Vec<Piece>,
        area: f64,
        axis: Axis,
        length: f64,
    ) -> Self {
        let pieces: Vec<Piece> = pieces.into_iter().filter(|p| p.length() > 0.0).collect();
        let n = pieces.len();
        let vertex = (0..n)
            .map(|i| {
                let a = pieces[(i + n - 1) % n].tangent(1.0);
                let b = pieces[i].tangent(0.0);
                (a[0] * b[1] - a[1] * b[0]).abs() > 1e-9 || a[0] * b[0] + a[1] * b[1] < 0.0
            })
            .collect();
        Self {
            region,
            pieces,
            vertex,
            area,
            axis,
            length,
        }
    }

    /// Refuses a degenerate extrusion (no piece of non-zero length, or a
    /// zero or non-finite area or length) before its surface is sampled.
    pub(crate) fn check_profile(&self, name: &str) -> crate::error::Result<()> {
        let ok = !self.pieces.is_empty()
            && self.area.is_finite()
            && self.area > 0.0
            && self.length.is_finite()
            && self.length > 0.0;
        if ok {
            Ok(())
        } else {
            Err(crate::error::Error::Geometry(format!(
                "the {name} is degenerate: its profile has {} pieces of non-zero length, area \
                 {:e} mm² and length {:e} mm (sizes are in mm)",
                self.pieces.len(),
                self.area,
                self.length
            )))
        }
    }

    fn to3(&self, q: P2, e: f64) -> Vec3 {
        match self.axis {
            Axis::Z => Vec3::new(q[0], q[1], e),
            Axis::Y => Vec3::new(q[0], e, q[1]),
        }
    }

    fn from3(&self, p: &Vec3) -> (P2, f64) {
        match self.axis {
            Axis::Z => ([p.x, p.y], p.z),
            Axis::Y => ([p.x, p.z], p.y),
        }
    }

    fn dir3(&self, s: f64, t: f64) -> Vec3 {
        self.to3([s, t], 0.0)
    }

    pub(crate) fn volume(&self) -> f64 {
        self.area * self.length
    }

    pub(crate) fn surface_area(&self) -> f64 {
        let perimeter: f64 = self.pieces.iter().map(|p| p.length()).sum();
        2.0 * self.area + perimeter * self.length
    }

    pub(crate) fn aabb(&self) -> (Vec3, Vec3) {
        let (lo, hi) = self.region.bbox();
        (self.to3(lo, 0.0), self.to3(hi, self.length))
    }

    pub(crate) fn clearance(&self, p: &Vec3) -> f64 {
        let (q, e) = self.from3(p);
        self.region.clearance(q).min(e).min(self.length - e)
    }

    pub(crate) fn contains(&self, p: &Vec3) -> bool {
        self.clearance(p) >= 0.0
    }

    pub(crate) fn closest_surface_point(&self, p: &Vec3) -> Vec3 {
        let (q, e) = self.from3(p);
        let ec = e.clamp(0.0, self.length);
        let mut best = Vec3::zeros();
        let mut best_d = f64::INFINITY;
        let mut consider = |c: Vec3| {
            let d = (c - p).norm_squared();
            if d < best_d {
                best_d = d;
                best = c;
            }
        };
        for piece in &self.pieces {
            consider(self.to3(piece.closest(q), ec));
        }
        if self.region.clearance(q) >= 0.0 {
            consider(self.to3(q, 0.0));
            consider(self.to3(q, self.length));
        }
        best
    }

    /// Which chains are thin, and the rows of their structured sampling at spacing `h` (mm);
    /// `None` when no chain is thin (or the profile has no vertex to anchor rows at).
    ///
    /// A chain is thin when one of its pieces comes closer than `h` to a piece that is not its
    /// neighbour in the loop across a gap outside the profile (the two walls of a notch
    /// narrower than `h`; a thin plate is not a notch). Dart throwing cannot sample such walls
    /// so that the Delaunay of the nodes respects them; matched rows can: the sweep `[0, L]` is
    /// cut into `m = ⌈L / (s·√3/2)⌉` rows (s the longest wall interval), and every row carries
    /// the same profile points
    /// (even rows at fractions `k/n` of each piece, odd rows at `(k + ½)/n`), so a chain
    /// symmetric about its middle (a notch) has mirror-image nodes on its two walls. The wall
    /// spacing `h_w ≤ h` is [`wall_spacing`] of the narrowest gap.
    fn thin_rows(&self, chains: &[Vec<usize>], anchored: bool, h: f64) -> Option<ThinRows> {
        let n = self.pieces.len();
        if !anchored || n < 3 {
            return None;
        }
        let gap: Vec<f64> = chains
            .iter()
            .map(|chain| {
                chain
                    .iter()
                    .map(|&i| self.piece_gap(i, h))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        let narrowest = gap.iter().copied().fold(f64::INFINITY, f64::min);
        if !narrowest.is_finite() {
            return None;
        }
        let hw = wall_spacing(h, narrowest);
        let thin: Vec<bool> = gap.iter().map(|g| g.is_finite()).collect();
        // Rows no farther apart than the height of the equilateral triangle on the longest
        // wall interval s: the wall triangles (base s, height H ∈ [0.43 s, 0.87 s]) then have
        // circumradii between 0.505 s and s/√3.
        let mut s_max: f64 = 0.0;
        for (c, chain) in chains.iter().enumerate() {
            if thin[c] {
                for &i in chain {
                    if let Piece::Seg { .. } = self.pieces[i] {
                        let len = self.pieces[i].length();
                        s_max = s_max.max(len / ThinRows::intervals(&self.pieces[i], hw) as f64);
                    }
                }
            }
        }
        if s_max <= 0.0 {
            s_max = hw;
        }
        let rows = ((self.length / (0.75f64.sqrt() * s_max) - 1e-9).ceil() as usize).max(1);
        Some(ThinRows {
            thin,
            rows,
            spacing: hw,
            surface_spacing: h,
        })
    }

    /// The narrowest gap (mm) of a thin chain at spacing `h` (see [`Extrusion::thin_rows`]).
    pub(crate) fn thinnest_gap(&self, h: f64) -> Option<f64> {
        if self.pieces.len() < 3 {
            return None;
        }
        let g = (0..self.pieces.len())
            .map(|i| self.piece_gap(i, h))
            .fold(f64::INFINITY, f64::min);
        g.is_finite().then_some(g)
    }

    /// The narrowest gap (mm) narrower than `h` between piece `i` and a piece that is not its
    /// neighbour, across a gap outside the profile; infinite when there is none. The gap must
    /// be outside the profile, not a boundary the two pieces meet at (a shallow notch's wall
    /// and the face beside it).
    fn piece_gap(&self, i: usize, h: f64) -> f64 {
        let n = self.pieces.len();
        let adjacent = |j: usize| i == j || (i + 1) % n == j || (j + 1) % n == i;
        let mut g = f64::INFINITY;
        let middle = self.pieces[i].point(0.5);
        for j in (0..n).filter(|&j| !adjacent(j)) {
            let (d, mid) = self.piece_distance(i, j);
            // The piece must face the gap along its middle, not only at an end: the face
            // beside a notch's mouth comes within b of the far wall at the mouth corner only.
            let facing = d2(middle, self.pieces[j].closest(middle)).sqrt() < h;
            if d < h && facing && self.region.clearance(mid) < -0.25 * d {
                g = g.min(d);
            }
        }
        g
    }

    /// Smallest distance (mm) between pieces `i` and `j`, from 65 points on each, and the
    /// midpoint of the closest pair (outside the profile for the walls of a notch).
    fn piece_distance(&self, i: usize, j: usize) -> (f64, P2) {
        let (a, b) = (&self.pieces[i], &self.pieces[j]);
        let mut best = (f64::INFINITY, [0.0, 0.0]);
        for k in 0..=64 {
            let f = k as f64 / 64.0;
            let (p, q) = (a.point(f), b.point(f));
            for (x, y) in [(p, b.closest(p)), (q, a.closest(q))] {
                let d = d2(x, y);
                if d < best.0 {
                    best = (d, [0.5 * (x[0] + y[0]), 0.5 * (x[1] + y[1])]);
                }
            }
        }
        (best.0.sqrt(), best.1)
    }

    /// The swept solid as a closed triangle mesh (vertices in mm, triangles outward oriented):
    /// every arc replaced by `ceil(n·|sweep|/π)` equal chords (`n ≥ 1` chords per half turn),
    /// the sides split into two triangles per profile edge, the caps triangulated by ear
    /// clipping of the profile polygon.
    pub(crate) fn triangle_mesh(&self, n: usize) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let n = n.max(1) as f64;
        let mut prof: Vec<P2> = Vec::new();
        for p in &self.pieces {
            match *p {
                Piece::Seg { .. } => prof.push(p.start()),
                Piece::Arc { sweep, .. } => {
                    let k = ((n * sweep.abs() / PI - 1e-9).ceil() as usize).max(1);
                    prof.extend((0..k).map(|i| p.point(i as f64 / k as f64)));
                }
            }
        }
        // Counter-clockwise in (s, t).
        let area2: f64 = (0..prof.len())
            .map(|i| {
                let (a, b) = (prof[i], prof[(i + 1) % prof.len()]);
                a[0] * b[1] - a[1] * b[0]
            })
            .sum();
        if area2 < 0.0 {
            prof.reverse();
        }
        let np = prof.len();
        let mut v: Vec<Vec3> = Vec::with_capacity(2 * np);
        for &e in &[0.0, self.length] {
            v.extend(prof.iter().map(|&q| self.to3(q, e)));
        }
        let top = np as u32;
        let mut t: Vec<[u32; 3]> = Vec::with_capacity(4 * np);
        for i in 0..np {
            let (a, b) = (i as u32, ((i + 1) % np) as u32);
            t.push([a, b, top + b]);
            t.push([a, top + b, top + a]);
        }
        for [a, b, c] in ear_clip(&prof) {
            t.push([top + a, top + b, top + c]);
            t.push([a, c, b]);
        }
        // The sweep along y mirrors the (s, t, e) frame: flip to keep the normals outward.
        if self.axis == Axis::Y {
            for tri in &mut t {
                tri.swap(1, 2);
            }
        }
        (v, t)
    }

    /// Corners, edges and faces of the swept surface at node spacing `h` (mm).
    #[allow(clippy::needless_range_loop)] // several arrays share the piece index
    pub(crate) fn features(&self, h: f64) -> Features<'_> {
        let n = self.pieces.len();
        let l = self.length;
        let mut f = Features::default();
        if n == 0 {
            // A degenerate profile (every piece of zero length) has no features; the domains
            // refuse it before sampling ([`Extrusion::check_profile`]).
            return f;
        }
        // Corners: profile vertices at both ends; corner index of vertex i at end k = 2·vi + k.
        let mut vid = vec![usize::MAX; n];
        for i in 0..n {
            if self.vertex[i] {
                vid[i] = f.corners.len() / 2;
                let q = self.pieces[i].start();
                f.corners.push(self.to3(q, 0.0));
                f.corners.push(self.to3(q, l));
            }
        }
        let corner = |i: usize, k: usize| -> Option<usize> {
            let v = vid[i % n];
            (v != usize::MAX).then(|| 2 * v + k)
        };
        // Edges along the sweep at every vertex.
        let mut sweep_edge = vec![usize::MAX; n];
        for i in 0..n {
            if let (Some(a), Some(b)) = (corner(i, 0), corner(i, 1)) {
                sweep_edge[i] = f.edges.len();
                f.edges.push(Edge {
                    curve: Curve::Line {
                        a: f.corners[a],
                        b: f.corners[b],
                    },
                    ends: Some((a, b)),
                    nodes: None,
                });
            }
        }
        // Chains of pieces between vertices (the whole loop when there is none).
        let first = (0..n).find(|&i| self.vertex[i]);
        let mut chains: Vec<Vec<usize>> = Vec::new();
        match first {
            None => chains.push((0..n).collect()),
            Some(s0) => {
                for k in 0..n {
                    let i = (s0 + k) % n;
                    if self.vertex[i] {
                        chains.push(Vec::new());
                    }
                    if let Some(c) = chains.last_mut() {
                        c.push(i);
                    }
                }
            }
        }
        // Cap edges: each chain at both ends of the sweep.
        let mut cap_edge = vec![[0usize; 2]; n];
        for chain in &chains {
            for (k, &e) in [0.0, l].iter().enumerate() {
                let parts: Vec<Curve> = chain
                    .iter()
                    .map(|&i| self.pieces[i].curve(self, e))
                    .collect();
                let curve = if parts.len() == 1 {
                    parts.into_iter().next().unwrap_or(Curve::Line {
                        a: Vec3::zeros(),
                        b: Vec3::zeros(),
                    })
                } else {
                    Curve::chain(parts)
                };
                let last = chain[chain.len() - 1];
                let ends = match (corner(chain[0], k), corner(last + 1, k)) {
                    (Some(a), Some(b)) => Some((a, b)),
                    _ => None,
                };
                for &i in chain {
                    cap_edge[i][k] = f.edges.len();
                }
                f.edges.push(Edge {
                    curve,
                    ends,
                    nodes: None,
                });
            }
        }
        // Thin chains (a notch): matched rows instead of darts, see `thin_rows`.
        let rows = self.thin_rows(&chains, first.is_some(), h);
        let mut fixed: Vec<Option<Vec<Vec3>>> = vec![None; n];
        if let Some(rows) = &rows {
            let m = rows.rows;
            for (c, chain) in chains.iter().enumerate() {
                if !rows.thin[c] {
                    continue;
                }
                let (even, odd) = rows.profile_points(self, chain);
                for (k, &e) in [0.0, l].iter().enumerate() {
                    // Row 0 is even; row m (the far cap) has the parity of m.
                    let row = if k == 1 && m % 2 == 1 { &odd } else { &even };
                    let pts: Vec<Vec3> = row.iter().flatten().map(|&q| self.to3(q, e)).collect();
                    f.edges[cap_edge[chain[0]][k]].nodes = Some(pts);
                }
                let last = chain[chain.len() - 1];
                for v in [chain[0], (last + 1) % n] {
                    let se = sweep_edge[v];
                    if se != usize::MAX && f.edges[se].nodes.is_none() {
                        let q = self.pieces[v].start();
                        let pts = (1..m)
                            .map(|j| self.to3(q, l * j as f64 / m as f64))
                            .collect();
                        f.edges[se].nodes = Some(pts);
                    }
                }
                for (p, &i) in chain.iter().enumerate() {
                    let mut pts = Vec::new();
                    for j in 1..m {
                        let e = l * j as f64 / m as f64;
                        let row = if j % 2 == 0 { &even[p] } else { &odd[p] };
                        pts.extend(row.iter().map(|&q| self.to3(q, e)));
                    }
                    fixed[i] = Some(pts);
                }
            }
        }
        // Side faces, one per piece; faces meeting at a tangent junction are neighbours.
        for (i, piece) in self.pieces.iter().enumerate() {
            let mut edges = vec![cap_edge[i][0], cap_edge[i][1]];
            let mut neighbours = Vec::new();
            for (j, s) in [(i, sweep_edge[i]), ((i + 1) % n, sweep_edge[(i + 1) % n])] {
                if s != usize::MAX {
                    edges.push(s);
                } else if n > 1 {
                    // Smooth junction at the start of piece j: neighbour j−1 or j.
                    neighbours.push(if j == i { (i + n - 1) % n } else { j });
                }
            }
            let piece = *piece;
            f.faces.push(Face {
                area: piece.length() * l,
                edges,
                neighbours,
                sample: Box::new(move |rng| {
                    let fr = uniform(rng, 0.0, 1.0);
                    let e = uniform(rng, 0.0, l);
                    Some(self.to3(piece.point(fr), e))
                }),
                fixed: fixed[i].take(),
                mirror: None,
            });
        }
        // Caps.
        let (lo, hi) = self.region.bbox();
        for (k, &e) in [0.0, l].iter().enumerate() {
            let mut edges: Vec<usize> = cap_edge.iter().map(|c| c[k]).collect();
            edges.sort_unstable();
            edges.dedup();
            f.faces.push(Face {
                area: self.area,
                edges,
                neighbours: Vec::new(),
                sample: Box::new(move |rng| {
                    let q = [uniform(rng, lo[0], hi[0]), uniform(rng, lo[1], hi[1])];
                    (self.region.clearance(q) > 0.0).then(|| self.to3(q, e))
                }),
                fixed: None,
                mirror: None,
            });
        }
        f
    }
}

/// Ear clipping of a simple counter-clockwise polygon: `n − 2` counter-clockwise triangles
/// (indices into `poly`). Collinear vertices are clipped last.
fn ear_clip(poly: &[P2]) -> Vec<[u32; 3]> {
    let cross = |a: P2, b: P2, c: P2| (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    let mut idx: Vec<usize> = (0..poly.len()).collect();
    let mut out = Vec::with_capacity(poly.len().saturating_sub(2));
    while idx.len() > 3 {
        let m = idx.len();
        let mut clipped = false;
        for strict in [true, false] {
            for k in 0..m {
                let (ia, ib, ic) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
                let (a, b, c) = (poly[ia], poly[ib], poly[ic]);
                let turn = cross(a, b, c);
                if turn < 0.0 || (strict && turn == 0.0) {
                    continue;
                }
                // No other vertex inside or on the ear.
                let blocked = idx.iter().any(|&j| {
                    if j == ia || j == ib || j == ic {
                        return false;
                    }
                    let p = poly[j];
                    cross(a, b, p) >= 0.0 && cross(b, c, p) >= 0.0 && cross(c, a, p) >= 0.0
                });
                if blocked {
                    continue;
                }
                if turn > 0.0 {
                    out.push([ia as u32, ib as u32, ic as u32]);
                }
                idx.remove(k);
                clipped = true;
                break;
            }
            if clipped {
                break;
            }
        }
        if !clipped {
            break; // not a simple polygon; the profiles of the built-in shapes always are
        }
    }
    if idx.len() == 3 {
        let (a, b, c) = (poly[idx[0]], poly[idx[1]], poly[idx[2]]);
        if cross(a, b, c) > 0.0 {
            out.push([idx[0] as u32, idx[1] as u32, idx[2] as u32]);
        }
    }
    out
}

/// Wall spacing (mm) of thin walls a gap `g` apart, for surface spacing `h` (both mm).
///
/// Particles keep their centres at least `d0/2 + 0.55·d0 = 0.7·h` (default `h = 1.5·d0`) from
/// every surface node (placement, §2.5). A wall triangle of circumradius `R` is a Delaunay
/// face when some sphere through it is empty; with mirror-image walls the sphere through the
/// triangle and its mirror image is centred in the gap, radius `√(R² + g²/4)`, and reaches
/// `p = √(R² + g²/4) − g/2` into the material. Its deepest point is `√(R² + p²)` from the
/// triangle's vertices; keeping that below `0.7·h` keeps particle centres out of the sphere
/// in the equilateral case. With `R = h_w/√3` (the rows are near-equilateral) this gives the
/// largest `h_w ≤ h`, found by bisection; it lies in `[0.85·h, h]` for every gap.
pub(crate) fn wall_spacing(h: f64, g: f64) -> f64 {
    h.min(3f64.sqrt() * super::surface::thin_wall_radius(h, g))
}

/// The structured rows of the thin chains of an extrusion ([`Extrusion::thin_rows`]).
struct ThinRows {
    /// Per chain: is it thin?
    thin: Vec<bool>,
    /// Number of row intervals along the sweep.
    rows: usize,
    /// Spacing along the thin walls, mm ([`wall_spacing`]).
    spacing: f64,
    /// The surface spacing h, mm.
    surface_spacing: f64,
}

impl ThinRows {
    /// Number of intervals of piece `p` at spacing `h`: `round(len/h)`; an arc gets at least
    /// one per quarter turn when a quarter-turn chord `r√2` is at least `h/3` (a round notch
    /// tip of diameter b: nodes at 0°, 90°, 180° in even rows and 45°, 135° in odd rows), and
    /// one per half turn otherwise (a narrow tip: its two junctions in even rows, the apex in
    /// odd rows), so that no two tip nodes come closer than `h/3` where the notch allows it.
    fn intervals(p: &Piece, h: f64) -> usize {
        // ceil(len/h) (intervals no longer than h), but never an interval shorter than 0.78·h:
        // the first odd-row point of a chain lies half an interval from the chain's vertex,
        // and half an interval must stay ≥ d0/2 = h_s/3 for the surface spacing
        // h_s ≤ h/0.857 (wall_spacing). Only a wall shorter than 1.56·h gets a longer one.
        let len = p.length();
        let mut n = ((len / h - 1e-9).ceil() as usize).max(1);
        while n > 1 && len / (n as f64) < 0.78 * h {
            n -= 1;
        }
        match *p {
            Piece::Seg { .. } => n,
            Piece::Arc { r, sweep, .. } => {
                let turn = if r * 2f64.sqrt() >= h / 3.0 {
                    0.5 * PI
                } else {
                    PI
                };
                n.max((sweep.abs() / turn - 1e-9).ceil() as usize)
            }
        }
    }

    /// The even-row and odd-row profile points of each piece of `chain` (the chain's start
    /// vertex excluded: it lies on a sweep edge).
    #[allow(clippy::type_complexity)]
    fn profile_points(&self, ext: &Extrusion, chain: &[usize]) -> (Vec<Vec<P2>>, Vec<Vec<P2>>) {
        let mut even = Vec::with_capacity(chain.len());
        let mut odd = Vec::with_capacity(chain.len());
        let last = chain.len() - 1;
        for (p, &i) in chain.iter().enumerate() {
            let piece = &ext.pieces[i];
            let n = Self::intervals(piece, self.spacing);
            let k0 = usize::from(p == 0);
            even.push((k0..n).map(|k| piece.point(k as f64 / n as f64)).collect());
            // An odd-row point half an interval from the chain's end vertex (on its sweep
            // edge, which carries every row) is dropped when that is closer than d0/2 = h/3:
            // a wall shorter than 1.56·h_w.
            let half = 0.5 * piece.length() / n as f64;
            let near_end = half < self.surface_spacing / 3.0;
            odd.push(
                (0..n)
                    .filter(|&k| !(near_end && ((p == 0 && k == 0) || (p == last && k == n - 1))))
                    .map(|k| piece.point((k as f64 + 0.5) / n as f64))
                    .collect(),
            );
        }
        (even, odd)
    }
}

/// Largest distance (mm) of the chords of a thin chain's arcs from the arc (the sagitta
/// `r(1 − cos(θ/2))` of an interval of θ = sweep/n), for spacing `h`; 0 without arcs. Tets built
/// on the structured rows leave the arc by at most this much.
pub(crate) fn thin_arc_sagitta(r: f64, sweep: f64, h_wall: f64) -> f64 {
    let p = Piece::Arc {
        c: [0.0, 0.0],
        r,
        t0: 0.0,
        sweep,
    };
    let n = ThinRows::intervals(&p, h_wall) as f64;
    r * (1.0 - cos(0.5 * sweep.abs() / n))
}

/// Implements [`super::Domain`] for a shape holding an `ext: Extrusion` field.
macro_rules! extrusion_domain {
    ($t:ty, $name:expr) => {
        impl $t {
            /// The specimen as a closed, outward-oriented triangle mesh (vertices in mm,
            /// triangles as vertex indices), every arc replaced by `ceil(n·sweep/π)` equal
            /// chords (`n ≥ 1` per half turn): for writing it as STL
            /// ([`crate::domain::write_stl_ascii`]) or meshing it as a
            /// [`crate::domain::MeshDomain`].
            pub fn triangle_mesh(&self, n: usize) -> (Vec<$crate::math::Vec3>, Vec<[u32; 3]>) {
                self.ext.triangle_mesh(n)
            }
        }

        impl $crate::domain::Domain for $t {
            fn name(&self) -> &str {
                $name
            }
            fn volume(&self) -> f64 {
                self.ext.volume()
            }
            fn surface_area(&self) -> f64 {
                self.ext.surface_area()
            }
            fn aabb(&self) -> ($crate::math::Vec3, $crate::math::Vec3) {
                self.ext.aabb()
            }
            fn contains(&self, p: &$crate::math::Vec3) -> bool {
                self.ext.contains(p)
            }
            fn clearance(&self, p: &$crate::math::Vec3) -> f64 {
                self.ext.clearance(p)
            }
            fn closest_surface_point(&self, p: &$crate::math::Vec3) -> $crate::math::Vec3 {
                self.ext.closest_surface_point(p)
            }
            fn thinnest_gap(&self, spacing: f64) -> Option<f64> {
                self.ext.thinnest_gap(spacing)
            }
            fn surface_nodes(
                &self,
                spacing: f64,
                rng: &mut rand::rngs::ChaCha8Rng,
            ) -> $crate::error::Result<Vec<$crate::math::Vec3>> {
                self.ext.check_profile($name)?;
                $crate::domain::surface::check_spacing(spacing, self.ext.surface_area())?;
                Ok($crate::domain::surface::sample(
                    &self.ext.features(spacing),
                    spacing,
                    rng,
                ))
            }
        }
    };
}
pub(crate) use extrusion_domain;
