//! The beam-lattice bar against continuum estimates (docs/experiments.md, Validation "2D geometry
//! and forces", last item): effective moduli, longitudinal wave speed and the
//! initial stiffness of three-point bending. Figures and discussion:
//! `docs/calibration.md`, "2D beam lattice vs continuum"; reproduce with
//! `cargo test -p shatter-2d --release --test lattice_continuum -- --nocapture`
//! (and `-- --ignored --nocapture` for the deep default bar and the 80 × 10 bar).
//!
//! Everything runs the engine itself (`Bend`, `Solid::step`, docs/model.md §2.6
//! defaults, unbreakable beams): beams **and** the overlap repulsion of
//! docs/model.md §2.2, which acts between bonded neighbours too. Voronoi neighbours
//! touch exactly at rest, so the overlap adds stiffness only where they are
//! pressed together: the lattice is **bimodular**, stiffer in compression than
//! in tension. For a = 0 (squares of side l_p, beams of length l_p and section
//! l_p·t) the moduli are exact:
//!
//! - tension: E_t = α l_p/(l_p t) = E (one beam per row, ν = 0);
//! - compression: E_c = E + Y √π/2 (the overlap l_p δ of two squares, force
//!   Y t l_p δ / L_c with L_c = d = 2 l_p/√π, docs/model.md §2.2);
//! - shear: G_eff = β/(2t) = 1/(2 (1/G + 1/E)) = E/6 for G = E/2 (the pure-shear
//!   solution with the polygons turning with the material: transverse force
//!   β l γ/2 in every beam, docs/model.md §2.3 constants with l = S = l_p).
//!
//! At a = 0.8 they are measured. The static tests start from the affine
//! deformation (so that no loading wave crosses the block), hold the clamped
//! polygons on their prescribed positions (no rotation) and relax with a strong
//! background damping; strains come from an affine least-squares fit of the
//! centroid displacements away from the clamps, stresses from the clamps'
//! reactions (uniaxial) or from the beam and overlap forces across lines
//! (shear).
//!
//! Comparisons, each with its estimate and band beside the assertion:
//! - the square lattice's moduli: exact (± 2e-4);
//! - wave speed along a 100 × 6 bar: thin bar, √(E_t/ρ) for a tension step and
//!   √(E_c/ρ) for a compression step (± 0.5 % at a = 0, ± 5 % at a = 0.8);
//! - initial stiffness of three-point bending of a 50 × 6 bar: Timoshenko
//!   with the bimodular reduced modulus, the flat plates loading the bar at
//!   their edges (± 20 %) or at the measured contact resultants (± 5 %).

use glam::DVec2;
use shatter_2d::beam::{BeamEnd2, beam_loads};
use shatter_2d::bending::{Bend, LOADING_PLATE};
use shatter_2d::config::{BendConfig, DampingFrame, Limit};
use shatter_2d::overlap::{BodyState2, polygon_contact};

/// Shear coefficient of a rectangular section (Timoshenko).
const KAPPA: f64 = 5.0 / 6.0;

/// Background damping of the static relaxations (1/s). The affine start
/// leaves only the non-affine relaxation of the disordered cells (local, fast)
/// and the lateral contraction over the depth (ω ~ π c/h ≈ 10⁶ rad/s for
/// h = 6 l_p) to settle, plus the slow bending modes of the clamped bar that
/// the disorder excites a little; γ_b = 1.5e5 damps every under-damped mode at
/// γ_b/2 = 7.5e4 1/s.
const RELAXATION_DAMPING: f64 = 1.5e5;

/// Steps of the static relaxations: 60 µs at dt ≈ 2e-8 s, after which the
/// moduli change by less than 0.2 % (checked against 4000 steps).
const RELAXATION_STEPS: usize = 3000;

/// The bar of the bending config with `columns × rows` cells of disorder a and
/// unbreakable beams (thresholds 1e9); every other key at its default.
fn lattice(columns: usize, rows: usize, disorder: f64) -> BendConfig {
    let mut cfg = BendConfig::default();
    cfg.bar.length_cells = columns;
    cfg.bar.depth_cells = rows;
    cfg.bar.disorder = disorder;
    cfg.breaking.limit = Limit::Explicit;
    cfg.breaking.strain_scale = 1e9;
    cfg.breaking.bend_scale_deg = 1e9;
    cfg
}

/// The bar of `cfg` without plates: they are lifted 1 m away.
fn free_bar(cfg: &BendConfig) -> Bend {
    let mut bend = Bend::new(cfg).unwrap();
    for plate in &mut bend.solid.plates {
        plate.initial_position.y += 1.0;
    }
    bend
}

/// Polygons on a prescribed path: each at its rest centroid plus its own
/// offset, all moving at `velocity`, at the fixed angle `angle`.
struct Clamp {
    polygons: Vec<usize>,
    offset: Vec<DVec2>,
    velocity: DVec2,
    angle: f64,
}

impl Clamp {
    /// All `polygons` at the same offset.
    fn rigid(polygons: Vec<usize>, offset: DVec2, velocity: DVec2) -> Clamp {
        Clamp {
            offset: vec![offset; polygons.len()],
            polygons,
            velocity,
            angle: 0.0,
        }
    }
}

