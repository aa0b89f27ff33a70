//! The sample packing (docs/experiments.md, Validation "3D geometry": Packing) and its cache.

use glam::DVec3;
use shatter_3d::bonds::bond_pairs;
use shatter_3d::cache::{cached_packing, file_name};
use shatter_3d::packing::{Packing, PackingParams, bimodal_sphere_packing, fibonacci_directions};
use std::sync::OnceLock;
use std::time::Instant;

/// The source's samples (docs/model.md §3.1): radius in metres, particle count.
const SOURCE_SAMPLES: [(f64, usize); 4] = [
    (3.5e-3, 1763),
    (5.63e-3, 7337),
    (7.03e-3, 14285),
    (8.12e-3, 22013),
];

/// The standard packings, made once per test binary (seed 1).
fn standard(k: usize) -> &'static Packing {
    static CELLS: [OnceLock<Packing>; 4] = [const { OnceLock::new() }; 4];
    CELLS[k].get_or_init(|| {
        let start = Instant::now();
        let p = PackingParams::standard(SOURCE_SAMPLES[k].0, 1);
        let packing = bimodal_sphere_packing(&p);
        let seconds = start.elapsed().as_secs_f64();
        println!(
            "R = {:.2} mm: {} particles in {seconds:.2} s",
            p.sample_radius * 1e3,
            packing.len()
        );
        // Seconds, not minutes (≈ 3 s for 22k on a loaded 2-core machine).
        assert!(seconds < 60.0, "generation took {seconds} s");
        packing
    })
}

#[test]
fn counts_match_the_source_within_five_percent() {
    for (k, &(radius, source_count)) in SOURCE_SAMPLES.iter().enumerate() {
        let n = standard(k).len();
        let deviation = n as f64 / source_count as f64 - 1.0;
        println!(
            "R = {:.2} mm: {n} particles, source {source_count} ({:+.2} %)",
            radius * 1e3,
            100.0 * deviation
        );
        // docs/experiments.md, Validation: within 5 % of the counts in docs/model.md §3.1.
        assert!(
            deviation.abs() < 0.05,
            "R = {radius}: {n} vs {source_count}"
        );
    }
}

#[test]
fn packing_fraction_in_the_inner_sphere_is_the_target() {
    for k in [0, 3] {
        let packing = standard(k);
        let radius = SOURCE_SAMPLES[k].0;
        // One large diameter in from the cut, where the surface is not felt.
        let inner = radius - 0.5e-3;
        let phi = packing.packing_fraction_in(inner);
        println!("R = {:.2} mm: φ in r < R − d = {phi:.4}", radius * 1e3);
        // docs/model.md §3.1: dense, φ ≥ 0.6 (target 0.6; the dilation to zero overlap
        // costs < 3e-5, sampling over ~700–14000 spheres ±0.01).
        assert!((phi - 0.6).abs() < 0.01, "φ = {phi}");
    }
}

#[test]
fn no_overlap_above_tolerance() {
    for (k, &(radius, _)) in SOURCE_SAMPLES.iter().enumerate() {
        let worst = standard(k).max_overlap_ratio();
        println!("R = {:.2} mm: max overlap ratio {worst:.3e}", radius * 1e3);
        // docs/model.md §3.1: no overlaps larger than a small tolerance (1e-3 of r_i + r_j).
        assert!(worst <= 1e-3, "max overlap {worst}");
    }
}

#[test]
fn the_two_species_are_in_equal_numbers() {
    for k in 0..4 {
        let packing = standard(k);
        let large = packing.radii.iter().filter(|&&r| r == 0.25e-3).count();
        let small = packing.radii.iter().filter(|&&r| r == 0.2375e-3).count();
        // docs/model.md §3.5: diameters 0.5 and 0.475 mm, 1:1, i.e. equal numbers ±1.
        assert_eq!(large + small, packing.len(), "only the two radii occur");
        assert!(large.abs_diff(small) <= 1, "{large} large vs {small} small");
    }
}

#[test]
fn every_centre_lies_in_the_sample_sphere() {
    for (k, &(radius, _)) in SOURCE_SAMPLES.iter().enumerate() {
        let farthest = standard(k)
            .positions
            .iter()
            .map(|x| x.length())
            .fold(0.0, f64::max);
        // The balanced cut moves each species' surface by ~0.02 mm at most
        // (√N fluctuation of the species counts over the shell density).
        assert!(
            farthest < radius + 0.05e-3,
            "farthest centre {farthest} vs R {radius}"
        );
        assert!(
            farthest > radius - 0.05e-3,
            "farthest centre {farthest} vs R {radius}"
        );
    }
}

