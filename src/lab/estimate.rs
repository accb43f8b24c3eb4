//! Cost estimates before the cost is spent (issue 14, item 4): particles, surface nodes, tets,
//! facets and memory of a generation, and the steps and wall time of an explicit run, from the
//! specimen and the mix alone (no generation), so that `ldpm generate` and `ldpm run` can print
//! them and refuse a job that cannot fit in memory before starting it.
//!
//! These are **estimates**: counts within a factor of about 1.2 of the generated ones on the
//! specimens measured (see the unit tests), the memory within the spread of the measured bytes
//! per facet, and the wall time at a rate measured on one machine.
//!
//! How each number is obtained:
//! * particles: the expected count of the size distribution, `N = V_a0 / (π E[d³]/6)` with
//!   `V_a0 = [F(da) − F(d0)] v_a V` (formulation §1.2–1.3, [`SizeDistribution::expected_count`]);
//! * surface nodes: `2 A / (√3 h²)` for a surface of area `A` (mm²) meshed at spacing `h` (mm)
//!   (formulation §2.5, the vertex count of a triangulation with edge `h`), times
//!   [`SURFACE_NODE_FACTOR`] measured on our surface-node generator;
//! * tets: [`TETS_PER_PARTICLE`] × particles + [`TETS_PER_SURFACE_NODE`] × surface nodes
//!   (measured; 6.3–6.7 per node is the figure of random points in 3D, surface nodes with
//!   neighbours on one side only have fewer), facets: 12 per tet;
//! * memory: [`GENERATE_BYTES_PER_FACET`] or [`RUN_BYTES_PER_FACET`] × facets (peak resident
//!   memory measured per facet) plus [`BASE_BYTES`]. For scale, the data alone: a
//!   [`crate::geometry::Facet`] is 248 bytes, the model's kinematics, info, centroid and two law
//!   states per facet about 500 more; the explicit solver's state is per node (a few hundred
//!   bytes per node, about 30 per facet);
//! * time step: `Δt ≈` [`TIME_STEP_COEFFICIENT`] `· d0 · √(ρ/E)` with `E = max(E0, E_d)` (the
//!   Gershgorin bound of [`crate::solver::timestep::stable_time_step`] scales as `√(m/k)` with
//!   `m ∝ ρ d0³` and `k ∝ E d0`; the coefficient is calibrated against that bound), times
//!   `√s` for a uniform mass scaling `s`, raised to `solver.target_time_step` if that is larger;
//! * wall time: facets × steps / [`FACET_UPDATES_PER_SECOND`] (measured);
//! * VTU output: frames ([`vtu_frames`]) × bytes per frame ([`vtu_frame_bytes`]: the values
//!   each frame's two files hold per node and per facet, 8 bytes each in binary, times the
//!   measured [`ASCII_BYTES_PER_VALUE`] or [`COMPRESSED_FRACTION`]).

use super::case::{Case, SolverKind, TestKind, TimeStep};
use super::warnings::default_end_time;
use crate::domain::Shape;
use crate::error::{Error, Result};
use crate::psd::{simulated_aggregate_volume, Fuller, MixDesign, SizeDistribution};
use crate::specimen::SpecimenSpec;

/// Measured ratio of the surface nodes our generator places to the `2A/(√3 h²)` of a
/// triangulation with edge `h`: 0.90–0.95 on prisms, a cylinder and a dogbone (d0 = 3–6 mm,
/// default spacing 1.5·d0, seed 1), 1.06 on a notched prism (the notch walls are sampled
/// finer).
pub const SURFACE_NODE_FACTOR: f64 = 0.93;

/// Measured tets per particle (interior node) of our tetrahedralizations: the fit of
/// `tets = a·particles + b·surface nodes` to the prism 100×100×200 mm (d0 = 6: 1 450
/// particles, 1 323 surface nodes, 13 372 tets) and the prism 200³ mm of
/// docs/performance.md (d0 = 2, da = 4: 155 790 particles, 1 102 015 tets, with the estimated
/// ~28 600 surface nodes) gives a = 6.53, b = 2.95; it reproduces the prism 100×100×200 at
/// d0 = 3 (11 572 particles, 5 268 surface nodes: 91 130 tets, estimate 91 000), a 40×40×60
/// prism, a notched prism and a dogbone within 5 %.
pub const TETS_PER_PARTICLE: f64 = 6.5;

