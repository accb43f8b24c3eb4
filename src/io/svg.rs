//! A small, dependency-free SVG line-plot writer (stress–strain curves, spectra).
//!
//! Pure Rust and deterministic: the same data give the same bytes.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::{Error, Result};

/// One polyline of a plot.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points `(x, y)` in data units.
    pub points: Vec<(f64, f64)>,
    /// SVG colour (e.g. `"#1f77b4"`).
    pub color: String,
    /// Line width in px.
    pub width: f64,
    /// Dashed line (used for reference curves).
    pub dashed: bool,
}

impl Series {
    /// A solid series with the given label, points and colour.
    pub fn new(label: &str, points: Vec<(f64, f64)>, color: &str) -> Self {
        Series {
            label: label.to_string(),
            points,
            color: color.to_string(),
            width: 2.0,
            dashed: false,
        }
    }
}

/// A line plot with axes, ticks, labels and a legend.
#[derive(Clone, Debug)]
pub struct Plot {
    /// Title above the plot.
    pub title: String,
    /// x-axis label (with units).
    pub x_label: String,
    /// y-axis label (with units).
    pub y_label: String,
    /// The series, drawn in order.
    pub series: Vec<Series>,
    /// Width and height in px.
    pub size: (f64, f64),
}

/// "Nice" tick step for a range (1, 2 or 5 times a power of ten).
fn nice_step(range: f64, target_ticks: f64) -> f64 {
    if !(range.is_finite() && range > 0.0) {
        return 1.0;
    }
    let raw = range / target_ticks;
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let nice = if f < 1.5 {
        1.0
    } else if f < 3.0 {
        2.0
    } else if f < 7.0 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

fn fmt_tick(v: f64, step: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else {
        let decimals = (-step.log10().floor()).max(0.0) as usize;
        format!("{v:.decimals$}")
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

impl Plot {
    /// A new empty 800×520 px plot.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Plot {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            size: (800.0, 520.0),
        }
    }

    /// Renders the plot as an SVG document. Non-finite points are skipped.
    pub fn to_svg(&self) -> String {
        let (w, h) = self.size;
        let (ml, mr, mt, mb) = (80.0, 170.0, 40.0, 60.0);
        let pw = w - ml - mr;
        let ph = h - mt - mb;
        let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
        let mut xmin = f64::INFINITY;
        let mut xmax = f64::NEG_INFINITY;
        let mut ymin = f64::INFINITY;
        let mut ymax = f64::NEG_INFINITY;
        for s in &self.series {
            for p in s.points.iter().filter(finite) {
                xmin = xmin.min(p.0);
                xmax = xmax.max(p.0);
                ymin = ymin.min(p.1);
                ymax = ymax.max(p.1);
            }
        }
        if !xmin.is_finite() {
            (xmin, xmax, ymin, ymax) = (0.0, 1.0, 0.0, 1.0);
        }
        ymin = ymin.min(0.0);
        xmin = xmin.min(0.0);
        if xmax <= xmin {
            xmax = xmin + 1.0;
        }
        if ymax <= ymin {
            ymax = ymin + 1.0;
        }
        let xs = nice_step(xmax - xmin, 6.0);
        let ys = nice_step(ymax - ymin, 6.0);
        let (x0, x1) = ((xmin / xs).floor() * xs, (xmax / xs).ceil() * xs);
        let (y0, y1) = ((ymin / ys).floor() * ys, (ymax / ys).ceil() * ys);
        let sx = |x: f64| ml + (x - x0) / (x1 - x0) * pw;
        let sy = |y: f64| mt + ph - (y - y0) / (y1 - y0) * ph;

        let mut o = String::new();
        let _ = writeln!(
            o,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="13">"#
        );
        let _ = writeln!(o, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
        // grid and ticks
        let nx = ((x1 - x0) / xs).round() as i64;
        for i in 0..=nx {
            let x = x0 + i as f64 * xs;
            let px = sx(x);
            let _ = writeln!(
                o,
                r##"<line x1="{px:.2}" y1="{mt}" x2="{px:.2}" y2="{:.2}" stroke="#e0e0e0"/><text x="{px:.2}" y="{:.2}" text-anchor="middle">{}</text>"##,
                mt + ph,
                mt + ph + 18.0,
                fmt_tick(x, xs)
            );
        }
        let ny = ((y1 - y0) / ys).round() as i64;
        for i in 0..=ny {
            let y = y0 + i as f64 * ys;
            let py = sy(y);
            let _ = writeln!(
                o,
                r##"<line x1="{ml}" y1="{py:.2}" x2="{:.2}" y2="{py:.2}" stroke="#e0e0e0"/><text x="{:.2}" y="{:.2}" text-anchor="end">{}</text>"##,
                ml + pw,
                ml - 6.0,
                py + 4.0,
                fmt_tick(y, ys)
            );
        }
        let _ = writeln!(
            o,
            r#"<rect x="{ml}" y="{mt}" width="{pw}" height="{ph}" fill="none" stroke="black"/>"#
        );
        for s in &self.series {
            let mut d = String::new();
            for p in s.points.iter().filter(finite) {
                let _ = write!(d, "{:.2},{:.2} ", sx(p.0), sy(p.1));
            }
            let dash = if s.dashed {
                r#" stroke-dasharray="6,4""#
            } else {
                ""
            };
            let _ = writeln!(
                o,
                r#"<polyline fill="none" stroke="{}" stroke-width="{}"{dash} points="{}"/>"#,
                s.color,
                s.width,
                d.trim_end()
            );
        }
        // legend
        for (k, s) in self.series.iter().enumerate() {
            let ly = mt + 10.0 + 20.0 * k as f64;
            let lx = ml + pw + 15.0;
            let dash = if s.dashed {
                r#" stroke-dasharray="6,4""#
            } else {
                ""
            };
            let _ = writeln!(
                o,
                r#"<line x1="{lx}" y1="{ly}" x2="{:.1}" y2="{ly}" stroke="{}" stroke-width="{}"{dash}/><text x="{:.1}" y="{:.1}">{}</text>"#,
                lx + 25.0,
                s.color,
                s.width,
                lx + 30.0,
                ly + 4.0,
                escape(&s.label)
            );
        }
        let _ = writeln!(
            o,
            r#"<text x="{:.1}" y="24" text-anchor="middle" font-size="16">{}</text>"#,
            ml + pw / 2.0,
            escape(&self.title)
        );
        let _ = writeln!(
            o,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
            ml + pw / 2.0,
            h - 15.0,
            escape(&self.x_label)
        );
        let _ = writeln!(
            o,
            r#"<text transform="translate(20,{:.1}) rotate(-90)" text-anchor="middle">{}</text>"#,
            mt + ph / 2.0,
            escape(&self.y_label)
        );
        o.push_str("</svg>\n");
        o
    }

    /// Writes the SVG to `path`.
    pub fn write(&self, path: &Path) -> Result<()> {
        std::fs::write(path, self.to_svg()).map_err(|e| Error::io(path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_steps() {
        assert_eq!(nice_step(10.0, 5.0), 2.0);
        assert_eq!(nice_step(1.0, 10.0), 0.1);
        assert_eq!(nice_step(70.0, 6.0), 10.0);
    }

    #[test]
    fn svg_has_one_polyline_per_series_and_escapes_labels() {
        let mut p = Plot::new("a < b", "strain [-]", "stress [MPa]");
        p.series.push(Series::new(
            "ours",
            vec![(0.0, 0.0), (1e-3, 30.0), (f64::NAN, 1.0)],
            "#000",
        ));
        p.series.push(Series::new(
            "ref & co",
            vec![(0.0, 0.0), (2e-3, 40.0)],
            "#f00",
        ));
        let s = p.to_svg();
        assert_eq!(s.matches("<polyline").count(), 2);
        assert!(s.contains("a &lt; b"));
        assert!(s.contains("ref &amp; co"));
        assert!(s.starts_with("<svg") && s.trim_end().ends_with("</svg>"));
        assert!(!s.contains("NaN"));
    }
}
