//! Exact orientation and in-sphere predicates with one sign convention (formulation §3.1).
//!
//! The crate's single convention, used by every geometric routine:
//!
//! * [`orient3d`]`(a, b, c, d) > 0` ⇔ `det[b − a, c − a, d − a] > 0`, i.e. the tetrahedron
//!   `(a, b, c, d)` is right-handed (positive signed volume). The right-handed unit tetrahedron
//!   `(0,0,0), (1,0,0), (0,1,0), (0,0,1)` is positive.
//! * [`insphere`]`(a, b, c, d, e) > 0` ⇔ `e` lies strictly inside the sphere through
//!   `a, b, c, d` **when** `orient3d(a, b, c, d) > 0`; the sign flips for a negatively oriented
//!   tetrahedron (it is a determinant).
//!
//! Both are exact in sign (Shewchuk's adaptive arithmetic, through the `robust` crate), so a
//! zero answer means *exactly* coplanar / co-spherical. Note the trap this module hides:
//! `robust::orient3d` is *negative* for the right-handed unit tetrahedron (Shewchuk's
//! "positive" means `d` lies below the plane of `a, b, c`), and `robust::insphere` is positive for
//! "inside" only for Shewchuk-positive tetrahedra. Every other module must call the functions
//! here, never `robust` directly.
//!
//! All coordinates in mm; the returned magnitudes (6 × signed volume for [`orient3d`]) are
//! approximations, only their signs are exact.

use crate::math::Vec3;
use robust::Coord3D;

#[inline(always)]
fn c3(p: &[f64; 3]) -> Coord3D<f64> {
    Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

/// Exact-sign orientation of the raw coordinate arrays `a, b, c, d` (mm).
///
/// Returns an approximation of `det[b − a, c − a, d − a]` (6 × signed volume, mm³) whose sign is
/// exact: `> 0` right-handed, `< 0` left-handed, `0` exactly coplanar.
#[inline]
pub fn orient3d_raw(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3]) -> f64 {
    // Shewchuk's orient3d is det[a − d, b − d, c − d] = −det[b − a, c − a, d − a].
    -robust::orient3d(c3(a), c3(b), c3(c), c3(d))
}

/// Exact-sign in-sphere test on raw coordinate arrays (mm).
///
/// `> 0` ⇔ `e` strictly inside the sphere through `a, b, c, d` when
/// `orient3d_raw(a, b, c, d) > 0`; sign flips with the orientation; `0` exactly co-spherical.
#[inline]
pub fn insphere_raw(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3], e: &[f64; 3]) -> f64 {
    // Shewchuk's insphere is positive inside for Shewchuk-positive (= our negative) tetrahedra.
    -robust::insphere(c3(a), c3(b), c3(c), c3(d), c3(e))
}

/// Exact-sign orientation of four points (mm): `> 0` ⇔ `det[b − a, c − a, d − a] > 0`.
///
/// The value approximates 6 × the signed volume of tetrahedron `(a, b, c, d)` in mm³; only the
/// sign is guaranteed exact.
#[inline]
pub fn orient3d(a: &Vec3, b: &Vec3, c: &Vec3, d: &Vec3) -> f64 {
    orient3d_raw(&to_raw(a), &to_raw(b), &to_raw(c), &to_raw(d))
}

/// Exact-sign in-sphere test (mm): `> 0` ⇔ `e` strictly inside the circumsphere of
/// `(a, b, c, d)` when [`orient3d`]`(a, b, c, d) > 0`; the sign flips for negative orientation.
#[inline]
pub fn insphere(a: &Vec3, b: &Vec3, c: &Vec3, d: &Vec3, e: &Vec3) -> f64 {
    insphere_raw(&to_raw(a), &to_raw(b), &to_raw(c), &to_raw(d), &to_raw(e))
}

/// Orientation-independent in-sphere test: `Some(true)` strictly inside, `Some(false)` strictly
/// outside, `None` exactly on the sphere or the four points are coplanar (no sphere).
pub fn in_circumsphere(a: &Vec3, b: &Vec3, c: &Vec3, d: &Vec3, e: &Vec3) -> Option<bool> {
    let o = orient3d(a, b, c, d);
    let s = insphere(a, b, c, d, e);
    if o == 0.0 || s == 0.0 {
        None
    } else {
        Some((o > 0.0) == (s > 0.0))
    }
}

