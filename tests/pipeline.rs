//! The one-call pipeline (`Mesostructure::generate`) on every shape: valid, volume-filling,
//! deterministic mesostructures (issue 3, "every shape produces a valid mesostructure").
//!
//! Small specimens so that the whole file runs in a few seconds in the test profile.

mod common;

use std::path::PathBuf;

use ldpm::domain::{self, Domain};
use ldpm::geometry::delaunay::NO_NEIGHBOR;
use ldpm::geometry::validate::{geometry_report, neighbors_from_tets, topology_report};
use ldpm::math::Vec3;
use ldpm::mesostructure::Mesostructure;
use ldpm::specimen::SpecimenSpec;

/// Issue 3: no flat tets, `|V| < 1e-12·ℓ³`.
const FLAT: f64 = 1e-12;

use common::small_spec as spec;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ldpm-pipeline-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn centroid(m: &Mesostructure, t: &[u32; 4]) -> Vec3 {
    t.iter()
        .map(|&i| m.nodes.positions[i as usize])
        .fold(Vec3::zeros(), |a, p| a + p)
        / 4.0
}

/// Generates `spec` with `seed` and checks the layered validity conditions; `vol_tol` is the
/// allowed relative difference between Σ tet volumes and the domain volume, `edge_out` (mm) how
/// far a tet edge may leave the domain (the chord sagitta on curved concave surfaces).
fn generate_valid(
    spec: &SpecimenSpec,
    seed: u64,
    vol_tol: f64,
    edge_out: f64,
) -> (Mesostructure, Box<dyn Domain>) {
    let what = format!("{} {:?}", spec.shape.name(), spec.shape.sizes());
    let (m, summary) =
        Mesostructure::generate(spec, seed).unwrap_or_else(|e| panic!("{what}: {e}"));
    let dom = spec.shape.domain().unwrap();
    let n = m.nodes.len();
    assert!(m.nodes.n_particles() > 0 && m.nodes.n_surface > 0, "{what}");
    assert_eq!(summary.mesostructure, m.summary(), "{what}");

    // Topology: a consistently oriented ball with a sphere boundary, neighbour table symmetric.
    let nb = neighbors_from_tets(&m.tets);
    let topo = topology_report(n, &m.tets, Some(&nb));
    assert!(topo.is_ok(), "{what}: {topo:?}");
    assert_eq!(topo.euler, 1, "{what}: Euler characteristic");
    assert_eq!(
        topo.boundary_euler, 2,
        "{what}: boundary Euler characteristic"
    );
    assert!(topo.is_ball(), "{what}");
    for (t, row) in nb.iter().enumerate() {
        for &u in row {
            if u != NO_NEIGHBOR {
                assert!(
                    nb[u as usize].contains(&(t as u32)),
                    "{what}: tet {t} / {u}"
                );
            }
        }
    }
    // Every node is used (each one owns a cell).
    assert_eq!(topo.n_vertices, n, "{what}: unused nodes");

    // Geometry: every tet positive and not flat.
    let geo = geometry_report(&m.nodes.positions, &m.tets, FLAT);
    assert!(
        geo.is_ok(),
        "{what}: {:?}",
        (geo.non_positive.len(), geo.flat.len())
    );

    // Volumes: tets fill the domain, cells partition the tets.
    let tv = m.tet_volume_sum();
    let cv = m.cell_volume_sum();
    assert!(rel(geo.total_volume, tv) < 1e-12, "{what}");
    assert!(
        rel(tv, dom.volume()) < vol_tol,
        "{what}: Σ V_tet = {tv}, domain {} (rel {:.3e})",
        dom.volume(),
        rel(tv, dom.volume())
    );
    assert!(
        rel(cv, tv) < 1e-10,
        "{what}: Σ V_cell = {cv}, Σ V_tet = {tv}"
    );
    assert!(
        m.cells.volume.iter().all(|&v| v > 0.0),
        "{what}: cell volume"
    );

    // Tets stay in the domain.
    for (k, t) in m.tets.iter().enumerate() {
        let c = centroid(&m, t);
        assert!(
            dom.contains(&c),
            "{what}: centroid of tet {k} at {c:?} outside"
        );
    }

    // Tet edges leave the domain by at most `edge_out` (checked at the quarter points).
    let mut worst: f64 = 0.0;
    for t in &m.tets {
        let p = t.map(|i| m.nodes.positions[i as usize]);
        for i in 0..4 {
            for j in i + 1..4 {
                for s in [0.25, 0.5, 0.75] {
                    let q = p[i] + s * (p[j] - p[i]);
                    if !dom.contains(&q) {
                        worst = worst.max((dom.closest_surface_point(&q) - q).norm());
                    }
                }
            }
        }
    }
    assert!(
        worst <= edge_out,
        "{what}: a tet edge leaves the domain by {worst} mm"
    );
    println!(
        "{what}: {} nodes, {} tets, Σ V_tet / V_domain − 1 = {:.3e}, Σ V_cell / Σ V_tet − 1 = {:.1e}, edge out {worst:.3e} mm",
        n,
        m.tets.len(),
        tv / dom.volume() - 1.0,
        cv / tv - 1.0
    );

    // 12 facets per tet, tet by tet.
    assert_eq!(m.facets.len(), 12 * m.tets.len(), "{what}");
    for (k, f) in m.facets.iter().enumerate() {
        assert_eq!(f.tet as usize, k / 12, "{what}: facet {k}");
    }
    (m, dom)
}