/// Measured tets per surface node of flat-faced specimens (see [`TETS_PER_PARTICLE`]);
/// cylinders have about twice as many ([`TETS_PER_SURFACE_NODE_CYLINDER`]).
pub const TETS_PER_SURFACE_NODE: f64 = 3.0;

/// Measured tets per surface node of a cylinder (D = 50, H = 100 mm, d0 = 4: 477 particles,
/// 581 surface nodes, 6 627 tets): the curved surface's nodes are all hull vertices.
pub const TETS_PER_SURFACE_NODE_CYLINDER: f64 = 6.0;

/// Peak resident memory of `ldpm generate` per facet, bytes: the mesostructure, the Delaunay
/// work space, the model of the benchmark stable step and the file writers. Measured:
/// `/usr/bin/time -v ldpm generate --size 100,100,200 --d0 3 --da 6` peaked at 927 MB for
/// 1 093 560 facets (848 bytes per facet; AMD EPYC, 2 cores, `lscpu` model name "AMD EPYC",
/// family 25 model 1).
pub const GENERATE_BYTES_PER_FACET: f64 = 850.0;

/// Peak resident memory of an explicit run per facet, bytes: the mesostructure, the
/// [`crate::mechanics::Model`] with its law states and the [`crate::solver::Explicit`] state.
/// Basis: the three-point-bending run at physical mass of docs/validation.md §10.0 (168 768
/// facets) peaked at 161 MB, 954 bytes per facet; rounded up.
pub const RUN_BYTES_PER_FACET: f64 = 1000.0;

/// Resident memory of the process before any specimen, bytes (code, allocator, thread pools;
/// `ldpm generate` of a 10 mm cube peaks at 9.7 MB).
pub const BASE_BYTES: f64 = 10.0e6;

/// `Δt_stable / (d0 √(ρ/E))` of the explicit solver's Gershgorin bound with the safety factor
/// 0.85, E = E0 = 60 273 MPa, ρ = 2.338e-9 t/mm³ (the `benchmark-2026` law; see the module
/// documentation). Measured on generated specimens (seed 1): 0.37 (prisms 50³ and
/// 100×100×200, d0 = 6), 0.42–0.45 (prisms 40×40×60 at d0 = 4 and 60³ at d0 = 3, a cylinder
/// and a dogbone at d0 = 4); notched prisms have smaller steps
/// ([`NOTCHED_TIME_STEP_FACTOR`]).
pub const TIME_STEP_COEFFICIENT: f64 = 0.40;

/// The stable step of a notched prism over [`TIME_STEP_COEFFICIENT`]'s: 0.59 measured
/// (160×40×40 mm, notch 2 × 10 mm, d0 = 6: c = 0.236); docs/meshing.md gives 0.5–0.64 for
/// notches down to d0/6.
pub const NOTCHED_TIME_STEP_FACTOR: f64 = 0.59;

/// Facet updates per second of an explicit run with the LDPM law (release build, 2 threads).
/// Basis (docs/performance.md, "Twelfth session"): on the 2-core AMD EPYC (Zen 3) development
/// VM, the bending benchmark's 451 920-facet mesostructure ran 2.0e7 per second on two free
/// cores and 1.7e7 while other work shared them; the 217 872-facet throughput case 2.05–2.5e7.
/// The estimate uses the shared figure rounded down, so on a free machine runs end sooner than
/// estimated (before the twelfth session's facet groups: 1.0e7).
pub const FACET_UPDATES_PER_SECOND: f64 = 1.5e7;