/// Signed volume of tetrahedron `(a, b, c, d)` in mm³, in floating point:
/// `det[b − a, c − a, d − a] / 6` (positive for right-handed tetrahedra, same convention as
/// [`orient3d`] but not exact).
#[inline]
pub fn tet_volume(a: &Vec3, b: &Vec3, c: &Vec3, d: &Vec3) -> f64 {
    (b - a).cross(&(c - a)).dot(&(d - a)) / 6.0
}

/// Circumcentre of tetrahedron `(a, b, c, d)` (mm), or `None` if it is (numerically) flat.
pub fn circumcenter(a: &Vec3, b: &Vec3, c: &Vec3, d: &Vec3) -> Option<Vec3> {
    let (u, v, w) = (b - a, c - a, d - a);
    let det = u.cross(&v).dot(&w);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let r = (v.cross(&w) * u.norm_squared()
        + w.cross(&u) * v.norm_squared()
        + u.cross(&v) * w.norm_squared())
        / (2.0 * det);
    if r.iter().all(|x| x.is_finite()) {
        Some(a + r)
    } else {
        None
    }
}

#[inline(always)]
pub(crate) fn to_raw(p: &Vec3) -> [f64; 3] {
    [p.x, p.y, p.z]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> [Vec3; 4] {
        [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
        ]
    }

    #[test]
    fn right_handed_unit_tet_is_positive() {
        let [a, b, c, d] = unit();
        // det[b-a, c-a, d-a] = det(I) = 1.
        assert!(orient3d(&a, &b, &c, &d) > 0.0);
        assert!((orient3d(&a, &b, &c, &d) - 1.0).abs() < 1e-15);
        assert!((tet_volume(&a, &b, &c, &d) - 1.0 / 6.0).abs() < 1e-15);
        // Swapping two vertices flips the sign.
        assert!(orient3d(&b, &a, &c, &d) < 0.0);
        assert!(orient3d(&a, &b, &d, &c) < 0.0);
        // Even permutation keeps it.
        assert!(orient3d(&b, &c, &a, &d) > 0.0);
        // The trap we hide: the raw crate has the opposite sign.
        let r = robust::orient3d(
            c3(&to_raw(&a)),
            c3(&to_raw(&b)),
            c3(&to_raw(&c)),
            c3(&to_raw(&d)),
        );
        assert!(r < 0.0);
    }

    #[test]
    fn coplanar_is_exactly_zero() {
        let a = Vec3::new(0.1, 0.2, 0.3);
        let b = Vec3::new(0.7, 0.2, 0.3);
        let c = Vec3::new(0.1, 0.9, 0.3);
        let d = Vec3::new(0.3, 0.3, 0.3);
        assert_eq!(orient3d(&a, &b, &c, &d), 0.0);
        // Steps of 0.1 (not exact in binary) on a line through the origin, scaled by powers of 2 (exact).
        let p = |t: f64| Vec3::new(t, 2.0 * t, 4.0 * t);
        assert_eq!(
            orient3d(&p(0.1), &p(0.3), &p(0.7), &Vec3::new(1.0, 5.0, -2.0)),
            0.0
        );
    }

    #[test]
    fn insphere_convention() {
        let [a, b, c, d] = unit();
        // Circumsphere of the unit tet: centre (1/2, 1/2, 1/2), radius √3/2.
        let inside = Vec3::new(0.25, 0.25, 0.25);
        let outside = Vec3::new(2.0, 2.0, 2.0);
        let on = Vec3::new(1.0, 1.0, 1.0); // |(1/2,1/2,1/2)| = √3/2 from centre: on the sphere
        assert!(insphere(&a, &b, &c, &d, &inside) > 0.0);
        assert!(insphere(&a, &b, &c, &d, &outside) < 0.0);
        assert_eq!(insphere(&a, &b, &c, &d, &on), 0.0);
        // Negative orientation flips the sign.
        assert!(insphere(&b, &a, &c, &d, &inside) < 0.0);
        assert_eq!(in_circumsphere(&b, &a, &c, &d, &inside), Some(true));
        assert_eq!(in_circumsphere(&b, &a, &c, &d, &outside), Some(false));
        assert_eq!(in_circumsphere(&b, &a, &c, &d, &on), None);
        let cc = circumcenter(&a, &b, &c, &d).unwrap();
        assert!((cc - Vec3::new(0.5, 0.5, 0.5)).norm() < 1e-15);
    }
}
