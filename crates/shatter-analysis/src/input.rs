//! Readers of run directories and campaign directories into plain structs
//! (README, "The run directory"; campaigns/README.md, "Directory layout").
//!
//! An input is either a run directory (it holds `summary.json`), a campaign
//! directory (its runs are `points/*/summary.json`; `manifest.json`, when
//! present, gives each run its point index) or any directory whose immediate
//! subdirectories are run directories (e.g. `runs/`). Unfinished campaign points
//! (`*.partial`) have no summary and are skipped.
//!
//! An input may also be a collected table (`collected.csv` of `shatter
//! collect`, a file): one run per row, with the scalars of its summary. It
//! serves the measurements that need no per-fragment or per-time data (B1–B3,
//! B6, B7); see [`read_collected`].

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use shatter_io::column;
use shatter_io::schema::{FragmentRow, ImpactSummary, ImpactTimeseriesRow, Row, read_summary};

use crate::error::AnalysisError;

/// The scalar results of one run used by the measurements: those of its
/// [`ImpactSummary`], or of a row of a collected table ([`read_collected`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Seed of the run.
    pub seed: u64,
    /// Mass of the sample M_tot (kg).
    pub total_mass: f64,
    /// M_max / M_tot of the final state.
    pub m_max_over_m_tot: f64,
    /// M_2nd / M_tot of the final state (0 with one fragment).
    pub m_second_over_m_tot: f64,
    /// Final damage D = broken beams / beams.
    pub damage: f64,
    /// Beams broken by the end.
    pub broken_beams: u64,
    /// Number of particles (0 where a collected table has no column).
    pub particles: u64,
    /// Largest approach of the centre of mass towards the plate (m).
    pub max_compression: Option<f64>,
    /// Last time the plate pushed the sample (s).
    pub last_contact_time: Option<f64>,
    /// ⟨m⟩ of the run, M₂/M₁ without the largest fragment (kg).
    pub mean_mass: Option<f64>,
    /// Commit of the binary that made the run (`shatter_commit`).
    pub shatter_commit: Option<String>,
    /// R and v₀ as the summary records them, used when a light copy has no
    /// `config.toml`.
    pub radius: Option<f64>,
    pub velocity: Option<f64>,
}

impl From<&ImpactSummary> for Summary {
    fn from(s: &ImpactSummary) -> Summary {
        Summary {
            seed: s.provenance.seed,
            total_mass: s.total_mass,
            m_max_over_m_tot: s.m_max_over_m_tot,
            m_second_over_m_tot: s.m_second_over_m_tot,
            damage: s.damage,
            broken_beams: s.broken_beams,
            particles: s.particles,
            max_compression: s.max_compression,
            last_contact_time: s.last_contact_time,
            mean_mass: Some(s.mean_mass),
            shatter_commit: s.provenance.shatter_commit.clone(),
            radius: Some(s.radius),
            velocity: Some(s.velocity),
        }
    }
}

/// One fragment of the final state (`fragments.csv`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fragment {
    /// Number of particles in it.
    pub particles: u64,
    /// Its mass (kg).
    pub mass: f64,
}

/// Damage in time (`timeseries.csv`, columns `time` and `damage`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DamageSeries {
    /// Times (s), ascending.
    pub time: Vec<f64>,
    /// D(t), never decreasing.
    pub damage: Vec<f64>,
}

/// The parameters of a run that the measurements group and compare by
/// (from the run's `config.toml`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunParams {
    /// Sample radius R (`sample.radius`, m).
    pub radius: f64,
    /// Impact velocity v₀ (`impact.velocity`, m/s).
    pub velocity: f64,
}

/// One run, as the measurements see it.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Its run directory (empty for runs built in memory).
    pub dir: PathBuf,
    /// Where it came from: the campaign directory's name, or the run
    /// directory itself for a loose run.
    pub source: String,
    /// Its point index in the campaign manifest, if any.
    pub point: Option<usize>,
    /// Parameters from `config.toml`.
    pub params: RunParams,
    /// Scalars from `summary.json`.
    pub summary: Summary,
    /// Fragments, most massive first (empty unless read).
    pub fragments: Vec<Fragment>,
    /// Damage in time (empty unless read).
    pub damage_series: DamageSeries,
}

