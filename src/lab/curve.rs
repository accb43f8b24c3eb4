//! Test curves: the rows every experiment records, their CSV and SVG files and the summary
//! numbers (peak, strain at peak, initial modulus, energy error).

use std::io::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::io::svg::{Plot, Series};

/// One recorded instant of a test. Compression tests report compressive strain and stress as
/// positive numbers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CurveRow {
    /// Time, s.
    pub time: f64,
    /// Platen or grip displacement, mm.
    pub displacement: f64,
    /// Platen or grip force, N.
    pub force: f64,
    /// Displacement / specimen length along the load.
    pub strain: f64,
    /// Force / nominal cross-section, MPa.
    pub stress: f64,
    /// Kinetic energy, N·mm.
    pub kinetic_energy: f64,
    /// External work (loads and reactions), N·mm.
    pub external_work: f64,
    /// Internal work of the facet forces, N·mm.
    pub internal_work: f64,
    /// Energy dissipated by the facet laws, N·mm.
    pub dissipated_energy: f64,
    /// Relative energy-balance error.
    pub energy_error: f64,
}

impl CurveRow {
    /// The row's values in the column order of [`CURVE_HEADER`] (units as in the fields).
    pub fn values(&self) -> [f64; 10] {
        [
            self.time,
            self.displacement,
            self.force,
            self.strain,
            self.stress,
            self.kinetic_energy,
            self.external_work,
            self.internal_work,
            self.dissipated_energy,
            self.energy_error,
        ]
    }

    /// The row of `values` in the column order of [`CURVE_HEADER`] (the inverse of
    /// [`Self::values`]).
    pub fn from_values(v: [f64; 10]) -> Self {
        CurveRow {
            time: v[0],
            displacement: v[1],
            force: v[2],
            strain: v[3],
            stress: v[4],
            kinetic_energy: v[5],
            external_work: v[6],
            internal_work: v[7],
            dissipated_energy: v[8],
            energy_error: v[9],
        }
    }

    /// A row from the platen force (N) and displacement (mm), the specimen length (mm) and
    /// nominal section (mm²), and the solver's energies at `time` (s).
    pub fn new(
        time: f64,
        displacement: f64,
        force: f64,
        length: f64,
        area: f64,
        energy: &crate::solver::Energy,
    ) -> Self {
        CurveRow {
            time,
            displacement,
            force,
            strain: displacement / length,
            stress: force / area,
            kinetic_energy: energy.kinetic,
            external_work: energy.external_work,
            internal_work: energy.internal_work,
            dissipated_energy: energy.dissipated,
            energy_error: energy.energy_error(),
        }
    }
}

/// The CSV header of [`CurveRow`].
pub const CURVE_HEADER: &str = "time,displacement,force,strain,stress,kinetic_energy,external_work,internal_work,dissipated_energy,energy_error";

/// Summary numbers of a curve.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CurveSummary {
    /// Largest stress, MPa.
    pub peak_stress: f64,
    /// Strain at the largest stress.
    pub strain_at_peak: f64,
    /// Secant modulus between 10 % and 40 % of the peak on the rising branch, MPa.
    pub initial_modulus: f64,
    /// Largest |energy error| after the first 10 % of the record.
    pub max_energy_error: f64,
}

/// Writes `curve.csv`.
pub fn write_csv(path: &Path, rows: &[CurveRow]) -> Result<()> {
    write_csv_with_columns(path, rows, &[], &[])
}

/// Writes `curve.csv` with extra columns after those of [`CURVE_HEADER`]: `names[k]` heads
/// `columns[k]`, which has one value per row (a shorter column is padded with NaN). A live
/// curve of the same file ([`stream_rows_to`]) is ended first, so that none of its buffered
/// bytes land after this write.
pub fn write_csv_with_columns(
    path: &Path,
    rows: &[CurveRow],
    names: &[&str],
    columns: &[&[f64]],
) -> Result<()> {
    let live = LIVE.with(|l| {
        let mut b = l.borrow_mut();
        if b.as_ref().is_some_and(|live| live.path == path) {
            b.take()
        } else {
            None
        }
    });
    if let Some(live) = live {
        live.finish()?;
    }
    let mut s = String::with_capacity((120 + 14 * names.len()) * (rows.len() + 1));
    s.push_str(&header(names));
    s.push('\n');
    let mut extra = vec![f64::NAN; names.len()];
    for (i, r) in rows.iter().enumerate() {
        for (k, e) in extra.iter_mut().enumerate() {
            *e = columns
                .get(k)
                .and_then(|c| c.get(i))
                .copied()
                .unwrap_or(f64::NAN);
        }
        s.push_str(&csv_line(r, &extra));
    }
    let mut f = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
    f.write_all(s.as_bytes()).map_err(|e| Error::io(path, e))
}

