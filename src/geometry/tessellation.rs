//! The LDPM tessellation: edge, face and tet points and the 12 facets of a tet (formulation §3.2–3.5).
//!
//! For one tetrahedron with vertices `x_a` and tessellation radii `r_a` (particle radius `d/2`;
//! surface nodes act with `1.1·d0/2`, see [`NodeSet::tessellation_diameter`]):
//!
//! * edge points `E_ab = G(x_a, r_a; x_b, r_b)` (§3.2, item 1), the middle of the mortar gap on
//!   the edge;
//! * face points `F_k = ⅓ Σ G(E_opp, 0; x_v, r_v)` over the three vertices `v` of the face
//!   opposite `k` (§3.2, item 2);
//! * the tet point `T = ¼ Σ_k G(F_k, 0; x_k, r_k)` (§3.2, item 3);
//!
//! with the gap-midpoint rule `G(p, r_p; x_b, r_b) = p + u·(r_p + (L − r_p − r_b)/2)`,
//! `L = |x_b − p|`, `u = (x_b − p)/L`. Each edge `(a, b)` carries two facets `{T, F_k, E_ab}`, one
//! per face containing it, in the order of [`FACET_EDGES`] / [`FACET_OPPOSITE`] (§3.3).
//!
//! ## Orientation and signed sub-volumes
//!
//! The stored vertex order follows the Workbench rule of §3.3: start from `[T, F, E]` and swap to
//! `[T, E, F]` when `(F − T) × (E − T)` points against `x_b − x_a`, so that the stored triangle
//! normal always points from `I = a` to `J = b` and the projected area
//! `A* = A·|n_f·e_IJ|` (§3.4) is never negative.
//!
//! The sub-volumes `[v_I, v_J]` (§3.5) are **signed** with the *topological* orientation of the
//! facet, i.e. the orientation the facet has as part of the boundary of the cone of `I` in a
//! tessellation by the barycentric dual (all radii zero). For an ordinary facet the two
//! orientations agree and `v_I, v_J > 0`, `v_I + v_J = A*·ℓ/3`. Where overlapping spheres fold a
//! facet (its plane no longer separates `I` from `J`, or the triangle even turns over), the signed
//! values still partition the tet exactly: `Σ_facets (v_I + v_J) = |V_tet|`, whatever the
//! orientation of the tet's vertex order. The Workbench file stores the unsigned
//! `|v_I| + |v_J|` instead (see [`crate::io::workbench`]).
//!
//! ## Tangents
//!
//! `m` is the projection onto the plane orthogonal to `n` of the Cartesian axis least aligned
//! with `n` (smallest `|n_i|`, the lowest index on ties), normalised; `l = n × m`
//! ([`tangents`]). This is deterministic and bit-reproducible; the Workbench draws `m` at random
//! and the isotropic facet laws do not depend on the choice (§3.4).

use crate::error::{Error, Result};
use crate::geometry::facet::{Facet, FacetNormal, FACET_EDGES, FACET_OPPOSITE};
use crate::math::Vec3;
use crate::nodes::NodeSet;

#[cfg(feature = "parallel")]
use rayon::prelude::*;

/// The 6 edges of a tetrahedron as local vertex pairs, in the order of the edge points of
/// [`TetPoints::edges`].
pub const TET_EDGES: [[usize; 2]; 6] = [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]];

/// Orientation sign of the triangle `[T, F, E]` of each of the 12 facets relative to its edge
/// direction `x_b − x_a`, in a positively oriented tet tessellated by the barycentric dual
/// (all radii zero). Multiplied by the sign of the tet's orientation it gives the topological
/// orientation used to sign the sub-volumes (module docs).
///
/// Derived once from the barycentric dual of the unit corner tet; checked by a unit test.
pub const TOPOLOGICAL_SIGN: [f64; 12] = [
    1.0, -1.0, -1.0, 1.0, 1.0, -1.0, 1.0, -1.0, -1.0, 1.0, 1.0, -1.0,
];

