//! Readers of `shatter bend` run directories (docs/model.md §2.5) into plain structs
//! for the measurements of docs/experiments.md part A ([`crate::bend`]).
//!
//! A run directory holds `summary.json`, `config.toml` (the resolved config),
//! `timeseries.csv` (F(t)), `breaks.csv` (one row per break, in time order),
//! `interface.csv` (the breakable beams sorted by height), and, when the crack
//! tip reached half the depth, `half_height.csv` and `stress_map.csv` (the state
//! at that moment). Scalars are taken from `summary.json` and, where a key is
//! absent (older runs), from `config.toml`. Inputs are found as by
//! [`crate::input::discover`]: run directories, campaign directories, or
//! directories of run directories.

use std::path::{Path, PathBuf};

use crate::error::AnalysisError;
use crate::input::{columns, discover, format_error, read_text};

/// One `shatter bend` run: its scalars.
#[derive(Debug, Clone, PartialEq)]
pub struct BendRun {
    /// The run directory.
    pub dir: PathBuf,
    /// Campaign name or run directory (as in the part-B tables).
    pub source: String,
    /// The run directory's name.
    pub run: String,
    /// Seed.
    pub seed: u64,
    /// `stretching`, `bending` or `explicit` (`breaking.limit`).
    pub limit: String,
    /// Weibull exponent m (`breaking.weibull_shape`).
    pub weibull_shape: f64,
    /// Cell size l_p (m).
    pub cell_size: f64,
    /// Bar length L (m).
    pub length: f64,
    /// Bar depth L_c (m).
    pub depth: f64,
    /// Time step (s).
    pub dt: f64,
    /// t_corr of the run (s).
    pub t_corr: f64,
    /// t_corr / dt.
    pub correlation_steps: f64,
    /// Peak of F(t) (N).
    pub peak_force: f64,
    /// Its time (s).
    pub peak_time: f64,
    /// Its step.
    pub peak_step: u64,
    /// Fraction of interface beams broken up to the peak.
    pub damage_before_peak: f64,
    /// Number of interface beams.
    pub interface_beams: u64,
    /// Why the run ended.
    pub stop_reason: String,
    /// Time of the last break t_tot (s), if any.
    pub last_break_time: Option<f64>,
    /// Step at which the tip first lay at or above half the depth, if it did.
    pub half_height_step: Option<u64>,
    /// Its time (s).
    pub half_height_time: Option<f64>,
    /// The load-transfer time l_p/c of the run (s; summary
    /// `load_transfer_time`), if recorded.
    pub load_transfer_time: Option<f64>,
}

impl BendRun {
    /// The group of the run, (limit, m).
    pub fn group(&self) -> (String, f64) {
        (self.limit.clone(), self.weibull_shape)
    }
}

/// One row of `timeseries.csv` used by A1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceSample {
    /// Time (s).
    pub time: f64,
    /// Force of the bar on the loading plate, upward positive (N).
    pub force: f64,
}

/// One row of `breaks.csv` used by A3–A5.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BreakRow {
    /// Step.
    pub step: u64,
    /// Time (s).
    pub time: f64,
    /// Beam index.
    pub beam: u32,
    /// Height where the beam crosses the interface (m).
    pub y_interface: f64,
}

/// One row of `interface.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InterfaceBeam {
    /// Beam index.
    pub beam: u32,
    /// Height where it crosses the interface (m).
    pub y_interface: f64,
}

/// One row of `half_height.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfHeightBeam {
    /// Beam index.
    pub beam: u32,
    /// Height where it crosses the interface (m).
    pub y_interface: f64,
    /// Intact at that moment.
    pub intact: bool,
    /// Axial strain.
    pub strain: f64,
    /// Axial stress E·ε (Pa, tension positive).
    pub axial_stress: f64,
}

/// One row of `stress_map.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapBeam {
    /// Reference midpoint x from the left end (m).
    pub x: f64,
    /// Reference midpoint y from the bottom edge (m).
    pub y: f64,
    /// Axial stress (Pa, tension positive).
    pub axial_stress: f64,
    /// Intact at that moment.
    pub intact: bool,
}

