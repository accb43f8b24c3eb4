//! [`CsvHistory`]: user-chosen columns of the [`StepContext`] written as CSV rows.

use std::io::Write;

use crate::error::{Error, Result};
use crate::law::FacetLaw;
use crate::mechanics::Dof;
use crate::solver::observer::{Observer, StepContext};

/// An energy of [`crate::solver::Energy`] (N·mm) or its balance error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EnergyColumn {
    /// Kinetic energy, N·mm.
    Kinetic,
    /// Elastic energy of the facets, N·mm.
    Elastic,
    /// Energy dissipated by the facet laws, N·mm.
    Dissipated,
    /// External work (loads and reactions), N·mm.
    ExternalWork,
    /// Internal work of the facet forces, N·mm.
    InternalWork,
    /// Work of the damping forces, N·mm.
    DampingWork,
    /// Relative energy-balance error (dimensionless).
    BalanceError,
}

impl EnergyColumn {
    fn name(self) -> &'static str {
        match self {
            EnergyColumn::Kinetic => "kinetic_energy",
            EnergyColumn::Elastic => "elastic_energy",
            EnergyColumn::Dissipated => "dissipated_energy",
            EnergyColumn::ExternalWork => "external_work",
            EnergyColumn::InternalWork => "internal_work",
            EnergyColumn::DampingWork => "damping_work",
            EnergyColumn::BalanceError => "energy_error",
        }
    }
}

/// One column of a [`CsvHistory`].
#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    /// Step index n (header `step`).
    Step,
    /// Time t_n on the solver's clock, s (header `time`).
    Time,
    /// Time step, s (header `dt`).
    Dt,
    /// An energy (header e.g. `kinetic_energy`).
    Energy(EnergyColumn),
    /// Sum of the reactions of the given constraint indices (order of
    /// [`crate::mechanics::BoundaryConditions::constraints`]), N or N·mm; header `name`.
    ReactionSum {
        /// Column header.
        name: String,
        /// Constraint indices.
        constraints: Vec<usize>,
    },
    /// One DOF of one node, mm or rad; header `node{node}_{ux|uy|uz|rx|ry|rz}`.
    Dof {
        /// Node id.
        node: usize,
        /// Which of its six DOFs.
        dof: Dof,
    },
}

impl Column {
    /// The header of the column.
    pub fn header(&self) -> String {
        match self {
            Column::Step => "step".into(),
            Column::Time => "time".into(),
            Column::Dt => "dt".into(),
            Column::Energy(e) => e.name().into(),
            Column::ReactionSum { name, .. } => name.clone(),
            Column::Dof { node, dof } => {
                const D: [&str; 6] = ["ux", "uy", "uz", "rx", "ry", "rz"];
                format!("node{node}_{}", D[dof.index()])
            }
        }
    }

    fn value<L: FacetLaw>(&self, ctx: &StepContext<'_, L>) -> f64 {
        let e = ctx.energy;
        match self {
            Column::Step => ctx.step as f64,
            Column::Time => ctx.time,
            Column::Dt => ctx.dt,
            Column::Energy(c) => match c {
                EnergyColumn::Kinetic => e.kinetic,
                EnergyColumn::Elastic => e.elastic,
                EnergyColumn::Dissipated => e.dissipated,
                EnergyColumn::ExternalWork => e.external_work,
                EnergyColumn::InternalWork => e.internal_work,
                EnergyColumn::DampingWork => e.damping_work,
                EnergyColumn::BalanceError => e.balance_error(),
            },
            Column::ReactionSum { constraints, .. } => {
                constraints.iter().map(|&i| ctx.reactions[i]).sum()
            }
            Column::Dof { node, dof } => ctx.q[*node][dof.index()],
        }
    }
}

/// Writes a header and then one CSV row of the chosen [`Column`]s every `every` steps to any
/// [`Write`]r (numbers in Rust's shortest round-trip `{:e}` form, so that the bytes are the same
/// on every platform). An I/O error, or a node or constraint index out of range, stops the run;
/// [`CsvHistory::into_inner`] returns it.
///
/// ```
/// use ldpm::solver::{Column, CsvHistory, EnergyColumn};
/// use ldpm::mechanics::Dof;
/// let csv = CsvHistory::new(
///     Vec::<u8>::new(),
///     vec![Column::Time, Column::Energy(EnergyColumn::Kinetic), Column::Dof { node: 3, dof: Dof::Uz }],
///     10,
/// ).unwrap();
/// assert_eq!(csv.header(), "time,kinetic_energy,node3_uz");
/// ```
pub struct CsvHistory<W: Write> {
    out: W,
    columns: Vec<Column>,
    every: usize,
    header_written: bool,
    rows: usize,
    checked: bool,
    err: Option<Error>,
}

