//! The one-call pipeline: specimen description + seed → [`Mesostructure`].
//!
//! Composes the layers below: size distribution and mix ([`crate::psd`]), the specimen
//! ([`crate::domain`]), surface nodes and placement ([`crate::placement`]), the Delaunay
//! tetrahedralization with boundary recovery for non-convex shapes
//! ([`crate::geometry::delaunay`], [`crate::geometry::region`]), and the tessellation and cells
//! ([`Mesostructure::from_parts`]).

use std::time::Instant;

use crate::domain::{self, Domain, Shape};
use crate::error::{check_positive, Error, Result};
use crate::geometry::delaunay::{remove_flat_tets, Delaunay};
use crate::geometry::region::{sagitta, tetrahedralize_region, RecoveryOptions, Region};
use crate::geometry::FacetNormal;
use crate::math::Vec3;
use crate::mesostructure::{Mesostructure, MesostructureSummary};
use crate::nodes::NodeSet;
use crate::placement::{self, GenerationReport, PlacementOptions};
use crate::psd::{Fuller, MixDesign};

/// A specimen and its concrete: everything [`Mesostructure::generate`] needs besides the seed.
///
/// Serialized with the shape's command-line form in place (`"shape": "prism", "size": [..],
/// "mesh": null`, then `d0`, ...).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpecimenSpec {
    /// The shape and its sizes, mm ([`Shape::parse`] reads the command-line form: `prism`
    /// LX,LY,LZ; `cylinder` D,H; `dogbone` W,H,T,G,w; `notched-prism` LX,LY,LZ,b,a; `mesh`
    /// and a file).
    #[serde(flatten)]
    pub shape: Shape,
    /// Minimum simulated particle size d0, mm.
    pub d0: f64,
    /// Maximum aggregate size da, mm.
    pub da: f64,
    /// Fuller exponent n_F (0 < n_F < 3).
    pub fuller_exponent: f64,
    /// Mix design (cement in kg/m³).
    pub mix: MixDesign,
    /// Placement options (gap, surface spacing, attempts).
    pub placement: PlacementOptions,
    /// Concrete density for the cell masses, t/mm³.
    pub density: f64,
    /// Facet normal and area definition (formulation §3.4).
    pub normal: FacetNormal,
}

impl SpecimenSpec {
    /// The 2026 benchmark concrete (d0 = 6, da = 12 mm, n_F = 0.5, cement 375 kg/m³, w/c 0.4,
    /// air 3 %, ρ = 2.338e-9 t/mm³) in a prism of `lx × ly × lz` mm.
    pub fn benchmark_prism(lx: f64, ly: f64, lz: f64) -> Result<Self> {
        Ok(SpecimenSpec {
            shape: Shape::Prism { lx, ly, lz },
            d0: 6.0,
            da: 12.0,
            fuller_exponent: 0.5,
            mix: MixDesign::new(375.0, 0.4, 0.03)?,
            placement: PlacementOptions::default(),
            density: 2.338e-9,
            normal: FacetNormal::Projected,
        })
    }
}

/// What [`Mesostructure::generate`] did.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GenerateSummary {
    /// Particle generation and placement.
    pub generation: GenerationReport,
    /// Counts and volume sums of the result.
    pub mesostructure: MesostructureSummary,
    /// Surface nodes added by boundary recovery (non-convex shapes).
    pub recovery_added_nodes: usize,
    /// Flat boundary tets peeled off.
    pub flat_tets_removed: usize,
    /// Distance of the closest pair of nodes (surface nodes and particle centres), mm.
    pub min_node_distance: f64,
    /// Wall time, s.
    pub seconds: f64,
}

/// Adapter: a specimen as a [`Region`] for boundary recovery, with the chordal allowance of a
/// notch tip where there is one.
struct DomainRegion<'a> {
    domain: &'a dyn Domain,
    notch: Option<(domain::NotchedPrism, f64)>,
}

impl Region for DomainRegion<'_> {
    fn contains(&self, p: &Vec3) -> bool {
        self.domain.contains(p)
    }
    fn closest_surface_point(&self, p: &Vec3) -> Vec3 {
        self.domain.closest_surface_point(p)
    }
    fn allowance(&self, p: &Vec3) -> f64 {
        self.notch
            .as_ref()
            .map_or(0.0, |(n, h)| n.chord_allowance(p, *h))
    }
    fn clearance(&self, p: &Vec3) -> Option<f64> {
        Some(self.domain.clearance(p))
    }
}

