//! The typed run directory: one serde struct per row of every table and one
//! per summary (README, "The run directory"; docs/architecture.md).
//!
//! The writers of the experiments and the readers of the measurements use
//! the same structs, so a column is added in one place and the compiler
//! finds every row that must fill it. A row type knows its file name and
//! its header ([`Row`]); [`RowWriter`] appends rows in the byte format of
//! [`CsvTable`] and [`read_rows`] reads them back by column name.
//!
//! A run directory records [`SCHEMA_VERSION`] in its `summary.json`
//! (`schema_version`). Directories written before the field existed have
//! the layout of version 1 and read as such; a newer version than this
//! build knows is refused ([`check_version`]).

use std::io;
use std::path::Path;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Deserializer, Serialize};
use shatter_core::events::{BreakEvent, BreakMode};
/// The types of [`FbmSummary`]'s fields, for readers that match on them.
pub use shatter_fbm::{Sharing, Thresholds};

use crate::rundir::{CsvTable, Field};

/// The layout of the run directory this build writes and reads.
///
/// History: 1 — the layout of 2026-12 (summaries, `breaks.csv`,
/// `timeseries.csv`, `fragments.csv`, …), the first to carry the number.
pub const SCHEMA_VERSION: u32 = 1;

/// `schema_version` of a summary written before the field existed.
fn unversioned() -> u32 {
    1
}

/// Why a run-directory file cannot be read as its schema says.
#[derive(Debug, thiserror::Error)]
pub enum SchemaError {
    /// The file was written by a newer shatter.
    #[error(
        "{path}: run-directory schema version {found}, but this shatter reads versions up to {SCHEMA_VERSION}; use a newer shatter"
    )]
    Version {
        /// The file.
        path: String,
        /// Its `schema_version`.
        found: u32,
    },
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
    /// The file does not hold what its schema says.
    #[error("{path}: {reason}")]
    Format {
        /// The file.
        path: String,
        /// What is wrong, with the row or key where known.
        reason: String,
    },
}

/// Refuses a schema version newer than [`SCHEMA_VERSION`].
pub fn check_version(path: &Path, found: u32) -> Result<(), SchemaError> {
    if found > SCHEMA_VERSION {
        return Err(SchemaError::Version {
            path: path.display().to_string(),
            found,
        });
    }
    Ok(())
}

/// A value of a table cell.
pub trait Cell {
    /// The cell as a [`Field`] of [`CsvTable::row`].
    fn field(&self) -> Field<'_>;
}

impl Cell for f64 {
    fn field(&self) -> Field<'_> {
        Field::F64(*self)
    }
}

impl Cell for u64 {
    fn field(&self) -> Field<'_> {
        Field::U64(*self)
    }
}

impl Cell for u32 {
    fn field(&self) -> Field<'_> {
        Field::U64((*self).into())
    }
}

impl Cell for bool {
    fn field(&self) -> Field<'_> {
        Field::Bool(*self)
    }
}

impl Cell for BreakMode {
    fn field(&self) -> Field<'_> {
        Field::Str(self.as_str())
    }
}

impl Cell for String {
    fn field(&self) -> Field<'_> {
        Field::Str(self)
    }
}