/// Which of the larger files to read besides `config.toml` and `summary.json`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Contents {
    /// Read `fragments.csv` (B2, B3, B4).
    pub fragments: bool,
    /// Read `timeseries.csv` (B5).
    pub damage_series: bool,
}

/// Where a run directory lies and which campaign it belongs to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunLocation {
    /// The run directory.
    pub dir: PathBuf,
    /// Campaign name or run directory, see [`Run::source`].
    pub source: String,
    /// Point index from the manifest.
    pub point: Option<usize>,
}

fn is_run_dir(dir: &Path) -> bool {
    dir.join("summary.json").is_file()
}

fn name_of(dir: &Path) -> String {
    dir.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| dir.display().to_string())
}

/// Subdirectories of `dir` that are run directories, sorted by name.
fn run_subdirs(dir: &Path) -> Result<Vec<PathBuf>, AnalysisError> {
    let entries = std::fs::read_dir(dir).map_err(|e| AnalysisError::io(dir, e))?;
    let mut out = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| AnalysisError::io(dir, e))?.path();
        if path.is_dir() && is_run_dir(&path) {
            out.push(path);
        }
    }
    out.sort();
    Ok(out)
}

/// Point indices by run directory name, from a campaign's `manifest.json`
/// (empty if there is none or it cannot be read: the indices are a label only).
fn manifest_points(campaign: &Path) -> BTreeMap<String, usize> {
    let Ok(text) = std::fs::read_to_string(campaign.join("manifest.json")) else {
        return BTreeMap::new();
    };
    let Ok(json) = serde_json::from_str::<serde_json::Value>(&text) else {
        return BTreeMap::new();
    };
    json["points"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|p| {
            Some((
                p["dir"].as_str()?.to_string(),
                p["index"].as_u64()? as usize,
            ))
        })
        .collect()
}

/// The run directories named by `inputs` (run directories, campaign
/// directories, or directories of run directories), in input order.
pub fn discover(inputs: &[PathBuf]) -> Result<Vec<RunLocation>, AnalysisError> {
    let mut out = Vec::new();
    for input in inputs {
        if !input.is_dir() {
            return Err(AnalysisError::io(
                input,
                std::io::Error::new(std::io::ErrorKind::NotFound, "no such directory"),
            ));
        }
        if is_run_dir(input) {
            out.push(RunLocation {
                dir: input.clone(),
                source: input.display().to_string(),
                point: None,
            });
            continue;
        }
        let points = input.join("points");
        if points.is_dir() {
            let index = manifest_points(input);
            let source = name_of(input);
            for dir in run_subdirs(&points)? {
                let point = index.get(&name_of(&dir)).copied();
                out.push(RunLocation {
                    dir,
                    source: source.clone(),
                    point,
                });
            }
            continue;
        }
        let runs = run_subdirs(input)?;
        if runs.is_empty() {
            return Err(AnalysisError::NotARun {
                path: input.clone(),
            });
        }
        out.extend(runs.into_iter().map(|dir| RunLocation {
            source: dir.display().to_string(),
            dir,
            point: None,
        }));
    }
    Ok(out)
}

/// The whole text of `path`.
pub(crate) fn read_text(path: &Path) -> Result<String, AnalysisError> {
    std::fs::read_to_string(path).map_err(|e| AnalysisError::io(path, e))
}

