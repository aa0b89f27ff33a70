//! Fragments from constructed bond graphs (docs/experiments.md, Validation, Breaking and fragments).

use glam::DVec3;
use shatter_3d::fragments::{FragmentInput, fragments, symmetric_eigenvalues};

#[test]
fn chains_rings_and_isolated_particles() {
    // 0-1-2 chain, 3-4-5-3 ring, 6 alone, 7-8 pair.
    let n = 9;
    let positions: Vec<DVec3> = (0..n).map(|i| DVec3::new(i as f64, 0.0, 0.0)).collect();
    let velocities: Vec<DVec3> = (0..n).map(|i| DVec3::new(0.0, i as f64, 0.0)).collect();
    let masses: Vec<f64> = (0..n).map(|i| 1.0 + 0.1 * i as f64).collect();
    let inertia = vec![0.0; n];
    let bonds = [(0, 1), (1, 2), (3, 4), (4, 5), (5, 3), (7, 8)];
    let (ids, list) = fragments(
        &FragmentInput {
            positions: &positions,
            velocities: &velocities,
            masses: &masses,
            inertia: &inertia,
        },
        bonds.iter().copied(),
    );
    assert_eq!(list.len(), 4);
    // Ranked by mass: ring 1.3+1.4+1.5 = 4.2, pair 1.7+1.8 = 3.5, chain 1.0+1.1+1.2 = 3.3, single 1.6.
    let masses_ranked: Vec<f64> = list.iter().map(|f| f.mass).collect();
    assert!((masses_ranked[0] - 4.2).abs() < 1e-12);
    assert!((masses_ranked[1] - 3.5).abs() < 1e-12);
    assert!((masses_ranked[2] - 3.3).abs() < 1e-12);
    assert!((masses_ranked[3] - 1.6).abs() < 1e-12);
    assert_eq!(ids[3], ids[5]);
    assert_eq!(ids[6], 3);
    assert_eq!(list[3].particles, 1);
    // Σ fragment masses = sample mass: each particle belongs to exactly one fragment.
    let total: f64 = masses.iter().sum();
    let sum: f64 = list.iter().map(|f| f.mass).sum();
    assert!((sum / total - 1.0).abs() < 1e-15);
    // Centre of mass and velocity of the chain: Σ m x / Σ m.
    let chain = &list[ids[0] as usize];
    let cm = (1.0 * 0.0 + 1.1 * 1.0 + 1.2 * 2.0) / 3.3;
    assert!((chain.centre.x - cm).abs() < 1e-12);
    assert!((chain.velocity.y - cm).abs() < 1e-12);
}

#[test]
fn principal_moments_of_a_dumbbell() {
    // Two unit masses at ±a on x: I = (0, 2a², 2a²) about the centre (plus own inertia).
    let a = 0.5;
    let positions = [DVec3::new(-a, 0.0, 0.0), DVec3::new(a, 0.0, 0.0)];
    let velocities = [DVec3::ZERO; 2];
    let (_, list) = fragments(
        &FragmentInput {
            positions: &positions,
            velocities: &velocities,
            masses: &[1.0, 1.0],
            inertia: &[0.1, 0.1],
        },
        [(0u32, 1u32)].into_iter(),
    );
    let m = list[0].principal_moments;
    assert!(
        (m[0] - 0.2).abs() < 1e-12 && (m[1] - 0.7).abs() < 1e-12 && (m[2] - 0.7).abs() < 1e-12,
        "{m:?}"
    );
}

#[test]
fn jacobi_eigenvalues_of_a_rotated_tensor() {
    // diag(1, 2, 3) rotated by 30° about z: the eigenvalues are unchanged.
    let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let xx = c * c * 1.0 + s * s * 2.0;
    let yy = s * s * 1.0 + c * c * 2.0;
    let xy = c * s * (2.0 - 1.0);
    let e = symmetric_eigenvalues([xx, yy, 3.0, xy, 0.0, 0.0]);
    for (got, want) in e.iter().zip([1.0, 2.0, 3.0]) {
        assert!((got - want).abs() < 1e-12, "{e:?}");
    }
}
