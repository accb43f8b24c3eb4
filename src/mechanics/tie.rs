//! Multi-point constraints (formulation §7.2: "reference points or rigid platens can be modelled
//! by tying surface nodes"): rigid ties of node sets to a reference body, and normal-only
//! (skew) supports.
//!
//! **Rigid tie.** A reference body with six DOFs `B = [U; Θ]` (mm, rad) at a reference point
//! `x_ref` (the pivot). A tied node component follows the small-rotation rigid map of §4.1,
//!
//! ```text
//! u_i = U + Θ × (x_i − x_ref),   θ_i = Θ,      i.e.  Q_i = T_i B,  T_i = [ I₃  −[r_i]× ; 0  I₃ ]
//! ```
//!
//! (`r_i = x_i − x_ref`), but only for the components marked in [`RigidTie::tied`]; the others
//! stay independent. Each body DOF is [`RefMotion::Free`], fixed, prescribed or loaded, and the
//! body may carry an elastic spring to ground and an added mass. Typical uses:
//! - bonded platen or grip: all six components tied ([`RigidTie::bonded`]);
//! - sliding platen normal to z: `Uz, Rx, Ry` tied ([`RigidTie::sliding`]); with the body's
//!   tilts free it is a spherical seat at `x_ref`, with them fixed a flat platen;
//! - a condensed elastic support (e.g. the arm of a bending rig): a [`RigidTie::stiffness`].
//!
//! **Normal support.** `n_i · u_i = 0` for one node and a unit vector `n_i` (e.g. the radial
//! direction on a cylinder's lateral surface): normal motion is blocked, tangential sliding is
//! free ([`NormalSupport`]).

use super::bc::{Dof, History, Prescribed};
use crate::error::{Error, Result};
use crate::math::{skew, Mat6, Vec3, Vec6};

/// How one DOF of a tie's reference body moves.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum RefMotion {
    /// Free: driven by the tied nodes' forces (and the tie's spring).
    #[default]
    Free,
    /// Held at zero displacement (a reaction is reported).
    Fixed,
    /// Follows a velocity or displacement history (mm, rad; a reaction is reported).
    Prescribed(Prescribed),
    /// Free, loaded by a force (N) or moment (N·mm) history acting at the reference point.
    Force(History),
}

impl RefMotion {
    /// Whether the body DOF follows a motion (fixed or prescribed) rather than the forces.
    pub fn is_prescribed(&self) -> bool {
        matches!(self, RefMotion::Fixed | RefMotion::Prescribed(_))
    }
}

/// A rigid body tied to a set of nodes (see the module docs for the kinematics).
///
/// Units: `reference` in mm; `stiffness` rows/columns `[U; Θ]` in N/mm, N/rad (= N·mm/mm) and
/// N·mm/rad; `mass` in t (translations), t·mm (coupling) and t·mm² (rotations).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RigidTie {
    /// The tied node ids (each at most once).
    pub nodes: Vec<u32>,
    /// Reference point (pivot) of the body, mm.
    pub reference: Vec3,
    /// Which node DOF components (`Ux..Rz`, [`Dof::index`] order) follow the body.
    pub tied: [bool; 6],
    /// Motion of each body DOF (`Ux..Rz`).
    pub motion: [RefMotion; 6],
    /// Optional linear elastic spring from the body to ground on its six DOFs (symmetric,
    /// positive semi-definite): it adds the force `−K B` to the body.
    pub stiffness: Option<Mat6>,
    /// Optional added mass / inertia of the body about the reference point (symmetric,
    /// positive semi-definite). It is scaled with the model by the mass-scaling factor.
    pub mass: Option<Mat6>,
}

impl RigidTie {
    /// A tie of the given components with every body DOF free, no spring, no added mass.
    pub fn new(nodes: Vec<u32>, reference: Vec3, tied: [bool; 6]) -> Self {
        RigidTie {
            nodes,
            reference,
            tied,
            motion: Default::default(),
            stiffness: None,
            mass: None,
        }
    }

    /// All six components of every node tied (a bonded platen or a grip); body DOFs free.
    pub fn bonded(nodes: Vec<u32>, reference: Vec3) -> Self {
        Self::new(nodes, reference, [true; 6])
    }

