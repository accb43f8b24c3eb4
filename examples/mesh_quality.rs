//! Mesh-quality figures of generated specimens (issue 13): nodes, surface nodes, nodes added by
//! boundary recovery, the closest pair of nodes, Σ tet volumes against the specimen volume, the
//! stable explicit step at physical mass (benchmark-2026 law, 0.85 × Gershgorin) and the
//! generation time, for the benchmark mix (d0 = 6, da = 12 mm) unless `--d0`/`--da` are given.
//!
//! ```text
//! cargo run --release --example mesh_quality -- SHAPE SIZES [--mesh FILE] [--seeds 1,2,3]
//!     [--d0 D0] [--da DA] [--spacing H] [--conform-volume] [--dump-added FILE] [--tets-only] [--chords N]
//! SHAPE = prism | cylinder | dogbone | notched-prism | mesh (--mesh FILE)
//!       | stl:notched-prism | stl:dogbone | stl:cylinder (the built-in shape written as an STL
//!         with N chords per half turn of every arc, default 8, and meshed as a mesh)
//! cargo run --release --example mesh_quality -- notched-prism 100,200,100,5,100 --seeds 1,2,3
//! ```

use std::path::PathBuf;
use std::time::Instant;

use ldpm::domain::Shape;
use ldpm::geometry::quality::min_node_distance;
use ldpm::lab::generate::benchmark_stable_time_step;
use ldpm::mesostructure::Mesostructure;
use ldpm::specimen::SpecimenSpec;