/// Values (8-byte reals and integers) per node of a VTU frame's node file: the position (3),
/// `diameter`, `tessellation_diameter`, `surface`, `displacement` (3), `rotation` (3), and the
/// vertex cell's connectivity and offset (2; plus one type byte).
pub const VTU_VALUES_PER_NODE: f64 = 14.0;

/// Values per facet of a VTU frame's facet file without the law's fields: the 3 vertices (9),
/// the triangle's connectivity and offset (4; plus one type byte), `area`, `projected_area`,
/// `nodes` (2), `tet`, `normal` (3) and `traction` (3).
pub const VTU_VALUES_PER_FACET: f64 = 24.0;

/// Measured bytes per value of the ASCII encoding (shortest round-trip reals and their
/// separators; small integers are shorter): the default job's frames hold 360 798 values
/// (291 nodes, 13 212 facets) in 5.3 MB, 14.7 bytes per value (the first frame, all fields
/// still zero, 11); rounded up.
pub const ASCII_BYTES_PER_VALUE: f64 = 15.0;

/// Measured size of the compressed encoding over the uncompressed binary one with a facet's
/// three own vertices (the `8 × values` of [`vtu_frame_bytes`]): 0.18–0.35 over the default
/// job's frames (the facets' shared vertices and the closed cracks of the first frames
/// compress best); rounded up to leave room for less compressible fields.
pub const COMPRESSED_FRACTION: f64 = 0.4;

/// Bytes of one VTU frame (its node file and facet file) of a model with `nodes` nodes and
/// `facets` facets whose law has `law_fields` scalar fields, in `encoding` (see the module
/// documentation).
pub fn vtu_frame_bytes(
    nodes: f64,
    facets: f64,
    law_fields: usize,
    encoding: crate::io::vtu::VtuEncoding,
) -> f64 {
    use crate::io::vtu::VtuEncoding;
    let values = VTU_VALUES_PER_NODE * nodes + (VTU_VALUES_PER_FACET + law_fields as f64) * facets;
    let binary = 8.0 * values + nodes + facets;
    match encoding {
        VtuEncoding::Ascii => ASCII_BYTES_PER_VALUE * values,
        VtuEncoding::Binary => binary,
        VtuEncoding::Compressed => COMPRESSED_FRACTION * binary,
    }
}

/// VTU frames an `ldpm run` of `case` writes (an upper estimate): with `output.vtu_every =
/// n > 0`, one every `n` of the about 1000 curve rows of the explicit compression, tension,
/// uniaxial-strain and free-vibration runs (`1000/n + 2`, the first and the last included),
/// one every `n` load steps of a quasi-static compression or tension (`end_strain /
/// increment / n + 2`, the steps of a run without increment growth); with `vtu_every = 0` the
/// final frame of an explicit compression or tension, none otherwise. The hydrostatic,
/// triaxial and bending tests write no frames.
pub fn vtu_frames(case: &Case) -> f64 {
    use SolverKind::{Explicit, QuasiStatic};
    use TestKind::*;
    let every = case.output.vtu_every;
    let n = every as f64;
    match (case.test.kind, case.solver.kind) {
        (UnconfinedCompression | DirectTension, Explicit) if every == 0 => 1.0,
        (UnconfinedCompression | DirectTension | UniaxialStrain | FreeVibration, Explicit)
        | (UniaxialStrain, QuasiStatic) => {
            if every == 0 {
                0.0
            } else {
                (1000.0 / n).floor() + 2.0
            }
        }
        (UnconfinedCompression | DirectTension, QuasiStatic) => {
            if every == 0 {
                return 0.0;
            }
            let steps = match (case.test.end_strain, case.solver.increment) {
                (Some(e), Some(i)) if e > 0.0 && i > 0.0 => (e / i).ceil(),
                _ => 100.0,
            };
            (steps / n).floor() + 2.0
        }
        // No VTU frames: the pressure and bending tests, and the kinds without a quasi-static
        // run (refused by `ldpm run`).
        (Hydrostatic | Triaxial | ThreePointBending, Explicit)
        | (FreeVibration | Hydrostatic | Triaxial | ThreePointBending, QuasiStatic) => 0.0,
    }
}

