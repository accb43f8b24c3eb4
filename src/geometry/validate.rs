//! Layered validity checks of tetrahedralizations (formulation §3.1; the non-convex route of
//! docs/meshing.md relies on them).
//!
//! Three layers, each with a fast `check_*` returning `bool` (stops at the first problem) and a
//! `*_report` returning a diagnostic record that lists what is wrong:
//!
//! 1. **Topology** ([`check_topology`], [`topology_report`]): vertex indices in range and
//!    distinct, every face shared by one (boundary) or two (interior) tets with opposite induced
//!    orientations, neighbour tables symmetric and consistent, Euler characteristic
//!    `V − E + F − T` (1 for a ball) and boundary `V_b − E_b + F_b` (2 for a sphere).
//! 2. **Geometry** ([`check_geometry`], [`geometry_report`]): exact positive orientation of every
//!    tet, no flat tets (`V < tol · ℓ³`, ℓ the tet's longest edge), volume sum.
//! 3. **Delaunay** ([`check_delaunay_brute`] / [`delaunay_report_brute`] for small sets,
//!    [`check_delaunay_local`] / [`delaunay_report_local`] for large ones): no point strictly
//!    inside a circumsphere (exact predicate; co-spherical points are allowed). For a
//!    triangulation of a convex point set the local (neighbour-based) check is equivalent to the
//!    global one.
//!
//! Lengths in mm, volumes in mm³. All tets are expected positively oriented
//! (`det[x1 − x0, x2 − x0, x3 − x0] > 0`), as [`super::delaunay::Delaunay`] produces them.

#![allow(clippy::needless_range_loop)] // index loops over the 4 vertices read best here

use super::delaunay::{outward_face, NO_NEIGHBOR};
use super::predicates::{circumcenter, insphere, orient3d, tet_volume};
use crate::math::Vec3;

/// Result of the topology layer.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TopologyReport {
    /// Number of tets.
    pub n_tets: usize,
    /// Vertices used by at least one tet.
    pub n_vertices: usize,
    /// Distinct edges.
    pub n_edges: usize,
    /// Distinct faces.
    pub n_faces: usize,
    /// Faces belonging to exactly one tet.
    pub n_boundary_faces: usize,
    /// Euler characteristic `V − E + F − T` of the complex (1 for a ball).
    pub euler: i64,
    /// Euler characteristic `V_b − E_b + F_b` of the boundary surface (2 for a sphere).
    pub boundary_euler: i64,
    /// Tets with an out-of-range or repeated vertex index.
    pub bad_tets: Vec<usize>,
    /// Faces (sorted vertex triples) shared by more than two tets.
    pub nonmanifold_faces: Vec<[u32; 3]>,
    /// Interior faces whose two tets induce the same orientation (overlap or inverted tet).
    pub inconsistent_faces: Vec<[u32; 3]>,
    /// `(tet, face)` whose neighbour entry is wrong: not symmetric, not sharing that face, or
    /// missing / present where the face is interior / on the boundary.
    pub neighbor_errors: Vec<(usize, usize)>,
}

impl TopologyReport {
    /// True when the complex is a valid, consistently oriented 3-manifold-with-boundary complex
    /// (no bad tets, no non-manifold or inconsistent faces, neighbour table right).
    pub fn is_ok(&self) -> bool {
        self.bad_tets.is_empty()
            && self.nonmanifold_faces.is_empty()
            && self.inconsistent_faces.is_empty()
            && self.neighbor_errors.is_empty()
    }

    /// [`is_ok`](Self::is_ok) and the Euler characteristics of a ball with a sphere boundary.
    pub fn is_ball(&self) -> bool {
        self.is_ok() && self.euler == 1 && self.boundary_euler == 2
    }
}

fn sorted3(mut f: [u32; 3]) -> ([u32; 3], bool) {
    // Returns the sorted triple and the parity of the sorting permutation (true = even).
    let mut even = true;
    if f[0] > f[1] {
        f.swap(0, 1);
        even = !even;
    }
    if f[1] > f[2] {
        f.swap(1, 2);
        even = !even;
    }
    if f[0] > f[1] {
        f.swap(0, 1);
        even = !even;
    }
    (f, even)
}

