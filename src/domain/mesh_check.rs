//! Topological and geometric checks of a closed triangle mesh beyond its edges: vertex
//! manifoldness (the triangles around a vertex form one fan) and self-intersection (no two
//! triangles without a common vertex cross or touch).
//!
//! The intersection test is exact in sign (Shewchuk's orientation predicate through `robust`).
//! Candidate pairs come from a uniform grid over the triangles' bounding boxes, visited in a
//! fixed order, so the reported pair is deterministic. Not detected: coplanar overlaps and
//! crossings between triangles that share a vertex.

use crate::error::{Error, Result};
use crate::math::Vec3;
use robust::{orient3d, Coord3D};
use std::collections::BTreeMap;

/// The first vertex (in index order) whose incident triangles split into more than one fan:
/// `(vertex, number of fans)`. `triangles` must be closed and edge-manifold (every edge in
/// exactly two triangles).
pub(crate) fn non_manifold_vertex(
    n_vertices: usize,
    triangles: &[[u32; 3]],
) -> Option<(u32, usize)> {
    let mut incident: Vec<Vec<u32>> = vec![Vec::new(); n_vertices];
    for (t, tri) in triangles.iter().enumerate() {
        for &v in tri {
            incident[v as usize].push(t as u32);
        }
    }
    for (v, tris) in incident.iter().enumerate() {
        if tris.len() < 3 {
            continue;
        }
        // Union–find over the incident triangles, joined across the edges (v, w).
        let mut parent: Vec<usize> = (0..tris.len()).collect();
        fn find(p: &mut [usize], mut i: usize) -> usize {
            while p[i] != i {
                p[i] = p[p[i]];
                i = p[i];
            }
            i
        }
        let mut by_other: BTreeMap<u32, usize> = BTreeMap::new();
        for (k, &t) in tris.iter().enumerate() {
            for &w in &triangles[t as usize] {
                if w as usize == v {
                    continue;
                }
                if let Some(&j) = by_other.get(&w) {
                    let (a, b) = (find(&mut parent, k), find(&mut parent, j));
                    parent[a] = b;
                } else {
                    by_other.insert(w, k);
                }
            }
        }
        let fans = (0..tris.len())
            .filter(|&k| find(&mut parent, k) == k)
            .count();
        if fans > 1 {
            return Some((v as u32, fans));
        }
    }
    None
}