pub use crate::domain::min_notch_width;

/// Relative volume below which a tet counts as flat (formulation §3.1: |V| < 1e-12·ℓ³).
const FLAT_TOL: f64 = 1e-12;

impl Mesostructure {
    /// Generates the mesostructure of a specimen from one seed: diameters, surface nodes,
    /// placement, tetrahedralization, tessellation and cells. The same spec and seed give the
    /// same mesostructure, bit for bit, on every platform.
    ///
    /// Convex shapes (prism, cylinder) use the plain Delaunay of all nodes; the others are
    /// tetrahedralized with boundary recovery ([`tetrahedralize_region`]), whose added surface
    /// nodes join the surface-node block (surface nodes stay listed before the particles).
    pub fn generate(spec: &SpecimenSpec, seed: u64) -> Result<(Mesostructure, GenerateSummary)> {
        Mesostructure::generate_with_progress(spec, seed, &mut |_| {})
    }

    /// [`Mesostructure::generate`] reporting its phases: `on_phase` is called as each phase
    /// starts ([`GenerationPhase`]: placement, tetrahedralization, facets) and once at the end,
    /// with the time since the start. The result is the same, bit for bit.
    pub fn generate_with_progress(
        spec: &SpecimenSpec,
        seed: u64,
        on_phase: &mut dyn FnMut(&PhaseReport),
    ) -> Result<(Mesostructure, GenerateSummary)> {
        let t0 = Instant::now();
        let tm = generate_tets_with_progress(spec, seed, on_phase, t0)?;
        let report = |phase| PhaseReport {
            phase,
            elapsed: t0.elapsed().as_secs_f64(),
        };
        on_phase(&report(GenerationPhase::Facets {
            tets: tm.tets.len(),
        }));
        let meso = Mesostructure::from_parts(tm.nodes, tm.tets, spec.normal, spec.density)?;
        on_phase(&report(GenerationPhase::Done {
            facets: meso.facets.len(),
        }));
        let summary = GenerateSummary {
            min_node_distance: tm.min_node_distance,
            generation: tm.generation,
            mesostructure: meso.summary(),
            recovery_added_nodes: tm.recovery_added_nodes,
            flat_tets_removed: tm.flat_tets_removed,
            seconds: t0.elapsed().as_secs_f64(),
        };
        Ok((meso, summary))
    }
}

/// A phase of the generation ([`Mesostructure::generate_with_progress`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GenerationPhase {
    /// Sampling the diameters, the surface nodes and placing the particles (formulation §1–2).
    Placement,
    /// The Delaunay tetrahedralization (with boundary recovery for non-convex shapes) of
    /// `nodes` nodes (§3.1).
    Tetrahedralization {
        /// Surface nodes and particles.
        nodes: usize,
    },
    /// Tessellating `tets` tets into 12 facets each, and the cells (§3.2, §5.2).
    Facets {
        /// Tetrahedra.
        tets: usize,
    },
    /// Finished with `facets` facets.
    Done {
        /// Facets.
        facets: usize,
    },
}

/// One report of [`Mesostructure::generate_with_progress`]: the phase starting now.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseReport {
    /// The phase that starts (or [`GenerationPhase::Done`]).
    pub phase: GenerationPhase,
    /// Time since the generation started, s.
    pub elapsed: f64,
}

impl std::fmt::Display for PhaseReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let t = self.elapsed;
        match self.phase {
            GenerationPhase::Placement => {
                write!(
                    f,
                    "{t:.1} s: placement (diameters, surface nodes, particles)"
                )
            }
            GenerationPhase::Tetrahedralization { nodes } => {
                write!(f, "{t:.1} s: tetrahedralization of {nodes} nodes")
            }
            GenerationPhase::Facets { tets } => {
                write!(f, "{t:.1} s: facets and cells of {tets} tets")
            }
            GenerationPhase::Done { facets } => {
                write!(f, "{t:.1} s: generated, {facets} facets")
            }
        }
    }
}

