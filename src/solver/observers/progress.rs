//! [`Progress`]: a progress reporter with steps per second and an ETA, throttled in wall time.

use std::fmt;
use std::io::Write;
use std::time::Instant;

use crate::error::{check_positive, Result};
use crate::law::FacetLaw;
use crate::solver::observer::{Observer, StepContext};

/// What a [`Progress`] reports.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProgressReport {
    /// Step index of the solver.
    pub step: usize,
    /// Fraction of the run done, in [0, 1].
    pub fraction: f64,
    /// Wall time since the start, s.
    pub elapsed: f64,
    /// Average rate since the start, steps per second (0 before the first measurable interval).
    pub steps_per_second: f64,
    /// Estimated wall time to the end, s: `elapsed · (1 − f)/f` (`None` while `f = 0`; 0 at
    /// the end).
    pub eta: Option<f64>,
    /// Whether the run has finished.
    pub finished: bool,
}

impl fmt::Display for ProgressReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{:5.1} % step {} {:.0} steps/s elapsed {}",
            100.0 * self.fraction,
            self.step,
            self.steps_per_second,
            hms(self.elapsed)
        )?;
        match (self.finished, self.eta) {
            (true, _) => write!(f, " done"),
            (false, Some(e)) => write!(f, " ETA {}", hms(e)),
            (false, None) => write!(f, " ETA ?"),
        }
    }
}

/// `h:mm:ss` (or `m:ss` under an hour) of a duration in seconds.
fn hms(s: f64) -> String {
    let s = if s.is_finite() {
        s.max(0.0).round() as u64
    } else {
        0
    };
    let (h, m, sec) = (s / 3600, (s / 60) % 60, s % 60);
    if h > 0 {
        format!("{h}:{m:02}:{sec:02}")
    } else {
        format!("{m}:{sec:02}")
    }
}

type Clock = Box<dyn FnMut() -> f64>;

/// Reports progress to a closure at most every `interval` of wall time (and always at the end).
///
/// As an [`Observer`] it measures progress as solver time / `end_time`; outside an explicit run
/// (e.g. a quasi-static load stepping) call [`Progress::update`] with the fraction done. The
/// clock is the wall clock unless replaced with [`Progress::with_clock`] (e.g. a fake clock in
/// tests). The library prints nothing itself: pass a closure, or use [`progress_lines`] for
/// text lines on any writer (the `ldpm` CLI draws a terminal bar through the closure).
///
/// ```
/// use ldpm::solver::Progress;
/// let mut last = None;
/// let mut p = Progress::new(1.0, 0, |r| last = Some(*r)).unwrap();
/// p.update(10, 0.5);
/// p.finish(20);
/// drop(p);
/// assert!(last.unwrap().finished);
/// ```
pub struct Progress<F: FnMut(&ProgressReport)> {
    end_time: f64,
    interval: f64,
    report: F,
    clock: Clock,
    start: Option<(f64, usize)>,
    last_report: f64,
    last: Option<ProgressReport>,
}

impl<F: FnMut(&ProgressReport)> Progress<F> {
    /// A reporter for a run to `end_time` (s on the solver's clock; > 0) that calls `report` at
    /// most every `interval_ms` milliseconds of wall time.
    pub fn new(end_time: f64, interval_ms: u64, report: F) -> Result<Self> {
        check_positive("end_time", end_time)?;
        let t0 = Instant::now();
        Ok(Progress {
            end_time,
            interval: interval_ms as f64 * 1e-3,
            report,
            clock: Box::new(move || t0.elapsed().as_secs_f64()),
            start: None,
            last_report: f64::NEG_INFINITY,
            last: None,
        })
    }

    /// Replaces the wall clock with `clock` (seconds, non-decreasing).
    pub fn with_clock(mut self, clock: impl FnMut() -> f64 + 'static) -> Self {
        self.clock = Box::new(clock);
        self
    }

    /// The last report made, if any.
    pub fn last(&self) -> Option<&ProgressReport> {
        self.last.as_ref()
    }

    fn measure(&mut self, step: usize, fraction: f64, finished: bool) -> (f64, ProgressReport) {
        let now = (self.clock)();
        let (t0, s0) = *self.start.get_or_insert((now, step));
        let elapsed = (now - t0).max(0.0);
        let f = if fraction.is_finite() {
            fraction.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let f = if finished { 1.0 } else { f };
        let steps_per_second = if elapsed > 0.0 {
            step.saturating_sub(s0) as f64 / elapsed
        } else {
            0.0
        };
        let eta = if finished || f >= 1.0 {
            Some(0.0)
        } else if f > 0.0 {
            Some(elapsed * (1.0 - f) / f)
        } else {
            None
        };
        let r = ProgressReport {
            step,
            fraction: f,
            elapsed,
            steps_per_second,
            eta,
            finished,
        };
        (now, r)
    }

    /// Starts the clock at `step` (the first [`Progress::update`] does it otherwise).
    pub fn start(&mut self, step: usize) {
        let now = (self.clock)();
        self.start = Some((now, step));
        self.last_report = now;
    }

    /// Notes that `fraction` of the run is done at `step`; calls the closure if the interval
    /// has passed since the last report. Returns the report made, if any.
    pub fn update(&mut self, step: usize, fraction: f64) -> Option<ProgressReport> {
        let (now, r) = self.measure(step, fraction, false);
        if now - self.last_report < self.interval {
            return None;
        }
        self.last_report = now;
        (self.report)(&r);
        self.last = Some(r);
        Some(r)
    }

    /// Reports the end of the run at `step` (always calls the closure).
    pub fn finish(&mut self, step: usize) -> ProgressReport {
        let (_, r) = self.measure(step, 1.0, true);
        (self.report)(&r);
        self.last = Some(r);
        r
    }
}

impl<L: FacetLaw, F: FnMut(&ProgressReport)> Observer<L> for Progress<F> {
    fn on_start(&mut self, ctx: &StepContext<'_, L>) {
        self.start(ctx.step);
    }

    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        self.update(ctx.step, ctx.time / self.end_time);
    }