/// A tet is rejected as flat by [`tessellate`] when `|V| < FLAT_TET_TOLERANCE · ℓ_max³`.
pub const FLAT_TET_TOLERANCE: f64 = 1e-12;

/// Index in [`TET_EDGES`] of the edge joining local vertices `a` and `b` (any order).
#[inline]
pub fn edge_index(a: usize, b: usize) -> usize {
    let (a, b) = if a < b { (a, b) } else { (b, a) };
    match (a, b) {
        (0, 1) => 0,
        (0, 2) => 1,
        (0, 3) => 2,
        (1, 2) => 3,
        (1, 3) => 4,
        _ => 5,
    }
}

/// The gap-midpoint rule `G(p, r_p; x_b, r_b)` of §3.2: the point on the segment from `p` to
/// `x_b` midway between the sphere of radius `r_p` around `p` and the sphere of radius `r_b`
/// around `x_b` (mm). With a negative gap (overlapping spheres) the point still lies on the line,
/// possibly outside the segment. `p = x_b` gives non-finite coordinates.
#[inline]
pub fn gap_point(p: &Vec3, r_p: f64, x_b: &Vec3, r_b: f64) -> Vec3 {
    let d = x_b - p;
    let len = d.norm();
    p + d * ((r_p + 0.5 * (len - r_p - r_b)) / len)
}

/// The tessellation points of one tet (§3.2), mm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TetPoints {
    /// Edge points `E_ab`, in the order of [`TET_EDGES`].
    pub edges: [Vec3; 6],
    /// Face points `F_k`, `k` being the local vertex opposite the face.
    pub faces: [Vec3; 4],
    /// The tet point `T`.
    pub tet: Vec3,
}

/// Edge, face and tet points of a tet with vertices `x` (mm) and tessellation radii `r` (mm),
/// by the gap-midpoint rule of §3.2.
pub fn tessellation_points(x: &[Vec3; 4], r: &[f64; 4]) -> TetPoints {
    let edges = TET_EDGES.map(|[a, b]| gap_point(&x[a], r[a], &x[b], r[b]));
    let mut faces = [Vec3::zeros(); 4];
    for (k, face) in faces.iter_mut().enumerate() {
        let mut sum = Vec3::zeros();
        for v in (0..4).filter(|&v| v != k) {
            // The edge of this face opposite v: the two remaining vertices.
            let mut opp = (0..4).filter(|&w| w != k && w != v);
            let (o0, o1) = (opp.next().unwrap_or(0), opp.next().unwrap_or(0));
            sum += gap_point(&edges[edge_index(o0, o1)], 0.0, &x[v], r[v]);
        }
        *face = sum / 3.0;
    }
    let mut t = Vec3::zeros();
    for k in 0..4 {
        t += gap_point(&faces[k], 0.0, &x[k], r[k]);
    }
    TetPoints {
        edges,
        faces,
        tet: t / 4.0,
    }
}

/// Signed volume `det[x1 − x0, x2 − x0, x3 − x0]/6` of a tet, mm³ (positive for a right-handed
/// vertex order).
#[inline]
pub fn tet_signed_volume(x: &[Vec3; 4]) -> f64 {
    (x[1] - x[0]).dot(&(x[2] - x[0]).cross(&(x[3] - x[0]))) / 6.0
}

/// Deterministic unit tangents `(m, l)` of a unit normal `n`: `m` is the projection of the
/// Cartesian axis least aligned with `n` (smallest `|n_i|`, lowest index on ties) onto the plane
/// orthogonal to `n`, normalised, and `l = n × m`.
pub fn tangents(n: &Vec3) -> (Vec3, Vec3) {
    let mut i = 0;
    for j in 1..3 {
        if n[j].abs() < n[i].abs() {
            i = j;
        }
    }
    let mut axis = Vec3::zeros();
    axis[i] = 1.0;
    let m = (axis - n * n[i]).normalize();
    let l = n.cross(&m);
    (m, l)
}