    /// A frictionless platen normal to `axis` (one of `Ux`, `Uy`, `Uz`): the axial translation
    /// and the two tilting rotations tied, in-plane translations and twist free. Body DOFs free.
    /// Errors if `axis` is a rotation.
    pub fn sliding(nodes: Vec<u32>, reference: Vec3, axis: Dof) -> Result<Self> {
        if axis.is_rotation() {
            return Err(Error::param(
                "axis",
                format!("{axis:?}"),
                "must be Ux, Uy or Uz",
            ));
        }
        let a = axis.index();
        let mut tied = [false; 6];
        tied[a] = true;
        for (r, t) in tied.iter_mut().enumerate().skip(3) {
            *t = r - 3 != a;
        }
        Ok(Self::new(nodes, reference, tied))
    }

    /// Sets the motion of one body DOF.
    pub fn with_motion(mut self, dof: Dof, motion: RefMotion) -> Self {
        self.motion[dof.index()] = motion;
        self
    }

    /// Sets an elastic spring to ground (see [`RigidTie::stiffness`]).
    pub fn with_stiffness(mut self, k: Mat6) -> Self {
        self.stiffness = Some(k);
        self
    }

    /// Sets an added mass (see [`RigidTie::mass`]).
    pub fn with_mass(mut self, m: Mat6) -> Self {
        self.mass = Some(m);
        self
    }

    /// The node map `T_i` of a node at `x` (mm): `Q_i = T_i B` (all six rows; only the tied
    /// ones apply).
    pub fn transform(&self, x: &Vec3) -> Mat6 {
        let r = x - self.reference;
        let s = skew(&r);
        let mut t = Mat6::identity();
        for a in 0..3 {
            for b in 0..3 {
                t[(a, 3 + b)] = -s[(a, b)];
            }
        }
        t
    }

    /// Checks this tie (index `i` in the errors) against `n_nodes`: node ids in range and unique,
    /// a finite reference point, at least one tied component, valid histories, symmetric
    /// positive semi-definite spring and mass.
    pub fn validate(&self, i: usize, n_nodes: usize) -> Result<()> {
        let name = format!("ties[{i}]");
        if self.nodes.is_empty() {
            return Err(Error::param(
                &format!("{name}.nodes"),
                "[]",
                "a tie needs nodes",
            ));
        }
        if !self.tied.iter().any(|&t| t) {
            return Err(Error::param(
                &format!("{name}.tied"),
                format!("{:?}", self.tied),
                "at least one component must be tied",
            ));
        }
        if !self.reference.iter().all(|v| v.is_finite()) {
            return Err(Error::param(
                &format!("{name}.reference"),
                format!("{:?}", self.reference.as_slice()),
                "must be finite",
            ));
        }
        let mut sorted = self.nodes.clone();
        sorted.sort_unstable();
        for w in sorted.windows(2) {
            if w[0] == w[1] {
                return Err(Error::param(
                    &format!("{name}.nodes"),
                    w[0],
                    "node listed twice",
                ));
            }
        }
        if let Some(&bad) = sorted.last().filter(|&&n| n as usize >= n_nodes) {
            return Err(Error::param(
                &format!("{name}.nodes"),
                bad,
                &format!("unknown node id (must be < {n_nodes})"),
            ));
        }
        for (d, m) in self.motion.iter().enumerate() {
            let hn = format!("{name}.motion[{:?}]", Dof::ALL[d]);
            match m {
                RefMotion::Free | RefMotion::Fixed => {}
                RefMotion::Prescribed(Prescribed::Velocity(h))
                | RefMotion::Prescribed(Prescribed::Displacement(h))
                | RefMotion::Force(h) => h.validate(&hn)?,
            }
        }
        for (what, m) in [("stiffness", &self.stiffness), ("mass", &self.mass)] {
            if let Some(m) = m {
                check_psd(&format!("{name}.{what}"), m)?;
            }
        }
        Ok(())
    }
}

