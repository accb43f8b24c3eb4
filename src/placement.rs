//! Random sequential addition of particles, largest first (formulation §2).
//!
//! * §2.1: particles are placed in descending size order; each candidate centre is uniform in
//!   the specimen's bounding box (shrunk by the particle radius) and must pass the tests below.
//! * §2.2: particles keep a surface-to-surface gap `δ = gap_coefficient · d0` (default 0.2·d0):
//!   `|x − x_j| ≥ d/2 + d_j/2 + δ`.
//! * §2.3: surface nodes act as spheres of diameter `1.1·d0`: `|x − s| ≥ d/2 + 0.55·d0`; the
//!   whole sphere must be inside the specimen: `clearance(x) ≥ d/2`.
//! * §2.4: at most `max_attempts` candidates per particle; then an [`Error::Placement`] (or, with
//!   `skip_on_failure`, the particle is dropped and the deficit reported).
//!
//! Neighbours are found on a uniform grid whose cell is the largest interaction reach, so each
//! trial looks at the 27 cells around the candidate (O(1) per trial). The grid is dense over the
//! bounding box, or hashed into a table sized by the number of nodes when the box is much
//! larger than that.
//!
//! [`generate`] composes psd → domain → placement with one `ChaCha8Rng` seeded from the seed, in
//! this order: diameters (§1.3), surface nodes (§2.5), particle positions.
//!
//! ```
//! use ldpm::domain::Prism;
//! use ldpm::placement::{generate, PlacementOptions};
//! use ldpm::psd::{Fuller, MixDesign};
//!
//! let prism = Prism::new(50.0, 50.0, 50.0)?; // mm
//! let fuller = Fuller::new(4.0, 8.0, 0.5)?; // d0, da (mm), n_F
//! let mix = MixDesign::new(375.0, 0.4, 0.03)?; // cement kg/m³, w/c, air
//! let (nodes, report) = generate(&prism, &fuller, &mix, &PlacementOptions::default(), 7)?;
//! assert_eq!(nodes.n_surface, report.surface_nodes);
//! assert!(report.min_gap.unwrap() >= 0.2 * 4.0);
//! # Ok::<(), ldpm::Error>(())
//! ```

use crate::domain::surface::NEIGHBOURS;
use crate::domain::{default_surface_spacing, Domain};
use crate::error::{check_positive, Error, Result};
use crate::math::Vec3;
use crate::nodes::NodeSet;
use crate::psd::{sample, simulated_aggregate_volume, unit_f64, MixDesign, SizeDistribution};
use rand::rngs::ChaCha8Rng;
use rand::SeedableRng;

/// Fictitious diameter of surface nodes in units of d0 (§2.3).
pub const SURFACE_NODE_DIAMETER: f64 = 1.1;

/// Options of the placement (§2.2–2.5). `Default` gives the reference values.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct PlacementOptions {
    /// Minimum surface-to-surface gap between particles in units of d0 (default 0.2, §2.2).
    pub gap_coefficient: f64,
    /// Surface-node spacing h, mm; `None` gives [`default_surface_spacing`] = 1.5·d0 (§2.5).
    pub surface_spacing: Option<f64>,
    /// Candidate positions tried per particle before giving up (default 100 000, §2.4).
    pub max_attempts: usize,
    /// On exhausting the attempts, skip the particle and report the deficit instead of failing.
    pub skip_on_failure: bool,
    /// After the tetrahedralization, move the surface nodes of curved faces along the surface
    /// normal so that the tets fill exactly the specimen's volume (docs/meshing.md, "Volume";
    /// default `false`: surface nodes on the surface, as the reference preprocessors place
    /// them, formulation §2.5, and chords that cut curved faces by their sagitta).
    pub conform_volume: bool,
}

impl Default for PlacementOptions {
    fn default() -> Self {
        Self {
            gap_coefficient: 0.2,
            surface_spacing: None,
            max_attempts: 100_000,
            skip_on_failure: false,
            conform_volume: false,
        }
    }
}

