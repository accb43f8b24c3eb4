//! The built-in solver observers: CSV history columns, the VTU/PVD series, composition.
//!
//! References are the run's own definitions (the clock t_n = n·Δt, the prescribed platen
//! motion u = v·t, the schedule of frames), checked against what the files contain.

mod common;
use common::*;

use ldpm::law::Elastic;
use ldpm::math::{Vec3, Vec6};
use ldpm::mechanics::{BoundaryConditions, Dof, History, Model};
use ldpm::nodes::NodeSet;
use ldpm::solver::{
    Column, CsvHistory, EnergyColumn, EnergyRecorder, Explicit, ExplicitOptions, Observer,
    StepContext, VtuSeries,
};

const H: f64 = 4.0;
const V: f64 = 2.0; // mm/s

/// A 2×2×3 box: bottom fixed, top u_z at constant velocity V. Returns the model, the solver,
/// the top node ids and the indices of their u_z constraints.
fn bar() -> (Model<Elastic>, Explicit, Vec<usize>, Vec<usize>) {
    let mut model = box_model(Elastic::new(30_000.0, 0.25).unwrap(), [2, 2, 3], H, 0.1, 5);
    let mut bcs = BoundaryConditions::new();
    for n in nodes_at(&model, 2, 0.0) {
        bcs.fix_nodes(&[n as u32]);
    }
    let top = nodes_at(&model, 2, 3.0 * H);
    let mut idx = Vec::new();
    for &n in &top {
        idx.push(bcs.velocity(n as u32, Dof::Uz, History::Constant(V)));
    }
    let run = Explicit::new(&mut model, bcs, ExplicitOptions::default()).unwrap();
    (model, run, top, idx)
}

fn node_set(model: &Model<Elastic>) -> NodeSet {
    NodeSet {
        positions: model.positions().to_vec(),
        diameters: vec![0.0; model.n_nodes()],
        n_surface: model.n_nodes(),
        d0: 1.0,
    }
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("ldpm-obs-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn csv_history_writes_the_chosen_columns_every_k_steps() {
    let (mut model, mut run, top, idx) = bar();
    let dt = run.dt();
    let columns = vec![
        Column::Step,
        Column::Time,
        Column::Energy(EnergyColumn::Kinetic),
        Column::ReactionSum {
            name: "top_force".into(),
            constraints: idx.clone(),
        },
        Column::Dof {
            node: top[0],
            dof: Dof::Uz,
        },
    ];
    let mut csv = CsvHistory::new(Vec::new(), columns, 5).unwrap();
    let mut energy = EnergyRecorder {
        every: 5,
        rows: Vec::new(),
    };
    run.run(&mut model, 23, &mut (&mut csv, &mut energy))
        .unwrap();
    assert_eq!(csv.rows(), 5);
    let text = String::from_utf8(csv.into_inner().unwrap()).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        format!("step,time,kinetic_energy,top_force,node{}_uz", top[0])
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 5);
    for (k, r) in rows.iter().enumerate() {
        let n = 5 * k;
        assert_eq!(r[0], n as f64);
        assert_eq!(r[1], n as f64 * dt);
        // The kinetic energy of the same steps as the EnergyRecorder's.
        assert_eq!(energy.rows[k].0, n);
        assert_eq!(r[2], energy.rows[k].2.kinetic);
        // The prescribed platen motion u_z = V t_n.
        assert!((r[4] - V * n as f64 * dt).abs() <= 1e-12 * (1.0 + V * n as f64 * dt));
        // Pulling the top up: the platen pulls the nodes up (reaction > 0 after the start).
        if n > 0 {
            assert!(r[3] > 0.0, "top reaction {} at step {n}", r[3]);
        }
    }
    // The last row's reaction is the sum of the reactions at step 20 (a fresh run to 21 steps).
    let (mut m2, mut r2, _, idx2) = bar();
    r2.run(&mut m2, 21, &mut ()).unwrap();
    let sum: f64 = idx2.iter().map(|&i| r2.reactions()[i]).sum();
    assert_eq!(rows[4][3], sum);
}