/// Puts the clamped polygons on their path (zero acceleration and higher
/// derivatives, so that the predictor moves them by `velocity·dt` exactly).
fn place(bend: &mut Bend, rest: &[DVec2], clamps: &[Clamp]) {
    for clamp in clamps {
        for (&k, &offset) in clamp.polygons.iter().zip(&clamp.offset) {
            let p = &mut bend.solid.polygons;
            p.translation.x[k] = rest[k] + offset;
            p.translation.a[k] = DVec2::ZERO;
            p.rotation.x[k] = clamp.angle;
            p.rotation.a[k] = 0.0;
            bend.solid.set_velocity(k, clamp.velocity, 0.0);
        }
    }
}

/// One step; returns the force of the rest of the bar on each clamp (N), read
/// as m·a of the corrected state (a = F/m exactly for Gear and Verlet; the
/// clamp's internal forces cancel in the sum, and a clamp at rest feels no
/// background damping), then puts the clamps back on their path.
fn step_clamped(bend: &mut Bend, rest: &[DVec2], clamps: &mut [Clamp]) -> Vec<DVec2> {
    bend.step().unwrap();
    let dt = bend.dt;
    let p = &bend.solid.polygons;
    let forces = clamps
        .iter()
        .map(|c| {
            c.polygons
                .iter()
                .map(|&k| p.mass[k] * p.translation.a[k])
                .sum()
        })
        .collect();
    for clamp in clamps.iter_mut() {
        for offset in &mut clamp.offset {
            *offset += clamp.velocity * dt;
        }
    }
    place(bend, rest, clamps);
    forces
}

/// Polygons of lattice column `c` (the cells are in lattice order, row-major).
fn column(bend: &Bend, columns: usize, c: usize) -> Vec<usize> {
    (0..bend.solid.len()).filter(|k| k % columns == c).collect()
}

fn mean_x(rest: &[DVec2], polygons: &[usize]) -> f64 {
    polygons.iter().map(|&k| rest[k].x).sum::<f64>() / polygons.len() as f64
}

/// Least-squares affine fit u = u₀ + ∇u (x − x̄) of the centroid displacements
/// of `polygons`; returns ∇u by rows: (∂u_x/∂x, ∂u_x/∂y), (∂u_y/∂x, ∂u_y/∂y).
fn displacement_gradient(bend: &Bend, rest: &[DVec2], polygons: &[usize]) -> [DVec2; 2] {
    let x = &bend.solid.polygons.translation.x;
    let n = polygons.len() as f64;
    let mean = polygons.iter().map(|&k| rest[k]).sum::<DVec2>() / n;
    let mean_u = polygons.iter().map(|&k| x[k] - rest[k]).sum::<DVec2>() / n;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    let (mut bx, mut by) = (DVec2::ZERO, DVec2::ZERO);
    for &k in polygons {
        let d = rest[k] - mean;
        let u = x[k] - rest[k] - mean_u;
        sxx += d.x * d.x;
        sxy += d.x * d.y;
        syy += d.y * d.y;
        bx += u * d.x;
        by += u * d.y;
    }
    // Normal equations [sxx sxy; sxy syy] (∂u/∂x, ∂u/∂y) = (bx, by).
    let det = sxx * syy - sxy * sxy;
    let d_dx = (bx * syy - by * sxy) / det;
    let d_dy = (by * sxx - bx * sxy) / det;
    [DVec2::new(d_dx.x, d_dy.x), DVec2::new(d_dx.y, d_dy.y)]
}

/// Mean shear traction σ_xy (Pa) across the lines y = `lines`, over
/// x in `x_range`: the x-force of the polygons above a line on those below,
/// summed over the beams and overlaps whose centroid chord crosses the line
/// in the range, per unit length and thickness.
fn shear_traction(bend: &Bend, lines: &[f64], x_range: (f64, f64)) -> f64 {
    let solid = &bend.solid;
    let p = &solid.polygons;
    let x = &p.translation.x;
    let mut total = 0.0;
    // Adds the force `on_i` (on i, from j) to every line the chord i–j crosses.
    let mut add = |i: usize, j: usize, on_i: DVec2| {
        let (a, b) = (x[i], x[j]);
        for &y in lines {
            if (a.y - y) * (b.y - y) >= 0.0 {
                continue;
            }
            let xc = a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y);
            if xc >= x_range.0 && xc < x_range.1 {
                total += if a.y < y { on_i.x } else { -on_i.x };
            }
        }
    };
    let end = |k: usize| BeamEnd2 {
        position: x[k],
        angle: p.rotation.x[k],
    };
    for (ends, rest) in solid.beams.ends.iter().zip(&solid.beams.rest) {
        let (i, j) = (ends[0] as usize, ends[1] as usize);
        add(i, j, beam_loads(rest, &end(i), &end(j)).force_i);
    }
    let world: Vec<_> = (0..solid.len())
        .map(|k| p.shape[k].transformed(p.rotation.x[k], x[k]))
        .collect();
    let body = |k: usize| BodyState2 {
        centroid: x[k],
        velocity: p.translation.v[k],
        angular_velocity: p.rotation.v[k],
        mass: p.mass[k],
        equivalent_diameter: p.diameter[k],
    };
    for i in 0..solid.len() {
        for j in i + 1..solid.len() {
            if x[i].distance(x[j]) > p.radius[i] + p.radius[j] {
                continue;
            }
            if let Some((_, loads)) = polygon_contact(
                world[i].vertices(),
                world[j].vertices(),
                &body(i),
                &body(j),
                &solid.params.contact,
                &solid.params.tolerances,
            ) {
                add(i, j, loads.force);
            }
        }
    }
    total / (lines.len() as f64 * (x_range.1 - x_range.0) * solid.params.contact.thickness)
}

