//! Size distributions (Fuller/Stroeven, sieve curves), mix design and sampling (formulation §1).
//!
//! * [`MixDesign`] turns a batch sheet (cement content in kg/m³, water/cement ratio, entrapped
//!   air) into the aggregate volume fraction `v_a` of §1.1.
//! * A [`SizeDistribution`] is the *number* distribution of simulated particle diameters on
//!   `[d0, da]` (mm). [`Fuller`] is the Fuller/Stroeven curve of §1.2; [`SieveCurve`] is a
//!   tabulated sieve curve interpolated linearly (§1.3, "general sieve curve").
//! * [`simulated_aggregate_volume`] is `V_a0` of §1.2 and [`sample`] draws diameters by inverse
//!   CDF with the stopping rule of §1.3, sorted in descending order.
//!
//! All diameters are in mm and volumes in mm³; the mix design alone uses kg/m³.
//!
//! Powers go through the pure-Rust `libm` (not the platform's), so that sampled diameters are
//! bit-identical on every platform.

use crate::error::{check_positive, Error, Result};
use libm::pow;
use rand::Rng;

/// A uniform number in `[0, 1)` with 53 random bits, built from one `next_u64` call so that the
/// stream is identical on every platform.
#[inline]
pub(crate) fn unit_f64<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The number distribution of simulated particle diameters (mm) on `[d_min, d_max]`.
///
/// "Number" means that `pdf` and `cdf` describe the diameter of one particle drawn at random;
/// [`SizeDistribution::passing`] is the sieve (volume) curve the distribution reproduces.
pub trait SizeDistribution: Send + Sync {
    /// Smallest simulated diameter `d0`, mm.
    fn d_min(&self) -> f64;
    /// Largest simulated diameter `da`, mm.
    fn d_max(&self) -> f64;
    /// Number probability density of the diameter at `d` (1/mm); 0 outside `[d0, da]`.
    fn pdf(&self, d: f64) -> f64;
    /// Number cumulative distribution `P(d)`: 0 below `d0`, 1 above `da`.
    fn cdf(&self, d: f64) -> f64;
    /// Inverse of [`SizeDistribution::cdf`]: the diameter (mm) with `cdf(d) = p`, `p` clamped
    /// to `[0, 1]`.
    fn quantile(&self, p: f64) -> f64;
    /// Mean cube of the diameter `E[d³]`, mm³ (§1.3), giving the expected particle count
    /// `N = V_a0 / (π E[d³] / 6)`.
    fn mean_cube(&self) -> f64;
    /// Volume (mass) fraction of the whole aggregate passing a sieve of size `d` (mm), `F(d)`.
    fn passing(&self, d: f64) -> f64;
    /// Fraction of the aggregate volume that is simulated, `F(da) − F(d0)` (§1.2).
    fn simulated_fraction(&self) -> f64 {
        self.passing(self.d_max()) - self.passing(self.d_min())
    }
    /// Expected number of particles for a simulated aggregate volume `v_a0` (mm³), §1.3.
    fn expected_count(&self, v_a0: f64) -> f64 {
        v_a0 / (std::f64::consts::PI * self.mean_cube() / 6.0)
    }
}

/// The Fuller/Stroeven distribution (§1.2): sieve curve `F(d) = (d/da)^{n_F}`, simulated on
/// `[d0, da]` with number density `f(d) = q d0^q / [1 − (d0/da)^q] · d^{−(q+1)}`, `q = 3 − n_F`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Fuller {
    d0: f64,
    da: f64,
    n_f: f64,
}

impl Fuller {
    /// A Fuller curve with minimum simulated size `d0` (mm), maximum aggregate size `da` (mm)
    /// and exponent `n_f`. Requires `0 < d0 < da` and `0 < n_f < 3`.
    pub fn new(d0: f64, da: f64, n_f: f64) -> Result<Self> {
        check_positive("d0", d0)?;
        check_positive("da", da)?;
        if d0 >= da {
            return Err(Error::param(
                "d0",
                d0,
                &format!("must be smaller than da = {da}"),
            ));
        }
        if !(n_f.is_finite() && n_f > 0.0 && n_f < 3.0) {
            return Err(Error::param(
                "n_F (fuller_exponent)",
                n_f,
                "must be in the open range (0, 3)",
            ));
        }
        let f = Self { d0, da, n_f };
        // A tiny exponent puts all the mass at d → 0 and underflows the moments.
        let (p, m) = (f.simulated_fraction(), f.mean_cube());
        if !(p.is_finite() && p > 0.0 && m.is_finite() && m > 0.0) {
            return Err(Error::param(
                "n_F (fuller_exponent)",
                n_f,
                &format!(
                    "gives a degenerate size distribution between d0 = {d0} and da = {da} mm \
                     (simulated fraction {p:e}, mean d³ {m:e} mm³); Fuller curves use 0.3–0.7"
                ),
            ));
        }
        Ok(f)
    }

