//! Tetrahedralization of non-convex regions (dogbone, notched prism, meshes) without a
//! constrained-Delaunay library: the conforming route of docs/meshing.md (formulation §3.1).
//!
//! 1. Delaunay of all nodes ([`Delaunay`]).
//! 2. Delete every tet whose centroid lies outside the region.
//! 3. Sample every remaining tet edge and face (spacing [`RecoveryOptions::sample_spacing`]); a
//!    sample outside the region by more than [`RecoveryOptions::tolerance`] (the chord sagitta
//!    `h²/8R` that straight chords between surface nodes necessarily have on a curved surface,
//!    see [`sagitta`]; 0 for planar faces) is a violation.
//! 4. Insert a surface node at the projection onto the surface of each element's worst sample
//!    (incrementally), and repeat from 2 until nothing is violated.
//!
//! The region is described by the small [`Region`] trait (inside test + closest surface point),
//! which the domain layer implements for its specimens.

use std::collections::HashMap;

use super::delaunay::{remove_flat_tets, Delaunay, FlatRemoval};
use crate::error::{check_non_negative, check_positive, Error, Result};
use crate::math::Vec3;

/// A solid region of space (mm), as far as tetrahedralization needs it.
pub trait Region {
    /// Whether `p` lies inside the region (points on the surface may answer either way).
    fn contains(&self, p: &Vec3) -> bool;
    /// The point of the region's surface closest to `p` (for `p` inside or outside), mm.
    fn closest_surface_point(&self, p: &Vec3) -> Vec3;
    /// Excursion outside the region allowed at `p` on top of [`RecoveryOptions::tolerance`],
    /// mm (default 0): where a curved part of the surface is meshed by chords on purpose (a
    /// notch tip sampled at quarter turns), the chords' sagitta there.
    fn allowance(&self, _p: &Vec3) -> f64 {
        0.0
    }
    /// A lower bound of the distance from `p` to the region's surface when `p` is inside
    /// (≤ 0 outside), mm: `Some(c)` with `c > r` promises that the ball of radius `r` about `p`
    /// is inside. [`tetrahedralize_region`] then skips the edges, faces and tets it proves
    /// inside from their vertices' clearances (the result is the same; only the work is
    /// less). Default `None`: every element is checked by its samples.
    fn clearance(&self, _p: &Vec3) -> Option<f64> {
        None
    }
}

/// Whether every point of the convex hull of the vertices `vs` is inside the region, proved
/// from the clearance of one vertex: a vertex whose clearance exceeds its distance to every other
/// vertex (plus `margin`) holds the whole element in its inside ball.
fn proved_inside(pts: &[Vec3], clr: &[f64], vs: &[u32], margin: f64) -> bool {
    vs.iter().any(|&v| {
        let c = clr[v as usize];
        c > margin && {
            let pv = &pts[v as usize];
            let rho = vs
                .iter()
                .map(|&w| (pts[w as usize] - pv).norm())
                .fold(0.0, f64::max);
            c > rho + margin
        }
    })
}

/// Chord sagitta `h² / (8 R)` (mm): how far the midpoint of a straight chord of length `h` lies
/// from a circle of radius `R` (both mm). The natural [`RecoveryOptions::tolerance`] for a curved
/// surface sampled at spacing `h`.
pub fn sagitta(h: f64, r: f64) -> f64 {
    h * h / (8.0 * r)
}

