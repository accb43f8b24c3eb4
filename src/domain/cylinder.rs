//! The circular cylinder of diameter D and height H, axis z, centred on x = y = 0, `0 ≤ z ≤ H`.

use super::profile::{extrusion_domain, Axis, Extrusion, Piece, Region};
use crate::error::{check_positive, Result};
use std::f64::consts::PI;

/// A circular cylinder: diameter `D`, height `H` (mm), axis z through x = y = 0, `0 ≤ z ≤ H`.
#[derive(Clone, Debug)]
pub struct Cylinder {
    /// Diameter D, mm.
    pub diameter: f64,
    /// Height H, mm.
    pub height: f64,
    ext: Extrusion,
}

impl Cylinder {
    /// A cylinder of diameter `d` and height `h` (mm, both > 0).
    pub fn new(d: f64, h: f64) -> Result<Self> {
        check_positive("D", d)?;
        check_positive("H", h)?;
        let r = 0.5 * d;
        let pieces = vec![Piece::Arc {
            c: [0.0, 0.0],
            r,
            t0: 0.0,
            sweep: 2.0 * PI,
        }];
        Ok(Self {
            diameter: d,
            height: h,
            ext: Extrusion::new(Region::Disc { r }, pieces, PI * r * r, Axis::Z, h),
        })
    }
}

extrusion_domain!(Cylinder, "cylinder");
