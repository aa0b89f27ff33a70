//! What the state of a solid holds in memory (`Solid::memory`, BENCHMARKS.md
//! "Contact loads only where there can be contact (slots), and memory").

mod common;

use shatter_3d::impact::Impact;

/// A 2 mm sample (about 330 particles) at 250 m/s: beams break.
fn impact() -> Impact {
    common::small_impact(250.0)
}

/// Bytes of one beam in the per-beam arrays: ends 8, rest state 104,
/// stiffness 48, thresholds 16, intact flag 1, deformation 32, loads 72,
/// break flag 1 (crates/shatter-3d/src/solid.rs, `Beams`), and its two
/// entries in the particles' beam lists, 8.
const BEAM_BYTES: usize = 8 + 104 + 48 + 16 + 1 + 32 + 72 + 1 + 8;

#[test]
fn beam_arrays_hold_what_the_beams_need_and_no_more() {
    let run = impact();
    let beams = run.solid.beams.len();
    let n = run.solid.len();
    assert!(beams > 1000, "{beams} beams");
    let m = run.solid.memory();
    // The lists' offsets: one u32 per particle and one more.
    let exact = beams * BEAM_BYTES + 4 * (n + 1);
    // Grown one beam at a time, the arrays held up to twice this
    // (550 B per beam at R = 8.12 mm).
    assert_eq!(m.beams, exact, "{beams} beams, {n} particles");
    assert_eq!(m.total(), m.particles + m.beams + m.contacts);
}

#[test]
fn bonded_pairs_hold_no_contact_loads() {
    let mut run = impact();
    let pairs = run.solid.contact_pairs();
    let start = run.solid.memory().contacts;
    // Contact loads are 88 B a pair (force, two torques, energy,
    // dissipation). Most candidates of an intact sample are bonded: if every
    // pair held loads, the contacts would take more than 88 B per pair.
    assert!(
        start < 88 * pairs,
        "{start} B for {pairs} pairs: bonded pairs hold loads"
    );
    // Through the impact, breaking pairs get their slots and the list grows.
    let broken_before = run.solid.beams.broken();
    for _ in 0..3000 {
        run.step().unwrap();
    }
    assert!(run.solid.beams.broken() > broken_before + 20);
    let end = run.solid.memory().contacts;
    assert!(
        end > start,
        "{start} -> {end} B, {} broken, {} pairs",
        run.solid.beams.broken(),
        run.solid.contact_pairs()
    );
}