/// Result of a uniaxial-stress test.
#[derive(Clone, Copy, Debug)]
struct Uniaxial {
    /// σ / ε_xx with ε_xx of the gauge region (Pa).
    modulus: f64,
    /// −ε_yy / ε_xx of the gauge region.
    poisson: f64,
    /// σ / ε with ε the strain between the clamps' centroids (Pa).
    clamp_modulus: f64,
}

/// Uniaxial stress along x (`strain` > 0: tension) of the free bar of `cfg`
/// between its clamped end columns; strains of the polygons whose centroid
/// lies in `gauge` (x range, m).
fn uniaxial(cfg: &BendConfig, strain: f64, gauge: (f64, f64)) -> Uniaxial {
    let mut cfg = cfg.clone();
    cfg.damping.background_damping = RELAXATION_DAMPING;
    let mut bend = free_bar(&cfg);
    let rest = bend.solid.polygons.translation.x.clone();
    let (columns, lp) = (cfg.bar.length_cells, cfg.bar.cell_size);
    let length = columns as f64 * lp;
    let depth = cfg.bar.depth_cells as f64 * lp;
    for (x, x0) in bend.solid.polygons.translation.x.iter_mut().zip(&rest) {
        x.x += strain * (x0.x - 0.5 * length);
    }
    // Each end column as a rigid grip at the affine displacement of its centroid.
    let grip = |c: usize| {
        let polygons = column(&bend, columns, c);
        let offset = DVec2::new(strain * (mean_x(&rest, &polygons) - 0.5 * length), 0.0);
        Clamp::rigid(polygons, offset, DVec2::ZERO)
    };
    let mut clamps = [grip(0), grip(columns - 1)];
    place(&mut bend, &rest, &clamps);
    let mut forces = Vec::new();
    for _ in 0..RELAXATION_STEPS {
        forces = step_clamped(&mut bend, &rest, &mut clamps);
    }
    let gauge: Vec<usize> = (0..bend.solid.len())
        .filter(|&k| rest[k].x >= gauge.0 && rest[k].x <= gauge.1)
        .collect();
    let g = displacement_gradient(&bend, &rest, &gauge);
    let sigma = 0.5 * (forces[0].x - forces[1].x) / (depth * cfg.bar.thickness);
    Uniaxial {
        modulus: sigma / g[0].x,
        poisson: -g[1].y / g[0].x,
        clamp_modulus: sigma / strain,
    }
}

/// Shear modulus G_eff (Pa) of the lattice of `cfg`: simple shear γ of the
/// block with every polygon of its outer ring of cells clamped at the affine
/// position u_x = γ (y − y_c) and at the material rotation −γ/2; strain and
/// shear traction measured at least `margin` cells inside the clamps.
fn shear_modulus(cfg: &BendConfig, gamma: f64, margin: usize) -> f64 {
    let mut cfg = cfg.clone();
    cfg.damping.background_damping = RELAXATION_DAMPING;
    let mut bend = free_bar(&cfg);
    let rest = bend.solid.polygons.translation.x.clone();
    let (columns, rows, lp) = (cfg.bar.length_cells, cfg.bar.depth_cells, cfg.bar.cell_size);
    let (length, depth) = (columns as f64 * lp, rows as f64 * lp);
    let affine = |k: usize| DVec2::new(gamma * (rest[k].y - 0.5 * depth), 0.0);
    for k in 0..bend.solid.len() {
        bend.solid.polygons.translation.x[k] += affine(k);
        bend.solid.polygons.rotation.x[k] = -0.5 * gamma;
    }
    let ring: Vec<usize> = (0..bend.solid.len())
        .filter(|&k| {
            let (c, r) = (k % columns, k / columns);
            c == 0 || r == 0 || c == columns - 1 || r == rows - 1
        })
        .collect();
    let mut clamps = [Clamp {
        offset: ring.iter().map(|&k| affine(k)).collect(),
        polygons: ring,
        velocity: DVec2::ZERO,
        angle: -0.5 * gamma,
    }];
    place(&mut bend, &rest, &clamps);
    for _ in 0..RELAXATION_STEPS {
        step_clamped(&mut bend, &rest, &mut clamps);
    }
    let inner: Vec<usize> = (0..bend.solid.len())
        .filter(|&k| {
            let (c, r) = (k % columns, k / columns);
            c >= margin && r >= margin && c + margin < columns && r + margin < rows
        })
        .collect();
    let g = displacement_gradient(&bend, &rest, &inner);
    let lines: Vec<f64> = (margin + 1..rows - margin).map(|r| r as f64 * lp).collect();
    let x_range = (margin as f64 * lp, length - margin as f64 * lp);
    shear_traction(&bend, &lines, x_range) / (g[0].y + g[1].x)
}

