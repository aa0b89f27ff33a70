//! The fuzz targets: each generates its inputs, writes them where the reader
//! expects them, and calls the readers. A reader may refuse any input with
//! an error; it must not panic. A few cheap invariants are checked too.

use std::cell::Cell;
use std::ffi::OsStr;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use clap::Parser;
use proptest::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;
use shatter::bend_run::BendRun;
use shatter::campaign::Campaign;
use shatter::driver::ResumeArgs;
use shatter::impact_run::ImpactRun;
use shatter_2d::bending::Bend;
use shatter_2d::config::BendConfig;
use shatter_3d::config::ImpactConfig;
use shatter_3d::impact::Impact;
use shatter_analysis::bend_input::{load_bend_runs, read_bend_run};
use shatter_analysis::input::{Contents, load_runs, read_collected};
use shatter_core::validate::Validate;
use shatter_io::checkpoint::{self, LATEST, PREVIOUS, decode, decode_head, unframe};
use shatter_io::config::{ConfigSource, load, to_resolved_toml};
use shatter_io::schema::{
    BendBreakRow, BendSummary, BendTimeseriesRow, BreakRow, FragmentHistoryRow, FragmentRow,
    HalfHeightRow, HealRow, ImpactSummary, ImpactTimeseriesRow, InterfaceRow, ParticleRow, Row,
    StressMapRow, parse_summary, read_rows_from, read_summary,
};

use crate::checkpoint_bytes::{CheckpointCase, Payloads, Store, checkpoint_case};
use crate::run_files::{TABLES, csv_table, summary};
use crate::runner::{Found, Runner, overwrite};
use crate::toml_text::{BASE_FILE, Keys, campaign_file, config_file, set_arg, set_args};

/// One experiment's config: its source and keys.
struct Experiment {
    name: &'static str,
    source: ConfigSource<'static>,
    keys: Arc<Keys>,
}

fn experiments() -> [Experiment; 2] {
    let of = |name: &str| {
        let e = shatter::driver::EXPERIMENTS
            .iter()
            .find(|e| e.name == name)
            .expect("the driver registers impact and bend");
        Experiment {
            name: e.name,
            source: *e.source,
            keys: Keys::of(e.name, e.source.default_toml),
        }
    };
    [of("impact"), of("bend")]
}

/// Loads a config of `experiment` and, when it loads, checks that its
/// resolved TOML (what a run directory's `config.toml` holds) loads again
/// to the same config. Whether it loaded.
fn load_config(
    experiment: &str,
    file: Option<&Path>,
    sets: &[String],
    seed: Option<u64>,
    scratch: &Path,
) -> Result<bool, String> {
    match experiment {
        "impact" => {
            load_and_reload::<ImpactConfig>(&shatter::impact_run::SOURCE, file, sets, seed, scratch)
        }
        _ => load_and_reload::<BendConfig>(&shatter::bend_run::SOURCE, file, sets, seed, scratch),
    }
}

fn load_and_reload<T>(
    source: &ConfigSource,
    file: Option<&Path>,
    sets: &[String],
    seed: Option<u64>,
    scratch: &Path,
) -> Result<bool, String>
where
    T: DeserializeOwned + Serialize + Validate,
{
    let Ok(config) = load::<T>(source, file, sets, seed) else {
        return Ok(false);
    };
    let resolved = to_resolved_toml(&config);
    let path = scratch.join("resolved.toml");
    overwrite(&path, &resolved).map_err(|e| e.to_string())?;
    match load::<T>(source, Some(&path), &[], None) {
        Ok(again) if to_resolved_toml(&again) == resolved => Ok(true),
        Ok(again) => Err(format!(
            "the resolved config loads as another config:\n{resolved}\n---\n{}",
            to_resolved_toml(&again)
        )),
        Err(e) => Err(format!(
            "the resolved config does not load again: {e}\n{resolved}"
        )),
    }
}

/// A config file given with `--config` (and a few `--set` and `--seed`):
/// generated from the real keys, the default with edits, raw text, not UTF-8.
pub fn config(run: &Runner) -> Result<u64, Found> {
    let [impact, bend] = experiments();
    let case = |e: &Experiment| {
        let name = e.name;
        let text = config_file(&e.keys, e.source.default_toml);
        let file = prop_oneof![
            12 => text.clone().prop_map(String::into_bytes),
            1 => (text, any::<prop::sample::Index>()).prop_map(|(t, at)| {
                let mut bytes = t.into_bytes();
                let k = at.index(bytes.len() + 1);
                bytes.insert(k, 0xFF);
                bytes
            }),
        ];
        (
            Just(name),
            file,
            prop::collection::vec(set_arg(&e.keys), 0..2),
            prop::option::weighted(0.2, any::<u64>()),
        )
    };
    let path = run.scratch.join("config.toml");
    run.check(
        prop_oneof![case(&impact), case(&bend)],
        |(experiment, file, sets, seed)| {
            overwrite(&path, file).map_err(|e| e.to_string())?;
            load_config(experiment, Some(&path), sets, *seed, run.scratch)
        },
    )
}

