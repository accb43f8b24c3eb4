//! Unconfined compression of a generated benchmark-2026 prism with the quasi-static Newton
//! solver (`ldpm::solver::quasi_static`), followed past the peak; prints the Newton iteration
//! statistics and writes the stress–strain curve.
//!
//! ```text
//! cargo run --release --example qs_compression -- [--size 100,100,200] [--seed 1]
//!     [--platens sliding|bonded] [--control displacement|lateral] [--band 0.1]
//!     [--tol 1e-4] [--end-strain 0.003] [--increment-strain 5e-5] [--post-peak 0.8]
//!     [--tangent consistent|secant|elastic] [--fallback secant,elastic] [--max-iterations 25]
//!     [--damping 0] [--easy-iterations 4]
//!     [--out DIR]
//! ```
//!
//! - Platens as in `lab::axial::run_axial`: sliding (u_z, θx, θy of the platen nodes
//!   prescribed, in-plane motion and twist free, two bottom nodes held in x, y and twist) or
//!   bonded (all six DOFs).
//! - `--control displacement`: the platen displacement is the step parameter (λ = platen
//!   shortening, mm); `lateral`: indirect control on the mean lateral expansion of the four side
//!   faces (mm), which keeps growing through the peak, λ solved for.
//! - `--band`: [`LawVariants::crossing_band`] (0 = the spec's literal law, which stalls at the
//!   peak, see docs/solver-quasi-static.md).
//! - The run stops at `--end-strain` or once the stress has fallen below `--post-peak` × peak.
//!
//! Writes `DIR/curve.csv` (default `out/qs_compression/<lx>x<ly>x<lz>-seedN`) with one row per
//! converged step: step, strain, stress (MPa, compression positive), λ, control value,
//! iterations, cuts, failed attempts, sign changes of e_N in the later iterations.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use ldpm::lab::case::Vocabulary;
use ldpm::law::{LawVariants, Ldpm2011, Ldpm2011Params};
use ldpm::mechanics::{BoundaryConditions, Dof, History, Prescribed};
use ldpm::mesostructure::Mesostructure;
use ldpm::solver::quasi_static::*;
use ldpm::specimen::SpecimenSpec;
use ldpm::{Error, Result};

struct Args {
    size: [f64; 3],
    seed: u64,
    sliding: bool,
    lateral: bool,
    band: f64,
    tol: f64,
    end_strain: f64,
    inc_strain: f64,
    post_peak: f64,
    tangent: NewtonTangent,
    fallback: Vec<NewtonTangent>,
    max_iterations: usize,
    damping: f64,
    easy_iterations: usize,
    out: Option<PathBuf>,
}

/// A tangent by its case-file name (`solver.tangent`): consistent, secant or elastic.
fn tangent(v: &str) -> Result<NewtonTangent> {
    NewtonTangent::parse(v)
}

fn parse_args() -> Result<Args> {
    let mut a = Args {
        size: [100.0, 100.0, 200.0],
        seed: 1,
        sliding: true,
        lateral: false,
        band: 0.1,
        tol: 1e-4,
        end_strain: 0.003,
        inc_strain: 5e-5,
        post_peak: 0.8,
        tangent: NewtonTangent::Consistent,
        fallback: vec![NewtonTangent::Secant],
        max_iterations: 25,
        damping: 0.0,
        easy_iterations: 4,
        out: None,
    };
    let mut it = std::env::args().skip(1);
    let num = |k: &str, v: &str| -> Result<f64> {
        v.parse::<f64>()
            .map_err(|_| Error::param(k, v, "expected a number"))
    };
    while let Some(k) = it.next() {
        let v = it
            .next()
            .ok_or_else(|| Error::Invalid(format!("{k} needs a value")))?;
        match k.as_str() {
            "--size" => {
                let p: Vec<&str> = v.split(',').collect();
                if p.len() != 3 {
                    return Err(Error::param("--size", &v, "expected lx,ly,lz"));
                }
                for (s, x) in a.size.iter_mut().zip(&p) {
                    *s = num("--size", x.trim())?;
                }
            }
            "--seed" => {
                a.seed = v
                    .parse()
                    .map_err(|_| Error::param("--seed", &v, "expected an unsigned integer"))?
            }
            "--platens" => {
                a.sliding = match v.as_str() {
                    "sliding" => true,
                    "bonded" => false,
                    _ => return Err(Error::param("--platens", &v, "sliding or bonded")),
                }
            }
            "--control" => {
                a.lateral = match v.as_str() {
                    "displacement" => false,
                    "lateral" => true,
                    _ => return Err(Error::param("--control", &v, "displacement or lateral")),
                }
            }
            "--band" => a.band = num(&k, &v)?,
            "--tol" => a.tol = num(&k, &v)?,
            "--end-strain" => a.end_strain = num(&k, &v)?,
            "--increment-strain" => a.inc_strain = num(&k, &v)?,
            "--post-peak" => a.post_peak = num(&k, &v)?,
            "--tangent" => a.tangent = tangent(&v)?,
            "--fallback" => {
                a.fallback = v
                    .split(',')
                    .filter(|t| !t.is_empty())
                    .map(tangent)
                    .collect::<Result<_>>()?
            }
            "--max-iterations" => a.max_iterations = num(&k, &v)? as usize,
            "--damping" => a.damping = num(&k, &v)?,
            "--easy-iterations" => a.easy_iterations = num(&k, &v)? as usize,
            "--out" => a.out = Some(PathBuf::from(v)),
            _ => return Err(Error::Invalid(format!("unknown option {k}"))),
        }
    }
    Ok(a)
}