fn check_deterministic(spec: &SpecimenSpec, seed: u64, m: &Mesostructure) {
    let (again, _) = Mesostructure::generate(spec, seed).unwrap();
    assert!(
        again == *m,
        "{} {:?}: same seed, different mesostructure",
        spec.shape.name(),
        spec.shape.sizes()
    );
}

#[test]
fn prism_is_valid_exact_and_deterministic() {
    let s = spec("prism", &[40.0, 30.0, 50.0], 6.0);
    // Convex: the Delaunay fills the box exactly (round-off only).
    let (m, _) = generate_valid(&s, 11, 1e-10, 1e-9);
    check_deterministic(&s, 11, &m);
    let (other, _) = Mesostructure::generate(&s, 12).unwrap();
    assert!(other != m, "another seed, another mesostructure");
}

#[test]
fn golden_counts_guard_against_regressions() {
    // Regression guards, not reference values: these counts were produced by a run of this
    // code (commit on branch `pipe`, 2026-12-14) and only change when the generation,
    // placement, surface nodes or Delaunay change; update them deliberately.
    let cases: [(SpecimenSpec, u64, usize, usize); 3] = [
        (
            SpecimenSpec::benchmark_prism(50.0, 50.0, 100.0).unwrap(),
            3,
            2146,
            25752,
        ),
        (
            // Matched rows on the notch walls since issue 13 (was 3257 tets with recovery;
            // 2785 while the faces beside the mouth were taken for thin walls too).
            spec("notched-prism", &[80.0, 40.0, 30.0, 3.0, 15.0], 4.0),
            5,
            2737,
            32844,
        ),
        (
            spec("dogbone", &[60.0, 60.0, 15.0, 4.0, 30.0], 3.0),
            6,
            2915,
            34980,
        ),
    ];
    for (s, seed, tets, facets) in cases {
        let (m, _) = Mesostructure::generate(&s, seed).unwrap();
        println!(
            "{} {:?} seed {seed}: {} tets, {} facets",
            s.shape.name(),
            s.shape.sizes(),
            m.tets.len(),
            m.facets.len()
        );
        assert_eq!(
            (m.tets.len(), m.facets.len()),
            (tets, facets),
            "{} {:?}",
            s.shape.name(),
            s.shape.sizes()
        );
    }
}

#[test]
fn cylinder_is_valid_and_deterministic() {
    // Chords between surface nodes cut the curved surface: the deficit is the sagitta loss,
    // ≈ (h/R)²/6 for an inscribed polygon of side h (h = 1.5 d0 = 4.5 mm, R = 30 mm: 0.4 %).
    let s = spec("cylinder", &[60.0, 20.0], 3.0);
    let (m, _) = generate_valid(&s, 4, 5e-3, 1e-9);
    check_deterministic(&s, 4, &m);
}

#[test]
fn dogbone_is_valid_and_deterministic() {
    // W = 60, H = 60, T = 15, g = 4, w = 30: neck radius R = 15 mm.
    let s = spec("dogbone", &[60.0, 60.0, 15.0, 4.0, 30.0], 3.0);
    // Concave cut-outs: chords may cut them by the recovery tolerance, the sagitta of 1.5 h on R.
    let h = 1.5 * s.d0;
    let (m, _) = generate_valid(&s, 6, 5e-3, (0.05 * s.d0).max(h * h * 2.25 / (8.0 * 15.0)));
    check_deterministic(&s, 6, &m);
}

