//! End-to-end tests of `shatter analyze bend-*` (docs/experiments.md A1–A6): on a
//! hand-written campaign of bend run directories every table and plot is
//! written and parses, with the fits the data allow; bad inputs and options are
//! refused with messages that name them; a tiny real `shatter bend` run goes
//! through `bend-all`.

use std::fmt::Write as _;
use std::path::Path;

use shatter_io::rundir::write_json;
use shatter_io::schema::{BendSummary, Cost, Provenance, SCHEMA_VERSION};

mod common;
use common::{Scratch, shatter};

const L_P: f64 = 1e-3;
/// Interface beams 0..BEAMS at heights k + 0.5 l_p; depth BEAMS l_p.
const BEAMS: usize = 20;

/// A small deterministic generator (64-bit LCG, high bits) for the break orders.
struct Lcg(u64);

impl Lcg {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
}

fn height(k: usize) -> f64 {
    (k as f64 + 0.5) * L_P
}

/// Writes one bend run directory of the stretching limit with Weibull `m`.
fn write_run(dir: &Path, m: f64, seed: u64) {
    std::fs::create_dir_all(dir).unwrap();
    let mut rng = Lcg(seed * 7919 + (m * 1000.0) as u64);
    let depth = BEAMS as f64 * L_P;
    let dt = 1e-8;
    // break order: by height with disorder; steps in bursts and quiet periods
    let mut keys: Vec<(f64, usize)> = (0..BEAMS)
        .map(|k| (k as f64 + 4.0 * rng.uniform(), k))
        .collect();
    keys.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut step = 1000u64;
    let mut breaks =
        String::from("step,time,beam,i,j,x,y,z,strain,theta_i,theta_j,mode,energy,y_interface\n");
    let mut broken = vec![false; BEAMS];
    let mut half: Option<Vec<bool>> = None;
    let mut events: Vec<(u64, usize)> = Vec::new();
    for &(_, k) in &keys {
        step += if rng.uniform() < 0.6 {
            1 + (4.0 * rng.uniform()) as u64
        } else {
            50 + (500.0 * rng.uniform()) as u64
        };
        events.push((step, k));
        writeln!(
            breaks,
            "{step},{},{},{k},{},0.015,{},0.0,0.06,0.0,0.0,stretch,1e-3,{}",
            step as f64 * dt,
            100 + k,
            k + 1,
            height(k),
            height(k)
        )
        .unwrap();
    }
    // the half-height moment: after the first step with the tip at or above depth/2
    for (n, &(s, k)) in events.iter().enumerate() {
        broken[k] = true;
        let step_done = events.get(n + 1).is_none_or(|e| e.0 != s);
        let tip = broken.iter().position(|b| !b).unwrap_or(BEAMS);
        let tip_height = if tip < BEAMS { height(tip) } else { depth };
        if step_done && half.is_none() && tip_height >= 0.5 * depth {
            half = Some(broken.clone());
        }
    }
    std::fs::write(dir.join("breaks.csv"), breaks).unwrap();
    let mut iface =
        String::from("beam,y_interface,x_mid,y_mid,edge_length,strain_threshold,theta_threshold\n");
    for k in 0..BEAMS {
        writeln!(
            iface,
            "{},{},0.015,{},1e-3,0.05,1.7",
            100 + k,
            height(k),
            height(k)
        )
        .unwrap();
    }
    std::fs::write(dir.join("interface.csv"), iface).unwrap();
    let broken_at_half = half.expect("the tip passes half height");
    let tip = broken_at_half.iter().position(|b| !b).unwrap();
    let mut hh = String::from("beam,y_interface,intact,strain,axial_stress\n");
    for (k, &broken) in broken_at_half.iter().enumerate() {
        let ok = !broken;
        // tension decaying ahead of the tip, compression near the top
        let r = (k as f64 - tip as f64).max(0.0);
        let stress = if ok {
            2e8 * (r + 1.0).powf(-0.5) * (-r / 6.0).exp() - 2e7 * (k as f64 / BEAMS as f64)
        } else {
            0.0
        };
        writeln!(
            hh,
            "{},{},{ok},{},{stress}",
            100 + k,
            height(k),
            stress / 1e10
        )
        .unwrap();
    }
    std::fs::write(dir.join("half_height.csv"), hh).unwrap();
    let mut map = String::from("x,y,axial_stress,intact\n");
    for ix in 0..40 {
        for iy in 0..BEAMS {
            let (x, y) = ((ix as f64 + 0.5) * L_P, (iy as f64 + 0.5) * L_P);
            writeln!(map, "{x},{y},{},true", 1e8 * (0.5 - y / depth)).unwrap();
        }
    }
    std::fs::write(dir.join("stress_map.csv"), map).unwrap();
    let mut ts = String::from(
        "step,time,plate_force,plate_displacement,interface_damage,kinetic_energy,elastic_energy\n",
    );
    for k in 0..=100 {
        let t = k as f64 * 1e-6;
        let f = 100.0
            * if k <= 60 {
                k as f64 / 60.0
            } else {
                (100 - k) as f64 / 40.0
            };
        writeln!(ts, "{},{t},{f},{},0,0,0", k * 100, 2.0 * t).unwrap();
    }
    std::fs::write(dir.join("timeseries.csv"), ts).unwrap();
    let damage = 0.1 + 0.5 * m.powf(-0.8) + if seed.is_multiple_of(2) { 0.01 } else { -0.01 };
    let summary = BendSummary {
        provenance: Provenance {
            shatter_version: "0.1.0".into(),
            shatter_commit: None,
            schema_version: SCHEMA_VERSION,
            experiment: "bend".into(),
            seed,
            stop_reason: "cut_through".into(),
            steps: step,
            time: step as f64 * dt,
            dt,
        },
        limit: "stretching".into(),
        weibull_shape: m,
        cell_size: L_P,
        length: 40.0 * L_P,
        depth,
        omega_max: 1e7,
        polygons: 800,
        beams: 2400,
        interface_beams: BEAMS as u64,
        broken_interface_beams: BEAMS as u64,
        interface_damage: 1.0,
        peak_force: 100.0,
        peak_time: 6e-5,
        peak_step: 6000,
        peak_displacement: 1.2e-4,
        elastic_energy_at_peak: 1e-3,
        max_kinetic_energy_after_peak: 1e-4,
        kinetic_ratio_after_peak: 0.1,
        damage_before_peak: damage,
        broken_before_peak: (damage * BEAMS as f64) as u64,
        bursts: 5,
        t_corr: 10.0 * dt,
        t_corr_steps: 10.0,
        load_transfer_time: 40.0 * dt,
        t_corr_over_transfer_time: 0.25,
        max_breaks_per_step: 1,
        last_break_time: Some(step as f64 * dt),
        half_height_step: None,
        half_height_time: None,
        final_plate_force: 0.0,
        final_plate_displacement: 2e-4,
        loading_plate: 0,
        released_energy: 1e-3,
        max_plate_overlap_over_mean_area: 0.01,
        warnings: Vec::new(),
        max_sideways_shift_cells: Some(0.1),
        candidate_rebuilds: 3,
        cost: Cost {
            snapshots: 0,
            threads: 1,
            build_seconds: 0.0,
            wall_seconds: 1.0,
            steps_per_second: 1e4,
            estimated_memory_bytes: Some(1e6),
        },
        citations: Vec::new(),
    };
    write_json(&dir.join("summary.json"), &summary).unwrap();
    std::fs::write(
        dir.join("config.toml"),
        format!(
            "seed = {seed}\n[bar]\ncell_size = 1e-3\nlength_cells = 40\ndepth_cells = {BEAMS}\n\
             [breaking]\nlimit = \"stretching\"\nweibull_shape = {m}\n\
             [output]\nburst_correlation_steps = 10.0\n"
        ),
    )
    .unwrap();
}