    fn on_finish(&mut self, ctx: &StepContext<'_, L>) {
        self.finish(ctx.step);
    }
}

/// A [`Progress`] that writes one line ([`ProgressReport`]'s `Display`) to `out` per report;
/// write errors are ignored (progress output is advisory).
pub fn progress_lines<W: Write>(
    mut out: W,
    end_time: f64,
    interval_ms: u64,
) -> Result<Progress<impl FnMut(&ProgressReport)>> {
    Progress::new(end_time, interval_ms, move |r: &ProgressReport| {
        let _ = writeln!(out, "{r}");
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;
    use std::rc::Rc;

    fn fake_clock(dt: f64) -> (Rc<Cell<f64>>, impl FnMut() -> f64) {
        let t = Rc::new(Cell::new(0.0));
        let c = t.clone();
        (t, move || {
            let v = c.get();
            c.set(v + dt);
            v
        })
    }

    #[test]
    fn eta_is_monotone_and_exact_at_constant_rate() {
        // Every clock read advances 1 ms; one read per update: 1000 steps/s exactly.
        let (_t, clock) = fake_clock(1e-3);
        let reports = Rc::new(std::cell::RefCell::new(Vec::new()));
        let r2 = reports.clone();
        let mut p = Progress::new(1.0, 0, move |r| r2.borrow_mut().push(*r))
            .unwrap()
            .with_clock(clock);
        p.start(0);
        let n = 200;
        for k in 1..=n {
            p.update(k, k as f64 / n as f64);
        }
        p.finish(n);
        drop(p);
        let reports = reports.borrow();
        assert_eq!(reports.len(), n + 1);
        for w in reports.windows(2) {
            let (a, b) = (w[0].eta.unwrap(), w[1].eta.unwrap());
            assert!(b <= a, "ETA rose from {a} to {b}");
        }
        // At step k: elapsed k ms, so ETA = (n − k) ms and the rate 1000 steps/s.
        let r = reports[49];
        assert_eq!(r.step, 50);
        assert!((r.eta.unwrap() - 0.150).abs() < 1e-12, "{r:?}");
        assert!((r.steps_per_second - 1000.0).abs() < 1e-6, "{r:?}");
        let last = reports.last().unwrap();
        assert!(last.finished && last.eta == Some(0.0) && last.fraction == 1.0);
    }

    #[test]
    fn reports_are_throttled_by_the_interval() {
        // Clock steps of 2⁻¹⁰ s and a 125 ms = 2⁻³ s interval: every sum is exact.
        let (_t, clock) = fake_clock(1.0 / 1024.0);
        let count = Rc::new(Cell::new(0usize));
        let c2 = count.clone();
        let mut p = Progress::new(1.0, 125, move |_| c2.set(c2.get() + 1))
            .unwrap()
            .with_clock(clock);
        p.start(0);
        // 1024 updates over 1 s of fake time: one report per 128 updates.
        let made: Vec<usize> = (1..=1024)
            .filter(|&k| p.update(k, k as f64 / 1024.0).is_some())
            .collect();
        assert_eq!(made, (1..=8).map(|i| 128 * i).collect::<Vec<_>>());
        p.finish(1024);
        assert_eq!(count.get(), 9);
    }

    #[test]
    fn lines_name_the_percentage_and_eta() {
        let mut buf = Vec::new();
        {
            let (_t, clock) = fake_clock(1.0);
            let mut p = progress_lines(&mut buf, 2.0, 0).unwrap().with_clock(clock);
            p.start(0);
            p.update(5, 0.25);
            p.finish(20);
        }
        let s = String::from_utf8(buf).unwrap();
        let lines: Vec<&str> = s.lines().collect();
        assert_eq!(lines.len(), 2, "{s}");
        // 1 s elapsed at 25 %: ETA 3 s.
        assert!(
            lines[0].contains("25.0 %") && lines[0].contains("ETA 0:03"),
            "{s}"
        );
        assert!(
            lines[1].contains("100.0 %") && lines[1].ends_with("done"),
            "{s}"
        );
        assert!(Progress::new(0.0, 0, |_| {}).is_err());
    }
}
