//! The light copies of runs committed under docs/results/data, written by
//! earlier builds, still read through the schema: every `summary.json` as the
//! summary of its experiment, and every table whose copies keep all the
//! columns as its row type (`fragments.csv` and the impact `timeseries.csv`
//! of older runs hold fewer, and are read by column, see `column!`).

use std::path::{Path, PathBuf};

use shatter_io::schema::{
    BendBreakRow, BendSummary, BendTimeseriesRow, FragmentHistoryRow, HalfHeightRow, ImpactSummary,
    InterfaceRow, ParticleRow, StressMapRow, SummaryHead, parse_summary, read_rows,
};

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results/data")
}

/// Every directory under `root` that holds `summary.json`.
fn run_dirs(root: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            if path.join("summary.json").is_file() {
                out.push(path.clone());
            }
            run_dirs(&path, out);
        }
    }
}

#[test]
fn every_committed_run_reads_through_the_schema() {
    let root = data();
    if !root.is_dir() {
        // a packaged crate, without the repository's docs
        return;
    }
    let mut dirs = Vec::new();
    run_dirs(&root, &mut dirs);
    let (mut impact, mut bend) = (0, 0);
    for dir in &dirs {
        let path = dir.join("summary.json");
        let text = std::fs::read_to_string(&path).unwrap();
        let head = SummaryHead::parse(&text, &path).unwrap();
        match head.experiment.as_deref() {
            Some("impact") => {
                parse_summary::<ImpactSummary>(&text, &path).unwrap_or_else(|e| panic!("{e}"));
                impact += 1;
            }
            Some("bend") => {
                parse_summary::<BendSummary>(&text, &path).unwrap_or_else(|e| panic!("{e}"));
                for table in [
                    read_rows::<BendBreakRow>(dir).map(|r| r.len()),
                    read_rows::<BendTimeseriesRow>(dir).map(|r| r.len()),
                    read_rows::<InterfaceRow>(dir).map(|r| r.len()),
                ] {
                    table.unwrap_or_else(|e| panic!("{e}"));
                }
                if dir.join("half_height.csv").is_file() {
                    read_rows::<HalfHeightRow>(dir).unwrap_or_else(|e| panic!("{e}"));
                    read_rows::<StressMapRow>(dir).unwrap_or_else(|e| panic!("{e}"));
                }
                bend += 1;
            }
            other => panic!("{}: experiment {other:?}", path.display()),
        }
        if dir.join("fragment_history.csv").is_file() {
            read_rows::<FragmentHistoryRow>(dir).unwrap_or_else(|e| panic!("{e}"));
        }
        if dir.join("particles.csv").is_file() {
            read_rows::<ParticleRow>(dir).unwrap_or_else(|e| panic!("{e}"));
        }
    }
    assert!(impact > 0 && bend > 0, "{impact} impact, {bend} bend runs");
}
