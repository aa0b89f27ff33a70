//! `shatter collect`: one tidy table of a campaign, a row per finished run:
//! the point, its run directory and seed, its grid values, then every scalar
//! of its `summary.json`.

use std::collections::BTreeSet;
use std::path::PathBuf;

use clap::Args;
use serde_json::Value;
use shatter_io::rundir::{CsvTable, format_f64};

use super::layout::Layout;
use super::manifest::Manifest;
use crate::Failure;

/// Options of `shatter collect`.
#[derive(Args, Debug)]
pub struct CollectArgs {
    /// The campaign directory (the --out of `shatter sweep`).
    pub dir: PathBuf,
    /// The table to write (default: CAMPAIGN_DIR/collected.csv).
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Also write a light copy of the campaign into this directory, small
    /// enough to commit: collected.csv, manifest.json and, per finished point,
    /// points/DIR/{summary.json, fragment_history.csv}. Copied
    /// back into a campaign directory, it lets `shatter sweep` resume there
    /// (finished points are skipped); `shatter analyze … EXPORT/collected.csv`
    /// reads the table.
    #[arg(long, value_name = "DIR")]
    pub export: Option<PathBuf>,
    /// With --export: one more file of each point to copy (repeatable), e.g.
    /// --export-extra timeseries.csv for `shatter analyze stop-rule`.
    #[arg(long, value_name = "FILE", requires = "export")]
    pub export_extra: Vec<String>,
    /// With --export: per point also `fragments.csv` cut to its columns
    /// fragment, particles, mass (and splash_angle_deg where runs have it):
    /// what the mass distributions (B2–B4, C2) and the splash angle (C3)
    /// read, a third of the full table's size.
    #[arg(long, requires = "export")]
    pub export_masses: bool,
    /// With --export: copy `timeseries.csv` (when it is exported) with only
    /// every N-th row, the first and the last (the header kept): a bend run's
    /// series at 1 µs is most of its light copy, and its plots read well at
    /// 10 µs. 1 copies every row.
    #[arg(long, value_name = "N", default_value_t = 1, requires = "export")]
    pub export_timeseries_every: usize,
}

/// Copies the CSV table `from` to `to` with its header, its first and last
/// data rows and every `every`-th data row between them.
fn copy_every(from: &std::path::Path, to: &std::path::Path, every: usize) -> std::io::Result<()> {
    let text = std::fs::read_to_string(from)?;
    let mut lines = text.lines();
    let mut out = String::with_capacity(text.len() / every.max(1) + 256);
    if let Some(header) = lines.next() {
        out.push_str(header);
        out.push('\n');
    }
    let rows: Vec<&str> = lines.collect();
    for (k, row) in rows.iter().enumerate() {
        if k % every.max(1) == 0 || k + 1 == rows.len() {
            out.push_str(row);
            out.push('\n');
        }
    }
    std::fs::write(to, out)
}

/// The columns of `fragments.csv` that `--export-masses` keeps.
const MASS_COLUMNS: &[&str] = &["fragment", "particles", "mass"];
/// And those it keeps where the table has them (C3 reads the splash angle).
const MASS_COLUMNS_IF_PRESENT: &[&str] = &["splash_angle_deg"];

/// Copies the CSV table `from` to `to` with only `columns`, in that order,
/// then those of `if_present` that its header has (the fields are numbers,
/// never quoted). A column of `columns` the header lacks is an error of kind
/// InvalidData.
fn copy_columns(
    from: &std::path::Path,
    to: &std::path::Path,
    columns: &[&str],
    if_present: &[&str],
) -> std::io::Result<()> {
    let text = std::fs::read_to_string(from)?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let columns: Vec<&str> = columns
        .iter()
        .copied()
        .chain(if_present.iter().copied().filter(|c| header.contains(c)))
        .collect();
    let picks: Vec<usize> = columns
        .iter()
        .map(|c| {
            header.iter().position(|h| h == c).ok_or_else(|| {
                std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!("{} has no column {c}", from.display()),
                )
            })
        })
        .collect::<Result<_, _>>()?;
    let mut out = String::with_capacity(text.len() / 2);
    out.push_str(&columns.join(","));
    out.push('\n');
    for line in lines.filter(|l| !l.is_empty()) {
        let fields: Vec<&str> = line.split(',').collect();
        let row: Vec<&str> = picks
            .iter()
            .map(|&k| fields.get(k).copied().unwrap_or(""))
            .collect();
        out.push_str(&row.join(","));
        out.push('\n');
    }
    std::fs::write(to, out)
}

