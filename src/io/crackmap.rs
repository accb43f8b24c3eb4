//! Crack maps: the facets whose crack opening exceeds a threshold, projected orthographically on
//! a coordinate plane and shaded by their opening, as an SVG picture (no renderer needed).

use std::fmt::Write as _;
use std::path::Path;

use crate::error::{Error, Result};
use crate::geometry::Facet;

/// Renders the facets with `opening[k] > threshold` (mm) projected on the plane of axes
/// `(h, v)` (0 = x, 1 = y, 2 = z; `v` drawn upward), drawing the specimen outline from all
/// facets' extent. With `slab = Some((lo, hi))` only facets whose centroid lies in
/// `lo ≤ c ≤ hi` (mm) along the third axis are drawn (a section instead of a see-through view).
/// Darker = wider, saturating at 10× the threshold; the title gives the largest opening.
pub fn crack_map_svg(
    facets: &[Facet],
    opening: &[f64],
    threshold: f64,
    axes: (usize, usize),
    slab: Option<(f64, f64)>,
    title: &str,
) -> Result<String> {
    if opening.len() != facets.len() {
        return Err(Error::Invalid(format!(
            "crack map: {} openings for {} facets",
            opening.len(),
            facets.len()
        )));
    }
    let (h, v) = axes;
    if h > 2 || v > 2 || h == v {
        return Err(Error::Invalid(format!(
            "crack map: invalid axes ({h}, {v})"
        )));
    }
    let depth = 3 - h - v;
    let in_slab =
        |f: &Facet| slab.is_none_or(|(lo, hi)| f.centroid[depth] >= lo && f.centroid[depth] <= hi);
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for f in facets {
        for p in &f.vertices {
            for (k, a) in [h, v].into_iter().enumerate() {
                lo[k] = lo[k].min(p[a]);
                hi[k] = hi[k].max(p[a]);
            }
        }
    }
    if !(lo[0].is_finite() && hi[0] > lo[0] && hi[1] > lo[1]) {
        return Err(Error::Invalid("crack map: no facets to draw".into()));
    }
    let scale = 500.0 / (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let (w, ht) = ((hi[0] - lo[0]) * scale, (hi[1] - lo[1]) * scale);
    let (m, top) = (20.0, 40.0);
    let wmax = opening
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max);
    let mut o = String::new();
    let _ = writeln!(
        o,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{:.0}" height="{:.0}" font-family="sans-serif" font-size="13">"#,
        w + 2.0 * m,
        ht + top + m + 20.0
    );
    let _ = writeln!(o, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        o,
        r#"<rect x="{m}" y="{top}" width="{w:.1}" height="{ht:.1}" fill="none" stroke="black"/>"#
    );
    let names = ["x", "y", "z"];
    let _ = writeln!(
        o,
        r#"<text x="{m}" y="24">{}: crack opening &gt; {threshold:.2} mm ({}{} view, max {wmax:.2e} mm)</text>"#,
        title.replace('&', "&amp;").replace('<', "&lt;"),
        names[h],
        names[v]
    );
    let mut drawn = 0usize;
    for (f, &wk) in facets.iter().zip(opening) {
        if !(wk > threshold && wk.is_finite() && in_slab(f)) {
            continue;
        }
        // Shade up to 10× the threshold, so that a few outliers do not wash out the map.
        let wmax = wmax.min(10.0 * threshold);
        let shade = if wmax > threshold {
            ((wk - threshold) / (wmax - threshold)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let opacity = 0.25 + 0.75 * shade;
        let mut pts = String::new();
        for p in &f.vertices {
            let x = m + (p[h] - lo[0]) * scale;
            let y = top + ht - (p[v] - lo[1]) * scale;
            let _ = write!(pts, "{x:.1},{y:.1} ");
        }
        let _ = writeln!(
            o,
            r##"<polygon points="{}" fill="#b2182b" fill-opacity="{opacity:.2}" stroke="none"/>"##,
            pts.trim_end()
        );
        drawn += 1;
    }
    let _ = writeln!(
        o,
        r#"<text x="{m}" y="{:.0}">{drawn} cracked facets of {}</text>"#,
        top + ht + 16.0,
        facets.len()
    );
    o.push_str("</svg>\n");
    Ok(o)
}

/// Writes [`crack_map_svg`] to `path`.
pub fn write_crack_map(
    path: &Path,
    facets: &[Facet],
    opening: &[f64],
    threshold: f64,
    axes: (usize, usize),
    slab: Option<(f64, f64)>,
    title: &str,
) -> Result<()> {
    let s = crack_map_svg(facets, opening, threshold, axes, slab, title)?;
    std::fs::write(path, s).map_err(|e| Error::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::tessellation::tessellate_tet;
    use crate::geometry::FacetNormal;
    use crate::math::Vec3;

    #[test]
    fn draws_only_the_open_facets() {
        let x = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
        ];
        let f = tessellate_tet(&x, &[0.0; 4], 0, [0, 1, 2, 3], FacetNormal::Projected);
        let mut w = vec![0.0; 12];
        w[3] = 0.02;
        w[7] = 0.01;
        let s = crack_map_svg(&f, &w, 1e-3, (0, 2), None, "t").unwrap();
        assert_eq!(s.matches("<polygon").count(), 2);
        assert!(s.contains("2 cracked facets of 12"));
        assert!(crack_map_svg(&f, &w[..3], 1e-3, (0, 2), None, "t").is_err());
        assert!(crack_map_svg(&f, &w, 1e-3, (1, 1), None, "t").is_err());
        // A slab along y that excludes facet 3 keeps facet 7 only (or neither).
        let (c3, c7) = (f[3].centroid.y, f[7].centroid.y);
        if (c3 - c7).abs() > 1e-9 {
            let s =
                crack_map_svg(&f, &w, 1e-3, (0, 2), Some((c7 - 1e-12, c7 + 1e-12)), "t").unwrap();
            assert_eq!(s.matches("<polygon").count(), 1);
        }
    }
}