/// A file whose contents are not what they should be.
pub(crate) fn format_error(path: &Path, reason: impl Into<String>) -> AnalysisError {
    AnalysisError::Format {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// The parameters of a run from the text of its `config.toml`.
pub fn parse_params(text: &str, path: &Path) -> Result<RunParams, AnalysisError> {
    let table: toml::Table = toml::from_str(text).map_err(|e| format_error(path, e.to_string()))?;
    let get = |section: &str, key: &str| -> Result<f64, AnalysisError> {
        let value = table
            .get(section)
            .and_then(|s| s.get(key))
            .ok_or_else(|| format_error(path, format!("missing key `{section}.{key}`")))?;
        value
            .as_float()
            .or_else(|| value.as_integer().map(|i| i as f64))
            .ok_or_else(|| {
                format_error(path, format!("`{section}.{key}` = {value} is not a number"))
            })
    };
    Ok(RunParams {
        radius: get("sample", "radius")?,
        velocity: get("impact", "velocity")?,
    })
}

/// Column indices of `names` in a CSV header.
pub(crate) fn columns(
    path: &Path,
    header: &csv::StringRecord,
    names: &[&str],
) -> Result<Vec<usize>, AnalysisError> {
    names
        .iter()
        .map(|name| {
            header
                .iter()
                .position(|h| h == *name)
                .ok_or_else(|| format_error(path, format!("no column `{name}`")))
        })
        .collect()
}

/// Reads the numeric columns `names` of a CSV file with a header row.
pub(crate) fn read_columns(path: &Path, names: &[&str]) -> Result<Vec<Vec<f64>>, AnalysisError> {
    let mut reader = csv::Reader::from_path(path).map_err(|e| format_error(path, e.to_string()))?;
    let header = reader
        .headers()
        .map_err(|e| format_error(path, e.to_string()))?
        .clone();
    let idx = columns(path, &header, names)?;
    let mut out = vec![Vec::new(); names.len()];
    for (line, record) in reader.records().enumerate() {
        let record = record.map_err(|e| format_error(path, e.to_string()))?;
        for (k, &i) in idx.iter().enumerate() {
            let field = record.get(i).unwrap_or("");
            let value: f64 = field.parse().map_err(|_| {
                format_error(
                    path,
                    format!(
                        "row {}: `{}` = `{field}` is not a number",
                        line + 2,
                        names[k]
                    ),
                )
            })?;
            out[k].push(value);
        }
    }
    Ok(out)
}

/// Fragments of `fragments.csv` (columns `particles`, `mass`: those a light
/// copy keeps), most massive first.
pub fn read_fragments(path: &Path) -> Result<Vec<Fragment>, AnalysisError> {
    let cols = read_columns(
        path,
        &[
            column!(FragmentRow, "particles"),
            column!(FragmentRow, "mass"),
        ],
    )?;
    let mut fragments: Vec<Fragment> = cols[0]
        .iter()
        .zip(&cols[1])
        .map(|(&p, &mass)| Fragment {
            particles: p as u64,
            mass,
        })
        .collect();
    // The file is ranked already; sorting keeps the readers independent of that.
    fragments.sort_by(|a, b| b.mass.total_cmp(&a.mass));
    Ok(fragments)
}

/// D(t) of `timeseries.csv` (columns `time`, `damage`; runs before healing
/// lack the last columns of [`ImpactTimeseriesRow`]).
pub fn read_damage_series(path: &Path) -> Result<DamageSeries, AnalysisError> {
    let mut cols = read_columns(
        path,
        &[
            column!(ImpactTimeseriesRow, "time"),
            column!(ImpactTimeseriesRow, "damage"),
        ],
    )?;
    let damage = cols.pop().unwrap_or_default();
    let time = cols.pop().unwrap_or_default();
    Ok(DamageSeries { time, damage })
}

/// Reads one run directory: `config.toml`, `summary.json` and the files
/// `contents` asks for.
pub fn read_run(location: &RunLocation, contents: Contents) -> Result<Run, AnalysisError> {
    let dir = &location.dir;
    let config = dir.join("config.toml");
    let impact: ImpactSummary = read_summary(dir)?;
    // a light copy (`shatter collect --export`) has no config.toml: R and v₀
    // are in the summary
    let params = if config.is_file() {
        parse_params(&read_text(&config)?, &config)?
    } else {
        RunParams {
            radius: impact.radius,
            velocity: impact.velocity,
        }
    };
    let fragments = if contents.fragments {
        read_fragments(&dir.join(FragmentRow::FILE))?
    } else {
        Vec::new()
    };
    let damage_series = if contents.damage_series {
        read_damage_series(&dir.join(ImpactTimeseriesRow::FILE))?
    } else {
        DamageSeries::default()
    };
    Ok(Run {
        dir: dir.clone(),
        source: location.source.clone(),
        point: location.point,
        params,
        summary: Summary::from(&impact),
        fragments,
        damage_series,
    })
}

/// One row of a collected table: the columns [`read_collected`] uses.
#[derive(Debug, Deserialize)]
struct CollectedRow {
    point: Option<usize>,
    seed: u64,
    radius: Option<f64>,
    velocity: Option<f64>,
    #[serde(rename = "sample.radius")]
    grid_radius: Option<f64>,
    #[serde(rename = "impact.velocity")]
    grid_velocity: Option<f64>,
    total_mass: f64,
    m_max_over_m_tot: f64,
    m_second_over_m_tot: f64,
    damage: f64,
    broken_beams: u64,
    particles: Option<u64>,
    max_compression: Option<f64>,
    last_contact_time: Option<f64>,
    mean_mass: Option<f64>,
    shatter_commit: Option<String>,
}

/// The runs of a collected table (`shatter collect`): one per row, with the
/// summary scalars and no fragments or time series. R and v₀ come from the
/// summary columns `radius` and `velocity`, else from the grid columns
/// `sample.radius` and `impact.velocity`. The source of each run is the name
/// of the table's directory (the campaign's).
pub fn read_collected(path: &Path) -> Result<Vec<Run>, AnalysisError> {
    let mut reader = csv::Reader::from_path(path).map_err(|e| format_error(path, e.to_string()))?;
    let source = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .map(name_of)
        .unwrap_or_else(|| path.display().to_string());
    let mut out = Vec::new();
    for (line, row) in reader.deserialize::<CollectedRow>().enumerate() {
        let row = row.map_err(|e| format_error(path, format!("row {}: {e}", line + 2)))?;
        let missing = |what: &str| {
            format_error(
                path,
                format!(
                    "row {}: no {what} (columns `{what}` or the grid column)",
                    line + 2
                ),
            )
        };
        let radius = row
            .radius
            .or(row.grid_radius)
            .ok_or_else(|| missing("radius"))?;
        let velocity = row
            .velocity
            .or(row.grid_velocity)
            .ok_or_else(|| missing("velocity"))?;
        out.push(Run {
            dir: PathBuf::new(),
            source: source.clone(),
            point: row.point,
            params: RunParams { radius, velocity },
            summary: Summary {
                seed: row.seed,
                total_mass: row.total_mass,
                m_max_over_m_tot: row.m_max_over_m_tot,
                m_second_over_m_tot: row.m_second_over_m_tot,
                damage: row.damage,
                broken_beams: row.broken_beams,
                particles: row.particles.unwrap_or(0),
                max_compression: row.max_compression,
                last_contact_time: row.last_contact_time,
                mean_mass: row.mean_mass,
                shatter_commit: row.shatter_commit,
                radius: Some(radius),
                velocity: Some(velocity),
            },
            fragments: Vec::new(),
            damage_series: DamageSeries::default(),
        });
    }
    Ok(out)
}

impl Run {
    /// Whether the run came from a collected table (no run directory).
    pub fn from_table(&self) -> bool {
        self.dir.as_os_str().is_empty() && self.fragments.is_empty()
    }

    /// ⟨m⟩ of the run, M₂/M₁ without the largest fragment (kg): from its
    /// fragments when they were read, else from its summary (NaN without
    /// either).
    pub fn mean_mass(&self) -> f64 {
        if self.fragments.is_empty() {
            self.summary.mean_mass.unwrap_or(f64::NAN)
        } else {
            crate::mean_mass::run_mean_mass(&self.fragments)
        }
    }
}

/// Discovers and reads every run of `inputs`: directories as [`discover`]
/// finds them, and collected tables (files) by [`read_collected`]. A table
/// cannot give what `contents` asks for; the measurements that need fragments
/// or time series say so.
pub fn load_runs(inputs: &[PathBuf], contents: Contents) -> Result<Vec<Run>, AnalysisError> {
    let (tables, dirs): (Vec<PathBuf>, Vec<PathBuf>) =
        inputs.iter().cloned().partition(|p| p.is_file());
    let mut out = Vec::new();
    for t in &tables {
        out.extend(read_collected(t)?);
    }
    if dirs.is_empty() {
        if out.is_empty() {
            return Err(AnalysisError::NoData {
                measurement: "input",
                reason: format!("no run in {inputs:?}"),
            });
        }
        return Ok(out);
    }
    let locations = discover(&dirs)?;
    if locations.is_empty() && out.is_empty() {
        return Err(AnalysisError::NoData {
            measurement: "input",
            reason: format!("no finished run under {inputs:?}"),
        });
    }
    for l in &locations {
        out.push(read_run(l, contents)?);
    }
    Ok(out)
}