/// Reads one bend run directory's `summary.json` and `config.toml`.
pub fn read_bend_run(dir: &Path, source: &str) -> Result<BendRun, AnalysisError> {
    let summary_path = dir.join("summary.json");
    let s: serde_json::Value = serde_json::from_str(&read_text(&summary_path)?)
        .map_err(|e| format_error(&summary_path, e.to_string()))?;
    if let Some(e) = s["experiment"].as_str()
        && e != "bend"
    {
        return Err(format_error(
            &summary_path,
            format!("experiment `{e}`: not a `shatter bend` run directory"),
        ));
    }
    let config_path = dir.join("config.toml");
    let config: toml::Table = match std::fs::read_to_string(&config_path) {
        Ok(text) => toml::from_str(&text).map_err(|e| format_error(&config_path, e.to_string()))?,
        Err(_) => toml::Table::new(),
    };
    let cfg = |section: &str, key: &str| config.get(section).and_then(|t| t.get(key));
    let cfg_f64 = |section: &str, key: &str| {
        cfg(section, key).and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
    };
    let missing = |what: &str| {
        format_error(
            &summary_path,
            format!("no `{what}` in summary.json nor config.toml: not a `shatter bend` run"),
        )
    };
    let num = |key: &str| s[key].as_f64();
    let cell_size = num("cell_size")
        .or_else(|| cfg_f64("bar", "cell_size"))
        .ok_or_else(|| missing("cell_size"))?;
    let cells = |key: &str, cells: &str| {
        num(key)
            .or_else(|| cfg_f64("bar", cells).map(|n| n * cell_size))
            .ok_or_else(|| missing(key))
    };
    let length = cells("length", "length_cells")?;
    let depth = cells("depth", "depth_cells")?;
    let dt = num("dt").ok_or_else(|| missing("dt"))?;
    let correlation_steps = match num("t_corr") {
        // t_corr = steps · dt, written in decimal and parsed back: undo the
        // last-digit error, so that a gap of exactly t_corr/dt steps compares equal
        Some(t) => {
            let steps = t / dt;
            if (steps - steps.round()).abs() < 1e-6 {
                steps.round()
            } else {
                steps
            }
        }
        None => cfg_f64("output", "burst_correlation_steps").unwrap_or(10.0),
    };
    let limit = s["limit"]
        .as_str()
        .map(str::to_string)
        .or_else(|| cfg("breaking", "limit").and_then(|v| v.as_str().map(str::to_string)))
        .ok_or_else(|| missing("limit"))?;
    let weibull_shape = num("weibull_shape")
        .or_else(|| cfg_f64("breaking", "weibull_shape"))
        .ok_or_else(|| missing("weibull_shape"))?;
    Ok(BendRun {
        dir: dir.to_path_buf(),
        source: source.to_string(),
        run: dir
            .file_name()
            .map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into()),
        seed: s["seed"].as_u64().unwrap_or(0),
        limit,
        weibull_shape,
        cell_size,
        length,
        depth,
        dt,
        t_corr: correlation_steps * dt,
        correlation_steps,
        peak_force: num("peak_force").ok_or_else(|| missing("peak_force"))?,
        peak_time: num("peak_time").ok_or_else(|| missing("peak_time"))?,
        peak_step: s["peak_step"].as_u64().unwrap_or(0),
        damage_before_peak: num("damage_before_peak")
            .ok_or_else(|| missing("damage_before_peak"))?,
        interface_beams: s["interface_beams"].as_u64().unwrap_or(0),
        stop_reason: s["stop_reason"].as_str().unwrap_or("").to_string(),
        last_break_time: num("last_break_time"),
        half_height_step: s["half_height_step"].as_u64(),
        half_height_time: num("half_height_time"),
        load_transfer_time: num("load_transfer_time"),
    })
}

/// Every `shatter bend` run under `inputs`, in input order.
pub fn load_bend_runs(inputs: &[PathBuf]) -> Result<Vec<BendRun>, AnalysisError> {
    let locations = discover(inputs)?;
    if locations.is_empty() {
        return Err(AnalysisError::NoData {
            measurement: "input",
            reason: format!("no finished run under {inputs:?}"),
        });
    }
    locations
        .iter()
        .map(|l| read_bend_run(&l.dir, &l.source))
        .collect()
}

/// A CSV table with its header, read by column name.
struct Table {
    path: PathBuf,
    reader: csv::Reader<std::fs::File>,
    columns: Vec<usize>,
    names: Vec<&'static str>,
}