    /// Minimum simulated size d0, mm.
    pub fn d0(&self) -> f64 {
        self.d0
    }
    /// Maximum aggregate size da, mm.
    pub fn da(&self) -> f64 {
        self.da
    }
    /// Fuller exponent n_F.
    pub fn n_f(&self) -> f64 {
        self.n_f
    }
    /// Exponent of the number density, `q = 3 − n_F`.
    pub fn q(&self) -> f64 {
        3.0 - self.n_f
    }
    /// `1 − (d0/da)^q`, the normalisation of the number density.
    fn norm(&self) -> f64 {
        1.0 - pow(self.d0 / self.da, self.q())
    }
}

impl SizeDistribution for Fuller {
    fn d_min(&self) -> f64 {
        self.d0
    }
    fn d_max(&self) -> f64 {
        self.da
    }
    fn pdf(&self, d: f64) -> f64 {
        if d < self.d0 || d > self.da {
            return 0.0;
        }
        let q = self.q();
        q * pow(self.d0, q) / self.norm() * pow(d, -(q + 1.0))
    }
    fn cdf(&self, d: f64) -> f64 {
        if d <= self.d0 {
            0.0
        } else if d >= self.da {
            1.0
        } else {
            (1.0 - pow(self.d0 / d, self.q())) / self.norm()
        }
    }
    /// §1.3: `d = d0 [1 − P (1 − (d0/da)^q)]^{−1/q}`.
    fn quantile(&self, p: f64) -> f64 {
        let p = p.clamp(0.0, 1.0);
        let q = self.q();
        let d = self.d0 * pow(1.0 - p * self.norm(), -1.0 / q);
        d.clamp(self.d0, self.da)
    }
    /// §1.3: `E[d³] = q d0^q / [1 − (d0/da)^q] · (da^{3−q} − d0^{3−q}) / (3 − q)`.
    fn mean_cube(&self) -> f64 {
        let q = self.q();
        q * pow(self.d0, q) / self.norm() * (pow(self.da, 3.0 - q) - pow(self.d0, 3.0 - q))
            / (3.0 - q)
    }
    fn passing(&self, d: f64) -> f64 {
        if d <= 0.0 {
            0.0
        } else {
            pow(d / self.da, self.n_f).min(1.0)
        }
    }
}

/// A tabulated sieve curve (§1.3, general sieve curve): sieve sizes `D_k` (mm) with the volume
/// fractions passing `P_k`, linearly interpolated, simulated on `[d0, da]`.
///
/// The table is cut to `[d0, da]` (end values interpolated), and within interval `k` the number
/// density is `f(d) = κ_k / d³`, `κ_k = κ ΔP_k/ΔD_k`,
/// `κ = 2 / Σ_k (ΔP_k/ΔD_k)(1/D_k² − 1/D_{k+1}²)`, so the volume density is piecewise constant.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SieveCurve {
    /// Full table: sizes (mm) and fractions passing.
    table_d: Vec<f64>,
    table_p: Vec<f64>,
    /// Table cut to `[d0, da]`.
    d: Vec<f64>,
    /// `κ_k` per interval of the cut table.
    kappa: Vec<f64>,
    /// Number cdf at the start of each interval (len = intervals + 1).
    cdf_at: Vec<f64>,
}