/// Options of [`tetrahedralize_region`].
#[derive(Debug, Clone, PartialEq)]
pub struct RecoveryOptions {
    /// Allowed excursion of a tet edge or face outside the region, mm (≥ 0; use [`sagitta`] for
    /// curved surfaces, 0 for planar ones). A floor of 10⁻⁹ × the diagonal of the points'
    /// bounding box absorbs round-off.
    pub tolerance: f64,
    /// Largest spacing between sample points along edges and across faces, mm (> 0). Must be
    /// smaller than the thinnest feature to resolve (e.g. a notch width).
    pub sample_spacing: f64,
    /// New nodes of one round closer than this to one another are merged (only the deepest
    /// violation's node is kept), mm (≥ 0).
    pub merge_distance: f64,
    /// No node is inserted closer than this to an existing node, mm (≥ 0): recovery must not
    /// create the short edges that set the stable explicit step (issue 13). A violation that
    /// could only be fixed closer is an error that names the place. New nodes of one round
    /// closer than this to one another are merged as with `merge_distance`.
    pub min_node_distance: f64,
    /// Maximum number of insert-and-check rounds.
    pub max_rounds: usize,
    /// Maximum number of surface nodes added in total.
    pub max_added: usize,
    /// Flat tets (`V < flat_tolerance · ℓ³`) touching the boundary of the kept set are removed
    /// every round with [`remove_flat_tets`] (`allow_pinch = true`) before the check
    /// (dimensionless; 0 disables).
    pub flat_tolerance: f64,
}

impl RecoveryOptions {
    /// Options with the given sampling spacing and tolerance (mm); merge distance
    /// `sample_spacing / 2`, at most 50 rounds and 10⁶ added nodes.
    pub fn new(sample_spacing: f64, tolerance: f64) -> Self {
        RecoveryOptions {
            tolerance,
            sample_spacing,
            merge_distance: 0.5 * sample_spacing,
            min_node_distance: 0.0,
            max_rounds: 50,
            max_added: 1_000_000,
            flat_tolerance: 1e-12,
        }
    }

    fn validate(&self) -> Result<()> {
        check_non_negative("tolerance", self.tolerance)?;
        check_positive("sample_spacing", self.sample_spacing)?;
        check_non_negative("merge_distance", self.merge_distance)?;
        check_non_negative("min_node_distance", self.min_node_distance)?;
        check_non_negative("flat_tolerance", self.flat_tolerance)?;
        if self.max_rounds == 0 {
            return Err(Error::param("max_rounds", 0, "must be >= 1"));
        }
        Ok(())
    }
}

/// What [`tetrahedralize_region`] did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecoveryReport {
    /// Surface nodes added (appended after the input points).
    pub added_nodes: usize,
    /// Check rounds performed: 1 when the first Delaunay was already clean; otherwise the
    /// insertion rounds (each checking only what changed) plus a final full verification pass.
    pub rounds: usize,
    /// Tets of the final Delaunay triangulation deleted because their centroid is outside
    /// (flat tets peeled are counted in `flat_removed`).
    pub removed_outside: usize,
    /// Violating edges and faces found per round (the last entry, the full pass, is 0).
    pub violations_per_round: Vec<usize>,
    /// Largest excursion outside the region of any sample of the final tets, mm
    /// (≤ the tolerance).
    pub max_excursion: f64,
    /// Flat tets peeled off the result's boundary (round-off slivers, see [`remove_flat_tets`]).
    pub flat_removed: usize,
    /// Flat tets left because peeling them would pinch the boundary.
    pub flat_remaining: usize,
}

/// Samples of segment `a → b` (interior points, spacing ≤ `s`).
fn edge_samples(a: &Vec3, b: &Vec3, s: f64, out: &mut Vec<Vec3>) {
    let n = ((b - a).norm() / s).ceil().max(1.0) as usize;
    for k in 1..n {
        out.push(a + (b - a) * (k as f64 / n as f64));
    }
}

/// Samples of the interior of triangle `a, b, c` on a barycentric lattice (spacing ≤ `s`).
fn face_samples(a: &Vec3, b: &Vec3, c: &Vec3, s: f64, out: &mut Vec<Vec3>) {
    let l = (b - a).norm().max((c - b).norm()).max((a - c).norm());
    let n = (l / s).ceil().max(1.0) as usize;
    if n < 3 {
        out.push((a + b + c) / 3.0);
        return;
    }
    for i in 1..n {
        for j in 1..n - i {
            let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
            out.push(a + (b - a) * u + (c - a) * v);
        }
    }
}

