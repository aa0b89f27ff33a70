//! Inputs the fuzz targets found to panic a reader, kept as tests of the fix
//! (docs/architecture.md, "Fuzzing").

use std::path::PathBuf;

use shatter::campaign::Campaign;
use shatter_2d::config::BendConfig;
use shatter_3d::config::ImpactConfig;
use shatter_io::config::load;

/// A file in a directory of this test's own.
fn scratch_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("shatter-fuzz-found-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// toml_edit 0.23.10 panicked ("all items have spans") on these six bytes;
/// the config loader and the campaign parser now report a syntax error.
#[test]
fn toml_edit_all_items_have_spans_is_a_syntax_error() {
    let text = "==}\n.=";
    let config = scratch_file("config.toml", text);
    let e = load::<ImpactConfig>(&shatter::impact_run::SOURCE, Some(&config), &[], None)
        .expect_err("refused");
    assert!(e.to_string().contains(":1:2: TOML syntax error"), "{e}");
    assert!(load::<BendConfig>(&shatter::bend_run::SOURCE, Some(&config), &[], None).is_err());
    let campaign = scratch_file("campaign.toml", text);
    let Err(failure) = Campaign::load(&campaign) else {
        panic!("the campaign was accepted");
    };
    assert_eq!(failure.code, 2);
    assert!(
        failure.messages[0].contains(":1:2: TOML syntax error"),
        "{:?}",
        failure.messages
    );
    std::fs::remove_dir_all(config.parent().unwrap()).unwrap();
}
