//! Free vibration of a cantilever (benchmarks.md §3): the base `z = z_min` fully fixed, a
//! force in x at the node nearest a load point (the top corner) ramped up, released, and the
//! displacement of a monitored node recorded; a discrete Fourier transform of its x history
//! gives the first (bending) frequency.
//!
//! **Mass scaling with exact time scaling.** With every mass multiplied by `s` the equation of
//! motion `s M ü + K u = F(t)` becomes, in the scaled time `t' = √s t`, exactly the unscaled
//! `M d²u/dt² + K u = F(t)` (linear, undamped). The run therefore applies the load history on
//! the scaled clock (every load time × √s), and the records are reported on the physical clock
//! (t = t'/√s) with frequencies `f = √s f_scaled`. This is exact for an elastic law. Because
//! the stable time step grows by the same √s as every period, the number of steps per period
//! (and so the cost of a given record) does not change with `s`; what shortens a run is a
//! shorter record ([`FreeVibrationTest::end_time`]).

use std::io::Write as _;
use std::path::Path;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::axial::model_from_mesostructure;
use crate::error::{check_positive, Error, Result};
use crate::law::FacetLaw;
use crate::math::Vec3;
use crate::mechanics::bc::nodes_on_plane;
use crate::mechanics::{BoundaryConditions, Dof, History};
use crate::mesostructure::Mesostructure;
use crate::solver::{Explicit, ExplicitOptions, Observer, StepContext};

/// A free-vibration test of a cantilever along z. Times in s on the physical (unscaled) clock,
/// lengths in mm, forces in N, frequencies in Hz.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FreeVibrationTest {
    /// The load acts on the node nearest this point, mm.
    pub load_point: [f64; 3],
    /// The monitored displacement is that of the node nearest this point, mm.
    pub monitor_point: [f64; 3],
    /// Peak force in x, N.
    pub force: f64,
    /// The force rises linearly from 0 at t = 0 to `force` at `ramp_time`, s.
    pub ramp_time: f64,
    /// … and falls linearly to 0 at `release_time` (> `ramp_time`), s; then free vibration.
    pub release_time: f64,
    /// End of the record, s.
    pub end_time: f64,
    /// Sampling interval of the recorded history, s (rounded to whole steps).
    pub sample_interval: f64,
    /// The first frequency is searched in `[min_frequency, max_frequency]`, Hz.
    pub min_frequency: f64,
    /// Upper end of the frequency search, Hz.
    pub max_frequency: f64,
}

impl FreeVibrationTest {
    /// The 2026 benchmark protocol (benchmarks.md §3): 100×100×200 prism, 50 N at
    /// (100, 100, 200) ramped over 0.01 s, released at 0.01004 s, record to 0.1 s, monitored
    /// node near (40.2, 43.0, 179.9); sampling 1e-5 s; first peak searched in 200 Hz – 10 kHz.
    pub fn benchmark_2026() -> Self {
        FreeVibrationTest {
            load_point: [100.0, 100.0, 200.0],
            monitor_point: [40.2, 43.0, 179.9],
            force: 50.0,
            ramp_time: 0.01,
            release_time: 0.01004,
            end_time: 0.1,
            sample_interval: 1e-5,
            min_frequency: 200.0,
            max_frequency: 10_000.0,
        }
    }

    fn validate(&self) -> Result<()> {
        for (k, v) in self
            .load_point
            .iter()
            .chain(&self.monitor_point)
            .enumerate()
        {
            if !v.is_finite() {
                return Err(Error::param(
                    if k < 3 { "load_point" } else { "monitor_point" },
                    v,
                    "must be finite",
                ));
            }
        }
        if !self.force.is_finite() {
            return Err(Error::param("force", self.force, "must be finite"));
        }
        check_positive("ramp_time", self.ramp_time)?;
        if !(self.release_time.is_finite() && self.release_time > self.ramp_time) {
            return Err(Error::param(
                "release_time",
                self.release_time,
                "must be finite and > ramp_time",
            ));
        }
        if !(self.end_time.is_finite() && self.end_time > self.release_time) {
            return Err(Error::param(
                "end_time",
                self.end_time,
                "must be finite and > release_time",
            ));
        }
        check_positive("sample_interval", self.sample_interval)?;
        check_positive("min_frequency", self.min_frequency)?;
        if !(self.max_frequency.is_finite() && self.max_frequency > self.min_frequency) {
            return Err(Error::param(
                "max_frequency",
                self.max_frequency,
                "must be finite and > min_frequency",
            ));
        }
        Ok(())
    }
}

