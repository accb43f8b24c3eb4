//! Scalar and vector aliases shared by every layer.
//!
//! All geometry is in mm; see the crate docs for the unit system.

pub mod elementary;

/// The floating-point type of the crate.
pub type Real = f64;
/// A 3-vector (position in mm, displacement in mm, force in N, ...).
pub type Vec3 = nalgebra::Vector3<Real>;
/// A 3×3 matrix.
pub type Mat3 = nalgebra::Matrix3<Real>;
/// A 6-vector: one node's generalized DOFs `[u; θ]` (mm, rad) or forces `[f; m]` (N, N·mm).
pub type Vec6 = nalgebra::Vector6<Real>;
/// A 6×6 matrix (node mass block, t and t·mm²).
pub type Mat6 = nalgebra::Matrix6<Real>;

/// Skew-symmetric cross-product matrix `[r]×` such that `[r]× v = r × v`.
#[inline]
pub fn skew(r: &Vec3) -> Mat3 {
    Mat3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0)
}

/// Axis-aligned bounding box `(lo, hi)` of `points` (mm): the componentwise minimum and
/// maximum; `(+∞, −∞)` in every component for no points.
pub fn bounding_box<'a>(points: impl IntoIterator<Item = &'a Vec3>) -> (Vec3, Vec3) {
    points.into_iter().fold(
        (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.inf(p), hi.sup(p)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn bounding_box_of_points_and_of_none() {
        let pts = [Vec3::new(1.0, -2.0, 3.0), Vec3::new(-1.0, 5.0, 0.5)];
        let (lo, hi) = bounding_box(&pts);
        assert_eq!(lo, Vec3::new(-1.0, -2.0, 0.5));
        assert_eq!(hi, Vec3::new(1.0, 5.0, 3.0));
        let (lo, hi) = bounding_box(&[]);
        assert!(lo.iter().all(|v| *v == f64::INFINITY));
        assert!(hi.iter().all(|v| *v == f64::NEG_INFINITY));
    }
    #[test]
    fn skew_is_cross_product() {
        let r = Vec3::new(1.0, -2.0, 3.0);
        let v = Vec3::new(0.5, 4.0, -1.0);
        assert!((skew(&r) * v - r.cross(&v)).norm() < 1e-15);
    }
}
