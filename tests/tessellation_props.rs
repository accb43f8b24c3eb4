//! Property tests of the tessellation and the cells (formulation §3.2–3.5, §5.2).
//!
//! Reference values are closed-form: tet volumes from the determinant, a cube's volume and
//! moments, edge midpoints and centroids of the barycentric dual.

use ldpm::geometry::cells::Cells;
use ldpm::geometry::tessellation::{
    tessellate, tessellate_tet, tessellation_points, tet_signed_volume, TET_EDGES,
};
use ldpm::geometry::{FacetNormal, FACET_EDGES};
use ldpm::math::{Mat3, Vec3, Vec6};
use ldpm::nodes::NodeSet;
use proptest::prelude::*;

fn point() -> impl Strategy<Value = Vec3> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// Non-flat random tets (|V| ≥ 1e-3 in a box of side 2), either orientation.
fn tet() -> impl Strategy<Value = [Vec3; 4]> {
    [point(), point(), point(), point()]
        .prop_filter("flat tet", |x| tet_signed_volume(x).abs() > 1e-3)
}

fn max_edge(x: &[Vec3; 4]) -> f64 {
    TET_EDGES
        .iter()
        .map(|&[a, b]| (x[b] - x[a]).norm())
        .fold(0.0, f64::max)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Σ of the 12 signed sub-volumes = |V_tet|, for any radii (overlapping spheres and folded
    /// facets included) and either vertex orientation.
    #[test]
    fn signed_sub_volumes_partition_the_tet(x in tet(), s in prop::array::uniform4(0.0..0.7f64)) {
        let l = max_edge(&x);
        let r = s.map(|si| si * l);
        let f = tessellate_tet(&x, &r, 0, [0, 1, 2, 3], FacetNormal::Projected);
        let sum: f64 = f.iter().map(|q| q.sub_volumes[0] + q.sub_volumes[1]).sum();
        let v = tet_signed_volume(&x).abs();
        prop_assert!((sum - v).abs() <= 1e-12 * l * l * l, "sum {} vs V {}", sum, v);
        // Per node, the same in any vertex order: reversing the tet's orientation.
        let y = [x[1], x[0], x[2], x[3]];
        let ry = [r[1], r[0], r[2], r[3]];
        let g = tessellate_tet(&y, &ry, 0, [1, 0, 2, 3], FacetNormal::Projected);
        let mut pa = [0.0; 4];
        let mut pb = [0.0; 4];
        for (fa, fb) in f.iter().zip(&g) {
            for side in 0..2 {
                pa[fa.nodes[side] as usize] += fa.sub_volumes[side];
                pb[fb.nodes[side] as usize] += fb.sub_volumes[side];
            }
        }
        for k in 0..4 {
            prop_assert!((pa[k] - pb[k]).abs() <= 1e-12 * l * l * l);
        }
    }

    /// v_I + v_J = A*·ℓ/3 for every unfolded facet (both sub-volumes positive); with radii
    /// below half the shortest edge's gap-free limit most facets are unfolded.
    #[test]
    fn double_cone_volume_is_projected_area_times_length(x in tet(), s in prop::array::uniform4(0.0..0.3f64)) {
        let l = max_edge(&x);
        let r = s.map(|si| si * l);
        for q in tessellate_tet(&x, &r, 0, [0, 1, 2, 3], FacetNormal::Projected) {
            if q.sub_volumes[0] > 0.0 && q.sub_volumes[1] > 0.0 {
                let lhs = q.sub_volumes[0] + q.sub_volumes[1];
                prop_assert!((lhs - q.projected_area * q.length / 3.0).abs() <= 1e-12 * l * l * l);
            }
            // Frame: orthonormal, right-handed, n along the edge.
            prop_assert!((q.n.norm() - 1.0).abs() < 1e-12 && q.m.dot(&q.n).abs() < 1e-12);
            prop_assert!((q.l - q.n.cross(&q.m)).norm() < 1e-12);
            prop_assert!(q.triangle_normal.dot(&q.n) >= 0.0);
            prop_assert!(q.projected_area <= q.area * (1.0 + 1e-12));
            let c = (q.vertices[0] + q.vertices[1] + q.vertices[2]) / 3.0;
            prop_assert!((c - q.centroid).norm() < 1e-12);
        }
    }

    /// Zero radii: edge midpoints, face centroids, tet centroid (the barycentric dual).
    #[test]
    fn zero_radii_give_the_barycentric_dual(x in tet()) {
        let p = tessellation_points(&x, &[0.0; 4]);
        for (i, &[a, b]) in TET_EDGES.iter().enumerate() {
            prop_assert!((p.edges[i] - (x[a] + x[b]) / 2.0).norm() < 1e-14);
        }
        for k in 0..4 {
            let c: Vec3 = (0..4).filter(|&v| v != k).map(|v| x[v]).sum::<Vec3>() / 3.0;
            prop_assert!((p.faces[k] - c).norm() < 1e-14);
        }
        prop_assert!((p.tet - (x[0] + x[1] + x[2] + x[3]) / 4.0).norm() < 1e-14);
        for (f, q) in tessellate_tet(&x, &[0.0; 4], 0, [0, 1, 2, 3], FacetNormal::Projected).iter().enumerate() {
            prop_assert_eq!(q.nodes, FACET_EDGES[f].map(|a| a as u32));
        }
    }
}

/// Nodes of an n×n×n grid of cubes of side h and its Kuhn tets (6 per cube, conforming).
fn cube_mesh(n: usize, h: f64) -> (Vec<Vec3>, Vec<[u32; 4]>) {
    let id = |i: usize, j: usize, k: usize| (i * (n + 1) * (n + 1) + j * (n + 1) + k) as u32;
    let mut pos = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            for k in 0..=n {
                pos.push(Vec3::new(i as f64, j as f64, k as f64) * h);
            }
        }
    }
    let mut tets = Vec::new();
    let perms = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                for p in perms {
                    // Path from corner (0,0,0) to (1,1,1) stepping along axes p[0], p[1], p[2].
                    let mut c = [0usize; 3];
                    let mut t = [id(i, j, k); 4];
                    for s in 0..3 {
                        c[p[s]] = 1;
                        t[s + 1] = id(i + c[0], j + c[1], k + c[2]);
                    }
                    tets.push(t);
                }
            }
        }
    }
    (pos, tets)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Σ cell volumes = Σ tet volumes = cube volume (to 1e-10 relative), and the block masses
    /// reproduce the kinetic energy ½∫ρ|U + ω×x|² of a rigid motion of the whole cube, computed
    /// in closed form from the cube's moments. Random diameters up to 1.4·h make neighbouring
    /// spheres overlap, so facets fold.
    #[test]
    fn cells_partition_a_cube_and_carry_its_inertia(
        d in prop::collection::vec(0.0..1.4f64, 64),
        u in prop::array::uniform3(-1.0..1.0f64),
        w in prop::array::uniform3(-1.0..1.0f64),
    ) {
        let (n, h) = (3usize, 2.0);
        let (pos, tets) = cube_mesh(n, h);
        let nodes = NodeSet {
            diameters: (0..pos.len()).map(|i| d[i % d.len()] * h).collect(),
            positions: pos,
            n_surface: 0,
            d0: 1.0,
        };
        let facets = tessellate(&nodes, &tets, FacetNormal::Projected).unwrap();
        let rho = 2.4e-9;
        let cells = Cells::compute(&nodes.positions, &facets, rho).unwrap();
        let a = n as f64 * h;
        let vol = a * a * a;
        let tet_sum: f64 = tets.iter().map(|t| tet_signed_volume(&t.map(|i| nodes.positions[i as usize])).abs()).sum();
        prop_assert!((tet_sum - vol).abs() <= 1e-12 * vol);
        prop_assert!((cells.total_volume() - vol).abs() <= 1e-10 * vol);
        prop_assert!((cells.total_mass() - rho * vol).abs() <= 1e-10 * rho * vol);

        // Rigid motion: node velocities U + ω × x_N, rotation rates ω.
        let (uu, ww) = (Vec3::from(u), Vec3::from(w));
        let mut e = 0.0;
        for (x, mb) in nodes.positions.iter().zip(&cells.mass_block) {
            let v = uu + ww.cross(x);
            let q = Vec6::new(v.x, v.y, v.z, ww.x, ww.y, ww.z);
            e += 0.5 * q.dot(&(mb * q));
        }
        // Closed form for the cube [0, a]³ about the origin.
        let m = rho * vol;
        let s0 = Vec3::new(1.0, 1.0, 1.0) * (m * a / 2.0);
        let r0 = Mat3::from_fn(|i, j| rho * a.powi(5) * if i == j { 1.0 / 3.0 } else { 0.25 });
        let j0 = Mat3::identity() * r0.trace() - r0;
        let exact = 0.5 * (m * uu.norm_squared() + 2.0 * uu.dot(&ww.cross(&s0)) + ww.dot(&(j0 * ww)));
        let scale = 0.5 * m * (uu.norm_squared() + ww.norm_squared() * a * a);
        prop_assert!((e - exact).abs() <= 1e-10 * scale, "{} vs {}", e, exact);
        // Lumped = diagonal of the block.
        for (mb, ml) in cells.mass_block.iter().zip(&cells.mass_lumped) {
            prop_assert_eq!(mb.diagonal(), *ml);
        }
    }
}