#[test]
fn csv_history_rejects_bad_columns_and_indices() {
    assert!(CsvHistory::new(Vec::new(), vec![], 1).is_err());
    let bad = Column::ReactionSum {
        name: "a,b".into(),
        constraints: vec![],
    };
    assert!(CsvHistory::new(Vec::new(), vec![bad], 1).is_err());
    let (mut model, mut run, _, _) = bar();
    let mut csv = CsvHistory::new(
        Vec::new(),
        vec![Column::Dof {
            node: 1_000_000,
            dof: Dof::Ux,
        }],
        1,
    )
    .unwrap();
    let s = run.run(&mut model, 10, &mut csv).unwrap();
    // The error stops the run at its first step and is returned by into_inner.
    assert_eq!(s.steps, 1);
    let e = csv.into_inner().unwrap_err().to_string();
    assert!(e.contains("1000000"), "{e}");
}

/// `(timestep, file)` of every `<DataSet>` of a PVD file.
fn pvd_entries(path: &std::path::Path) -> Vec<(f64, String)> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .filter(|l| l.contains("<DataSet"))
        .map(|l| {
            let attr = |name: &str| {
                let i = l.find(&format!("{name}=\"")).unwrap() + name.len() + 2;
                let j = i + l[i..].find('"').unwrap();
                l[i..j].to_string()
            };
            (attr("timestep").parse().unwrap(), attr("file"))
        })
        .collect()
}

#[test]
fn vtu_series_pvd_lists_every_frame_with_its_time() {
    let (mut model, mut run, _, _) = bar();
    let dt = run.dt();
    let nodes = node_set(&model);
    let facets = lattice::all_facets(model.positions(), model.tets());
    let dir = tmp("series");
    let mut series = VtuSeries::new(&dir, &nodes, &facets, 10).unwrap();
    run.run(&mut model, 25, &mut series).unwrap();
    assert_eq!(series.frames(), 4);
    let files = series.finish().unwrap();
    assert_eq!(files.len(), 9);
    assert!(files.last().unwrap().ends_with("frames.pvd"));
    let entries = pvd_entries(&dir.join("frames.pvd"));
    // Steps 0, 10, 20 and the last step of the run (24); nodes and facets at each.
    let steps = [0usize, 10, 20, 24];
    assert_eq!(entries.len(), 2 * steps.len());
    for (k, &n) in steps.iter().enumerate() {
        for (j, stem) in ["frame", "facets"].iter().enumerate() {
            let (t, f) = &entries[2 * k + j];
            assert_eq!(*f, format!("{stem}-{k:05}.vtu"));
            assert!(
                (t - n as f64 * dt).abs() <= 1e-12 * dt * (n as f64 + 1.0),
                "{t}"
            );
            assert!(dir.join(f).is_file());
        }
    }
    // The facet files carry the traction; the node files displacement and rotation. The
    // files are compressed binary by default: the XML before the appended data names them.
    let head = |f: &str| {
        let b = std::fs::read(dir.join(f)).unwrap();
        let at = b
            .windows(13)
            .position(|w| w == b"<AppendedData")
            .expect("appended data");
        String::from_utf8(b[..at].to_vec()).unwrap()
    };
    let fac = head("facets-00003.vtu");
    assert!(fac.contains("compressor=\"vtkZLibDataCompressor\""));
    assert!(fac.contains("Name=\"traction\""));
    let nod = head("frame-00003.vtu");
    assert!(nod.contains("Name=\"displacement\"") && nod.contains("Name=\"rotation\""));
}