impl<W: Write> CsvHistory<W> {
    /// A history of `columns` written to `out` every `every` steps (0 or 1: every step).
    /// Errors: no columns, or a header that is empty or contains a comma, quote or newline.
    pub fn new(out: W, columns: Vec<Column>, every: usize) -> Result<Self> {
        if columns.is_empty() {
            return Err(Error::param(
                "columns",
                "[]",
                "at least one column is needed",
            ));
        }
        for c in &columns {
            let h = c.header();
            if h.is_empty() || h.contains([',', '"', '\n', '\r']) {
                return Err(Error::param(
                    "column name",
                    format!("{h:?}"),
                    "must be non-empty, without commas, quotes or newlines",
                ));
            }
        }
        Ok(CsvHistory {
            out,
            columns,
            every: every.max(1),
            header_written: false,
            rows: 0,
            checked: false,
            err: None,
        })
    }

    /// The header line (without the newline).
    pub fn header(&self) -> String {
        self.columns
            .iter()
            .map(Column::header)
            .collect::<Vec<_>>()
            .join(",")
    }

    /// Data rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Flushes and returns the writer, or the first error met.
    pub fn into_inner(mut self) -> Result<W> {
        if let Some(e) = self.err.take() {
            return Err(e);
        }
        self.out
            .flush()
            .map_err(|e| Error::Invalid(format!("CSV history: {e}")))?;
        Ok(self.out)
    }

    fn check<L: FacetLaw>(&mut self, ctx: &StepContext<'_, L>) -> Result<()> {
        for c in &self.columns {
            match c {
                Column::Dof { node, .. } if *node >= ctx.q.len() => {
                    return Err(Error::param(
                        "Column::Dof node",
                        node,
                        &format!("out of range (the model has {} nodes)", ctx.q.len()),
                    ))
                }
                Column::ReactionSum { name, constraints } => {
                    if let Some(i) = constraints.iter().find(|&&i| i >= ctx.reactions.len()) {
                        return Err(Error::param(
                            &format!("Column::ReactionSum {name} constraint"),
                            i,
                            &format!("out of range ({} constraints)", ctx.reactions.len()),
                        ));
                    }
                }
                _ => {}
            }
        }
        Ok(())
    }

    fn write_row<L: FacetLaw>(&mut self, ctx: &StepContext<'_, L>) -> Result<()> {
        if !self.checked {
            self.check(ctx)?;
            self.checked = true;
        }
        let io = |e: std::io::Error| Error::Invalid(format!("CSV history: {e}"));
        if !self.header_written {
            let h = self.header();
            writeln!(self.out, "{h}").map_err(io)?;
            self.header_written = true;
        }
        let mut line = String::with_capacity(24 * self.columns.len());
        for (i, c) in self.columns.iter().enumerate() {
            if i > 0 {
                line.push(',');
            }
            match c {
                Column::Step => line.push_str(&ctx.step.to_string()),
                _ => line.push_str(&format!("{:e}", c.value(ctx))),
            }
        }
        line.push('\n');
        self.out.write_all(line.as_bytes()).map_err(io)?;
        self.rows += 1;
        Ok(())
    }
}

impl<L: FacetLaw, W: Write> Observer<L> for CsvHistory<W> {
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        if self.err.is_some() || !ctx.step.is_multiple_of(self.every) {
            return;
        }
        if let Err(e) = self.write_row(ctx) {
            self.err = Some(e);
        }
    }

    fn should_stop(&mut self, _ctx: &StepContext<'_, L>) -> bool {
        self.err.is_some()
    }

    fn on_finish(&mut self, _ctx: &StepContext<'_, L>) {
        if let Err(e) = self.out.flush() {
            self.err
                .get_or_insert(Error::Invalid(format!("CSV history: {e}")));
        }
    }
}
