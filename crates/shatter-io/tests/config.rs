//! The config loader on the impact config: layering of defaults, file, `--set`
//! and `--seed`; an error for each kind of bad input that names the key (and
//! the line, for files); the resolved config round-trips; the default document
//! comments every key.

use std::path::{Path, PathBuf};

use shatter_3d::config::{BeamModel, DEFAULT_TOML, ImpactConfig, RuleName};
use shatter_core::integrator::Scheme;
use shatter_io::config::{ConfigError, ConfigSource, check_default, load, to_resolved_toml};

const IMPACT: ConfigSource<'static> = ConfigSource {
    name: "impact",
    default_toml: DEFAULT_TOML,
    presets: &[],
};

/// A scratch directory of its own for each test, removed on drop.
struct Scratch(PathBuf);

impl Scratch {
    fn new(test: &str) -> Self {
        let dir =
            std::env::temp_dir().join(format!("shatter-io-config-{}-{test}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("create scratch dir");
        Scratch(dir)
    }

    fn write(&self, name: &str, text: &str) -> PathBuf {
        let path = self.0.join(name);
        std::fs::write(&path, text).expect("write config");
        path
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn sets(args: &[&str]) -> Vec<String> {
    args.iter().map(ToString::to_string).collect()
}

fn load_file(path: &Path) -> Result<ImpactConfig, ConfigError> {
    load(&IMPACT, Some(path), &[], None)
}

#[test]
fn default_loads_and_equals_impact_default() {
    let cfg: ImpactConfig = check_default(&IMPACT).expect("the embedded default is valid");
    assert_eq!(cfg, ImpactConfig::default());
}

#[test]
fn partial_file_overrides_only_its_keys() {
    let scratch = Scratch::new("partial");
    let path = scratch.write(
        "partial.toml",
        "# only two keys\n[sample]\nradius = 5.63e-3\n\n[breaking]\nthresholds = \"weibull\"\n",
    );
    let cfg = load_file(&path).expect("partial file loads");
    let mut expected = ImpactConfig::default();
    expected.sample.radius = 5.63e-3;
    expected.breaking.thresholds = shatter_3d::config::ThresholdKind::Weibull;
    assert_eq!(cfg, expected);
}

#[test]
fn inline_and_dotted_tables_merge_too() {
    let scratch = Scratch::new("inline");
    let path = scratch.write(
        "inline.toml",
        "sample = { radius = 7.03e-3 }\nmaterial.particle_density = 2500\n",
    );
    let cfg = load_file(&path).expect("inline and dotted tables load");
    let mut expected = ImpactConfig::default();
    expected.sample.radius = 7.03e-3;
    expected.material.particle_density = 2500.0;
    assert_eq!(cfg, expected);
}

#[test]
fn set_parses_numbers_bare_strings_booleans_and_seed() {
    let scratch = Scratch::new("set");
    let path = scratch.write("base.toml", "seed = 3\n[sample]\nradius = 5.63e-3\n");
    let cfg: ImpactConfig = load(
        &IMPACT,
        Some(&path),
        &sets(&[
            "sample.radius=8.12e-3",
            "breaking.rule=plastic",
            "run.integrator=\"verlet\"",
            "plate.friction=true",
            "run.quiet_steps = 500",
            "material.beam_model=timoshenko",
            "material.particle_density=2500",
        ]),
        Some(42),
    )
    .expect("overrides load");
    let mut expected = ImpactConfig {
        seed: 42,
        ..ImpactConfig::default()
    };
    expected.sample.radius = 8.12e-3;
    expected.breaking.rule = RuleName::Plastic;
    expected.run.integrator = Scheme::Verlet;
    expected.plate.friction = true;
    expected.run.quiet_steps = 500;
    expected.material.beam_model = BeamModel::Timoshenko;
    expected.material.particle_density = 2500.0;
    assert_eq!(cfg, expected);
}

#[test]
fn later_set_wins() {
    let cfg: ImpactConfig = load(
        &IMPACT,
        None,
        &sets(&["impact.velocity=50", "impact.velocity=75.5"]),
        None,
    )
    .unwrap();
    assert_eq!(cfg.impact.velocity, 75.5);
}

/// A bad file: its text, and what the message must contain (`{file}` stands
/// for the file's path).
struct BadFile {
    what: &'static str,
    text: &'static str,
    must_contain: &'static [&'static str],
}

const BAD_FILES: &[BadFile] = &[
    BadFile {
        what: "typo in a key",
        text: "[breaking]\nweibul_shape = 2.0\n",
        must_contain: &[
            "{file}:2",
            "unknown key breaking.weibul_shape",
            "did you mean breaking.weibull_shape?",
        ],
    },
    BadFile {
        what: "unknown table",
        text: "seed = 2\n[materail]\nparticle_density = 2500.0\n",
        must_contain: &["{file}:2", "unknown key materail", "did you mean material?"],
    },
    BadFile {
        what: "key in the wrong table",
        text: "[material]\nradius = 5e-3\n",
        must_contain: &["{file}:2", "material.radius", "did you mean sample.radius?"],
    },
    BadFile {
        what: "unknown key with nothing close",
        text: "[impact]\nangle_deg = 30\n",
        must_contain: &["{file}:2", "impact.angle_deg", "valid keys here: velocity"],
    },
    BadFile {
        what: "string for a number",
        text: "[sample]\n\nradius = \"big\"\n",
        must_contain: &["{file}:3: sample.radius = \"big\" has the wrong type: expected a number"],
    },
    BadFile {
        what: "value for a table",
        text: "sample = 3\n",
        must_contain: &["{file}:1", "sample = 3", "expected a table [sample]"],
    },
    BadFile {
        what: "negative seed",
        text: "seed = -1\n",
        must_contain: &["{file}:1: seed = -1 is not allowed: expected an integer >= 0"],
    },
    BadFile {
        what: "negative radius",
        text: "[sample]\nradius = -3.5e-3\n",
        must_contain: &[
            "{file}:2: sample.radius = -3.5e-3 is not allowed: expected a finite number > 0",
        ],
    },
    BadFile {
        what: "Poisson ratio 0.5",
        text: "[material]\nparticle_poisson_ratio = 0.5\n",
        must_contain: &[
            "{file}:2: material.particle_poisson_ratio = 0.5 is not allowed: expected a number in (-1, 0.5)",
        ],
    },
    BadFile {
        what: "Poisson ratio -1",
        text: "[material]\nparticle_poisson_ratio = -1.0\n",
        must_contain: &[
            "{file}:2: material.particle_poisson_ratio = -1.0 is not allowed",
            "(-1, 0.5)",
        ],
    },
    BadFile {
        what: "plate contact modulus 0",
        text: "[plate]\ncontact_modulus = 0.0\n",
        must_contain: &[
            "{file}:2: plate.contact_modulus = 0.0 is not allowed",
            "> 0",
        ],
    },
    BadFile {
        what: "dt too large for the stiffest beam",
        text: "[run]\ndt = 1e-6\n",
        must_contain: &[
            "{file}:2: run.dt = 1e-6 is not allowed",
            "min_steps_per_period",
        ],
    },
    BadFile {
        what: "strain threshold 0",
        text: "[breaking]\nstrain_threshold = 0.0\n",
        must_contain: &["{file}:2: breaking.strain_threshold = 0.0 is not allowed"],
    },
    BadFile {
        what: "negative bend threshold",
        text: "[breaking]\nbend_threshold_deg = -3\n",
        must_contain: &["{file}:2: breaking.bend_threshold_deg = -3 is not allowed"],
    },
    BadFile {
        what: "Weibull shape 0",
        text: "[breaking]\nthresholds = \"weibull\"\nweibull_shape = 0\n",
        must_contain: &[
            "{file}:3: breaking.weibull_shape = 0 is not allowed: expected a finite number > 0",
        ],
    },
    BadFile {
        what: "unknown integrator",
        text: "[run]\nintegrator = \"rk4\"\n",
        must_contain: &[
            "{file}:2: run.integrator = \"rk4\" is not allowed: expected one of",
            "\"gear6\"",
            "\"verlet\"",
        ],
    },
    BadFile {
        what: "unknown beam model",
        text: "[material]\nbeam_model = \"stiff\"\n",
        must_contain: &[
            "{file}:2: material.beam_model = \"stiff\" is not allowed",
            "\"euler-bernoulli\"",
            "\"timoshenko\"",
        ],
    },
    BadFile {
        what: "unknown breaking rule",
        text: "[breaking]\nrule = \"ductile\"\n",
        must_contain: &["{file}:2: breaking.rule = \"ductile\"", "\"plastic\""],
    },
    BadFile {
        what: "small diameter above the large one",
        text: "[sample]\ndiameter_large = 0.5e-3\ndiameter_small = 0.6e-3\n",
        must_contain: &["{file}:3: sample.diameter_small = 0.6e-3 is not allowed"],
    },
    BadFile {
        what: "packing fraction out of range",
        text: "[sample]\npacking_fraction = 0.74\n",
        must_contain: &["{file}:2: sample.packing_fraction = 0.74", "[0.45, 0.66]"],
    },
    BadFile {
        what: "TOML syntax error",
        text: "[sample]\nradius = = 1\n",
        must_contain: &["{file}:2:", "TOML syntax error"],
    },
    BadFile {
        what: "unclosed table header",
        text: "[sample\nradius = 1\n",
        must_contain: &["{file}:1:", "TOML syntax error"],
    },
];

#[test]
fn each_bad_file_names_key_and_line() {
    let scratch = Scratch::new("bad-files");
    for (i, bad) in BAD_FILES.iter().enumerate() {
        let path = scratch.write(&format!("bad{i}.toml"), bad.text);
        let err = load_file(&path).expect_err(bad.what);
        let message = err.to_string();
        for want in bad.must_contain {
            let want = want.replace("{file}", &path.display().to_string());
            assert!(
                message.contains(&want),
                "{}: message {message:?} lacks {want:?}",
                bad.what
            );
        }
    }
}

#[test]
fn unreadable_file_names_the_file() {
    let scratch = Scratch::new("unreadable");
    let missing = scratch.0.join("no-such.toml");
    let err = load_file(&missing).unwrap_err();
    let message = err.to_string();
    assert!(
        message.starts_with(&format!("cannot read config file {}: ", missing.display())),
        "{message}"
    );
    // A directory is not a readable file either.
    let err = load_file(&scratch.0).unwrap_err();
    assert!(matches!(err, ConfigError::Read { .. }), "{err}");
}

#[test]
fn bad_sets_name_key_and_argument() {
    let cases: &[(&str, &[&str])] = &[
        (
            "sample.radus=1e-3",
            &["--set sample.radus=1e-3: unknown key sample.radus (did you mean sample.radius?)"],
        ),
        (
            "samples.radius=1e-3",
            &["--set samples.radius=1e-3", "did you mean sample?"],
        ),
        (
            "sample.radius.x=1",
            &[
                "--set sample.radius.x=1",
                "sample.radius.x",
                "did you mean sample.radius?",
            ],
        ),
        (
            "sample.radius=big",
            &["--set sample.radius=big: sample.radius = big has the wrong type: expected a number"],
        ),
        (
            "material.particle_poisson_ratio=0.7",
            &[
                "--set material.particle_poisson_ratio=0.7: material.particle_poisson_ratio = 0.7 \
                 is not allowed: expected a number in (-1, 0.5)",
            ],
        ),
        (
            "run.integrator=rk4",
            &[
                "--set run.integrator=rk4",
                "run.integrator = rk4",
                "\"gear6\"",
            ],
        ),
        (
            "plate.friction=yes",
            &["--set plate.friction=yes", "plate.friction", "a boolean"],
        ),
        ("sample=1", &["--set sample=1", "expected a table"]),
        (
            "sample.radius",
            &["--set sample.radius", "expected key=value"],
        ),
        ("=1", &["--set =1", "empty"]),
    ];
    for (arg, wants) in cases {
        let err = load::<ImpactConfig>(&IMPACT, None, &sets(&[arg]), None).expect_err(arg);
        let message = err.to_string();
        for want in *wants {
            assert!(
                message.contains(want),
                "{arg}: message {message:?} lacks {want:?}"
            );
        }
    }
}

#[test]
fn seed_beyond_toml_integers_is_refused() {
    let err = load::<ImpactConfig>(&IMPACT, None, &[], Some(u64::MAX)).unwrap_err();
    assert!(
        err.to_string().starts_with(&format!("--seed {}", u64::MAX)),
        "{err}"
    );
    let cfg: ImpactConfig = load(&IMPACT, None, &[], Some(i64::MAX as u64)).unwrap();
    assert_eq!(cfg.seed, i64::MAX as u64);
}

#[test]
fn all_problems_are_reported_at_once() {
    let scratch = Scratch::new("several");
    let path = scratch.write(
        "several.toml",
        "[sample]\nradius = \"big\"\nradus = 1\n[material]\nparticle_poisson_ratio = 0.7\n\
         [run]\nintegrator = \"rk4\"\n",
    );
    let err = load::<ImpactConfig>(
        &IMPACT,
        Some(&path),
        &sets(&["breaking.weibull_shape=0"]),
        None,
    )
    .unwrap_err();
    let messages = err.messages();
    let file = path.display().to_string();
    let expected = [
        format!("{file}:3: unknown key sample.radus"),
        format!("{file}:2: sample.radius = \"big\" has the wrong type"),
        format!("{file}:7: run.integrator = \"rk4\" is not allowed"),
        format!("{file}:5: material.particle_poisson_ratio = 0.7 is not allowed"),
        "--set breaking.weibull_shape=0: breaking.weibull_shape = 0 is not allowed".to_string(),
    ];
    assert_eq!(messages.len(), expected.len(), "{messages:#?}");
    for want in &expected {
        assert!(
            messages.iter().any(|m| m.starts_with(want.as_str())),
            "{messages:#?} lacks {want:?}"
        );
    }
    assert_eq!(err.to_string(), messages.join("\n"));
}

#[test]
fn validation_of_an_untouched_key_says_default() {
    // A much stiffer beam makes the default dt too large.
    let err = load::<ImpactConfig>(
        &IMPACT,
        None,
        &sets(&["material.beam_youngs_modulus=6e13"]),
        None,
    )
    .unwrap_err();
    assert!(
        err.to_string()
            .starts_with("default impact config: run.dt = "),
        "{err}"
    );
}

#[test]
fn resolved_toml_round_trips() {
    let cfg: ImpactConfig = load(
        &IMPACT,
        None,
        &sets(&[
            "sample.radius=7.03e-3",
            "breaking.thresholds=weibull",
            "run.dt=3.3e-9",
        ]),
        Some(17),
    )
    .unwrap();
    let resolved = to_resolved_toml(&cfg);
    assert_eq!(toml::from_str::<ImpactConfig>(&resolved).unwrap(), cfg);
    let scratch = Scratch::new("resolved");
    let path = scratch.write("resolved.toml", &resolved);
    assert_eq!(load_file(&path).unwrap(), cfg);
}

/// Guards "a comment on every key": each key of the resolved config is in the
/// default document, with a comment line directly above it.
#[test]
fn default_comments_every_key() {
    let resolved: toml::Table =
        toml::from_str(&to_resolved_toml(&ImpactConfig::default())).unwrap();
    let doc = toml_edit::Document::parse(DEFAULT_TOML).unwrap();
    let lines: Vec<&str> = DEFAULT_TOML.lines().collect();
    let mut checked = 0;
    let mut stack = vec![(
        String::new(),
        &resolved,
        doc.as_table() as &dyn toml_edit::TableLike,
    )];
    while let Some((prefix, table, in_default)) = stack.pop() {
        for (name, value) in table {
            let key = format!("{prefix}{name}");
            let item = in_default
                .get(name)
                .unwrap_or_else(|| panic!("{key} is missing from DEFAULT_TOML"));
            if let toml::Value::Table(sub) = value {
                let sub_default = item.as_table_like().expect("a table in the default too");
                stack.push((format!("{key}."), sub, sub_default));
                continue;
            }
            let start = in_default
                .key(name)
                .and_then(toml_edit::Key::span)
                .unwrap()
                .start;
            let line = DEFAULT_TOML[..start].matches('\n').count();
            assert!(
                line > 0 && lines[line - 1].trim_start().starts_with('#'),
                "{key} (line {}) has no comment directly above it",
                line + 1
            );
            checked += 1;
        }
    }
    assert!(checked >= 40, "only {checked} keys checked");
}