/// A campaign directory `points/*` of 4 values of m × 3 seeds.
fn write_campaign(root: &Path) {
    for m in [2.0, 3.0, 5.0, 10.0] {
        for seed in 1..=3 {
            write_run(&root.join(format!("points/m{m}_s{seed}")), m, seed);
        }
    }
}

fn analyze(cwd: &Path, args: &[&str]) -> (Option<i32>, String, String) {
    let mut all = vec!["analyze"];
    all.extend_from_slice(args);
    let out = shatter(cwd, &all);
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The rows of a CSV table as header → value maps.
fn rows(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap_or_else(|| panic!("{} is empty", path.display()))
        .split(',')
        .map(str::to_string)
        .collect();
    lines
        .map(|l| {
            let fields = split_csv(l);
            assert_eq!(fields.len(), header.len(), "{}: {l}", path.display());
            header.iter().cloned().zip(fields).collect()
        })
        .collect()
}

/// Splits one CSV line, honouring double quotes.
fn split_csv(line: &str) -> Vec<String> {
    let (mut out, mut field, mut quoted) = (Vec::new(), String::new(), false);
    for c in line.chars() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut field)),
            c => field.push(c),
        }
    }
    out.push(field);
    out
}

fn value(row: &std::collections::HashMap<String, String>, key: &str) -> f64 {
    row[key]
        .parse()
        .unwrap_or_else(|_| panic!("`{key}` = `{}` is not a number", row[key]))
}