/// The moduli a continuum estimate needs.
#[derive(Clone, Copy, Debug)]
struct Moduli {
    tension: Uniaxial,
    compression: Uniaxial,
    shear: f64,
}

/// Uniaxial strain of the static tests: small (linear response), yet overlaps
/// of ~1e-7 m, far above the contact tolerances (1e-15 m).
const STRAIN: f64 = 1e-4;

fn moduli(cfg: &BendConfig, gauge: (f64, f64), shear_block: &BendConfig) -> Moduli {
    Moduli {
        tension: uniaxial(cfg, STRAIN, gauge),
        compression: uniaxial(cfg, -STRAIN, gauge),
        shear: shear_modulus(shear_block, STRAIN, 4),
    }
}

/// Mean density of the bar: mass / (L L_c t) (kg/m³); the cells tile the
/// rectangle, so it is ρ.
fn density(bend: &Bend, cfg: &BendConfig) -> f64 {
    let b = &cfg.bar;
    let volume = b.length_cells as f64 * b.depth_cells as f64 * b.cell_size.powi(2) * b.thickness;
    bend.solid.polygons.mass.iter().sum::<f64>() / volume
}

/// Slope dy/dx of the least-squares line through `points` (x, y).
fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let sxy: f64 = points.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = points.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    sxy / sxx
}

/// Speed (m/s) of the least-squares line through (distance, arrival time).
fn fitted_speed(x: &[f64], t: &[f64]) -> f64 {
    let points: Vec<(f64, f64)> = x.iter().copied().zip(t.iter().copied()).collect();
    1.0 / slope(&points)
}

/// Front speeds of a longitudinal velocity step.
#[derive(Clone, Copy, Debug)]
struct Wave {
    /// From the arrival times of the displacement centroid (m/s).
    speed: f64,
    /// From the times the mean v_x first reaches half the step (m/s).
    half_level_speed: f64,
}

/// Wait after the half-level arrival before a probe's centroid is read (s):
/// the front (rise 0.1 → 0.9 in ≲ 7 µs at the last probe) and most of its
/// dispersive tail have passed, and the reflection from the free end has not
/// arrived. 8, 12 or 16 µs change the speeds by ≤ 0.3 %.
const CENTROID_DELAY: f64 = 12e-6;

/// A step of velocity `velocity` (along x; < 0 sends tension) imposed on the
/// left end column of the free bar of `cfg` at t = 0, without background
/// damping (the beam damping and the overlaps' damping and friction at their
/// defaults). At each probe column p (mass-weighted means over the column):
/// - half-level arrival: v_x first ≥ velocity/2;
/// - centroid arrival t_p = T − u_x(T)/velocity at T = half-level arrival +
///   [`CENTROID_DELAY`]: behind the front u_x = velocity (t − t_p), and t_p
///   is the time centroid of the front. The spatial centroid of the front of
///   a weakly dispersive wave (ω = c k − β k³) moves at the long-wave speed c
///   exactly (∫ z Ai(z) dz = 0), while the half level lags by a growing
///   ~(β t)^{1/3}.
///
/// The speeds are the slopes of the arrival times against the probes' x.
fn wave(cfg: &BendConfig, velocity: f64, probes: &[usize]) -> Wave {
    let mut cfg = cfg.clone();
    cfg.damping.background_damping = 0.0;
    let columns = cfg.bar.length_cells;
    let mut bend = free_bar(&cfg);
    let rest = bend.solid.polygons.translation.x.clone();
    let driven = DVec2::new(velocity, 0.0);
    let mut clamps = [Clamp::rigid(column(&bend, columns, 0), DVec2::ZERO, driven)];
    place(&mut bend, &rest, &clamps);
    let probe_sets: Vec<Vec<usize>> = probes.iter().map(|&c| column(&bend, columns, c)).collect();
    let probe_x: Vec<f64> = probe_sets.iter().map(|s| mean_x(&rest, s)).collect();
    let mass = bend.solid.polygons.mass.clone();
    let mut half = vec![f64::NAN; probes.len()];
    let mut centroid = vec![f64::NAN; probes.len()];
    let mut previous = vec![0.0; probes.len()];
    while centroid.iter().any(|t| t.is_nan()) {
        assert!(bend.solid.time < 1e-3, "the front never reached the probes");
        step_clamped(&mut bend, &rest, &mut clamps);
        let (time, dt) = (bend.solid.time, bend.dt);
        let p = &bend.solid.polygons;
        for (q, set) in probe_sets.iter().enumerate() {
            let m: f64 = set.iter().map(|&k| mass[k]).sum();
            let mean =
                |f: &dyn Fn(usize) -> f64| set.iter().map(|&k| mass[k] * f(k)).sum::<f64>() / m;
            let v = mean(&|k| p.translation.v[k].x) / velocity;
            if half[q].is_nan() && v >= 0.5 {
                let fraction = (0.5 - previous[q]) / (v - previous[q]);
                half[q] = time - (1.0 - fraction) * dt;
            }
            previous[q] = v;
            if centroid[q].is_nan() && time >= half[q] + CENTROID_DELAY {
                let u = mean(&|k| p.translation.x[k].x - rest[k].x);
                centroid[q] = time - u / velocity;
            }
        }
    }
    Wave {
        speed: fitted_speed(&probe_x, &centroid),
        half_level_speed: fitted_speed(&probe_x, &half),
    }
}

