//! The small bar shared by the integration tests that run the bending
//! experiment.

use shatter_2d::config::BendConfig;

/// A 24 × 12 bar with 4-cell plates 3 cells in from the ends, loaded fast
/// (2 m/s): small enough for a test, and it breaks within 10⁴ steps.
pub fn small_bar() -> BendConfig {
    let mut cfg = BendConfig::default();
    cfg.bar.length_cells = 24;
    cfg.bar.depth_cells = 12;
    cfg.plates.side_cells = 4.0;
    cfg.plates.support_inset_cells = 3.0;
    cfg.plates.velocity = 2.0;
    cfg
}
