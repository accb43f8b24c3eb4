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
            Piece::Seg { a, b } => d2(a, b).sqrt(),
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

    /// Corners, edges and faces of the swept surface.
    #[allow(clippy::needless_range_loop)] // several arrays share the piece index
    pub(crate) fn features(&self) -> Features<'_> {
        let n = self.pieces.len();
        let l = self.length;
        let mut f = Features::default();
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
                f.edges.push(Edge { curve, ends });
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
            });
        }
        f
    }
}

/// Implements [`super::Domain`] for a shape holding an `ext: Extrusion` field.
macro_rules! extrusion_domain {
    ($t:ty, $name:expr) => {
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
            fn surface_nodes(
                &self,
                spacing: f64,
                rng: &mut rand::rngs::ChaCha8Rng,
            ) -> $crate::error::Result<Vec<$crate::math::Vec3>> {
                $crate::domain::surface::check_spacing(spacing, self.ext.surface_area())?;
                Ok($crate::domain::surface::sample(
                    &self.ext.features(),
                    spacing,
                    rng,
                ))
            }
        }
    };
}
pub(crate) use extrusion_domain;