fn main() -> ldpm::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: mesh_quality SHAPE SIZES [--mesh FILE] [--seeds 1,2,3] [--d0 D0] [--da DA] [--spacing H] [--conform-volume] [--dump-added FILE] [--tets-only] [--chords N]";
    if args.len() < 2 {
        return Err(ldpm::Error::Invalid(usage.into()));
    }
    let mut spec = SpecimenSpec::benchmark_prism(1.0, 1.0, 1.0)?;
    let name = args[0].clone();
    let mut mesh: Option<PathBuf> = None;
    let sizes: Vec<f64> = if args[1] == "-" {
        Vec::new()
    } else {
        args[1]
            .split(',')
            .map(|v| {
                v.parse::<f64>()
                    .map_err(|e| ldpm::Error::Invalid(format!("{v}: {e}")))
            })
            .collect::<ldpm::Result<_>>()?
    };
    let mut seeds = vec![1u64];
    let mut dump: Option<PathBuf> = None;
    let mut tets_only = false;
    let mut chords = 8usize;
    let mut k = 2;
    let num = |s: &str| -> ldpm::Result<f64> {
        s.parse::<f64>()
            .map_err(|e| ldpm::Error::Invalid(format!("{s}: {e}")))
    };
    while k < args.len() {
        if args[k] == "--conform-volume" {
            spec.placement.conform_volume = true;
            k += 1;
            continue;
        }
        if args[k] == "--tets-only" {
            tets_only = true;
            k += 1;
            continue;
        }
        let v = args.get(k + 1).cloned().unwrap_or_default();
        match args[k].as_str() {
            "--mesh" => mesh = Some(PathBuf::from(v)),
            "--seeds" => {
                seeds = v
                    .split(',')
                    .map(|s| {
                        s.parse::<u64>()
                            .map_err(|e| ldpm::Error::Invalid(format!("{s}: {e}")))
                    })
                    .collect::<ldpm::Result<_>>()?
            }
            "--d0" => spec.d0 = num(&v)?,
            "--da" => spec.da = num(&v)?,
            "--spacing" => spec.placement.surface_spacing = Some(num(&v)?),
            "--dump-added" => dump = Some(PathBuf::from(v)),
            "--chords" => chords = num(&v)? as usize,
            other => {
                return Err(ldpm::Error::Invalid(format!(
                    "unknown option {other}; {usage}"
                )))
            }
        }
        k += 2;
    }
    // `stl:SHAPE SIZES --chords N`: the built-in shape written as an STL with N chords per
    // half turn of every arc, and meshed as `shape = "mesh"`.
    if let Some(base) = name.strip_prefix("stl:") {
        let (v, t) = match Shape::parse(base, &sizes, None)? {
            Shape::NotchedPrism { lx, ly, lz, b, a } => {
                ldpm::domain::NotchedPrism::new(lx, ly, lz, b, a)?.triangle_mesh(chords)
            }
            Shape::Dogbone {
                width,
                height,
                thickness,
                gauge,
                neck,
            } => ldpm::domain::Dogbone::new(width, height, thickness, gauge, neck)?
                .triangle_mesh(chords),
            Shape::Cylinder { d, h } => ldpm::domain::Cylinder::new(d, h)?.triangle_mesh(chords),
            _ => {
                return Err(ldpm::Error::Invalid(format!(
                    "stl:{base} {sizes:?}: unsupported"
                )))
            }
        };
        let path = std::env::temp_dir().join(format!("ldpm-{base}-{}.stl", std::process::id()));
        ldpm::domain::write_stl_ascii(&path, &v, &t)?;
        spec.shape = Shape::Mesh { path };
    } else {
        spec.shape = Shape::parse(&name, &sizes, mesh.as_deref())?;
    }
    if tets_only {
        // Generation and tetrahedralization only (no tessellation): the large-specimen timing.
        println!("| seed | particles | nodes | tets | added by recovery | min node distance (mm) | Σ V_tet / V − 1 | seconds |");
        println!("|---|---|---|---|---|---|---|---|");
        let mut failed = Vec::new();
        for &seed in &seeds {
            let t0 = Instant::now();
            let tm = match ldpm::specimen::generate_tets(&spec, seed) {
                Ok(tm) => tm,
                Err(e) => {
                    // The other seeds are still measured; the failures are listed at the end.
                    println!("| {seed} | failed: see below | | | | | | |");
                    failed.push((seed, e));
                    continue;
                }
            };
            let secs = t0.elapsed().as_secs_f64();
            let p = &tm.nodes.positions;
            let vol: f64 = tm
                .tets
                .iter()
                .map(|t| {
                    let [a, b, c, d] = t.map(|i| p[i as usize]);
                    (b - a).dot(&(c - a).cross(&(d - a))).abs() / 6.0
                })
                .sum();
            println!(
                "| {seed} | {} | {} | {} | {} | {:.3} | {:+.2e} | {secs:.1} |",
                tm.generation.particles,
                p.len(),
                tm.tets.len(),
                tm.recovery_added_nodes,
                tm.min_node_distance,
                vol / tm.generation.specimen_volume - 1.0
            );
        }
        return report_failures(failed);
    }
    println!("| seed | particles | surface nodes | added by recovery | min node distance (mm) | Σ V_tet / V − 1 | stable Δt (s) | generation (s) |");
    println!("|---|---|---|---|---|---|---|---|");
    let mut failed = Vec::new();
    for seed in seeds {
        let t0 = Instant::now();
        let (meso, s) = match Mesostructure::generate(&spec, seed) {
            Ok(g) => g,
            Err(e) => {
                println!("| {seed} | failed: see below | | | | | | |");
                failed.push((seed, e));
                continue;
            }
        };
        let secs = t0.elapsed().as_secs_f64();
        let dt = benchmark_stable_time_step(&meso)?;
        let (dmin, i, j) = min_node_distance(&meso.nodes.positions).unwrap_or((f64::NAN, 0, 0));
        let v = s.generation.specimen_volume;
        println!(
            "| {seed} | {} | {} | {} | {dmin:.3} (nodes {i}, {j}) | {:+.2e} | {dt:.3e} | {secs:.2} |",
            s.generation.particles,
            s.mesostructure.surface_nodes,
            s.recovery_added_nodes,
            s.mesostructure.tet_volume_sum / v - 1.0,
        );
        if let Some(path) = &dump {
            let ns = meso.nodes.n_surface;
            let first = ns - s.recovery_added_nodes;
            let text: String = meso.nodes.positions[first..ns]
                .iter()
                .map(|p| format!("{} {} {}\n", p.x, p.y, p.z))
                .collect();
            std::fs::write(path, text).map_err(|e| ldpm::Error::io(path, e))?;
        }
    }
    report_failures(failed)
}

/// Prints the error of every failed seed; an error (non-zero exit) if there was one.
fn report_failures(failed: Vec<(u64, ldpm::Error)>) -> ldpm::Result<()> {
    for (seed, e) in &failed {
        eprintln!("seed {seed}: {e}");
    }
    match failed.len() {
        0 => Ok(()),
        n => Err(ldpm::Error::Invalid(format!("{n} seed(s) failed to mesh"))),
    }
}