/// An estimated run longer than this (s) gets a warning line (1 h).
pub const LONG_RUN_SECONDS: f64 = 3600.0;

/// Estimated size of a generated specimen (counts are expected values, not integers).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GenerationEstimate {
    /// Specimen volume, mm³.
    pub volume: f64,
    /// Specimen surface area, mm².
    pub surface_area: f64,
    /// Particles.
    pub particles: f64,
    /// Surface nodes.
    pub surface_nodes: f64,
    /// Tetrahedra.
    pub tets: f64,
    /// Facets (12 per tet).
    pub facets: f64,
    /// Peak memory of `ldpm generate`, bytes.
    pub memory_bytes: f64,
}

impl GenerationEstimate {
    /// Nodes: particles and surface nodes.
    pub fn nodes(&self) -> f64 {
        self.particles + self.surface_nodes
    }
}

impl std::fmt::Display for GenerationEstimate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "about {} particles, {} surface nodes, {} tets, {} facets",
            count(self.particles),
            count(self.surface_nodes),
            count(self.tets),
            count(self.facets)
        )
    }
}

/// Estimates the counts and the peak memory of generating `spec` (see the module
/// documentation). Cheap: no particle is drawn (a `mesh` specimen's file is read for its
/// volume and area).
///
/// Errors: an invalid shape, size, mesh file, size distribution or mix.
pub fn estimate_generation(spec: &SpecimenSpec) -> Result<GenerationEstimate> {
    let dom = spec.shape.domain()?;
    let dist = Fuller::new(spec.d0, spec.da, spec.fuller_exponent)?;
    spec.placement.validate()?;
    let v_a = spec.mix.aggregate_volume_fraction()?;
    let volume = dom.volume();
    let area = dom.surface_area();
    let particles = dist.expected_count(simulated_aggregate_volume(&dist, v_a, volume));
    let h = spec
        .placement
        .surface_spacing
        .unwrap_or_else(|| crate::domain::default_surface_spacing(spec.d0));
    let surface_nodes = SURFACE_NODE_FACTOR * 2.0 * area / (3f64.sqrt() * h * h);
    let per_surface_node = if matches!(spec.shape, Shape::Cylinder { .. }) {
        TETS_PER_SURFACE_NODE_CYLINDER
    } else {
        TETS_PER_SURFACE_NODE
    };
    let tets = TETS_PER_PARTICLE * particles + per_surface_node * surface_nodes;
    let facets = 12.0 * tets;
    Ok(GenerationEstimate {
        volume,
        surface_area: area,
        particles,
        surface_nodes,
        tets,
        facets,
        memory_bytes: BASE_BYTES + GENERATE_BYTES_PER_FACET * facets,
    })
}

/// Counts of an imported Workbench mesostructure read from its files without parsing them
/// whole: the data rows of `<prefix>-data-particles.dat` (rows with a diameter > 0 are
/// particles, the others surface nodes) and of `<prefix>-data-tets.dat` (facets = 12 per tet).
/// `workbench` is the case's `specimen.workbench` (`dir/prefix`). The volume and surface area
/// are not known and are NaN. `None` when a file cannot be read (the import then says why).
pub fn estimate_workbench(workbench: &std::path::Path) -> Option<GenerationEstimate> {
    use std::io::BufRead as _;
    let dir = match workbench.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let prefix = workbench.file_name()?.to_str()?;
    let rows = |kind: &str, mut each: Box<dyn FnMut(&str) + '_>| -> Option<()> {
        let path = crate::io::workbench::file_path(&dir, prefix, kind);
        let file = std::fs::File::open(path).ok()?;
        for line in std::io::BufReader::new(file).lines() {
            let line = line.ok()?;
            let t = line.trim();
            if !(t.is_empty() || t.starts_with("//") || t.starts_with('#')) {
                each(t);
            }
        }
        Some(())
    };
    let (mut particles, mut surface) = (0usize, 0usize);
    rows(
        "particles",
        Box::new(|t| {
            let d: f64 = t
                .split_whitespace()
                .last()
                .and_then(|x| x.parse().ok())
                .unwrap_or(0.0);
            if d > 0.0 {
                particles += 1;
            } else {
                surface += 1;
            }
        }),
    )?;
    let mut tets = 0usize;
    rows("tets", Box::new(|_| tets += 1))?;
    let facets = 12.0 * tets as f64;
    Some(GenerationEstimate {
        volume: f64::NAN,
        surface_area: f64::NAN,
        particles: particles as f64,
        surface_nodes: surface as f64,
        tets: tets as f64,
        facets,
        memory_bytes: BASE_BYTES + GENERATE_BYTES_PER_FACET * facets,
    })
}