fn c(p: &Vec3) -> Coord3D<f64> {
    Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// Sign of the orientation of (a, b, c, d): −1, 0, 1 (convention irrelevant here, only
/// equality of signs is used).
fn orient(a: &Vec3, b: &Vec3, cc: &Vec3, d: &Vec3) -> i8 {
    let o = orient3d(c(a), c(b), c(cc), c(d));
    if o > 0.0 {
        1
    } else if o < 0.0 {
        -1
    } else {
        0
    }
}

/// Whether the segment pq meets the triangle abc (crossing or touching), ignoring the coplanar
/// case.
fn segment_meets_triangle(p: &Vec3, q: &Vec3, t: &[Vec3; 3]) -> bool {
    let sp = orient(&t[0], &t[1], &t[2], p);
    let sq = orient(&t[0], &t[1], &t[2], q);
    if sp == 0 && sq == 0 || sp * sq > 0 {
        return false;
    }
    let s = [
        orient(p, q, &t[0], &t[1]),
        orient(p, q, &t[1], &t[2]),
        orient(p, q, &t[2], &t[0]),
    ];
    (s.iter().all(|&x| x >= 0) || s.iter().all(|&x| x <= 0)) && s.iter().any(|&x| x != 0)
}

fn triangles_meet(a: &[Vec3; 3], b: &[Vec3; 3]) -> bool {
    (0..3).any(|k| segment_meets_triangle(&a[k], &a[(k + 1) % 3], b))
        || (0..3).any(|k| segment_meets_triangle(&b[k], &b[(k + 1) % 3], a))
}

/// The first pair of triangles `(s, t)`, s < t, without a common vertex that cross or touch.
pub(crate) fn self_intersection(
    vertices: &[Vec3],
    triangles: &[[u32; 3]],
) -> Option<(usize, usize)> {
    let n = triangles.len();
    if n < 2 {
        return None;
    }
    let tri = |t: usize| triangles[t].map(|i| vertices[i as usize]);
    let (lo, hi) = crate::math::bounding_box(vertices);
    // About one triangle per cell, never finer than the mean edge length.
    let ext = hi - lo;
    let mean_edge = triangles
        .iter()
        .map(|t| (vertices[t[0] as usize] - vertices[t[1] as usize]).norm())
        .sum::<f64>()
        / n as f64;
    let vol = ext.x.max(mean_edge) * ext.y.max(mean_edge) * ext.z.max(mean_edge);
    let h = (vol / n as f64).cbrt().max(mean_edge);
    let cell = |x: f64, o: f64| (((x - o) / h).floor().max(0.0) as i64).min(1 << 20);
    let ranges: Vec<([i64; 3], [i64; 3])> = (0..n)
        .map(|t| {
            let p = tri(t);
            let mut a = [i64::MAX; 3];
            let mut b = [i64::MIN; 3];
            for q in &p {
                for d in 0..3 {
                    let k = cell(q[d], lo[d]);
                    a[d] = a[d].min(k);
                    b[d] = b[d].max(k);
                }
            }
            (a, b)
        })
        .collect();
    let mut entries: Vec<([i64; 3], u32)> = Vec::new();
    for (t, (a, b)) in ranges.iter().enumerate() {
        for i in a[0]..=b[0] {
            for j in a[1]..=b[1] {
                for k in a[2]..=b[2] {
                    entries.push(([i, j, k], t as u32));
                }
            }
        }
    }
    entries.sort_unstable();
    let mut best: Option<(usize, usize)> = None;
    let mut start = 0;
    while start < entries.len() {
        let key = entries[start].0;
        let mut end = start;
        while end < entries.len() && entries[end].0 == key {
            end += 1;
        }
        for x in start..end {
            for y in x + 1..end {
                let (s, t) = (entries[x].1 as usize, entries[y].1 as usize);
                let (s, t) = (s.min(t), s.max(t));
                // Test each pair once: in the cell where both boxes start to overlap.
                let (ra, rb) = (&ranges[s], &ranges[t]);
                let first = [0, 1, 2].map(|d| ra.0[d].max(rb.0[d]));
                if first != key || triangles[s].iter().any(|v| triangles[t].contains(v)) {
                    continue;
                }
                if best.is_some_and(|b| (s, t) >= b) {
                    continue;
                }
                if triangles_meet(&tri(s), &tri(t)) {
                    best = Some((s, t));
                }
            }
        }
        start = end;
    }
    best
}

/// Runs both checks; `where_` names a triangle in messages, `fname` prefixes file-level ones.
pub(crate) fn check(
    vertices: &[Vec3],
    triangles: &[[u32; 3]],
    where_: &dyn Fn(usize) -> String,
    fname: &str,
) -> Result<()> {
    if let Some((v, fans)) = non_manifold_vertex(vertices.len(), triangles) {
        let p = vertices[v as usize];
        return Err(Error::Geometry(format!(
            "non-manifold mesh: {fname}vertex ({}, {}, {}) joins {fans} separate fans of triangles",
            p.x, p.y, p.z
        )));
    }
    if let Some((s, t)) = self_intersection(vertices, triangles) {
        return Err(Error::Geometry(format!(
            "self-intersecting mesh: {} and {} cross",
            where_(s),
            where_(t)
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A closed, outward tetrahedron shifted by `o`.
    fn tet(o: Vec3, base: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let v = vec![
            o,
            o + Vec3::new(1.0, 0.0, 0.0),
            o + Vec3::new(0.0, 1.0, 0.0),
            o + Vec3::new(0.0, 0.0, 1.0),
        ];
        let t = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
            .into_iter()
            .map(|t: [u32; 3]| t.map(|i| i + base))
            .collect();
        (v, t)
    }

    #[test]
    fn one_tetrahedron_passes() {
        let (v, t) = tet(Vec3::zeros(), 0);
        assert_eq!(non_manifold_vertex(v.len(), &t), None);
        assert_eq!(self_intersection(&v, &t), None);
    }

    #[test]
    fn overlapping_tetrahedra_intersect() {
        let (mut v, mut t) = tet(Vec3::zeros(), 0);
        let (v2, t2) = tet(Vec3::new(0.2, 0.2, 0.2), 4);
        v.extend(v2);
        t.extend(t2);
        assert_eq!(non_manifold_vertex(v.len(), &t), None);
        assert!(self_intersection(&v, &t).is_some());
        // Far apart: no intersection.
        let (mut v, mut t) = tet(Vec3::zeros(), 0);
        let (v2, t2) = tet(Vec3::new(3.0, 0.0, 0.0), 4);
        v.extend(v2);
        t.extend(t2);
        assert_eq!(self_intersection(&v, &t), None);
    }

    #[test]
    fn tetrahedra_sharing_only_a_vertex_are_not_manifold() {
        // Second tet mirrored through the origin, sharing vertex 0.
        let (mut v, mut t) = tet(Vec3::zeros(), 0);
        v.extend([
            Vec3::new(-1.0, 0.0, 0.0),
            Vec3::new(0.0, -1.0, 0.0),
            Vec3::new(0.0, 0.0, -1.0),
        ]);
        // Mirroring flips orientation, so the index order flips too.
        t.extend([[0, 4, 5], [0, 6, 4], [0, 5, 6], [4, 6, 5]]);
        assert_eq!(non_manifold_vertex(v.len(), &t), Some((0, 2)));
    }
}