#[test]
fn static_facet_data_is_written_once_unless_asked_for_every_frame() {
    // The facets' unchanging cell data is in the first frame only; every frame has the same
    // points and cells and the changing fields. With static_fields_every_frame(true) every
    // frame is complete, and its changing fields are the same bytes.
    let names = |b: &[u8]| -> Vec<String> {
        let at = b
            .windows(13)
            .position(|w| w == b"<AppendedData")
            .expect("appended data");
        let head = String::from_utf8(b[..at].to_vec()).unwrap();
        head.split("Name=\"")
            .skip(1)
            .map(|c| c[..c.find('"').unwrap()].to_string())
            .collect()
    };
    let stat = ["area", "projected_area", "nodes", "tet", "normal"];
    let mut sizes = Vec::new();
    for every in [false, true] {
        let (mut model, mut run, _, _) = bar();
        let nodes = node_set(&model);
        let facets = lattice::all_facets(model.positions(), model.tets());
        let dir = tmp(&format!("static-{every}"));
        let mut series = VtuSeries::new(&dir, &nodes, &facets, 10)
            .unwrap()
            .static_fields_every_frame(every);
        run.run(&mut model, 25, &mut series).unwrap();
        series.finish().unwrap();
        let first = names(&std::fs::read(dir.join("facets-00000.vtu")).unwrap());
        for s in stat {
            assert!(first.iter().any(|n| n == s), "frame 0 lacks {s}: {first:?}");
        }
        for k in 1..4 {
            let b = std::fs::read(dir.join(format!("facets-{k:05}.vtu"))).unwrap();
            let later = names(&b);
            for s in stat {
                assert_eq!(later.iter().any(|n| n == s), every, "frame {k}, {s}");
            }
            for s in ["Points", "connectivity", "offsets", "types", "traction"] {
                assert!(
                    later.iter().any(|n| n == s),
                    "frame {k} lacks {s}: {later:?}"
                );
            }
            sizes.push((every, b.len()));
        }
    }
    // The later frames are smaller without the static data.
    for k in 0..3 {
        assert!(sizes[k].1 < sizes[k + 3].1, "{sizes:?}");
    }
}

#[test]
fn an_ascii_series_is_text() {
    let (mut model, mut run, _, _) = bar();
    let nodes = node_set(&model);
    let facets = lattice::all_facets(model.positions(), model.tets());
    let dir = tmp("series-ascii");
    let mut series = VtuSeries::new(&dir, &nodes, &facets, 10)
        .unwrap()
        .encoding(ldpm::io::vtu::VtuEncoding::Ascii);
    run.run(&mut model, 12, &mut series).unwrap();
    let files = series.finish().unwrap();
    assert_eq!(files.len(), 2 * 3 + 1);
    let fac = std::fs::read_to_string(dir.join("facets-00001.vtu")).unwrap();
    assert!(fac.contains("Name=\"traction\" NumberOfComponents=\"3\" format=\"ascii\""));
    let nod = std::fs::read_to_string(dir.join("frame-00002.vtu")).unwrap();
    assert!(nod.contains("Name=\"displacement\"") && !nod.contains("AppendedData"));
}

#[test]
fn an_interrupted_series_is_still_a_valid_collection() {
    // Steps driven one by one and never finished: the PVD lists the frames written so far.
    let (mut model, mut run, _, _) = bar();
    let dt = run.dt();
    let nodes = node_set(&model);
    let facets = lattice::all_facets(model.positions(), model.tets());
    let dir = tmp("interrupted");
    let mut series = VtuSeries::new(&dir, &nodes, &facets, 0)
        .unwrap()
        .every_time(7.5 * dt)
        .unwrap()
        .time_scale(2.0)
        .unwrap();
    for _ in 0..20 {
        run.step(&mut model, &mut series).unwrap();
    }
    // Frames at the first steps at or after 0, 7.5Δt, 15Δt: steps 0, 8, 15; times halved.
    let entries = pvd_entries(&dir.join("frames.pvd"));
    let times: Vec<f64> = entries.iter().step_by(2).map(|e| e.0).collect();
    let want = [0.0, 4.0 * dt, 7.5 * dt];
    assert_eq!(times.len(), want.len(), "{times:?}");
    for (t, w) in times.iter().zip(want) {
        assert!((t - w).abs() <= 1e-12 * dt, "{t} vs {w}");
    }
    assert!(VtuSeries::new(&dir, &nodes, &facets, 1)
        .unwrap()
        .time_scale(0.0)
        .is_err());
}

/// Stops the run after step `at`.
struct StopAt(usize);

impl<L: ldpm::law::FacetLaw> ldpm::solver::Observer<L> for StopAt {
    fn should_stop(&mut self, ctx: &ldpm::solver::StepContext<'_, L>) -> bool {
        ctx.step >= self.0
    }
}