/// Estimated cost of an `ldpm run` case.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunEstimate {
    /// The specimen: generated ([`estimate_generation`]) or imported (counted from its
    /// Workbench files, [`estimate_workbench`]; `None` when they cannot be read).
    pub mesh: Option<GenerationEstimate>,
    /// Peak memory of the run, bytes (`None` with `mesh`).
    pub memory_bytes: Option<f64>,
    /// Explicit time step, s: the fixed `solver.time_step`, or the stable estimate (`None`
    /// for the quasi-static solver).
    pub time_step: Option<f64>,
    /// Explicit steps to the end of the test (`None` for the quasi-static solver).
    pub steps: Option<f64>,
    /// Wall time of the explicit steps at [`FACET_UPDATES_PER_SECOND`], s (`None` without
    /// `mesh` or `steps`).
    pub wall_seconds: Option<f64>,
    /// Quasi-static runs: load steps at the first increment, `end_strain / increment` (100 by
    /// default; growth after easy steps makes fewer, cuts more). `None` for explicit runs and
    /// where `test.end_strain` is not given with `solver.increment`. No wall time is
    /// estimated: the Newton iterations per step are not known beforehand.
    #[serde(default)]
    pub load_steps: Option<f64>,
    /// VTU frames the run writes ([`vtu_frames`]).
    pub vtu_frames: f64,
    /// Bytes of those frames in the case's `output.vtu_encoding` ([`vtu_frame_bytes`];
    /// `None` without `mesh`).
    pub vtu_bytes: Option<f64>,
}

impl RunEstimate {
    /// A warning line when the estimated wall time exceeds [`LONG_RUN_SECONDS`].
    pub fn long_run_warning(&self) -> Option<String> {
        let wall = self.wall_seconds?;
        (wall > LONG_RUN_SECONDS).then(|| {
            format!(
                "this run is estimated to take {} ({} steps of {:.3e} s over {} facets at \
                 {:.2e} facet updates/s): check test.end_time, solver.time_step and the \
                 material's E0 and rho",
                duration(wall),
                count(self.steps.unwrap_or(f64::NAN)),
                self.time_step.unwrap_or(f64::NAN),
                count(self.mesh.map_or(f64::NAN, |m| m.facets)),
                FACET_UPDATES_PER_SECOND
            )
        })
    }
}

impl std::fmt::Display for RunEstimate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.mesh {
            Some(m) => write!(f, "{m}")?,
            None => write!(f, "imported mesostructure")?,
        }
        if let Some(b) = self.memory_bytes {
            write!(f, ", {}", bytes(b))?;
        }
        if let (Some(dt), Some(n)) = (self.time_step, self.steps) {
            write!(f, "; {} steps of {dt:.3e} s", count(n))?;
        }
        if let Some(w) = self.wall_seconds {
            write!(f, ", about {} wall (estimate)", duration(w))?;
        }
        if let Some(n) = self.load_steps {
            write!(f, "; about {} quasi-static load steps", count(n))?;
        }
        if let (Some(b), true) = (self.vtu_bytes, self.vtu_frames > 0.0) {
            write!(f, "; {} VTU frames, {}", count(self.vtu_frames), bytes(b))?;
        }
        Ok(())
    }
}

