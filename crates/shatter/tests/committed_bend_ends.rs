//! The committed bend runs under docs/results/data ended by the rules as they
//! stand (docs/model.md §2.5): a run recorded `relaxed` has its force peak and
//! its last break at least one relaxation window (`run.relax_travel_cells` of
//! plate travel) before its last step and, at that step, a kinetic energy
//! below `run.relax_kinetic_fraction` of the elastic energy at the peak
//! (`is_relaxed`); a run recorded `cut_through` has every interface beam
//! broken. Until 2026-12-25 the relaxation test could pass before the peak
//! (docs/results.md part A, point 0023 of the medium stretching campaign);
//! a run cut short that way would fail here.

use std::path::{Path, PathBuf};

use shatter_2d::bending::{is_relaxed, relax_steps};

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results/data")
}

fn bend_dirs(root: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    entries.sort();
    for path in entries {
        if path.join("summary.json").is_file() && path.join("interface.csv").is_file() {
            out.push(path.clone());
        }
        bend_dirs(&path, out);
    }
}

/// The last data line of a CSV file, split at commas.
fn last_row(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let line = text.lines().rfind(|l| !l.is_empty()).unwrap();
    line.split(',').map(str::to_owned).collect()
}

#[test]
fn committed_bend_runs_ended_by_the_rules() {
    let root = data();
    if !root.is_dir() {
        return; // a packaged crate, without the repository's docs
    }
    let mut dirs = Vec::new();
    bend_dirs(&root, &mut dirs);
    let (mut relaxed, mut cut) = (0, 0);
    for dir in &dirs {
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
                .unwrap();
        let name = dir.display();
        let number = |k: &str| s[k].as_f64().unwrap_or_else(|| panic!("{name}: no {k}"));
        match s["stop_reason"].as_str().unwrap() {
            "relaxed" => {
                let cfg: toml::Value =
                    toml::from_str(&std::fs::read_to_string(dir.join("config.toml")).unwrap())
                        .unwrap();
                let key = |t: &str, k: &str| cfg[t][k].as_float().unwrap();
                let dt = number("dt");
                let window = relax_steps(
                    key("run", "relax_travel_cells"),
                    key("bar", "cell_size"),
                    key("plates", "velocity"),
                    dt,
                );
                // breaks.csv: step first; timeseries.csv: the last row is the last step
                let last_break: u64 = last_row(&dir.join("breaks.csv"))[0].parse().unwrap();
                let ts = last_row(&dir.join("timeseries.csv"));
                let (step, kinetic): (u64, f64) = (ts[0].parse().unwrap(), ts[5].parse().unwrap());
                assert_eq!(step, s["steps"].as_u64().unwrap(), "{name}");
                let limit = key("run", "relax_kinetic_fraction") * number("elastic_energy_at_peak");
                let peak = s["peak_step"].as_u64().unwrap();
                assert!(
                    is_relaxed(true, step, peak, last_break, window, kinetic, limit),
                    "{name}: ended relaxed at step {step} with the peak at {peak}, the last \
                     break at {last_break}, a window of {window} steps, KE {kinetic} \
                     against {limit}"
                );
                relaxed += 1;
            }
            "cut_through" => {
                assert_eq!(
                    s["broken_interface_beams"], s["interface_beams"],
                    "{name}: cut through with intact interface beams"
                );
                cut += 1;
            }
            _ => {}
        }
    }
    assert!(
        relaxed >= 50 && cut >= 1,
        "{relaxed} relaxed, {cut} cut-through runs"
    );
}