/// One row of a run-directory table.
pub trait Row: Serialize + DeserializeOwned {
    /// The table's file name in the run directory.
    const FILE: &'static str;
    /// Its header: the field names, in order.
    const HEADER: &'static [&'static str];
    /// Hands the cells to `f`, in header order.
    fn cells(&self, f: &mut dyn FnMut(Field<'_>));
}

/// Whether `header` holds `name`; evaluated when compiling by [`column!`].
pub const fn has_column(header: &[&str], name: &str) -> bool {
    let name = name.as_bytes();
    let mut k = 0;
    while k < header.len() {
        let h = header[k].as_bytes();
        if h.len() == name.len() {
            let mut i = 0;
            while i < h.len() && h[i] == name[i] {
                i += 1;
            }
            if i == h.len() {
                return true;
            }
        }
        k += 1;
    }
    false
}

/// The name of a column of a row type, checked by the compiler:
/// `column!(FragmentRow, "mass")` is `"mass"`, and a name that is not a field
/// of `FragmentRow` does not compile. For readers that take a few columns of
/// a table whose copies may be thinned (the light copy of `shatter collect
/// --export-masses` keeps `fragment,particles,mass` of `fragments.csv`), so
/// that reading whole rows with [`read_rows`] would refuse them.
///
/// ```
/// use shatter_io::schema::FragmentRow;
/// assert_eq!(shatter_io::column!(FragmentRow, "mass"), "mass");
/// ```
///
/// ```compile_fail
/// use shatter_io::schema::FragmentRow;
/// let _ = shatter_io::column!(FragmentRow, "weight");
/// ```
#[macro_export]
macro_rules! column {
    ($row:ty, $name:literal) => {{
        const {
            assert!(
                $crate::schema::has_column(<$row as $crate::schema::Row>::HEADER, $name),
                concat!("no column `", $name, "` in ", stringify!($row))
            )
        };
        $name
    }};
}

/// Declares row structs: fields, serde derives, file name and header.
macro_rules! rows {
    ($(
        $(#[$meta:meta])*
        pub struct $name:ident in $file:literal {
            $( $(#[$fmeta:meta])* pub $field:ident: $ty:ty, )*
        }
    )*) => {$(
        $(#[$meta])*
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        pub struct $name {
            $( $(#[$fmeta])* pub $field: $ty, )*
        }

        impl Row for $name {
            const FILE: &'static str = $file;
            const HEADER: &'static [&'static str] = &[$(stringify!($field)),*];
            fn cells(&self, f: &mut dyn FnMut(Field<'_>)) {
                $( f(Cell::field(&self.$field)); )*
            }
        }
    )*};
}

rows! {
    /// One beam break of an impact (docs/model.md §1.2): step and time,
    /// the beam and its particles, the midpoint (m), the deformation at the
    /// break and which term of the rule dominated, and the elastic energy
    /// lost with it (J).
    pub struct BreakRow in "breaks.csv" {
        pub step: u64,
        pub time: f64,
        pub beam: u32,
        pub i: u32,
        pub j: u32,
        pub x: f64,
        pub y: f64,
        pub z: f64,
        pub strain: f64,
        pub theta_i: f64,
        pub theta_j: f64,
        pub mode: BreakMode,
        pub energy: f64,
    }

    /// One beam break of a bend run: the columns of [`BreakRow`] and the
    /// height of the beam along the interface (m; NaN off the interface).
    pub struct BendBreakRow in "breaks.csv" {
        pub step: u64,
        pub time: f64,
        pub beam: u32,
        pub i: u32,
        pub j: u32,
        pub x: f64,
        pub y: f64,
        pub z: f64,
        pub strain: f64,
        pub theta_i: f64,
        pub theta_j: f64,
        pub mode: BreakMode,
        pub energy: f64,
        pub y_interface: f64,
    }

    /// One sample of an impact in time (energies in J, force in N).
    pub struct ImpactTimeseriesRow in "timeseries.csv" {
        pub step: u64,
        pub time: f64,
        pub damage: f64,
        pub broken_beams: u64,
        pub kinetic_energy: f64,
        pub elastic_energy: f64,
        pub dissipated_energy: f64,
        pub released_energy: f64,
        pub plate_force: f64,
        pub cm_velocity_z: f64,
        pub compression: f64,
        pub damage_initial: f64,
        pub beams: u64,
        pub healed_beams: u64,
    }

    /// One sample of a bend run in time (force in N, displacement in m,
    /// energies in J).
    pub struct BendTimeseriesRow in "timeseries.csv" {
        pub step: u64,
        pub time: f64,
        pub plate_force: f64,
        pub plate_displacement: f64,
        pub interface_damage: f64,
        pub kinetic_energy: f64,
        pub elastic_energy: f64,
    }

    /// One fragment of an impact's final state, most massive first: size,
    /// mass (kg), centre of mass (m), velocity (m/s), principal moments of
    /// inertia (kg m²), unit velocity direction and splash angle (degrees
    /// from the impact axis).
    pub struct FragmentRow in "fragments.csv" {
        pub fragment: u32,
        pub particles: u32,
        pub mass: f64,
        pub x: f64,
        pub y: f64,
        pub z: f64,
        pub vx: f64,
        pub vy: f64,
        pub vz: f64,
        pub inertia_1: f64,
        pub inertia_2: f64,
        pub inertia_3: f64,
        pub direction_x: f64,
        pub direction_y: f64,
        pub direction_z: f64,
        pub splash_angle_deg: f64,
    }

    /// The final state of a particle: position (m), radius (m) and fragment
    /// (the rank in `fragments.csv`).
    pub struct ParticleRow in "particles.csv" {
        pub particle: u64,
        pub x: f64,
        pub y: f64,
        pub z: f64,
        pub radius: f64,
        pub fragment: u32,
    }

    /// A healed beam (docs/model.md §4): the step and time at whose end it
    /// was created, its particles and its index among all beams.
    pub struct HealRow in "heals.csv" {
        pub step: u64,
        pub time: f64,
        pub i: u32,
        pub j: u32,
        pub beam: u32,
    }

    /// The fragments of an impact at one moment.
    pub struct FragmentHistoryRow in "fragment_history.csv" {
        pub step: u64,
        pub time: f64,
        pub damage: f64,
        pub fragments: u64,
        pub single_particle_fragments: u64,
        pub m_max_over_m_tot: f64,
        pub m_second_over_m_tot: f64,
        pub mean_mass_over_m_tot: f64,
    }

    /// One interface beam of a bend bar, bottom first (the order of the
    /// crack tip, docs/experiments.md A4): its height along the interface,
    /// reference midpoint, the Voronoi edge it crosses (m) and its thresholds.
    pub struct InterfaceRow in "interface.csv" {
        pub beam: u32,
        pub y_interface: f64,
        pub x_mid: f64,
        pub y_mid: f64,
        pub edge_length: f64,
        pub strain_threshold: f64,
        pub theta_threshold: f64,
    }

    /// One interface beam when the crack tip first reaches half height
    /// (docs/experiments.md A5): strain and axial stress E·ε (Pa, tension
    /// positive; 0 for a broken beam).
    pub struct HalfHeightRow in "half_height.csv" {
        pub beam: u32,
        pub y_interface: f64,
        pub intact: bool,
        pub strain: f64,
        pub axial_stress: f64,
    }

    /// One beam of the bar when the crack tip first reaches half height
    /// (docs/experiments.md A6): reference midpoint (m) and axial stress (Pa).
    pub struct StressMapRow in "stress_map.csv" {
        pub x: f64,
        pub y: f64,
        pub axial_stress: f64,
        pub intact: bool,
    }

    /// One avalanche of a load-controlled `shatter fbm` run (docs/model.md
    /// §5): its place in the loading, the fibers it broke, the load per fiber
    /// that triggered it and the fibers left intact after it.
    pub struct AvalancheRow in "avalanches.csv" {
        pub index: u64,
        pub size: u64,
        pub load: f64,
        pub intact: u64,
    }

    /// One point of σ(ε) of a strain-controlled `shatter fbm` run: the
    /// sample's stress per fiber and damage, and the mean field's.
    pub struct ConstitutiveRow in "constitutive.csv" {
        pub strain: f64,
        pub stress: f64,
        pub damage: f64,
        pub stress_analytic: f64,
        pub damage_analytic: f64,
    }

    /// One sample of `shatter calibrate tension` (docs/calibration.md): the
    /// clamp strain and the stress (Pa), the strains measured inside the bar,
    /// and the beams broken, in all and by stretch.
    pub struct TensionRow in "tension.csv" {
        pub step: u64,
        pub time: f64,
        pub strain: f64,
        pub stress: f64,
        pub axial_strain: f64,
        pub lateral_strain: f64,
        pub broken_beams: u64,
        pub broken_by_stretch: u64,
    }

    /// One sample of `shatter calibrate wave`: the axial velocity (m/s) at
    /// the probes at ∓L/4 and at the far end of the bar.
    pub struct WaveRow in "wave.csv" {
        pub time: f64,
        pub near_probe_vx: f64,
        pub far_probe_vx: f64,
        pub far_end_vx: f64,
    }

    /// One sample of `shatter calibrate contact`: plate force (N) and beams
    /// broken.
    pub struct ContactRow in "contact.csv" {
        pub time: f64,
        pub plate_force: f64,
        pub broken_beams: u64,
    }

    /// One height h of `shatter calibrate surface` (m, and over the mean
    /// particle radius): the particles within h of the first to touch, in
    /// the impact direction and over many directions (mean and quantiles).
    pub struct SurfaceRow in "surface.csv" {
        pub height: f64,
        pub height_over_radius: f64,
        pub impact_direction: u64,
        pub mean: f64,
        pub p10: u64,
        pub median: u64,
        pub p90: u64,
    }
}

impl BreakRow {
    /// The row of a break event.
    pub fn of(e: &BreakEvent) -> BreakRow {
        BreakRow {
            step: e.step,
            time: e.time,
            beam: e.beam,
            i: e.i,
            j: e.j,
            x: e.midpoint[0],
            y: e.midpoint[1],
            z: e.midpoint[2],
            strain: e.strain,
            theta_i: e.theta_i,
            theta_j: e.theta_j,
            mode: e.mode,
            energy: e.energy,
        }
    }
}

impl BendBreakRow {
    /// The row of a break event of a beam at interface height `y_interface`.
    pub fn of(e: &BreakEvent, y_interface: f64) -> BendBreakRow {
        BendBreakRow {
            step: e.step,
            time: e.time,
            beam: e.beam,
            i: e.i,
            j: e.j,
            x: e.midpoint[0],
            y: e.midpoint[1],
            z: e.midpoint[2],
            strain: e.strain,
            theta_i: e.theta_i,
            theta_j: e.theta_j,
            mode: e.mode,
            energy: e.energy,
            y_interface,
        }
    }
}

/// A [`CsvTable`] of one row type: the header from the type, one row per call.
#[derive(Debug)]
pub struct RowWriter<R: Row> {
    table: CsvTable,
    _row: std::marker::PhantomData<R>,
}

impl<R: Row> RowWriter<R> {
    /// Creates (or truncates) `R::FILE` in `dir` and writes the header.
    pub fn create(dir: &Path) -> io::Result<RowWriter<R>> {
        Ok(RowWriter {
            table: CsvTable::create(&dir.join(R::FILE), R::HEADER)?,
            _row: std::marker::PhantomData,
        })
    }

    /// Opens `R::FILE` in `dir` to append after its first `len` bytes (a
    /// checkpoint's record of the table), dropping anything written later.
    pub fn resume(dir: &Path, len: u64) -> io::Result<RowWriter<R>> {
        Ok(RowWriter {
            table: CsvTable::resume(&dir.join(R::FILE), R::HEADER.len(), len)?,
            _row: std::marker::PhantomData,
        })
    }

    /// Appends one row and hands it to the operating system.
    pub fn write(&mut self, row: &R) -> io::Result<()> {
        let mut written = Ok(());
        let table = &mut self.table;
        row.cells(&mut |f| {
            if written.is_ok() {
                written = table.field(f);
            }
        });
        written?;
        self.table.end_row()
    }

    /// Hands buffered rows to the operating system.
    pub fn flush(&mut self) -> io::Result<()> {
        self.table.flush()
    }

    /// Bytes handed to the operating system so far (header included), for
    /// a checkpoint.
    pub fn len(&self) -> u64 {
        self.table.len()
    }

    /// Whether nothing at all was written (never: the header is).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Flushes and syncs the table at the end of a run.
    pub fn finish(self) -> io::Result<()> {
        self.table.finish()
    }
}

/// Every row of the table `R::FILE` in `dir`, read by column name (a table
/// may hold more columns than `R`, e.g. a collected light copy).
pub fn read_rows<R: Row>(dir: &Path) -> Result<Vec<R>, SchemaError> {
    read_rows_from(&dir.join(R::FILE))
}

/// Every row of the table at `path` as `R`. A table without a column of
/// `R` is refused before its rows are read, naming the columns missing; a
/// bad value names its row and column.
pub fn read_rows_from<R: Row>(path: &Path) -> Result<Vec<R>, SchemaError> {
    let shown = || path.display().to_string();
    let csv_error = |e: csv::Error| match e.into_kind() {
        csv::ErrorKind::Io(source) => SchemaError::Io {
            path: shown(),
            source,
        },
        other => SchemaError::Format {
            path: shown(),
            reason: format!("{other:?}"),
        },
    };
    let mut reader = csv::Reader::from_path(path).map_err(csv_error)?;
    let header = reader.headers().map_err(csv_error)?.clone();
    let missing: Vec<String> = R::HEADER
        .iter()
        .filter(|c| !header.iter().any(|h| h == **c))
        .map(|c| format!("`{c}`"))
        .collect();
    if !missing.is_empty() {
        return Err(SchemaError::Format {
            path: shown(),
            reason: format!(
                "no column{} {} (expected the columns {})",
                if missing.len() > 1 { "s" } else { "" },
                missing.join(", "),
                R::HEADER.join(",")
            ),
        });
    }
    let mut rows = Vec::new();
    for (k, row) in reader.deserialize::<R>().enumerate() {
        rows.push(row.map_err(|e| {
            let reason = match e.kind() {
                csv::ErrorKind::Deserialize { err, .. } => {
                    match err.field().and_then(|f| header.get(f as usize)) {
                        Some(column) => format!("row {}: `{column}`: {}", k + 2, err.kind()),
                        None => format!("row {}: {}", k + 2, err.kind()),
                    }
                }
                _ => format!("row {}: {e}", k + 2),
            };
            SchemaError::Format {
                path: shown(),
                reason,
            }
        })?);
    }
    Ok(rows)
}

/// Reads a summary and checks its schema version.
pub fn read_summary<S: Summary>(dir: &Path) -> Result<S, SchemaError> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|source| SchemaError::Io {
        path: path.display().to_string(),
        source,
    })?;
    parse_summary(&text, &path)
}

/// What every summary says of itself: its layout and its experiment. Lets a
/// reader of several experiments pick the summary type (or skip the run).
#[derive(Clone, Debug, PartialEq, Eq, Deserialize)]
pub struct SummaryHead {
    /// [`SCHEMA_VERSION`] of the writer (1 before the field existed).
    #[serde(default = "unversioned")]
    pub schema_version: u32,
    /// `impact`, `bend`, `fbm`, … (absent in some early summaries).
    #[serde(default)]
    pub experiment: Option<String>,
}

impl SummaryHead {
    /// The head of the summary text read from `path`, its version checked.
    pub fn parse(text: &str, path: &Path) -> Result<SummaryHead, SchemaError> {
        let head: SummaryHead = serde_json::from_str(text).map_err(|e| SchemaError::Format {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        check_version(path, head.schema_version)?;
        Ok(head)
    }
}

/// Parses the text of a summary read from `path` and checks its schema version.
pub fn parse_summary<S: Summary>(text: &str, path: &Path) -> Result<S, SchemaError> {
    let format = |reason: String| SchemaError::Format {
        path: path.display().to_string(),
        reason,
    };
    let head = SummaryHead::parse(text, path)?;
    match head.experiment.as_deref() {
        Some(e) if e != S::EXPERIMENT => {
            return Err(format(format!(
                "experiment `{e}`: not a `shatter {}` run directory",
                S::EXPERIMENT
            )));
        }
        _ => {}
    }
    serde_json::from_str(text).map_err(|e| format(e.to_string()))
}

/// A run's `summary.json`.
pub trait Summary: Serialize + DeserializeOwned {
    /// The experiment that writes it (`"experiment"` in the file).
    const EXPERIMENT: &'static str;
}

/// The summary of a time loop over bodies (particles, polygons): what the
/// cost estimate of a campaign reads from its finished points.
pub trait RunSummary: Summary {
    fn provenance(&self) -> &Provenance;
    fn cost(&self) -> &Cost;
    /// The particles or polygons of the run.
    fn bodies(&self) -> u64;
}

/// What every summary starts with: the program, the layout and the run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// The version of shatter that wrote the run.
    pub shatter_version: String,
    /// Its git commit (`unknown` outside a checkout).
    #[serde(default)]
    pub shatter_commit: Option<String>,
    /// [`SCHEMA_VERSION`] of the writer.
    #[serde(default = "unversioned")]
    pub schema_version: u32,
    /// `impact`, `bend`, …
    pub experiment: String,
    /// The seed of the run.
    pub seed: u64,
    /// Why the run ended (`max_time`, `relaxed`, `interrupted`, …).
    pub stop_reason: String,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time at the end (s).
    pub time: f64,
    /// The time step (s).
    pub dt: f64,
}

/// The cost of a run: for the record, never for measurements.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cost {
    /// Snapshot pairs written.
    pub snapshots: u64,
    /// Worker threads.
    pub threads: u64,
    /// Building the sample (s).
    pub build_seconds: f64,
    /// The whole run (s).
    pub wall_seconds: f64,
    /// Steps per second of the time loop.
    pub steps_per_second: f64,
    /// The memory estimate made before the run (bytes; runs since 2026-12-21).
    #[serde(default)]
    pub estimated_memory_bytes: Option<f64>,
}

/// `summary.json` of `shatter impact` (docs/experiments.md, part B).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ImpactSummary {
    #[serde(flatten)]
    pub provenance: Provenance,
    /// Sample radius R (m).
    pub radius: f64,
    /// Impact velocity v₀ (m/s).
    pub velocity: f64,
    pub particles: u64,
    /// Beams ever created (initial and healed).
    pub beams: u64,
    pub broken_beams: u64,
    /// Beams the sample was built with (runs before healing: `beams`).
    #[serde(default)]
    pub initial_beams: Option<u64>,
    #[serde(default)]
    pub healed_beams: Option<u64>,
    /// Damage D = broken / all beams ever created.
    pub damage: f64,
    /// Broken over the initial beams.
    #[serde(default)]
    pub damage_initial: Option<f64>,
    /// Height of the largest fragment along the impact axis over 2R.
    #[serde(default)]
    pub height_over_diameter: Option<f64>,
    /// 1 − H/H₀ of the largest fragment.
    #[serde(default)]
    pub flattening: Option<f64>,
    /// Mean coordination, 2 × beams / particles.
    pub coordination: f64,
    pub first_break_step: Option<u64>,
    pub fragments: u64,
    pub single_particle_fragments: u64,
    /// M_tot (kg).
    pub total_mass: f64,
    pub m_max: f64,
    pub m_max_over_m_tot: f64,
    pub m_second: f64,
    pub m_second_over_m_tot: f64,
    /// ⟨m⟩ = M₂/M₁ without the largest fragment (kg).
    pub mean_mass: f64,
    pub mean_mass_over_m_tot: f64,
    /// Energies (J).
    pub initial_kinetic_energy: f64,
    pub kinetic_energy: f64,
    pub elastic_energy: f64,
    pub dissipated_energy: f64,
    pub released_energy: f64,
    /// Largest plate force (N).
    pub max_plate_force: f64,
    /// Largest plate overlap over the particle's radius.
    pub max_plate_overlap_over_radius: f64,
    /// Warnings of the run (also printed on the terminal).
    pub warnings: Vec<String>,
    /// Largest approach of the centre of mass towards the plate (m).
    pub max_compression: Option<f64>,
    /// Last time the plate pushed the sample (s).
    pub last_contact_time: Option<f64>,
    pub neighbour_rebuilds: u64,
    #[serde(flatten)]
    pub cost: Cost,
    /// The works to cite.
    pub citations: Vec<String>,
}

impl Summary for ImpactSummary {
    const EXPERIMENT: &'static str = "impact";
}

impl RunSummary for ImpactSummary {
    fn provenance(&self) -> &Provenance {
        &self.provenance
    }
    fn cost(&self) -> &Cost {
        &self.cost
    }
    fn bodies(&self) -> u64 {
        self.particles
    }
}

/// `summary.json` of `shatter bend` (docs/experiments.md, part A).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BendSummary {
    #[serde(flatten)]
    pub provenance: Provenance,
    /// `breaking.limit`: `bending` or `stretching`.
    pub limit: String,
    /// Weibull exponent m of the thresholds.
    pub weibull_shape: f64,
    /// Cell size l_p, bar length and depth (m).
    pub cell_size: f64,
    pub length: f64,
    pub depth: f64,
    /// ω_max of the bar (rad/s), which set dt.
    pub omega_max: f64,
    pub polygons: u64,
    pub beams: u64,
    pub interface_beams: u64,
    pub broken_interface_beams: u64,
    pub interface_damage: f64,
    /// The fracture peak: force (N), time (s), step, displacement (m).
    pub peak_force: f64,
    pub peak_time: f64,
    pub peak_step: u64,
    pub peak_displacement: f64,
    /// Elastic energy at the peak and the largest kinetic energy after it (J).
    pub elastic_energy_at_peak: f64,
    pub max_kinetic_energy_after_peak: f64,
    pub kinetic_ratio_after_peak: f64,
    pub damage_before_peak: f64,
    pub broken_before_peak: u64,
    /// Bursts with the window t_corr (s, and in steps).
    pub bursts: u64,
    pub t_corr: f64,
    pub t_corr_steps: f64,
    /// l_p/c (s) and t_corr in its units.
    pub load_transfer_time: f64,
    pub t_corr_over_transfer_time: f64,
    pub max_breaks_per_step: u64,
    pub last_break_time: Option<f64>,
    pub half_height_step: Option<u64>,
    pub half_height_time: Option<f64>,
    pub final_plate_force: f64,
    pub final_plate_displacement: f64,
    /// Index of the loading plate among the plates.
    pub loading_plate: u64,
    pub released_energy: f64,
    /// Largest overlap of a polygon with a plate over the mean polygon area
    /// l_p² (the source keeps it below 0.2).
    pub max_plate_overlap_over_mean_area: f64,
    /// Warnings of the run (also printed on the terminal); absent in
    /// summaries of older builds.
    #[serde(default)]
    pub warnings: Vec<String>,
    /// The largest sideways shift |x − x₀| of the bar's centre of mass at
    /// the energy samples, in cells l_p (a bar that slides past the supports'
    /// inset ends `escaped`); absent in summaries of older builds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_sideways_shift_cells: Option<f64>,
    pub candidate_rebuilds: u64,
    #[serde(flatten)]
    pub cost: Cost,
    /// The works to cite.
    pub citations: Vec<String>,
}

impl Summary for BendSummary {
    const EXPERIMENT: &'static str = "bend";
}

impl RunSummary for BendSummary {
    fn provenance(&self) -> &Provenance {
        &self.provenance
    }
    fn cost(&self) -> &Cost {
        &self.cost
    }
    fn bodies(&self) -> u64 {
        self.polygons
    }
}

/// `summary.json` of `shatter fbm` (docs/experiments.md, part D).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FbmSummary {
    /// [`SCHEMA_VERSION`] of the writer.
    #[serde(default = "unversioned")]
    pub schema_version: u32,
    /// `fbm`.
    pub experiment: String,
    /// Number of fibers N.
    pub fibers: u64,
    pub sharing: Sharing,
    /// `load` (`avalanches.csv`) or `strain` (`constitutive.csv`).
    pub loading: String,
    pub thresholds: Thresholds,
    pub seed: u64,
    /// The avalanches of a load-controlled run (none under strain control).
    #[serde(flatten)]
    pub avalanches: Option<FbmAvalanches>,
    /// The peak of the run: largest load per fiber σ_c, its strain ε_c
    /// (none under LLS load control: only ELS fibers share one strain) and
    /// the damage there.
    pub sigma_c: f64,
    pub epsilon_c: Option<f64>,
    pub damage_at_peak: f64,
    /// The same of the mean field (docs/model.md §5).
    pub mean_field: FbmPeak,
}

impl Summary for FbmSummary {
    const EXPERIMENT: &'static str = "fbm";
}

/// The avalanches of a load-controlled fiber bundle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FbmAvalanches {
    /// Avalanches, the final one included.
    pub avalanches: u64,
    /// The largest before the final one.
    pub largest_avalanche: u64,
    /// The final avalanche, which breaks the bundle.
    pub final_avalanche: u64,
    /// The size exponent of the avalanches before the final one (none when
    /// too few for a tail).
    pub avalanche_exponent: Option<FbmExponent>,
}

/// The avalanche-size exponent α of P(Δ) ∝ Δ^(−α), the estimate of `shatter
/// analyze fbm-avalanches` (docs/experiments.md D1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FbmExponent {
    pub alpha: f64,
    /// Standard error of α (NaN, written `null`, where the likelihood is flat).
    #[serde(deserialize_with = "f64_or_nan")]
    pub error: f64,
    /// Bootstrap interval of α at `ci_level` (NaN without replicas).
    #[serde(deserialize_with = "pair_or_nan")]
    pub ci: [f64; 2],
    pub ci_level: f64,
    /// Lower end of the tail, and the avalanches in it.
    pub x_min: f64,
    pub tail: u64,
    /// Kolmogorov–Smirnov distance of the fit.
    #[serde(deserialize_with = "f64_or_nan")]
    pub ks: f64,
    pub bootstrap_replicas: u64,
    pub bootstrap_seed: u64,
    pub min_tail: u64,
    /// The estimator, in words.
    pub method: String,
}