#[test]
fn composed_observers_all_see_every_step_and_either_can_stop() {
    let (mut model, mut run, _, _) = bar();
    let mut csv = CsvHistory::new(Vec::new(), vec![Column::Step], 1).unwrap();
    let mut none: Option<EnergyRecorder> = None;
    let mut rec = Some(EnergyRecorder {
        every: 1,
        rows: Vec::new(),
    });
    // The stopper comes first: the later observers still see the step it stops at.
    let s = run
        .run(
            &mut model,
            100,
            &mut (StopAt(6), (&mut csv, &mut none), &mut rec),
        )
        .unwrap();
    assert_eq!(s.steps, 7);
    assert_eq!(csv.rows(), 7);
    assert_eq!(rec.unwrap().rows.len(), 7);
    let text = String::from_utf8(csv.into_inner().unwrap()).unwrap();
    assert_eq!(text.lines().last(), Some("6"));
}

#[test]
fn progress_follows_the_solver_clock() {
    use std::cell::RefCell;
    use std::rc::Rc;
    let (mut model, mut run, _, _) = bar();
    let end = 40.0 * run.dt();
    let reports = Rc::new(RefCell::new(Vec::new()));
    let r2 = reports.clone();
    // A fake clock: every read advances 1 ms.
    let mut t = 0.0;
    let mut p = ldpm::solver::Progress::new(end, 0, move |r| r2.borrow_mut().push(*r))
        .unwrap()
        .with_clock(move || {
            t += 1e-3;
            t
        });
    run.run_until(&mut model, end, &mut p).unwrap();
    drop(p);
    let reports = reports.borrow();
    // One report per step (interval 0) and the final one.
    assert_eq!(reports.len(), 41);
    for (n, r) in reports[..40].iter().enumerate() {
        assert_eq!(r.step, n);
        assert!((r.fraction - n as f64 / 40.0).abs() < 1e-12);
    }
    for w in reports[1..].windows(2) {
        assert!(w[1].eta.unwrap() <= w[0].eta.unwrap());
    }
    // The final report names the last step taken (the on_finish context is step 39's).
    assert!(reports[40].finished && reports[40].step == 39);
}

/// One observer context, copied.
#[derive(Clone, Debug, PartialEq)]
struct Snapshot {
    step: usize,
    time: f64,
    q: Vec<Vec6>,
    v: Vec<Vec6>,
    f_int: Vec<Vec6>,
    reactions: Vec<f64>,
    strains: Vec<[f64; 3]>,
    tractions: Vec<Vec3>,
    energy: ldpm::solver::Energy,
}

impl Snapshot {
    fn of(ctx: &StepContext<'_, Elastic>) -> Self {
        let m = ctx.model;
        Snapshot {
            step: ctx.step,
            time: ctx.time,
            q: ctx.q.to_vec(),
            v: ctx.v.to_vec(),
            f_int: ctx.f_int.to_vec(),
            reactions: ctx.reactions.to_vec(),
            strains: m.committed_strains().to_vec(),
            tractions: (0..m.n_facets()).map(|k| m.traction(k)).collect(),
            energy: *ctx.energy,
        }
    }
}

/// Keeps the contexts of `on_start`, the last `on_step` and `on_finish`.
#[derive(Default)]
struct Contexts {
    start: Option<Snapshot>,
    last_step: Option<Snapshot>,
    finish: Option<Snapshot>,
    stop_at: Option<usize>,
}

impl Observer<Elastic> for Contexts {
    fn on_start(&mut self, ctx: &StepContext<'_, Elastic>) {
        self.start = Some(Snapshot::of(ctx));
    }
    fn on_step(&mut self, ctx: &StepContext<'_, Elastic>) {
        self.last_step = Some(Snapshot::of(ctx));
    }
    fn should_stop(&mut self, ctx: &StepContext<'_, Elastic>) -> bool {
        self.stop_at == Some(ctx.step)
    }
    fn on_finish(&mut self, ctx: &StepContext<'_, Elastic>) {
        self.finish = Some(Snapshot::of(ctx));
    }
}

