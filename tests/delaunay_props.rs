//! Property tests of the Delaunay tetrahedralization (formulation §3.1): empty circumspheres by
//! brute force on random sets up to 2000 points, on degenerate lattice subsets and on
//! co-planar face nodes; exact convex hull; insertion-order independence.

use ldpm::geometry::delaunay::Delaunay;
use ldpm::geometry::predicates::{orient3d, tet_volume};
use ldpm::geometry::validate::*;
use ldpm::math::Vec3;
use proptest::prelude::*;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

fn check_all(pts: &[Vec3]) -> Result<(), TestCaseError> {
    let dt = Delaunay::build(pts).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let topo = topology_report(pts.len(), dt.tets(), Some(dt.neighbors()));
    prop_assert!(topo.is_ball(), "{:?}", topo);
    prop_assert_eq!(topo.n_vertices, pts.len());
    let geo = geometry_report(pts, dt.tets(), 1e-12);
    prop_assert!(geo.is_ok(), "{:?}", geo);
    let bf = delaunay_report_brute(pts, dt.tets());
    prop_assert!(
        bf.is_ok(),
        "{:?}",
        &bf.violations[..bf.violations.len().min(5)]
    );
    prop_assert!(check_delaunay_local(pts, dt.tets(), dt.neighbors()));
    // Exact convex hull: every point on or behind every hull face; hull encloses Σ tet volumes.
    let hull = dt.hull_faces();
    let o = Vec3::zeros();
    let mut hv = 0.0;
    for f in &hull {
        let (a, b, c) = (
            &pts[f[0] as usize],
            &pts[f[1] as usize],
            &pts[f[2] as usize],
        );
        hv += tet_volume(&o, a, b, c);
        for p in pts {
            prop_assert!(orient3d(a, b, c, p) <= 0.0);
        }
    }
    prop_assert!((hv - dt.volume()).abs() <= 1e-9 * dt.volume().abs().max(1.0));
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

    /// Uniform random points in a box, 4..2000 points.
    #[test]
    fn random_sets_are_delaunay(seed in any::<u64>(), n in 4usize..2000, sx in 0.1f64..100.0) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let pts: Vec<Vec3> = (0..n)
            .map(|_| Vec3::new(sx * rng.random::<f64>(), rng.random(), 3.0 * rng.random::<f64>()))
            .collect();
        // Four random points may be coplanar only with probability 0.
        check_all(&pts)?;
    }

    /// Random subsets of a small integer lattice: massively co-planar and co-spherical.
    #[test]
    fn lattice_subsets_are_delaunay(seed in any::<u64>(), m in 3usize..9, keep in 0.2f64..1.0) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut pts = Vec::new();
        for i in 0..m {
            for j in 0..m {
                for k in 0..m {
                    if rng.random::<f64>() < keep {
                        pts.push(Vec3::new(i as f64, j as f64, k as f64));
                    }
                }
            }
        }
        prop_assume!(pts.len() >= 4);
        match Delaunay::build(&pts) {
            Ok(_) => check_all(&pts)?,
            // Only a coplanar or collinear subset may be refused.
            Err(e) => prop_assert!(e.to_string().contains("coplanar") || e.to_string().contains("collinear")),
        }
    }

    /// Box corners, random nodes on the six planar faces and random interior points: the LDPM
    /// layout. The tets fill the box exactly.
    #[test]
    fn box_face_nodes_fill_the_box(seed in any::<u64>(), nf in 0usize..80, ni in 0usize..400) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (a, b, c) = (3.0, 2.0, 1.0);
        let mut pts: Vec<Vec3> = (0..8)
            .map(|i| Vec3::new(a * (i & 1) as f64, b * ((i >> 1) & 1) as f64, c * ((i >> 2) & 1) as f64))
            .collect();
        for f in 0..6 {
            let s = (f % 2) as f64;
            for _ in 0..nf {
                let (u, w): (f64, f64) = (rng.random(), rng.random());
                pts.push(match f / 2 {
                    0 => Vec3::new(a * s, b * u, c * w),
                    1 => Vec3::new(a * u, b * s, c * w),
                    _ => Vec3::new(a * u, b * w, c * s),
                });
            }
        }
        for _ in 0..ni {
            pts.push(Vec3::new(a * rng.random::<f64>(), b * rng.random::<f64>(), c * rng.random::<f64>()));
        }
        check_all(&pts)?;
        let dt = Delaunay::build(&pts).unwrap();
        prop_assert!((dt.volume() - a * b * c).abs() <= 1e-10 * a * b * c);
    }

    /// The perturbed Delaunay triangulation is unique: inserting a suffix of the points
    /// incrementally gives the same set of tets as one build.
    #[test]
    fn insertion_order_independent(seed in any::<u64>(), n in 10usize..600, split in 0.05f64..0.95) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        // Half lattice (degenerate), half random.
        let mut pts: Vec<Vec3> = Vec::new();
        for i in 0..n {
            if i % 2 == 0 {
                pts.push(Vec3::new(
                    rng.random_range(0..6) as f64,
                    rng.random_range(0..6) as f64,
                    rng.random_range(0..6) as f64,
                ));
            } else {
                pts.push(Vec3::new(5.0 * rng.random::<f64>(), 5.0 * rng.random::<f64>(), 5.0 * rng.random::<f64>()));
            }
        }
        pts.sort_by(|p, q| p.x.total_cmp(&q.x).then(p.y.total_cmp(&q.y)).then(p.z.total_cmp(&q.z)));
        pts.dedup();
        // Restore a scrambled order deterministically.
        let m = pts.len();
        let pts: Vec<Vec3> = (0..m).map(|i| pts[(i * 7919) % m]).collect();
        let k = ((m as f64 * split) as usize).max(4);
        let Ok(mut part) = Delaunay::build(&pts[..k]) else { return Ok(()); };
        part.insert(&pts[k..]).unwrap();
        let full = Delaunay::build(&pts).unwrap();
        let canon = |t: &[[u32; 4]]| {
            let mut v: Vec<[u32; 4]> = t.iter().map(|x| { let mut s = *x; s.sort_unstable(); s }).collect();
            v.sort_unstable();
            v
        };
        prop_assert_eq!(canon(part.tets()), canon(full.tets()));
    }
}