/// Reduced (double) modulus of a bimodular rectangular section in bending
/// (Pa): the neutral axis moves to the stiffer side until the tensile and
/// compressive forces balance, E_t h_t² = E_c h_c², and the bending stiffness
/// is E_r t h³/12 with E_r = 4 E_t E_c / (√E_t + √E_c)² (the Engesser–Kármán
/// reduced modulus of inelastic buckling, Timoshenko & Gere, *Theory of
/// Elastic Stability*, ch. 3; here the two moduli are those of tension and
/// compression).
fn reduced_modulus(tension: f64, compression: f64) -> f64 {
    4.0 * tension * compression / (tension.sqrt() + compression.sqrt()).powi(2)
}

/// The elastic section of a bar: bending E I, shear κ G A (SI).
#[derive(Clone, Copy, Debug)]
struct Section {
    bending: f64,
    shear: f64,
}

impl Section {
    fn new(modulus: f64, shear_modulus: f64, depth: f64, thickness: f64) -> Section {
        Section {
            bending: modulus * thickness * depth.powi(3) / 12.0,
            shear: KAPPA * shear_modulus * thickness * depth,
        }
    }

    /// Compliance (m/N) of a simply supported Timoshenko beam of span L under a
    /// central point load: L³/(48 E I) + L/(4 κ G A) (Euler–Bernoulli
    /// deflection plus the shear deflection of the shear force P/2, e.g.
    /// Timoshenko & Gere, *Mechanics of Materials*, shear deformations).
    fn three_point(&self, span: f64) -> f64 {
        span.powi(3) / (48.0 * self.bending) + span / (4.0 * self.shear)
    }

    /// Compliance (m/N) at the load points of a simply supported Timoshenko
    /// beam of span L loaded by P/2 at a from each support (four-point
    /// bending): a² (3L − 4a)/(12 E I) + a/(2 κ G A) (Roark's *Formulas for
    /// Stress and Strain*, beam tables, plus the shear deflection of P/2 over
    /// a). With a = L/2 it is [`Section::three_point`].
    fn four_point(&self, span: f64, a: f64) -> f64 {
        a * a * (3.0 * span - 4.0 * a) / (12.0 * self.bending) + a / (2.0 * self.shear)
    }
}

/// The plate's contacts: (contact point, force of the polygons on the plate).
fn plate_contacts(bend: &Bend, q: usize) -> Vec<(DVec2, DVec2)> {
    let solid = &bend.solid;
    let p = &solid.polygons;
    let plate = &solid.plates[q];
    let body_plate = BodyState2 {
        centroid: plate.position,
        velocity: plate.velocity,
        angular_velocity: 0.0,
        mass: f64::INFINITY,
        equivalent_diameter: plate.diameter,
    };
    (0..solid.len())
        .filter_map(|k| {
            let body = BodyState2 {
                centroid: p.translation.x[k],
                velocity: p.translation.v[k],
                angular_velocity: p.rotation.v[k],
                mass: p.mass[k],
                equivalent_diameter: p.diameter[k],
            };
            let world = p.shape[k].transformed(p.rotation.x[k], p.translation.x[k]);
            polygon_contact(
                world.vertices(),
                plate.outline().vertices(),
                &body,
                &body_plate,
                &plate.contact,
                &solid.params.tolerances,
            )
            .map(|(g, l)| (g.point, -l.force))
        })
        .collect()
}

/// x of the resultant of the vertical contact forces with x in `range` (m).
fn resultant_x(contacts: &[(DVec2, DVec2)], range: (f64, f64)) -> f64 {
    let inside = contacts
        .iter()
        .filter(|(p, _)| p.x >= range.0 && p.x < range.1);
    let (f, fx) = inside.fold((0.0, 0.0), |(f, fx), (p, force)| {
        (f + force.y, fx + force.y * p.x)
    });
    fx / f
}

/// A quasi-static three-point-bending run.
#[derive(Clone, Copy, Debug)]
struct BendingRun {
    /// dF/dδ fitted over ω t in [4, 8] (N/m).
    stiffness: f64,
    /// The same over ω t in [6, 8]: agrees when the transients have decayed.
    late_stiffness: f64,
    /// Span between the resultants of the two supports' forces (m).
    span: f64,
    /// Mean distance from a support's resultant to the resultant of the
    /// loading plate's force on that side of the mid-line (m).
    lever: f64,
}