#[test]
fn notched_prism_notch_narrower_than_spacing_stays_open() {
    let (lx, ly, lz, b, a) = (80.0, 40.0, 30.0, 3.0, 15.0);
    let s = spec("notched-prism", &[lx, ly, lz, b, a], 4.0);
    // Surface-node spacing h = 1.5 d0 = 6 mm > b.
    assert!(b < 1.5 * s.d0);
    // The round tip (radius b/2) is meshed by chords (matched rows, docs/meshing.md): tet
    // edges there may leave the arc by the tip deviation on top of the tolerance 0.05·d0; the
    // slot itself is checked edge by edge below.
    let dev = ldpm::domain::NotchedPrism::new(lx, ly, lz, b, a)
        .unwrap()
        .tip_deviation(1.5 * s.d0);
    assert!(dev < 0.5 * b + 1e-12);
    let (m, _) = generate_valid(&s, 5, 5e-3, 0.05 * s.d0 + 1.01 * dev);
    check_deterministic(&s, 5, &m);
    let (xl, xr) = (0.5 * (lx - b), 0.5 * (lx + b));
    let slot_top = a - 0.5 * b; // the straight walls end here, the round tip above
    let tol = 1e-9;
    // No tet edge crosses the slot: an edge from one side (x ≤ xl) to the other (x ≥ xr) must
    // pass x = LX/2 above the slot.
    let mut crossing = 0;
    for t in &m.tets {
        let p = t.map(|i| m.nodes.positions[i as usize]);
        for i in 0..4 {
            for j in i + 1..4 {
                let (u, v) = if p[i].x <= p[j].x {
                    (p[i], p[j])
                } else {
                    (p[j], p[i])
                };
                if u.x <= xl + tol && v.x >= xr - tol {
                    crossing += 1;
                    let s = (0.5 * lx - u.x) / (v.x - u.x);
                    let y = u.y + s * (v.y - u.y);
                    assert!(
                        y >= slot_top - tol,
                        "tet edge {u:?} – {v:?} bridges the notch at y = {y}"
                    );
                }
            }
        }
    }
    assert!(crossing > 0, "edges pass above the notch tip");
    // No facet reaches into the slot by more than the boundary-recovery tolerance 0.05·d0, plus
    // near the tip the chords' allowance (the chords from the walls' last rows to the round
    // tip cut the slot's top corners by up to the tip deviation).
    let delta = 0.05 * s.d0;
    let notch = ldpm::domain::NotchedPrism::new(lx, ly, lz, b, a).unwrap();
    let inside_slot = |q: &Vec3| {
        let depth = (q.x - xl).min(xr - q.x);
        let allowed = delta + notch.chord_allowance(q, 1.5 * s.d0);
        depth > allowed && q.y < slot_top - delta
    };
    for (k, f) in m.facets.iter().enumerate() {
        assert!(
            !f.vertices.iter().any(inside_slot) && !inside_slot(&f.centroid),
            "facet {k} reaches into the notch: {:?}",
            f.vertices
        );
    }
    // No tet has nodes on both walls below the tip.
    for t in &m.tets {
        let p = t.map(|i| m.nodes.positions[i as usize]);
        let left = p.iter().any(|q| q.x <= xl + tol && q.y < slot_top);
        let right = p.iter().any(|q| q.x >= xr - tol && q.y < slot_top);
        let below = p.iter().all(|q| q.y < slot_top);
        assert!(!(left && right && below), "tet {t:?} bridges the notch");
    }
}

/// An L-shaped prism (non-convex, 6 vertices on each end cap): outward-oriented triangles.
fn l_prism(a: f64, b: f64, h: f64) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    // Profile in the xy plane, counter-clockwise: (0,0) (a,0) (a,b) (b,b) (b,a) (0,a).
    let prof = [[0.0, 0.0], [a, 0.0], [a, b], [b, b], [b, a], [0.0, a]];
    let n = prof.len() as u32;
    let mut v: Vec<Vec3> = prof.iter().map(|p| Vec3::new(p[0], p[1], 0.0)).collect();
    v.extend(prof.iter().map(|p| Vec3::new(p[0], p[1], h)));
    let mut t = Vec::new();
    // End caps: fan-free split of the L into the squares/rectangles (0,1,2,3), (0,3,4,5).
    for q in [[0u32, 1, 2, 3], [0, 3, 4, 5]] {
        // Bottom (normal −z): clockwise seen from above.
        t.push([q[0], q[2], q[1]]);
        t.push([q[0], q[3], q[2]]);
        // Top (normal +z).
        t.push([q[0] + n, q[1] + n, q[2] + n]);
        t.push([q[0] + n, q[2] + n, q[3] + n]);
    }
    // Sides.
    for i in 0..n {
        let j = (i + 1) % n;
        t.push([i, j, j + n]);
        t.push([i, j + n, i + n]);
    }
    (v, t)
}

#[test]
fn stl_mesh_l_prism_is_valid_and_deterministic() {
    let (a, b, h) = (40.0, 20.0, 20.0);
    let (v, t) = l_prism(a, b, h);
    let path = tmp("l-prism.stl");
    domain::write_stl_ascii(&path, &v, &t).unwrap();
    let s = common::mesh_spec(path, 4.0);
    // Polyhedral: the tets fill it exactly (round-off only).
    let (m, dom) = generate_valid(&s, 8, 1e-10, 1e-9);
    // The mesh volume is the L's area times the height.
    let exact = (a * b + b * (a - b)) * h;
    assert!(
        rel(dom.volume(), exact) < 1e-12,
        "{} vs {exact}",
        dom.volume()
    );
    check_deterministic(&s, 8, &m);
}

#[cfg(feature = "parallel")]
#[test]
fn thread_count_does_not_change_the_mesostructure() {
    // Same bytes for any number of threads (the parallel tessellation and cells included).
    let s = spec("notched-prism", &[60.0, 30.0, 20.0, 3.0, 10.0], 4.0);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| Mesostructure::generate(&s, 21).unwrap().0)
    };
    let one = run(1);
    let three = run(3);
    assert!(one == three, "1 thread and 3 threads differ");
    let a = serde_json::to_string(&one).unwrap();
    let b = serde_json::to_string(&three).unwrap();
    assert_eq!(a, b);
    // And the serialised form reads back to the same mesostructure.
    let back: Mesostructure = serde_json::from_str(&a).unwrap();
    assert!(back == one, "JSON round trip");
}
