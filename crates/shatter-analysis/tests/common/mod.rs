//! Synthetic run and campaign directories with known answers.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use shatter_analysis::mean_mass::run_mean_mass;
use shatter_analysis::{DamageSeries, Fragment, Run, RunParams, Summary};
use shatter_io::rundir::write_json;
use shatter_io::schema::{Cost, ImpactSummary, Provenance, SCHEMA_VERSION};

/// A fresh empty directory under the target's test scratch space.
pub fn scratch(name: &str) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let k = COUNTER.fetch_add(1, Ordering::Relaxed);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("analysis-{name}-{}-{k}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// What a synthetic run holds.
#[derive(Clone, Debug)]
pub struct Synthetic {
    pub radius: f64,
    pub velocity: f64,
    pub seed: u64,
    pub total_mass: f64,
    pub broken_beams: u64,
    pub damage: f64,
    pub max_compression: f64,
    pub last_contact_time: f64,
    /// (particles, mass), any order.
    pub fragments: Vec<(u64, f64)>,
    /// (time, damage).
    pub series: Vec<(f64, f64)>,
}

impl Default for Synthetic {
    fn default() -> Self {
        Synthetic {
            radius: 3.5e-3,
            velocity: 100.0,
            seed: 1,
            total_mass: 1.0,
            broken_beams: 10,
            damage: 0.01,
            max_compression: 1e-5,
            last_contact_time: 1e-6,
            fragments: vec![(100, 0.9), (10, 0.1)],
            series: vec![(0.0, 0.0), (1e-6, 0.01)],
        }
    }
}

impl Synthetic {
    fn sorted_masses(&self) -> Vec<f64> {
        let mut m: Vec<f64> = self.fragments.iter().map(|f| f.1).collect();
        m.sort_by(|a, b| b.total_cmp(a));
        m
    }

    /// The complete summary of the run (the quantities the measurements do
    /// not use are plausible placeholders).
    pub fn summary(&self) -> ImpactSummary {
        let m = self.sorted_masses();
        let m_max = m.first().copied().unwrap_or(0.0);
        let m_second = m.get(1).copied().unwrap_or(0.0);
        let fragments: Vec<Fragment> = m
            .iter()
            .map(|&mass| Fragment { particles: 1, mass })
            .collect();
        let mean_mass = run_mean_mass(&fragments);
        let beams = (self.broken_beams as f64 / self.damage.max(1e-12)).round() as u64;
        ImpactSummary {
            provenance: Provenance {
                shatter_version: "0.1.0".into(),
                shatter_commit: None,
                schema_version: SCHEMA_VERSION,
                experiment: "impact".into(),
                seed: self.seed,
                stop_reason: "relaxed".into(),
                steps: 10_000,
                time: 1e-4,
                dt: 1e-8,
            },
            radius: self.radius,
            velocity: self.velocity,
            particles: 1000,
            beams,
            broken_beams: self.broken_beams,
            initial_beams: Some(beams),
            healed_beams: Some(0),
            damage: self.damage,
            damage_initial: Some(self.damage),
            height_over_diameter: Some(1.0),
            flattening: Some(0.0),
            coordination: 2.0 * beams as f64 / 1000.0,
            first_break_step: (self.broken_beams > 0).then_some(100),
            fragments: m.len() as u64,
            single_particle_fragments: 0,
            total_mass: self.total_mass,
            m_max,
            m_max_over_m_tot: m_max / self.total_mass,
            m_second,
            m_second_over_m_tot: m_second / self.total_mass,
            mean_mass,
            mean_mass_over_m_tot: mean_mass / self.total_mass,
            initial_kinetic_energy: 0.5 * self.total_mass * self.velocity * self.velocity,
            kinetic_energy: 0.0,
            elastic_energy: 0.0,
            dissipated_energy: 0.0,
            released_energy: 0.0,
            max_plate_force: 1e3,
            max_plate_overlap_over_radius: 0.01,
            warnings: Vec::new(),
            max_compression: Some(self.max_compression),
            last_contact_time: Some(self.last_contact_time),
            neighbour_rebuilds: 1,
            cost: Cost {
                snapshots: 0,
                threads: 1,
                build_seconds: 0.0,
                wall_seconds: 1.0,
                steps_per_second: 1e4,
                estimated_memory_bytes: Some(1e6),
            },
            citations: Vec::new(),
        }
    }

    /// Writes config.toml, summary.json, fragments.csv and timeseries.csv.
    pub fn write(&self, dir: &Path) {
        std::fs::create_dir_all(dir).unwrap();
        let config = format!(
            "# shatter test\nseed = {}\n\n[sample]\nradius = {:e}\n\n[impact]\nvelocity = {:?}\n",
            self.seed, self.radius, self.velocity
        );
        std::fs::write(dir.join("config.toml"), config).unwrap();
        write_json(&dir.join("summary.json"), &self.summary()).unwrap();
        let mut frags =
            String::from("fragment,particles,mass,x,y,z,vx,vy,vz,inertia_1,inertia_2,inertia_3\n");
        for (k, (p, mass)) in self.fragments.iter().enumerate() {
            frags.push_str(&format!("{k},{p},{mass:?},0,0,0,0,0,0,0,0,0\n"));
        }
        std::fs::write(dir.join("fragments.csv"), frags).unwrap();
        let mut ts = String::from(
            "step,time,damage,broken_beams,kinetic_energy,elastic_energy,dissipated_energy,released_energy,plate_force,cm_velocity_z,compression\n",
        );
        for (k, (t, d)) in self.series.iter().enumerate() {
            ts.push_str(&format!("{k},{t:?},{d:?},0,0,0,0,0,0,0,0\n"));
        }
        std::fs::write(dir.join("timeseries.csv"), ts).unwrap();
    }

    /// The same run built in memory.
    pub fn run(&self) -> Run {
        let mut fragments: Vec<Fragment> = self
            .fragments
            .iter()
            .map(|&(particles, mass)| Fragment { particles, mass })
            .collect();
        fragments.sort_by(|a, b| b.mass.total_cmp(&a.mass));
        let m = self.sorted_masses();
        Run {
            dir: PathBuf::new(),
            source: "memory".into(),
            point: None,
            params: RunParams {
                radius: self.radius,
                velocity: self.velocity,
            },
            summary: Summary {
                seed: self.seed,
                total_mass: self.total_mass,
                m_max_over_m_tot: m.first().copied().unwrap_or(0.0) / self.total_mass,
                m_second_over_m_tot: m.get(1).copied().unwrap_or(0.0) / self.total_mass,
                damage: self.damage,
                broken_beams: self.broken_beams,
                particles: 1000,
                max_compression: Some(self.max_compression),
                last_contact_time: Some(self.last_contact_time),
                mean_mass: None,
                shatter_commit: None,
                radius: None,
                velocity: None,
            },
            fragments,
            damage_series: DamageSeries {
                time: self.series.iter().map(|s| s.0).collect(),
                damage: self.series.iter().map(|s| s.1).collect(),
            },
        }
    }
}

/// D(t) of a run at v that obeys dD/dt = v^ξ Ψ(t v^η) exactly, with
/// D(t) = c v^(ξ−η) (1 − (1 + s) e^(−s)), s = t v^η, sampled every 1e-4 up to 0.2.
pub fn collapsing_damage_series(v: f64, xi: f64, eta: f64, c: f64) -> Vec<(f64, f64)> {
    (0..=2000)
        .map(|k| {
            let t = k as f64 * 1e-4;
            let s = t * f64::powf(v, eta);
            (
                t,
                c * f64::powf(v, xi - eta) * (1.0 - (1.0 + s) * (-s).exp()),
            )
        })
        .collect()
}