#[test]
fn bond_directions_are_isotropic() {
    let packing = standard(3);
    let bonds = bond_pairs(packing, 1.2);
    // Interior bonds only, so that the surface's missing neighbours do not count.
    let inner = 8.12e-3 - 1.0e-3;
    let mut second = [[0.0f64; 3]; 3];
    let mut fourth = 0.0;
    let mut count = 0usize;
    for &(i, j) in &bonds {
        let (a, b) = (packing.positions[i as usize], packing.positions[j as usize]);
        if a.length() > inner || b.length() > inner {
            continue;
        }
        let n = (b - a).normalize().to_array();
        for (p, row) in second.iter_mut().enumerate() {
            for (q, e) in row.iter_mut().enumerate() {
                *e += n[p] * n[q];
            }
        }
        fourth += n.iter().map(|c| c.powi(4)).sum::<f64>() / 3.0;
        count += 1;
    }
    let mut deviation2 = 0.0;
    for (p, row) in second.iter().enumerate() {
        for (q, e) in row.iter().enumerate() {
            let expected = if p == q { 1.0 / 3.0 } else { 0.0 };
            deviation2 += (e / count as f64 - expected).powi(2);
        }
    }
    let fourth = fourth / count as f64;
    println!(
        "{count} interior bonds: |F − I/3| = {:.4}, ⟨n_x⁴⟩ = {fourth:.4}",
        deviation2.sqrt()
    );
    // Fabric tensor F = ⟨n nᵀ⟩: an isotropic packing has F = I/3, every
    // eigenvalue 1/3; |F − I/3| (Frobenius) bounds each eigenvalue's deviation.
    // Sampling noise over ~5·10⁴ directions is ~0.003; the bound is 0.02.
    assert!(deviation2.sqrt() < 0.02);
    // A cubic crystal also has F = I/3; the fourth moment ⟨n_x⁴⟩ = 1/5 for
    // isotropy tells them apart (fcc nearest neighbours along the axes: 1/6).
    assert!((fourth - 0.2).abs() < 0.005, "⟨n_x⁴⟩ = {fourth}");
}

#[test]
fn the_centre_of_the_sample_is_the_origin() {
    let packing = standard(3);
    let centroid = packing.positions.iter().copied().sum::<DVec3>() / packing.len() as f64;
    // A uniform ball of N points has a centroid scatter of ~R/√(5N/3) ≈ 0.04 mm;
    // 0.15 mm is ~4 standard deviations.
    assert!(centroid.length() < 0.15e-3, "centroid {centroid}");
}

#[test]
fn same_seed_same_packing_other_seed_other_packing() {
    let p = PackingParams::standard(2.5e-3, 7);
    let a = bimodal_sphere_packing(&p);
    let b = bimodal_sphere_packing(&p);
    assert_eq!(a, b, "a packing depends on its parameters only");
    let c = bimodal_sphere_packing(&PackingParams { seed: 8, ..p });
    assert_ne!(a.positions, c.positions);
}

#[test]
fn the_packing_does_not_depend_on_the_length_unit() {
    let metres = bimodal_sphere_packing(&PackingParams::standard(2.0e-3, 3));
    let millimetres = bimodal_sphere_packing(&PackingParams {
        sample_radius: 2.0,
        diameter_large: 0.5,
        diameter_small: 0.475,
        ..PackingParams::standard(2.0e-3, 3)
    });
    assert_eq!(metres.len(), millimetres.len());
    for (a, b) in metres.positions.iter().zip(&millimetres.positions) {
        // Same arithmetic in units of the large diameter; only the final
        // multiplication by it rounds differently.
        assert!((*a * 1e3 - *b).length() < 1e-12, "{a} vs {b}");
    }
}

#[test]
fn a_packing_fraction_above_jamming_gives_touching_spheres() {
    let p = PackingParams {
        packing_fraction: 0.68,
        ..PackingParams::standard(2.0e-3, 5)
    };
    let packing = bimodal_sphere_packing(&p);
    let phi = packing.packing_fraction_in(1.5e-3);
    println!(
        "target 0.68: φ = {phi:.4}, max overlap {:.2e}",
        packing.max_overlap_ratio()
    );
    // The stalled minimisation is dilated to zero overlap: near random close
    // packing (≈ 0.64), never overlapping.
    assert!(packing.max_overlap_ratio() <= 1e-3);
    assert!(phi > 0.6 && phi < 0.68, "φ = {phi}");
}