/// The nodes and tets of a specimen, before the tessellation ([`generate_tets`]).
#[derive(Clone, Debug)]
pub struct TetMesh {
    /// Surface nodes (those added by recovery included) first, then the particles.
    pub nodes: NodeSet,
    /// Tetrahedra (node ids), positively oriented, inside the specimen.
    pub tets: Vec<[u32; 4]>,
    /// Particle generation and placement.
    pub generation: GenerationReport,
    /// Surface nodes added by boundary recovery.
    pub recovery_added_nodes: usize,
    /// Flat boundary tets peeled off.
    pub flat_tets_removed: usize,
    /// Distance of the closest pair of nodes, mm.
    pub min_node_distance: f64,
}

/// The first half of [`Mesostructure::generate`]: diameters, surface nodes, placement and the
/// tetrahedralization (docs/meshing.md), without the tessellation and cells (which hold
/// 12 facets per tet and dominate the memory of large specimens).
pub fn generate_tets(spec: &SpecimenSpec, seed: u64) -> Result<TetMesh> {
    generate_tets_with_progress(spec, seed, &mut |_| {}, Instant::now())
}

/// [`generate_tets`] reporting the placement and tetrahedralization phases to `on_phase`, with
/// the time since `t0`.
fn generate_tets_with_progress(
    spec: &SpecimenSpec,
    seed: u64,
    on_phase: &mut dyn FnMut(&PhaseReport),
    t0: Instant,
) -> Result<TetMesh> {
    let mut report = |phase| {
        on_phase(&PhaseReport {
            phase,
            elapsed: t0.elapsed().as_secs_f64(),
        })
    };
    check_positive("density", spec.density)?;
    let dom = spec.shape.domain()?;
    let dist = Fuller::new(spec.d0, spec.da, spec.fuller_exponent)?;
    spec.shape.check_resolution(spec.d0)?;
    report(GenerationPhase::Placement);
    let (nodes, generation) =
        placement::generate(dom.as_ref(), &dist, &spec.mix, &spec.placement, seed)?;
    report(GenerationPhase::Tetrahedralization { nodes: nodes.len() });
    let (mut nodes, tets, added, flat) = tetrahedralize(dom.as_ref(), spec, nodes, &generation)?;
    if spec.placement.conform_volume {
        conform_volume(dom.as_ref(), &mut nodes, &tets)?;
    }
    let min_node_distance = crate::geometry::quality::min_node_distance(&nodes.positions)
        .map_or(f64::INFINITY, |(d, _, _)| d);
    Ok(TetMesh {
        nodes,
        tets,
        generation,
        recovery_added_nodes: added,
        flat_tets_removed: flat,
        min_node_distance,
    })
}

/// Peels flat boundary tets, keeping the boundary a ball where possible (then allowing pinches);
/// an error if any flat tet remains.
fn peel_flat(points: &[Vec3], tets: &[[u32; 4]]) -> Result<(Vec<[u32; 4]>, usize)> {
    let (kept, flat) = remove_flat_tets(points, tets, FLAT_TOL, false);
    let (kept, removed) = if flat.remaining > 0 {
        let (k2, f2) = remove_flat_tets(points, &kept, FLAT_TOL, true);
        if f2.remaining > 0 {
            return Err(Error::Geometry(format!(
                "{} flat tets could not be removed from the boundary",
                f2.remaining
            )));
        }
        (k2, flat.removed + f2.removed)
    } else {
        (kept, flat.removed)
    };
    Ok((kept, removed))
}