/// Neighbour table of `tets` computed from shared faces: entry `[t][i]` is the tet sharing the
/// face opposite vertex `i`, or [`NO_NEIGHBOR`]. Faces shared by more than two tets get
/// [`NO_NEIGHBOR`] (detected by [`topology_report`]). Deterministic.
pub fn neighbors_from_tets(tets: &[[u32; 4]]) -> Vec<[u32; 4]> {
    let mut faces: Vec<([u32; 3], u32, u8)> = Vec::with_capacity(4 * tets.len());
    for (t, v) in tets.iter().enumerate() {
        for i in 0..4 {
            faces.push((sorted3(outward_face(v, i)).0, t as u32, i as u8));
        }
    }
    faces.sort_unstable();
    let mut nb = vec![[NO_NEIGHBOR; 4]; tets.len()];
    let mut k = 0;
    while k < faces.len() {
        let mut e = k + 1;
        while e < faces.len() && faces[e].0 == faces[k].0 {
            e += 1;
        }
        if e - k == 2 {
            let (a, b) = (faces[k], faces[k + 1]);
            nb[a.1 as usize][a.2 as usize] = b.1;
            nb[b.1 as usize][b.2 as usize] = a.1;
        }
        k = e;
    }
    nb
}

fn topology_impl(
    n_points: usize,
    tets: &[[u32; 4]],
    neighbors: Option<&[[u32; 4]]>,
    collect: bool,
) -> TopologyReport {
    let mut r = TopologyReport {
        n_tets: tets.len(),
        ..Default::default()
    };
    macro_rules! bail {
        () => {
            if !collect {
                return r;
            }
        };
    }
    for (t, v) in tets.iter().enumerate() {
        let bad = v.iter().any(|&x| x as usize >= n_points)
            || (0..4).any(|i| (i + 1..4).any(|j| v[i] == v[j]));
        if bad {
            r.bad_tets.push(t);
            bail!();
        }
    }
    if !r.bad_tets.is_empty() {
        return r;
    }
    // Faces with orientation parity.
    let mut faces: Vec<([u32; 3], bool, u32, u8)> = Vec::with_capacity(4 * tets.len());
    for (t, v) in tets.iter().enumerate() {
        for i in 0..4 {
            let (f, even) = sorted3(outward_face(v, i));
            faces.push((f, even, t as u32, i as u8));
        }
    }
    faces.sort_unstable();
    let mut boundary: Vec<[u32; 3]> = Vec::new();
    let mut k = 0;
    let mut n_faces = 0usize;
    while k < faces.len() {
        let mut e = k + 1;
        while e < faces.len() && faces[e].0 == faces[k].0 {
            e += 1;
        }
        n_faces += 1;
        match e - k {
            1 => {
                boundary.push(faces[k].0);
                if let Some(nb) = neighbors {
                    let (t, i) = (faces[k].2 as usize, faces[k].3 as usize);
                    if nb.get(t).map(|x| x[i]) != Some(NO_NEIGHBOR) {
                        r.neighbor_errors.push((t, i));
                        bail!();
                    }
                }
            }
            2 => {
                let (a, b) = (faces[k], faces[k + 1]);
                if a.1 == b.1 {
                    r.inconsistent_faces.push(a.0);
                    bail!();
                }
                if let Some(nb) = neighbors {
                    for (x, y) in [(a, b), (b, a)] {
                        let (t, i) = (x.2 as usize, x.3 as usize);
                        if nb.get(t).map(|n| n[i]) != Some(y.2) {
                            r.neighbor_errors.push((t, i));
                            bail!();
                        }
                    }
                }
            }
            _ => {
                r.nonmanifold_faces.push(faces[k].0);
                bail!();
            }
        }
        k = e;
    }
    if let Some(nb) = neighbors {
        if nb.len() != tets.len() {
            r.neighbor_errors.push((nb.len().min(tets.len()), 0));
            bail!();
        }
    }
    drop(faces);
    // Edges.
    let mut edges: Vec<u64> = Vec::with_capacity(6 * tets.len());
    let mut used = vec![false; n_points];
    for v in tets {
        for i in 0..4 {
            used[v[i] as usize] = true;
            for j in i + 1..4 {
                let (a, b) = (v[i].min(v[j]), v[i].max(v[j]));
                edges.push((u64::from(a) << 32) | u64::from(b));
            }
        }
    }
    edges.sort_unstable();
    edges.dedup();
    let mut bedges: Vec<u64> = Vec::with_capacity(3 * boundary.len());
    let mut bverts: Vec<u32> = Vec::with_capacity(3 * boundary.len());
    for f in &boundary {
        bverts.extend_from_slice(f);
        for (a, b) in [(f[0], f[1]), (f[1], f[2]), (f[0], f[2])] {
            bedges.push((u64::from(a) << 32) | u64::from(b));
        }
    }
    bedges.sort_unstable();
    bedges.dedup();
    bverts.sort_unstable();
    bverts.dedup();
    r.n_vertices = used.iter().filter(|&&u| u).count();
    r.n_edges = edges.len();
    r.n_faces = n_faces;
    r.n_boundary_faces = boundary.len();
    r.euler = r.n_vertices as i64 - r.n_edges as i64 + r.n_faces as i64 - r.n_tets as i64;
    r.boundary_euler = bverts.len() as i64 - bedges.len() as i64 + boundary.len() as i64;
    r
}