impl Table {
    fn open(path: &Path, names: &[&'static str]) -> Result<Table, AnalysisError> {
        if !path.is_file() {
            return Err(AnalysisError::io(
                path,
                std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
            ));
        }
        let mut reader =
            csv::Reader::from_path(path).map_err(|e| format_error(path, e.to_string()))?;
        let header = reader
            .headers()
            .map_err(|e| format_error(path, e.to_string()))?
            .clone();
        let columns = columns(path, &header, names)?;
        Ok(Table {
            path: path.to_path_buf(),
            reader,
            columns,
            names: names.to_vec(),
        })
    }

    /// Calls `row` with a field parser for every record.
    fn rows<T>(
        mut self,
        mut row: impl FnMut(&Fields) -> Result<T, AnalysisError>,
    ) -> Result<Vec<T>, AnalysisError> {
        let mut out = Vec::new();
        for (line, record) in self.reader.records().enumerate() {
            let record = record.map_err(|e| format_error(&self.path, e.to_string()))?;
            out.push(row(&Fields {
                path: &self.path,
                record: &record,
                columns: &self.columns,
                names: &self.names,
                line: line + 2,
            })?);
        }
        Ok(out)
    }
}

struct Fields<'a> {
    path: &'a Path,
    record: &'a csv::StringRecord,
    columns: &'a [usize],
    names: &'a [&'static str],
    line: usize,
}

impl Fields<'_> {
    fn text(&self, k: usize) -> &str {
        self.record.get(self.columns[k]).unwrap_or("").trim()
    }
    fn bad(&self, k: usize, what: &str) -> AnalysisError {
        format_error(
            self.path,
            format!(
                "row {}: `{}` = `{}` is not {what}",
                self.line,
                self.names[k],
                self.text(k)
            ),
        )
    }
    fn f64(&self, k: usize) -> Result<f64, AnalysisError> {
        self.text(k).parse().map_err(|_| self.bad(k, "a number"))
    }
    fn u64(&self, k: usize) -> Result<u64, AnalysisError> {
        self.text(k)
            .parse()
            .map_err(|_| self.bad(k, "an integer ≥ 0"))
    }
    fn u32(&self, k: usize) -> Result<u32, AnalysisError> {
        self.text(k)
            .parse()
            .map_err(|_| self.bad(k, "a beam index"))
    }
    /// `1`/`0` or `true`/`false`.
    fn bool(&self, k: usize) -> Result<bool, AnalysisError> {
        match self.text(k) {
            "1" | "true" | "True" | "TRUE" => Ok(true),
            "0" | "false" | "False" | "FALSE" => Ok(false),
            _ => Err(self.bad(k, "0/1 or true/false")),
        }
    }
}

/// F(t) of `timeseries.csv` (columns `time`, `plate_force`).
pub fn read_force(path: &Path) -> Result<Vec<ForceSample>, AnalysisError> {
    Table::open(path, &["time", "plate_force"])?.rows(|f| {
        Ok(ForceSample {
            time: f.f64(0)?,
            force: f.f64(1)?,
        })
    })
}

/// The breaks of `breaks.csv` (columns `step`, `time`, `beam`, `y_interface`),
/// checked to be in time order.
pub fn read_breaks(path: &Path) -> Result<Vec<BreakRow>, AnalysisError> {
    let rows = Table::open(path, &["step", "time", "beam", "y_interface"])?.rows(|f| {
        Ok(BreakRow {
            step: f.u64(0)?,
            time: f.f64(1)?,
            beam: f.u32(2)?,
            y_interface: f.f64(3)?,
        })
    })?;
    if let Some(k) = rows.windows(2).position(|w| w[1].step < w[0].step) {
        return Err(format_error(
            path,
            format!(
                "row {}: step {} before step {}: breaks out of time order",
                k + 3,
                rows[k + 1].step,
                rows[k].step
            ),
        ));
    }
    Ok(rows)
}

/// The interface beams of `interface.csv` (columns `beam`, `y_interface`),
/// sorted by height then beam index (the order of `shatter bend`).
pub fn read_interface(path: &Path) -> Result<Vec<InterfaceBeam>, AnalysisError> {
    let mut rows = Table::open(path, &["beam", "y_interface"])?.rows(|f| {
        Ok(InterfaceBeam {
            beam: f.u32(0)?,
            y_interface: f.f64(1)?,
        })
    })?;
    rows.sort_by(|a, b| {
        a.y_interface
            .total_cmp(&b.y_interface)
            .then(a.beam.cmp(&b.beam))
    });
    Ok(rows)
}