/// Loads the bar of `cfg` (plates of the config, loading plate at
/// `cfg.plates.velocity`) with the background damping 2ω, critical for the
/// first bending mode of angular frequency `omega`, for 8/ω. The plate starts
/// at full speed, so the first mode and the local plate dynamics ring: their
/// transients decay as e^{−ω t} (mass-proportional damping damps every
/// under-damped mode at γ/2), and after ω t ≈ 4 the force is F = k δ + F_drag,
/// F_drag the constant viscous drag of the steadily moving bar: the slope is
/// the static stiffness.
fn bending_run(cfg: &BendConfig, omega: f64) -> BendingRun {
    let mut cfg = cfg.clone();
    cfg.damping.background_damping = 2.0 * omega;
    // lab-frame, mass-proportional: it also damps the bar's rigid bouncing on
    // the supports, which the default damping of relative motion leaves alone
    cfg.damping.background_frame = DampingFrame::Lab;
    let mut bend = Bend::new(&cfg).unwrap();
    let steps = (8.0 / (omega * bend.dt)).ceil() as usize;
    let mut curve = Vec::with_capacity(steps);
    for _ in 0..steps {
        bend.step().unwrap();
        curve.push((
            bend.solid.time,
            bend.plate_displacement(),
            bend.plate_force(),
        ));
    }
    let stiffness_after = |from: f64| {
        let window: Vec<(f64, f64)> = curve
            .iter()
            .filter(|(t, _, _)| omega * t >= from)
            .map(|&(_, d, f)| (d, f))
            .collect();
        slope(&window)
    };
    let mid = 0.5 * cfg.bar.length_cells as f64 * cfg.bar.cell_size;
    let all = (f64::NEG_INFINITY, f64::INFINITY);
    let top = plate_contacts(&bend, LOADING_PLATE);
    let (left, right) = (
        resultant_x(&top, (all.0, mid)),
        resultant_x(&top, (mid, all.1)),
    );
    let support_left = resultant_x(&plate_contacts(&bend, 0), all);
    let support_right = resultant_x(&plate_contacts(&bend, 1), all);
    BendingRun {
        stiffness: stiffness_after(4.0),
        late_stiffness: stiffness_after(6.0),
        span: support_right - support_left,
        lever: 0.5 * ((left - support_left) + (support_right - right)),
    }
}

/// Continuum estimates of the three-point-bending stiffness of the bar of
/// `cfg` (N/m), and the measured run.
#[derive(Clone, Copy, Debug)]
struct BendingComparison {
    run: BendingRun,
    /// Three-point, span between the support centres, E = E_t (no overlap
    /// stiffness), the textbook idealisation.
    centres_tension_only: f64,
    /// Three-point, span between the support centres, E = E_r.
    centres: f64,
    /// Four-point at the plates' edges: span between the supports' inner
    /// edges, loads at the loading plate's edges, E = E_r.
    edges: f64,
    /// Four-point with the span and lever of the measured contact resultants.
    measured_points: f64,
}

fn compare_bending(cfg: &BendConfig, moduli: &Moduli) -> BendingComparison {
    let (b, p) = (&cfg.bar, &cfg.plates);
    let lp = b.cell_size;
    let depth = b.depth_cells as f64 * lp;
    let e_r = reduced_modulus(moduli.tension.modulus, moduli.compression.modulus);
    let section = Section::new(e_r, moduli.shear, depth, b.thickness);
    let tension_only = Section::new(moduli.tension.modulus, moduli.shear, depth, b.thickness);
    let centre_span = (b.length_cells as f64 - 2.0 * p.support_inset_cells) * lp;
    let edge_span = centre_span - p.side_cells * lp;
    let edge_lever = 0.5 * (edge_span - p.side_cells * lp);
    let edges = 1.0 / section.four_point(edge_span, edge_lever);
    // First mode of the span: ω² = k / (17/35 ρ A L) (Rayleigh, static shape).
    let mass = cfg.material.density * depth * b.thickness * edge_span;
    let omega = (edges / (17.0 / 35.0 * mass)).sqrt();
    let run = bending_run(cfg, omega);
    BendingComparison {
        run,
        centres_tension_only: 1.0 / tension_only.three_point(centre_span),
        centres: 1.0 / section.three_point(centre_span),
        edges,
        measured_points: 1.0 / section.four_point(run.span, run.lever),
    }
}

fn report_moduli(name: &str, m: &Moduli, youngs_modulus: f64) {
    let (t, c) = (&m.tension, &m.compression);
    eprintln!(
        "{name}: E_t = {:.4e} Pa ({:.4} E; between the clamps {:.4e}), ν_t = {:.4}; \
         E_c = {:.4e} Pa ({:.4} E; between the clamps {:.4e}), ν_c = {:.4}; \
         G = {:.4e} Pa ({:.4} E); E_r = {:.4e} Pa",
        t.modulus,
        t.modulus / youngs_modulus,
        t.clamp_modulus,
        t.poisson,
        c.modulus,
        c.modulus / youngs_modulus,
        c.clamp_modulus,
        c.poisson,
        m.shear,
        m.shear / youngs_modulus,
        reduced_modulus(t.modulus, c.modulus),
    );
}

fn report_bending(name: &str, c: &BendingComparison, lp: f64) {
    let k = c.run.stiffness;
    eprintln!(
        "{name}: k = {k:.4e} N/m (ω t ≥ 6: {:.4e}); contact resultants: span {:.3} l_p, \
         lever {:.3} l_p\n  k / estimate: centres, E_t only {:.4}; centres, E_r {:.4}; \
         plate edges, E_r {:.4}; measured load points, E_r {:.4}",
        c.run.late_stiffness,
        c.run.span / lp,
        c.run.lever / lp,
        k / c.centres_tension_only,
        k / c.centres,
        k / c.edges,
        k / c.measured_points,
    );
}

fn assert_ratio(what: &str, ratio: f64, band: f64) {
    assert!(
        (ratio - 1.0).abs() <= band,
        "{what}: ratio {ratio:.4} outside 1 ± {band}"
    );
}

