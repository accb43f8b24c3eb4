//! The dogbone (dog-bone tension specimen) of the Chrono Workbench.
//!
//! The block `[0,W]×[0,T]×[0,H]` (mm) loses, on each side face x = 0 and x = W, a cut-out made of
//! two circles of radius `R = (W − w)/2` centred on the side face at heights `H/2 ± g/2` plus the
//! rectangle between them (a capsule, swept through the thickness T along y). The neck is then
//! `w` wide over the gauge length `g` at mid-height. Example: W = 150, H = 150, T = 50, g = 10,
//! w = 60.

use super::profile::{extrusion_domain, Axis, Capsule, Extrusion, Piece, Region};
use crate::error::{check_non_negative, check_positive, Error, Result};
use std::f64::consts::PI;

/// A dogbone specimen: width `W` (x), thickness `T` (y), height `H` (z), neck width `w` over
/// gauge length `g` (mm), see the module docs.
#[derive(Clone, Debug)]
pub struct Dogbone {
    /// Width W (x), mm.
    pub width: f64,
    /// Height H (z), mm.
    pub height: f64,
    /// Thickness T (y), mm.
    pub thickness: f64,
    /// Gauge length g, mm.
    pub gauge: f64,
    /// Neck width w, mm.
    pub neck: f64,
    ext: Extrusion,
}

impl Dogbone {
    /// A dogbone `W × H × T` (mm) with gauge length `g ≥ 0` and neck width `0 < w < W`; the
    /// cut-outs must stay below the top and above the bottom: `g/2 + (W − w)/2 < H/2`.
    pub fn new(w_total: f64, h: f64, t: f64, g: f64, neck: f64) -> Result<Self> {
        check_positive("W", w_total)?;
        check_positive("H", h)?;
        check_positive("T", t)?;
        check_non_negative("G", g)?;
        check_positive("w", neck)?;
        if neck >= w_total {
            return Err(Error::param(
                "w",
                neck,
                &format!("neck width must be smaller than W = {w_total}"),
            ));
        }
        let r = 0.5 * (w_total - neck);
        let (z1, z2) = (0.5 * (h - g), 0.5 * (h + g));
        if z1 - r <= 0.0 {
            return Err(Error::param(
                "G",
                g,
                &format!(
                    "cut-outs (radius (W-w)/2 = {r} around H/2 +- G/2) reach the ends of H = {h}"
                ),
            ));
        }
        let wt = w_total;
        // Counter-clockwise loop in (s, t) = (x, z).
        let pieces = vec![
            Piece::Seg {
                a: [0.0, 0.0],
                b: [wt, 0.0],
            },
            Piece::Seg {
                a: [wt, 0.0],
                b: [wt, z1 - r],
            },
            Piece::Arc {
                c: [wt, z1],
                r,
                t0: -0.5 * PI,
                sweep: -0.5 * PI,
            },
            Piece::Seg {
                a: [wt - r, z1],
                b: [wt - r, z2],
            },
            Piece::Arc {
                c: [wt, z2],
                r,
                t0: PI,
                sweep: -0.5 * PI,
            },
            Piece::Seg {
                a: [wt, z2 + r],
                b: [wt, h],
            },
            Piece::Seg {
                a: [wt, h],
                b: [0.0, h],
            },
            Piece::Seg {
                a: [0.0, h],
                b: [0.0, z2 + r],
            },
            Piece::Arc {
                c: [0.0, z2],
                r,
                t0: 0.5 * PI,
                sweep: -0.5 * PI,
            },
            Piece::Seg {
                a: [r, z2],
                b: [r, z1],
            },
            Piece::Arc {
                c: [0.0, z1],
                r,
                t0: 0.0,
                sweep: -0.5 * PI,
            },
            Piece::Seg {
                a: [0.0, z1 - r],
                b: [0.0, 0.0],
            },
        ];
        let cuts = vec![
            Capsule {
                a: [0.0, z1],
                b: [0.0, z2],
                r,
            },
            Capsule {
                a: [wt, z1],
                b: [wt, z2],
                r,
            },
        ];
        // Each side loses half a capsule: π R²/2 + R g.
        let area = wt * h - 2.0 * (0.5 * PI * r * r + r * g);
        let region = Region::Rect { a: wt, b: h, cuts };
        Ok(Self {
            width: wt,
            height: h,
            thickness: t,
            gauge: g,
            neck,
            ext: Extrusion::new(region, pieces, area, Axis::Y, t),
        })
    }
}

extrusion_domain!(Dogbone, "dogbone");