/// Signed volume `det[p0 − x, p1 − x, p2 − x]/6` of the cone from `x` over a triangle, mm³.
#[inline]
fn cone_volume(x: &Vec3, p: &[Vec3; 3]) -> f64 {
    (p[0] - x).dot(&(p[1] - x).cross(&(p[2] - x))) / 6.0
}

/// Builds facet `slot` (0..12) of a tet from its triangle given in the Workbench order
/// `[T, F, E]`, the end nodes' positions `x_a`, `x_b` and the sign of the tet's orientation.
///
/// This is the single place where a facet's geometric quantities are derived; it is shared by
/// the tessellation and by the Workbench reader ([`crate::io::workbench`]).
#[allow(clippy::too_many_arguments)]
pub fn facet_from_triangle(
    tfe: [Vec3; 3],
    x_a: &Vec3,
    x_b: &Vec3,
    slot: usize,
    tet_orientation: f64,
    tet: u32,
    nodes: [u32; 2],
    normal: FacetNormal,
) -> Facet {
    let edge = x_b - x_a;
    let length = edge.norm();
    let e = edge / length;
    let mut cross = (tfe[1] - tfe[0]).cross(&(tfe[2] - tfe[0]));
    // Workbench orientation rule (§3.3): the stored normal points from I to J.
    let swapped = cross.dot(&edge) < 0.0;
    let vertices = if swapped {
        cross = -cross;
        [tfe[0], tfe[2], tfe[1]]
    } else {
        tfe
    };
    let twice_area = cross.norm();
    let area = 0.5 * twice_area;
    let triangle_normal = if twice_area > 0.0 {
        cross / twice_area
    } else {
        e
    };
    let projected_area = area * triangle_normal.dot(&e).abs();
    let centroid = (vertices[0] + vertices[1] + vertices[2]) / 3.0;
    // Topological orientation of the stored triangle relative to the cone of I (module docs).
    let topo = TOPOLOGICAL_SIGN[slot % 12] * if tet_orientation < 0.0 { -1.0 } else { 1.0 };
    let sign = if swapped { -topo } else { topo };
    let sub_volumes = [
        sign * cone_volume(x_a, &vertices),
        -sign * cone_volume(x_b, &vertices),
    ];
    let n = match normal {
        FacetNormal::Projected => e,
        FacetNormal::Actual => triangle_normal,
    };
    let (m, l) = tangents(&n);
    Facet {
        tet,
        nodes,
        vertices,
        centroid,
        area,
        projected_area,
        triangle_normal,
        n,
        m,
        l,
        length,
        sub_volumes,
    }
}

/// The 12 facets of one tet (§3.3) with vertices `x` (mm), tessellation radii `r` (mm), tet
/// index `tet` and global node ids `nodes`, in the order of [`FACET_EDGES`].
///
/// The caller guarantees a non-flat tet ([`tessellate`] checks it); a flat tet gives non-finite
/// values, never a panic.
pub fn tessellate_tet(
    x: &[Vec3; 4],
    r: &[f64; 4],
    tet: u32,
    nodes: [u32; 4],
    normal: FacetNormal,
) -> [Facet; 12] {
    let pts = tessellation_points(x, r);
    let orientation = tet_signed_volume(x);
    std::array::from_fn(|f| {
        let [a, b] = FACET_EDGES[f];
        let k = FACET_OPPOSITE[f];
        facet_from_triangle(
            [pts.tet, pts.faces[k], pts.edges[edge_index(a, b)]],
            &x[a],
            &x[b],
            f,
            orientation,
            tet,
            [nodes[a], nodes[b]],
            normal,
        )
    })
}

