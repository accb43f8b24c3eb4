//! [`VtuSeries`]: VTU frames of the nodes and facets for ParaView, with the `.pvd` collection.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::geometry::Facet;
use crate::io::vtu::{self, VtuEncoding};
use crate::law::FacetLaw;
use crate::math::Vec3;
use crate::mechanics::Model;
use crate::nodes::NodeSet;
use crate::solver::observer::{Observer, StepContext};

/// The law's named fields ([`FacetLaw::fields`], e.g. `crack_opening` mm, `damage`,
/// `dissipated_energy` N/mm) of every facet in the committed states, one vector per field.
pub fn law_fields<L: FacetLaw>(model: &Model<L>) -> Vec<(String, Vec<f64>)> {
    let names = L::fields();
    let states = model.committed_states();
    let mut values = vec![vec![0.0; states.len()]; names.len()];
    let mut buf = vec![0.0; names.len()];
    for (k, s) in states.iter().enumerate() {
        model.law().field_values(model.facet_info(k), s, &mut buf);
        for (v, b) in values.iter_mut().zip(&buf) {
            v[k] = *b;
        }
    }
    names.iter().map(|n| n.to_string()).zip(values).collect()
}

/// Every `every` steps (and once at the end of a run) a frame of two VTU files in `dir`:
/// `frame-NNNNN.vtu`, the nodes with point vectors `displacement` (mm) and `rotation` (rad),
/// and `facets-NNNNN.vtu`, the facets with the law's named fields ([`law_fields`]) and the
/// `traction` vector (MPa, facet frame N, M, L). The collection `frames.pvd` lists both files of
/// every frame with its time; it is rewritten after each frame, so an interrupted run can still
/// be opened in ParaView.
///
/// Times in the PVD are the solver's time divided by [`VtuSeries::time_scale`] (1 by default;
/// √s for the exactly time-scaled runs of [`crate::lab::vibration`]).
///
/// The files are [`VtuEncoding::Compressed`] (zlib-compressed appended binary) unless
/// [`VtuSeries::encoding`] chooses otherwise. Each file is self-contained (its points and
/// cells, then the fields), as ParaView's PVD reader needs: VTK's XML formats have no way to
/// refer to the geometry of another file, so the unchanging facet polygons are repeated in
/// every frame, where compression shrinks them; the binary encodings write the facets with
/// shared vertices ([`vtu::facets_grid_shared`]: the same triangles and cell data, 6–7 times
/// fewer points), the ASCII one as before with three points per facet
/// (docs/performance.md, "Ninth session: VTU output").
///
/// The facets' unchanging cell data (`area`, `projected_area` mm², `nodes`, `tet`, `normal`) is
/// written once, in the first frame's `facets-00000.vtu`; the later binary frames carry the
/// triangles and the fields that change ([`vtu::facets_grid_shared_bare`]), a third smaller
/// (docs/performance.md, "Fourteenth session"). In ParaView, open `facets-00000.vtu` beside
/// the series for those fields (or combine them with the *Append Attributes* filter).
/// [`VtuSeries::static_fields_every_frame`] writes them in every frame, as before; the ASCII
/// encoding always does.
///
/// Errors (a file that cannot be written, a model that does not match the node set or the
/// facets) stop the run; [`VtuSeries::finish`] returns them.
pub struct VtuSeries<'a> {
    nodes: &'a NodeSet,
    facets: &'a [Facet],
    dir: PathBuf,
    every: usize,
    every_time: Option<f64>,
    next_time: f64,
    time_scale: f64,
    encoding: VtuEncoding,
    /// The unchanging part of the frames, built at the first frame: the nodes with their
    /// diameters, the facets with their geometry and static cell data, and (binary encodings)
    /// the facets' geometry alone for the later frames.
    templates: Option<(vtu::VtuWriter, vtu::VtuWriter, Option<vtu::VtuWriter>)>,
    /// Whether every frame carries the facets' static cell data (else the first only).
    static_every_frame: bool,
    entries: Vec<(f64, String)>,
    last_step: Option<usize>,
    err: Option<Error>,
}