/// The header line of a curve with the extra columns `names` (no newline).
fn header(names: &[&str]) -> String {
    let mut h = CURVE_HEADER.to_string();
    for n in names {
        h.push(',');
        h.push_str(n);
    }
    h
}

/// One CSV line of `r` and the extra values `extra` (with its newline), as [`write_csv`]
/// writes it.
fn csv_line(r: &CurveRow, extra: &[f64]) -> String {
    let line: Vec<String> = r
        .values()
        .iter()
        .chain(extra)
        .map(|x| format!("{x:e}"))
        .collect();
    line.join(",") + "\n"
}

/// Wall time between two flushes of a live curve, s.
const LIVE_FLUSH_SECONDS: f64 = 2.0;

/// A `curve.csv` written as a test records its rows (see [`stream_rows_to`]).
struct LiveCurve {
    file: std::io::BufWriter<std::fs::File>,
    path: std::path::PathBuf,
    flushed: std::time::Instant,
    error: Option<Error>,
    /// Number of extra columns after those of [`CURVE_HEADER`].
    extra: usize,
}

thread_local! {
    static LIVE: std::cell::RefCell<Option<LiveCurve>> = const { std::cell::RefCell::new(None) };
}

impl LiveCurve {
    /// A live curve writing to `file` (at `path`).
    fn new(file: std::fs::File, path: &Path, extra: usize) -> Self {
        LiveCurve {
            file: std::io::BufWriter::new(file),
            path: path.to_path_buf(),
            flushed: std::time::Instant::now(),
            error: None,
            extra,
        }
    }

    /// Flushes the stream, or returns the first write error it met.
    fn finish(mut self) -> Result<()> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.file.flush().map_err(|e| Error::io(&self.path, e))
    }
}

/// Runs `f` with `live` as the live curve of this thread, then puts the outer one back and
/// finishes `live` (unless [`write_csv`] ended it first). If `f` unwinds, `live` is flushed
/// and the outer stream restored all the same.
fn with_live<T>(live: LiveCurve, f: impl FnOnce() -> T) -> Result<T> {
    struct Restore(Option<LiveCurve>);
    impl Drop for Restore {
        fn drop(&mut self) {
            let outer = self.0.take();
            if let Some(mut live) = LIVE.with(|l| std::mem::replace(&mut *l.borrow_mut(), outer)) {
                let _ = live.file.flush();
            }
        }
    }
    let restore = Restore(LIVE.with(|l| l.borrow_mut().replace(live)));
    let out = f();
    let mine = LIVE.with(|l| l.borrow_mut().take());
    drop(restore);
    if let Some(live) = mine {
        live.finish()?;
    }
    Ok(out)
}

/// Runs `f` with every curve row that a lab test records on this thread (the `run_*` functions
/// of [`crate::lab`]) also appended to the CSV file `path` (header first, the format of
/// [`write_csv`]), flushed at least every 2 s of wall time and at the end: the rows of a run
/// that is killed or diverges survive it. The file is created (truncated) first; a write error
/// is returned after `f` has run. Nested calls stream to the innermost file only.
pub fn stream_rows_to<T>(path: &Path, f: impl FnOnce() -> T) -> Result<T> {
    stream_rows_with_columns(path, &[], f)
}

/// [`stream_rows_to`] with the extra columns `names` after those of [`CURVE_HEADER`] (the
/// format of [`write_csv_with_columns`]), filled by the tests that record them (the `cmod` of
/// three-point bending); a row recorded without them gets NaN there.
pub fn stream_rows_with_columns<T>(
    path: &Path,
    names: &[&str],
    f: impl FnOnce() -> T,
) -> Result<T> {
    let file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
    let mut live = LiveCurve::new(file, path, names.len());
    writeln!(live.file, "{}", header(names)).map_err(|e| Error::io(path, e))?;
    live.file.flush().map_err(|e| Error::io(path, e))?;
    with_live(live, f)
}

