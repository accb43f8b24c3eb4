//! File formats: Chrono Workbench files, VTU/PVD for ParaView, SVG plots.
//!
//! * [`workbench`]: the Chrono Workbench (chrono-preprocessor) `-data-*.dat` files, read and
//!   written in their own layout, and the `ldpm workbench tessellate` operation
//!   ([`workbench::retessellate`]).
//! * [`vtu`]: a small hand-written VTU (XML: ASCII, raw binary or zlib-compressed binary) and
//!   PVD writer for ParaView.
//! * [`svg`]: dependency-free SVG line plots (stress–strain curves).
//! * [`crackmap`]: crack maps (cracked facets projected on a plane) as SVG.

pub mod crackmap;
pub mod svg;
pub mod vtu;
pub mod workbench;

/// Formats a real so that parsing it back gives the same `f64`: Rust's shortest round-trip
/// representation, in plain notation for `1e-5 ≤ |x| < 1e16` (and 0), in scientific notation
/// otherwise. Non-finite values print as `nan`, `inf`, `-inf`.
pub fn fmt_real(x: f64) -> String {
    if x.is_nan() {
        "nan".to_string()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.to_string()
    } else if x == 0.0 || (1e-5..1e16).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::fmt_real;

    #[test]
    fn fmt_real_round_trips() {
        for x in [
            0.0,
            -0.0,
            0.1,
            1.0 / 3.0,
            2.4e-9,
            -1e300,
            123456.789,
            5e-324,
            1e16,
        ] {
            let s = fmt_real(x);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
        }
        assert_eq!(fmt_real(0.5), "0.5");
        assert_eq!(fmt_real(2.4e-9), "2.4e-9");
    }
}