impl SieveCurve {
    /// Builds the curve from a sieve table (`sizes` strictly increasing, mm; `passing`
    /// non-decreasing fractions in `[0, 1]`) simulated on `[d0, da]`, which must lie inside the
    /// table's range and carry a positive simulated fraction.
    pub fn new(sizes: &[f64], passing: &[f64], d0: f64, da: f64) -> Result<Self> {
        if sizes.len() != passing.len() || sizes.len() < 2 {
            return Err(Error::Invalid(format!(
                "sieve curve needs at least 2 (size, passing) pairs of equal length, got {} sizes and {} fractions",
                sizes.len(),
                passing.len()
            )));
        }
        for (k, (&s, &p)) in sizes.iter().zip(passing).enumerate() {
            check_positive(&format!("sieve size[{k}]"), s)?;
            if !(p.is_finite() && (0.0..=1.0).contains(&p)) {
                return Err(Error::param(
                    &format!("sieve passing[{k}]"),
                    p,
                    "must be in [0, 1]",
                ));
            }
            if k > 0 {
                if s <= sizes[k - 1] {
                    return Err(Error::param(
                        &format!("sieve size[{k}]"),
                        s,
                        "sizes must be strictly increasing",
                    ));
                }
                if p < passing[k - 1] {
                    return Err(Error::param(
                        &format!("sieve passing[{k}]"),
                        p,
                        "fractions passing must not decrease",
                    ));
                }
            }
        }
        check_positive("d0", d0)?;
        check_positive("da", da)?;
        if d0 >= da {
            return Err(Error::param(
                "d0",
                d0,
                &format!("must be smaller than da = {da}"),
            ));
        }
        let (lo, hi) = (sizes[0], sizes[sizes.len() - 1]);
        if d0 < lo || da > hi {
            return Err(Error::Invalid(format!(
                "simulated range [{d0}, {da}] mm lies outside the sieve table range [{lo}, {hi}] mm"
            )));
        }
        let interp = |x: f64| -> f64 { interp_table(sizes, passing, x) };
        // Cut table: d0, interior sizes, da.
        let mut d = vec![d0];
        let mut p = vec![interp(d0)];
        for (&s, &pp) in sizes.iter().zip(passing) {
            if s > d0 && s < da {
                d.push(s);
                p.push(pp);
            }
        }
        d.push(da);
        p.push(interp(da));
        let total = p[p.len() - 1] - p[0];
        if total <= 0.0 {
            return Err(Error::Invalid(format!(
                "sieve curve passes no volume between d0 = {d0} and da = {da} mm"
            )));
        }
        let slopes: Vec<f64> = (0..d.len() - 1)
            .map(|k| (p[k + 1] - p[k]) / (d[k + 1] - d[k]))
            .collect();
        let denom: f64 = (0..slopes.len())
            .map(|k| slopes[k] * (1.0 / (d[k] * d[k]) - 1.0 / (d[k + 1] * d[k + 1])))
            .sum();
        let kappa_total = 2.0 / denom;
        let kappa: Vec<f64> = slopes.iter().map(|s| kappa_total * s).collect();
        let mut cdf_at = vec![0.0];
        for k in 0..kappa.len() {
            let inc = 0.5 * kappa[k] * (1.0 / (d[k] * d[k]) - 1.0 / (d[k + 1] * d[k + 1]));
            cdf_at.push(cdf_at[k] + inc);
        }
        Ok(Self {
            table_d: sizes.to_vec(),
            table_p: passing.to_vec(),
            d,
            kappa,
            cdf_at,
        })
    }

    fn interval(&self, d: f64) -> usize {
        // Last k with self.d[k] <= d, limited to the interval range.
        let n = self.kappa.len();
        match self.d.partition_point(|&x| x <= d) {
            0 => 0,
            i => (i - 1).min(n - 1),
        }
    }
}

fn interp_table(x: &[f64], y: &[f64], v: f64) -> f64 {
    if v <= x[0] {
        return y[0];
    }
    if v >= x[x.len() - 1] {
        return y[y.len() - 1];
    }
    let i = x.partition_point(|&a| a <= v).max(1) - 1;
    let t = (v - x[i]) / (x[i + 1] - x[i]);
    y[i] + t * (y[i + 1] - y[i])
}