#[test]
fn square_lattice_has_the_exact_moduli() {
    let cfg = lattice(20, 6, 0.0);
    let lp = cfg.bar.cell_size;
    let e = cfg.material.beam_youngs_modulus;
    let measured = moduli(&cfg, (5.0 * lp, 15.0 * lp), &lattice(20, 12, 0.0));
    let exact = square_lattice_moduli(&cfg);
    report_moduli("a = 0, 20 × 6 bar (G: 20 × 12 block)", &measured, e);
    let (t, c) = (&measured.tension, &measured.compression);
    let ratios = [
        ("E_t / E", t.modulus / exact.tension.modulus),
        (
            "E_t between the clamps / E",
            t.clamp_modulus / exact.tension.modulus,
        ),
        ("E_c / (E + Y √π/2)", c.modulus / exact.compression.modulus),
        ("G_eff / (β/2t)", measured.shear / exact.shear),
    ];
    for (what, ratio) in ratios {
        eprintln!("a = 0: {what} = {ratio:.6}");
        // Exact up to the relaxation's remainder and terms of order ε = 1e-4.
        assert_ratio(what, ratio, 2e-4);
    }
    assert!(t.poisson.abs() < 1e-6 && c.poisson.abs() < 1e-6);
}

/// Probe columns of the wave bar (100 × 6): 15 l_p clear of the driven end,
/// and the last one read before the reflection from the free end returns.
const PROBES: [usize; 5] = [15, 30, 45, 60, 75];

/// Speed of the driven end (m/s): strains v/c ≈ 5e-4, linear.
const KICK: f64 = 1.0;

#[test]
fn longitudinal_wave_speed_matches_the_thin_bar_estimate() {
    // Thin-bar (one-dimensional stress) estimate c = √(E/ρ) for wavelengths
    // long against the depth (Graff, *Wave Motion in Elastic Solids*, ch. 2),
    // with E = E_t for a tension step and E_c for a compression step (the
    // overlaps push only where the polygons are pressed together).
    for (disorder, band) in [(0.0, 0.005), (0.8, 0.05)] {
        let cfg = lattice(100, 6, disorder);
        let lp = cfg.bar.cell_size;
        let rho = density(&free_bar(&cfg), &cfg);
        let (tension, compression) = if disorder == 0.0 {
            let exact = square_lattice_moduli(&cfg);
            (exact.tension.modulus, exact.compression.modulus)
        } else {
            // Measured on this very bar, over the probes' span.
            let gauge = (PROBES[0] as f64 * lp, (PROBES[4] + 1) as f64 * lp);
            let t = uniaxial(&cfg, STRAIN, gauge);
            let c = uniaxial(&cfg, -STRAIN, gauge);
            eprintln!(
                "a = {disorder}, 100 × 6 bar: E_t = {:.4e} Pa (ν_t {:.3}), E_c = {:.4e} Pa (ν_c {:.3})",
                t.modulus, t.poisson, c.modulus, c.poisson
            );
            (t.modulus, c.modulus)
        };
        for (name, velocity, modulus) in [
            ("tension", -KICK, tension),
            ("compression", KICK, compression),
        ] {
            let w = wave(&cfg, velocity, &PROBES);
            let estimate = (modulus / rho).sqrt();
            let ratio = w.speed / estimate;
            eprintln!(
                "a = {disorder}, {name} step: c = {:.1} m/s (half level {:.1}), √(E/ρ) = {estimate:.1} m/s \
                 (ρ = {rho:.1}), ratio {ratio:.4} (half level {:.4})",
                w.speed,
                w.half_level_speed,
                w.half_level_speed / estimate
            );
            assert_ratio(&format!("a = {disorder}, {name}: c / √(E/ρ)"), ratio, band);
        }
    }
}

/// Loading speed of the quasi-static bending runs (m/s): every load is
/// proportional to it (the bar is linear and the overlaps positively
/// homogeneous), so it only sets the scale; 0.1 m/s keeps δ ≲ 0.1 mm.
const SLOW: f64 = 0.1;

/// The exact moduli of the square lattice (a = 0, module docs).
fn square_lattice_moduli(cfg: &BendConfig) -> Moduli {
    let m = &cfg.material;
    let e = m.beam_youngs_modulus;
    let exact = |modulus| Uniaxial {
        modulus,
        poisson: 0.0,
        clamp_modulus: modulus,
    };
    Moduli {
        tension: exact(e),
        compression: exact(e + m.polygon_youngs_modulus * std::f64::consts::PI.sqrt() / 2.0),
        shear: 1.0 / (2.0 * (1.0 / m.beam_shear_modulus + 1.0 / e)),
    }
}