/// Checks a node set for use by the tessellation: matching lengths, finite positions, finite
/// non-negative diameters and `d0`.
pub fn validate_nodes(nodes: &NodeSet) -> Result<()> {
    if nodes.diameters.len() != nodes.positions.len() {
        return Err(Error::Invalid(format!(
            "node set has {} positions but {} diameters",
            nodes.positions.len(),
            nodes.diameters.len()
        )));
    }
    if nodes.n_surface > nodes.len() {
        return Err(Error::param(
            "n_surface",
            nodes.n_surface,
            &format!("must be <= the number of nodes ({})", nodes.len()),
        ));
    }
    if nodes.n_surface > 0 || nodes.diameters.iter().any(|&d| d <= 0.0) {
        crate::error::check_positive("d0", nodes.d0)?;
    } else {
        crate::error::check_non_negative("d0", nodes.d0)?;
    }
    if nodes.len() > u32::MAX as usize {
        return Err(Error::Invalid(format!(
            "too many nodes ({}) for u32 ids",
            nodes.len()
        )));
    }
    for (i, (p, &d)) in nodes.positions.iter().zip(&nodes.diameters).enumerate() {
        if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
            return Err(Error::Geometry(format!(
                "node {i} has a non-finite position ({}, {}, {})",
                p.x, p.y, p.z
            )));
        }
        if !(d.is_finite() && d >= 0.0) {
            return Err(Error::param(
                &format!("diameter of node {i}"),
                d,
                "must be finite and >= 0",
            ));
        }
    }
    Ok(())
}

/// Vertex positions of tet `t` after checking its ids (< `n`) and that it is not flat
/// (`|V| ≥ FLAT_TET_TOLERANCE·ℓ_max³`).
pub fn checked_tet(positions: &[Vec3], t: usize, tet: &[u32; 4]) -> Result<[Vec3; 4]> {
    for &id in tet {
        if id as usize >= positions.len() {
            return Err(Error::Geometry(format!(
                "tet {t} {tet:?} refers to node {id}, but there are only {} nodes",
                positions.len()
            )));
        }
    }
    let x = tet.map(|i| positions[i as usize]);
    let lmax = TET_EDGES
        .iter()
        .map(|&[a, b]| (x[b] - x[a]).norm())
        .fold(0.0, f64::max);
    let v = tet_signed_volume(&x);
    let flat = v.is_nan() || v.abs() < FLAT_TET_TOLERANCE * lmax * lmax * lmax || lmax == 0.0;
    if flat {
        return Err(Error::Geometry(format!(
            "tet {t} {tet:?} is flat: volume {v:e} mm³ < {FLAT_TET_TOLERANCE:e}·ℓ³ (ℓ = {lmax:e} mm)"
        )));
    }
    Ok(x)
}

