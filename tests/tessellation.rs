//! Tessellation test vectors of formulation §9.1 (regular tet) and §9.2 (irregular tet).
//!
//! Every reference number below is quoted from the spec (printed to 6 digits, so compared to
//! half a unit of the last printed digit) or derived in closed form.

use ldpm::geometry::tessellation::{
    tessellate, tessellate_tet, tessellation_points, tet_signed_volume, TET_EDGES,
};
use ldpm::geometry::{FacetNormal, FACET_EDGES};
use ldpm::math::Vec3;
use ldpm::nodes::NodeSet;

fn v(x: f64, y: f64, z: f64) -> Vec3 {
    Vec3::new(x, y, z)
}

/// |a − b| ≤ 5e-7 per component (6 printed decimals).
fn close3(a: &Vec3, b: &Vec3, what: &str) {
    for i in 0..3 {
        assert!(
            (a[i] - b[i]).abs() <= 5.01e-7,
            "{what}: got {a:?}, expected {b:?}"
        );
    }
}

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!((a - b).abs() <= tol, "{what}: got {a}, expected {b}");
}

fn regular() -> [Vec3; 4] {
    let s3 = 3f64.sqrt();
    [
        v(0.0, 0.0, 0.0),
        v(1.0, 0.0, 0.0),
        v(0.5, s3 / 2.0, 0.0),
        v(0.5, s3 / 6.0, (2.0f64 / 3.0).sqrt()),
    ]
}

#[test]
fn regular_tet_section_9_1() {
    let x = regular();
    for r in [0.0, 0.3] {
        let pts = tessellation_points(&x, &[r; 4]);
        close3(&pts.tet, &v(0.5, 0.288675, 0.204124), "T");
        let f = tessellate_tet(&x, &[r; 4], 0, [0, 1, 2, 3], FacetNormal::Projected);
        close3(
            &f[0].centroid,
            &v(0.5, 0.128300, 0.158763),
            "facet 0 centroid",
        );
        close3(
            &f[1].centroid,
            &v(0.5, 0.192450, 0.068041),
            "facet 1 centroid",
        );
        let mut sum = 0.0;
        for (i, q) in f.iter().enumerate() {
            close(q.area, 0.0294628, 5e-8, &format!("A facet {i}"));
            close(q.projected_area, 0.0294628, 5e-8, &format!("A* facet {i}"));
            close(q.triangle_normal.dot(&q.n), 1.0, 5e-7, "cos");
            close(q.sub_volumes[0], 0.00491046, 5e-9, "v_I");
            close(q.sub_volumes[1], 0.00491046, 5e-9, "v_J");
            sum += q.sub_volumes[0] + q.sub_volumes[1];
        }
        close(sum, 0.1178511, 5e-8, "sum of sub-volumes");
        close(tet_signed_volume(&x), 0.1178511, 5e-8, "V_tet");
    }
}

fn irregular() -> ([Vec3; 4], [f64; 4]) {
    (
        [
            v(1.0, 0.0, 0.0),
            v(2.0, 1.5, 3.0),
            v(-1.0, 0.5, 0.0),
            v(0.5, 2.0, 1.0),
        ],
        [0.3, 0.45, 0.5, 0.6],
    )
}

#[test]
fn irregular_tet_points_section_9_2() {
    let (x, r) = irregular();
    close(6.0 * tet_signed_volume(&x), -7.75, 1e-12, "det");
    let pts = tessellation_points(&x, &r);
    let e = [
        v(1.478571, 0.717857, 1.435714),
        v(0.097014, 0.225746, 0.0),
        v(0.782733, 0.869069, 0.434535),
        v(0.517206, 1.005735, 1.517206),
        v(1.294126, 1.735291, 2.058835),
        v(-0.281980, 1.218020, 0.478680),
    ];
    for (i, ei) in e.iter().enumerate() {
        close3(&pts.edges[i], ei, &format!("E{:?}", TET_EDGES[i]));
    }
    let f = [
        v(0.513841, 1.262605, 1.384845),
        v(0.207935, 0.766356, 0.303114),
        v(1.208521, 1.076060, 1.319452),
        v(0.703400, 0.665924, 1.014471),
    ];
    for (k, fk) in f.iter().enumerate() {
        close3(&pts.faces[k], fk, &format!("F{k}"));
    }
    close3(&pts.tet, &v(0.665595, 0.922912, 1.015952), "T");
}

