//! Checkpoint and resume of the bending experiment: a [`Bend`] serialised with
//! postcard (the checkpoint format) and deserialised continues the run as the
//! uninterrupted one, step for step — the same breaks and candidate-list
//! rebuilds, and in the end the same bytes of the whole state.

use shatter_2d::bending::Bend;
use shatter_2d::config::BendConfig;

mod bars;

/// The small bar of `shatter`'s bend tests, loaded fast.
fn small_config() -> BendConfig {
    bars::small_bar()
}

#[test]
fn bend_resumed_from_postcard_continues_byte_identical() {
    // The first interface beams break some 100 steps after the checkpoint,
    // with the bar pressed onto all three plates.
    let (before, after) = (14_400, 400);
    let mut original = Bend::new(&small_config()).unwrap();
    for _ in 0..before {
        original.step().unwrap();
    }
    let checkpoint = postcard::to_stdvec(&original).unwrap();
    let mut restored: Bend = postcard::from_bytes(&checkpoint).unwrap();
    assert!(
        postcard::to_stdvec(&restored).unwrap() == checkpoint,
        "the restored state serialises to other bytes"
    );
    let rebuilds = original.solid.rebuilds();
    let mut breaks = 0;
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
            original.solid.rebuilds(),
            restored.solid.rebuilds(),
            "step {step}"
        );
        assert_eq!(original.energies(), restored.energies(), "step {step}");
        assert_eq!(
            original.stop_reason(),
            restored.stop_reason(),
            "step {step}"
        );
        breaks += original.solid.events().len();
    }
    assert!(breaks > 0, "no break after the checkpoint");
    assert!(
        original.solid.rebuilds() > rebuilds,
        "no candidate-list rebuild after the checkpoint"
    );
    assert_eq!(original.break_steps, restored.break_steps);
    assert_eq!(original.crack_tip_height(), restored.crack_tip_height());
    let polygons: Vec<_> = original.solid.polygons.world.iter().cloned().collect();
    assert_eq!(polygons, restored.solid.polygons.world.polygons());
    assert!(
        postcard::to_stdvec(&original).unwrap() == postcard::to_stdvec(&restored).unwrap(),
        "the resumed run ends in another state than the uninterrupted one"
    );
}