/// Tessellates every tet of a mesh: 12 facets per tet, tet by tet, in the order of
/// [`FACET_EDGES`] (the Workbench row order).
///
/// Node ids are validated, flat tets (`|V| < 1e-12·ℓ³`) are rejected with
/// [`Error::Geometry`]. Surface nodes act with diameter `1.1·d0`
/// ([`NodeSet::tessellation_diameter`]). The result is the same, bit for bit, with or without
/// the `parallel` feature and for any number of threads.
pub fn tessellate(nodes: &NodeSet, tets: &[[u32; 4]], normal: FacetNormal) -> Result<Vec<Facet>> {
    validate_nodes(nodes)?;
    if tets.len() > u32::MAX as usize {
        return Err(Error::Invalid(format!(
            "too many tets ({}) for u32 ids",
            tets.len()
        )));
    }
    for (t, tet) in tets.iter().enumerate() {
        checked_tet(&nodes.positions, t, tet)?;
    }
    let radii = nodes.tessellation_radii();
    let one = |(t, tet): (usize, &[u32; 4])| {
        let x = tet.map(|i| nodes.positions[i as usize]);
        let r = tet.map(|i| radii[i as usize]);
        tessellate_tet(&x, &r, t as u32, *tet, normal)
    };
    #[cfg(feature = "parallel")]
    let blocks: Vec<[Facet; 12]> = tets.par_iter().enumerate().map(one).collect();
    #[cfg(not(feature = "parallel"))]
    let blocks: Vec<[Facet; 12]> = tets.iter().enumerate().map(one).collect();
    Ok(blocks.into_flattened())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topological_sign_table_is_the_barycentric_dual_orientation() {
        let x = [Vec3::zeros(), Vec3::x(), Vec3::y(), Vec3::z()];
        let c = (x[0] + x[1] + x[2] + x[3]) / 4.0;
        for f in 0..12 {
            let [a, b] = FACET_EDGES[f];
            let k = FACET_OPPOSITE[f];
            let face: Vec3 = (0..4).filter(|&v| v != k).map(|v| x[v]).sum::<Vec3>() / 3.0;
            let e = (x[a] + x[b]) / 2.0;
            let s = (face - c).cross(&(e - c)).dot(&(x[b] - x[a]));
            assert_eq!(s.signum(), TOPOLOGICAL_SIGN[f], "facet {f}");
        }
    }

    #[test]
    fn gap_point_is_midway_between_surfaces() {
        let p = gap_point(&Vec3::zeros(), 1.0, &Vec3::new(10.0, 0.0, 0.0), 3.0);
        // Surfaces at x = 1 and x = 7.
        assert!((p - Vec3::new(4.0, 0.0, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn tangents_are_orthonormal_and_deterministic() {
        for n in [
            Vec3::x(),
            Vec3::new(1.0, 1.0, 1.0).normalize(),
            Vec3::new(-0.2, 0.9, 0.1).normalize(),
        ] {
            let (m, l) = tangents(&n);
            assert!((m.norm() - 1.0).abs() < 1e-15);
            assert!(m.dot(&n).abs() < 1e-15);
            assert!((l - n.cross(&m)).norm() < 1e-15);
        }
    }

    #[cfg(feature = "parallel")]
    #[test]
    fn same_bits_for_any_thread_count() {
        // A 3×3×3 lattice split into tets along a fixed pattern, with varied diameters.
        let mut positions = Vec::new();
        for i in 0..4 {
            for j in 0..4 {
                for k in 0..4 {
                    positions.push(Vec3::new(i as f64, j as f64 + 0.1 * i as f64, k as f64));
                }
            }
        }
        let id = |i: u32, j: u32, k: u32| i * 16 + j * 4 + k;
        let mut tets = Vec::new();
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..3 {
                    let c = [
                        id(i, j, k),
                        id(i + 1, j, k),
                        id(i, j + 1, k),
                        id(i, j, k + 1),
                    ];
                    let d = [
                        id(i + 1, j + 1, k + 1),
                        id(i + 1, j + 1, k),
                        id(i + 1, j, k + 1),
                        id(i, j + 1, k + 1),
                    ];
                    tets.push(c);
                    tets.push(d);
                }
            }
        }
        let nodes = NodeSet {
            diameters: (0..positions.len())
                .map(|i| 0.2 + 0.03 * (i % 5) as f64)
                .collect(),
            positions,
            n_surface: 3,
            d0: 0.25,
        };
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| tessellate(&nodes, &tets, FacetNormal::Projected).unwrap())
        };
        let (a, b) = (run(1), run(3));
        assert_eq!(a.len(), 12 * tets.len());
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(format!("{x:?}"), format!("{y:?}"));
        }
    }

    #[test]
    fn flat_and_out_of_range_tets_are_rejected() {
        let nodes = NodeSet {
            positions: vec![
                Vec3::zeros(),
                Vec3::x(),
                Vec3::y(),
                Vec3::new(1.0, 1.0, 0.0),
            ],
            diameters: vec![0.1; 4],
            n_surface: 0,
            d0: 0.1,
        };
        assert!(matches!(
            tessellate(&nodes, &[[0, 1, 2, 3]], FacetNormal::Projected),
            Err(Error::Geometry(_))
        ));
        assert!(tessellate(&nodes, &[[0, 1, 2, 4]], FacetNormal::Projected).is_err());
        assert!(tessellate(&nodes, &[[0, 1, 1, 2]], FacetNormal::Projected).is_err());
    }
}