/// Estimates an `ldpm run` case before the specimen is generated: the mesh of its specimen
/// and mix ([`estimate_generation`]), the run's memory ([`RUN_BYTES_PER_FACET`]), and for the
/// explicit solver the time step, the steps to the end of the test (the kind's default end
/// time where `test.end_time` is not given; triaxial tests add the confinement phase) and the
/// wall time. `source` is the case text (for error lines), `path` its path.
///
/// Errors: an unknown material preset or override (with its line), an invalid specimen or mix.
pub fn estimate_run(case: &Case, source: &str, path: &std::path::Path) -> Result<RunEstimate> {
    let params = case.material_params(source, path)?;
    let shape = case.specimen_shape(source, path)?;
    let notched = matches!(shape, Shape::NotchedPrism { .. });
    let mesh = match (&case.specimen.workbench, &case.mix) {
        (None, Some(mix)) => Some(estimate_generation(&SpecimenSpec {
            shape,
            d0: mix.d0,
            da: mix.da,
            fuller_exponent: mix.fuller_exponent,
            mix: MixDesign::new(mix.cement, mix.water_cement, mix.air)?,
            placement: crate::placement::PlacementOptions {
                gap_coefficient: mix.gap,
                surface_spacing: mix.surface_spacing,
                skip_on_failure: mix.skip_unplaced,
                conform_volume: mix.conform_volume,
                ..Default::default()
            },
            density: params.rho,
            normal: crate::geometry::FacetNormal::Projected,
        })?),
        (Some(wb), _) => estimate_workbench(wb),
        _ => None,
    };
    let d0 = case.mix.as_ref().map(|m| m.d0).or(case.specimen.d0);
    let explicit = match case.solver.kind {
        SolverKind::Explicit => true,
        SolverKind::QuasiStatic => false,
    };
    let time_step = match (explicit, &case.solver.time_step, d0) {
        (false, _, _) => None,
        (true, TimeStep::Fixed(dt), _) => Some(*dt),
        (true, TimeStep::Auto(_), Some(d0)) => {
            let e = params.e0 * params.e_d_ratio.max(1.0);
            let notch = if notched {
                NOTCHED_TIME_STEP_FACTOR
            } else {
                1.0
            };
            let dt = notch
                * stable_time_step_estimate(d0, params.rho, e)
                * case.solver.mass_scaling.sqrt();
            Some(case.solver.target_time_step.map_or(dt, |t| dt.max(t)))
        }
        (true, TimeStep::Auto(_), None) => None,
    };
    let t = &case.test;
    let mut end = t.end_time.unwrap_or_else(|| default_end_time(t.kind));
    match t.kind {
        TestKind::Triaxial if t.confinement.unwrap_or(0.0) > 0.0 => {
            end = end + t.confinement_time.unwrap_or(0.01) + t.hold_time.unwrap_or(0.002);
        }
        // The run's clock is scaled by √s (lab::vibration).
        TestKind::FreeVibration => end *= case.solver.mass_scaling.sqrt(),
        TestKind::UnconfinedCompression
        | TestKind::UniaxialStrain
        | TestKind::DirectTension
        | TestKind::Hydrostatic
        | TestKind::Triaxial
        | TestKind::ThreePointBending => {}
    }
    let steps = time_step.map(|dt| (end / dt).ceil());
    let wall_seconds = match (&mesh, steps) {
        (Some(m), Some(n)) => Some(m.facets * n / FACET_UPDATES_PER_SECOND),
        _ => None,
    };
    // Compression and tension step in platen strain, the other kinds in fractions of the end
    // time.
    let axial = matches!(
        t.kind,
        TestKind::UnconfinedCompression | TestKind::DirectTension
    );
    let load_steps = match (explicit, t.end_cmod, t.end_strain, case.solver.increment) {
        (true, ..) => None,
        // Bending under CMOD control: CMOD increments.
        (false, Some(end), _, i) => {
            Some(i.filter(|&i| i > 0.0).map_or(100.0, |i| (end / i).ceil()))
        }
        (false, None, _, None) => Some(100.0),
        (false, None, _, Some(i)) if !axial && i > 0.0 => Some((1.0 / i).ceil()),
        (false, None, Some(e), Some(i)) if i > 0.0 => Some((e / i).ceil()),
        _ => None,
    };
    let vtu_frames = vtu_frames(case);
    let law_fields = <crate::law::Ldpm2011 as crate::law::FacetLaw>::fields().len();
    let vtu_bytes = mesh.as_ref().map(|m| {
        vtu_frames * vtu_frame_bytes(m.nodes(), m.facets, law_fields, case.output.vtu_encoding)
    });
    Ok(RunEstimate {
        memory_bytes: mesh
            .as_ref()
            .map(|m| BASE_BYTES + RUN_BYTES_PER_FACET * m.facets),
        mesh,
        time_step,
        steps,
        wall_seconds,
        load_steps,
        vtu_frames,
        vtu_bytes,
    })
}