/// Files of a finished point that `--export` copies (the ones that exist).
/// (The config of each point is the manifest's: the campaign file, its base
/// and the point's overrides, on the defaults of the `shatter_commit` that
/// every summary names.)
const EXPORTED_FILES: &[&str] = &["summary.json", "fragment_history.csv"];

/// Writes the light copy of `--export`.
fn export(
    layout: &Layout,
    manifest: &Manifest,
    finished: &[&str],
    table: &std::path::Path,
    dest: &std::path::Path,
    args: &CollectArgs,
) -> std::io::Result<()> {
    let (extra, masses, timeseries_every) = (
        &args.export_extra,
        args.export_masses,
        args.export_timeseries_every,
    );
    std::fs::create_dir_all(dest.join("points"))?;
    std::fs::copy(layout.manifest(), dest.join("manifest.json"))?;
    let target = dest.join("collected.csv");
    if std::fs::canonicalize(table).ok() != std::fs::canonicalize(&target).ok() {
        std::fs::copy(table, &target)?;
    }
    for point in &manifest.points {
        if !finished.contains(&point.dir.as_str()) {
            continue;
        }
        let from = layout.point(&point.dir);
        let to = dest.join("points").join(&point.dir);
        // A point the copy already holds, unchanged (a campaign resumed from
        // its light copy and exported back into it), keeps its files: copied
        // again, a thinned time series would be thinned once more.
        let summary = |dir: &std::path::Path| std::fs::read(dir.join("summary.json")).ok();
        if summary(&to).is_some() && summary(&to) == summary(&from) {
            continue;
        }
        std::fs::create_dir_all(&to)?;
        for file in EXPORTED_FILES
            .iter()
            .copied()
            .chain(extra.iter().map(String::as_str))
        {
            let source = from.join(file);
            if source.is_file() {
                if file == "timeseries.csv" && timeseries_every > 1 {
                    copy_every(&source, &to.join(file), timeseries_every)?;
                } else {
                    std::fs::copy(&source, to.join(file))?;
                }
            }
        }
        let fragments = from.join("fragments.csv");
        // the full table of --export-extra fragments.csv wins
        if masses && fragments.is_file() && !extra.iter().any(|f| f == "fragments.csv") {
            copy_columns(
                &fragments,
                &to.join("fragments.csv"),
                MASS_COLUMNS,
                MASS_COLUMNS_IF_PRESENT,
            )?;
        }
    }
    Ok(())
}