#[test]
fn on_finish_sees_the_last_steps_consistent_state() {
    let (mut model, mut run, _, idx) = bar();
    let dt = run.dt();
    let mut c = Contexts::default();
    run.run(&mut model, 17, &mut c).unwrap();
    let (last, fin) = (c.last_step.unwrap(), c.finish.unwrap());
    // Field by field the state that step 16's on_step saw, bit for bit.
    assert_eq!(fin, last);
    assert_eq!(fin.step, 16);
    assert_eq!(fin.time, 16.0 * dt);
    // One consistent state: F_int and the committed strains belong to the context's Q (a
    // fresh evaluation at q gives the same bits), the reactions to that step.
    let mut fresh = model.clone();
    let mut f = vec![Vec6::zeros(); fresh.n_nodes()];
    fresh.internal_forces(&fin.q, &mut f).unwrap();
    assert_eq!(f, fin.f_int);
    assert_eq!(fresh.strains(), &fin.strains[..]);
    assert_eq!(&fin.reactions[..], run.reactions());
    // The top platen moves at V: its reactions belong to u_z = V·t_16.
    let top = run.boundary_conditions().constraints[idx[0]].node as usize;
    assert!((fin.q[top][2] - V * fin.time).abs() < 1e-12);
    // The solver has moved on to Q^17.
    assert!((run.q()[top][2] - V * 17.0 * dt).abs() < 1e-12);
    // A run stopped by an observer finishes with the step at which it asked to stop.
    let (mut model, mut run, _, _) = bar();
    let mut c = Contexts {
        stop_at: Some(5),
        ..Contexts::default()
    };
    run.run(&mut model, 100, &mut c).unwrap();
    assert_eq!(run.steps(), 6);
    assert_eq!(c.finish.as_ref().unwrap().step, 5);
    assert_eq!(c.finish, c.last_step);
}

#[test]
fn on_start_sees_the_initial_state_or_the_state_a_run_continues_from() {
    let (mut model, mut run, _, _) = bar();
    let mut c = Contexts::default();
    run.run(&mut model, 0, &mut c).unwrap();
    let s = c.start.clone().unwrap();
    assert_eq!(s.step, 0);
    assert_eq!(s.time, 0.0);
    assert!(s.q.iter().chain(&s.f_int).all(|x| *x == Vec6::zeros()));
    assert!(s.reactions.iter().all(|r| *r == 0.0));
    // No step taken: the run finishes where it started.
    assert_eq!(c.finish, c.start);
    run.run(&mut model, 9, &mut c).unwrap();
    let first = c.finish.clone().unwrap();
    let mut d = Contexts::default();
    run.run(&mut model, 4, &mut d).unwrap();
    // The second run starts from the first one's last step.
    assert_eq!(d.start.unwrap(), first);
    assert_eq!(first.step, 8);
    assert_eq!(d.finish.unwrap().step, 12);
}

#[test]
fn the_final_vtu_frame_is_the_last_steps_state() {
    // Series A writes only the final frame (on_finish); observer B writes the frame of the
    // last step from its on_step: the files are byte-identical.
    struct AtStep<'a> {
        series: VtuSeries<'a>,
        step: usize,
    }
    impl Observer<Elastic> for AtStep<'_> {
        fn on_step(&mut self, ctx: &StepContext<'_, Elastic>) {
            if ctx.step == self.step {
                self.series.write_frame(ctx).unwrap();
            }
        }
    }
    let (mut model, mut run, _, _) = bar();
    let nodes = node_set(&model);
    let facets = lattice::all_facets(model.positions(), model.tets());
    let (da, db) = (tmp("final-a"), tmp("final-b"));
    let mut a = VtuSeries::new(&da, &nodes, &facets, 0).unwrap();
    let mut b = AtStep {
        series: VtuSeries::new(&db, &nodes, &facets, 0).unwrap(),
        step: 12,
    };
    run.run(&mut model, 13, &mut (&mut a, &mut b)).unwrap();
    assert_eq!(a.frames(), 1);
    assert_eq!(b.series.frames(), 1);
    for f in ["frame-00000.vtu", "facets-00000.vtu", "frames.pvd"] {
        let (x, y) = (
            std::fs::read(da.join(f)).unwrap(),
            std::fs::read(db.join(f)).unwrap(),
        );
        assert!(x == y, "{f} differs");
    }
}