/// Full topology diagnostics of `tets` over `n_points` points; `neighbors`, if given, is checked
/// against the shared faces (entry `[t][i]` opposite vertex `i`, [`NO_NEIGHBOR`] on the
/// boundary).
pub fn topology_report(
    n_points: usize,
    tets: &[[u32; 4]],
    neighbors: Option<&[[u32; 4]]>,
) -> TopologyReport {
    topology_impl(n_points, tets, neighbors, true)
}

/// Fast topology check: [`TopologyReport::is_ball`] (valid complex, Euler characteristic 1,
/// sphere boundary), stopping at the first problem.
pub fn check_topology(n_points: usize, tets: &[[u32; 4]], neighbors: Option<&[[u32; 4]]>) -> bool {
    topology_impl(n_points, tets, neighbors, false).is_ball()
}

/// Result of the geometry layer.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GeometryReport {
    /// Number of tets.
    pub n_tets: usize,
    /// Σ signed tet volumes, mm³.
    pub total_volume: f64,
    /// Smallest signed tet volume, mm³ (`+∞` when there are no tets).
    pub min_volume: f64,
    /// Tet with the smallest `V / ℓ³` (ℓ its longest edge).
    pub min_relative_tet: Option<usize>,
    /// Smallest `V / ℓ³` (dimensionless; 1/(6√2) ≈ 0.118 for a regular tet).
    pub min_relative_volume: f64,
    /// Tets whose exact orientation is not positive.
    pub non_positive: Vec<usize>,
    /// Positive tets with `V < rel_tol · ℓ³` (flat).
    pub flat: Vec<usize>,
}

impl GeometryReport {
    /// No non-positive and no flat tets.
    pub fn is_ok(&self) -> bool {
        self.non_positive.is_empty() && self.flat.is_empty()
    }
}

fn geometry_impl(
    points: &[Vec3],
    tets: &[[u32; 4]],
    rel_tol: f64,
    collect: bool,
) -> GeometryReport {
    let mut r = GeometryReport {
        n_tets: tets.len(),
        min_volume: f64::INFINITY,
        min_relative_volume: f64::INFINITY,
        ..Default::default()
    };
    for (t, v) in tets.iter().enumerate() {
        let Some(p) = v
            .iter()
            .map(|&i| points.get(i as usize))
            .collect::<Option<Vec<&Vec3>>>()
        else {
            r.non_positive.push(t);
            if !collect {
                return r;
            }
            continue;
        };
        let vol = tet_volume(p[0], p[1], p[2], p[3]);
        let mut l2 = 0.0f64;
        for i in 0..4 {
            for j in i + 1..4 {
                l2 = l2.max((p[i] - p[j]).norm_squared());
            }
        }
        let rel = vol / (l2 * l2.sqrt());
        r.total_volume += vol;
        r.min_volume = r.min_volume.min(vol);
        if rel < r.min_relative_volume {
            r.min_relative_volume = rel;
            r.min_relative_tet = Some(t);
        }
        if orient3d(p[0], p[1], p[2], p[3]) <= 0.0 {
            r.non_positive.push(t);
            if !collect {
                return r;
            }
        } else if rel.is_nan() || rel < rel_tol {
            r.flat.push(t);
            if !collect {
                return r;
            }
        }
    }
    r
}