fn main() -> Result<()> {
    let a = parse_args()?;
    let [lx, ly, lz] = a.size;
    let t0 = Instant::now();
    let spec = SpecimenSpec::benchmark_prism(lx, ly, lz)?;
    let (meso, _) = Mesostructure::generate(&spec, a.seed)?;
    let law = Ldpm2011::with_variants(
        Ldpm2011Params::benchmark_2026(),
        LawVariants {
            crossing_band: a.band,
            ..LawVariants::default()
        },
    )?;
    let model = ldpm::lab::axial::model_from_mesostructure(&meso, law)?;
    let x = model.positions().to_vec();
    let tol = 1e-6 * lz;
    let on = |axis: usize, v: f64| -> Vec<usize> {
        (0..x.len())
            .filter(|&n| (x[n][axis] - v).abs() < tol)
            .collect()
    };
    let (bottom, top) = (on(2, 0.0), on(2, lz));
    // The platens: u_z (and the tilts, or everything when bonded) of the bottom face held, the
    // top face's u_z = −λ mm.
    let mut bcs = BoundaryConditions::new();
    let to_u32 = |v: &[usize]| v.iter().map(|&n| n as u32).collect::<Vec<u32>>();
    let (bottom32, top32) = (to_u32(&bottom), to_u32(&top));
    let hold = Prescribed::Displacement(History::Constant(0.0));
    let push = Prescribed::Displacement(History::Linear { rate: -1.0 });
    let top_uz = if a.sliding {
        bcs.sliding_platen(&bottom32, Dof::Uz, &hold);
        bcs.sliding_platen(&top32, Dof::Uz, &push)
    } else {
        bcs.bonded_platen(&bottom32, Dof::Uz, &hold);
        bcs.bonded_platen(&top32, Dof::Uz, &push)
    };
    if a.sliding {
        // Rigid in-plane motions: two bottom nodes (the first and the farthest from it) held in
        // x, y and twist, as lab::axial.
        let n0 = bottom[0];
        let n1 = *bottom
            .iter()
            .max_by(|&&i, &&j| (x[i] - x[n0]).norm().total_cmp(&(x[j] - x[n0]).norm()))
            .unwrap_or(&n0);
        for n in [n0, n1] {
            for d in [Dof::Ux, Dof::Uy, Dof::Rz] {
                bcs.fix(n as u32, d);
            }
        }
    }
    // Mean lateral expansion: (mean u_x on x = lx − mean u_x on x = 0) / 2 + same in y.
    let mut lateral = Vec::new();
    for (axis, len) in [(0usize, lx), (1, ly)] {
        let (lo, hi) = (on(axis, 0.0), on(axis, len));
        for &n in &hi {
            lateral.push((6 * n + axis, 0.5 / hi.len() as f64));
        }
        for &n in &lo {
            lateral.push((6 * n + axis, -0.5 / lo.len() as f64));
        }
    }
    eprintln!(
        "{}×{}×{} mm, seed {}: {} nodes, {} facets, {} DOFs prescribed; generation {:.1} s",
        lx,
        ly,
        lz,
        a.seed,
        model.n_nodes(),
        model.n_facets(),
        bcs.constraints.len(),
        t0.elapsed().as_secs_f64()
    );
    let control = if a.lateral {
        Control::Indirect(lateral.clone())
    } else {
        Control::LoadFactor
    };
    let opts = QuasiStaticOptions {
        residual_tolerance: a.tol,
        tangent: a.tangent,
        fallback: a.fallback.clone(),
        max_iterations: a.max_iterations,
        damping: a.damping,
        easy_iterations: a.easy_iterations,
        ..Default::default()
    };
    let mut model = model;
    let mut qs = QuasiStatic::new(&mut model, bcs, control, opts)?;
    let area = lx * ly;

    struct Row {
        strain: f64,
        stress: f64,
        lambda: f64,
        control: f64,
        iterations: usize,
        cuts: usize,
        failed: usize,
        late_flips: usize,
    }
    let mut rows: Vec<Row> = Vec::new();
    let mut peak = 0.0f64;
    let t_run = Instant::now();
    let (end, inc) = if a.lateral {
        // The lateral expansion at the end strain is not known beforehand: a generous bound
        // (ν ≈ 0.5 of the axial strain, across the wider side), stopped by the post-peak rule.
        (
            2.0 * a.end_strain * lx.max(ly),
            0.2 * a.inc_strain * lx.max(ly),
        )
    } else {
        (a.end_strain * lz, a.inc_strain * lz)
    };
    let result = qs.run_to_with(&mut model, end, inc, |s| {
        let f: f64 = -top_uz.iter().map(|&i| s.reactions[i]).sum::<f64>();
        let stress = f / area;
        let strain = s.lambda / lz;
        peak = peak.max(stress);
        let late_flips: usize = s.sign_changes.iter().skip(1).sum();
        eprintln!(
            "step {:3} ε {:.6} σ {:7.3} MPa  it {:2} cuts {} failed {} flips {:?} ({:.2} s)",
            s.step,
            strain,
            stress,
            s.iterations,
            s.cuts,
            s.failed_attempts,
            s.sign_changes,
            s.wall_time
        );
        rows.push(Row {
            strain,
            stress,
            lambda: s.lambda,
            control: s.control,
            iterations: s.iterations,
            cuts: s.cuts,
            failed: s.failed_attempts,
            late_flips,
        });
        strain < a.end_strain && !(stress < a.post_peak * peak && stress < peak)
    });
    let wall = t_run.elapsed().as_secs_f64();
    if let Err(e) = &result {
        eprintln!("run ended with: {e}");
    }
    if rows.is_empty() {
        return Err(Error::Invalid("no converged step".into()));
    }
    let ip = (0..rows.len())
        .max_by(|&i, &j| rows[i].stress.total_cmp(&rows[j].stress))
        .unwrap_or(0);
    let mean = |r: &[Row]| {
        if r.is_empty() {
            f64::NAN
        } else {
            r.iter().map(|x| x.iterations as f64).sum::<f64>() / r.len() as f64
        }
    };
    let (pre, post) = (mean(&rows[..=ip]), mean(&rows[ip + 1..]));
    let st = qs.statistics();
    println!(
        "peak {:.3} MPa at ε = {:.4e} (step {} of {}); last σ = {:.3} MPa at ε = {:.4e} ({:.0} % of the peak)",
        rows[ip].stress,
        rows[ip].strain,
        ip + 1,
        rows.len(),
        rows.last().map_or(0.0, |r| r.stress),
        rows.last().map_or(0.0, |r| r.strain),
        100.0 * rows.last().map_or(0.0, |r| r.stress) / rows[ip].stress
    );
    println!(
        "Newton iterations per step: {pre:.2} up to and at the peak ({} steps), {post:.2} after \
         ({} steps); max {}; cuts {} ({} before the peak); failed attempts {}; evaluations {}; \
         factorisations {}; wall {:.1} s (assembly {:.1} s, linear {:.1} s)",
        ip + 1,
        rows.len() - ip - 1,
        rows.iter().map(|r| r.iterations).max().unwrap_or(0),
        st.cuts,
        rows[..=ip].iter().map(|r| r.cuts).sum::<usize>(),
        st.failed_attempts,
        st.evaluations,
        st.factorizations,
        wall,
        st.assembly_time,
        st.linear_time
    );
    let dir = a.out.unwrap_or_else(|| {
        PathBuf::from(format!("out/qs_compression/{lx}x{ly}x{lz}-seed{}", a.seed))
    });
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let path = dir.join("curve.csv");
    let mut f = std::fs::File::create(&path).map_err(|e| Error::io(&path, e))?;
    let mut text = String::from(
        "step,strain,stress_mpa,lambda_mm,control,iterations,cuts,failed_attempts,late_sign_changes\n",
    );
    for (i, r) in rows.iter().enumerate() {
        text.push_str(&format!(
            "{},{:.8e},{:.6},{:.8e},{:.8e},{},{},{},{}\n",
            i + 1,
            r.strain,
            r.stress,
            r.lambda,
            r.control,
            r.iterations,
            r.cuts,
            r.failed,
            r.late_flips
        ));
    }
    f.write_all(text.as_bytes())
        .map_err(|e| Error::io(&path, e))?;
    println!("curve: {}", path.display());
    result.map(|_| ())
}
