//! Delaunay tetrahedralization on random and maximally degenerate LDPM-like point sets
//! (formulation §3.1): validity layers, exact convex hull, volumes, determinism, errors.

use ldpm::geometry::delaunay::{remove_flat_tets, Delaunay, NO_NEIGHBOR};
use ldpm::geometry::predicates::{orient3d, tet_volume};
use ldpm::geometry::validate::*;
use ldpm::math::Vec3;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

fn random_cube(n: usize, seed: u64) -> Vec<Vec3> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| Vec3::new(rng.random(), rng.random(), rng.random()))
        .collect()
}

/// Full validity: topology (ball), geometry (exact positive, not flat), Delaunay (local, and brute
/// force when small), exact convex hull (every point behind every hull face).
fn assert_valid(pts: &[Vec3], dt: &Delaunay) {
    let tets = dt.tets();
    let nb = dt.neighbors();
    let topo = topology_report(pts.len(), tets, Some(nb));
    assert!(topo.is_ball(), "{topo:?}");
    assert_eq!(topo.n_vertices, pts.len(), "every point must be a vertex");
    let geo = geometry_report(pts, tets, 1e-12);
    assert!(geo.is_ok(), "{geo:?}");
    let loc = delaunay_report_local(pts, tets, nb);
    assert!(
        loc.is_ok(),
        "{:?}",
        &loc.violations[..loc.violations.len().min(10)]
    );
    if pts.len() <= 2000 {
        let bf = delaunay_report_brute(pts, tets);
        assert!(
            bf.is_ok(),
            "{:?}",
            &bf.violations[..bf.violations.len().min(10)]
        );
    }
    // Exact convex hull: each hull face has every point on or behind its plane.
    let hull = dt.hull_faces();
    assert_eq!(hull.len(), topo.n_boundary_faces);
    if pts.len() <= 3000 {
        for f in &hull {
            let (a, b, c) = (
                &pts[f[0] as usize],
                &pts[f[1] as usize],
                &pts[f[2] as usize],
            );
            for p in pts {
                assert!(
                    orient3d(a, b, c, p) <= 0.0,
                    "hull face {f:?} has a point outside"
                );
            }
        }
    }
}

/// Volume enclosed by the hull faces (divergence theorem), mm³.
fn hull_volume(pts: &[Vec3], dt: &Delaunay) -> f64 {
    let o = Vec3::zeros();
    dt.hull_faces()
        .iter()
        .map(|f| {
            tet_volume(
                &o,
                &pts[f[0] as usize],
                &pts[f[1] as usize],
                &pts[f[2] as usize],
            )
        })
        .sum()
}

fn canonical(tets: &[[u32; 4]]) -> Vec<[u32; 4]> {
    let mut v: Vec<[u32; 4]> = tets
        .iter()
        .map(|t| {
            let mut s = *t;
            s.sort_unstable();
            s
        })
        .collect();
    v.sort_unstable();
    v
}