/// One recorded instant of a free-vibration run (physical clock).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct VibrationRow {
    /// Physical time, s.
    pub time: f64,
    /// Displacement of the monitored node, mm.
    pub monitor: [f64; 3],
    /// Displacement of the loaded node, mm.
    pub tip: [f64; 3],
    /// Kinetic energy, N·mm (the same with and without mass scaling, by the time scaling).
    pub kinetic_energy: f64,
    /// Elastic energy of the facets, N·mm.
    pub elastic_energy: f64,
    /// External work, N·mm.
    pub external_work: f64,
    /// Relative energy-balance error of the solver.
    pub energy_error: f64,
}

/// The CSV header of [`FreeVibrationResult::write_csv`].
pub const VIBRATION_HEADER: &str =
    "time,ux,uy,uz,tip_ux,tip_uy,tip_uz,kinetic_energy,elastic_energy,external_work,energy_error";

/// What a free-vibration run returns.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FreeVibrationResult {
    /// The recorded history.
    pub rows: Vec<VibrationRow>,
    /// Amplitude spectrum of the monitored x displacement over the free-vibration part
    /// (`t ≥ release_time`, mean removed, Hann window), at the natural resolution
    /// `1/(t_end − t_release)`: `(frequency Hz, amplitude mm)`.
    pub spectrum: Vec<(f64, f64)>,
    /// First frequency (largest spectral peak in the search band, refined on a fine grid), Hz.
    /// Never within one frequency bin of an end of the band: such a peak is the flank of a
    /// mode outside it, and the run is refused ([`band_edge`]).
    pub first_frequency_hz: f64,
    /// The same on the scaled clock, `f / √s`, Hz.
    pub first_frequency_scaled_hz: f64,
    /// Natural resolution of the spectrum, Hz.
    pub frequency_resolution_hz: f64,
    /// x displacement of the monitored node at `ramp_time` (quasi-static deflection), mm.
    pub deflection_at_release: f64,
    /// Id of the monitored node.
    pub monitor_node: usize,
    /// Its initial position, mm.
    pub monitor_position: Vec3,
    /// Id of the loaded node.
    pub load_node: usize,
    /// Its initial position, mm.
    pub load_position: Vec3,
    /// Largest |energy-balance error| after the first 10 % of the record.
    pub max_energy_error: f64,
    /// Largest relative drift of `E_kin + E_elastic` during free vibration, relative to its
    /// value at the release.
    pub max_energy_drift: f64,
    /// Explicit steps taken.
    pub steps: usize,
    /// Time step on the scaled clock, s.
    pub dt: f64,
    /// Mass-scaling factor s.
    pub mass_scaling: f64,
    /// Selective mass scaling (`ExplicitOptions::target_time_step`): the added translational
    /// mass over the model's total; `None` without it.
    #[serde(default)]
    pub added_mass_fraction: Option<f64>,
    /// Selective mass scaling: nodes whose mass was raised; `None` without it.
    #[serde(default)]
    pub scaled_nodes: Option<usize>,
    /// √s: scaled time = √s × physical time.
    pub time_scale: f64,
    /// Nodes.
    pub nodes: usize,
    /// Facets.
    pub facets: usize,
    /// Wall time, s.
    pub wall_seconds: f64,
}

impl FreeVibrationResult {
    /// Writes the history (header [`VIBRATION_HEADER`]).
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        let mut s = String::with_capacity(160 * (self.rows.len() + 1));
        s.push_str(VIBRATION_HEADER);
        s.push('\n');
        for r in &self.rows {
            let v = [
                r.time,
                r.monitor[0],
                r.monitor[1],
                r.monitor[2],
                r.tip[0],
                r.tip[1],
                r.tip[2],
                r.kinetic_energy,
                r.elastic_energy,
                r.external_work,
                r.energy_error,
            ];
            let line: Vec<String> = v.iter().map(|x| format!("{x:e}")).collect();
            s.push_str(&line.join(","));
            s.push('\n');
        }
        write_file(path, &s)
    }

    /// Writes the spectrum as `frequency_hz,amplitude_ux`.
    pub fn write_spectrum_csv(&self, path: &Path) -> Result<()> {
        let mut s = String::from("frequency_hz,amplitude_ux\n");
        for (f, a) in &self.spectrum {
            s.push_str(&format!("{f:e},{a:e}\n"));
        }
        write_file(path, &s)
    }
}