/// Full geometry diagnostics; a positive tet counts as flat when `V < rel_tol · ℓ³`
/// (ℓ = its longest edge, mm; the criterion is `rel_tol = 1e-12`).
pub fn geometry_report(points: &[Vec3], tets: &[[u32; 4]], rel_tol: f64) -> GeometryReport {
    geometry_impl(points, tets, rel_tol, true)
}

/// Fast geometry check: every tet exactly positive and not flat (`V ≥ rel_tol · ℓ³`).
pub fn check_geometry(points: &[Vec3], tets: &[[u32; 4]], rel_tol: f64) -> bool {
    geometry_impl(points, tets, rel_tol, false).is_ok()
}

/// Result of the Delaunay layer.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DelaunayReport {
    /// Number of (tet, point) pairs decided by the exact predicate.
    pub exact_tests: usize,
    /// `(tet, point)` pairs with the point strictly inside the tet's circumsphere.
    pub violations: Vec<(usize, u32)>,
}

impl DelaunayReport {
    /// No violations.
    pub fn is_ok(&self) -> bool {
        self.violations.is_empty()
    }
}

fn strictly_inside(p: [&Vec3; 4], e: &Vec3) -> bool {
    let o = orient3d(p[0], p[1], p[2], p[3]);
    let s = insphere(p[0], p[1], p[2], p[3], e);
    o != 0.0 && s != 0.0 && ((o > 0.0) == (s > 0.0))
}

fn brute_impl(points: &[Vec3], tets: &[[u32; 4]], collect: bool) -> DelaunayReport {
    let mut r = DelaunayReport::default();
    for (t, v) in tets.iter().enumerate() {
        let p = [
            &points[v[0] as usize],
            &points[v[1] as usize],
            &points[v[2] as usize],
            &points[v[3] as usize],
        ];
        // Floating-point circumsphere as a conservative filter; the decision is exact.
        let filter = circumcenter(p[0], p[1], p[2], p[3]).map(|c| {
            let r2 = (p[0] - c).norm_squared();
            (c, r2 * (1.0 + 1e-6) + 1e-300)
        });
        for (i, e) in points.iter().enumerate() {
            if v.contains(&(i as u32)) {
                continue;
            }
            if let Some((c, r2)) = filter {
                if (e - c).norm_squared() > r2 {
                    continue;
                }
            }
            r.exact_tests += 1;
            if strictly_inside(p, e) {
                r.violations.push((t, i as u32));
                if !collect {
                    return r;
                }
            }
        }
    }
    r
}

/// Brute-force empty-circumsphere diagnostics: every point against every tet (O(n·T); use for
/// small sets).
pub fn delaunay_report_brute(points: &[Vec3], tets: &[[u32; 4]]) -> DelaunayReport {
    brute_impl(points, tets, true)
}

/// Brute-force empty-circumsphere check (O(n·T)).
pub fn check_delaunay_brute(points: &[Vec3], tets: &[[u32; 4]]) -> bool {
    brute_impl(points, tets, false).is_ok()
}

fn local_impl(
    points: &[Vec3],
    tets: &[[u32; 4]],
    neighbors: &[[u32; 4]],
    collect: bool,
) -> DelaunayReport {
    let mut r = DelaunayReport::default();
    for (t, v) in tets.iter().enumerate() {
        let p = [
            &points[v[0] as usize],
            &points[v[1] as usize],
            &points[v[2] as usize],
            &points[v[3] as usize],
        ];
        for i in 0..4 {
            let n = neighbors[t][i];
            if n == NO_NEIGHBOR {
                continue;
            }
            let Some(nv) = tets.get(n as usize) else {
                continue;
            };
            // The apex of the neighbour: its vertex not in tet t.
            let Some(&q) = nv.iter().find(|x| !v.contains(x)) else {
                continue;
            };
            r.exact_tests += 1;
            if strictly_inside(p, &points[q as usize]) {
                r.violations.push((t, q));
                if !collect {
                    return r;
                }
            }
        }
    }
    r
}

