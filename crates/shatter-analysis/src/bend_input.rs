//! Readers of `shatter bend` run directories (docs/model.md §2.5) into plain structs
//! for the measurements of docs/experiments.md part A ([`crate::bend`]).
//!
//! A run directory holds `summary.json`, `config.toml` (the resolved config),
//! `timeseries.csv` (F(t)), `breaks.csv` (one row per break, in time order),
//! `interface.csv` (the breakable beams sorted by height), and, when the crack
//! tip reached half the depth, `half_height.csv` and `stress_map.csv` (the state
//! at that moment). Scalars are taken from `summary.json` ([`BendSummary`]),
//! rows by the schema's row types. Inputs are found as by
//! [`crate::input::discover`]: run directories, campaign directories, or
//! directories of run directories.

use std::path::{Path, PathBuf};

use shatter_io::schema::{
    BendBreakRow, BendSummary, BendTimeseriesRow, HalfHeightRow, InterfaceRow, StressMapRow,
    read_rows_from, read_summary,
};

use crate::error::AnalysisError;
use crate::input::{discover, format_error};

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
    /// Plate speed v₀ (m/s): the plate travel at the peak over its time (the
    /// loading plate moves at constant speed from t = 0); NaN without a peak.
    pub plate_velocity: f64,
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

/// Reads one bend run directory's `summary.json`.
pub fn read_bend_run(dir: &Path, source: &str) -> Result<BendRun, AnalysisError> {
    let s: BendSummary = read_summary(dir)?;
    let dt = s.provenance.dt;
    // t_corr = steps · dt, written in decimal and parsed back: undo the
    // last-digit error, so that a gap of exactly t_corr/dt steps compares equal
    let steps = s.t_corr / dt;
    let correlation_steps = if (steps - steps.round()).abs() < 1e-6 {
        steps.round()
    } else {
        steps
    };
    Ok(BendRun {
        dir: dir.to_path_buf(),
        source: source.to_string(),
        run: dir
            .file_name()
            .map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into()),
        seed: s.provenance.seed,
        limit: s.limit,
        weibull_shape: s.weibull_shape,
        cell_size: s.cell_size,
        length: s.length,
        depth: s.depth,
        dt,
        t_corr: correlation_steps * dt,
        correlation_steps,
        peak_force: s.peak_force,
        peak_time: s.peak_time,
        peak_step: s.peak_step,
        damage_before_peak: s.damage_before_peak,
        interface_beams: s.interface_beams,
        stop_reason: s.provenance.stop_reason,
        last_break_time: s.last_break_time,
        half_height_step: s.half_height_step,
        half_height_time: s.half_height_time,
        load_transfer_time: Some(s.load_transfer_time),
        plate_velocity: if s.peak_time > 0.0 {
            s.peak_displacement / s.peak_time
        } else {
            f64::NAN
        },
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

/// F(t) of `timeseries.csv` (columns `time`, `plate_force`).
pub fn read_force(path: &Path) -> Result<Vec<ForceSample>, AnalysisError> {
    Ok(read_rows_from::<BendTimeseriesRow>(path)?
        .into_iter()
        .map(|r| ForceSample {
            time: r.time,
            force: r.plate_force,
        })
        .collect())
}

/// The breaks of `breaks.csv` (columns `step`, `time`, `beam`, `y_interface`),
/// checked to be in time order.
pub fn read_breaks(path: &Path) -> Result<Vec<BreakRow>, AnalysisError> {
    let rows: Vec<BreakRow> = read_rows_from::<BendBreakRow>(path)?
        .into_iter()
        .map(|r| BreakRow {
            step: r.step,
            time: r.time,
            beam: r.beam,
            y_interface: r.y_interface,
        })
        .collect();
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
    let mut rows: Vec<InterfaceBeam> = read_rows_from::<InterfaceRow>(path)?
        .into_iter()
        .map(|r| InterfaceBeam {
            beam: r.beam,
            y_interface: r.y_interface,
        })
        .collect();
    rows.sort_by(|a, b| {
        a.y_interface
            .total_cmp(&b.y_interface)
            .then(a.beam.cmp(&b.beam))
    });
    Ok(rows)
}

/// The interface at half height of `half_height.csv`, sorted by height.
pub fn read_half_height(path: &Path) -> Result<Vec<HalfHeightBeam>, AnalysisError> {
    let mut rows: Vec<HalfHeightBeam> = read_rows_from::<HalfHeightRow>(path)?
        .into_iter()
        .map(|r| HalfHeightBeam {
            beam: r.beam,
            y_interface: r.y_interface,
            intact: r.intact,
            strain: r.strain,
            axial_stress: r.axial_stress,
        })
        .collect();
    rows.sort_by(|a, b| {
        a.y_interface
            .total_cmp(&b.y_interface)
            .then(a.beam.cmp(&b.beam))
    });
    Ok(rows)
}

/// Every beam of `stress_map.csv` (columns `x`, `y`, `axial_stress`, `intact`).
pub fn read_stress_map(path: &Path) -> Result<Vec<MapBeam>, AnalysisError> {
    Ok(read_rows_from::<StressMapRow>(path)?
        .into_iter()
        .map(|r| MapBeam {
            x: r.x,
            y: r.y,
            axial_stress: r.axial_stress,
            intact: r.intact,
        })
        .collect())
}

/// Complete bend run directories for the tests, written with the schema's
/// types: a run of a small bar (interface beams at heights 0..10 l_p, l_p =
/// 1 mm, 20 × 10 l_p), whose numbers a test changes where it measures them.
#[cfg(test)]
pub(crate) mod fixture {
    use std::path::Path;

    use shatter_io::rundir::write_json;
    use shatter_io::schema::{BendSummary, Cost, Provenance, SCHEMA_VERSION};

    /// dt of the fixture runs (s).
    pub const DT: f64 = 1e-8;
    /// l_p of the fixture runs (m).
    pub const L_P: f64 = 1e-3;

    /// The summary of a run of `limit` with Weibull `m`: t_corr = 10 dt,
    /// l_p/c = 40 dt, the peak F = 10 N at 10⁻⁴ s (step 10⁴) with a third of
    /// the interface broken, cut through, no half-height state.
    pub fn summary(limit: &str, m: f64, seed: u64) -> BendSummary {
        BendSummary {
            provenance: Provenance {
                shatter_version: "0.1.0".into(),
                shatter_commit: None,
                schema_version: SCHEMA_VERSION,
                experiment: "bend".into(),
                seed,
                stop_reason: "cut_through".into(),
                steps: 30_000,
                time: 30_000.0 * DT,
                dt: DT,
            },
            limit: limit.into(),
            weibull_shape: m,
            cell_size: L_P,
            length: 20.0 * L_P,
            depth: 10.0 * L_P,
            omega_max: 1e7,
            polygons: 200,
            beams: 600,
            interface_beams: 10,
            broken_interface_beams: 10,
            interface_damage: 1.0,
            peak_force: 10.0,
            peak_time: 1e-4,
            peak_step: 10_000,
            peak_displacement: 1e-6,
            elastic_energy_at_peak: 1e-4,
            max_kinetic_energy_after_peak: 1e-5,
            kinetic_ratio_after_peak: 0.1,
            damage_before_peak: 0.3,
            broken_before_peak: 3,
            bursts: 5,
            t_corr: 10.0 * DT,
            t_corr_steps: 10.0,
            load_transfer_time: 40.0 * DT,
            t_corr_over_transfer_time: 0.25,
            max_breaks_per_step: 1,
            last_break_time: Some(2e-4),
            half_height_step: None,
            half_height_time: None,
            final_plate_force: 0.0,
            final_plate_displacement: 3e-6,
            loading_plate: 0,
            released_energy: 1e-4,
            max_plate_overlap_over_mean_area: 0.01,
            warnings: Vec::new(),
            max_sideways_shift_cells: None,
            candidate_rebuilds: 3,
            cost: Cost {
                snapshots: 0,
                threads: 1,
                build_seconds: 0.0,
                wall_seconds: 1.0,
                steps_per_second: 30_000.0,
                estimated_memory_bytes: Some(1e6),
            },
            citations: Vec::new(),
        }
    }

    /// Writes `summary` as the `summary.json` of `dir`.
    pub fn write_summary(dir: &Path, summary: &BendSummary) {
        std::fs::create_dir_all(dir).unwrap();
        write_json(&dir.join("summary.json"), summary).unwrap();
    }
}

#[cfg(test)]
mod tests {
    use super::fixture::{DT, summary, write_summary};
    use super::*;
    use shatter_core::events::BreakMode;
    use shatter_io::schema::{Row, RowWriter};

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
    fn summary_scalars_are_read_through_the_schema() {
        let dir = scratch("summary");
        let mut s = summary("bending", 2.0, 7);
        // t_corr / dt of a real run, 2.1199294695964892e-7 / 2.119929469596489e-8,
        // reads as 10.000000000000002 (the decimal text parsed back to the
        // nearest ulp or so): rounded to the step count
        s.provenance.dt = 2.119929469596489e-8;
        s.t_corr = 2.1199294695964892e-7;
        s.depth = 0.02;
        write_summary(&dir, &s);
        let run = read_bend_run(&dir, "x").unwrap();
        assert_eq!(run.seed, 7);
        assert_eq!(run.limit, "bending");
        assert_eq!(run.weibull_shape, 2.0);
        assert_eq!(run.cell_size, 1e-3);
        assert_eq!(run.depth, 0.02);
        assert_eq!(run.correlation_steps, 10.0);
        assert_eq!(run.t_corr, 10.0 * s.provenance.dt);
        assert_eq!(run.half_height_step, None);
        assert_eq!(run.last_break_time, Some(2e-4));
        assert_eq!(run.load_transfer_time, Some(40.0 * DT));
        assert_eq!(run.stop_reason, "cut_through");
        // a key missing is named; so is another experiment
        let mut json = serde_json::to_value(&s).unwrap();
        json.as_object_mut().unwrap().remove("peak_force");
        std::fs::write(dir.join("summary.json"), json.to_string()).unwrap();
        let e = read_bend_run(&dir, "x").unwrap_err().to_string();
        assert!(e.contains("missing field `peak_force`"), "{e}");
        json["experiment"] = "impact".into();
        std::fs::write(dir.join("summary.json"), json.to_string()).unwrap();
        let e = read_bend_run(&dir, "x").unwrap_err().to_string();
        assert!(e.contains("not a `shatter bend` run directory"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn tables_by_column_name_with_errors_naming_the_row() {
        let dir = scratch("tables");
        let path = dir.join(HalfHeightRow::FILE);
        let mut table = RowWriter::<HalfHeightRow>::create(&dir).unwrap();
        for (beam, y_interface, intact) in [(5, 0.002, true), (3, 0.001, false)] {
            table
                .write(&HalfHeightRow {
                    beam,
                    y_interface,
                    intact,
                    strain: 0.01,
                    axial_stress: 1e8,
                })
                .unwrap();
        }
        table.finish().unwrap();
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
        assert!(e.contains("row 2") && e.contains("`intact`"), "{e}");
        let breaks = dir.join(BendBreakRow::FILE);
        let mut table = RowWriter::<BendBreakRow>::create(&dir).unwrap();
        for (step, beam) in [(9, 1), (8, 2)] {
            table
                .write(&BendBreakRow {
                    step,
                    time: 1.0,
                    beam,
                    i: 0,
                    j: 1,
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                    strain: 0.01,
                    theta_i: 0.0,
                    theta_j: 0.0,
                    mode: BreakMode::Stretch,
                    energy: 0.0,
                    y_interface: 0.1,
                })
                .unwrap();
        }
        table.finish().unwrap();
        let e = read_breaks(&breaks).unwrap_err().to_string();
        assert!(e.contains("time order"), "{e}");
        std::fs::write(&breaks, "step,time,y_interface\n").unwrap();
        let e = read_breaks(&breaks).unwrap_err().to_string();
        assert!(e.contains("no columns `beam`, `i`"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