fn write_file(path: &Path, text: &str) -> Result<()> {
    let mut f = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
    f.write_all(text.as_bytes()).map_err(|e| Error::io(path, e))
}

/// Single-sided amplitude of the discrete Fourier transform of `x` (sampled every `dt` s) at
/// each frequency of `freqs` (Hz): `A(f) = (2/Σw) |Σ_k w_k x_k e^{−2πi f k dt}|`, with the weights
/// `w` (all ones for a rectangular window). A pure sine of amplitude `a` at a frequency of the
/// grid `k/(N dt)` gives `A = a` there.
pub fn dft_amplitude(x: &[f64], w: &[f64], dt: f64, freqs: &[f64]) -> Vec<f64> {
    let norm: f64 = w.iter().sum();
    freqs
        .iter()
        .map(|&f| {
            let (mut re, mut im) = (0.0, 0.0);
            let om = 2.0 * std::f64::consts::PI * f * dt;
            for (k, (&xk, &wk)) in x.iter().zip(w).enumerate() {
                let (s, c) = (om * k as f64).sin_cos();
                re += wk * xk * c;
                im -= wk * xk * s;
            }
            if norm > 0.0 {
                2.0 * re.hypot(im) / norm
            } else {
                0.0
            }
        })
        .collect()
}

/// Hann window of length `n`.
pub fn hann(n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![1.0; n];
    }
    (0..n)
        .map(|k| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / (n - 1) as f64).cos())
        .collect()
}

/// An end of a frequency band ([`band_edge`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BandEdge {
    /// The lower end, `f_min`.
    Lower,
    /// The upper end, `f_max`.
    Upper,
}

/// Whether a spectral peak found at `f` (Hz) by [`spectral_peak`] in `[f_min, f_max]` sits at
/// an end of the band: within one natural frequency bin `resolution` (Hz, `1/(N dt)`) of it
/// (or beyond it: the refinement may leave the band by up to a quarter bin). Such a peak is the
/// flank of a mode outside the band, not a mode: free vibration refuses to report it. `None`
/// for a peak inside the band.
pub fn band_edge(f: f64, f_min: f64, f_max: f64, resolution: f64) -> Option<BandEdge> {
    if f >= f_max - resolution {
        Some(BandEdge::Upper)
    } else if f <= f_min + resolution {
        Some(BandEdge::Lower)
    } else {
        None
    }
}

/// The frequency (Hz) of the largest peak of the Hann-windowed, mean-removed amplitude spectrum
/// of `x` (sampled every `dt` s) in `[f_min, f_max]`: a scan at a quarter of the natural
/// resolution `1/(N dt)`, then golden-section refinement of the maximum to 1e-6 of the
/// resolution. Returns `None` for fewer than 4 samples or an empty band.
pub fn spectral_peak(x: &[f64], dt: f64, f_min: f64, f_max: f64) -> Option<f64> {
    let n = x.len();
    let ok = dt.is_finite() && dt > 0.0 && f_min.is_finite() && f_max.is_finite() && f_max > f_min;
    if n < 4 || !ok {
        return None;
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let xc: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let w = hann(n);
    let res = 1.0 / (n as f64 * dt);
    let df = 0.25 * res;
    let m = ((f_max - f_min) / df).ceil() as usize + 1;
    let grid: Vec<f64> = (0..m).map(|k| f_min + k as f64 * df).collect();
    let a = dft_amplitude(&xc, &w, dt, &grid);
    let (imax, _) = a.iter().enumerate().max_by(|p, q| p.1.total_cmp(q.1))?;
    let amp = |f: f64| dft_amplitude(&xc, &w, dt, &[f])[0];
    let (mut lo, mut hi) = (grid[imax] - df, grid[imax] + df);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut fc, mut fd) = (amp(c), amp(d));
    while hi - lo > 1e-6 * res {
        if fc > fd {
            hi = d;
            d = c;
            fd = fc;
            c = hi - g * (hi - lo);
            fc = amp(c);
        } else {
            lo = c;
            c = d;
            fc = fd;
            d = lo + g * (hi - lo);
            fd = amp(d);
        }
    }
    Some(0.5 * (lo + hi))
}

