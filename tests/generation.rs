//! Particle generation (formulation §1–2): size distribution statistics, specimens, surface
//! nodes and placement on the benchmark prism, determinism and error cases.

use ldpm::domain::{self, Cylinder, Dogbone, Domain, MeshDomain, MeshOptions, NotchedPrism, Prism};
use ldpm::math::Vec3;
use ldpm::nodes::NodeSet;
use ldpm::placement::{self, GenerationReport, PlacementOptions};
use ldpm::psd::{self, Fuller, MixDesign, SieveCurve, SizeDistribution};
use ldpm::Error;
use rand::rngs::ChaCha8Rng;
use rand::SeedableRng;
use std::f64::consts::PI;
use std::path::PathBuf;

fn sphere(d: f64) -> f64 {
    PI * d * d * d / 6.0
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ldpm-gen-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

// ---------------------------------------------------------------- size distribution (§1.3)

#[test]
fn ks_test_of_1e5_samples_against_the_cdf() {
    let f = Fuller::new(6.0, 12.0, 0.5).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    // A target volume that gives about 1e5 particles.
    let target = 1.0e5 * PI * f.mean_cube() / 6.0;
    let d = psd::sample(&f, target, &mut rng).unwrap();
    assert!(d.len() > 95_000, "{}", d.len());
    // Asymptotic Kolmogorov critical value at the 1 % level: 1.628 / sqrt(n).
    let (dn, crit) = ks_statistic(&f, d);
    assert!(dn < crit, "D_n = {dn}, critical {crit}");
}

#[test]
fn mean_particle_count_matches_n_within_one_percent() {
    // §1.3 example: d0 = 4, da = 8, n_F = 0.5, v_a = 0.72476 in a 100 mm cube, N ≈ 2518.
    let f = Fuller::new(4.0, 8.0, 0.5).unwrap();
    let v_a0 = psd::simulated_aggregate_volume(&f, 0.72476, 1.0e6);
    let n_expected = v_a0 / (PI * f.mean_cube() / 6.0);
    assert!((n_expected - 2518.0).abs() < 1.0);
    let runs = 40;
    let mut total = 0usize;
    for seed in 0..runs {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let d = psd::sample(&f, v_a0, &mut rng).unwrap();
        let v: f64 = d.iter().map(|&x| sphere(x)).sum();
        assert!(v <= v_a0 && v > v_a0 - sphere(8.0));
        total += d.len();
    }
    let mean = total as f64 / runs as f64;
    assert!(
        (mean / n_expected - 1.0).abs() < 0.01,
        "mean {mean} vs {n_expected}"
    );
}

fn ks_statistic(dist: &dyn SizeDistribution, mut d: Vec<f64>) -> (f64, f64) {
    let n = d.len();
    d.sort_by(|a, b| a.total_cmp(b));
    let mut dn: f64 = 0.0;
    for (i, &x) in d.iter().enumerate() {
        let c = dist.cdf(x);
        dn = dn
            .max((c - i as f64 / n as f64).abs())
            .max(((i + 1) as f64 / n as f64 - c).abs());
    }
    (dn, 1.628 / (n as f64).sqrt())
}

#[test]
fn sieve_curve_sampling_ks_and_count() {
    // A four-sieve table cut to [3, 12] mm (§1.3 general sieve curve).
    let s = SieveCurve::new(&[2.0, 4.0, 8.0, 16.0], &[0.2, 0.45, 0.7, 1.0], 3.0, 12.0).unwrap();
    // w_min = 0.2 + 0.25/2 = 0.325, w_max = 0.7 + 0.3/2 = 0.85 (linear interpolation).
    assert!((s.simulated_fraction() - (0.85 - 0.325)).abs() < 1e-12);
    let v_a0 = psd::simulated_aggregate_volume(&s, 0.7, 1.0e6);
    assert!((v_a0 - 0.525 * 0.7e6).abs() < 1e-6);
    let n = s.expected_count(v_a0);
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let target = 1.0e5 * PI * s.mean_cube() / 6.0;
    let (dn, crit) = ks_statistic(&s, psd::sample(&s, target, &mut rng).unwrap());
    assert!(dn < crit, "D_n = {dn}, critical {crit}");
    let runs = 40;
    let total: usize = (0..runs)
        .map(|seed| {
            psd::sample(&s, v_a0, &mut ChaCha8Rng::seed_from_u64(seed))
                .unwrap()
                .len()
        })
        .sum();
    let mean = total as f64 / runs as f64;
    assert!((mean / n - 1.0).abs() < 0.01, "mean {mean} vs {n}");
}

// ---------------------------------------------------------------- the benchmark prism

fn benchmark() -> (Prism, Fuller, MixDesign) {
    (
        Prism::new(100.0, 100.0, 200.0).unwrap(),
        Fuller::new(6.0, 12.0, 0.5).unwrap(),
        MixDesign::new(375.0, 0.4, 0.03).unwrap(),
    )
}

fn check_placement(dom: &dyn Domain, nodes: &NodeSet, rep: &GenerationReport, gap: f64) {
    let d0 = nodes.d0;
    let ns = nodes.n_surface;
    let (surf, parts) = nodes.positions.split_at(ns);
    let dias = &nodes.diameters[ns..];
    assert!(nodes.diameters[..ns].iter().all(|&d| d == 0.0));
    assert!(
        dias.windows(2).all(|w| w[0] >= w[1]),
        "particles by decreasing d"
    );
    for (p, &d) in parts.iter().zip(dias) {
        assert!(dom.contains(p));
        assert!(dom.clearance(p) >= 0.5 * d - 1e-12, "sphere sticks out");
        let q = dom.closest_surface_point(p);
        assert!((q - p).norm() >= 0.5 * d - 1e-9);
        for s in surf {
            assert!(
                (p - s).norm() >= 0.5 * d + 0.55 * d0 - 1e-12,
                "too close to a surface node"
            );
        }
    }
    let mut min_gap = f64::INFINITY;
    for i in 0..parts.len() {
        for j in i + 1..parts.len() {
            let g = (parts[i] - parts[j]).norm() - 0.5 * (dias[i] + dias[j]);
            min_gap = min_gap.min(g);
        }
    }
    assert!(min_gap >= gap - 1e-12, "gap {min_gap} < {gap}");
    if parts.len() >= 2 {
        assert!((rep.min_gap.unwrap() - min_gap).abs() < 1e-9);
    }
    let placed: f64 = dias.iter().map(|&d| sphere(d)).sum();
    assert!((placed - rep.placed_aggregate_volume).abs() < 1e-6 * placed.max(1.0));
}

#[test]
fn benchmark_prism_count_clearances_gaps_corners_and_edges() {
    let (dom, f, mix) = benchmark();
    let opts = PlacementOptions::default();
    let (nodes, rep) = placement::generate(&dom, &f, &mix, &opts, 7).unwrap();
    // Analytic expectation N = V_a0 / (π E[d³]/6) with v_a from §1.1 and V_a0 from §1.2.
    let v_a = 1.0 - 375.0 / 3150.0 - 0.4 * 375.0 / 1000.0 - 0.03;
    assert!((rep.aggregate_volume_fraction - v_a).abs() < 1e-12);
    let v_a0 = (1.0 - 0.5f64.sqrt()) * v_a * 2.0e6;
    assert!((rep.target_aggregate_volume - v_a0).abs() < 1e-6 * v_a0);
    let q = 2.5;
    let e3 = q * 6f64.powf(q) / (1.0 - 0.5f64.powf(q)) * (12f64.powf(0.5) - 6f64.powf(0.5)) / 0.5;
    let n = v_a0 / (PI * e3 / 6.0);
    let count = rep.particles as f64;
    assert!(
        (count / n - 1.0).abs() < 0.03,
        "{count} particles, expected {n}"
    );
    assert_eq!(rep.skipped, 0);
    check_placement(&dom, &nodes, &rep, 0.2 * 6.0);

    // Surface nodes: on the surface, corners and edges sampled.
    let h = rep.surface_spacing;
    assert_eq!(h, 9.0);
    let surf = &nodes.positions[..nodes.n_surface];
    let l = [100.0, 100.0, 200.0];
    for s in surf {
        let on_face = (0..3).any(|k| s[k].abs() <= 1e-9 || (s[k] - l[k]).abs() <= 1e-9);
        assert!(on_face && dom.contains(s), "{s:?} not on the surface");
    }
    for c in 0..8 {
        let corner = Vec3::new(
            if c & 1 == 0 { 0.0 } else { l[0] },
            if c & 2 == 0 { 0.0 } else { l[1] },
            if c & 4 == 0 { 0.0 } else { l[2] },
        );
        assert!(
            surf.iter().any(|s| (s - corner).norm() <= 1e-12),
            "corner {corner:?}"
        );
    }
    // The 12 edges: along axis k, at the two fixed coordinates of the other axes.
    let mut edges = 0;
    for k in 0..3 {
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        for (va, vb) in [(0.0, 0.0), (l[a], 0.0), (0.0, l[b]), (l[a], l[b])] {
            let mut along: Vec<f64> = surf
                .iter()
                .filter(|s| (s[a] - va).abs() <= 1e-9 && (s[b] - vb).abs() <= 1e-9)
                .map(|s| s[k])
                .collect();
            along.sort_by(|x, y| x.total_cmp(y));
            assert!(along.len() > (l[k] / h).round() as usize);
            assert_eq!(along[0], 0.0);
            assert_eq!(*along.last().unwrap(), l[k]);
            let max_step = along.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
            assert!(max_step <= 1.5 * h, "edge spacing {max_step}");
            edges += 1;
        }
    }
    assert_eq!(edges, 12);
    check_surface_spacing(surf, h);
    // A triangulated surface of area A with mean edge h has about 2A/(√3 h²) vertices (§2.5).
    let area = 2.0 * (100.0 * 100.0 + 2.0 * 100.0 * 200.0);
    let rough = 2.0 * area / (3f64.sqrt() * h * h);
    let ratio = surf.len() as f64 / rough;
    assert!(
        (0.75..1.25).contains(&ratio),
        "{} surface nodes vs about {rough}",
        surf.len()
    );
}

/// No two surface nodes closer than h/2 (brute force).
fn check_surface_spacing(surf: &[Vec3], h: f64) {
    for i in 0..surf.len() {
        for j in i + 1..surf.len() {
            let d = (surf[i] - surf[j]).norm();
            assert!(d >= 0.5 * h, "surface nodes {i} and {j} only {d} apart");
        }
    }
}

#[test]
fn same_seed_same_nodes_other_seed_different() {
    let dom = Prism::new(40.0, 40.0, 60.0).unwrap();
    let f = Fuller::new(4.0, 8.0, 0.5).unwrap();
    let mix = MixDesign::new(375.0, 0.4, 0.03).unwrap();
    let opts = PlacementOptions::default();
    let (a, ra) = placement::generate(&dom, &f, &mix, &opts, 7).unwrap();
    let (b, rb) = placement::generate(&dom, &f, &mix, &opts, 7).unwrap();
    let (c, _) = placement::generate(&dom, &f, &mix, &opts, 8).unwrap();
    assert_eq!(a, b);
    assert_eq!(ra, rb);
    // Bit-identical, not just equal as floats.
    let bits = |n: &NodeSet| -> Vec<u64> {
        n.positions
            .iter()
            .flat_map(|p| p.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_ne!(a, c);
}

// ---------------------------------------------------------------- other shapes

fn check_surface_nodes_on_surface(dom: &dyn Domain, h: f64, seed: u64) -> Vec<Vec3> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let nodes = dom.surface_nodes(h, &mut rng).unwrap();
    assert!(!nodes.is_empty());
    for s in &nodes {
        let q = dom.closest_surface_point(s);
        assert!(
            (q - s).norm() <= 1e-9,
            "{} node {s:?} is {} off the surface",
            dom.name(),
            (q - s).norm()
        );
        assert!(dom.clearance(s).abs() <= 1e-9);
    }
    nodes
}

#[test]
fn cylinder_geometry_and_generation() {
    let dom = Cylinder::new(50.0, 60.0).unwrap();
    assert!((dom.volume() - PI * 625.0 * 60.0).abs() < 1e-6);
    assert!((dom.surface_area() - (2.0 * PI * 625.0 + PI * 50.0 * 60.0)).abs() < 1e-6);
    assert!(dom.contains(&Vec3::new(24.0, 0.0, 1.0)));
    assert!(!dom.contains(&Vec3::new(20.0, 20.0, 1.0)));
    assert!((dom.clearance(&Vec3::new(10.0, 0.0, 30.0)) - 15.0).abs() < 1e-12);
    let q = dom.closest_surface_point(&Vec3::new(30.0, 40.0, 30.0));
    assert!((q - Vec3::new(15.0, 20.0, 30.0)).norm() < 1e-12);
    let h = 4.5;
    let surf = check_surface_nodes_on_surface(&dom, h, 3);
    // The two rim circles carry equally spaced nodes.
    for z in [0.0, 60.0] {
        let rim = surf
            .iter()
            .filter(|s| {
                (s.z - z).abs() < 1e-12 && ((s.x * s.x + s.y * s.y).sqrt() - 25.0).abs() < 1e-9
            })
            .count();
        assert_eq!(rim, (PI * 50.0 / h).round() as usize);
    }
    check_surface_spacing(&surf, h);
    let f = Fuller::new(3.0, 6.0, 0.5).unwrap();
    let mix = MixDesign::new(375.0, 0.4, 0.03).unwrap();
    let (nodes, rep) =
        placement::generate(&dom, &f, &mix, &PlacementOptions::default(), 5).unwrap();
    check_placement(&dom, &nodes, &rep, 0.6);
}

#[test]
fn dogbone_geometry_and_generation() {
    // The Workbench example W = 150, H = 150, T = 50, g = 10, w = 60: R = 45.
    let dom = Dogbone::new(150.0, 150.0, 50.0, 10.0, 60.0).unwrap();
    let r: f64 = 45.0;
    let area = 150.0 * 150.0 - 2.0 * (0.5 * PI * r * r + r * 10.0);
    assert!((dom.volume() - area * 50.0).abs() < 1e-6);
    // Neck: x in [45, 105] at mid-height.
    assert!(dom.contains(&Vec3::new(46.0, 25.0, 75.0)));
    assert!(!dom.contains(&Vec3::new(44.0, 25.0, 75.0)));
    assert!(!dom.contains(&Vec3::new(106.0, 25.0, 79.0)));
    // Bottom of the lower cut-out circle at z = 70 - 45 = 25.
    assert!(dom.contains(&Vec3::new(0.5, 25.0, 24.5)));
    assert!(!dom.contains(&Vec3::new(0.5, 25.0, 25.5)));
    assert!((dom.clearance(&Vec3::new(75.0, 25.0, 75.0)) - 25.0).abs() < 1e-12);
    let q = dom.closest_surface_point(&Vec3::new(30.0, 25.0, 75.0));
    assert!((q - Vec3::new(45.0, 25.0, 75.0)).norm() < 1e-12);
    let surf = check_surface_nodes_on_surface(&dom, 9.0, 1);
    check_surface_spacing(&surf, 9.0);
    let f = Fuller::new(6.0, 12.0, 0.5).unwrap();
    let mix = MixDesign::new(375.0, 0.4, 0.03).unwrap();
    let (nodes, rep) =
        placement::generate(&dom, &f, &mix, &PlacementOptions::default(), 2).unwrap();
    check_placement(&dom, &nodes, &rep, 1.2);
}

#[test]
fn notched_prism_geometry_and_generation() {
    // A beam 200 × 50 × 40 with a 5 mm notch, 30 mm deep.
    let dom = NotchedPrism::new(200.0, 50.0, 40.0, 5.0, 30.0).unwrap();
    let area = 200.0 * 50.0 - 5.0 * 27.5 - 0.5 * PI * 2.5 * 2.5;
    assert!((dom.volume() - area * 40.0).abs() < 1e-6);
    assert!(!dom.contains(&Vec3::new(100.0, 29.9, 20.0)));
    assert!(dom.contains(&Vec3::new(100.0, 30.1, 20.0)));
    assert!(dom.contains(&Vec3::new(97.4, 5.0, 20.0)));
    assert!(!dom.contains(&Vec3::new(97.6, 5.0, 20.0)));
    // Inside the notch the closest surface point is on its wall.
    let q = dom.closest_surface_point(&Vec3::new(98.0, 5.0, 20.0));
    assert!((q - Vec3::new(97.5, 5.0, 20.0)).norm() < 1e-12);
    let q = dom.closest_surface_point(&Vec3::new(100.0, 40.0, 20.0));
    assert!((q - Vec3::new(100.0, 30.0, 20.0)).norm() < 1e-12);
    let surf = check_surface_nodes_on_surface(&dom, 9.0, 4);
    // Both notch walls carry face nodes although the notch is narrower than h: the walls are
    // sampled independently (the edge lines are at y = 0 and y = 27.5).
    for x in [97.5, 102.5] {
        let wall = surf
            .iter()
            .filter(|s| {
                (s.x - x).abs() < 1e-12 && s.y > 1.0 && s.y < 26.5 && s.z > 1.0 && s.z < 39.0
            })
            .count();
        assert!(wall >= 2, "notch wall x = {x}: {wall} nodes");
    }
    let f = Fuller::new(6.0, 12.0, 0.5).unwrap();
    let mix = MixDesign::new(375.0, 0.4, 0.03).unwrap();
    let (nodes, rep) =
        placement::generate(&dom, &f, &mix, &PlacementOptions::default(), 9).unwrap();
    check_placement(&dom, &nodes, &rep, 1.2);
}

// ---------------------------------------------------------------- mesh specimens

fn cube_mesh(l: f64) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let v: Vec<Vec3> = (0..8)
        .map(|c| {
            Vec3::new(
                if c & 1 == 0 { 0.0 } else { l },
                if c & 2 == 0 { 0.0 } else { l },
                if c & 4 == 0 { 0.0 } else { l },
            )
        })
        .collect();
    // Outward-oriented faces of the cube, two triangles each.
    let quads = [
        [0, 2, 3, 1], // z = 0
        [4, 5, 7, 6], // z = l
        [0, 1, 5, 4], // y = 0
        [2, 6, 7, 3], // y = l
        [0, 4, 6, 2], // x = 0
        [1, 3, 7, 5], // x = l
    ];
    let mut t = Vec::new();
    for q in quads {
        t.push([q[0], q[1], q[2]]);
        t.push([q[0], q[2], q[3]]);
    }
    (v, t)
}

fn write_stl_binary(path: &std::path::Path, v: &[Vec3], t: &[[u32; 3]]) {
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&(t.len() as u32).to_le_bytes());
    for tri in t {
        b.extend_from_slice(&[0u8; 12]);
        for &i in tri {
            for c in v[i as usize].iter() {
                b.extend_from_slice(&(*c as f32).to_le_bytes());
            }
        }
        b.extend_from_slice(&[0u8; 2]);
    }
    std::fs::write(path, b).unwrap();
}

