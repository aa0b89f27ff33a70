//! The measurements of docs/experiments.md parts A (three-point bending), B (impact
//! fragmentation) and D (fiber bundles) from run directories and campaigns, and
//! C4 (the scanner analysis) from pictures of fragments:
//! plain structs read from the files ([`input`], [`bend_input`]), one pure
//! function per measurement returning table rows, and plots over those rows
//! ([`plot`], [`heatmap`]). `shatter analyze` is a thin front end over this crate.
//!
//! | item | module | table rows | main function |
//! |---|---|---|---|
//! | A1 F(t)/F_max, t_peak, t_tot | [`bend`] | [`bend::ForceRow`], [`bend::ForceRunRow`], [`bend::MeanForceRow`] | [`bend::bend_force`] |
//! | A2 D(m) = B + A m^(−μ) | [`bend`] | [`bend::DamageRow`], [`bend::FitRow`] | [`bend::bend_damage`] |
//! | A3 bursts, collapse over m | [`bend`], [`crackling`] | [`bend::BurstRow`], [`bend::BinRow`], [`bend::FitRow`] | [`bend::bend_bursts`] |
//! | A4 crack tip, FPZ, l_CTJ, l_nucl | [`bend`], [`crackling`] | [`bend::CrackEventRow`], [`bend::BinRow`], [`bend::FitRow`] | [`bend::bend_crack`] |
//! | A5 damage profile d(r) at half height | [`bend`], [`crackling`] | [`bend::ProfileBinRow`], [`bend::FitRow`] | [`bend::bend_profile`] |
//! | A6 stress σ(r), stress map | [`bend`], [`crackling`] | [`bend::StressBinRow`], [`bend::StressMapRow`] | [`bend::bend_stress`] |
//! | B1 ⟨M_max/M_tot⟩, ⟨M_2nd/M_tot⟩ vs v₀ | [`order_parameter`](mod@order_parameter) | [`OrderParameterRow`] | [`order_parameter()`](order_parameter::order_parameter) |
//! | B2 ⟨m⟩ = ⟨M₂/M₁⟩, v_c(R) | [`mean_mass`](mod@mean_mass) | [`MeanMassRow`], [`CriticalVelocity`] | [`mean_mass()`](mean_mass::mean_mass), [`critical_velocities`] |
//! | B3 finite-size scaling | [`fss`](mod@fss) | [`ExponentRow`], [`CollapsePoint`] | [`fss()`](fss::fss) |
//! | B4 p(m), collapse, δ = τκ | [`mass_distribution`](mod@mass_distribution) | [`MassBinRow`], [`MassDistributionRow`] | [`mass_distribution()`](mass_distribution::mass_distribution) |
//! | B5 dD/dt, collapse, t_c | [`damage_rate`](mod@damage_rate) | [`DamageRateRow`], [`DamageRatePoint`] | [`damage_rate()`](damage_rate::damage_rate) |
//! | B6 D_tot(v₀) power laws | [`total_damage`](mod@total_damage) | [`TotalDamageRow`], [`TotalDamageFit`] | [`total_damage()`](total_damage::total_damage) |
//! | the stop rule's effect | [`stop_rule`] | [`stop_rule::StopRuleRun`], [`stop_rule::BreakRateRow`] | [`stop_rule::stop_rule`] |
//! | B7 Hertz regime | [`elastic`](mod@elastic) | [`ElasticRow`], [`ElasticFit`] | [`elastic()`](elastic::elastic) |
//! | C1 ⟨M_max⟩, ⟨M_2nd⟩, v_c, flattening per preset | [`plastic`] | [`plastic::PlasticOrderRow`], [`plastic::PlasticVcRow`] | [`plastic::plastic_order`] |
//! | C2 p(m) and its exponent per preset | [`plastic`] | [`plastic::PlasticMassBinRow`], [`plastic::PlasticExponentRow`] | [`plastic::plastic_masses`] |
//! | C3 splash angle Φ by number and mass | [`plastic`] | [`plastic::SplashBinRow`], [`plastic::SplashRow`] | [`plastic::splash`] |
//! | C4 scanner analysis of fragment pictures | [`scan`] | [`scan::FragmentRow`], [`scan::ScanMassBinRow`], [`scan::MassExponentRow`] | [`scan::analyze_scans`] |
//! | D1 fiber-bundle avalanches P(Δ) | [`fbm`] | [`fbm::AvalancheBinRow`], [`fbm::AvalancheExponentRow`] | [`fbm::fbm_avalanches`] |
//! | D2 fiber-bundle D(m) at the peak | [`fbm`] | [`fbm::DamageAtPeakRow`] | [`fbm::fbm_damage`] |
//!
//! Part A groups runs by (breaking limit, Weibull m). Part B: every point is a pair (R, v₀) averaged over its runs (seeds), with standard
//! errors s/√n ([`points`]); every row names the campaign or run it came from.
//! Fits, collapses and histograms are those of `shatter-stats`.

pub mod bend;
pub mod bend_input;
pub mod crackling;
pub mod damage_rate;
pub mod elastic;
pub mod error;
pub mod fbm;
pub mod fss;
pub mod heatmap;
pub mod input;
pub mod mass_distribution;
pub mod mean_mass;
pub mod order_parameter;
pub mod plastic;
pub mod plot;
pub mod points;
pub mod quasi_static;
pub mod render;
pub mod scan;
pub mod stop_rule;
pub mod table;
pub mod total_damage;

pub use bend::{
    BendGroup, BendOptions, BurstAnalysis, CrackAnalysis, DamageAnalysis, FitRow, ForceAnalysis,
    ProfileAnalysis, StressAnalysis, bend_bursts, bend_crack, bend_damage, bend_force,
    bend_profile, bend_stress, group_bend_runs,
};
pub use bend_input::{BendRun, load_bend_runs};
pub use crackling::{BreakClass, Burst, BurstOptions, CrackState, WaitingTimes, detect_bursts};
pub use damage_rate::{DamageRate, DamageRateOptions, DamageRatePoint, DamageRateRow, damage_rate};
pub use elastic::{ElasticFit, ElasticRow, SampleElasticity, elastic, fit_elastic};
pub use error::AnalysisError;
pub use fss::{CollapsePoint, ExponentRow, FssAnalysis, FssOptions, fss};
pub use heatmap::{HeatMap, save_heatmaps};
pub use input::{Contents, DamageSeries, Fragment, Run, RunParams, Summary, load_runs};
pub use mass_distribution::{
    MassBinRow, MassDistribution, MassDistributionOptions, MassDistributionRow, mass_distribution,
};
pub use mean_mass::{Bootstrap, CriticalVelocity, MeanMassRow, critical_velocities, mean_mass};
pub use order_parameter::{OrderParameterRow, order_parameter};
pub use plot::{Figure, Panel, Series, save};
pub use quasi_static::{PhaseRatioRow, PhaseRow, QuasiStaticAnalysis, SOURCE_ENDS, quasi_static};
pub use table::write_csv;
pub use total_damage::{TotalDamageFit, TotalDamageRow, fit_total_damage, total_damage};