#[test]
fn initial_bending_stiffness_matches_timoshenko() {
    // 50 × 6 cells, default plates (side 5, supports centred 5 in from the
    // ends): support centres 40 l_p apart, span/depth 6.7 (5.8 between the
    // plates' inner edges). The flat plates are far stiffer than the bar's
    // bending: the bar rolls onto the supports' inner edges and bends away
    // from the middle of the loading plate, so the loads act near the plates'
    // edges (four-point bending), not at their centres.
    for disorder in [0.0, 0.8] {
        let mut cfg = lattice(50, 6, disorder);
        cfg.plates.velocity = SLOW;
        let (b, p) = (&cfg.bar, &cfg.plates);
        let lp = b.cell_size;
        let moduli = if disorder == 0.0 {
            square_lattice_moduli(&cfg)
        } else {
            let edge = (p.support_inset_cells + 0.5 * p.side_cells) * lp;
            let gauge = (edge, b.length_cells as f64 * lp - edge);
            let moduli = moduli(&cfg, gauge, &lattice(30, 16, disorder));
            report_moduli(
                "a = 0.8, 50 × 6 bar (G: 30 × 16 block)",
                &moduli,
                cfg.material.beam_youngs_modulus,
            );
            moduli
        };
        let c = compare_bending(&cfg, &moduli);
        let name = format!("a = {disorder}, 50 × 6 bar");
        report_bending(&name, &c, lp);
        let ratio =
            |what: &str, r: f64, band: f64| assert_ratio(&format!("{name}: {what}"), r, band);
        ratio(
            "transients, k(ω t ≥ 6) / k(ω t ≥ 4)",
            c.run.late_stiffness / c.run.stiffness,
            0.02,
        );
        ratio(
            "k / four-point estimate at the plate edges",
            c.run.stiffness / c.edges,
            0.2,
        );
        ratio(
            "k / four-point estimate at the measured load points",
            c.run.stiffness / c.measured_points,
            0.05,
        );
    }
}

/// The default bar (50 × 25, a deep beam: span/depth 1.6) and the 80 × 10 bar,
/// quasi-static, and the apparent initial slope of a default run (v₀ = 2 m/s,
/// default damping). The slender 80 × 10 bar (span/depth 6.5) must follow
/// the four-point beam estimate with the bimodular reduced modulus E_r at the
/// measured load points within 5 % (measured: 1.006); the deep bar and the
/// default run are reported only, beam theory is not meant for them. About
/// two minutes on one core: ignored by a plain `cargo test`, run by
/// `-- --include-ignored` (what `.ci/run` calls).
#[test]
#[ignore = "about two minutes; run with --include-ignored"]
fn deep_default_bar_and_long_bar_bending_stiffness() {
    let youngs = BendConfig::default().material.beam_youngs_modulus;
    let shear_block = lattice(30, 16, 0.8);
    let shear = shear_modulus(&shear_block, STRAIN, 4);

    let mut long = lattice(80, 10, 0.8);
    long.plates.velocity = SLOW;
    let lp = long.bar.cell_size;
    let edge = (long.plates.support_inset_cells + 0.5 * long.plates.side_cells) * lp;
    let gauge = (edge, 80.0 * lp - edge);
    let m = Moduli {
        tension: uniaxial(&long, STRAIN, gauge),
        compression: uniaxial(&long, -STRAIN, gauge),
        shear,
    };
    report_moduli("a = 0.8, 80 × 10 bar (G: 30 × 16 block)", &m, youngs);
    let c = compare_bending(&long, &m);
    report_bending("a = 0.8, 80 × 10 bar", &c, lp);
    assert_ratio(
        "80 × 10 bar: k / four-point estimate at the measured load points, E_r",
        c.run.stiffness / c.measured_points,
        0.05,
    );

    // Moduli of the default bar's depth, away from the clamps of a longer block.
    let block = lattice(60, 25, 0.8);
    let gauge = (20.0 * lp, 40.0 * lp);
    let m = Moduli {
        tension: uniaxial(&block, STRAIN, gauge),
        compression: uniaxial(&block, -STRAIN, gauge),
        shear,
    };
    report_moduli("a = 0.8, 60 × 25 block (G: 30 × 16 block)", &m, youngs);
    let mut deep = BendConfig {
        breaking: long.breaking.clone(),
        ..BendConfig::default()
    };
    deep.plates.velocity = SLOW;
    let c = compare_bending(&deep, &m);
    report_bending("default bar 50 × 25, unbreakable, quasi-static", &c, lp);

    // The default run itself over its first 0.25 mm.
    let default = BendConfig::default();
    let mut bend = Bend::new(&default).unwrap();
    let mut curve = Vec::new();
    while bend.plate_displacement() < 0.25e-3 {
        bend.step().unwrap();
        curve.push((bend.plate_displacement(), bend.plate_force()));
    }
    let initial_slope = slope(&curve);
    let (d_end, f_end) = *curve.last().unwrap();
    eprintln!(
        "default run, δ ≤ 0.25 mm: least-squares dF/dδ = {:.4e} N/m, F/δ at the end = {:.4e} N/m \
         ({:.3} and {:.3} of the quasi-static k), {} breaks",
        initial_slope,
        f_end / d_end,
        initial_slope / c.run.stiffness,
        f_end / d_end / c.run.stiffness,
        bend.broken
    );
    for q in [0.05, 0.1, 0.15, 0.2, 0.25] {
        let (d, f) = curve
            .iter()
            .find(|(d, _)| *d >= q * 1e-3)
            .copied()
            .unwrap_or((d_end, f_end));
        eprintln!(
            "  δ = {:.3} mm: F = {f:.3} N, F/δ = {:.4e} N/m",
            d * 1e3,
            f / d
        );
    }
}
