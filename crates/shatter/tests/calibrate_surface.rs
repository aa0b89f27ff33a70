//! `shatter calibrate surface` (docs/experiments.md E4b): the counts of
//! particles within h of the first one to touch the plate, for the impact
//! direction and over 2000 directions of the default sample.

mod common;
use common::{Scratch, shatter};

#[test]
fn surface_counts_grow_with_height_and_bracket_the_impact_direction() {
    let scratch = Scratch::new("calibrate_surface");
    let out = scratch.path("surface");
    let out_s = out.display().to_string();
    let run = shatter(
        &scratch.0,
        &["calibrate", "surface", "--quiet", "--out", &out_s],
    );
    assert_eq!(
        run.status.code(),
        Some(0),
        "stderr {}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = std::fs::read_to_string(out.join("surface.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("height,height_over_radius,impact_direction,mean,p10,median,p90")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 8);
    let particles = 1773.0; // the default sample, R = 3.5 mm, seed 1 (tests/packing.rs)
    for w in rows.windows(2) {
        // more height, more particles, in every column
        for c in 2..7 {
            assert!(w[1][c] >= w[0][c], "{:?} then {:?}", w[0], w[1]);
        }
    }
    for r in &rows {
        let (impact, mean, p10, median, p90) = (r[2], r[3], r[4], r[5], r[6]);
        assert!(
            impact >= 1.0 && p10 >= 1.0,
            "{r:?}: the first particle counts"
        );
        assert!(p10 <= median && median <= p90 && p10 <= mean, "{r:?}");
        assert!(p90 < particles, "{r:?}");
    }
    // At 0.02 mean radii (≈ 5 µm) the first particle is nearly always alone;
    // at 3.2 radii (≈ 0.8 mm) a smooth sphere of R = 3.5 mm with its surface
    // density would count 2πRhσ ≈ 60–80 (σ ≈ 2.5–3.5 per mm²): the mean lies
    // within that order.
    assert!(rows[0][3] < 1.3, "{:?}", rows[0]);
    assert!(rows[7][3] > 40.0 && rows[7][3] < 120.0, "{:?}", rows[7]);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("calibration.json")).unwrap())
            .unwrap();
    assert_eq!(json["measurement"], "surface");
    assert_eq!(json["particles"], 1773);
    assert_eq!(json["directions"], 2000);
}