impl PlacementOptions {
    /// Checks the fields.
    pub fn validate(&self) -> Result<()> {
        if !(self.gap_coefficient.is_finite() && self.gap_coefficient >= 0.0) {
            return Err(Error::param(
                "gap coefficient",
                self.gap_coefficient,
                "must be finite and >= 0",
            ));
        }
        if let Some(h) = self.surface_spacing {
            check_positive("surface spacing", h)?;
        }
        if self.max_attempts == 0 {
            return Err(Error::param("max attempts", 0, "must be >= 1"));
        }
        Ok(())
    }
}

/// What [`generate`] produced, for summaries (volumes in mm³, lengths in mm).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GenerationReport {
    /// Particles placed.
    pub particles: usize,
    /// Surface nodes.
    pub surface_nodes: usize,
    /// Specimen volume V, mm³.
    pub specimen_volume: f64,
    /// Aggregate volume fraction v_a of the mix (§1.1).
    pub aggregate_volume_fraction: f64,
    /// Simulated aggregate volume V_a0 (§1.2), mm³.
    pub target_aggregate_volume: f64,
    /// Volume of the placed particles, mm³.
    pub placed_aggregate_volume: f64,
    /// Smallest surface-to-surface distance between two particles, mm (`None` with < 2).
    pub min_gap: Option<f64>,
    /// Particles skipped (only with `skip_on_failure`).
    pub skipped: usize,
    /// Volume of the skipped particles, mm³.
    pub skipped_volume: f64,
    /// Surface-node spacing used, mm.
    pub surface_spacing: f64,
    /// Gap δ used, mm.
    pub gap: f64,
    /// Candidate positions tried in total.
    pub attempts: u64,
    /// Non-fatal notes on the specimen, for the user (e.g. [`resolution_warning`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// Fewer particles of size d0 than this across the smallest dimension of a specimen draw a
/// [`resolution_warning`].
pub const MIN_PARTICLES_ACROSS: f64 = 5.0;

/// `"LX × LY × LZ"` of a bounding box, mm.
fn extent_text(lo: &Vec3, hi: &Vec3) -> String {
    let e = hi - lo;
    format!("{} × {} × {}", e.x, e.y, e.z)
}

/// A warning when a specimen of bounding box `lo..hi` (mm) holds fewer than
/// [`MIN_PARTICLES_ACROSS`] particles of the minimum size `d0` (mm) across its smallest
/// dimension: the lattice is then too coarse for the specimen's response to mean much.
pub fn resolution_warning(lo: &Vec3, hi: &Vec3, d0: f64) -> Option<String> {
    let e = hi - lo;
    let smallest = e.x.min(e.y).min(e.z);
    let across = smallest / d0;
    (across < MIN_PARTICLES_ACROSS).then(|| {
        format!(
            "the specimen ({} mm) holds only {across:.1} particles of d0 = {d0} mm across its \
             smallest dimension ({smallest} mm; fewer than {MIN_PARTICLES_ACROSS}): its response \
             is that of a few particles, not of the concrete (sizes are in mm; use a larger \
             specimen or a smaller d0)",
            extent_text(lo, hi)
        )
    })
}

/// The error for a specimen that holds no particle: names its bounding box, d0 and da (mm).
fn no_particle(domain: &dyn Domain, d0: f64, da: f64, why: &str) -> Error {
    let (lo, hi) = domain.aabb();
    Error::param(
        "d0",
        d0,
        &format!(
            "the {} specimen ({} mm) holds no particle of this mix (d0 = {d0} mm, \
             da = {da} mm): {why}; sizes are in mm (a 0.1 m edge is 100 mm), and a specimen \
             should be at least {MIN_PARTICLES_ACROSS}·d0 = {} mm across",
            domain.name(),
            extent_text(&lo, &hi),
            MIN_PARTICLES_ACROSS * d0
        ),
    )
}

/// Particles placed by [`place`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Placement {
    /// Centres of the placed particles, mm, in the order of the input (skipped ones left out).
    pub positions: Vec<Vec3>,
    /// Their diameters, mm.
    pub diameters: Vec<f64>,
    /// Number of particles skipped.
    pub skipped: usize,
    /// Volume of the skipped particles, mm³.
    pub skipped_volume: f64,
    /// Candidate positions tried in total.
    pub attempts: u64,
}