#[test]
fn tessellation_is_deterministic() {
    let (pos, tets) = cube_mesh(3, 1.0);
    let nodes = NodeSet {
        diameters: (0..pos.len())
            .map(|i| 0.3 + 0.01 * (i % 7) as f64)
            .collect(),
        positions: pos,
        n_surface: 0,
        d0: 0.3,
    };
    let a = tessellate(&nodes, &tets, FacetNormal::Projected).unwrap();
    let b = tessellate(&nodes, &tets, FacetNormal::Projected).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.len(), 12 * tets.len());
}

/// A regular tet whose node 0 has a sphere reaching past the far face points: three facets
/// fold over (v_I + v_J < 0 with the topological sign). The signed sub-volumes still sum to V
/// exactly; the unsigned Workbench sum exceeds it (formulation §3.5 caveat).
#[test]
fn folded_facets_keep_the_signed_partition() {
    let s3 = 3f64.sqrt();
    let x = [
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.5, s3 / 2.0, 0.0),
        Vec3::new(0.5, s3 / 6.0, (2.0f64 / 3.0).sqrt()),
    ];
    let v = 2f64.sqrt() / 12.0;
    let f = tessellate_tet(
        &x,
        &[0.9, 0.05, 0.05, 0.05],
        0,
        [0, 1, 2, 3],
        FacetNormal::Projected,
    );
    let signed: f64 = f.iter().map(|q| q.sub_volumes[0] + q.sub_volumes[1]).sum();
    let unsigned: f64 = f
        .iter()
        .map(|q| q.sub_volumes[0].abs() + q.sub_volumes[1].abs())
        .sum();
    assert!((signed - v).abs() < 1e-15, "{signed} vs {v}");
    assert!(unsigned > v * (1.0 + 1e-3));
    assert!(f.iter().any(|q| q.sub_volumes[0] + q.sub_volumes[1] < 0.0));
    // Even folded, the stored triangle normal points from I to J and A* ≥ 0.
    for q in &f {
        assert!(q.triangle_normal.dot(&q.n) >= 0.0 && q.projected_area >= 0.0);
    }
}