#[test]
fn bend_all_writes_every_table_and_plot() {
    let scratch = Scratch::new("bend_all");
    let campaign = scratch.path("bend-small");
    write_campaign(&campaign);
    let out = scratch.path("out");
    let out_s = out.display().to_string();
    let (code, stdout, stderr) = analyze(
        &scratch.0,
        &[
            "bend-all",
            campaign.to_str().unwrap(),
            "--out",
            &out_s,
            "--powerlaw-replicas",
            "20",
        ],
    );
    assert_eq!(code, Some(0), "stdout {stdout}\nstderr {stderr}");
    assert!(!stdout.contains("skipped"), "{stdout}");
    assert!(stdout.contains("12 bend runs in 4 group(s)"), "{stdout}");
    for table in [
        "a1_force",
        "a1_force_runs",
        "a1_force_mean",
        "a1_quasi_static",
        "a2_damage",
        "a2_damage_fit",
        "a3_bursts",
        "a3_burst_runs",
        "a3_burst_distributions",
        "a3_burst_fits",
        "a3_burst_collapse",
        "a4_crack_events",
        "a4_crack_runs",
        "a4_crack_lengths",
        "a4_crack_fits",
        "a5_profile_runs",
        "a5_damage_profile",
        "a5_damage_profile_fit",
        "a6_stress_profile",
        "a6_stress_profile_fit",
        "a6_stress_map",
    ] {
        let path = out.join(format!("{table}.csv"));
        assert!(!rows(&path).is_empty(), "{table}.csv has no rows");
    }
    for plot in [
        "a1_force",
        "a2_damage",
        "a3_bursts",
        "a4_crack",
        "a5_damage_profile",
        "a6_stress_profile",
        "a6_stress_map",
    ] {
        for ext in ["png", "svg"] {
            let path = out.join(format!("{plot}.{ext}"));
            let len = std::fs::metadata(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
                .len();
            assert!(len > 1000, "{} is only {len} bytes", path.display());
        }
    }
    // A1: every run's F/F_max peaks at 1, at t/t_peak = 1
    let force = rows(&out.join("a1_force.csv"));
    assert_eq!(force.len(), 12 * 101);
    let max = force
        .iter()
        .map(|r| value(r, "force_over_max"))
        .fold(0.0, f64::max);
    assert!((max - 1.0).abs() < 1e-12, "{max}");
    // A2: D(m) = 0.1 + 0.5 m^(−0.8) ± 0.01, four m: the fit finds B, A, mu
    let fit = rows(&out.join("a2_damage_fit.csv"));
    let param = |name: &str| {
        let r = fit
            .iter()
            .find(|r| r["parameter"] == name)
            .unwrap_or_else(|| panic!("no {name} in {fit:?}"));
        value(r, "value")
    };
    assert!((param("B") - 0.1).abs() < 0.05, "B {}", param("B"));
    assert!((param("mu") - 0.8).abs() < 0.3, "mu {}", param("mu"));
    // A3: kept + dropped = detected in every run
    for r in rows(&out.join("a3_burst_runs.csv")) {
        assert_eq!(
            value(&r, "kept") + value(&r, "dropped"),
            value(&r, "bursts")
        );
    }
    // A4: one class per break, all 20 beams broken in every run
    let events = rows(&out.join("a4_crack_events.csv"));
    assert_eq!(events.len(), 12 * BEAMS);
    assert!(
        events
            .iter()
            .all(|e| ["tip_jump", "nucleation", "inside_fpz"].contains(&e["class"].as_str()))
    );
    // A5: the replay agrees with the hand-written half_height.csv in every run
    let profile_runs = rows(&out.join("a5_profile_runs.csv"));
    assert!(
        profile_runs
            .iter()
            .all(|r| r["half_height_csv"] == "agrees"),
        "{profile_runs:?}"
    );
    // A6: the map has 20 × 10 cells of 2 l_p per group, with the linear profile
    let map = rows(&out.join("a6_stress_map.csv"));
    assert_eq!(map.len(), 4 * 20 * 10);
    let bottom = map.iter().find(|c| value(c, "y") == 1.0).unwrap();
    assert!((value(bottom, "stress") - 1e8 * (0.5 - 1.0 / 20.0)).abs() < 1.0);
    // the help documents the bend measurements and their options
    let help = shatter(&scratch.0, &["analyze", "--help"]);
    let help = String::from_utf8_lossy(&help.stdout);
    for word in [
        "bend-force",
        "bend-damage",
        "bend-bursts",
        "bend-crack",
        "bend-profile",
        "bend-stress",
        "bend-all",
        "--t-corr-steps",
        "--burst-spread",
        "--waiting-after-filter",
        "--tip-window",
        "--profile-bin",
        "--map-cell",
    ] {
        assert!(help.contains(word), "`{word}` missing from analyze --help");
    }
}

/// Runs that did not end with a fracture to measure are left out and named:
/// `escaped` (the bar left the plates) and `interrupted` (not finished).
/// The quasi-static check of `bend-force` (docs/experiments.md A1): three
/// seeds at v₀ = 2 m/s (the written runs) and the same three at 4 m/s, once
/// with a phase after the peak that halves (the plate drives the crack) and
/// once with the same phase (a dynamic crack).
#[test]
fn bend_force_checks_the_phase_after_the_peak_against_the_plate_speed() {
    for (halves, verdict) in [
        (true, "plate-driven (within 25 %)"),
        (false, "not plate-driven"),
    ] {
        let scratch = Scratch::new(if halves { "qs_halves" } else { "qs_same" });
        let root = scratch.path("two-speeds");
        for seed in 1..=3 {
            // The written runs' peak is at 6e-5 s and 1.2e-4 m (2 m/s); their
            // last break is given here, after it: phases 3.0, 3.3, 3.6e-5 s.
            let phase = 3e-5 * (1.0 + 0.1 * (seed - 1) as f64);
            for (v, scale) in [(2, 1.0), (4, 0.5)] {
                let dir = root.join(format!("points/v{v}_s{seed}"));
                write_run(&dir, 3.0, seed);
                // Twice the speed: the peak at half the time, the same travel.
                let path = dir.join("summary.json");
                let mut s: serde_json::Value =
                    serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
                let t_peak = scale * 6e-5;
                let t_last = t_peak + if halves { scale * phase } else { phase };
                s["peak_time"] = t_peak.into();
                s["last_break_time"] = t_last.into();
                std::fs::write(&path, serde_json::to_string(&s).unwrap()).unwrap();
            }
        }
        let out = scratch.path("out");
        let (code, stdout, stderr) = analyze(
            &scratch.0,
            &[
                "bend-force",
                root.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
        );
        assert_eq!(code, Some(0), "stdout {stdout}\nstderr {stderr}");
        assert!(stdout.contains(verdict), "{stdout}");
        let phases = rows(&out.join("a1_quasi_static.csv"));
        assert_eq!(phases.len(), 2);
        assert_eq!(value(&phases[0], "plate_velocity"), 2.0);
        assert!((value(&phases[1], "plate_velocity") - 4.0).abs() < 1e-9);
        assert_eq!(value(&phases[0], "runs"), 3.0);
        let ratio = rows(&out.join("a1_quasi_static_ratio.csv"));
        assert_eq!(ratio.len(), 1);
        let r = value(&ratio[0], "ratio");
        let want = if halves { 2.0 } else { 1.0 };
        assert!((r - want).abs() < 1e-9, "ratio {r}, expected {want}");
        assert_eq!(ratio[0]["plate_driven"], halves.to_string());
    }
}

/// Rewrite the `stop_reason` of a campaign point that ended `cut_through`.
fn set_stop_reason(campaign: &Path, point: &str, reason: &str) {
    let path = campaign.join("points").join(point).join("summary.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let changed = text.replace("\"cut_through\"", &format!("\"{reason}\""));
    assert_ne!(text, changed);
    std::fs::write(&path, changed).unwrap();
}

#[test]
fn escaped_and_interrupted_runs_are_left_out() {
    let scratch = Scratch::new("bend_left_out");
    let campaign = scratch.path("c");
    write_campaign(&campaign);
    for (point, reason) in [("m2_s1", "escaped"), ("m3_s2", "interrupted")] {
        set_stop_reason(&campaign, point, reason);
    }
    let (code, stdout, stderr) = analyze(&scratch.0, &["bend-force", campaign.to_str().unwrap()]);
    assert_eq!(code, Some(0), "stdout {stdout}\nstderr {stderr}");
    assert!(stdout.contains("10 bend runs in 4 group(s)"), "{stdout}");
    assert!(
        stdout.contains("m2_s1 (stop `escaped`") && stdout.contains("m3_s2 (stop `interrupted`"),
        "{stdout}"
    );
    // With --include-interrupted the interrupted run is analysed as it stands
    // and named; the escaped one is still left out.
    let (code, stdout, stderr) = analyze(
        &scratch.0,
        &[
            "bend-force",
            campaign.to_str().unwrap(),
            "--include-interrupted",
        ],
    );
    assert_eq!(code, Some(0), "stdout {stdout}\nstderr {stderr}");
    assert!(stdout.contains("11 bend runs in 4 group(s)"), "{stdout}");
    assert!(stdout.contains("left out: ") && stdout.contains("m2_s1 (stop `escaped`"));
    assert!(stdout.contains("as it stands: ") && stdout.contains("m3_s2 (stop `interrupted`"));
    // A run that reached `run.max_time` is analysed by default (the tables
    // show its end) and left out, named, with --source-ends-only.
    set_stop_reason(&campaign, "m5_s1", "max_time");
    let (code, stdout, _) = analyze(&scratch.0, &["bend-force", campaign.to_str().unwrap()]);
    assert_eq!(code, Some(0));
    assert!(stdout.contains("10 bend runs in 4 group(s)"), "{stdout}");
    let (code, stdout, stderr) = analyze(
        &scratch.0,
        &[
            "bend-force",
            campaign.to_str().unwrap(),
            "--source-ends-only",
        ],
    );
    assert_eq!(code, Some(0), "stdout {stdout}\nstderr {stderr}");
    assert!(stdout.contains("9 bend runs in 4 group(s)"), "{stdout}");
    assert!(
        stdout.contains("m5_s1 (stop `max_time`") && stdout.contains("m2_s1 (stop `escaped`"),
        "{stdout}"
    );
    // the two options contradict each other
    let (code, _, stderr) = analyze(
        &scratch.0,
        &[
            "bend-force",
            campaign.to_str().unwrap(),
            "--source-ends-only",
            "--include-interrupted",
        ],
    );
    assert_eq!(code, Some(2), "{stderr}");
}

#[test]
fn bad_inputs_and_options_are_named() {
    let scratch = Scratch::new("bend_bad");
    let run = scratch.path("run");
    write_run(&run, 3.0, 1);
    let run_s = run.display().to_string();
    let (code, _, stderr) = analyze(
        &scratch.0,
        &["bend-crack", &run_s, "--tip-window", "0.6,0.4"],
    );
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("tip window"), "{stderr}");
    let (code, _, stderr) = analyze(&scratch.0, &["bend-crack", &run_s, "--tip-window", "0.5"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("--tip-window"), "{stderr}");
    let (code, _, stderr) = analyze(&scratch.0, &["bend-profile", &run_s, "--profile-bin", "0"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("profile bin"), "{stderr}");
    // a run without interface.csv cannot give A4, and says which file is missing
    std::fs::remove_file(run.join("interface.csv")).unwrap();
    let (code, _, stderr) = analyze(&scratch.0, &["bend-crack", &run_s]);
    assert_ne!(code, Some(0));
    assert!(stderr.contains("interface.csv"), "{stderr}");
    // bend-all still makes what it can and names what it skipped
    let (code, stdout, stderr) = analyze(&scratch.0, &["bend-all", &run_s]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(
        stdout.contains("skipped") && stdout.contains("interface.csv"),
        "{stdout}"
    );
    assert!(run.join("analysis/a1_force.csv").is_file());
    assert!(run.join("analysis/a3_bursts.csv").is_file());
}

#[test]
fn a_tiny_real_bend_run_goes_through_bend_all() {
    let scratch = Scratch::new("bend_real");
    let run = scratch.path("run");
    let run_s = run.display().to_string();
    let output = shatter(
        &scratch.0,
        &[
            "bend",
            "--quiet",
            "--out",
            &run_s,
            "--set",
            "bar.length_cells=24",
            "--set",
            "bar.depth_cells=10",
            "--set",
            "plates.side_cells=4",
            "--set",
            "plates.support_inset_cells=3",
            "--set",
            "plates.velocity=2.0",
            "--set",
            "run.max_time=3.2e-4",
            "--set",
            "output.snapshot_interval=0",
        ],
    );
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let (code, stdout, stderr) = analyze(
        &scratch.0,
        &["bend-all", &run_s, "--powerlaw-replicas", "10"],
    );
    assert_eq!(code, Some(0), "stdout {stdout}\nstderr {stderr}");
    let out = run.join("analysis");
    for table in [
        "a1_force",
        "a3_bursts",
        "a4_crack_events",
        "a5_profile_runs",
    ] {
        rows(&out.join(format!("{table}.csv")));
    }
    let events = rows(&out.join("a4_crack_events.csv"));
    let breaks = std::fs::read_to_string(run.join("breaks.csv")).unwrap();
    assert_eq!(events.len(), breaks.lines().count() - 1);
    // when the tip got to half height, the replay of breaks.csv agrees with half_height.csv
    if run.join("half_height.csv").is_file() {
        let p = rows(&out.join("a5_profile_runs.csv"));
        assert_eq!(p[0]["half_height_csv"], "agrees", "{p:?}");
        assert_eq!(p[0]["step"], p[0]["summary_step"], "{p:?}");
    }
}