/// A uniform grid of spheres with an interaction reach per entry.
struct Grid {
    lo: Vec3,
    inv: f64,
    dims: [i64; 3],
    mask: Option<usize>,
    /// Per cell: `[x, y, z, reach]` of its entries.
    cells: Vec<Vec<[f64; 4]>>,
}

impl Grid {
    fn new(lo: Vec3, hi: Vec3, cell: f64, expected: usize) -> Self {
        let ext = hi - lo;
        let dims = [0, 1, 2].map(|k| ((ext[k] / cell).floor() as i64 + 1).max(1));
        let total = dims.iter().map(|&d| d as f64).product::<f64>();
        let table = (4 * expected.max(1)).next_power_of_two().max(1 << 16);
        let (n, mask) = if total <= table as f64 {
            (total as usize, None)
        } else {
            (table, Some(table - 1))
        };
        Self {
            lo,
            inv: 1.0 / cell,
            dims,
            mask,
            cells: vec![Vec::new(); n],
        }
    }

    #[inline]
    fn coords(&self, p: &Vec3) -> [i64; 3] {
        // Truncation equals floor for the non-negative offsets; negative ones clamp to 0 anyway
        // (and `floor` is a libm call on baseline x86-64).
        let c = |v: f64, lo: f64, n: i64| (((v - lo) * self.inv) as i64).clamp(0, n - 1);
        [
            c(p.x, self.lo.x, self.dims[0]),
            c(p.y, self.lo.y, self.dims[1]),
            c(p.z, self.lo.z, self.dims[2]),
        ]
    }