impl SizeDistribution for SieveCurve {
    fn d_min(&self) -> f64 {
        self.d[0]
    }
    fn d_max(&self) -> f64 {
        self.d[self.d.len() - 1]
    }
    fn pdf(&self, d: f64) -> f64 {
        if d < self.d_min() || d > self.d_max() {
            return 0.0;
        }
        self.kappa[self.interval(d)] / (d * d * d)
    }
    fn cdf(&self, d: f64) -> f64 {
        if d <= self.d_min() {
            return 0.0;
        }
        if d >= self.d_max() {
            return 1.0;
        }
        let k = self.interval(d);
        let dk = self.d[k];
        (self.cdf_at[k] + 0.5 * self.kappa[k] * (1.0 / (dk * dk) - 1.0 / (d * d))).min(1.0)
    }
    /// §1.3: inside interval `x`, `d = sqrt(D_x² κ_x / (κ_x − 2 (P − cdf_x) D_x²))`.
    fn quantile(&self, p: f64) -> f64 {
        let p = p.clamp(0.0, 1.0);
        let n = self.kappa.len();
        // First interval whose end cdf exceeds p and which carries particles.
        let mut x = self.cdf_at[1..].partition_point(|&c| c <= p).min(n - 1);
        while x + 1 < n && self.kappa[x] <= 0.0 {
            x += 1;
        }
        let (dx, kx) = (self.d[x], self.kappa[x]);
        if kx <= 0.0 {
            return self.d[x + 1];
        }
        let den = kx - 2.0 * (p - self.cdf_at[x]) * dx * dx;
        if den <= 0.0 {
            return self.d[x + 1];
        }
        (dx * dx * kx / den).sqrt().clamp(self.d[x], self.d[x + 1])
    }
    /// `E[d³] = Σ_k κ_k (D_{k+1} − D_k)`.
    fn mean_cube(&self) -> f64 {
        (0..self.kappa.len())
            .map(|k| self.kappa[k] * (self.d[k + 1] - self.d[k]))
            .sum()
    }
    fn passing(&self, d: f64) -> f64 {
        interp_table(&self.table_d, &self.table_p, d)
    }
}

/// A concrete mix design (§1.1). Cement and densities in kg/m³; ratios dimensionless.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MixDesign {
    /// Cement content c, kg/m³.
    pub cement: f64,
    /// Water/cement ratio w/c (by mass).
    pub water_cement: f64,
    /// Entrapped-air volume fraction v_air.
    pub air: f64,
    /// Cement density ρ_c, kg/m³ (default 3150).
    pub rho_cement: f64,
    /// Water density ρ_w, kg/m³ (default 1000).
    pub rho_water: f64,
}

impl MixDesign {
    /// Default cement density ρ_c = 3150 kg/m³ (the Chrono Workbench default, §1.1).
    pub const RHO_CEMENT: f64 = 3150.0;
    /// Default water density ρ_w = 1000 kg/m³.
    pub const RHO_WATER: f64 = 1000.0;

    /// A mix with cement content `cement` (kg/m³), water/cement ratio `water_cement` and air
    /// fraction `air`, with the default densities. Validated (including `v_a > 0`).
    pub fn new(cement: f64, water_cement: f64, air: f64) -> Result<Self> {
        let mix = Self {
            cement,
            water_cement,
            air,
            rho_cement: Self::RHO_CEMENT,
            rho_water: Self::RHO_WATER,
        };
        mix.aggregate_volume_fraction()?;
        Ok(mix)
    }

    /// Checks the fields: cement > 0, w/c ≥ 0, 0 ≤ air < 1, densities > 0.
    pub fn validate(&self) -> Result<()> {
        check_positive("cement", self.cement)?;
        if !(self.water_cement.is_finite() && self.water_cement >= 0.0) {
            return Err(Error::param(
                "w/c",
                self.water_cement,
                "must be finite and >= 0",
            ));
        }
        if !(self.air.is_finite() && self.air >= 0.0 && self.air < 1.0) {
            return Err(Error::param("air", self.air, "must be in [0, 1)"));
        }
        check_positive("rho_cement", self.rho_cement)?;
        check_positive("rho_water", self.rho_water)?;
        Ok(())
    }

    /// Aggregate volume fraction (sand included), §1.1:
    /// `v_a = 1 − c/ρ_c − (w/c)·c/ρ_w − v_air`. Rejects a mix with `v_a ≤ 0`.
    pub fn aggregate_volume_fraction(&self) -> Result<f64> {
        self.validate()?;
        let v_a = 1.0
            - self.cement / self.rho_cement
            - self.water_cement * self.cement / self.rho_water
            - self.air;
        if v_a <= 0.0 {
            return Err(Error::param(
                "aggregate volume fraction",
                v_a,
                "the mix leaves no room for aggregate (1 - c/rho_c - (w/c) c/rho_w - air must be > 0)",
            ));
        }
        Ok(v_a)
    }
}