/// Key of the next frame time (s, solver clock) in a checkpoint's observer state.
const NEXT_TIME_KEY: &str = "vtu_series_next_time";

impl<'a> VtuSeries<'a> {
    /// A series into `dir` (created if missing) of the nodes and facets of a mesostructure,
    /// a frame every `every` steps (0: only the final frame).
    pub fn new(dir: &Path, nodes: &'a NodeSet, facets: &'a [Facet], every: usize) -> Result<Self> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        Ok(VtuSeries {
            nodes,
            facets,
            dir: dir.to_path_buf(),
            every,
            every_time: None,
            next_time: 0.0,
            time_scale: 1.0,
            encoding: VtuEncoding::default(),
            templates: None,
            static_every_frame: false,
            entries: Vec::new(),
            last_step: None,
            err: None,
        })
    }

    /// Schedules the frames by time instead of steps: a frame at the first step at or after
    /// every multiple of `interval` (s on the solver's clock, > 0), and one at the end.
    pub fn every_time(mut self, interval: f64) -> Result<Self> {
        crate::error::check_positive("interval", interval)?;
        self.every_time = Some(interval);
        self.next_time = 0.0;
        Ok(self)
    }

    /// Reports the times as solver time / `scale` (scale > 0, finite).
    pub fn time_scale(mut self, scale: f64) -> Result<Self> {
        crate::error::check_positive("time_scale", scale)?;
        self.time_scale = scale;
        Ok(self)
    }

    /// Writes the files in `encoding` (default [`VtuEncoding::Compressed`]).
    pub fn encoding(mut self, encoding: VtuEncoding) -> Self {
        self.encoding = encoding;
        self.templates = None;
        self
    }

    /// Writes the facets' static cell data (`area`, `projected_area`, `nodes`, `tet`,
    /// `normal`) in every frame (`true`), not only in the first (`false`, the default): larger
    /// files, each frame complete in itself.
    pub fn static_fields_every_frame(mut self, every: bool) -> Self {
        self.static_every_frame = every;
        self.templates = None;
        self
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.entries.len() / 2
    }

    /// The PVD file, `dir/frames.pvd`.
    pub fn pvd_path(&self) -> PathBuf {
        self.dir.join("frames.pvd")
    }

    /// The `(time, file name)` entries of the PVD so far (two per frame: nodes, facets).
    pub fn entries(&self) -> &[(f64, String)] {
        &self.entries
    }

    /// Every file written: the VTU files of all frames in order, then the PVD.
    pub fn files(&self) -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = self.entries.iter().map(|(_, f)| self.dir.join(f)).collect();
        if !self.entries.is_empty() {
            v.push(self.pvd_path());
        }
        v
    }

    /// The files written, or the first error met.
    pub fn finish(self) -> Result<Vec<PathBuf>> {
        match self.err {
            Some(e) => Err(e),
            None => Ok(self.files()),
        }
    }

    /// Writes one frame of the state in `ctx` now (and rewrites the PVD).
    pub fn write_frame<L: FacetLaw>(&mut self, ctx: &StepContext<'_, L>) -> Result<()> {
        let model = ctx.model;
        if ctx.q.len() != self.nodes.len() || model.n_facets() != self.facets.len() {
            return Err(Error::Invalid(format!(
                "VtuSeries: the model has {} nodes and {} facets, the series {} and {}",
                ctx.q.len(),
                model.n_facets(),
                self.nodes.len(),
                self.facets.len()
            )));
        }
        let k = self.frames();
        let name = format!("frame-{k:05}.vtu");
        let facets = format!("facets-{k:05}.vtu");
        if self.templates.is_none() {
            // ASCII frames keep the text files of before (three own points per facet); the
            // binary ones share the facet vertices (vtu::facets_grid_shared).
            let (facets, bare) = match self.encoding {
                VtuEncoding::Ascii => (vtu::facets_grid(self.facets, &[])?, None),
                _ if self.static_every_frame => (vtu::facets_grid_shared(self.facets, &[])?, None),
                _ => (
                    vtu::facets_grid_shared(self.facets, &[])?,
                    Some(vtu::facets_grid_shared_bare(self.facets, &[])?),
                ),
            };
            self.templates = Some((vtu::particles_grid(self.nodes)?, facets, bare));
        }
        let (nodes_grid, full, bare) = self.templates.as_ref().expect("built above");
        // Frame 0 carries the static data; a resumed series (k > 0) has it in its frame 0.
        let facets_grid = match bare {
            Some(b) if k > 0 => b,
            _ => full,
        };
        let mut g = nodes_grid.clone();
        let u: Vec<Vec3> = ctx.q.iter().map(|q| Vec3::new(q[0], q[1], q[2])).collect();
        let th: Vec<Vec3> = ctx.q.iter().map(|q| Vec3::new(q[3], q[4], q[5])).collect();
        g.point_vectors("displacement", &u)?;
        g.point_vectors("rotation", &th)?;
        g.write_with(self.dir.join(&name), self.encoding)?;
        let values = law_fields(model);
        let tractions: Vec<Vec3> = (0..model.n_facets()).map(|k| model.traction(k)).collect();
        let mut f = facets_grid.clone();
        for (n, v) in &values {
            f.cell_scalars(n, v)?;
        }
        f.cell_vectors("traction", &tractions)?;
        f.write_with(self.dir.join(&facets), self.encoding)?;
        let t = ctx.time / self.time_scale;
        self.entries.push((t, name));
        self.entries.push((t, facets));
        self.last_step = Some(ctx.step);
        vtu::write_pvd(self.pvd_path(), &self.entries)
    }

    fn frame<L: FacetLaw>(&mut self, ctx: &StepContext<'_, L>) {
        if self.err.is_none() {
            if let Err(e) = self.write_frame(ctx) {
                self.err = Some(e);
            }
        }
    }
}