/// A fresh directory under the target's temporary directory.
fn scratch_dir(name: &str) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("shatter-3d-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn cache_round_trip_is_exact() {
    let dir = scratch_dir("cache-round-trip");
    let p = PackingParams::standard(2.0e-3, 11);
    let made = cached_packing(&p, Some(&dir));
    assert!(
        dir.join(file_name(&p)).is_file(),
        "the cache file was written"
    );
    let read = cached_packing(&p, Some(&dir));
    assert_eq!(made, read, "bit-identical after the round trip");
    assert_eq!(made, cached_packing(&p, None));
    // Other parameters, other file.
    let q = PackingParams {
        seed: 12,
        ..p.clone()
    };
    assert_ne!(file_name(&p), file_name(&q));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_corrupted_cache_file_is_regenerated() {
    let dir = scratch_dir("cache-corrupt");
    let p = PackingParams::standard(2.0e-3, 13);
    let good = cached_packing(&p, Some(&dir));
    let path = dir.join(file_name(&p));
    let bytes = std::fs::read(&path).unwrap();

    // A flipped payload byte, a truncated file, an empty file, garbage.
    let mut flipped = bytes.clone();
    let last = flipped.len() - 3;
    flipped[last] ^= 0x40;
    let cases: [(&str, Vec<u8>); 4] = [
        ("flipped byte", flipped),
        ("truncated", bytes[..bytes.len() / 2].to_vec()),
        ("empty", Vec::new()),
        ("garbage", b"not a packing".to_vec()),
    ];
    for (what, content) in cases {
        std::fs::write(&path, content).unwrap();
        assert_eq!(cached_packing(&p, Some(&dir)), good, "{what}");
        assert_eq!(
            std::fs::read(&path).unwrap(),
            bytes,
            "{what}: file rewritten"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_tiny_sample_uses_the_all_pairs_path() {
    // R = 0.45 mm: a cube of 3.8 diameters, too small for a 3×3×3 grid of
    // cells of 1.3 diameters; ~4 centres within R.
    let packing = bimodal_sphere_packing(&PackingParams::standard(0.45e-3, 2));
    println!("{} particles", packing.len());
    assert!(packing.len() >= 2, "{} particles", packing.len());
    assert!(packing.max_overlap_ratio() <= 1e-3);
}

#[test]
fn invalid_parameters_are_named() {
    use shatter_core::validate::Validate;
    assert!(PackingParams::standard(3.5e-3, 1).validate().is_empty());
    let bad = PackingParams {
        diameter_small: 0.6e-3,
        packing_fraction: 0.8,
        ..PackingParams::standard(-1.0, 1)
    };
    let keys: Vec<String> = bad.validate().into_iter().map(|e| e.key).collect();
    assert_eq!(
        keys,
        ["sample_radius", "diameter_small", "packing_fraction"]
    );
}

#[test]
fn equal_diameters_make_a_one_species_sample() {
    let p = PackingParams {
        diameter_small: 0.5e-3,
        ..PackingParams::standard(1.5e-3, 4)
    };
    let packing = bimodal_sphere_packing(&p);
    assert!(packing.radii.iter().all(|&r| r == 0.25e-3));
    // φ V / v = 0.6 · (1.5/0.25)³ = 129.6 spheres expected; ±4σ Poisson ≈ ±45.
    assert!(
        packing.len().abs_diff(130) < 45,
        "{} particles",
        packing.len()
    );
    assert!(packing.max_overlap_ratio() <= 1e-3);
}

/// The leading surface of a hand-made sample moving along −z: the particle
/// lowest points are at z − r = −1.0, −0.9, −0.7 and −0.2, so within h of the
/// first (at −1.0) lie 1, 2, 3 and 4 of them for h = 0.05, 0.1, 0.3, 0.8.
#[test]
fn leading_counts_count_the_particles_a_pressed_plate_meets() {
    let packing = Packing {
        positions: vec![
            DVec3::new(0.0, 0.0, -0.5),
            DVec3::new(1.0, 0.0, -0.6),
            DVec3::new(0.0, 1.0, -0.2),
            DVec3::new(3.0, 3.0, 0.3),
        ],
        radii: vec![0.5, 0.3, 0.5, 0.5],
    };
    let counts = packing.leading_counts(
        -DVec3::Z,
        &[0.0, 0.05, 0.1 + 1e-12, 0.3 + 1e-12, 0.8 + 1e-12],
    );
    assert_eq!(counts, vec![1, 1, 2, 3, 4]);
    // Moving along +x the leading points are x + r = 0.5, 1.3, 0.5, 3.5.
    assert_eq!(
        packing.leading_counts(DVec3::X, &[0.0, 2.2, 3.1]),
        vec![1, 2, 4]
    );
}

/// The Fibonacci directions are unit vectors spread evenly: their mean is
/// below 1/n in length, and each octant holds n/8 of them within 2 %.
#[test]
fn fibonacci_directions_cover_the_sphere_evenly() {
    let n = 4000;
    let d = fibonacci_directions(n);
    assert_eq!(d.len(), n);
    assert!(d.iter().all(|u| (u.length() - 1.0).abs() < 1e-12));
    let mean = d.iter().copied().sum::<DVec3>() / n as f64;
    assert!(mean.length() < 1.0 / n as f64, "mean {mean}");
    for octant in 0..8 {
        let sign = |bit: usize| if octant & bit == 0 { 1.0 } else { -1.0 };
        let inside = d
            .iter()
            .filter(|u| u.x * sign(1) > 0.0 && u.y * sign(2) > 0.0 && u.z * sign(4) > 0.0)
            .count();
        let share = inside as f64 / (n as f64 / 8.0);
        assert!((share - 1.0).abs() < 0.02, "octant {octant}: {share}");
    }
}