/// Runs `shatter collect`. Unfinished points are left out with a warning
/// (exit 0); an unreadable summary is an error (exit 1).
pub fn collect(args: &CollectArgs) -> Result<(), Failure> {
    if args.export_timeseries_every == 0 {
        return Err(Failure::input(
            "--export-timeseries-every 0 is not allowed: expected a whole number >= 1 (1 copies every row)",
        ));
    }
    if let Some(bad) = args
        .export_extra
        .iter()
        .find(|f| f.is_empty() || f.contains('/') || f.contains('\\') || *f == "..")
    {
        return Err(Failure::input(format!(
            "--export-extra {bad:?}: expected the name of a file of a run directory, e.g. timeseries.csv"
        )));
    }
    let layout = Layout::new(args.dir.clone());
    let manifest = Manifest::read(&layout.manifest())?.ok_or_else(|| {
        Failure::input(format!(
            "{} holds no manifest.json, so it is not a campaign directory (see `shatter sweep`)",
            layout.root().display()
        ))
    })?;

    let mut rows = Vec::new();
    let mut missing = Vec::new();
    let mut unreadable = Vec::new();
    for point in &manifest.points {
        let path = layout.point(&point.dir).join("summary.json");
        match std::fs::read(&path) {
            Ok(bytes) => match serde_json::from_slice::<Value>(&bytes) {
                Ok(Value::Object(summary)) => rows.push((point, summary)),
                Ok(_) => unreadable.push(format!("{}: not a JSON object", path.display())),
                Err(e) => unreadable.push(format!("{}: {e}", path.display())),
            },
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => missing.push(point.dir.as_str()),
            Err(e) => unreadable.push(format!("{}: {e}", path.display())),
        }
    }

    // Columns of the manifest win over summary keys of the same name (`seed`).
    let mut fixed = vec!["point", "run_dir", "seed"];
    fixed.extend(manifest.grid_keys.iter().map(String::as_str));
    let summary_keys: BTreeSet<&str> = rows
        .iter()
        .flat_map(|(_, summary)| summary.iter())
        .filter(|(key, value)| is_scalar(value) && !fixed.contains(&key.as_str()))
        .map(|(key, _)| key.as_str())
        .collect();
    let header: Vec<&str> = fixed
        .iter()
        .copied()
        .chain(summary_keys.iter().copied())
        .collect();

    let out = args.out.clone().unwrap_or_else(|| layout.collected());
    let file_name = out
        .file_name()
        .ok_or_else(|| Failure::input(format!("--out {} does not name a file", out.display())))?;
    // Written aside and renamed, so a reader never sees half a table.
    let tmp = out.with_file_name(format!(
        ".{}.{}.tmp",
        file_name.to_string_lossy(),
        std::process::id()
    ));
    let written = (|| {
        let mut table = CsvTable::create(&tmp, &header)?;
        for (point, summary) in &rows {
            let mut record = vec![
                point.index.to_string(),
                format!("points/{}", point.dir),
                point.seed.to_string(),
            ];
            record.extend(manifest.grid_keys.iter().map(|k| cell(point.values.get(k))));
            record.extend(summary_keys.iter().map(|k| cell(summary.get(*k))));
            table.write_record(&record)?;
        }
        table.finish()?;
        std::fs::rename(&tmp, &out)
    })();
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(Failure::run(format!("cannot write {}: {e}", out.display())));
    }

    println!(
        "collected {} of {} points of {} into {}",
        rows.len(),
        manifest.points.len(),
        manifest.name,
        out.display()
    );
    if let Some(dest) = &args.export {
        let finished: Vec<&str> = rows.iter().map(|(p, _)| p.dir.as_str()).collect();
        export(&layout, &manifest, &finished, &out, dest, args)
            .map_err(|e| Failure::run(format!("cannot export to {}: {e}", dest.display())))?;
        println!(
            "exported {} points (summary, fragment history{}) to {}",
            finished.len(),
            if args.export_masses {
                ", fragment masses"
            } else {
                ""
            },
            dest.display()
        );
    }
    if !missing.is_empty() {
        const SHOWN: usize = 10;
        let mut list = missing[..missing.len().min(SHOWN)].join(", ");
        if missing.len() > SHOWN {
            list.push_str(", …");
        }
        eprintln!(
            "warning: {} of {} points are not finished and were left out: {list}",
            missing.len(),
            manifest.points.len()
        );
    }
    if unreadable.is_empty() {
        Ok(())
    } else {
        let mut messages: Vec<String> = unreadable
            .into_iter()
            .map(|m| format!("unreadable summary, left out: {m}"))
            .collect();
        messages.push(format!("the table {} lacks these points", out.display()));
        Err(Failure { code: 1, messages })
    }
}

/// Numbers, strings, booleans and nulls become cells; arrays and objects do not.
fn is_scalar(value: &Value) -> bool {
    !matches!(value, Value::Array(_) | Value::Object(_))
}

/// A JSON value as a CSV cell, numbers as `CsvTable` writes them; missing,
/// null and non-scalar values are empty, which pandas reads as NaN.
fn cell(value: Option<&Value>) -> String {
    match value {
        Some(Value::Number(n)) => match (n.as_u64(), n.as_i64(), n.as_f64()) {
            (Some(u), _, _) => u.to_string(),
            (None, Some(i), _) => i.to_string(),
            (None, None, Some(x)) => {
                let mut text = String::new();
                format_f64(x, &mut text);
                text
            }
            (None, None, None) => String::new(),
        },
        Some(Value::String(s)) => s.clone(),
        Some(Value::Bool(b)) => b.to_string(),
        _ => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--export-timeseries-every`: the header, the first and the last row
    /// and every N-th row between them.
    #[test]
    fn every_nth_row_keeps_the_header_and_both_ends() {
        let dir =
            std::env::temp_dir().join(format!("shatter-collect-every-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let from = dir.join("timeseries.csv");
        let rows: String = (0..12).map(|k| format!("{k},{}\n", k * k)).collect();
        std::fs::write(&from, format!("step,value\n{rows}")).unwrap();
        let to = dir.join("thin.csv");
        copy_every(&from, &to, 5).unwrap();
        assert_eq!(
            std::fs::read_to_string(&to).unwrap(),
            "step,value\n0,0\n5,25\n10,100\n11,121\n"
        );
        copy_every(&from, &to, 1).unwrap();
        assert_eq!(
            std::fs::read_to_string(&to).unwrap(),
            std::fs::read_to_string(&from).unwrap()
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