/// Box [0,a]×[0,b]×[0,c] with a regular grid of nodes on its faces (corners and edges included,
/// spacing h) and `n_in` random interior points: the LDPM surface-node layout.
fn box_with_face_grid(a: f64, b: f64, c: f64, h: f64, n_in: usize, seed: u64) -> Vec<Vec3> {
    let (na, nb, nc) = (
        (a / h).round() as usize,
        (b / h).round() as usize,
        (c / h).round() as usize,
    );
    let mut pts = Vec::new();
    for i in 0..=na {
        for j in 0..=nb {
            for k in 0..=nc {
                if i == 0 || j == 0 || k == 0 || i == na || j == nb || k == nc {
                    pts.push(Vec3::new(
                        a * i as f64 / na as f64,
                        b * j as f64 / nb as f64,
                        c * k as f64 / nc as f64,
                    ));
                }
            }
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for _ in 0..n_in {
        pts.push(Vec3::new(
            a * (0.02 + 0.96 * rng.random::<f64>()),
            b * (0.02 + 0.96 * rng.random::<f64>()),
            c * (0.02 + 0.96 * rng.random::<f64>()),
        ));
    }
    pts
}

#[test]
fn random_2000_is_delaunay_and_exact_hull() {
    let pts = random_cube(2000, 1);
    let dt = Delaunay::build(&pts).unwrap();
    assert_valid(&pts, &dt);
    assert!((dt.volume() - hull_volume(&pts, &dt)).abs() < 1e-12);
}

#[test]
fn regular_grid_10_cubed() {
    // 1000 points, every cube's 8 corners co-spherical.
    let mut pts = Vec::new();
    for i in 0..10 {
        for j in 0..10 {
            for k in 0..10 {
                pts.push(Vec3::new(i as f64, j as f64, k as f64));
            }
        }
    }
    let dt = Delaunay::build(&pts).unwrap();
    assert_valid(&pts, &dt);
    // Box of 9³ mm³ exactly filled.
    assert!((dt.volume() - 729.0).abs() < 1e-10 * 729.0);
    // Hull: each of the 6 faces is a 10×10 planar grid, triangulated with 2·9² triangles
    // (a planar triangulation of n points, h of them on its boundary, has 2n − h − 2 triangles).
    assert_eq!(dt.hull_faces().len(), 6 * (2 * 100 - 36 - 2));
    // Every tet lies in one grid cell: a Delaunay tet of this grid never spans two cells.
    for t in dt.tets() {
        for ax in [0usize, 1, 2] {
            let c: Vec<f64> = t.iter().map(|&i| pts[i as usize][ax]).collect();
            let span = c.iter().cloned().fold(f64::MIN, f64::max)
                - c.iter().cloned().fold(f64::MAX, f64::min);
            assert!(span <= 1.0);
        }
    }
}

#[test]
fn grid_with_scaled_non_binary_spacing() {
    // Spacing 0.1 (not exact in binary): points are only nearly co-spherical, must still be valid.
    let mut pts = Vec::new();
    for i in 0..8 {
        for j in 0..8 {
            for k in 0..8 {
                pts.push(Vec3::new(0.1 * i as f64, 0.1 * j as f64, 0.1 * k as f64));
            }
        }
    }
    let dt = Delaunay::build(&pts).unwrap();
    assert_valid(&pts, &dt);
    let v = 0.7f64.powi(3);
    assert!((dt.volume() - v).abs() < 1e-10 * v);
}

#[test]
fn box_with_face_nodes_fills_the_box() {
    let (a, b, c) = (40.0, 30.0, 20.0);
    let pts = box_with_face_grid(a, b, c, 2.5, 1500, 7);
    let dt = Delaunay::build(&pts).unwrap();
    assert_valid(&pts, &dt);
    let v = a * b * c;
    assert!((dt.volume() - v).abs() < 1e-10 * v, "{}", dt.volume());
}

#[test]
fn coplanar_random_face_nodes() {
    // Random nodes on the 6 planar faces of the unit cube (exactly coplanar per face) + corners.
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut pts: Vec<Vec3> = (0..8)
        .map(|i| Vec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
        .collect();
    for f in 0..6 {
        for _ in 0..60 {
            let (u, w): (f64, f64) = (rng.random(), rng.random());
            let s = (f % 2) as f64;
            pts.push(match f / 2 {
                0 => Vec3::new(s, u, w),
                1 => Vec3::new(u, s, w),
                _ => Vec3::new(u, w, s),
            });
        }
    }
    // Nodes on the 12 edges, some at the same parameters on parallel edges.
    for e in 0..12 {
        for k in 1..5 {
            let t = k as f64 / 5.0;
            let (s1, s2) = ((e & 1) as f64, ((e >> 1) & 1) as f64);
            pts.push(match e / 4 {
                0 => Vec3::new(t, s1, s2),
                1 => Vec3::new(s1, t, s2),
                _ => Vec3::new(s1, s2, t),
            });
        }
    }
    pts.extend(random_cube(300, 4));
    let dt = Delaunay::build(&pts).unwrap();
    assert_valid(&pts, &dt);
    assert!((dt.volume() - 1.0).abs() < 1e-10);
}

#[test]
fn exactly_cospherical_points() {
    // All integer points on the sphere x² + y² + z² = 25² (exactly co-spherical), plus the centre.
    let r2 = 625i64;
    let mut pts = Vec::new();
    for x in -25i64..=25 {
        for y in -25i64..=25 {
            let z2 = r2 - x * x - y * y;
            if z2 < 0 {
                continue;
            }
            let z = (z2 as f64).sqrt().round() as i64;
            if z * z == z2 {
                pts.push(Vec3::new(x as f64, y as f64, z as f64));
                if z != 0 {
                    pts.push(Vec3::new(x as f64, y as f64, -z as f64));
                }
            }
        }
    }
    assert!(pts.len() > 100);
    let dt = Delaunay::build(&pts).unwrap();
    assert_valid(&pts, &dt);
    assert!((dt.volume() - hull_volume(&pts, &dt)).abs() < 1e-9 * dt.volume());
    // With the centre: still valid, and every tet's circumsphere is empty.
    pts.push(Vec3::zeros());
    let dt = Delaunay::build(&pts).unwrap();
    assert_valid(&pts, &dt);
}

#[test]
fn duplicates_are_rejected_with_both_indices() {
    let mut pts = random_cube(100, 5);
    pts.push(pts[42]);
    let e = Delaunay::build(&pts).unwrap_err();
    assert!(matches!(e, ldpm::Error::Geometry(_)));
    let msg = e.to_string();
    assert!(msg.contains("42") && msg.contains("100"), "{msg}");
    // Through incremental insertion too, and the triangulation is left unchanged.
    let mut dt = Delaunay::build(&pts[..100]).unwrap();
    let before = dt.tets().to_vec();
    let msg = dt
        .insert(&[Vec3::new(2.0, 2.0, 2.0), pts[7]])
        .unwrap_err()
        .to_string();
    assert!(msg.contains("7") && msg.contains("101"), "{msg}");
    assert_eq!(dt.tets(), &before[..]);
    assert_eq!(dt.n_points(), 100);
}

#[test]
fn too_few_or_coplanar_points_are_errors() {
    assert!(Delaunay::build(&random_cube(3, 1)).is_err());
    assert!(Delaunay::build(&[]).is_err());
    let plane: Vec<Vec3> = random_cube(50, 2)
        .iter()
        .map(|p| Vec3::new(p.x, p.y, 0.5))
        .collect();
    assert!(Delaunay::build(&plane).is_err());
    let line: Vec<Vec3> = (0..20)
        .map(|i| Vec3::new(i as f64, 2.0 * i as f64, 0.0))
        .collect();
    assert!(Delaunay::build(&line).is_err());
}

#[test]
fn output_is_deterministic_and_insertion_independent() {
    let pts = box_with_face_grid(10.0, 10.0, 10.0, 1.0, 400, 11);
    let a = Delaunay::build(&pts).unwrap();
    let b = Delaunay::build(&pts).unwrap();
    assert_eq!(a.tets(), b.tets());
    assert_eq!(a.neighbors(), b.neighbors());
    // The perturbed Delaunay triangulation is unique: inserting the last 300 points afterwards
    // gives the same set of tets (degenerate grid included).
    let k = pts.len() - 300;
    let mut c = Delaunay::build(&pts[..k]).unwrap();
    let range = c.insert(&pts[k..]).unwrap();
    assert_eq!(range, k..pts.len());
    assert_valid(&pts, &c);
    assert_eq!(canonical(c.tets()), canonical(a.tets()));
}

#[test]
fn neighbours_are_opposite_faces() {
    let pts = random_cube(500, 9);
    let dt = Delaunay::build(&pts).unwrap();
    for (t, nb) in dt.neighbors().iter().enumerate() {
        for i in 0..4 {
            if nb[i] == NO_NEIGHBOR {
                continue;
            }
            let o = dt.tets()[nb[i] as usize];
            let v = dt.tets()[t];
            let shared = v.iter().filter(|x| o.contains(x)).count();
            assert_eq!(shared, 3);
            assert!(!o.contains(&v[i]));
        }
    }
    // Hull faces point outward: the cube's centre is behind every one.
    let c = Vec3::new(0.5, 0.5, 0.5);
    for f in dt.hull_faces() {
        assert!(
            orient3d(
                &pts[f[0] as usize],
                &pts[f[1] as usize],
                &pts[f[2] as usize],
                &c
            ) < 0.0
        );
    }
}

/// Reference counts from TetGen on the same point sets (TetGen run through the `tritet` crate,
/// docs/performance-delaunay.md: uniform random points in the unit cube, ChaCha8 seed 1; TetGen
/// gave 66 597 tets for 10⁴ points and 671 895 for 10⁵). Random points are in general position,
/// so the Delaunay tetrahedralization is unique and these counts are a property of the point set:
/// a lost hull tet would show here.
#[test]
fn tet_count_matches_tetgen_10k() {
    let pts = random_cube(10_000, 1);
    let dt = Delaunay::build(&pts).unwrap();
    assert_eq!(dt.tets().len(), 66_597);
}

#[test]
#[ignore = "about 1 s"]
fn tet_count_matches_tetgen_100k() {
    let pts = random_cube(100_000, 1);
    let dt = Delaunay::build(&pts).unwrap();
    assert_eq!(dt.tets().len(), 671_895);
}

#[test]
#[ignore = "about 1-2 s: 100k points, local Delaunay and topology checks"]
fn random_100k_valid() {
    let pts = random_cube(100_000, 2);
    let dt = Delaunay::build(&pts).unwrap();
    assert!(check_topology(pts.len(), dt.tets(), Some(dt.neighbors())));
    assert!(check_geometry(&pts, dt.tets(), 1e-12));
    assert!(check_delaunay_local(&pts, dt.tets(), dt.neighbors()));
    assert!((dt.volume() - hull_volume(&pts, &dt)).abs() < 1e-10);
}

// ---------------------------------------------------------------------------------------------
// Non-convex regions (the conforming route of docs/meshing.md): L-shaped box, box with a slot
// narrower than the node spacing, prism with a rounded-tip notch. Regions and their surface
// nodes are defined here.
// ---------------------------------------------------------------------------------------------

use ldpm::geometry::region::{sagitta, tetrahedralize_region, RecoveryOptions, Region};

/// Piece of a region's boundary.
#[derive(Clone, Copy)]
enum Piece {
    /// Axis-aligned rectangle: normal axis `n`, at coordinate `c`, spanning `lo..hi` on the other
    /// two axes (in increasing axis order).
    Rect {
        n: usize,
        c: f64,
        lo: [f64; 2],
        hi: [f64; 2],
    },
    /// Half cylinder along y: centre (x0, z0), radius r, the half with z ≥ z0, y in [0, ly].
    HalfCyl { x0: f64, z0: f64, r: f64, ly: f64 },
}

fn others(n: usize) -> [usize; 2] {
    match n {
        0 => [1, 2],
        1 => [0, 2],
        _ => [0, 1],
    }
}

impl Piece {
    fn closest(&self, p: &Vec3) -> Vec3 {
        match *self {
            Piece::Rect { n, c, lo, hi } => {
                let [a, b] = others(n);
                let mut q = *p;
                q[n] = c;
                q[a] = p[a].clamp(lo[0], hi[0]);
                q[b] = p[b].clamp(lo[1], hi[1]);
                q
            }
            Piece::HalfCyl { x0, z0, r, ly } => {
                let (dx, dz) = (p.x - x0, p.z - z0);
                let th = if dz >= 0.0 || (dx == 0.0 && dz == 0.0) {
                    dz.atan2(dx).max(0.0)
                } else if dx >= 0.0 {
                    0.0
                } else {
                    std::f64::consts::PI
                };
                let th = if dz >= 0.0 && dx == 0.0 && dz == 0.0 {
                    std::f64::consts::FRAC_PI_2
                } else {
                    th
                };
                Vec3::new(x0 + r * th.cos(), p.y.clamp(0.0, ly), z0 + r * th.sin())
            }
        }
    }
}

struct PolyRegion {
    inside: fn(&Vec3) -> bool,
    /// Whether a boundary point found by a piece's projection is really on the boundary
    /// (false for projections landing in an opening cut into that piece).
    on_boundary: fn(&Vec3) -> bool,
    pieces: Vec<Piece>,
    volume: f64,
}

impl Region for PolyRegion {
    fn contains(&self, p: &Vec3) -> bool {
        (self.inside)(p)
    }
    fn closest_surface_point(&self, p: &Vec3) -> Vec3 {
        let mut best = (f64::INFINITY, *p);
        for pc in &self.pieces {
            let q = pc.closest(p);
            if !(self.on_boundary)(&q) {
                continue;
            }
            let d = (q - p).norm();
            if d < best.0 {
                best = (d, q);
            }
        }
        best.1
    }
}

/// Surface nodes: a grid of spacing ≤ h on every rectangle (edges included), arcs sampled at
/// `arc_h`, filtered by `on_boundary`, deduplicated; then interior nodes on a jittered grid.
fn sample_region(reg: &PolyRegion, h: f64, arc_h: f64, bbox: [f64; 3], seed: u64) -> Vec<Vec3> {
    let mut surf: Vec<Vec3> = Vec::new();
    for pc in &reg.pieces {
        match *pc {
            Piece::Rect { n, c, lo, hi } => {
                let [a, b] = others(n);
                let na = ((hi[0] - lo[0]) / h).ceil().max(1.0) as usize;
                let nb = ((hi[1] - lo[1]) / h).ceil().max(1.0) as usize;
                for i in 0..=na {
                    for j in 0..=nb {
                        let mut q = Vec3::zeros();
                        q[n] = c;
                        q[a] = lo[0] + (hi[0] - lo[0]) * i as f64 / na as f64;
                        q[b] = lo[1] + (hi[1] - lo[1]) * j as f64 / nb as f64;
                        surf.push(q);
                    }
                }
            }
            Piece::HalfCyl { x0, z0, r, ly } => {
                let nt = (std::f64::consts::PI * r / arc_h).ceil() as usize;
                let ny = (ly / h).ceil() as usize;
                for i in 0..=nt {
                    let th = std::f64::consts::PI * i as f64 / nt as f64;
                    for j in 0..=ny {
                        surf.push(Vec3::new(
                            x0 + r * th.cos(),
                            ly * j as f64 / ny as f64,
                            z0 + r * th.sin(),
                        ));
                    }
                }
            }
        }
    }
    // Keep boundary points, drop grid points too close to an already kept one (shared edges,
    // grid points next to a notch profile): first come first kept, arcs and walls are listed
    // before the faces they cut.
    let mut kept: Vec<Vec3> = Vec::new();
    for q in surf {
        if !(reg.on_boundary)(&q) {
            continue;
        }
        if kept.iter().any(|k| (k - q).norm() < 0.3 * arc_h.min(h)) {
            continue;
        }
        kept.push(q);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = [
        (bbox[0] / h).round() as usize,
        (bbox[1] / h).round() as usize,
        (bbox[2] / h).round() as usize,
    ];
    for i in 0..n[0] {
        for j in 0..n[1] {
            for k in 0..n[2] {
                let q = Vec3::new(
                    (i as f64 + 0.5 + 0.5 * (rng.random::<f64>() - 0.5)) * h,
                    (j as f64 + 0.5 + 0.5 * (rng.random::<f64>() - 0.5)) * h,
                    (k as f64 + 0.5 + 0.5 * (rng.random::<f64>() - 0.5)) * h,
                );
                if reg.contains(&q) && (reg.closest_surface_point(&q) - q).norm() > 0.3 * h {
                    kept.push(q);
                }
            }
        }
    }
    kept
}

fn rect(n: usize, c: f64, lo: [f64; 2], hi: [f64; 2]) -> Piece {
    Piece::Rect { n, c, lo, hi }
}

/// Checks of a recovered region mesh against the region itself (independent of the sampling the
/// recovery uses: edges are sampled 10× denser here).
fn assert_region_mesh(reg: &PolyRegion, pts: &[Vec3], tets: &[[u32; 4]], tol: f64, fine: f64) {
    let topo = topology_report(pts.len(), tets, None);
    assert!(topo.is_ok(), "{topo:?}");
    let geo = geometry_report(pts, tets, 1e-12);
    assert!(geo.is_ok(), "{geo:?}");
    let rel = (geo.total_volume - reg.volume).abs() / reg.volume;
    assert!(
        rel < 5e-3,
        "volume {} vs {} (rel {rel})",
        geo.total_volume,
        reg.volume
    );
    assert_inside(reg, pts, tets, tol, fine);
}

/// Every centroid inside, no edge sample (spacing `fine`) outside by more than `tol`.
fn assert_inside(reg: &dyn Region, pts: &[Vec3], tets: &[[u32; 4]], tol: f64, fine: f64) {
    for t in tets {
        let p: Vec<Vec3> = t.iter().map(|&i| pts[i as usize]).collect();
        let c = (p[0] + p[1] + p[2] + p[3]) / 4.0;
        assert!(reg.contains(&c), "centroid {c:?} outside");
        for i in 0..4 {
            for j in i + 1..4 {
                let n = ((p[j] - p[i]).norm() / fine).ceil() as usize;
                for k in 1..n {
                    let q = p[i] + (p[j] - p[i]) * (k as f64 / n as f64);
                    if !reg.contains(&q) {
                        let d = (reg.closest_surface_point(&q) - q).norm();
                        assert!(
                            d <= tol + 1e-12,
                            "edge {i}-{j} of {t:?} leaves the region by {d}"
                        );
                    }
                }
            }
        }
    }
}

fn l_region() -> PolyRegion {
    PolyRegion {
        inside: |p| {
            (0.0..=2.0).contains(&p.x)
                && (0.0..=2.0).contains(&p.y)
                && (0.0..=1.0).contains(&p.z)
                && !(p.x > 1.0 && p.y > 1.0)
        },
        on_boundary: |_| true,
        pieces: vec![
            rect(0, 1.0, [1.0, 0.0], [2.0, 1.0]), // re-entrant faces first
            rect(1, 1.0, [1.0, 0.0], [2.0, 1.0]),
            rect(2, 0.0, [0.0, 0.0], [2.0, 1.0]),
            rect(2, 0.0, [0.0, 1.0], [1.0, 2.0]),
            rect(2, 1.0, [0.0, 0.0], [2.0, 1.0]),
            rect(2, 1.0, [0.0, 1.0], [1.0, 2.0]),
            rect(1, 0.0, [0.0, 0.0], [2.0, 1.0]),
            rect(0, 0.0, [0.0, 0.0], [2.0, 1.0]),
            rect(0, 2.0, [0.0, 0.0], [1.0, 1.0]),
            rect(1, 2.0, [0.0, 0.0], [1.0, 1.0]),
        ],
        volume: 3.0,
    }
}

#[test]
fn l_shaped_box() {
    let reg = l_region();
    let pts = sample_region(&reg, 0.2, 0.2, [2.0, 2.0, 1.0], 1);
    let opt = RecoveryOptions::new(0.05, 0.0);
    let (all, tets, rep) = tetrahedralize_region(&pts, &reg, &opt).unwrap();
    assert_eq!(all.len(), pts.len() + rep.added_nodes);
    assert_eq!(&all[..pts.len()], &pts[..]);
    assert_eq!(*rep.violations_per_round.last().unwrap(), 0);
    assert_region_mesh(&reg, &all, &tets, 0.0, 0.005);
    // The L is a ball: Euler characteristic 1, sphere boundary.
    assert!(topology_report(all.len(), &tets, None).is_ball());
}

fn slot_region() -> PolyRegion {
    // Box 4 × 2 × 2 with a slot 0.1 wide (x in [1.95, 2.05]) cut from the top down to z = 0.8.
    PolyRegion {
        inside: |p| {
            (0.0..=4.0).contains(&p.x)
                && (0.0..=2.0).contains(&p.y)
                && (0.0..=2.0).contains(&p.z)
                && !((p.x - 2.0).abs() < 0.05 && p.z > 0.8)
        },
        on_boundary: |_| true,
        pieces: vec![
            rect(0, 1.95, [0.0, 0.8], [2.0, 2.0]),
            rect(0, 2.05, [0.0, 0.8], [2.0, 2.0]),
            rect(2, 0.8, [1.95, 0.0], [2.05, 2.0]),
            rect(2, 0.0, [0.0, 0.0], [4.0, 2.0]),
            rect(2, 2.0, [0.0, 0.0], [1.95, 2.0]),
            rect(2, 2.0, [2.05, 0.0], [4.0, 2.0]),
            rect(1, 0.0, [0.0, 0.0], [4.0, 0.8]),
            rect(1, 0.0, [0.0, 0.8], [1.95, 2.0]),
            rect(1, 0.0, [2.05, 0.8], [4.0, 2.0]),
            rect(1, 2.0, [0.0, 0.0], [4.0, 0.8]),
            rect(1, 2.0, [0.0, 0.8], [1.95, 2.0]),
            rect(1, 2.0, [2.05, 0.8], [4.0, 2.0]),
            rect(0, 0.0, [0.0, 0.0], [2.0, 2.0]),
            rect(0, 4.0, [0.0, 0.0], [2.0, 2.0]),
        ],
        volume: 16.0 - 0.1 * 2.0 * 1.2,
    }
}

/// Does the xz-projection of triangle `t` overlap the open rectangle (x0, x1) × (z0, +∞) with
/// positive area? (Sutherland–Hodgman clipping.)
fn tri_hits_slot(t: [(f64, f64); 3], x0: f64, x1: f64, z0: f64) -> bool {
    let mut poly: Vec<(f64, f64)> = t.to_vec();
    let planes: [(f64, f64, f64); 3] = [(1.0, 0.0, x0), (-1.0, 0.0, -x1), (0.0, 1.0, z0)];
    for (a, b, c) in planes {
        let f = |p: &(f64, f64)| a * p.0 + b * p.1 - c;
        let mut out = Vec::new();
        for i in 0..poly.len() {
            let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
            let (fp, fq) = (f(&p), f(&q));
            if fp >= 0.0 {
                out.push(p);
            }
            if (fp >= 0.0) != (fq >= 0.0) {
                let s = fp / (fp - fq);
                out.push((p.0 + s * (q.0 - p.0), p.1 + s * (q.1 - p.1)));
            }
        }
        poly = out;
        if poly.len() < 3 {
            return false;
        }
    }
    let mut area = 0.0;
    for i in 0..poly.len() {
        let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
        area += p.0 * q.1 - q.0 * p.1;
    }
    area.abs() / 2.0 > 1e-12
}

#[test]
fn slot_narrower_than_node_spacing_stays_open() {
    let reg = slot_region();
    let h = 0.25; // node spacing 2.5 × the slot width
    let pts = sample_region(&reg, h, h, [4.0, 2.0, 2.0], 2);
    // The plain Delaunay bridges the slot.
    let dt = Delaunay::build(&pts).unwrap();
    let bridges = |pts: &[Vec3], tets: &[[u32; 4]]| {
        tets.iter()
            .filter(|t| {
                let q: Vec<(f64, f64)> = t
                    .iter()
                    .map(|&i| (pts[i as usize].x, pts[i as usize].z))
                    .collect();
                (0..4).any(|skip| {
                    let tri: Vec<(f64, f64)> =
                        (0..4).filter(|&k| k != skip).map(|k| q[k]).collect();
                    tri_hits_slot([tri[0], tri[1], tri[2]], 1.95, 2.05, 0.8)
                })
            })
            .count()
    };
    assert!(bridges(&pts, dt.tets()) > 0);
    let opt = RecoveryOptions::new(0.025, 0.0);
    let (all, tets, rep) = tetrahedralize_region(&pts, &reg, &opt).unwrap();
    assert!(rep.added_nodes > 0);
    assert_eq!(*rep.violations_per_round.last().unwrap(), 0);
    assert_region_mesh(&reg, &all, &tets, 0.0, 0.005);
    // Deterministic: same input, same nodes and tets in the same order.
    let (all2, tets2, rep2) = tetrahedralize_region(&pts, &reg, &opt).unwrap();
    assert_eq!(all, all2);
    assert_eq!(tets, tets2);
    assert_eq!(rep, rep2);
    // Exact geometric check: no tet's projection overlaps the slot's cross-section.
    assert_eq!(bridges(&all, &tets), 0);
    assert!(topology_report(all.len(), &tets, None).is_ball());
}

#[test]
fn convex_box_region_needs_no_recovery() {
    // A plain box: every Delaunay tet is inside, nothing is added, the box is filled exactly.
    let reg = PolyRegion {
        inside: |p| {
            (0.0..=2.0).contains(&p.x) && (0.0..=1.0).contains(&p.y) && (0.0..=1.0).contains(&p.z)
        },
        on_boundary: |_| true,
        pieces: vec![
            rect(0, 0.0, [0.0, 0.0], [1.0, 1.0]),
            rect(0, 2.0, [0.0, 0.0], [1.0, 1.0]),
            rect(1, 0.0, [0.0, 0.0], [2.0, 1.0]),
            rect(1, 1.0, [0.0, 0.0], [2.0, 1.0]),
            rect(2, 0.0, [0.0, 0.0], [2.0, 1.0]),
            rect(2, 1.0, [0.0, 0.0], [2.0, 1.0]),
        ],
        volume: 2.0,
    };
    let pts = sample_region(&reg, 0.25, 0.25, [2.0, 1.0, 1.0], 4);
    let (all, tets, rep) =
        tetrahedralize_region(&pts, &reg, &RecoveryOptions::new(0.05, 0.0)).unwrap();
    assert_eq!(
        (rep.added_nodes, rep.rounds, rep.removed_outside),
        (0, 1, 0)
    );
    assert_eq!(tets, Delaunay::build(&pts).unwrap().tets());
    assert_eq!(all.len(), pts.len());
    let v: f64 = geometry_report(&all, &tets, 1e-12).total_volume;
    assert!((v - 2.0).abs() < 1e-10 * 2.0);
}

#[test]
fn prism_with_rounded_notch() {
    // Prism 4 × 1 × 2; notch from the bottom: |x − 2| < 0.1 up to z = 0.5, tip a half cylinder
    // of radius 0.1 centred at (x, z) = (2, 0.5).
    fn in_notch_by(p: &Vec3, m: f64) -> bool {
        ((p.x - 2.0).abs() < 0.1 - m && p.z < 0.5)
            || ((p.x - 2.0).powi(2) + (p.z - 0.5).powi(2) < (0.1 - m) * (0.1 - m))
    }
    fn in_notch(p: &Vec3) -> bool {
        in_notch_by(p, 0.0)
    }
    let r = 0.1;
    let reg = PolyRegion {
        inside: |p| {
            (0.0..=4.0).contains(&p.x)
                && (0.0..=1.0).contains(&p.y)
                && (0.0..=2.0).contains(&p.z)
                && !in_notch(p)
        },
        // Projections onto the outer faces that land in the notch opening are not on the surface
        // (with a margin: the walls and the arc themselves are).
        on_boundary: |q| !in_notch_by(q, 1e-9),
        pieces: vec![
            Piece::HalfCyl {
                x0: 2.0,
                z0: 0.5,
                r,
                ly: 1.0,
            },
            rect(0, 1.9, [0.0, 0.0], [1.0, 0.5]),
            rect(0, 2.1, [0.0, 0.0], [1.0, 0.5]),
            rect(2, 0.0, [0.0, 0.0], [4.0, 1.0]),
            rect(2, 2.0, [0.0, 0.0], [4.0, 1.0]),
            rect(1, 0.0, [0.0, 0.0], [4.0, 2.0]),
            rect(1, 1.0, [0.0, 0.0], [4.0, 2.0]),
            rect(0, 0.0, [0.0, 0.0], [1.0, 2.0]),
            rect(0, 4.0, [0.0, 0.0], [1.0, 2.0]),
        ],
        volume: 8.0 - (0.2 * 0.5 + std::f64::consts::PI * r * r / 2.0),
    };
    let (h, arc_h) = (0.2, 0.05);
    let pts = sample_region(&reg, h, arc_h, [4.0, 1.0, 2.0], 3);
    // The tip's arc chords (≤ arc_h long) sag by at most arc_h²/8R; allow twice that.
    let tol = 2.0 * sagitta(arc_h, r);
    let opt = RecoveryOptions::new(0.02, tol);
    let (all, tets, rep) = tetrahedralize_region(&pts, &reg, &opt).unwrap();
    assert!(rep.max_excursion <= tol);
    assert_region_mesh(&reg, &all, &tets, tol, 0.002);
    assert!(topology_report(all.len(), &tets, None).is_ball());
}

/// A rotated box with nodes on its faces: the faces are planar only up to round-off.
fn rotated_box_nodes(seed: u64) -> (Vec<Vec3>, f64) {
    let (a, b, c) = (4.0, 3.0, 2.0);
    let pts = box_with_face_grid(a, b, c, 0.25, 800, seed);
    let rot = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1);
    (
        pts.iter()
            .map(|p| rot * p + Vec3::new(0.1, 0.2, 0.3))
            .collect(),
        a * b * c,
    )
}

#[test]
fn rotated_box_flat_slivers_are_mostly_peeled() {
    let (pts, v) = rotated_box_nodes(5);
    let dt = Delaunay::build(&pts).unwrap();
    assert!(check_delaunay_local(&pts, dt.tets(), dt.neighbors()));
    // Round-off makes the faces slightly non-planar: the exact hull carries slivers.
    let geo = geometry_report(&pts, dt.tets(), 1e-12);
    assert!(geo.non_positive.is_empty());
    assert!(!geo.flat.is_empty());
    let (tets, rep) = remove_flat_tets(&pts, dt.tets(), 1e-12, false);
    assert_eq!(rep.removed + rep.remaining, geo.flat.len());
    assert_eq!(tets.len(), dt.tets().len() - rep.removed);
    // Known limitation: slivers whose removal would pinch the boundary stay (a few %).
    assert!(
        rep.remaining * 20 < geo.flat.len(),
        "{rep:?} of {}",
        geo.flat.len()
    );
    let after = geometry_report(&pts, &tets, 1e-12);
    assert_eq!(after.flat.len(), rep.remaining);
    assert!(
        (after.total_volume - v).abs() < 1e-10 * v,
        "{}",
        after.total_volume
    );
    let topo = topology_report(pts.len(), &tets, None);
    assert!(topo.is_ball(), "{topo:?}");
    assert_eq!(topo.n_vertices, pts.len());
    // Allowing zero-volume pinches of the boundary removes (nearly) all of them, keeping every
    // node and the volume.
    let (tets, rep) = remove_flat_tets(&pts, dt.tets(), 1e-12, true);
    let after = geometry_report(&pts, &tets, 1e-12);
    assert_eq!(after.flat.len(), rep.remaining);
    assert!(
        rep.remaining * 200 < geo.flat.len(),
        "{rep:?} of {}",
        geo.flat.len()
    );
    assert!((after.total_volume - v).abs() < 1e-10 * v);
    let topo = topology_report(pts.len(), &tets, None);
    assert!(topo.is_ok(), "{topo:?}");
    assert_eq!(topo.n_vertices, pts.len());
}

#[test]
fn slot_with_spacing_one_and_a_half_widths() {
    let reg = slot_region();
    let pts = sample_region(&reg, 0.15, 0.15, [4.0, 2.0, 2.0], 8);
    let opt = RecoveryOptions::new(0.025, 0.0);
    let (all, tets, rep) = tetrahedralize_region(&pts, &reg, &opt).unwrap();
    assert_eq!(*rep.violations_per_round.last().unwrap(), 0);
    assert_region_mesh(&reg, &all, &tets, 0.0, 0.01);
}

/// Thick tube: outer radius 1, hole radius 0.4, height 1 (axis z). The hole's surface is concave
/// for the material, so straight chords between its nodes dip into the hole.
struct Tube;
const TUBE_RO: f64 = 1.0;
const TUBE_RI: f64 = 0.4;

impl Region for Tube {
    fn contains(&self, p: &Vec3) -> bool {
        let r = p.x.hypot(p.y);
        (TUBE_RI..=TUBE_RO).contains(&r) && (0.0..=1.0).contains(&p.z)
    }
    fn closest_surface_point(&self, p: &Vec3) -> Vec3 {
        let r = p.x.hypot(p.y);
        let (ux, uy) = if r > 0.0 {
            (p.x / r, p.y / r)
        } else {
            (1.0, 0.0)
        };
        let z = p.z.clamp(0.0, 1.0);
        let rc = r.clamp(TUBE_RI, TUBE_RO);
        let cands = [
            Vec3::new(TUBE_RO * ux, TUBE_RO * uy, z),
            Vec3::new(TUBE_RI * ux, TUBE_RI * uy, z),
            Vec3::new(rc * ux, rc * uy, 0.0),
            Vec3::new(rc * ux, rc * uy, 1.0),
        ];
        let mut best = cands[0];
        for c in cands {
            if (c - p).norm() < (best - p).norm() {
                best = c;
            }
        }
        best
    }
}

#[test]
fn tube_with_concave_hole_surface() {
    let h: f64 = 0.1;
    let mut pts = Vec::new();
    let nz = (1.0 / h).round() as usize;
    // Rings on both cylinders at every level (angles staggered level by level), and rings on the
    // two annuli.
    for (r, phase) in [(TUBE_RO, 0.0), (TUBE_RI, 0.3)] {
        let nt = (2.0 * std::f64::consts::PI * r / h).ceil() as usize;
        for k in 0..=nz {
            let z = k as f64 / nz as f64;
            for i in 0..nt {
                let th = 2.0 * std::f64::consts::PI * (i as f64 + phase + 0.5 * (k % 2) as f64)
                    / nt as f64;
                pts.push(Vec3::new(r * th.cos(), r * th.sin(), z));
            }
        }
    }
    let nr = ((TUBE_RO - TUBE_RI) / h).round() as usize;
    for z in [0.0, 1.0] {
        for j in 1..nr {
            let r = TUBE_RI + (TUBE_RO - TUBE_RI) * j as f64 / nr as f64;
            let nt = (2.0 * std::f64::consts::PI * r / h).ceil() as usize;
            for i in 0..nt {
                let th = 2.0 * std::f64::consts::PI * (i as f64 + 0.25 * j as f64) / nt as f64;
                pts.push(Vec3::new(r * th.cos(), r * th.sin(), z));
            }
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let n = (2.0 / h) as i64;
    for i in -n..=n {
        for j in -n..=n {
            for k in 0..nz {
                let q = Vec3::new(
                    (i as f64 + 0.5 * (rng.random::<f64>() - 0.5)) * h,
                    (j as f64 + 0.5 * (rng.random::<f64>() - 0.5)) * h,
                    (k as f64 + 0.5 + 0.5 * (rng.random::<f64>() - 0.5)) * h,
                );
                if Tube.contains(&q) && (Tube.closest_surface_point(&q) - q).norm() > 0.3 * h {
                    pts.push(q);
                }
            }
        }
    }
    // Chords between neighbouring hole nodes (about h apart) sag by about h²/8R. Ask for half
    // of that, so that the hole surface must be refined by the recovery.
    let tol = 0.5 * sagitta(h, TUBE_RI);
    let opt = RecoveryOptions::new(0.02, tol);
    let (all, tets, rep) = tetrahedralize_region(&pts, &Tube, &opt).unwrap();
    assert!(rep.added_nodes > 0);
    assert!(rep.max_excursion <= tol);
    let geo = geometry_report(&all, &tets, 1e-12);
    assert!(geo.is_ok(), "{geo:?}");
    let v = std::f64::consts::PI * (TUBE_RO * TUBE_RO - TUBE_RI * TUBE_RI);
    assert!(
        (geo.total_volume - v).abs() < 5e-3 * v,
        "{} vs {v}",
        geo.total_volume
    );
    let topo = topology_report(all.len(), &tets, None);
    assert!(topo.is_ok(), "{topo:?}");
    // A solid torus: χ = V − E + F − T = 0, boundary a torus surface, χ_b = 0.
    assert_eq!((topo.euler, topo.boundary_euler), (0, 0));
    for t in &tets {
        let c = t.iter().map(|&i| all[i as usize]).sum::<Vec3>() / 4.0;
        assert!(Tube.contains(&c));
        for i in 0..4 {
            for j in i + 1..4 {
                let (a, b) = (all[t[i] as usize], all[t[j] as usize]);
                for s in 1..20 {
                    let q = a + (b - a) * (s as f64 / 20.0);
                    if !Tube.contains(&q) {
                        assert!((Tube.closest_surface_point(&q) - q).norm() <= tol + 1e-12);
                    }
                }
            }
        }
    }
}

/// A region rotated and shifted: its planar faces are planar only up to round-off.
struct Rotated<'a> {
    inner: &'a PolyRegion,
    rot: nalgebra::Rotation3<f64>,
    shift: Vec3,
}

impl Region for Rotated<'_> {
    fn contains(&self, p: &Vec3) -> bool {
        self.inner
            .contains(&(self.rot.inverse() * (p - self.shift)))
    }
    fn closest_surface_point(&self, p: &Vec3) -> Vec3 {
        let q = self
            .inner
            .closest_surface_point(&(self.rot.inverse() * (p - self.shift)));
        self.rot * q + self.shift
    }
}

#[test]
fn rotated_l_shape() {
    let l = l_region();
    let reg = Rotated {
        inner: &l,
        rot: nalgebra::Rotation3::from_euler_angles(0.4, 0.9, -0.2),
        shift: Vec3::new(3.0, -1.0, 0.5),
    };
    let pts: Vec<Vec3> = sample_region(&l, 0.2, 0.2, [2.0, 2.0, 1.0], 1)
        .iter()
        .map(|p| reg.rot * p + reg.shift)
        .collect();
    // Round-off: allow 1e-12 excursions.
    let opt = RecoveryOptions::new(0.05, 1e-12);
    let (all, tets, rep) = tetrahedralize_region(&pts, &reg, &opt).unwrap();
    let geo = geometry_report(&all, &tets, 1e-12);
    assert!(geo.non_positive.is_empty());
    assert_eq!(geo.flat.len(), rep.flat_remaining);
    assert!(
        rep.flat_remaining * 20 <= rep.flat_removed.max(1),
        "{rep:?}"
    );
    assert!((geo.total_volume - 3.0).abs() < 5e-3 * 3.0);
    assert!(topology_report(all.len(), &tets, None).is_ok());
    assert_inside(&reg, &all, &tets, 1e-9, 0.005);
}

#[test]
fn cylinder_surface_nodes_give_no_flat_tets() {
    // LDPM cylinder layout: rings of nodes on the lateral surface at aligned angles (exactly
    // planar rectangles between generators), rings on the two end disks, random interior.
    let (r, hgt, h) = (1.0f64, 2.0f64, 0.2f64);
    let nt = (2.0 * std::f64::consts::PI * r / h).ceil() as usize;
    let nz = (hgt / h).round() as usize;
    let mut pts = Vec::new();
    for k in 0..=nz {
        let z = hgt * k as f64 / nz as f64;
        for i in 0..nt {
            let th = 2.0 * std::f64::consts::PI * i as f64 / nt as f64;
            pts.push(Vec3::new(r * th.cos(), r * th.sin(), z));
        }
    }
    let nr = (r / h).round() as usize;
    for z in [0.0, hgt] {
        pts.push(Vec3::new(0.0, 0.0, z));
        for j in 1..nr {
            let rr = r * j as f64 / nr as f64;
            let m = (2.0 * std::f64::consts::PI * rr / h).ceil() as usize;
            for i in 0..m {
                let th = 2.0 * std::f64::consts::PI * i as f64 / m as f64;
                pts.push(Vec3::new(rr * th.cos(), rr * th.sin(), z));
            }
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    while pts.len() < 3000 {
        let q = Vec3::new(
            2.0 * rng.random::<f64>() - 1.0,
            2.0 * rng.random::<f64>() - 1.0,
            hgt * rng.random::<f64>(),
        );
        if q.x.hypot(q.y) < 0.9 * r && q.z > 0.1 && q.z < hgt - 0.1 {
            pts.push(q);
        }
    }
    let dt = Delaunay::build(&pts).unwrap();
    assert_valid(&pts, &dt);
    // The hull is the inscribed prism over the nt-gon: area nt/2 · r² sin(2π/nt).
    let area = nt as f64 / 2.0 * r * r * (2.0 * std::f64::consts::PI / nt as f64).sin();
    assert!((dt.volume() - area * hgt).abs() < 1e-10 * area * hgt);
}