/// Local Delaunay diagnostics: for every interior face, the apex of the neighbouring tet must not
/// lie strictly inside the circumsphere (O(T); equivalent to the global check for a valid
/// triangulation of a convex point set). `neighbors` as in [`neighbors_from_tets`].
pub fn delaunay_report_local(
    points: &[Vec3],
    tets: &[[u32; 4]],
    neighbors: &[[u32; 4]],
) -> DelaunayReport {
    local_impl(points, tets, neighbors, true)
}

/// Local (neighbour-based) empty-circumsphere check, O(T).
pub fn check_delaunay_local(points: &[Vec3], tets: &[[u32; 4]], neighbors: &[[u32; 4]]) -> bool {
    local_impl(points, tets, neighbors, false).is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts() -> Vec<Vec3> {
        vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(1.0, 1.0, 1.0),
        ]
    }

    #[test]
    fn two_tets_sharing_a_face() {
        let p = pts();
        // Face (1,2,3) shared; 0 and 4 on opposite sides.
        let tets = vec![[0, 1, 2, 3], [4, 1, 3, 2]];
        assert!(orient3d(&p[4], &p[1], &p[3], &p[2]) > 0.0);
        let nb = neighbors_from_tets(&tets);
        assert_eq!(nb[0][0], 1);
        assert_eq!(nb[1][0], 0);
        let r = topology_report(5, &tets, Some(&nb));
        // V − E + F − T = 5 − 9 + 7 − 2 = 1; boundary: 5 − 9 + 6 = 2.
        assert_eq!((r.n_vertices, r.n_edges, r.n_faces, r.n_tets), (5, 9, 7, 2));
        assert_eq!(r.n_boundary_faces, 6);
        assert!(r.is_ball(), "{r:?}");
        assert!(check_topology(5, &tets, Some(&nb)));
        let g = geometry_report(&p, &tets, 1e-12);
        assert!(g.is_ok());
        assert!((g.total_volume - (1.0 / 6.0 + 1.0 / 3.0)).abs() < 1e-15);
    }

    #[test]
    fn detects_errors() {
        let p = pts();
        // Inverted second tet: same induced orientation on the shared face, negative volume.
        let tets = vec![[0, 1, 2, 3], [4, 1, 2, 3]];
        let r = topology_report(5, &tets, None);
        assert_eq!(r.inconsistent_faces, vec![[1, 2, 3]]);
        assert!(!check_topology(5, &tets, None));
        assert_eq!(geometry_report(&p, &tets, 1e-12).non_positive, vec![1]);
        // Broken neighbour table.
        let good = vec![[0, 1, 2, 3], [4, 1, 3, 2]];
        let nb = vec![[NO_NEIGHBOR; 4]; 2];
        assert_eq!(
            topology_report(5, &good, Some(&nb)).neighbor_errors.len(),
            2
        );
        // Out of range / repeated index.
        assert_eq!(topology_report(5, &[[0, 1, 2, 7]], None).bad_tets, vec![0]);
        assert_eq!(topology_report(5, &[[0, 1, 1, 2]], None).bad_tets, vec![0]);
        // Point 4 = (1,1,1) lies ON the sphere of the unit tet (centre (½,½,½), R = √3/2):
        // not a violation. Point (0.3,0.3,0.3) is strictly inside.
        let mut q = p.clone();
        assert!(check_delaunay_brute(&q, &[[0, 1, 2, 3]]));
        q.push(Vec3::new(0.3, 0.3, 0.3));
        let d = delaunay_report_brute(&q, &[[0, 1, 2, 3]]);
        assert_eq!(d.violations, vec![(0, 5)]);
        // Flat tet.
        let flat = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.5, 0.5, 1e-14),
        ];
        assert_eq!(geometry_report(&flat, &[[0, 1, 2, 3]], 1e-12).flat, vec![0]);
    }
}
