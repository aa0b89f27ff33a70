//! Bad input to `shatter impact` exits with code 2, names the key on stderr,
//! and leaves nothing behind: the `--out` directory is not created, and an
//! existing non-empty one is not touched without `--force`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A scratch directory of its own for each test, removed on drop.
struct Scratch(PathBuf);

impl Scratch {
    fn new(test: &str) -> Self {
        let dir =
            std::env::temp_dir().join(format!("shatter-bad-config-{}-{test}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("create scratch dir");
        Scratch(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs `shatter impact` in `cwd` with the given arguments.
fn shatter_impact(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shatter"))
        .current_dir(cwd)
        .arg("impact")
        .args(args)
        .output()
        .expect("run the shatter binary")
}

/// A bad config: a file (`None`: no `--config`), extra arguments, and what
/// stderr must contain.
struct Bad {
    what: &'static str,
    file: Option<&'static str>,
    args: &'static [&'static str],
    stderr_has: &'static [&'static str],
}

const BAD: &[Bad] = &[
    Bad {
        what: "typo in a key",
        file: Some("[breaking]\nweibul_shape = 2.0\n"),
        args: &[],
        stderr_has: &[
            "config.toml:2",
            "breaking.weibul_shape",
            "breaking.weibull_shape",
        ],
    },
    Bad {
        what: "unknown table",
        file: Some("[materail]\nparticle_density = 2500.0\n"),
        args: &[],
        stderr_has: &["config.toml:1", "materail"],
    },
    Bad {
        what: "string for a number",
        file: Some("[sample]\nradius = \"big\"\n"),
        args: &[],
        stderr_has: &["config.toml:2", "sample.radius", "wrong type"],
    },
    Bad {
        what: "negative radius",
        file: Some("[sample]\nradius = -3.5e-3\n"),
        args: &[],
        stderr_has: &["config.toml:2", "sample.radius = -3.5e-3"],
    },
    Bad {
        what: "Poisson ratio 0.5",
        file: Some("[material]\nparticle_poisson_ratio = 0.5\n"),
        args: &[],
        stderr_has: &[
            "config.toml:2",
            "material.particle_poisson_ratio",
            "(-1, 0.5)",
        ],
    },
    Bad {
        what: "plate contact modulus -1",
        file: Some("[plate]\ncontact_modulus = -1.0\n"),
        args: &[],
        stderr_has: &["config.toml:2", "plate.contact_modulus"],
    },
    Bad {
        what: "dt too large",
        file: Some("[run]\ndt = 1e-6\n"),
        args: &[],
        stderr_has: &["config.toml:2", "run.dt = 1e-6"],
    },
    Bad {
        what: "strain threshold 0",
        file: Some("[breaking]\nstrain_threshold = 0.0\n"),
        args: &[],
        stderr_has: &["config.toml:2", "breaking.strain_threshold"],
    },
    Bad {
        what: "Weibull shape 0",
        file: Some("[breaking]\nthresholds = \"weibull\"\nweibull_shape = 0\n"),
        args: &[],
        stderr_has: &["config.toml:3", "breaking.weibull_shape"],
    },
    Bad {
        what: "unknown integrator",
        file: Some("[run]\nintegrator = \"rk4\"\n"),
        args: &[],
        stderr_has: &["config.toml:2", "run.integrator", "gear6"],
    },
    Bad {
        what: "unknown beam model",
        file: Some("[material]\nbeam_model = \"stiff\"\n"),
        args: &[],
        stderr_has: &["config.toml:2", "material.beam_model", "euler-bernoulli"],
    },
    Bad {
        what: "small diameter above the large one",
        file: Some("[sample]\ndiameter_small = 0.6e-3\n"),
        args: &[],
        stderr_has: &["config.toml:2", "sample.diameter_small"],
    },
    Bad {
        what: "TOML syntax error",
        file: Some("[sample]\nradius = = 1\n"),
        args: &[],
        stderr_has: &["config.toml:2:", "TOML syntax error"],
    },
    Bad {
        what: "unknown --set key",
        file: None,
        args: &["--set", "sample.radus=1e-3"],
        stderr_has: &["--set sample.radus=1e-3", "sample.radus", "sample.radius"],
    },
    Bad {
        what: "bad --set value",
        file: None,
        args: &["--set", "breaking.rule=ductile"],
        stderr_has: &["--set breaking.rule=ductile", "breaking.rule", "plastic"],
    },
    Bad {
        what: "bad value in the file, overridden by a bad --set",
        file: Some("[impact]\nvelocity = -1\n"),
        args: &["--set", "impact.velocity=0"],
        stderr_has: &["--set impact.velocity=0", "impact.velocity = 0"],
    },
];

#[test]
fn bad_configs_exit_2_name_the_key_and_create_nothing() {
    let scratch = Scratch::new("cases");
    for (i, bad) in BAD.iter().enumerate() {
        let case = scratch.0.join(format!("case{i}"));
        std::fs::create_dir(&case).unwrap();
        let out = case.join("run");
        let mut args: Vec<String> =
            vec!["--quiet".into(), "--out".into(), out.display().to_string()];
        if let Some(text) = bad.file {
            let path = case.join("config.toml");
            std::fs::write(&path, text).unwrap();
            args.extend(["--config".into(), path.display().to_string()]);
        }
        args.extend(bad.args.iter().map(ToString::to_string));
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let output = shatter_impact(&case, &args);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(
            output.status.code(),
            Some(2),
            "{}: stderr {stderr}",
            bad.what
        );
        assert!(
            stderr.starts_with("error: "),
            "{}: stderr {stderr}",
            bad.what
        );
        for want in bad.stderr_has {
            assert!(
                stderr.contains(want),
                "{}: stderr {stderr:?} lacks {want:?}",
                bad.what
            );
        }
        assert!(!out.exists(), "{}: {} was created", bad.what, out.display());
        assert!(
            !case.join("runs").exists(),
            "{}: runs/ was created",
            bad.what
        );
    }
}

#[test]
fn unreadable_config_file_exits_2() {
    let scratch = Scratch::new("unreadable");
    let out = scratch.0.join("run");
    let missing = scratch.0.join("no-such.toml");
    let output = shatter_impact(
        &scratch.0,
        &[
            "--quiet",
            "--config",
            &missing.display().to_string(),
            "--out",
            &out.display().to_string(),
        ],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "stderr {stderr}");
    assert!(
        stderr.contains(&format!("cannot read config file {}", missing.display())),
        "{stderr}"
    );
    assert!(!out.exists());
}

#[test]
fn non_empty_out_without_force_exits_2_and_keeps_its_contents() {
    let scratch = Scratch::new("non-empty");
    let out = scratch.0.join("run");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("precious.txt"), "keep me\n").unwrap();
    std::fs::create_dir(out.join("vtk")).unwrap();
    std::fs::write(out.join("vtk").join("frame.vtu"), "<VTKFile/>\n").unwrap();
    // A valid config, so that only the directory is refused; the short run
    // limits the damage if it were not.
    let output = shatter_impact(
        &scratch.0,
        &[
            "--quiet",
            "--set",
            "run.dt=1e-10",
            "--set",
            "run.max_time=1e-9",
            "--out",
            &out.display().to_string(),
        ],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "stderr {stderr}");
    assert!(stderr.contains(&out.display().to_string()), "{stderr}");
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["precious.txt", "vtk"]);
    assert_eq!(
        std::fs::read_to_string(out.join("precious.txt")).unwrap(),
        "keep me\n"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("vtk").join("frame.vtu")).unwrap(),
        "<VTKFile/>\n"
    );
}