/// The rows of an interrupted run and their extra columns, pending for its recorder
/// ([`continue_rows_to`]).
#[derive(Default)]
struct Restored {
    rows: Vec<CurveRow>,
    columns: Vec<Vec<f64>>,
}

thread_local! {
    static RESTORED: std::cell::RefCell<Restored> = std::cell::RefCell::new(Restored::default());
}

/// Reads the rows of a `curve.csv` written by [`write_csv`] or [`stream_rows_to`] (the header
/// first); the values round-trip exactly (shortest representation).
pub fn read_csv_rows(text: &str, path: &Path) -> Result<Vec<CurveRow>> {
    Ok(read_csv_with_columns(text, path, 0)?.0)
}

/// Reads the rows of a `curve.csv` with `extra` columns after those of [`CURVE_HEADER`]
/// ([`write_csv_with_columns`]): the rows and the extra columns (one `Vec` per column).
pub fn read_csv_with_columns(
    text: &str,
    path: &Path,
    extra: usize,
) -> Result<(Vec<CurveRow>, Vec<Vec<f64>>)> {
    let mut rows = Vec::new();
    let mut columns = vec![Vec::new(); extra];
    let want = 10 + extra;
    for (i, line) in text.lines().enumerate().skip(1) {
        let mut v = vec![0.0; want];
        let mut n = 0;
        for (k, x) in line.split(',').enumerate() {
            if k < want {
                v[k] = x
                    .parse()
                    .map_err(|_| Error::parse(path, i + 1, format!("not a number: {x:?}")))?;
            }
            n = k + 1;
        }
        if n != want {
            return Err(Error::parse(
                path,
                i + 1,
                format!("{n} columns, expected {want}"),
            ));
        }
        let mut head = [0.0; 10];
        head.copy_from_slice(&v[..10]);
        rows.push(CurveRow::from_values(head));
        for (c, x) in columns.iter_mut().zip(&v[10..]) {
            c.push(*x);
        }
    }
    Ok((rows, columns))
}

/// Continues the live curve `path` of an interrupted run: `f` runs with the file opened for
/// appending (no header) as the live curve of this thread, and `rows` (the rows already in the
/// file) pending for the test's recorder, which takes them when its run resumes
/// ([`take_restored_rows`]).
pub fn continue_rows_to<T>(path: &Path, rows: Vec<CurveRow>, f: impl FnOnce() -> T) -> Result<T> {
    continue_rows_with_columns(path, rows, Vec::new(), f)
}

/// [`continue_rows_to`] for a curve with extra columns: `columns` (one `Vec` per column, as
/// [`read_csv_with_columns`] returns them) are pending beside the rows
/// ([`take_restored_columns`]).
pub fn continue_rows_with_columns<T>(
    path: &Path,
    rows: Vec<CurveRow>,
    columns: Vec<Vec<f64>>,
    f: impl FnOnce() -> T,
) -> Result<T> {
    let file = std::fs::OpenOptions::new()
        .append(true)
        .open(path)
        .map_err(|e| Error::io(path, e))?;
    let extra = columns.len();
    RESTORED.with(|r| *r.borrow_mut() = Restored { rows, columns });
    let out = with_live(LiveCurve::new(file, path, extra), f);
    RESTORED.with(|r| *r.borrow_mut() = Restored::default());
    out
}

/// The rows of the interrupted run pending on this thread ([`continue_rows_to`]), taken.
pub fn take_restored_rows() -> Vec<CurveRow> {
    RESTORED.with(|r| std::mem::take(&mut r.borrow_mut().rows))
}

/// The extra columns of the interrupted run pending on this thread
/// ([`continue_rows_with_columns`]), taken (empty without them).
pub fn take_restored_columns() -> Vec<Vec<f64>> {
    RESTORED.with(|r| std::mem::take(&mut r.borrow_mut().columns))
}

/// Flushes the live curve of this thread and returns its length in bytes (`None` without one
/// or on a write error, which is also kept for the end of the stream).
pub fn flush_live() -> Option<u64> {
    LIVE.with(|l| {
        let mut b = l.borrow_mut();
        let live = b.as_mut()?;
        if let Err(e) = live.file.flush() {
            live.error = Some(Error::io(&live.path, e));
            return None;
        }
        live.flushed = std::time::Instant::now();
        live.file.get_ref().metadata().ok().map(|m| m.len())
    })
}