/// Estimated stable explicit step (s, with the safety factor 0.85) of a mesostructure of
/// minimum particle size `d0` (mm), density `rho` (t/mm³) and normal modulus `e` (MPa):
/// [`TIME_STEP_COEFFICIENT`] `· d0 · √(rho/e)`.
pub fn stable_time_step_estimate(d0: f64, rho: f64, e: f64) -> f64 {
    TIME_STEP_COEFFICIENT * d0 * (rho / e).sqrt()
}

/// Available memory of the machine, bytes: `MemAvailable` of `/proc/meminfo` on Linux; `None`
/// elsewhere or when it cannot be read.
pub fn available_memory() -> Option<f64> {
    if !cfg!(target_os = "linux") {
        return None;
    }
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    mem_available(&text)
}

/// `MemAvailable` (bytes) of the text of `/proc/meminfo` (`MemAvailable:  24121300 kB`).
pub fn mem_available(meminfo: &str) -> Option<f64> {
    let line = meminfo.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let mut it = line["MemAvailable:".len()..].split_whitespace();
    let v: f64 = it.next()?.parse().ok()?;
    match it.next() {
        Some("kB") => Some(v * 1024.0),
        None => Some(v),
        Some(_) => None,
    }
}

/// Refuses a job whose estimated memory `need` (bytes) exceeds the `available` memory
/// (bytes; `None`: unknown, no check). `what` names the job in the message, which gives both
/// numbers and `hint` (what to change, e.g. `make the specimen smaller or d0 larger, or pass
/// --no-memory-check to try anyway`).
pub fn check_memory(what: &str, need: f64, available: Option<f64>, hint: &str) -> Result<()> {
    match available {
        Some(avail) if need > avail => Err(Error::Invalid(format!(
            "{what} needs an estimated {} of memory, more than the {} available \
             (MemAvailable): refused before starting; {hint}",
            bytes(need),
            bytes(avail)
        ))),
        _ => Ok(()),
    }
}

/// A count with about 3 significant digits (`1.23e6` above a million).
fn count(n: f64) -> String {
    if !n.is_finite() {
        return format!("{n}");
    }
    if n >= 1e6 {
        format!("{n:.2e}")
    } else {
        format!("{:.0}", n)
    }
}

/// Bytes in MB, GB or TB.
pub fn bytes(b: f64) -> String {
    if b >= 1e12 {
        format!("{:.1} TB", b / 1e12)
    } else if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else {
        format!("{:.0} MB", b / 1e6)
    }
}

/// A duration in s, min or h.
fn duration(s: f64) -> String {
    if s >= 3600.0 {
        format!("{:.1} h", s / 3600.0)
    } else if s >= 60.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{s:.1} s")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mem_available_reads_proc_meminfo() {
        let text = "MemTotal:       24683724 kB\nMemFree: 1 kB\nMemAvailable:   24121300 kB\n";
        assert_eq!(mem_available(text), Some(24121300.0 * 1024.0));
        assert_eq!(mem_available("MemTotal: 5 kB\n"), None);
        assert_eq!(mem_available("MemAvailable: x kB\n"), None);
    }

    #[test]
    fn memory_check_refuses_with_both_numbers() {
        assert!(check_memory("x", 1e9, None, "h").is_ok());
        assert!(check_memory("x", 1e9, Some(2e9), "h").is_ok());
        let e = check_memory(
            "ldpm generate",
            3.2e11,
            Some(2.4e10),
            "pass --no-memory-check",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("320.0 GB") && e.contains("24.0 GB"), "{e}");
        assert!(e.contains("--no-memory-check"), "{e}");
    }
}

