//! The notched prism (three-point-bending beam): `[0,LX]×[0,LY]×[0,LZ]` (mm) with a notch of
//! width `b` and depth `a` cut into the face y = 0 at mid-span x = LX/2 through the whole
//! thickness z. The notch tip is a semicircle of diameter `b`, so the notch is the slot
//! `|x − LX/2| ≤ b/2, 0 ≤ y ≤ a − b/2` plus the half disc of radius `b/2` centred at
//! `(LX/2, a − b/2)`.

use super::profile::{
    extrusion_domain, thin_arc_sagitta, wall_spacing, Axis, Capsule, Extrusion, Piece, Region,
};
use crate::error::{check_positive, Error, Result};
use crate::math::Vec3;
use std::f64::consts::PI;

/// A prism with a round-tipped notch, see the module docs. Lengths in mm.
#[derive(Clone, Debug)]
pub struct NotchedPrism {
    /// `[LX, LY, LZ]`, mm.
    pub size: [f64; 3],
    /// Notch width b, mm.
    pub notch_width: f64,
    /// Notch depth a (from y = 0 to the tip), mm.
    pub notch_depth: f64,
    ext: Extrusion,
}

impl NotchedPrism {
    /// A notched prism `lx × ly × lz` with notch width `b < LX` and depth `b/2 ≤ a < LY` (mm).
    pub fn new(lx: f64, ly: f64, lz: f64, b: f64, a: f64) -> Result<Self> {
        check_positive("LX", lx)?;
        check_positive("LY", ly)?;
        check_positive("LZ", lz)?;
        check_positive("b", b)?;
        check_positive("a", a)?;
        if b >= lx {
            return Err(Error::param(
                "b",
                b,
                &format!("notch width must be < LX = {lx}"),
            ));
        }
        if a >= ly {
            return Err(Error::param(
                "a",
                a,
                &format!("notch depth must be < LY = {ly}"),
            ));
        }
        let rb = 0.5 * b;
        if a < rb {
            return Err(Error::param(
                "a",
                a,
                &format!("notch depth must be at least b/2 = {rb} (round tip)"),
            ));
        }
        let (xm, yc) = (0.5 * lx, a - rb);
        let (xl, xr) = (xm - rb, xm + rb);
        let pieces = vec![
            Piece::Seg {
                a: [0.0, 0.0],
                b: [xl, 0.0],
            },
            Piece::Seg {
                a: [xl, 0.0],
                b: [xl, yc],
            },
            Piece::Arc {
                c: [xm, yc],
                r: rb,
                t0: PI,
                sweep: -PI,
            },
            Piece::Seg {
                a: [xr, yc],
                b: [xr, 0.0],
            },
            Piece::Seg {
                a: [xr, 0.0],
                b: [lx, 0.0],
            },
            Piece::Seg {
                a: [lx, 0.0],
                b: [lx, ly],
            },
            Piece::Seg {
                a: [lx, ly],
                b: [0.0, ly],
            },
            Piece::Seg {
                a: [0.0, ly],
                b: [0.0, 0.0],
            },
        ];
        let cuts = vec![Capsule {
            a: [xm, 0.0],
            b: [xm, yc],
            r: rb,
        }];
        let area = lx * ly - b * yc - 0.5 * PI * rb * rb;
        let region = Region::Rect { a: lx, b: ly, cuts };
        Ok(Self {
            size: [lx, ly, lz],
            notch_width: b,
            notch_depth: a,
            ext: Extrusion::new(region, pieces, area, Axis::Z, lz),
        })
    }
}

impl NotchedPrism {
    /// Largest distance (mm) of the meshed notch tip from the round tip at surface spacing `h`
    /// (mm): the tip is sampled at quarter turns, or at half turns when the notch is narrow
    /// (see the module docs of [`crate::domain`]), and its chords cut the arc by this sagitta.
    /// The tetrahedralization accepts tets that leave the smooth tip by this much.
    pub fn tip_deviation(&self, h: f64) -> f64 {
        let hw = wall_spacing(h, self.notch_width);
        thin_arc_sagitta(0.5 * self.notch_width, PI, hw)
    }

    /// The chordal deviation allowed at `p` (mm) at surface spacing `h` (mm):
    /// [`NotchedPrism::tip_deviation`] in the notch within one wall spacing of the round tip
    /// (the chords from the walls' last row points to the tip cut the tangent junction too),
    /// 0 elsewhere, so that a tet edge across the straight part of the notch is never allowed.
    pub fn chord_allowance(&self, p: &Vec3, h: f64) -> f64 {
        let rb = 0.5 * self.notch_width;
        let (xm, yc) = (0.5 * self.size[0], self.notch_depth - rb);
        let hw = wall_spacing(h, self.notch_width);
        if p.y > yc - hw && (p.x - xm).abs() < rb {
            self.tip_deviation(h)
        } else {
            0.0
        }
    }
}

extrusion_domain!(NotchedPrism, "notched-prism");
