//! Integration tests of the mechanics layer against the formulation's test vectors (§9.2).

use ldpm::geometry::{Facet, FACET_EDGES};
use ldpm::math::{Vec3, Vec6};
use ldpm::mechanics::{facet_jump, facet_strain, tet_volumetric_strain, VolumetricStrain};

/// Any unit vector orthogonal to `n`, and `l = n × m`.
fn completion(n: &Vec3) -> (Vec3, Vec3) {
    let t = if n.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    let m = (t - n * n.dot(&t)).normalize();
    (m, n.cross(&m))
}

/// The irregular tetrahedron of §9.2.
fn irregular_nodes() -> [Vec3; 4] {
    [
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(2.0, 1.5, 3.0),
        Vec3::new(-1.0, 0.5, 0.0),
        Vec3::new(0.5, 2.0, 1.0),
    ]
}

/// Facets of the §9.2 tet with the centroids of its table and the projected normals (edge
/// directions); the triangle vertices and areas are irrelevant to the strain and left at zero.
fn irregular_facets() -> Vec<Facet> {
    let x = irregular_nodes();
    let c = [
        [1.117562, 0.905610, 1.257039],
        [0.949189, 0.768898, 1.155379],
        [0.323515, 0.638338, 0.439689],
        [0.488670, 0.604861, 0.676807],
        [0.552088, 0.852779, 0.584533],
        [0.885616, 0.956014, 0.923313],
        [0.565547, 1.063751, 1.306001],
        [0.628734, 0.864857, 1.182543],
        [0.824521, 1.306936, 1.486544],
        [1.056081, 1.244754, 1.464746],
        [0.299152, 1.134512, 0.959826],
        [0.197183, 0.969096, 0.599249],
    ];
    (0..12)
        .map(|k| {
            let [a, b] = FACET_EDGES[k];
            let e = x[b] - x[a];
            let n = e.normalize();
            let (m, l) = completion(&n);
            Facet {
                tet: 0,
                nodes: [a as u32, b as u32],
                vertices: [Vec3::zeros(); 3],
                centroid: Vec3::new(c[k][0], c[k][1], c[k][2]),
                area: 0.0,
                projected_area: 0.0,
                triangle_normal: n,
                n,
                m,
                l,
                length: e.norm(),
                sub_volumes: [0.0, 0.0],
            }
        })
        .collect()
}

#[test]
fn irregular_tet_strain_table_9_2() {
    let x = irregular_nodes();
    let facets = irregular_facets();
    let mut q = [Vec6::zeros(); 4];
    q[1] = Vec6::new(1e-3, 2e-3, -1e-3, 5e-4, 0.0, 0.0);
    // (facet, ℓ, e_N, e_T) from §9.2.
    let table = [
        (0, 3.5, 1.155620e-4, 9.374094e-4),
        (1, 3.5, 1.050459e-4, 9.591431e-4),
        (6, 4.358899, 1.154013e-4, 7.375708e-4),
        (7, 4.358899, 1.029481e-4, 7.607243e-4),
        (8, 2.549510, -3.186813e-4, 1.185931e-3),
        (9, 2.549510, -3.290860e-4, 1.191467e-3),
    ];
    for (k, f) in facets.iter().enumerate() {
        let (i, j) = (f.nodes[0] as usize, f.nodes[1] as usize);
        let e = facet_strain(f, &x[i], &x[j], &q[i], &q[j]);
        let et = e[1].hypot(e[2]);
        match table.iter().find(|r| r.0 == k) {
            Some(&(_, len, en, etr)) => {
                assert!(
                    (f.length - len).abs() < 1e-6,
                    "facet {k} length {}",
                    f.length
                );
                assert!(
                    (e[0] - en).abs() < 2e-5 * en.abs(),
                    "facet {k} e_N {} vs {en}",
                    e[0]
                );
                assert!((et - etr).abs() < 2e-5 * etr, "facet {k} e_T {et} vs {etr}");
            }
            None => {
                assert_eq!(e, [0.0; 3], "facet {k} does not touch node 1");
            }
        }
    }
}

#[test]
fn irregular_tet_rigid_motion_has_no_jump() {
    let x = irregular_nodes();
    let t = Vec3::new(0.3, -0.2, 0.7);
    let w = Vec3::new(1e-3, -2e-3, 5e-4);
    let q: Vec<Vec6> = x
        .iter()
        .map(|xi| {
            let u = t + w.cross(xi);
            Vec6::new(u.x, u.y, u.z, w.x, w.y, w.z)
        })
        .collect();
    for f in irregular_facets() {
        let (i, j) = (f.nodes[0] as usize, f.nodes[1] as usize);
        let jump = facet_jump(&f, &x[i], &x[j], &q[i], &q[j]);
        assert!(jump.norm() < 1e-15, "jump {}", jump.norm());
    }
}

#[test]
fn irregular_tet_affine_field_gives_n_eps_n() {
    let x = irregular_nodes();
    let eps = nalgebra::Matrix3::new(1e-3, 2e-4, -3e-4, 2e-4, -5e-4, 1e-4, -3e-4, 1e-4, 7e-4);
    let q: Vec<Vec6> = x
        .iter()
        .map(|xi| {
            let u = eps * xi;
            Vec6::new(u.x, u.y, u.z, 0.0, 0.0, 0.0)
        })
        .collect();
    for f in irregular_facets() {
        let (i, j) = (f.nodes[0] as usize, f.nodes[1] as usize);
        let e = facet_strain(&f, &x[i], &x[j], &q[i], &q[j]);
        let expect = f.n.dot(&(eps * f.n));
        assert!((e[0] - expect).abs() < 1e-15, "{} vs {expect}", e[0]);
        // The tet's e_V under the same field: tr(ε)/3 to first order (§4.3).
        let u = [eps * x[0], eps * x[1], eps * x[2], eps * x[3]];
        let lin = tet_volumetric_strain(&x, &u, VolumetricStrain::Linear);
        assert!((lin - eps.trace() / 3.0).abs() < 1e-15);
        let nl = tet_volumetric_strain(&x, &u, VolumetricStrain::Nonlinear);
        let exact = ((nalgebra::Matrix3::identity() + eps).determinant() - 1.0) / 3.0;
        assert!((nl - exact).abs() < 1e-14);
    }
}