/// (centroid, A, cos, A*, v_I + v_J) of the 12 facets, §9.2 table.
const TABLE: [([f64; 3], f64, f64, f64, f64); 12] = [
    (
        [1.117562, 0.905610, 1.257039],
        0.134146,
        0.588621,
        0.078961,
        0.092121,
    ),
    (
        [0.949189, 0.768898, 1.155379],
        0.114525,
        0.585934,
        0.067104,
        0.078288,
    ),
    (
        [0.323515, 0.638338, 0.439689],
        0.206559,
        0.758512,
        0.156677,
        0.107666,
    ),
    (
        [0.488670, 0.604861, 0.676807],
        0.157255,
        0.771900,
        0.121385,
        0.083414,
    ),
    (
        [0.552088, 0.852779, 0.584533],
        0.178068,
        0.836417,
        0.148939,
        0.113754,
    ),
    (
        [0.885616, 0.956014, 0.923313],
        0.180876,
        0.834398,
        0.150923,
        0.115269,
    ),
    (
        [0.565547, 1.063751, 1.306001],
        0.073158,
        0.868647,
        0.063548,
        0.092333,
    ),
    (
        [0.628734, 0.864857, 1.182543],
        0.067339,
        0.868449,
        0.058480,
        0.084970,
    ),
    (
        [0.824521, 1.306936, 1.486544],
        0.259134,
        0.595440,
        0.154299,
        0.131129,
    ),
    (
        [1.056081, 1.244754, 1.464746],
        0.258550,
        0.566668,
        0.146512,
        0.124511,
    ),
    (
        [0.299152, 1.134512, 0.959826],
        0.294753,
        0.583420,
        0.171965,
        0.134431,
    ),
    (
        [0.197183, 0.969096, 0.599249],
        0.296469,
        0.577232,
        0.171131,
        0.133779,
    ),
];

#[test]
fn irregular_tet_facets_section_9_2() {
    let (x, r) = irregular();
    let normals = [
        v(0.285714, 0.428571, 0.857143),
        v(-0.970143, 0.242536, 0.0),
        v(-0.218218, 0.872872, 0.436436),
        v(-0.688247, -0.229416, -0.688247),
        v(-0.588348, 0.196116, -0.784465),
        v(0.639602, 0.639602, 0.426401),
    ];
    let facets = tessellate_tet(&x, &r, 7, [10, 11, 12, 13], FacetNormal::Projected);
    let mut parts = [0.0; 4];
    for (i, q) in facets.iter().enumerate() {
        let (c, a, cos, ap, vol) = TABLE[i];
        let [la, lb] = FACET_EDGES[i];
        assert_eq!(q.tet, 7);
        assert_eq!(q.nodes, [10 + la as u32, 10 + lb as u32]);
        close3(&q.centroid, &v(c[0], c[1], c[2]), &format!("centroid {i}"));
        close(q.area, a, 5e-7, &format!("A {i}"));
        close(q.triangle_normal.dot(&q.n), cos, 5e-7, &format!("cos {i}"));
        close(q.projected_area, ap, 5e-7, &format!("A* {i}"));
        close(
            q.sub_volumes[0] + q.sub_volumes[1],
            vol,
            5e-7,
            &format!("vol {i}"),
        );
        assert!(q.sub_volumes[0] > 0.0 && q.sub_volumes[1] > 0.0);
        close3(&q.n, &normals[i / 2], &format!("n {i}"));
        close(q.length, (x[lb] - x[la]).norm(), 1e-15, "length");
        // The stored triangle normal points from I to J (§3.3).
        assert!(q.triangle_normal.dot(&(x[lb] - x[la])) > 0.0);
        parts[la] += q.sub_volumes[0];
        parts[lb] += q.sub_volumes[1];
    }
    let expected = [0.267343, 0.296791, 0.322864, 0.404669];
    for k in 0..4 {
        close(
            parts[k],
            expected[k],
            5e-7,
            &format!("cell part of node {k}"),
        );
    }
    close(parts.iter().sum::<f64>(), 1.291667, 5e-7, "V");
    close(parts.iter().sum::<f64>(), 7.75 / 6.0, 1e-14, "V exact");
}

#[test]
fn irregular_tet_actual_normal_uses_triangle_normal() {
    let (x, r) = irregular();
    let facets = tessellate_tet(&x, &r, 0, [0, 1, 2, 3], FacetNormal::Actual);
    for (i, q) in facets.iter().enumerate() {
        close(q.mechanics_area(FacetNormal::Actual), TABLE[i].1, 5e-7, "A");
        assert_eq!(q.n, q.triangle_normal);
        let [a, b] = FACET_EDGES[i];
        assert!(q.n.dot(&(x[b] - x[a])) > 0.0);
        assert!(q.m.dot(&q.n).abs() < 1e-14 && q.l.dot(&q.n).abs() < 1e-14);
    }
}

#[test]
fn tessellate_mesh_uses_surface_node_diameter() {
    // The irregular tet with node 0 a surface node: d0 = 0.6/1.1 gives the same 0.6 diameter.
    let (x, r) = irregular();
    let nodes = NodeSet {
        positions: x.to_vec(),
        diameters: vec![0.0, 0.9, 1.0, 1.2],
        n_surface: 1,
        d0: 0.6 / 1.1,
    };
    let got = tessellate(&nodes, &[[0, 1, 2, 3]], FacetNormal::Projected).unwrap();
    let want = tessellate_tet(&x, &r, 0, [0, 1, 2, 3], FacetNormal::Projected);
    assert_eq!(got.len(), 12);
    for (g, w) in got.iter().zip(&want) {
        close3(&g.centroid, &w.centroid, "centroid");
        close(g.projected_area, w.projected_area, 1e-15, "A*");
    }
}