/// Simulated aggregate volume `V_a0 = [F(da) − F(d0)] · v_a · V` (§1.2), mm³, for an
/// aggregate volume fraction `v_a` and a specimen volume `volume` (mm³).
pub fn simulated_aggregate_volume(dist: &dyn SizeDistribution, v_a: f64, volume: f64) -> f64 {
    dist.simulated_fraction() * v_a * volume
}

/// Largest particle list [`sample`] accepts (expected count), to refuse runaway requests.
pub const MAX_SAMPLED_PARTICLES: f64 = 2.0e8;

/// Draws diameters (mm) by inverse CDF with the stopping rule of §1.3: draw while
/// `Σ π d³/6 < target_volume`, then drop from the end while the sum exceeds it; the result is
/// sorted in descending order and its volume is just below `target_volume` (mm³).
pub fn sample<R: Rng + ?Sized>(
    dist: &dyn SizeDistribution,
    target_volume: f64,
    rng: &mut R,
) -> Result<Vec<f64>> {
    if !(target_volume.is_finite() && target_volume >= 0.0) {
        return Err(Error::param(
            "target volume",
            target_volume,
            "must be finite and >= 0",
        ));
    }
    let expected = dist.expected_count(target_volume);
    if expected.is_nan() || expected > MAX_SAMPLED_PARTICLES {
        return Err(Error::param(
            "d0",
            dist.d_min(),
            &format!(
                "the aggregate volume {target_volume:.4e} mm³ of particles from d0 to da = {} mm \
                 would need about {expected:.3e} particles (limit {MAX_SAMPLED_PARTICLES:e}): \
                 use a larger d0 or a smaller specimen (sizes in mm)",
                dist.d_max()
            ),
        ));
    }
    let sphere = |d: f64| std::f64::consts::PI * d * d * d / 6.0;
    let mut out = Vec::with_capacity((expected * 1.01) as usize + 8);
    let mut total = 0.0;
    while total < target_volume {
        let d = dist.quantile(unit_f64(rng));
        total += sphere(d);
        out.push(d);
    }
    while total > target_volume {
        match out.pop() {
            Some(d) => total -= sphere(d),
            None => break,
        }
    }
    out.sort_by(|a, b| b.total_cmp(a));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::ChaCha8Rng;
    use rand::SeedableRng;

    #[test]
    fn quantile_check_values_of_1_3() {
        let f = Fuller::new(4.0, 8.0, 0.5).unwrap();
        assert!((f.quantile(0.25) - 4.3862).abs() < 5e-5);
        assert!((f.quantile(0.5) - 4.9453).abs() < 5e-5);
        assert!((f.quantile(0.75) - 5.8745).abs() < 5e-5);
        assert_eq!(f.quantile(0.0), 4.0);
        assert!((f.quantile(1.0) - 8.0).abs() < 1e-12);
    }

    #[test]
    fn mix_example_of_1_1() {
        let mix = MixDesign::new(300.0, 0.5, 0.03).unwrap();
        let v_a = mix.aggregate_volume_fraction().unwrap();
        assert!((v_a - 0.72476).abs() < 5e-6, "{v_a}");
    }

    #[test]
    fn count_example_of_1_3() {
        let f = Fuller::new(4.0, 8.0, 0.5).unwrap();
        assert!((f.mean_cube() - 161.01).abs() < 5e-3, "{}", f.mean_cube());
        let v_a0 = simulated_aggregate_volume(&f, 0.72476, 1.0e6);
        assert!((v_a0 - 212_278.0).abs() < 1.0, "{v_a0}");
        let n = f.expected_count(v_a0);
        assert!((n - 2518.0).abs() < 1.0, "{n}");
    }

    #[test]
    fn fuller_pdf_integrates_to_cdf() {
        let f = Fuller::new(2.0, 10.0, 1.3).unwrap();
        // Simpson on [d0, 5].
        let (a, b, n) = (2.0, 5.0, 2000);
        let h = (b - a) / n as f64;
        let mut s = f.pdf(a) + f.pdf(b);
        for i in 1..n {
            s += f.pdf(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        assert!((s * h / 3.0 - f.cdf(b)).abs() < 1e-9);
        for p in [0.1, 0.37, 0.9] {
            assert!((f.cdf(f.quantile(p)) - p).abs() < 1e-12);
        }
    }

    #[test]
    fn fuller_validation() {
        assert!(Fuller::new(6.0, 6.0, 0.5).is_err());
        assert!(Fuller::new(7.0, 6.0, 0.5).is_err());
        assert!(Fuller::new(-1.0, 6.0, 0.5).is_err());
        assert!(Fuller::new(3.0, 6.0, 0.0).is_err());
        assert!(Fuller::new(3.0, 6.0, 3.0).is_err());
        assert!(Fuller::new(3.0, 6.0, f64::NAN).is_err());
    }

    #[test]
    fn sieve_curve_reproduces_a_fuller_table_closely() {
        // A sieve table tabulating F(d) = (d/16)^0.5 on a fine grid behaves like Fuller.
        let sizes: Vec<f64> = (0..=60).map(|i| 1.0 + 0.25 * i as f64).collect();
        let passing: Vec<f64> = sizes.iter().map(|d| (d / 16.0f64).sqrt()).collect();
        let s = SieveCurve::new(&sizes, &passing, 4.0, 16.0).unwrap();
        let f = Fuller::new(4.0, 16.0, 0.5).unwrap();
        assert!((s.simulated_fraction() - f.simulated_fraction()).abs() < 1e-12);
        assert!((s.mean_cube() / f.mean_cube() - 1.0).abs() < 2e-3);
        for p in [0.0, 0.2, 0.5, 0.8, 0.999] {
            let (a, b) = (s.quantile(p), f.quantile(p));
            assert!((a - b).abs() < 0.02 * b, "p = {p}: {a} vs {b}");
            assert!((s.cdf(a) - p).abs() < 1e-12);
        }
        assert_eq!(s.cdf(16.0), 1.0);
        assert_eq!(s.quantile(0.0), 4.0);
    }

    #[test]
    fn sieve_curve_linear_volume_single_interval() {
        // One interval: f = κ/d³ with κ = 2 / (1/a² − 1/b²), cdf closed form.
        let s = SieveCurve::new(&[2.0, 4.0], &[0.0, 1.0], 2.0, 4.0).unwrap();
        let kappa = 2.0 / (0.25 - 1.0 / 16.0);
        assert!((s.pdf(3.0) - kappa / 27.0).abs() < 1e-12);
        assert!((s.cdf(3.0) - 0.5 * kappa * (0.25 - 1.0 / 9.0)).abs() < 1e-12);
        assert!((s.mean_cube() - kappa * 2.0).abs() < 1e-12);
    }

    #[test]
    fn sieve_validation() {
        assert!(SieveCurve::new(&[1.0], &[0.5], 1.0, 2.0).is_err());
        assert!(SieveCurve::new(&[1.0, 1.0], &[0.0, 1.0], 1.0, 1.0).is_err());
        assert!(SieveCurve::new(&[1.0, 2.0], &[0.6, 0.5], 1.0, 2.0).is_err());
        assert!(SieveCurve::new(&[1.0, 2.0], &[0.0, 1.0], 0.5, 2.0).is_err());
        assert!(SieveCurve::new(&[1.0, 2.0, 3.0], &[0.0, 0.0, 1.0], 1.0, 2.0).is_err());
    }

    #[test]
    fn mix_validation() {
        assert!(MixDesign::new(2000.0, 0.6, 0.03).is_err()); // v_a < 0
        assert!(MixDesign::new(-1.0, 0.4, 0.03).is_err());
        assert!(MixDesign::new(300.0, 0.4, 1.2).is_err());
    }

    #[test]
    fn sample_stopping_rule_and_order() {
        let f = Fuller::new(4.0, 8.0, 0.5).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let target = 50_000.0;
        let d = sample(&f, target, &mut rng).unwrap();
        let v: f64 = d
            .iter()
            .map(|d| std::f64::consts::PI * d * d * d / 6.0)
            .sum();
        assert!(v <= target && v > target - std::f64::consts::PI * 512.0 / 6.0);
        assert!(d.windows(2).all(|w| w[0] >= w[1]));
        assert!(d.iter().all(|&x| (4.0..=8.0).contains(&x)));
        assert!(sample(&f, -1.0, &mut rng).is_err());
        assert!(sample(&f, 0.0, &mut rng).unwrap().is_empty());
    }
}