/// Moves the surface nodes of curved faces along the surface normal so that Σ V_tet equals the
/// specimen's volume (`PlacementOptions::conform_volume`, docs/meshing.md "Volume").
///
/// A boundary face of the tets is *plane* when the surface stays in its plane at its edge
/// midpoints and half an edge beyond it (to 1e-9 of the specimen's size), *curved* otherwise.
/// Every surface node of a curved face moves by the same distance δ along the true surface
/// normal (from a point just outside back to its closest surface point), with the normals of
/// its plane faces projected out, so a node on a cylinder's rim stays on the end face and the
/// side of a cylinder is scaled about its axis (no tet between surface nodes turns over). δ is
/// Newton's root of Σ V_tet(δ) = V on the exact tet volumes (one curvature per shape: a uniform
/// δ; per-node gap weights were tried and turned the cylinder's surface slivers over). Errors:
/// a tet that would turn over.
fn conform_volume(dom: &dyn Domain, nodes: &mut NodeSet, tets: &[[u32; 4]]) -> Result<()> {
    use crate::geometry::predicates::tet_volume;
    let x = &nodes.positions;
    let (lo, hi) = dom.aabb();
    let eps = 1e-9 * (hi - lo).norm();
    let nb = crate::geometry::validate::neighbors_from_tets(tets);
    let n = x.len();
    let mut area = vec![0.0f64; n];
    let mut dir = vec![Vec3::zeros(); n];
    let mut planes: Vec<Vec<Vec3>> = vec![Vec::new(); n];
    for (t, tet) in tets.iter().enumerate() {
        for i in 0..4 {
            if nb[t][i] != crate::geometry::delaunay::NO_NEIGHBOR {
                continue;
            }
            let f: Vec<usize> = (0..4)
                .filter(|&k| k != i)
                .map(|k| tet[k] as usize)
                .collect();
            let (a, b, c) = (x[f[0]], x[f[1]], x[f[2]]);
            let mut nrm = (b - a).cross(&(c - a));
            let a2 = nrm.norm();
            if a2 <= 0.0 {
                continue;
            }
            nrm /= a2;
            if nrm.dot(&(x[tet[i] as usize] - a)) > 0.0 {
                nrm = -nrm;
            }
            let gap = |p: Vec3| (dom.closest_surface_point(&p) - p).dot(&nrm);
            let g = [gap(0.5 * (a + b)), gap(0.5 * (b + c)), gap(0.5 * (a + c))];
            let fa = 0.5 * a2;
            // Plane: the surface stays in the face's plane half an edge beyond the face too (a
            // sliver face tangent to a curved surface has its midpoints on it as well).
            let (ab, ca) = ((b - a).norm(), (a - c).norm());
            let l = ab.max((c - b).norm()).max(ca);
            let t1 = (b - a) / ab.max(f64::MIN_POSITIVE);
            let t2 = nrm.cross(&t1);
            let centre = (a + b + c) / 3.0;
            let plane = g.iter().all(|v| v.abs() <= eps)
                && [t1, -t1, t2, -t2]
                    .iter()
                    .all(|t| gap(centre + 0.5 * l * t).abs() <= eps);
            if plane {
                for &v in &f {
                    if !planes[v].iter().any(|p: &Vec3| p.dot(&nrm) > 1.0 - 1e-9) {
                        planes[v].push(nrm);
                    }
                }
                continue;
            }
            for &v in &f {
                area[v] += fa;
                dir[v] += fa * nrm;
            }
        }
    }
    // Unit offsets o = d of the nodes of curved faces (surface nodes only).
    let mut offset = vec![Vec3::zeros(); n];
    for v in 0..nodes.n_surface.min(n) {
        if area[v] <= 0.0 {
            continue;
        }
        // The true surface normal near the node: from a point just outside along the mesh
        // normal back to its closest surface point (radial on a cylinder, so that a uniform
        // offset of its side is a scaling about the axis and no surface tet turns over).
        let dm = dir[v] / dir[v].norm().max(f64::MIN_POSITIVE);
        let step = 1e-3 * (area[v] / 3.0).sqrt();
        let q = x[v] + step * dm;
        let foot = dom.closest_surface_point(&q);
        let mut d = if (q - foot).norm() > 0.5 * step && (q - foot).dot(&dm) > 0.0 {
            (q - foot).normalize()
        } else {
            dm
        };
        // Project out the normals of the node's plane faces (Gram–Schmidt on them).
        let mut basis: Vec<Vec3> = Vec::new();
        for p in &planes[v] {
            let mut q = *p;
            for e in &basis {
                q -= e * q.dot(e);
            }
            if q.norm() > 1e-6 {
                basis.push(q.normalize());
            }
        }
        for e in &basis {
            d -= e * d.dot(e);
        }
        let dn = d.norm();
        if dn <= 1e-6 {
            continue;
        }
        offset[v] = d / dn;
    }
    let x0 = x.clone();
    let volume_at = |lambda: f64| -> f64 {
        tets.iter()
            .map(|t| {
                let p = |k: usize| x0[t[k] as usize] + lambda * offset[t[k] as usize];
                tet_volume(&p(0), &p(1), &p(2), &p(3))
            })
            .sum()
    };
    let target = dom.volume();
    let mut lambda = 0.0f64;
    for _ in 0..4 {
        let v = volume_at(lambda);
        let h = 1e-3;
        let dv = (volume_at(lambda + h) - volume_at(lambda - h)) / (2.0 * h);
        if dv.is_nan() || dv == 0.0 {
            break;
        }
        lambda += (target - v) / dv;
    }
    if !lambda.is_finite() {
        return Err(Error::Geometry(
            "conform_volume: no offset of the curved faces' nodes matches the volume".into(),
        ));
    }
    for (v, o) in offset.iter().enumerate() {
        nodes.positions[v] = x0[v] + lambda * o;
    }
    for t in tets {
        let p = |k: usize| nodes.positions[t[k] as usize];
        if tet_volume(&p(0), &p(1), &p(2), &p(3)) <= 0.0 {
            nodes.positions = x0;
            return Err(Error::Geometry(format!(
                "conform_volume: offsetting the curved faces' nodes by {:.3} mm turns tet {t:?} \
                 over",
                lambda.abs()
            )));
        }
    }
    Ok(())
}