/// `--set KEY=VALUE` arguments (and `--seed`) without a config file.
pub fn set(run: &Runner) -> Result<u64, Found> {
    let [impact, bend] = experiments();
    let case = |e: &Experiment| {
        (
            Just(e.name),
            set_args(&e.keys),
            prop::option::weighted(0.2, any::<u64>()),
        )
    };
    run.check(
        prop_oneof![case(&impact), case(&bend)],
        |(experiment, sets, seed)| load_config(experiment, None, sets, *seed, run.scratch),
    )
}

/// Real campaign files of the repository, to edit (none when it is not there).
fn example_campaigns() -> Arc<Vec<String>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../campaigns");
    let mut texts: Vec<String> = fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|entry| entry.path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter_map(|p| fs::read_to_string(p).ok())
        .collect();
    texts.sort();
    if texts.is_empty() {
        texts.push("experiment = \"impact\"\nseeds = [1, 2]\n\n[set]\n\"sample.radius\" = 1.5e-3\n\n[grid]\n\"impact.velocity\" = [300.0, 400.0]\n".to_string());
    }
    Arc::new(texts)
}

/// Names of campaign files: the stem names the campaign unless `name` does.
const CAMPAIGN_FILES: &[&str] = &["campaign.toml", "a campaign!.toml", ".toml", "-.toml"];

/// Campaign files (`shatter sweep FILE`), with a base config beside them
/// sometimes; a campaign that loads is expanded into its points, and the
/// points of a small one are checked with the experiment's loader.
pub fn campaign(run: &Runner) -> Result<u64, Found> {
    let [impact, bend] = experiments();
    let examples = example_campaigns();
    let case = |e: &Experiment| {
        (
            prop::sample::select(CAMPAIGN_FILES),
            campaign_file(&e.keys, &examples),
            prop::option::weighted(0.6, config_file(&e.keys, e.source.default_toml)),
        )
    };
    let base = run.scratch.join(BASE_FILE);
    run.check(
        prop_oneof![case(&impact), case(&bend)],
        |(name, text, base_text)| {
            let file = run.scratch.join(name);
            overwrite(&file, text).map_err(|e| e.to_string())?;
            match base_text {
                Some(t) => overwrite(&base, t).map_err(|e| e.to_string())?,
                None => {
                    let _ = fs::remove_file(&base);
                }
            }
            let Ok(campaign) = Campaign::load(&file) else {
                return Ok(false);
            };
            let count = campaign
                .grid
                .iter()
                .try_fold(campaign.seeds.len(), |n, a| n.checked_mul(a.values.len()));
            match count {
                Some(n) if n <= 1000 => {
                    let points = campaign.points();
                    if points.len() != n {
                        return Err(format!(
                            "{} points, but {} seeds times the grid make {n}",
                            points.len(),
                            campaign.seeds.len()
                        ));
                    }
                    for point in &points {
                        campaign.sets(point);
                    }
                    if n <= 4 {
                        let _ = campaign.validate(&points);
                    }
                }
                _ => {}
            }
            Ok(true)
        },
    )
}

/// Decodes `payload` as each state the driver saves; whether one decoded.
fn decode_states(payload: &[u8]) -> bool {
    let _ = decode_head::<String>(payload);
    let impact = decode::<Impact>(payload).is_ok();
    let impact_run = decode::<ImpactRun>(payload).is_ok();
    let bend = decode::<Bend>(payload).is_ok();
    let bend_run = decode::<BendRun>(payload).is_ok();
    impact || impact_run || bend || bend_run
}

/// `shatter resume` of a run directory, with the arguments parsed as the
/// command line gives them.
#[derive(Parser)]
struct Resume {
    #[command(flatten)]
    args: ResumeArgs,
}