/// Worst violation among `samples` (excursion above `tol`): returns the excursion and the new
/// surface node that should fix it.
///
/// The node is the projection of the worst sample onto the surface, except where the outside
/// samples project onto surface parts with clearly different normals (the element cuts across a
/// re-entrant edge or a curved patch): then it is the surface point nearest to the intersection of
/// the two tangent planes, i.e. a node *on* the feature edge. Projections alone would creep towards
/// such an edge forever without reaching it. For an element that already survived a round
/// (`crossing`), the node is where the element itself crosses the surface.
fn worst<R: Region + ?Sized>(
    region: &R,
    samples: &[Vec3],
    tol: f64,
    crossing: bool,
    scratch: &mut Vec<(f64, Vec3, Vec3)>,
) -> Option<(f64, Vec3)> {
    scratch.clear();
    let mut iw = usize::MAX;
    let mut ew = tol;
    for q in samples {
        if region.contains(q) {
            continue;
        }
        let c = region.closest_surface_point(q);
        let d = (q - c).norm();
        if d > 0.0 {
            // The excursion beyond what the surface's meshing allows here.
            let e = d - region.allowance(q);
            if e > ew {
                ew = e;
                iw = scratch.len();
            }
            scratch.push((d, *q, c));
        }
    }
    if iw == usize::MAX {
        return None;
    }
    let (dw, qw, cw) = scratch[iw];
    if crossing {
        // The element survived a round: split it where it leaves the region. A node inside an
        // edge (or triangle) lies inside every sphere through its end points, so the element
        // cannot stay Delaunay; the node is found by bisection from the inside sample nearest to
        // the worst one, then snapped onto the surface.
        let inside = samples
            .iter()
            .filter(|q| region.contains(q))
            .min_by(|a, b| (*a - qw).norm().total_cmp(&(*b - qw).norm()));
        if let Some(&a) = inside {
            let (mut lo, mut hi) = (a, qw);
            for _ in 0..60 {
                let m = (lo + hi) * 0.5;
                if region.contains(&m) {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            return Some((dw, region.closest_surface_point(&lo)));
        }
    }
    let nw = (cw - qw) / dw;
    // The outside sample whose surface normal differs most from the worst one's.
    let mut best: Option<(f64, Vec3, Vec3)> = None;
    for &(d, q, c) in scratch.iter() {
        if d <= 1e-6 * dw {
            continue; // too close to the surface for a reliable normal
        }
        let n = (c - q) / d;
        let g = n.dot(&nw);
        if best.is_none_or(|(bg, _, _)| g < bg) {
            best = Some((g, n, c));
        }
    }
    if let Some((g, ni, ci)) = best {
        if g < 0.94 {
            // Closest point to qw on the line {nw·(x − cw) = 0} ∩ {ni·(x − ci) = 0}.
            let (sw, si) = (nw.dot(&(qw - cw)), ni.dot(&(qw - ci)));
            let det = 1.0 - g * g;
            let a = (sw - g * si) / det;
            let b = (si - g * sw) / det;
            let x = qw - nw * a - ni * b;
            let span = samples.iter().map(|p| (p - qw).norm()).fold(0.0, f64::max);
            if x.iter().all(|v| v.is_finite()) && (x - qw).norm() <= 2.0 * span + dw {
                return Some((dw, region.closest_surface_point(&x)));
            }
        }
    }
    Some((dw, cw))
}

/// Tetrahedralizes the region sampled by `points` (surface nodes and interior nodes, mm) and
/// recovers its boundary by inserting surface nodes (docs/meshing.md).
///
/// Returns the points (the input first, then the added surface nodes), the kept tets (positively
/// oriented, centroid inside, no edge or face sample outside by more than `options.tolerance`,
/// flat boundary slivers peeled) and a [`RecoveryReport`].
///
/// # Errors
/// Invalid options; the errors of [`Delaunay::build`] (duplicates, < 4 points, coplanar);
/// [`Error::Geometry`] when violations remain after `max_rounds`, when more than `max_added` nodes
/// would be needed, or when a round cannot add any node (the sampling of the surface is too
/// coarse for the region's features).
pub fn tetrahedralize_region<R: Region + ?Sized>(
    points: &[Vec3],
    region: &R,
    options: &RecoveryOptions,
) -> Result<(Vec<Vec3>, Vec<[u32; 4]>, RecoveryReport)> {
    options.validate()?;
    let mut dt = Delaunay::build(points)?;
    let mut report = RecoveryReport::default();
    let s = options.sample_spacing;
    // Round-off floor: samples computed on a planar face can sit 1 ulp outside it.
    let (lo, hi) = crate::math::bounding_box(points);
    let tol = options.tolerance.max(1e-9 * (hi - lo).norm());
    let mut samples = Vec::new();
    let mut scratch = Vec::new();
    // Rounds after the first check only the elements of tets created by the last insertion
    // (those with a vertex index >= from) and the ones still violating; from = 0 checks all.
    let mut from = 0u32;
    let mut pending_e: Vec<[u32; 2]> = Vec::new();
    let mut pending_f: Vec<[u32; 3]> = Vec::new();
    // Clearance of every point (−∞ where the region gives none); points are only added.
    let mut clr: Vec<f64> = Vec::new();
    loop {
        report.rounds += 1;
        let pts = dt.points();
        while clr.len() < pts.len() {
            let p = &pts[clr.len()];
            clr.push(region.clearance(p).unwrap_or(f64::NEG_INFINITY));
        }
        let kept: Vec<[u32; 4]> = dt
            .tets()
            .iter()
            .filter(|t| {
                if proved_inside(pts, &clr, &t[..], tol) {
                    return true;
                }
                let c = (pts[t[0] as usize]
                    + pts[t[1] as usize]
                    + pts[t[2] as usize]
                    + pts[t[3] as usize])
                    / 4.0;
                region.contains(&c)
            })
            .copied()
            .collect();
        let n_inside = kept.len();
        // Flat slivers on the boundary of the kept set are peeled before checking: a node
        // inserted on a convex-hull edge that spans a re-entrant part leaves such a sliver
        // (it is only 1 ulp inside the hull), carrying the very edge it was meant to split.
        let (kept, flat) = if options.flat_tolerance > 0.0 {
            remove_flat_tets(pts, &kept, options.flat_tolerance, true)
        } else {
            (kept, FlatRemoval::default())
        };
        // Unique edges and faces of the kept tets, in sorted (deterministic) order.
        // Each element carries whether it belongs to a kept tet created last round (a tet with a
        // vertex >= from: Bowyer–Watson changes no other tet).
        let mut edges: Vec<([u32; 2], bool)> = Vec::with_capacity(6 * kept.len());
        let mut faces: Vec<([u32; 3], bool)> = Vec::with_capacity(4 * kept.len());
        // Elements proved inside (every point in a vertex's inside ball) have no samples outside
        // and are left out.
        for t in &kept {
            if proved_inside(pts, &clr, &t[..], tol) {
                continue;
            }
            let fresh = t.iter().any(|&v| v >= from);
            for i in 0..4 {
                for j in i + 1..4 {
                    let e = [t[i].min(t[j]), t[i].max(t[j])];
                    if !proved_inside(pts, &clr, &e, tol) {
                        edges.push((e, fresh));
                    }
                }
                let mut f = [t[(i + 1) % 4], t[(i + 2) % 4], t[(i + 3) % 4]];
                f.sort_unstable();
                if !proved_inside(pts, &clr, &f, tol) {
                    faces.push((f, fresh));
                }
            }
        }
        edges.sort_unstable();
        edges.dedup_by(|a, b| {
            let same = a.0 == b.0;
            if same {
                b.1 |= a.1;
            }
            same
        });
        faces.sort_unstable();
        faces.dedup_by(|a, b| {
            let same = a.0 == b.0;
            if same {
                b.1 |= a.1;
            }
            same
        });
        // (excursion, element order, projection)
        let mut cands: Vec<(f64, usize, Vec3)> = Vec::new();
        let mut max_exc = 0.0f64;
        let mut next_e: Vec<[u32; 2]> = Vec::new();
        let mut next_f: Vec<[u32; 3]> = Vec::new();
        for (k, (e, fresh)) in edges.iter().enumerate() {
            // Only elements of new tets, or still violating ones.
            let persisting = pending_e.binary_search(e).is_ok();
            if !fresh && !persisting {
                continue;
            }
            samples.clear();
            edge_samples(&pts[e[0] as usize], &pts[e[1] as usize], s, &mut samples);
            if let Some((d, c)) = worst(region, &samples, tol, persisting, &mut scratch) {
                cands.push((d, k, c));
                next_e.push(*e);
            }
            max_exc = max_exc.max(excursion(region, &samples));
        }
        for (k, (f, fresh)) in faces.iter().enumerate() {
            let persisting = pending_f.binary_search(f).is_ok();
            if !fresh && !persisting {
                continue;
            }
            samples.clear();
            face_samples(
                &pts[f[0] as usize],
                &pts[f[1] as usize],
                &pts[f[2] as usize],
                s,
                &mut samples,
            );
            if let Some((d, c)) = worst(region, &samples, tol, persisting, &mut scratch) {
                cands.push((d, edges.len() + k, c));
                next_f.push(*f);
            }
            max_exc = max_exc.max(excursion(region, &samples));
        }
        report.violations_per_round.push(cands.len());
        if cands.is_empty() && from > 0 {
            // Clean where it changed: verify everything once more with a full pass.
            from = 0;
            continue;
        }
        if cands.is_empty() {
            report.removed_outside = dt.tets().len() - n_inside;
            report.max_excursion = max_exc;
            report.flat_removed = flat.removed;
            report.flat_remaining = flat.remaining;
            let pts = dt.points().to_vec();
            return Ok((pts, kept, report));
        }
        if report.rounds >= options.max_rounds {
            return Err(Error::Geometry(format!(
                "boundary recovery: {} tet edges/faces still leave the region by more than \
                 {tol} mm after {} rounds ({} nodes added)",
                cands.len(),
                report.rounds,
                report.added_nodes
            )));
        }
        // Deepest violations first; merge close candidates; skip existing points.
        cands.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        let cell = options
            .merge_distance
            .max(options.min_node_distance)
            .max(1e-300);
        let key = |p: &Vec3| {
            (
                (p.x / cell).floor() as i64,
                (p.y / cell).floor() as i64,
                (p.z / cell).floor() as i64,
            )
        };
        let mut grid: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
        let mut accepted: Vec<Vec3> = Vec::new();
        let existing: std::collections::HashSet<[u64; 3]> = pts
            .iter()
            .map(|p| {
                [
                    (p.x + 0.0).to_bits(),
                    (p.y + 0.0).to_bits(),
                    (p.z + 0.0).to_bits(),
                ]
            })
            .collect();
        // Existing nodes, for the minimum distance of new ones.
        let dmin = options.min_node_distance;
        let mut near_existing: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
        let dkey = |p: &Vec3| {
            (
                (p.x / dmin).floor() as i64,
                (p.y / dmin).floor() as i64,
                (p.z / dmin).floor() as i64,
            )
        };
        if dmin > 0.0 {
            for (i, p) in pts.iter().enumerate() {
                near_existing.entry(dkey(p)).or_default().push(i);
            }
        }
        let too_close = |c: &Vec3| -> bool {
            if dmin <= 0.0 {
                return false;
            }
            let (i, j, k) = dkey(c);
            for di in -1..=1 {
                for dj in -1..=1 {
                    for dk in -1..=1 {
                        if let Some(v) = near_existing.get(&(i + di, j + dj, k + dk)) {
                            if v.iter().any(|&a| (pts[a] - c).norm() < dmin) {
                                return true;
                            }
                        }
                    }
                }
            }
            false
        };
        let mut refused: Option<Vec3> = None;
        for (_, _, c) in &cands {
            if !(c.x.is_finite() && c.y.is_finite() && c.z.is_finite()) {
                return Err(Error::Geometry(format!(
                    "boundary recovery: closest_surface_point returned a non-finite point {c:?}"
                )));
            }
            if existing.contains(&[
                (c.x + 0.0).to_bits(),
                (c.y + 0.0).to_bits(),
                (c.z + 0.0).to_bits(),
            ]) {
                continue;
            }
            if too_close(c) {
                refused.get_or_insert(*c);
                continue;
            }
            let (i, j, k) = key(c);
            let mut near = false;
            'look: for di in -1..=1 {
                for dj in -1..=1 {
                    for dk in -1..=1 {
                        if let Some(v) = grid.get(&(i + di, j + dj, k + dk)) {
                            if v.iter().any(|&a| {
                                let d = (accepted[a] - c).norm();
                                d <= options.merge_distance.max(dmin) || d == 0.0
                            }) {
                                near = true;
                                break 'look;
                            }
                        }
                    }
                }
            }
            if near {
                continue;
            }
            grid.entry((i, j, k)).or_default().push(accepted.len());
            accepted.push(*c);
        }
        if accepted.is_empty() {
            if let Some(c) = refused {
                return Err(Error::Geometry(format!(
                    "boundary recovery: {} tet edges/faces leave the region, and fixing them \
                     needs surface nodes closer than min_node_distance = {dmin} mm to existing \
                     nodes (first at ({:.4}, {:.4}, {:.4}) mm, round {}): the surface sampling \
                     cannot resolve the specimen's features there",
                    cands.len(),
                    c.x,
                    c.y,
                    c.z,
                    report.rounds
                )));
            }
            return Err(Error::Geometry(format!(
                "boundary recovery: {} violations but every new surface node coincides with an \
                 existing node (round {})",
                cands.len(),
                report.rounds
            )));
        }
        if report.added_nodes + accepted.len() > options.max_added {
            return Err(Error::Geometry(format!(
                "boundary recovery would add more than max_added = {} nodes",
                options.max_added
            )));
        }
        report.added_nodes += accepted.len();
        from = dt.n_points() as u32;
        pending_e = next_e;
        pending_f = next_f;
        dt.insert(&accepted)?;
    }
}

/// Largest distance outside the region beyond the allowance among `samples` (0 if all inside).
fn excursion<R: Region + ?Sized>(region: &R, samples: &[Vec3]) -> f64 {
    samples
        .iter()
        .filter(|q| !region.contains(q))
        .map(|q| (q - region.closest_surface_point(q)).norm() - region.allowance(q))
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Ball(f64);
    impl Region for Ball {
        fn contains(&self, p: &Vec3) -> bool {
            p.norm() < self.0
        }
        fn closest_surface_point(&self, p: &Vec3) -> Vec3 {
            if p.norm() == 0.0 {
                Vec3::new(self.0, 0.0, 0.0)
            } else {
                p * (self.0 / p.norm())
            }
        }
    }

    #[test]
    fn sagitta_formula() {
        // Chord h = R·√2... use the exact identity: for h = 2R sin(θ/2), sagitta = R(1 − cos(θ/2)).
        let (r, th) = (10.0f64, 0.1f64);
        let h = 2.0 * r * (th / 2.0).sin();
        let exact = r * (1.0 - (th / 2.0).cos());
        assert!((sagitta(h, r) - exact).abs() < 1e-3 * exact);
    }

    #[test]
    fn options_are_validated() {
        let b = Ball(1.0);
        let pts: Vec<Vec3> = (0..8)
            .map(|i| Vec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
            .collect();
        let mut o = RecoveryOptions::new(0.1, 0.0);
        o.sample_spacing = 0.0;
        assert!(tetrahedralize_region(&pts, &b, &o).is_err());
        o = RecoveryOptions::new(0.1, -1.0);
        assert!(tetrahedralize_region(&pts, &b, &o).is_err());
    }

    /// The L-shaped solid `[0,2]×[0,1]×[0,1] ∪ [0,1]×[0,2]×[0,1]` (re-entrant edge at x = y = 1),
    /// with or without its clearance.
    struct Ell(bool);
    const BOXES: [[f64; 3]; 2] = [[2.0, 1.0, 1.0], [1.0, 2.0, 1.0]];
    fn in_box(p: &Vec3, b: &[f64; 3]) -> f64 {
        (0..3)
            .map(|k| p[k].min(b[k] - p[k]))
            .fold(f64::INFINITY, f64::min)
    }
    impl Region for Ell {
        fn contains(&self, p: &Vec3) -> bool {
            BOXES.iter().any(|b| in_box(p, b) >= 0.0)
        }
        fn closest_surface_point(&self, p: &Vec3) -> Vec3 {
            // (Only asked for points outside: the nearer of the two boxes' closest points.)
            BOXES
                .iter()
                .map(|b| {
                    Vec3::new(
                        p.x.clamp(0.0, b[0]),
                        p.y.clamp(0.0, b[1]),
                        p.z.clamp(0.0, b[2]),
                    )
                })
                .min_by(|a, b| (a - p).norm().total_cmp(&(b - p).norm()))
                .unwrap()
        }
        fn clearance(&self, p: &Vec3) -> Option<f64> {
            self.0.then(|| {
                BOXES
                    .iter()
                    .map(|b| in_box(p, b))
                    .fold(f64::NEG_INFINITY, f64::max)
            })
        }
    }

    #[test]
    fn elements_proved_inside_change_nothing() {
        // Jittered lattice nodes of the L plus its corners: the recovery must add nodes along
        // the re-entrant edge; with the clearance prefilter the result is the same, bit for bit.
        let mut x = 12345u64;
        let mut rnd = move || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut pts = Vec::new();
        for i in 0..=8 {
            for j in 0..=8 {
                for k in 0..=4 {
                    let p = Vec3::new(i as f64 * 0.25, j as f64 * 0.25, k as f64 * 0.25);
                    // The re-entrant faces (x = 1, y ≥ 1 and y = 1, x ≥ 1) left unsampled but for
                    // their edge at x = y = 1: tets of interior nodes then cross the cut-out.
                    let reentrant = (p.x == 1.0 && p.y > 1.0) || (p.y == 1.0 && p.x > 1.0);
                    if !Ell(false).contains(&p) || reentrant {
                        continue;
                    }
                    // Interior nodes jittered; boundary nodes kept on their faces.
                    let inner = in_box(&p, &BOXES[0]) > 1e-9 || in_box(&p, &BOXES[1]) > 1e-9;
                    let j3 = Vec3::new(rnd(), rnd(), rnd()) * 0.08;
                    pts.push(if inner && (p.x > 0.0 && p.y > 0.0 && p.z > 0.0) {
                        let q = p + j3;
                        if Ell(false).contains(&q) {
                            q
                        } else {
                            p
                        }
                    } else {
                        p
                    });
                }
            }
        }
        let o = RecoveryOptions::new(0.05, 0.0);
        let a = tetrahedralize_region(&pts, &Ell(false), &o).unwrap();
        let b = tetrahedralize_region(&pts, &Ell(true), &o).unwrap();
        assert!(a.2.added_nodes > 0, "{:?}", a.2);
        assert_eq!(a.1, b.1);
        assert_eq!(a.0.len(), b.0.len());
        assert!(a.0.iter().zip(&b.0).all(|(p, q)| p
            .iter()
            .zip(q.iter())
            .all(|(u, v)| u.to_bits() == v.to_bits())));
        assert_eq!(format!("{:?}", a.2), format!("{:?}", b.2));
    }
}