fn nearest_node(x: &[Vec3], p: &Vec3) -> Option<usize> {
    x.iter()
        .enumerate()
        .min_by(|a, b| {
            (a.1 - p)
                .norm_squared()
                .total_cmp(&(b.1 - p).norm_squared())
        })
        .map(|(i, _)| i)
}

struct Rec {
    every: usize,
    ts: f64,
    monitor: usize,
    tip: usize,
    rows: Vec<VibrationRow>,
}

impl<L: FacetLaw> Observer<L> for Rec {
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        if !ctx.step.is_multiple_of(self.every) {
            return;
        }
        let m = ctx.q[self.monitor];
        let t = ctx.q[self.tip];
        let e = ctx.energy;
        self.rows.push(VibrationRow {
            time: ctx.time / self.ts,
            monitor: [m[0], m[1], m[2]],
            tip: [t[0], t[1], t[2]],
            kinetic_energy: e.kinetic,
            elastic_energy: e.elastic,
            external_work: e.external_work,
            energy_error: e.energy_error(),
        });
    }

    // The rows are not streamed to a curve file: a checkpoint carries them.
    fn save_state(&self, state: &mut crate::solver::ObserverState) {
        if let Ok(v) = serde_json::to_value(&self.rows) {
            state.insert("vibration_rows".into(), v);
        }
    }

    fn restore_state(&mut self, state: &crate::solver::ObserverState) {
        if let Some(rows) = state
            .get("vibration_rows")
            .and_then(|v| serde_json::from_value(v.clone()).ok())
        {
            self.rows = rows;
        }
    }
}

/// Runs the free-vibration test on a mesostructure (normally with an elastic law, e.g.
/// [`crate::law::Elastic`] with `E_N = E0`, `E_T = αE0`). The explicit solver's
/// `mass_scaling` is compensated exactly by running the load history on the clock scaled by
/// √s (module docs). The sampling interval is rounded to a multiple of `solver.energy_every`
/// steps so that every row carries a current elastic energy.
pub fn run_free_vibration<L: FacetLaw>(
    meso: &Mesostructure,
    law: L,
    test: &FreeVibrationTest,
    solver: ExplicitOptions,
) -> Result<FreeVibrationResult> {
    run_free_vibration_with(meso, law, test, solver, &mut ())
}

