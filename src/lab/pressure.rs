//! Pressure loads on a specimen's boundary as consistent nodal forces.
//!
//! The boundary of the tetrahedral mesh (formulation §3.1) is the set of triangles that belong
//! to exactly one tet and whose three vertices are surface nodes. A uniform pressure `p` (MPa,
//! positive in compression) on a flat triangle of area `A` and outward unit normal `n` is the
//! traction `−p n`; its consistent nodal forces for the linear interpolation of the surface
//! nodes are `−p n A/3` on each vertex (N). Over a closed surface these forces sum to zero and
//! have zero moment (`∮ n dA = 0`, `∮ r × n dA = 0`), so a body under a uniform pressure is
//! self-equilibrated and only needs a statically determinate (3-2-1) rigid-body restraint.
//!
//! The loads act on the initial configuration (small displacements: the directions and areas
//! are not updated).

use crate::error::{Error, Result};
use crate::math::Vec3;
use crate::mechanics::{BoundaryConditions, Dof, History};
use crate::mesostructure::Mesostructure;

/// One boundary triangle of the tetrahedral mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryFace {
    /// Vertex ids, ordered counter-clockwise seen from outside (right-hand rule gives the
    /// outward normal).
    pub nodes: [u32; 3],
    /// Outward unit normal.
    pub normal: Vec3,
    /// Area, mm².
    pub area: f64,
    /// Centroid, mm.
    pub centroid: Vec3,
}

/// The boundary faces of a mesostructure's tetrahedral mesh, see [`boundary_faces_of`].
pub fn boundary_faces(meso: &Mesostructure) -> Vec<BoundaryFace> {
    boundary_faces_of(&meso.nodes.positions, &meso.tets, meso.nodes.n_surface)
}

/// The triangles of `tets` that belong to exactly one tet and whose three vertices are surface
/// nodes (ids `< n_surface`), oriented outward (away from the tet's fourth vertex), sorted by
/// their vertex ids (deterministic). Degenerate triangles (zero area) are skipped.
pub fn boundary_faces_of(
    positions: &[Vec3],
    tets: &[[u32; 4]],
    n_surface: usize,
) -> Vec<BoundaryFace> {
    // (sorted vertex triple, opposite vertex)
    let mut all: Vec<([u32; 3], u32)> = Vec::with_capacity(4 * tets.len());
    for t in tets {
        for k in 0..4 {
            let mut f = [t[(k + 1) % 4], t[(k + 2) % 4], t[(k + 3) % 4]];
            f.sort_unstable();
            all.push((f, t[k]));
        }
    }
    all.sort_unstable();
    let mut out = Vec::new();
    let mut i = 0;
    while i < all.len() {
        let mut j = i + 1;
        while j < all.len() && all[j].0 == all[i].0 {
            j += 1;
        }
        let (f, opp) = all[i];
        let ok = j - i == 1
            && f.iter().all(|&v| (v as usize) < n_surface)
            && f.iter()
                .chain([&opp])
                .all(|&v| (v as usize) < positions.len());
        if ok {
            let [a, b, c] = f.map(|v| positions[v as usize]);
            let mut nrm = (b - a).cross(&(c - a));
            let twice_area = nrm.norm();
            if twice_area > 0.0 {
                let mut nodes = f;
                if nrm.dot(&(positions[opp as usize] - a)) > 0.0 {
                    nodes.swap(1, 2);
                    nrm = -nrm;
                }
                out.push(BoundaryFace {
                    nodes,
                    normal: nrm / twice_area,
                    area: 0.5 * twice_area,
                    centroid: (a + b + c) / 3.0,
                });
            }
        }
        i = j;
    }
    out
}

/// Total area of `faces`, mm².
pub fn surface_area(faces: &[BoundaryFace]) -> f64 {
    faces.iter().map(|f| f.area).sum()
}

/// The volume enclosed by a closed set of outward-oriented `faces` with the vertices at
/// `positions` (mm³): `V = Σ (x_a · (x_b × x_c))/6` (divergence theorem). With displaced
/// positions this is the deformed volume.
pub fn enclosed_volume(faces: &[BoundaryFace], positions: impl Fn(u32) -> Vec3) -> f64 {
    faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.nodes.map(&positions);
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum::<f64>()
}