/// Records `row` in `rows` and in the live curve of this thread, if any ([`stream_rows_to`]).
pub(crate) fn record(rows: &mut Vec<CurveRow>, row: CurveRow) {
    record_with_columns(rows, row, &[]);
}

/// [`record`] with the values of the extra columns of the row (the live curve gets as many
/// as its header names: missing ones are NaN, surplus ones are dropped).
pub(crate) fn record_with_columns(rows: &mut Vec<CurveRow>, row: CurveRow, extra: &[f64]) {
    rows.push(row);
    LIVE.with(|l| {
        if let Some(live) = l.borrow_mut().as_mut() {
            if live.error.is_some() {
                return;
            }
            let values: Vec<f64> = (0..live.extra)
                .map(|k| extra.get(k).copied().unwrap_or(f64::NAN))
                .collect();
            let r = live
                .file
                .write_all(csv_line(&row, &values).as_bytes())
                .and_then(|_| {
                    if live.flushed.elapsed().as_secs_f64() >= LIVE_FLUSH_SECONDS {
                        live.flushed = std::time::Instant::now();
                        live.file.flush()
                    } else {
                        Ok(())
                    }
                });
            if let Err(e) = r {
                live.error = Some(Error::io(&live.path, e));
            }
        }
    });
}

/// Writes `curve.svg`: stress against strain.
pub fn write_svg(path: &Path, title: &str, rows: &[CurveRow]) -> Result<()> {
    let mut p = Plot::new(title, "strain [-]", "stress [MPa]");
    p.series.push(Series::new(
        "ldpm",
        rows.iter().map(|r| (r.strain, r.stress)).collect(),
        "#1f77b4",
    ));
    p.write(path)
}

/// Peak, strain at peak, initial modulus and the largest energy error after 10 % of the record.
pub fn summarize(rows: &[CurveRow]) -> CurveSummary {
    let Some((ipk, pk)) = rows
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.stress.total_cmp(&b.1.stress))
    else {
        return CurveSummary::default();
    };
    let rising = &rows[..=ipk];
    let at = |frac: f64| rising.iter().find(|r| r.stress >= frac * pk.stress);
    let initial_modulus = match (at(0.1), at(0.4)) {
        (Some(a), Some(b)) if b.strain > a.strain => (b.stress - a.stress) / (b.strain - a.strain),
        _ => 0.0,
    };
    let skip = rows.len() / 10;
    let max_energy_error = rows[skip..]
        .iter()
        .map(|r| r.energy_error.abs())
        .fold(0.0, f64::max);
    CurveSummary {
        peak_stress: pk.stress,
        strain_at_peak: pk.strain,
        initial_modulus,
        max_energy_error,
    }
}

/// Whether `row` has fallen below `fraction` × `peak` after the peak (`[test]
/// stop_below_peak`): `peak` is the largest stress of the record up to `row`, MPa; a
/// `fraction` of 0 never stops, nor does a record without a positive peak or a row at zero
/// strain.
pub fn fell_below_peak(row: &CurveRow, peak: f64, fraction: f64) -> bool {
    fraction > 0.0 && peak > 0.0 && row.strain > 0.0 && row.stress < fraction * peak
}

/// [`fell_below_peak`] for the last row of `rows` and their peak stress.
pub fn record_fell_below_peak(rows: &[CurveRow], fraction: f64) -> bool {
    let peak = rows.iter().fold(0.0f64, |p, r| p.max(r.stress));
    rows.last()
        .is_some_and(|r| fell_below_peak(r, peak, fraction))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_a_triangle_curve() {
        // σ = 30 000 ε up to ε = 0.002 (60 MPa), then linear softening.
        let rows: Vec<CurveRow> = (0..=40)
            .map(|k| {
                let e = k as f64 * 1e-4;
                let s = if e <= 2e-3 {
                    3e4 * e
                } else {
                    60.0 - 2e4 * (e - 2e-3)
                };
                CurveRow {
                    strain: e,
                    stress: s,
                    energy_error: if k < 4 { 0.5 } else { 1e-3 },
                    ..CurveRow::default()
                }
            })
            .collect();
        let s = summarize(&rows);
        assert_eq!(s.peak_stress, 60.0);
        assert!((s.strain_at_peak - 2e-3).abs() < 1e-15);
        assert!((s.initial_modulus - 3e4).abs() < 1e-6);
        assert_eq!(s.max_energy_error, 1e-3);
        assert_eq!(summarize(&[]).peak_stress, 0.0);
    }
}