/// Checkpoint files: `unframe` and the decoders of the driver's states on
/// bytes in memory; `checkpoint::load` and `shatter resume` on a run
/// directory holding them (one without `config.toml`, so that a checkpoint
/// that decodes is refused before any simulation).
pub fn checkpoint(run: &Runner) -> Result<u64, Found> {
    let payloads = Payloads::build();
    let dir = run.scratch.join("run");
    fs::create_dir_all(&dir).map_err(io_found)?;
    let named = dir.join(LATEST);
    let resume = Resume::parse_from([
        OsStr::new("resume"),
        dir.as_os_str(),
        OsStr::new("--threads=1"),
        OsStr::new("--quiet"),
    ]);
    run.check(checkpoint_case(), |case: &CheckpointCase| {
        let payload = case.payload(&payloads);
        let decoded = decode_states(&payload);
        let file = case.file(&payload);
        let intact = case.framed && case.header.is_none() && case.frame_edits.is_empty();
        match unframe(&file, &named) {
            Ok(back) => {
                if intact && back != payload.as_slice() {
                    return Err("a frame unframes to another payload".to_string());
                }
                decode_states(back);
            }
            Err(e) if intact => return Err(format!("a whole frame is refused: {e}")),
            Err(_) => {}
        }
        if let Store::RunDir(previous) = &case.store {
            overwrite(&named, &file).map_err(|e| e.to_string())?;
            let prev = dir.join(PREVIOUS);
            match previous {
                Some(bytes) => overwrite(&prev, bytes).map_err(|e| e.to_string())?,
                None => {
                    let _ = fs::remove_file(&prev);
                }
            }
            if let Ok((_, loaded)) = checkpoint::load(&dir) {
                decode_states(&loaded);
            }
            if shatter::driver::resume(&resume.args).is_ok() {
                return Err("a generated checkpoint resumed without a config.toml".to_string());
            }
        }
        Ok(decoded)
    })
}

fn io_found(e: std::io::Error) -> Found {
    Found {
        message: format!("cannot prepare the scratch directory: {e}"),
        input: String::new(),
    }
}

/// Reads the table at `path` as the row type of index `k` in
/// [`TABLES`] (none for the collected table).
fn read_as_row(path: &Path, k: usize) {
    fn read<R: Row>(path: &Path) {
        let _ = read_rows_from::<R>(path);
    }
    let readers: [fn(&Path); 11] = [
        read::<BreakRow>,
        read::<BendBreakRow>,
        read::<ImpactTimeseriesRow>,
        read::<BendTimeseriesRow>,
        read::<FragmentRow>,
        read::<ParticleRow>,
        read::<HealRow>,
        read::<FragmentHistoryRow>,
        read::<InterfaceRow>,
        read::<HalfHeightRow>,
        read::<StressMapRow>,
    ];
    if let Some(reader) = k.checked_sub(1).and_then(|k| readers.get(k)) {
        reader(path);
    }
}

fn write_or_remove(path: &Path, contents: Option<&[u8]>) -> Result<(), String> {
    match contents {
        Some(bytes) => overwrite(path, bytes).map_err(|e| e.to_string()),
        None => {
            let _ = fs::remove_file(path);
            Ok(())
        }
    }
}

/// Run directories: `summary.json` through the schema, every CSV table as
/// every row type, and the analysis crate's readers of impact runs, bend
/// runs and collected tables on a directory of a summary, a config and one
/// table.
pub fn run_dir(run: &Runner) -> Result<u64, Found> {
    let [impact, bend] = experiments();
    let configs = prop_oneof![
        config_file(&impact.keys, impact.source.default_toml),
        config_file(&bend.keys, bend.source.default_toml),
    ];
    let strategy = (
        prop::option::weighted(0.9, summary()),
        prop::option::weighted(0.7, configs),
        csv_table(),
        any::<prop::sample::Index>(),
    );
    let dir = run.scratch.join("run");
    fs::create_dir_all(&dir).map_err(io_found)?;
    let dirs = [dir.clone()];
    let last_table = Cell::new(None::<PathBuf>);
    run.check(
        strategy,
        |(summary_text, config_text, (table, csv), other)| {
            let summary_path = dir.join("summary.json");
            let mut read = false;
            if let Some(text) = summary_text {
                read |= parse_summary::<ImpactSummary>(text, &summary_path).is_ok();
                read |= parse_summary::<BendSummary>(text, &summary_path).is_ok();
            }
            write_or_remove(&summary_path, summary_text.as_deref().map(str::as_bytes))?;
            write_or_remove(
                &dir.join("config.toml"),
                config_text.as_deref().map(str::as_bytes),
            )?;
            let table_path = dir.join(TABLES[*table].file);
            if let Some(last) = last_table.replace(Some(table_path.clone()))
                && last != table_path
            {
                let _ = fs::remove_file(last);
            }
            overwrite(&table_path, csv).map_err(|e| e.to_string())?;
            // As its own row type and as another one (building a CSV reader
            // costs more than reading these small tables).
            read_as_row(&table_path, *table);
            read_as_row(&table_path, other.index(TABLES.len()));
            let _ = read_summary::<ImpactSummary>(&dir);
            let _ = read_summary::<BendSummary>(&dir);
            let _ = read_collected(&table_path);
            let every_file = Contents {
                fragments: true,
                damage_series: true,
            };
            let _ = load_runs(&dirs, every_file);
            let _ = load_runs(&dirs, Contents::default());
            let _ = read_bend_run(&dir, "fuzz");
            let _ = load_bend_runs(&dirs);
            Ok(read)
        },
    )
}
