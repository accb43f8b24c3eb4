//! Elastic constants of a mesostructure: a small-strain compression between sliding platens
//! solved quasi-statically, giving Young's modulus E and Poisson's ratio ν of the specimen.
//!
//! The specimen occupies `z ∈ [0, H]` with a rectangular section; the platen nodes on `z = 0`
//! and `z = H` have their axial translation prescribed (0 and −δ) and their tilting rotations
//! fixed; in-plane translations and the twist are free (frictionless), except at two bottom
//! nodes held in x, y and twist against rigid-body motion. Then
//!
//! - `E = (F/A) / (δ/H)`, F the platen force and A the nominal section;
//! - `ν = −ε_lat/ε_ax`, the lateral strain `ε_lat` being the mean of
//!   `(ū_x(x = max) − ū_x(x = min))/L_x` and the same in y, with ū the mean displacement of the
//!   surface nodes on each lateral face.
//!
//! For comparison, the affine (kinematically constrained) estimates of formulation §6.1 are
//! `E = E0 (2 + 3α)/(4 + α)` and `ν = (1 − α)/(4 + α)`.

use serde::{Deserialize, Serialize};

use super::axial::model_from_mesostructure;
use crate::error::{check_positive, Error, Result};
use crate::law::FacetLaw;
use crate::mechanics::bc::nodes_on_plane;
use crate::mechanics::{resultant, BoundaryConditions, Dof, History, Prescribed};
use crate::mesostructure::Mesostructure;
use crate::solver::quasi_static::{Control, QuasiStatic, QuasiStaticOptions};

/// The measured elastic constants.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ElasticConstants {
    /// Young's modulus, MPa.
    pub young: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Axial strain applied.
    pub axial_strain: f64,
    /// Newton iterations of the solve.
    pub iterations: usize,
}

/// Affine estimates `(E, ν)` of a random lattice with normal modulus `e0` (MPa) and tangential
/// ratio `alpha` (formulation §6.1).
pub fn affine_estimate(e0: f64, alpha: f64) -> (f64, f64) {
    (
        e0 * (2.0 + 3.0 * alpha) / (4.0 + alpha),
        (1.0 - alpha) / (4.0 + alpha),
    )
}

/// Measures E and ν of a prismatic mesostructure by a quasi-static compression to the axial
/// strain `strain` (> 0, small) between sliding platens.
pub fn measure_elastic_constants<L: FacetLaw>(
    meso: &Mesostructure,
    law: L,
    strain: f64,
) -> Result<ElasticConstants> {
    check_positive("strain", strain)?;
    let x = &meso.nodes.positions;
    let (lo, hi) = crate::math::bounding_box(x);
    let size = hi - lo;
    let tol = 1e-6 * size.max();
    let bottom = nodes_on_plane(x, 2, lo.z, tol);
    let top = nodes_on_plane(x, 2, hi.z, tol);
    let faces: Vec<[Vec<u32>; 2]> = (0..2)
        .map(|a| {
            [
                nodes_on_plane(x, a, lo[a], tol),
                nodes_on_plane(x, a, hi[a], tol),
            ]
        })
        .collect();
    if bottom.len() < 3 || top.len() < 3 || faces.iter().flatten().any(|f| f.is_empty()) {
        return Err(Error::Geometry(
            "elastic constants need a prismatic specimen with nodes on all six faces".into(),
        ));
    }
    let delta = strain * size.z;
    // Sliding platens: u_z and the tilts held at the bottom, u_z = −λ·δ at the top.
    let mut bcs = BoundaryConditions::new();
    bcs.sliding_platen(
        &bottom,
        Dof::Uz,
        &Prescribed::Displacement(History::Constant(0.0)),
    );
    let top_idx = bcs.sliding_platen(
        &top,
        Dof::Uz,
        &Prescribed::Displacement(History::Linear { rate: -delta }),
    );
    // Two bottom nodes far apart hold the rigid in-plane motions.
    let a = bottom[0] as usize;
    let b = bottom
        .iter()
        .map(|&i| i as usize)
        .max_by(|&i, &j| (x[i] - x[a]).norm().total_cmp(&(x[j] - x[a]).norm()))
        .unwrap_or(a);
    for n in [a, b] {
        for d in [Dof::Ux, Dof::Uy, Dof::Rz] {
            bcs.fix(n as u32, d);
        }
    }
    let mut model = model_from_mesostructure(meso, law)?;
    let mut qs = QuasiStatic::new(
        &mut model,
        bcs,
        Control::LoadFactor,
        QuasiStaticOptions::default(),
    )?;
    let step = qs.advance(&mut model, 1.0)?;
    let force: f64 = -resultant(&step.reactions, &top_idx);
    let area = size.x * size.y;
    let young = (force / area) / strain;
    let u = qs.displacements();
    let mean = |ids: &[u32], c: usize| {
        ids.iter().map(|&i| u[i as usize][c]).sum::<f64>() / ids.len() as f64
    };
    let lat: f64 = (0..2)
        .map(|a| (mean(&faces[a][1], a) - mean(&faces[a][0], a)) / size[a])
        .sum::<f64>()
        / 2.0;
    Ok(ElasticConstants {
        young,
        poisson: lat / strain,
        axial_strain: strain,
        iterations: step.iterations,
    })
}