#[cfg(test)]
mod against_generated {
    use super::*;
    use crate::mesostructure::Mesostructure;

    fn spec(shape: &str, size: &[f64], d0: f64, da: f64) -> SpecimenSpec {
        SpecimenSpec {
            shape: Shape::parse(shape, size, None).unwrap(),
            d0,
            da,
            ..SpecimenSpec::benchmark_prism(1.0, 1.0, 1.0).unwrap()
        }
    }

    /// `a / b` and `b / a`, whichever is ≥ 1.
    fn factor(a: f64, b: f64) -> f64 {
        (a / b).max(b / a)
    }

    #[test]
    fn counts_and_step_are_within_the_stated_factors_of_generated_specimens() {
        // Seed 2 (the constants were measured with seed 1).
        for (shape, size, d0, da) in [
            ("prism", vec![40.0, 40.0, 60.0], 4.0, 8.0),
            ("prism", vec![100.0, 100.0, 200.0], 6.0, 12.0),
            ("cylinder", vec![50.0, 100.0], 4.0, 8.0),
            ("dogbone", vec![50.0, 100.0, 25.0, 50.0, 30.0], 4.0, 8.0),
        ] {
            let s = spec(shape, &size, d0, da);
            let e = estimate_generation(&s).unwrap();
            let (m, g) = Mesostructure::generate(&s, 2).unwrap();
            let a = g.mesostructure;
            let what = format!("{shape} {size:?}: {e} against {a:?}");
            // The particle count is a mean of the sampling (§1.3): within 10 %.
            assert!(factor(a.particles as f64, e.particles) < 1.1, "{what}");
            assert!(
                factor(a.surface_nodes as f64, e.surface_nodes) < 1.15,
                "{what}"
            );
            assert!(factor(a.tets as f64, e.tets) < 1.15, "{what}");
            assert!(factor(a.facets as f64, e.facets) < 1.15, "{what}");
            assert_eq!(e.facets, 12.0 * e.tets);
            // The step: within 1.25 of the Gershgorin bound of the generated mesostructure.
            let dt = crate::lab::generate::benchmark_stable_time_step(&m).unwrap();
            let p = crate::law::Ldpm2011Params::benchmark_2026();
            let est = stable_time_step_estimate(d0, p.rho, p.e0);
            assert!(
                factor(dt, est) < 1.25,
                "{what}: dt {dt:e}, estimated {est:e}"
            );
        }
    }

    #[test]
    fn the_count_follows_the_number_density_of_the_mix() {
        // Formulation §1.3's example: d0 = 4, da = 8, n_F = 0.5, v_a = 0.72476 (c = 300,
        // w/c = 0.5, air 3 %) in a 100 mm cube: N ≈ 2518. Surface: 6 · 100² mm² at h = 6 mm,
        // 2A/(√3 h²) = 1924.5 vertices.
        let mut s = spec("prism", &[100.0, 100.0, 100.0], 4.0, 8.0);
        s.mix = MixDesign::new(300.0, 0.5, 0.03).unwrap();
        let e = estimate_generation(&s).unwrap();
        assert!((e.particles - 2518.0).abs() < 1.0, "{e:?}");
        let tri = 2.0 * 6.0e4 / (3f64.sqrt() * 36.0);
        assert!(
            (e.surface_nodes - SURFACE_NODE_FACTOR * tri).abs() < 1e-9,
            "{e:?}"
        );
        assert_eq!(e.volume, 1.0e6);
    }
}