/// [`run_free_vibration`] with an extra observer called after the recorder at every step (its
/// context carries the scaled clock: physical time × √s).
pub fn run_free_vibration_with<L: FacetLaw, O: Observer<L>>(
    meso: &Mesostructure,
    law: L,
    test: &FreeVibrationTest,
    solver: ExplicitOptions,
    observer: &mut O,
) -> Result<FreeVibrationResult> {
    test.validate()?;
    solver.validate()?;
    let t_start = Instant::now();
    let x = &meso.nodes.positions;
    let zmin = x.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    let zmax = x.iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max);
    let length = zmax - zmin;
    check_positive("specimen length along z", length)?;
    let base = nodes_on_plane(x, 2, zmin, 1e-6 * length);
    if base.len() < 3 {
        return Err(Error::Geometry(format!(
            "the cantilever base z = {zmin} needs at least 3 nodes, has {}",
            base.len()
        )));
    }
    let lp = Vec3::from(test.load_point);
    let mp = Vec3::from(test.monitor_point);
    let load_node = nearest_node(x, &lp).ok_or_else(|| Error::Geometry("no nodes".into()))?;
    let monitor_node = nearest_node(x, &mp).ok_or_else(|| Error::Geometry("no nodes".into()))?;
    if base.contains(&(load_node as u32)) {
        return Err(Error::Geometry(format!(
            "the load node {load_node} nearest {lp:?} lies on the fixed base"
        )));
    }
    let ts = solver.mass_scaling.sqrt();
    let mut bcs = BoundaryConditions::new();
    bcs.fix_nodes(&base);
    bcs.force(
        load_node as u32,
        Dof::Ux,
        History::Table(vec![
            (0.0, 0.0),
            (test.ramp_time * ts, test.force),
            (test.release_time * ts, 0.0),
        ]),
    );
    let mut model = model_from_mesostructure(meso, law)?;
    let mut run = Explicit::new(&mut model, bcs, solver)?;
    let dt = run.dt();
    // A multiple of the energy interval, so that every row carries a current elastic energy.
    let ee = solver.energy_every.max(1);
    let every = (((test.sample_interval * ts / dt) / ee as f64).round() as usize).max(1) * ee;
    let n_steps = crate::solver::explicit::step_count(test.end_time * ts, dt)? + 1;
    let mut rec = Rec {
        every,
        ts,
        monitor: monitor_node,
        tip: load_node,
        rows: Vec::with_capacity(n_steps / every + 2),
    };
    let summary = run.run(&mut model, n_steps, &mut (&mut rec, observer))?;
    let rows = rec.rows;
    let sample_dt = every as f64 * dt / ts;

    // Quasi-static deflection at the end of the ramp (linear interpolation).
    let deflection_at_release = rows
        .windows(2)
        .find(|w| w[0].time <= test.ramp_time && w[1].time >= test.ramp_time)
        .map(|w| {
            let f = (test.ramp_time - w[0].time) / (w[1].time - w[0].time).max(f64::MIN_POSITIVE);
            w[0].monitor[0] + f * (w[1].monitor[0] - w[0].monitor[0])
        })
        .unwrap_or(f64::NAN);

    // The free part of the record.
    let free: Vec<&VibrationRow> = rows
        .iter()
        .filter(|r| r.time >= test.release_time)
        .collect();
    let ux: Vec<f64> = free.iter().map(|r| r.monitor[0]).collect();
    let first =
        spectral_peak(&ux, sample_dt, test.min_frequency, test.max_frequency).ok_or_else(|| {
            Error::Invalid(format!(
                "free-vibration record too short for a spectrum: {} samples after the release",
                ux.len()
            ))
        })?;
    let n = ux.len();
    let res = 1.0 / (n as f64 * sample_dt);
    if let Some(edge) = band_edge(first, test.min_frequency, test.max_frequency, res) {
        let (name, value, fix) = match edge {
            BandEdge::Upper => (
                "max_frequency",
                test.max_frequency,
                "the flank of a mode above the band, not the first frequency: raise max_frequency",
            ),
            BandEdge::Lower => (
                "min_frequency",
                test.min_frequency,
                "the flank of a mode (or drift) below the band, not the first frequency: lower \
                 min_frequency",
            ),
        };
        return Err(Error::param(
            name,
            value,
            &format!(
                "the largest spectral peak in the searched band [{}, {}] Hz lies at its {} \
                 edge ({first:.1} Hz, within one frequency bin of {res:.1} Hz): it is {fix}",
                test.min_frequency,
                test.max_frequency,
                if edge == BandEdge::Upper {
                    "upper"
                } else {
                    "lower"
                },
            ),
        ));
    }
    let mean = ux.iter().sum::<f64>() / n as f64;
    let xc: Vec<f64> = ux.iter().map(|v| v - mean).collect();
    let kmax = (test.max_frequency / res).ceil() as usize;
    let freqs: Vec<f64> = (0..=kmax).map(|k| k as f64 * res).collect();
    let amp = dft_amplitude(&xc, &hann(n), sample_dt, &freqs);
    let spectrum = freqs.into_iter().zip(amp).collect();

    let skip = rows.len() / 10;
    let max_energy_error = rows[skip..]
        .iter()
        .map(|r| r.energy_error.abs())
        .fold(0.0, f64::max);
    // Energy drift during free vibration: rows sampled where the elastic energy is current.
    let e_tot = |r: &VibrationRow| r.kinetic_energy + r.elastic_energy;
    let max_energy_drift = match free.first() {
        Some(r0) if e_tot(r0) > 0.0 => free
            .iter()
            .map(|r| ((e_tot(r) - e_tot(r0)) / e_tot(r0)).abs())
            .fold(0.0, f64::max),
        _ => 0.0,
    };
    Ok(FreeVibrationResult {
        rows,
        spectrum,
        first_frequency_hz: first,
        first_frequency_scaled_hz: first / ts,
        frequency_resolution_hz: res,
        deflection_at_release,
        monitor_node,
        monitor_position: x[monitor_node],
        load_node,
        load_position: x[load_node],
        max_energy_error,
        max_energy_drift,
        steps: summary.steps,
        dt,
        mass_scaling: summary.mass_scaling,
        added_mass_fraction: summary
            .target_time_step
            .map(|_| summary.added_mass_fraction),
        scaled_nodes: summary.target_time_step.map(|_| summary.scaled_nodes),
        time_scale: ts,
        nodes: model.n_nodes(),
        facets: model.n_facets(),
        wall_seconds: t_start.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dft_of_a_grid_sine_has_its_amplitude() {
        // 0.7 sin(2π·50 t), 1000 samples at 1 ms: 50 Hz is bin 50 of the 1 Hz grid.
        let dt = 1e-3;
        let x: Vec<f64> = (0..1000)
            .map(|k| 0.7 * (2.0 * std::f64::consts::PI * 50.0 * k as f64 * dt).sin())
            .collect();
        let a = dft_amplitude(&x, &vec![1.0; 1000], dt, &[49.0, 50.0, 51.0]);
        assert!((a[1] - 0.7).abs() < 1e-9, "{a:?}");
        assert!(a[0] < 1e-9 && a[2] < 1e-9, "{a:?}");
    }

    #[test]
    fn spectral_peak_finds_an_off_grid_frequency() {
        // 1409.3 Hz decaying slowly, plus a weaker 3011 Hz: 20 ms record at 10 µs (res 50 Hz).
        let dt = 1e-5;
        let x: Vec<f64> = (0..2000)
            .map(|k| {
                let t = k as f64 * dt;
                let w = 2.0 * std::f64::consts::PI;
                4e-4 * (w * 1409.3 * t + 0.3).cos() + 1e-4 * (w * 3011.0 * t).sin() + 1e-5
            })
            .collect();
        let f = spectral_peak(&x, dt, 200.0, 10_000.0).unwrap();
        assert!((f - 1409.3).abs() < 0.5, "{f}");
        assert_eq!(spectral_peak(&x[..3], dt, 200.0, 1e4), None);
    }

    #[test]
    fn a_peak_at_the_band_edge_is_flagged() {
        // 20 ms at 10 µs: bins of 50 Hz. A 12 kHz sine searched up to 10 kHz: the largest
        // amplitude in the band is the flank of the 12 kHz line at the band's top.
        let (dt, n) = (1e-5, 2000);
        let res = 1.0 / (n as f64 * dt);
        let sine = |f: f64| -> Vec<f64> {
            (0..n)
                .map(|k| (2.0 * std::f64::consts::PI * f * k as f64 * dt).sin())
                .collect()
        };
        let f = spectral_peak(&sine(12_000.0), dt, 200.0, 10_000.0).unwrap();
        assert!(f > 10_000.0 - res, "{f}");
        assert_eq!(band_edge(f, 200.0, 10_000.0, res), Some(BandEdge::Upper));
        // Below the band: a 150 Hz sine searched from 200 Hz.
        let f = spectral_peak(&sine(150.0), dt, 200.0, 10_000.0).unwrap();
        assert_eq!(
            band_edge(f, 200.0, 10_000.0, res),
            Some(BandEdge::Lower),
            "{f}"
        );
        // Inside: 5 kHz is found and not flagged.
        let f = spectral_peak(&sine(5_000.0), dt, 200.0, 10_000.0).unwrap();
        assert!((f - 5_000.0).abs() < 1.0, "{f}");
        assert_eq!(band_edge(f, 200.0, 10_000.0, res), None);
        // One bin is the margin: 9 949 Hz is inside, 9 951 Hz is at the edge.
        assert_eq!(band_edge(9_949.0, 200.0, 10_000.0, res), None);
        assert_eq!(
            band_edge(9_951.0, 200.0, 10_000.0, res),
            Some(BandEdge::Upper)
        );
    }

    #[test]
    fn hann_is_symmetric_and_zero_at_the_ends() {
        let w = hann(9);
        assert_eq!(w[0], 0.0);
        assert!((w[4] - 1.0).abs() < 1e-15);
        assert!((w[2] - w[6]).abs() < 1e-15);
    }

    #[test]
    fn bad_protocols_are_rejected_by_name() {
        let mut t = FreeVibrationTest::benchmark_2026();
        t.release_time = t.ramp_time;
        let e = t.validate().unwrap_err().to_string();
        assert!(e.contains("release_time"), "{e}");
        let mut t = FreeVibrationTest::benchmark_2026();
        t.end_time = 0.005;
        assert!(t.validate().unwrap_err().to_string().contains("end_time"));
    }
}