/// Symmetric positive semi-definite check of a 6×6 matrix (relative tolerance 1e-12).
fn check_psd(name: &str, m: &Mat6) -> Result<()> {
    if !m.iter().all(|v| v.is_finite()) {
        return Err(Error::param(name, "non-finite entry", "must be finite"));
    }
    let scale = m.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if (m - m.transpose()).amax() > 1e-12 * scale {
        return Err(Error::param(name, "asymmetric", "must be symmetric"));
    }
    let lmin = m.symmetric_eigenvalues().min();
    if lmin < -1e-12 * scale {
        return Err(Error::param(
            name,
            lmin,
            "must be positive semi-definite (smallest eigenvalue)",
        ));
    }
    Ok(())
}

/// A normal-only support: the translation of `node` along the unit vector `normal` stays zero
/// (it starts at zero); tangential motion and rotations are free. The reaction is the force
/// along `normal`, N.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NormalSupport {
    /// Node id.
    pub node: u32,
    /// Unit normal (dimensionless).
    pub normal: Vec3,
}

impl NormalSupport {
    /// Checks the support (index `i` in the errors): node id in range, unit normal.
    pub fn validate(&self, i: usize, n_nodes: usize) -> Result<()> {
        if self.node as usize >= n_nodes {
            return Err(Error::param(
                &format!("supports[{i}].node"),
                self.node,
                &format!("unknown node id (must be < {n_nodes})"),
            ));
        }
        let n = self.normal.norm();
        if !(n.is_finite() && (n - 1.0).abs() <= 1e-9) {
            return Err(Error::param(
                &format!("supports[{i}].normal"),
                format!("{:?}", self.normal.as_slice()),
                "must be a unit vector",
            ));
        }
        Ok(())
    }
}

/// `[f; m]` of a force `f` (N) acting at `x` (mm), reduced to the point `about`: `m = (x − about) × f`.
pub fn moment_about(f: &Vec3, x: &Vec3, about: &Vec3) -> Vec6 {
    let m = (x - about).cross(f);
    Vec6::new(f.x, f.y, f.z, m.x, m.y, m.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transform_is_the_rigid_map() {
        let tie = RigidTie::bonded(vec![0], Vec3::new(1.0, 2.0, 3.0));
        let x = Vec3::new(2.0, -1.0, 5.0);
        let b = Vec6::new(0.1, 0.2, 0.3, 0.01, -0.02, 0.03);
        let q = tie.transform(&x) * b;
        let th = Vec3::new(b[3], b[4], b[5]);
        let u = Vec3::new(b[0], b[1], b[2]) + th.cross(&(x - tie.reference));
        assert!((Vec3::new(q[0], q[1], q[2]) - u).norm() < 1e-15);
        assert_eq!((q[3], q[4], q[5]), (b[3], b[4], b[5]));
    }

    #[test]
    fn sliding_ties_axis_and_tilts() {
        let t = RigidTie::sliding(vec![0], Vec3::zeros(), Dof::Uz).unwrap();
        assert_eq!(t.tied, [false, false, true, true, true, false]);
        let t = RigidTie::sliding(vec![0], Vec3::zeros(), Dof::Ux).unwrap();
        assert_eq!(t.tied, [true, false, false, false, true, true]);
        assert!(RigidTie::sliding(vec![0], Vec3::zeros(), Dof::Rz).is_err());
    }

    #[test]
    fn validation_names_the_problem() {
        let t = RigidTie::bonded(vec![0, 5], Vec3::zeros());
        let e = t.validate(2, 5).unwrap_err().to_string();
        assert!(e.contains("ties[2].nodes") && e.contains('5'), "{e}");
        let t = RigidTie::bonded(vec![1, 1], Vec3::zeros());
        assert!(t.validate(0, 5).is_err());
        let mut k = Mat6::zeros();
        k[(2, 2)] = -1.0;
        let t = RigidTie::bonded(vec![1], Vec3::zeros()).with_stiffness(k);
        let e = t.validate(0, 5).unwrap_err().to_string();
        assert!(e.contains("stiffness"), "{e}");
        let s = NormalSupport {
            node: 0,
            normal: Vec3::new(1.0, 1.0, 0.0),
        };
        assert!(s.validate(0, 1).is_err());
    }
}
