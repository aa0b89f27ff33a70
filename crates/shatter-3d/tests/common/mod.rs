//! Helpers shared by the integration tests of shatter-3d.

use shatter_3d::bonds::bond_pairs;
use shatter_3d::cache::cached_packing;
use shatter_3d::config::ImpactConfig;
use shatter_3d::impact::{Impact, packing_params};

/// A 2 mm sample (about 330 particles) of the default material, packing not
/// cached, at `velocity` (m/s) against the plate.
pub fn small_impact(velocity: f64) -> Impact {
    let mut cfg = ImpactConfig::default();
    cfg.sample.radius = 2e-3;
    cfg.sample.cache_packings = false;
    cfg.impact.velocity = velocity;
    let packing = cached_packing(&packing_params(&cfg), None);
    let bonds = bond_pairs(&packing, cfg.sample.bond_length_ratio);
    Impact::new(&cfg, packing, &bonds)
}