fn tetrahedralize(
    dom: &dyn Domain,
    spec: &SpecimenSpec,
    nodes: NodeSet,
    generation: &GenerationReport,
) -> Result<(NodeSet, Vec<[u32; 4]>, usize, usize)> {
    if spec.shape.is_convex() {
        let dt = Delaunay::build(&nodes.positions)?;
        let (tets, removed) = peel_flat(&nodes.positions, dt.tets())?;
        return Ok((nodes, tets, 0, removed));
    }
    let h = generation.surface_spacing;
    // Samples must resolve the thinnest feature (a notch of width b) and the node spacing.
    let mut spacing = h / 3.0;
    let mut tolerance = 0.05 * spec.d0;
    let mut thinnest = spec.d0;
    let hints = spec.shape.recovery_hints()?;
    if let Some(b) = hints.thinnest_feature {
        spacing = spacing.min(b / 3.0);
        thinnest = thinnest.min(b);
    }
    // The round tip of a notch is meshed by chords (thin rows, domain::profile): tets on them
    // may leave the arc by the tip deviation, there and only there.
    let notch = hints.notch.map(|n| (n, h));
    // Smooth concave parts meshed by chords (the dogbone's cut-outs): chords between surface
    // nodes run outside by their sagitta.
    if let Some(r) = hints.concave_radius {
        tolerance = tolerance.max(sagitta(1.5 * h, r));
    }
    // A mesh's smooth concave parts (a dogbone's cut-outs given as chords): chords between
    // surface nodes run outside by their sagitta, as on the built-in dogbone. Only for
    // curvature on a scale above the spacing (R ≥ h); a face curved more tightly (a round notch
    // tip of many facets) keeps the plain tolerance and is refused if it cannot be meshed.
    if let Some(r) = dom.concave_radius() {
        if r >= h {
            tolerance = tolerance.max(sagitta(1.5 * h, r));
        }
    }
    if let Some(g) = dom.thinnest_gap(h) {
        thinnest = thinnest.min(g);
        spacing = spacing.min(g / 3.0);
    }
    let mut opts = RecoveryOptions::new(spacing, tolerance);
    // Recovery never inserts a node closer than half the local feature size to another.
    opts.min_node_distance = 0.5 * thinnest;
    let region = DomainRegion { domain: dom, notch };
    let (points, tets, report) =
        tetrahedralize_region(&nodes.positions, &region, &opts).map_err(|e| match e {
            Error::Geometry(m) => match spec.shape.recovery_failure_hint(h, opts.min_node_distance)
            {
                Some(hint) => Error::Geometry(format!("{m}. {hint}")),
                None => Error::Geometry(m),
            },
            e => e,
        })?;
    let (tets, removed) = peel_flat(&points, &tets)?;
    let added = report.added_nodes;
    debug_assert_eq!(added, points.len() - nodes.len());
    if added == 0 {
        return Ok((nodes, tets, 0, removed));
    }
    // Added points are surface nodes: renumber so they follow the original surface nodes.
    let ns = nodes.n_surface;
    let n_old = nodes.len();
    let map = |i: u32| -> u32 {
        let i = i as usize;
        (if i < ns {
            i
        } else if i >= n_old {
            ns + (i - n_old)
        } else {
            i + added
        }) as u32
    };
    let mut positions = Vec::with_capacity(points.len());
    positions.extend_from_slice(&points[..ns]);
    positions.extend_from_slice(&points[n_old..]);
    positions.extend_from_slice(&points[ns..n_old]);
    let mut diameters = Vec::with_capacity(points.len());
    diameters.extend_from_slice(&nodes.diameters[..ns]);
    diameters.extend(std::iter::repeat_n(0.0, added));
    diameters.extend_from_slice(&nodes.diameters[ns..]);
    let tets = tets.iter().map(|t| t.map(map)).collect();
    let nodes = NodeSet {
        positions,
        diameters,
        n_surface: ns + added,
        d0: nodes.d0,
    };
    Ok((nodes, tets, added, removed))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small(shape: &str, size: Vec<f64>) -> SpecimenSpec {
        SpecimenSpec {
            shape: Shape::parse(shape, &size, None).unwrap(),
            d0: 4.0,
            da: 8.0,
            ..SpecimenSpec::benchmark_prism(1.0, 1.0, 1.0).unwrap()
        }
    }

    #[test]
    fn prism_cells_fill_the_specimen() {
        let spec = small("prism", vec![30.0, 30.0, 40.0]);
        let (m, s) = Mesostructure::generate(&spec, 3).unwrap();
        let v = 30.0 * 30.0 * 40.0;
        assert!((s.mesostructure.tet_volume_sum - v).abs() < 1e-9 * v);
        assert!((s.mesostructure.cell_volume_sum - v).abs() < 1e-9 * v);
        assert_eq!(m.facets.len(), 12 * m.tets.len());
        assert_eq!(s.recovery_added_nodes, 0);
    }

    #[test]
    fn same_seed_same_mesostructure() {
        let spec = small("cylinder", vec![30.0, 40.0]);
        let (a, _) = Mesostructure::generate(&spec, 11).unwrap();
        let (b, _) = Mesostructure::generate(&spec, 11).unwrap();
        let (c, _) = Mesostructure::generate(&spec, 12).unwrap();
        assert_eq!(a, b);
        assert_ne!(a.nodes.positions, c.nodes.positions);
    }

    #[test]
    fn progress_reports_the_phases_in_order_and_changes_nothing() {
        let spec = small("prism", vec![30.0, 30.0, 40.0]);
        let mut phases = Vec::new();
        let (m, s) =
            Mesostructure::generate_with_progress(&spec, 3, &mut |r| phases.push(r.phase)).unwrap();
        let (plain, _) = Mesostructure::generate(&spec, 3).unwrap();
        assert_eq!(m, plain);
        assert_eq!(
            phases,
            [
                GenerationPhase::Placement,
                GenerationPhase::Tetrahedralization {
                    nodes: s.mesostructure.nodes
                },
                GenerationPhase::Facets {
                    tets: s.mesostructure.tets
                },
                GenerationPhase::Done {
                    facets: s.mesostructure.facets
                },
            ]
        );
    }

    #[test]
    fn a_spec_serializes_with_the_shape_in_its_command_line_form() {
        // The JSON of the string-typed spec before `Shape`: shape, size, mesh, then the rest.
        let spec = SpecimenSpec::benchmark_prism(50.0, 60.0, 70.0).unwrap();
        let json = serde_json::to_string(&spec).unwrap();
        assert!(
            json.starts_with(r#"{"shape":"prism","size":[50.0,60.0,70.0],"mesh":null,"d0":6.0,"#),
            "{json}"
        );
        assert_eq!(serde_json::from_str::<SpecimenSpec>(&json).unwrap(), spec);
        let bad = json.replace("[50.0,60.0,70.0]", "[50.0,60.0]");
        assert!(serde_json::from_str::<SpecimenSpec>(&bad).is_err());
    }

    #[test]
    fn bad_specs_are_errors() {
        let mut spec = small("prism", vec![30.0, 30.0, 40.0]);
        spec.density = -1.0;
        assert!(Mesostructure::generate(&spec, 1).is_err());
        assert!(Shape::parse("sphere", &[30.0], None).is_err());
    }
}