    fn index(&self, c: [i64; 3]) -> usize {
        match self.mask {
            None => ((c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]) as usize,
            Some(m) => {
                let h = (c[0] as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
                    ^ (c[1] as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
                    ^ (c[2] as u64).wrapping_mul(0x1656_67B1_9E37_79F9);
                ((h ^ (h >> 29)) as usize) & m
            }
        }
    }

    fn insert(&mut self, p: Vec3, reach: f64) {
        let i = self.index(self.coords(&p));
        self.cells[i].push([p.x, p.y, p.z, reach]);
    }

    /// True when some entry j has `|p − x_j| < r + reach_j`. The candidate's own cell is
    /// searched first, then face, edge and corner neighbours (most trials are rejections).
    fn blocked(&self, p: &Vec3, r: f64) -> bool {
        let c = self.coords(p);
        for o in &NEIGHBOURS {
            let (x, y, z) = (c[0] + o[0], c[1] + o[1], c[2] + o[2]);
            if x < 0
                || y < 0
                || z < 0
                || x >= self.dims[0]
                || y >= self.dims[1]
                || z >= self.dims[2]
            {
                continue;
            }
            for q in &self.cells[self.index([x, y, z])] {
                let lim = r + q[3];
                let (dx, dy, dz) = (q[0] - p.x, q[1] - p.y, q[2] - p.z);
                if dx * dx + dy * dy + dz * dz < lim * lim {
                    return true;
                }
            }
        }
        false
    }
}

/// Places `diameters` (mm, placed in the given order; pass them sorted descending) in `domain`
/// around fixed `surface_nodes` (§2.1–2.4), with nominal minimum size `d0` (mm).
pub fn place(
    domain: &dyn Domain,
    diameters: &[f64],
    surface_nodes: &[Vec3],
    d0: f64,
    options: &PlacementOptions,
    rng: &mut ChaCha8Rng,
) -> Result<Placement> {
    options.validate()?;
    check_positive("d0", d0)?;
    if let Some((i, d)) = diameters
        .iter()
        .enumerate()
        .find(|(_, d)| !(d.is_finite() && **d > 0.0))
    {
        return Err(Error::param(
            &format!("diameter[{i}]"),
            d,
            "must be finite and > 0",
        ));
    }
    let delta = options.gap_coefficient * d0;
    let s_reach = 0.5 * SURFACE_NODE_DIAMETER * d0;
    let d_max = diameters.iter().copied().fold(0.0, f64::max);
    let cell = (d_max + delta).max(0.5 * d_max + s_reach).max(1e-9);
    let (lo, hi) = domain.aabb();
    let mut grid = Grid::new(lo, hi, cell, diameters.len() + surface_nodes.len());
    for s in surface_nodes {
        grid.insert(*s, s_reach);
    }
    let volume = domain.volume();
    let sphere = |d: f64| std::f64::consts::PI * d * d * d / 6.0;
    let target: f64 = diameters.iter().map(|&d| sphere(d)).sum();
    let mut out = Placement {
        positions: Vec::with_capacity(diameters.len()),
        diameters: Vec::with_capacity(diameters.len()),
        ..Default::default()
    };
    let mut placed_volume = 0.0;
    for (i, &d) in diameters.iter().enumerate() {
        let r = 0.5 * d;
        let (a, b) = (lo.add_scalar(r), hi.add_scalar(-r));
        let fits = (0..3).all(|k| a[k] <= b[k]);
        let mut accepted = None;
        let mut tries = 0usize;
        if fits {
            while tries < options.max_attempts {
                tries += 1;
                let p = Vec3::new(
                    a.x + (b.x - a.x) * unit_f64(rng),
                    a.y + (b.y - a.y) * unit_f64(rng),
                    a.z + (b.z - a.z) * unit_f64(rng),
                );
                if grid.blocked(&p, r) || domain.clearance(&p) < r {
                    continue;
                }
                accepted = Some(p);
                break;
            }
        }
        out.attempts += tries as u64;
        match accepted {
            Some(p) => {
                grid.insert(p, r + delta);
                out.positions.push(p);
                out.diameters.push(d);
                placed_volume += sphere(d);
            }
            None if options.skip_on_failure => {
                out.skipped += 1;
                out.skipped_volume += sphere(d);
            }
            None => {
                return Err(Error::Placement {
                    placed: out.positions.len(),
                    requested: diameters.len(),
                    placed_fraction: placed_volume / volume,
                    target_fraction: target / volume,
                    attempts: tries,
                    failed_index: i,
                    failed_diameter: d,
                })
            }
        }
    }
    Ok(out)
}

/// Smallest surface-to-surface distance `|x_i − x_j| − d_i/2 − d_j/2` over all pairs (mm), or
/// `None` with fewer than two spheres.
pub fn min_gap(positions: &[Vec3], diameters: &[f64]) -> Option<f64> {
    let n = positions.len().min(diameters.len());
    if n < 2 {
        return None;
    }
    let d_max = diameters[..n].iter().copied().fold(0.0, f64::max);
    let (lo, hi) = crate::math::bounding_box(&positions[..n]);
    let cell = (1.5 * d_max).max(1e-9);
    let mut grid = Grid::new(lo, hi, cell, n);
    let mut best = f64::INFINITY;
    for i in 0..n {
        let p = positions[i];
        let c = grid.coords(&p);
        for z in (c[2] - 1).max(0)..=(c[2] + 1).min(grid.dims[2] - 1) {
            for y in (c[1] - 1).max(0)..=(c[1] + 1).min(grid.dims[1] - 1) {
                for x in (c[0] - 1).max(0)..=(c[0] + 1).min(grid.dims[0] - 1) {
                    for q in &grid.cells[grid.index([x, y, z])] {
                        // Hashed cells may hold far entries: the distance decides.
                        let d = Vec3::new(q[0], q[1], q[2]) - p;
                        best = best.min(d.norm() - 0.5 * diameters[i] - q[3]);
                    }
                }
            }
        }
        grid.insert(p, 0.5 * diameters[i]);
    }
    // Pairs outside the 27 cells are farther apart than `cell`, so their gap is at least
    // cell − d_max; below that the neighbour search is exact.
    if best > cell - d_max {
        for i in 0..n {
            for j in i + 1..n {
                let g = (positions[j] - positions[i]).norm() - 0.5 * (diameters[i] + diameters[j]);
                best = best.min(g);
            }
        }
    }
    Some(best)
}

/// Generates the particles of a specimen: v_a from the mix (§1.1), V_a0 (§1.2), diameters by
/// the §1.3 stopping rule, surface nodes (§2.5) and placement (§2.1–2.4), all from one
/// `ChaCha8Rng` seeded with `seed`. The [`NodeSet`] lists the surface nodes first (diameter 0),
/// then the particles by decreasing diameter; its `d0` is the distribution's `d_min`.
pub fn generate(
    domain: &dyn Domain,
    dist: &dyn SizeDistribution,
    mix: &MixDesign,
    options: &PlacementOptions,
    seed: u64,
) -> Result<(NodeSet, GenerationReport)> {
    options.validate()?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let d0 = dist.d_min();
    let (lo, hi) = domain.aabb();
    let e = hi - lo;
    let smallest = e.x.min(e.y).min(e.z);
    if smallest.is_nan() || smallest <= d0 {
        return Err(no_particle(
            domain,
            d0,
            dist.d_max(),
            &format!("its smallest dimension, {smallest} mm, is not larger than d0"),
        ));
    }
    let v_a = mix.aggregate_volume_fraction()?;
    let volume = domain.volume();
    let v_a0 = simulated_aggregate_volume(dist, v_a, volume);
    let diameters = sample(dist, v_a0, &mut rng)?;
    if diameters.is_empty() {
        return Err(no_particle(
            domain,
            d0,
            dist.d_max(),
            &format!("its simulated aggregate volume, {v_a0:.4} mm³, is less than one particle"),
        ));
    }
    let h = options
        .surface_spacing
        .unwrap_or_else(|| default_surface_spacing(d0));
    let surface = domain.surface_nodes(h, &mut rng)?;
    let placed = place(domain, &diameters, &surface, d0, options, &mut rng)?;
    if placed.positions.is_empty() {
        return Err(no_particle(
            domain,
            d0,
            dist.d_max(),
            &format!(
                "none of its {} particles fits between the surface nodes",
                diameters.len()
            ),
        ));
    }
    let sphere = |d: f64| std::f64::consts::PI * d * d * d / 6.0;
    let placed_volume: f64 = placed.diameters.iter().map(|&d| sphere(d)).sum();
    let report = GenerationReport {
        particles: placed.positions.len(),
        surface_nodes: surface.len(),
        specimen_volume: volume,
        aggregate_volume_fraction: v_a,
        target_aggregate_volume: v_a0,
        placed_aggregate_volume: placed_volume,
        min_gap: min_gap(&placed.positions, &placed.diameters),
        skipped: placed.skipped,
        skipped_volume: placed.skipped_volume,
        surface_spacing: h,
        gap: options.gap_coefficient * d0,
        attempts: placed.attempts,
        warnings: resolution_warning(&lo, &hi, d0).into_iter().collect(),
    };
    let n_surface = surface.len();
    let mut positions = surface;
    positions.extend_from_slice(&placed.positions);
    let mut diameters = vec![0.0; n_surface];
    diameters.extend_from_slice(&placed.diameters);
    Ok((
        NodeSet {
            positions,
            diameters,
            n_surface,
            d0,
        },
        report,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::Prism;
    use crate::psd::Fuller;

    #[test]
    fn min_gap_of_two_spheres() {
        let p = [Vec3::zeros(), Vec3::new(3.0, 4.0, 0.0)];
        assert!((min_gap(&p, &[2.0, 4.0]).unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(min_gap(&p[..1], &[2.0]), None);
    }

    #[test]
    fn small_prism_generates() {
        let dom = Prism::new(30.0, 30.0, 30.0).unwrap();
        let f = Fuller::new(3.0, 6.0, 0.5).unwrap();
        let mix = MixDesign::new(375.0, 0.4, 0.03).unwrap();
        let (nodes, rep) = generate(&dom, &f, &mix, &PlacementOptions::default(), 1).unwrap();
        assert_eq!(nodes.n_surface, rep.surface_nodes);
        assert_eq!(nodes.n_particles(), rep.particles);
        assert!(rep.min_gap.unwrap() >= 0.2 * 3.0 - 1e-12);
        assert!(rep.placed_aggregate_volume <= rep.target_aggregate_volume);
    }
}