fn write_obj(path: &std::path::Path, v: &[Vec3], t: &[[u32; 3]]) {
    let mut s = String::from("# cube\no cube\n");
    for p in v {
        s.push_str(&format!("v {} {} {}\n", p.x, p.y, p.z));
    }
    for tri in t {
        s.push_str(&format!(
            "f {}/1 {}//1 {}\n",
            tri[0] + 1,
            tri[1] + 1,
            tri[2] + 1
        ));
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn mesh_cube_from_stl_ascii_binary_and_obj() {
    let (v, t) = cube_mesh(40.0);
    let a = tmp("cube-ascii.stl");
    let b = tmp("cube-binary.stl");
    let o = tmp("cube.obj");
    domain::write_stl_ascii(&a, &v, &t).unwrap();
    write_stl_binary(&b, &v, &t);
    write_obj(&o, &v, &t);
    for path in [&a, &b, &o] {
        let dom = MeshDomain::from_file(path).unwrap();
        assert_eq!(dom.vertices().len(), 8, "{}", path.display());
        assert!((dom.volume() - 64_000.0).abs() < 1e-6);
        assert!((dom.surface_area() - 9600.0).abs() < 1e-6);
        assert!(dom.contains(&Vec3::new(1.0, 20.0, 39.0)));
        assert!(!dom.contains(&Vec3::new(-1.0, 20.0, 20.0)));
        assert!((dom.clearance(&Vec3::new(10.0, 20.0, 25.0)) - 10.0).abs() < 1e-9);
        assert!(dom.clearance(&Vec3::new(50.0, 20.0, 25.0)) < 0.0);
        let q = dom.closest_surface_point(&Vec3::new(20.0, 20.0, 45.0));
        assert!((q - Vec3::new(20.0, 20.0, 40.0)).norm() < 1e-9);
    }
    // Surface nodes of the mesh cube: on the surface, 8 corners, 12 edges, like the prism.
    let dom = MeshDomain::from_file(&a).unwrap();
    let h = 6.0;
    let surf = check_surface_nodes_on_surface(&dom, h, 2);
    for c in &v {
        assert!(surf.iter().any(|s| (s - c).norm() <= 1e-12));
    }
    let on_edges = surf
        .iter()
        .filter(|s| {
            (0..3)
                .filter(|&k| s[k].abs() < 1e-9 || (s[k] - 40.0).abs() < 1e-9)
                .count()
                >= 2
        })
        .count();
    // 8 corners + 12 edges × (round(40/6) − 1) interior nodes.
    assert_eq!(on_edges, 8 + 12 * ((40.0f64 / h).round() as usize - 1));
    check_surface_spacing(&surf, h);
    let f = Fuller::new(4.0, 8.0, 0.5).unwrap();
    let mix = MixDesign::new(375.0, 0.4, 0.03).unwrap();
    let (nodes, rep) =
        placement::generate(&dom, &f, &mix, &PlacementOptions::default(), 3).unwrap();
    check_placement(&dom, &nodes, &rep, 0.8);
    // The mesh cube and the analytic prism give the same corners and edges.
    let prism = Prism::new(40.0, 40.0, 40.0).unwrap();
    let p_nodes = prism
        .surface_nodes(h, &mut ChaCha8Rng::seed_from_u64(2))
        .unwrap();
    let p_edges = p_nodes
        .iter()
        .filter(|s| {
            (0..3)
                .filter(|&k| s[k].abs() < 1e-9 || (s[k] - 40.0).abs() < 1e-9)
                .count()
                >= 2
        })
        .count();
    assert_eq!(p_edges, on_edges);
}

#[test]
fn mesh_errors_are_clear() {
    let (v, t) = cube_mesh(10.0);
    // Open: one triangle missing.
    let e = MeshDomain::from_triangles(v.clone(), t[..11].to_vec(), MeshOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("open mesh"), "{e}");
    // Inconsistent orientation: one triangle flipped.
    let mut flipped = t.clone();
    flipped[3].swap(1, 2);
    let e = MeshDomain::from_triangles(v.clone(), flipped, MeshOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("inconsistently oriented"), "{e}");
    // Non-manifold: an extra triangle on an existing edge.
    let mut v2 = v.clone();
    v2.push(Vec3::new(5.0, 5.0, 20.0));
    let mut t2 = t.clone();
    t2.push([4, 5, 8]);
    let e = MeshDomain::from_triangles(v2, t2, MeshOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("non-manifold"), "{e}");
    // Two interpenetrating cubes: each closed and manifold, together self-intersecting; from a
    // file the message names both triangles with their lines.
    let mut v3 = v.clone();
    v3.extend(v.iter().map(|p| p + Vec3::new(5.0, 5.0, 5.0)));
    let mut t3 = t.clone();
    t3.extend(t.iter().map(|x| x.map(|i| i + 8)));
    let e = MeshDomain::from_triangles(v3.clone(), t3.clone(), MeshOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("self-intersecting"), "{e}");
    let p = tmp("two_cubes.stl");
    domain::write_stl_ascii(&p, &v3, &t3).unwrap();
    let e = MeshDomain::from_file(&p).unwrap_err().to_string();
    assert!(
        e.contains("self-intersecting")
            && e.contains("two_cubes.stl")
            && e.matches("line").count() == 2,
        "{e}"
    );
    // Separate cubes are fine; two cubes sharing only a corner vertex are not manifold.
    let mut v4 = v.clone();
    v4.extend(v.iter().map(|p| p + Vec3::new(20.0, 0.0, 0.0)));
    assert!(MeshDomain::from_triangles(v4, t3.clone(), MeshOptions::default()).is_ok());
    let mut v5 = v.clone();
    v5.extend(v.iter().skip(1).map(|p| p + Vec3::new(10.0, 10.0, 10.0)));
    let t5: Vec<[u32; 3]> = t
        .iter()
        .copied()
        .chain(t.iter().map(|x| x.map(|i| if i == 0 { 7 } else { i + 7 })))
        .collect();
    // (vertex 7 = (10,10,10) is the first cube's far corner and the second cube's origin)
    let e = MeshDomain::from_triangles(v5, t5, MeshOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("non-manifold") && e.contains("vertex"), "{e}");
    // Inward orientation is flipped, not rejected.
    let inward: Vec<[u32; 3]> = t.iter().map(|x| [x[0], x[2], x[1]]).collect();
    let dom = MeshDomain::from_triangles(v.clone(), inward, MeshOptions::default()).unwrap();
    assert!((dom.volume() - 1000.0).abs() < 1e-9);
    assert!(dom.contains(&Vec3::new(5.0, 5.0, 5.0)));
    // Open mesh from a file names the file and line.
    let p = tmp("open.stl");
    domain::write_stl_ascii(&p, &v, &t[..11]).unwrap();
    let e = domain::from_spec("mesh", &[], Some(&p))
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("open mesh") && e.contains("open.stl") && e.contains("line"),
        "{e}"
    );
    // Parse errors carry file and line.
    let p = tmp("bad.stl");
    std::fs::write(
        &p,
        "solid x\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 zz\n",
    )
    .unwrap();
    let e = MeshDomain::from_file(&p).unwrap_err();
    assert!(matches!(e, Error::Parse { line: 4, .. }), "{e}");
    let p = tmp("bad.obj");
    std::fs::write(&p, "v 0 0 0\nv 1 0 0\nf 1 2 7\n").unwrap();
    let e = MeshDomain::from_file(&p).unwrap_err();
    assert!(matches!(e, Error::Parse { line: 3, .. }), "{e}");
    let e = MeshDomain::from_file(&tmp("missing.stl")).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e}");
    let e = MeshDomain::from_file(&tmp("cube.step"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown mesh format"), "{e}");
}

// ---------------------------------------------------------------- error cases

#[test]
fn error_cases() {
    assert!(matches!(
        Fuller::new(12.0, 12.0, 0.5),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        Fuller::new(14.0, 12.0, 0.5),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(Fuller::new(6.0, 12.0, 0.0).is_err());
    assert!(Fuller::new(6.0, 12.0, 3.0).is_err());
    assert!(Fuller::new(6.0, 12.0, -0.5).is_err());
    // v_a ≤ 0: 1 − 1000/3150 − 0.7·1000/1000 − 0.03 < 0.
    let e = MixDesign::new(1000.0, 0.7, 0.03).unwrap_err().to_string();
    assert!(e.contains("aggregate volume fraction"), "{e}");
    // Unknown shape, wrong counts, non-positive sizes.
    assert!(domain::from_spec("sphere", &[10.0], None).is_err());
    assert!(domain::from_spec("cylinder", &[10.0, 20.0, 30.0], None).is_err());
    assert!(domain::from_spec("prism", &[10.0, 0.0, 30.0], None).is_err());
    assert!(domain::from_spec("dogbone", &[150.0, 150.0, 50.0, 10.0, 160.0], None).is_err());
    assert!(domain::from_spec("notched-prism", &[100.0, 50.0, 20.0, 5.0, 60.0], None).is_err());
    // A fraction that random sequential addition cannot place: n_F near 3 with d0/da close to
    // 1 asks for a simulated volume fraction 0.72·(1 − 0.8^2.9) ≈ 0.35 of equal-sized spheres
    // plus the gap, beyond what the attempt budget reaches.
    let dom = Prism::new(30.0, 30.0, 30.0).unwrap();
    let f = Fuller::new(4.0, 5.0, 2.9).unwrap();
    let mix = MixDesign::new(300.0, 0.4, 0.0).unwrap();
    let opts = PlacementOptions {
        gap_coefficient: 0.5,
        max_attempts: 2000,
        ..Default::default()
    };
    let e = placement::generate(&dom, &f, &mix, &opts, 1).unwrap_err();
    match &e {
        Error::Placement {
            placed,
            requested,
            placed_fraction,
            target_fraction,
            ..
        } => {
            assert!(placed < requested);
            assert!(placed_fraction < target_fraction);
        }
        other => panic!("expected a placement error, got {other}"),
    }
    // With skipping, the deficit is reported instead.
    let skip = PlacementOptions {
        skip_on_failure: true,
        ..opts
    };
    let (nodes, rep) = placement::generate(&dom, &f, &mix, &skip, 1).unwrap();
    assert!(rep.skipped > 0 && rep.skipped_volume > 0.0);
    assert!(
        (rep.placed_aggregate_volume + rep.skipped_volume - {
            let mut rng = ChaCha8Rng::seed_from_u64(1);
            psd::sample(&f, rep.target_aggregate_volume, &mut rng)
                .unwrap()
                .iter()
                .map(|&d| sphere(d))
                .sum::<f64>()
        })
        .abs()
            < 1e-6
    );
    check_placement(&dom, &nodes, &rep, 0.5 * 4.0);
    // Bad options.
    let bad = PlacementOptions {
        gap_coefficient: -1.0,
        ..Default::default()
    };
    assert!(placement::generate(&dom, &f, &mix, &bad, 1).is_err());
    let bad = PlacementOptions {
        surface_spacing: Some(0.0),
        ..Default::default()
    };
    assert!(placement::generate(&dom, &f, &mix, &bad, 1).is_err());
}

/// A closed faceted cylinder: `m` segments around, radius `r`, height `h`.
fn cylinder_mesh(m: usize, r: f64, h: f64) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut v = Vec::new();
    for z in [0.0, h] {
        for i in 0..m {
            let t = 2.0 * PI * i as f64 / m as f64;
            v.push(Vec3::new(r * t.cos(), r * t.sin(), z));
        }
    }
    let (c0, c1) = (2 * m as u32, 2 * m as u32 + 1);
    v.push(Vec3::new(0.0, 0.0, 0.0));
    v.push(Vec3::new(0.0, 0.0, h));
    let mut t = Vec::new();
    for i in 0..m as u32 {
        let j = (i + 1) % m as u32;
        let (a, b, c, d) = (i, j, i + m as u32, j + m as u32);
        t.push([a, b, d]);
        t.push([a, d, c]);
        t.push([c0, b, a]);
        t.push([c1, c, d]);
    }
    (v, t)
}

#[test]
fn faceted_cylinder_mesh_has_two_rim_loops_and_no_corners() {
    // 48 facets around: 7.5° between side facets (smooth), 90° at the rims (feature loops).
    let (r, hh, m) = (20.0, 30.0, 48);
    let (v, t) = cylinder_mesh(m, r, hh);
    let dom = MeshDomain::from_triangles(v, t, MeshOptions::default()).unwrap();
    let polygon_area = 0.5 * m as f64 * r * r * (2.0 * PI / m as f64).sin();
    assert!((dom.volume() - polygon_area * hh).abs() < 1e-6);
    let h = 4.0;
    let surf = check_surface_nodes_on_surface(&dom, h, 8);
    check_surface_spacing(&surf, h);
    // Each rim is a closed loop of perimeter P sampled with round(P/h) equally spaced nodes.
    let perimeter = m as f64 * 2.0 * r * (PI / m as f64).sin();
    for z in [0.0, hh] {
        let rim: Vec<&Vec3> = surf
            .iter()
            .filter(|s| (s.z - z).abs() < 1e-9 && (s.x * s.x + s.y * s.y).sqrt() > r - 1.0)
            .filter(|s| {
                // On the polygon boundary: on the chord between two consecutive vertices.
                let t = s.y.atan2(s.x).rem_euclid(2.0 * PI);
                let k = (t / (2.0 * PI / m as f64)).floor();
                let half = PI / m as f64;
                let mid = (k + 0.5) * 2.0 * half;
                let n = Vec3::new(mid.cos(), mid.sin(), 0.0);
                (s.dot(&n) - r * half.cos()).abs() < 1e-9
            })
            .collect();
        assert_eq!(rim.len(), (perimeter / h).round() as usize, "rim z = {z}");
    }
    // With a 5° threshold the side facets become faces of their own, with edges between them.
    let (v, t) = cylinder_mesh(m, r, hh);
    let sharp = MeshDomain::from_triangles(
        v,
        t,
        MeshOptions {
            feature_angle_deg: 5.0,
        },
    )
    .unwrap();
    let n_sharp = sharp
        .surface_nodes(h, &mut ChaCha8Rng::seed_from_u64(8))
        .unwrap();
    for (x, y) in (0..m).map(|i| {
        let a = 2.0 * PI * i as f64 / m as f64;
        (r * a.cos(), r * a.sin())
    }) {
        assert!(n_sharp
            .iter()
            .any(|s| (s - Vec3::new(x, y, 0.0)).norm() < 1e-12));
    }
}
