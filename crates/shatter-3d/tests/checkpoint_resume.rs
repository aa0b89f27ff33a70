//! Checkpoint and resume of the impact experiment: an [`Impact`] serialised
//! with postcard (the checkpoint format) and deserialised continues the run as
//! the uninterrupted one, step for step — the same breaks, heals and
//! neighbour-list rebuilds, and in the end the same bytes of the whole state.

use shatter_3d::bonds::bond_pairs;
use shatter_3d::cache::cached_packing;
use shatter_3d::config::{BREAKING_PRESETS, DEFAULT_TOML, ImpactConfig, PresetName};
use shatter_3d::impact::{Impact, packing_params};

/// A 2 mm sample (about 330 particles) at 80 m/s.
fn small_config() -> ImpactConfig {
    let mut cfg = ImpactConfig::default();
    cfg.sample.radius = 2e-3;
    cfg.sample.cache_packings = false;
    cfg.impact.velocity = 80.0;
    cfg
}

/// [`small_config`] with the values of the breaking preset `name`, set as
/// `breaking.preset = name` sets them when the config is loaded (docs/model.md §4).
fn small_config_with_preset(name: &str) -> ImpactConfig {
    let (_, values) = BREAKING_PRESETS
        .iter()
        .find(|(preset, _)| *preset == name)
        .unwrap_or_else(|| panic!("no breaking preset {name}"));
    let mut table: toml::Table = toml::from_str(DEFAULT_TOML).unwrap();
    for (key, value) in values.iter() {
        let (section, field) = key.split_once('.').unwrap();
        let mut parsed: toml::Table = toml::from_str(&format!("value = {value}")).unwrap();
        table
            .get_mut(section)
            .and_then(|s| s.as_table_mut())
            .unwrap()
            .insert(field.into(), parsed.remove("value").unwrap());
    }
    let preset: ImpactConfig = table.try_into().unwrap();
    ImpactConfig {
        sample: small_config().sample,
        impact: small_config().impact,
        ..preset
    }
}

/// The impact of `cfg`, built as `shatter impact` builds it (without the
/// packing cache).
fn build_impact(cfg: &ImpactConfig) -> Impact {
    let packing = cached_packing(&packing_params(cfg), None);
    let bonds = bond_pairs(&packing, cfg.sample.bond_length_ratio);
    Impact::new(cfg, packing, &bonds)
}

/// What happened between the checkpoint and the end of the comparison.
struct AfterResume {
    breaks: usize,
    heals: usize,
    rebuilds: u64,
}

/// Steps `original` `before` steps, restores a copy from its postcard bytes,
/// steps both `after` more steps with the same events in every step, and
/// checks that both end in the same bytes.
fn resume_and_compare(mut original: Impact, before: u64, after: u64) -> AfterResume {
    for _ in 0..before {
        original.step().unwrap();
    }
    let checkpoint = postcard::to_stdvec(&original).unwrap();
    let mut restored: Impact = postcard::from_bytes(&checkpoint).unwrap();
    assert!(
        postcard::to_stdvec(&restored).unwrap() == checkpoint,
        "the restored state serialises to other bytes"
    );
    let rebuilds = original.solid.rebuilds;
    let (mut breaks, mut heals) = (0, 0);
    for _ in 0..after {
        original.step().unwrap();
        restored.step().unwrap();
        let step = original.solid.step;
        assert_eq!(restored.solid.step, step);
        assert_eq!(
            original.solid.events(),
            restored.solid.events(),
            "break events of step {step}"
        );
        assert_eq!(
            original.solid.heal_events(),
            restored.solid.heal_events(),
            "heal events of step {step}"
        );
        assert_eq!(
            original.solid.rebuilds, restored.solid.rebuilds,
            "step {step}"
        );
        assert_eq!(
            original.stop_reason(),
            restored.stop_reason(),
            "step {step}"
        );
        breaks += original.solid.events().len();
        heals += original.solid.heal_events().len();
    }
    assert_eq!(
        original.solid.kinetic_energy().to_bits(),
        restored.solid.kinetic_energy().to_bits()
    );
    assert_eq!(
        original.solid.elastic_energy().to_bits(),
        restored.solid.elastic_energy().to_bits()
    );
    assert_eq!(original.fragments().0, restored.fragments().0);
    assert!(
        postcard::to_stdvec(&original).unwrap() == postcard::to_stdvec(&restored).unwrap(),
        "the resumed run ends in another state than the uninterrupted one"
    );
    AfterResume {
        breaks,
        heals,
        rebuilds: original.solid.rebuilds - rebuilds,
    }
}

#[test]
fn impact_resumed_from_postcard_continues_byte_identical() {
    let impact = build_impact(&small_config());
    let after = resume_and_compare(impact, 300, 400);
    assert!(after.breaks > 0, "no break after the checkpoint");
    assert!(
        after.rebuilds > 0,
        "no neighbour-list rebuild after the checkpoint"
    );
}

#[test]
fn healing_impact_resumed_from_postcard_continues_byte_identical() {
    let mut cfg = small_config_with_preset("bending-healing");
    cfg.breaking.preset = PresetName::BendingHealing;
    cfg.breaking.healing_time = 1e-6;
    let impact = build_impact(&cfg);
    // t_h = 100 steps: the first heals after the checkpoint complete clocks
    // started before it.
    let after = resume_and_compare(impact, 400, 400);
    assert!(after.breaks > 0, "no break after the checkpoint");
    assert!(after.heals > 0, "no heal after the checkpoint");
    assert!(
        after.rebuilds > 0,
        "no neighbour-list rebuild after the checkpoint"
    );
}