impl<L: FacetLaw> Observer<L> for VtuSeries<'_> {
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        match self.every_time {
            Some(dt) => {
                if ctx.time >= self.next_time {
                    self.frame(ctx);
                    self.next_time = ((ctx.time / dt).floor() + 1.0) * dt;
                }
            }
            None => {
                if self.every > 0 && ctx.step.is_multiple_of(self.every) {
                    self.frame(ctx);
                }
            }
        }
    }

    fn should_stop(&mut self, _ctx: &StepContext<'_, L>) -> bool {
        self.err.is_some()
    }

    fn on_finish(&mut self, ctx: &StepContext<'_, L>) {
        if self.last_step != Some(ctx.step) {
            self.frame(ctx);
        }
    }

    /// A resumed run continues the series in its directory: the frames of `frames.pvd` up to
    /// the checkpoint's last step (`ctx`) are kept and numbered on; those an interrupted run
    /// wrote after it are written again. The next frame time of a time schedule comes from the
    /// checkpoint ([`Observer::save_state`], restored before this call).
    fn on_resume(&mut self, ctx: &StepContext<'_, L>) {
        let path = self.pvd_path();
        let entries = if path.exists() {
            match vtu::read_pvd(&path) {
                Ok(e) => e,
                Err(e) => {
                    self.err = Some(e);
                    return;
                }
            }
        } else {
            Vec::new()
        };
        let t = ctx.time / self.time_scale;
        self.entries = entries.into_iter().filter(|(te, _)| *te <= t).collect();
        self.last_step = match self.entries.last() {
            Some((te, _)) if *te == t => Some(ctx.step),
            _ => None,
        };
    }

    fn save_state(&self, state: &mut crate::solver::ObserverState) {
        if self.every_time.is_some() {
            state.insert(NEXT_TIME_KEY.into(), self.next_time.into());
        }
    }

    fn restore_state(&mut self, state: &crate::solver::ObserverState) {
        if let Some(t) = state.get(NEXT_TIME_KEY).and_then(|v| v.as_f64()) {
            self.next_time = t;
        }
    }
}