/// The peak of σ(ε) of a fiber bundle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FbmPeak {
    pub sigma_c: f64,
    pub epsilon_c: f64,
    pub damage_at_peak: f64,
}

/// A number that JSON may hold as `null`: serde_json writes a NaN so.
fn f64_or_nan<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// Two numbers of [`f64_or_nan`].
fn pair_or_nan<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
    let [a, b] = <[Option<f64>; 2]>::deserialize(d)?;
    Ok([a.unwrap_or(f64::NAN), b.unwrap_or(f64::NAN)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headers_are_the_field_names() {
        assert_eq!(
            BreakRow::HEADER,
            &[
                "step", "time", "beam", "i", "j", "x", "y", "z", "strain", "theta_i", "theta_j",
                "mode", "energy"
            ]
        );
        assert_eq!(BendBreakRow::HEADER.last(), Some(&"y_interface"));
        assert_eq!(HealRow::FILE, "heals.csv");
    }

    #[test]
    fn rows_read_back_what_was_written() {
        let dir = std::env::temp_dir().join(format!("shatter-schema-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let row = BreakRow {
            step: 7,
            time: 1.5e-7,
            beam: 3,
            i: 1,
            j: 2,
            x: 0.1,
            y: -0.2,
            z: f64::NAN,
            strain: 0.02,
            theta_i: 0.0,
            theta_j: 1.0,
            mode: BreakMode::Bend,
            energy: 3e-9,
        };
        let mut w = RowWriter::<BreakRow>::create(&dir).unwrap();
        w.write(&row).unwrap();
        w.finish().unwrap();
        let text = std::fs::read_to_string(dir.join("breaks.csv")).unwrap();
        assert_eq!(
            text.lines().nth(1),
            Some("7,1.5e-7,3,1,2,0.1,-0.2,NaN,0.02,0.0,1.0,bend,3e-9")
        );
        let back: Vec<BreakRow> = read_rows(&dir).unwrap();
        assert_eq!(back.len(), 1);
        assert!(back[0].z.is_nan());
        assert_eq!(
            BreakRow {
                z: 0.0,
                ..back[0].clone()
            },
            BreakRow { z: 0.0, ..row }
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_newer_schema_is_refused() {
        let text = r#"{"schema_version": 99, "experiment": "bend"}"#;
        let e = parse_summary::<BendSummary>(text, Path::new("x/summary.json")).unwrap_err();
        let message = e.to_string();
        assert!(message.contains("version 99"), "{message}");
        assert!(message.contains("x/summary.json"), "{message}");
    }

    #[test]
    fn column_names_are_checked_against_the_header() {
        assert!(has_column(FragmentRow::HEADER, "splash_angle_deg"));
        assert!(!has_column(FragmentRow::HEADER, "splash_angle"));
        assert!(!has_column(FragmentRow::HEADER, ""));
        assert_eq!(crate::column!(FragmentRow, "mass"), "mass");
    }

    #[test]
    fn a_table_without_a_column_is_refused_by_name() {
        let dir =
            std::env::temp_dir().join(format!("shatter-schema-columns-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(HealRow::FILE);
        std::fs::write(&path, "step,time,i,beam,extra\n1,0.5,2,3,x\n").unwrap();
        let e = read_rows::<HealRow>(&dir).unwrap_err().to_string();
        assert!(e.contains("no column `j`"), "{e}");
        // extra columns are fine; a bad value names its row and column
        std::fs::write(&path, "step,time,i,j,beam,extra\n1,0.5,2,3,x,y\n").unwrap();
        let e = read_rows::<HealRow>(&dir).unwrap_err().to_string();
        assert!(e.contains("row 2: `beam`"), "{e}");
        std::fs::write(&path, "extra,step,time,i,j,beam\ny,1,0.5,2,3,4\n").unwrap();
        let rows = read_rows::<HealRow>(&dir).unwrap();
        assert_eq!((rows[0].step, rows[0].beam), (1, 4));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    fn fbm_summary() -> FbmSummary {
        FbmSummary {
            schema_version: SCHEMA_VERSION,
            experiment: "fbm".into(),
            fibers: 1000,
            sharing: Sharing::Lls,
            loading: "load".into(),
            thresholds: Thresholds::Uniform {
                low: 0.0,
                high: 1.0,
            },
            seed: 3,
            avalanches: Some(FbmAvalanches {
                avalanches: 400,
                largest_avalanche: 30,
                final_avalanche: 200,
                avalanche_exponent: None,
            }),
            sigma_c: 0.2,
            epsilon_c: None,
            damage_at_peak: 0.3,
            mean_field: FbmPeak {
                sigma_c: 0.25,
                epsilon_c: 0.5,
                damage_at_peak: 0.5,
            },
        }
    }

    #[test]
    fn fbm_summaries_of_both_loadings_read_back() {
        let path = Path::new("summary.json");
        let load = fbm_summary();
        let text = serde_json::to_string(&load).unwrap();
        // a failed fit and the strain of an LLS bundle are written as null
        assert!(text.contains(r#""avalanche_exponent":null"#), "{text}");
        assert!(text.contains(r#""epsilon_c":null"#), "{text}");
        assert_eq!(parse_summary::<FbmSummary>(&text, path).unwrap(), load);
        // strain control: no avalanche keys at all
        let strain = FbmSummary {
            loading: "strain".into(),
            avalanches: None,
            epsilon_c: Some(0.5),
            ..fbm_summary()
        };
        let text = serde_json::to_string(&strain).unwrap();
        assert!(!text.contains("avalanche"), "{text}");
        assert_eq!(parse_summary::<FbmSummary>(&text, path).unwrap(), strain);
    }

    #[test]
    fn an_exponent_without_errors_reads_back_as_nan() {
        let mut s = fbm_summary();
        let exponent = FbmExponent {
            alpha: 2.5,
            error: f64::NAN,
            ci: [f64::NAN, f64::NAN],
            ci_level: 0.95,
            x_min: 3.0,
            tail: 100,
            ks: 0.01,
            bootstrap_replicas: 0,
            bootstrap_seed: 1,
            min_tail: 50,
            method: "test".into(),
        };
        s.avalanches.as_mut().unwrap().avalanche_exponent = Some(exponent);
        let text = serde_json::to_string(&s).unwrap();
        let back: FbmSummary = parse_summary(&text, Path::new("s.json")).unwrap();
        let e = back.avalanches.unwrap().avalanche_exponent.unwrap();
        assert_eq!((e.alpha, e.tail), (2.5, 100));
        assert!(e.error.is_nan() && e.ci.iter().all(|c| c.is_nan()));
    }

    #[test]
    fn another_experiment_is_refused() {
        let text = r#"{"experiment": "impact"}"#;
        let e = parse_summary::<BendSummary>(text, Path::new("s.json")).unwrap_err();
        assert!(e.to_string().contains("not a `shatter bend` run"), "{e}");
    }
}