/// The interface at half height of `half_height.csv`, sorted by height.
pub fn read_half_height(path: &Path) -> Result<Vec<HalfHeightBeam>, AnalysisError> {
    let mut rows = Table::open(
        path,
        &["beam", "y_interface", "intact", "strain", "axial_stress"],
    )?
    .rows(|f| {
        Ok(HalfHeightBeam {
            beam: f.u32(0)?,
            y_interface: f.f64(1)?,
            intact: f.bool(2)?,
            strain: f.f64(3)?,
            axial_stress: f.f64(4)?,
        })
    })?;
    rows.sort_by(|a, b| {
        a.y_interface
            .total_cmp(&b.y_interface)
            .then(a.beam.cmp(&b.beam))
    });
    Ok(rows)
}

/// Every beam of `stress_map.csv` (columns `x`, `y`, `axial_stress`, `intact`).
pub fn read_stress_map(path: &Path) -> Result<Vec<MapBeam>, AnalysisError> {
    Table::open(path, &["x", "y", "axial_stress", "intact"])?.rows(|f| {
        Ok(MapBeam {
            x: f.f64(0)?,
            y: f.f64(1)?,
            axial_stress: f.f64(2)?,
            intact: f.bool(3)?,
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "shatter-analysis-bend-input-{}-{name}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn summary_first_then_config() {
        let dir = scratch("fallback");
        std::fs::write(
            dir.join("summary.json"),
            r#"{"experiment": "bend", "seed": 7, "dt": 2.119929469596489e-8, "t_corr": 2.1199294695964892e-7,
                "peak_force": 10.0, "peak_time": 1e-4, "peak_step": 5000,
                "damage_before_peak": 0.25, "interface_beams": 12,
                "stop_reason": "cut_through", "last_break_time": 3e-4,
                "half_height_step": null, "depth": 0.02}"#,
        )
        .unwrap();
        std::fs::write(
            dir.join("config.toml"),
            "[bar]\ncell_size = 1e-3\ndepth_cells = 12\nlength_cells = 30\n\
             [breaking]\nlimit = \"bending\"\nweibull_shape = 2\n",
        )
        .unwrap();
        let run = read_bend_run(&dir, "x").unwrap();
        assert_eq!(run.seed, 7);
        assert_eq!(run.limit, "bending");
        assert_eq!(run.weibull_shape, 2.0);
        assert_eq!(run.cell_size, 1e-3);
        // depth from the summary wins over depth_cells · cell_size
        assert_eq!(run.depth, 0.02);
        assert!((run.length - 0.03).abs() < 1e-15);
        // t_corr / dt of this real run reads as 10.000000000000002 (the decimal
        // text parsed back to the nearest ulp or so): rounded to the step count
        assert_eq!(run.correlation_steps, 10.0);
        assert_eq!(run.half_height_step, None);
        assert_eq!(run.last_break_time, Some(3e-4));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn tables_by_column_name_with_errors_naming_the_row() {
        let dir = scratch("tables");
        let path = dir.join("half_height.csv");
        std::fs::write(
            &path,
            "beam,y_interface,intact,strain,axial_stress\n5,0.002,1,0.01,1e8\n3,0.001,false,0,0\n",
        )
        .unwrap();
        let rows = read_half_height(&path).unwrap();
        assert_eq!(rows.len(), 2);
        // sorted by height
        assert_eq!((rows[0].beam, rows[0].intact), (3, false));
        assert_eq!((rows[1].beam, rows[1].intact), (5, true));
        std::fs::write(
            &path,
            "beam,y_interface,intact,strain,axial_stress\n5,0.002,yes,0,0\n",
        )
        .unwrap();
        let e = read_half_height(&path).unwrap_err().to_string();
        assert!(e.contains("row 2") && e.contains("intact"), "{e}");
        let breaks = dir.join("breaks.csv");
        std::fs::write(
            &breaks,
            "step,time,beam,y_interface\n9,1,1,0.1\n8,1,2,0.2\n",
        )
        .unwrap();
        let e = read_breaks(&breaks).unwrap_err().to_string();
        assert!(e.contains("time order"), "{e}");
        std::fs::write(&breaks, "step,time,y_interface\n").unwrap();
        let e = read_breaks(&breaks).unwrap_err().to_string();
        assert!(e.contains("no column `beam`"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