/// Consistent nodal forces of a unit pressure (1 MPa, compressive) on `faces`: for each face,
/// `−n A/3` on each of its vertices (N per MPa). Returns `(node, force)` for every node touched,
/// ascending by node id.
pub fn unit_pressure_forces(faces: &[BoundaryFace]) -> Vec<(u32, Vec3)> {
    let mut v: Vec<(u32, Vec3)> = faces
        .iter()
        .flat_map(|f| {
            let g = -f.normal * (f.area / 3.0);
            f.nodes.map(|n| (n, g))
        })
        .collect();
    v.sort_by_key(|e| e.0);
    let mut out: Vec<(u32, Vec3)> = Vec::new();
    for (n, g) in v {
        match out.last_mut() {
            Some(last) if last.0 == n => last.1 += g,
            _ => out.push((n, g)),
        }
    }
    out
}

/// `h` scaled by `f`.
pub fn scaled_history(h: &History, f: f64) -> History {
    match h {
        History::Constant(v) => History::Constant(v * f),
        History::Ramp { value, t0 } => History::Ramp {
            value: value * f,
            t0: *t0,
        },
        History::Table(p) => History::Table(p.iter().map(|&(t, v)| (t, v * f)).collect()),
        History::Linear { rate } => History::Linear { rate: rate * f },
    }
}

/// Adds the consistent nodal forces of the pressure history `p` (MPa, compressive positive)
/// on `faces` to `bcs` as force histories on the translations (one load per node and
/// direction with a non-zero component). Returns the number of loads added.
pub fn pressure_loads(
    faces: &[BoundaryFace],
    p: &History,
    bcs: &mut BoundaryConditions,
) -> Result<usize> {
    p.validate("pressure")?;
    if faces.is_empty() {
        return Err(Error::Geometry(
            "pressure: no boundary faces to load".into(),
        ));
    }
    let mut n = 0;
    for (node, g) in unit_pressure_forces(faces) {
        for (k, d) in [Dof::Ux, Dof::Uy, Dof::Uz].into_iter().enumerate() {
            if g[k] != 0.0 {
                bcs.force(node, d, scaled_history(p, g[k]));
                n += 1;
            }
        }
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit cube split into 6 tets around the diagonal 0–6.
    fn cube() -> (Vec<Vec3>, Vec<[u32; 4]>) {
        let p = (0..8)
            .map(|i| Vec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
            .collect();
        let t = vec![
            [0, 1, 3, 7],
            [0, 3, 2, 7],
            [0, 2, 6, 7],
            [0, 6, 4, 7],
            [0, 4, 5, 7],
            [0, 5, 1, 7],
        ];
        (p, t)
    }

    #[test]
    fn cube_faces_are_outward_and_close() {
        let (p, t) = cube();
        let f = boundary_faces_of(&p, &t, 8);
        assert_eq!(f.len(), 12);
        assert!((surface_area(&f) - 6.0).abs() < 1e-14);
        for face in &f {
            // Outward: the normal points away from the cube centre.
            assert!(face.normal.dot(&(face.centroid - Vec3::new(0.5, 0.5, 0.5))) > 0.0);
        }
        assert!((enclosed_volume(&f, |i| p[i as usize]) - 1.0).abs() < 1e-14);
        let sum: Vec3 = unit_pressure_forces(&f).iter().map(|e| e.1).sum();
        assert!(sum.norm() < 1e-14);
        // A face with a non-surface vertex is not a boundary face.
        assert_eq!(boundary_faces_of(&p, &t, 7).len(), 6);
    }

    #[test]
    fn scaled_histories() {
        let h = History::Ramp {
            value: 2.0,
            t0: 0.1,
        };
        assert_eq!(scaled_history(&h, 3.0).value(0.05), 3.0);
        let h = History::Table(vec![(0.0, 1.0), (1.0, 2.0)]);
        assert_eq!(scaled_history(&h, -2.0).value(0.5), -3.0);
    }
}
