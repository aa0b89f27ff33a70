//! Fragments: connected components of particles under the intact beams
//! (docs/model.md §1.3), with their mass, centre of mass, velocity and principal
//! moments of inertia.

use glam::DVec3;
use shatter_core::union_find::UnionFind;

/// One fragment of the final state.
#[derive(Clone, Debug, PartialEq)]
pub struct Fragment {
    /// Rank of the fragment: 0 is the most massive.
    pub id: u32,
    /// Number of particles.
    pub particles: u32,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass (m).
    pub centre: DVec3,
    /// Velocity of the centre of mass (m/s).
    pub velocity: DVec3,
    /// Principal moments of inertia about the centre of mass, ascending (kg m²).
    pub principal_moments: [f64; 3],
}

/// The angle Φ between a fragment's velocity and the impact direction (rad), in
/// [0, π]: 0 for a fragment moving on in the impact direction, π/2 for one
/// sliding in the plane of the plate (a splash), π for one flying straight
/// back (docs/experiments.md, C3).
///
/// # Model
/// Φ = arccos(v̂ · ê), v̂ = v/|v| and ê the unit impact direction; NaN for a
/// fragment at rest (|v| = 0), whose direction is not defined.
pub fn splash_angle(velocity: DVec3, impact_direction: DVec3) -> f64 {
    let speed = velocity.length();
    if speed == 0.0 {
        return f64::NAN;
    }
    (velocity.dot(impact_direction) / (speed * impact_direction.length()))
        .clamp(-1.0, 1.0)
        .acos()
}

/// Particle data the fragment analysis needs.
pub struct FragmentInput<'a> {
    pub positions: &'a [DVec3],
    pub velocities: &'a [DVec3],
    pub masses: &'a [f64],
    /// Moment of inertia of each particle about its own centre (kg m²).
    pub inertia: &'a [f64],
}

/// Fragment id of every particle (fragments ranked by mass, 0 the largest,
/// ties broken by the lowest particle index) and the fragments themselves.
///
/// # Model
/// Union–find over the intact bonds (docs/model.md §1.3); M = Σ m_i,
/// x_cm = Σ m_i x_i / M, v_cm = Σ m_i v_i / M, and the inertia tensor about
/// x_cm, Σ [I_i 𝟙 + m_i (|r|² 𝟙 − r rᵀ)], diagonalised.
pub fn fragments(
    input: &FragmentInput,
    bonds: impl Iterator<Item = (u32, u32)>,
) -> (Vec<u32>, Vec<Fragment>) {
    let n = input.masses.len();
    let mut uf = UnionFind::new(n);
    for (a, b) in bonds {
        uf.union(a, b);
    }
    let (labels, count) = uf.labels();
    let mut mass = vec![0.0; count];
    let mut first = vec![u32::MAX; count];
    for (p, &l) in labels.iter().enumerate() {
        mass[l as usize] += input.masses[p];
        first[l as usize] = first[l as usize].min(p as u32);
    }
    let mut order: Vec<usize> = (0..count).collect();
    order.sort_by(|&a, &b| mass[b].total_cmp(&mass[a]).then(first[a].cmp(&first[b])));
    let mut rank = vec![0u32; count];
    for (r, &l) in order.iter().enumerate() {
        rank[l] = r as u32;
    }
    let ids: Vec<u32> = labels.iter().map(|&l| rank[l as usize]).collect();

    let mut count_p = vec![0u32; count];
    let mut mx = vec![DVec3::ZERO; count];
    let mut mv = vec![DVec3::ZERO; count];
    let mut m = vec![0.0; count];
    for (p, &id) in ids.iter().enumerate() {
        let f = id as usize;
        count_p[f] += 1;
        m[f] += input.masses[p];
        mx[f] += input.masses[p] * input.positions[p];
        mv[f] += input.masses[p] * input.velocities[p];
    }
    let centre: Vec<DVec3> = (0..count).map(|f| mx[f] / m[f]).collect();
    let mut tensor = vec![[0.0f64; 6]; count]; // xx, yy, zz, xy, xz, yz
    for (p, &id) in ids.iter().enumerate() {
        let f = id as usize;
        let r = input.positions[p] - centre[f];
        let mp = input.masses[p];
        let t = &mut tensor[f];
        let own = input.inertia[p];
        t[0] += own + mp * (r.y * r.y + r.z * r.z);
        t[1] += own + mp * (r.x * r.x + r.z * r.z);
        t[2] += own + mp * (r.x * r.x + r.y * r.y);
        t[3] -= mp * r.x * r.y;
        t[4] -= mp * r.x * r.z;
        t[5] -= mp * r.y * r.z;
    }
    let list = (0..count)
        .map(|f| Fragment {
            id: f as u32,
            particles: count_p[f],
            mass: m[f],
            centre: centre[f],
            velocity: mv[f] / m[f],
            principal_moments: symmetric_eigenvalues(tensor[f]),
        })
        .collect();
    (ids, list)
}

/// Eigenvalues, ascending, of the symmetric 3×3 matrix (xx, yy, zz, xy, xz, yz),
/// by cyclic Jacobi rotations (Golub & Van Loan, *Matrix Computations*, §8.5).
pub fn symmetric_eigenvalues(t: [f64; 6]) -> [f64; 3] {
    let mut a = [[t[0], t[3], t[4]], [t[3], t[1], t[5]], [t[4], t[5], t[2]]];
    for _sweep in 0..50 {
        let off = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
        let diag = a[0][0].powi(2) + a[1][1].powi(2) + a[2][2].powi(2);
        if off <= 1e-30 * diag || off == 0.0 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let tan = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let tan = if theta == 0.0 { 1.0 } else { tan };
            let c = 1.0 / (tan * tan + 1.0).sqrt();
            let s = tan * c;
            for row in &mut a {
                let (x, y) = (row[p], row[q]);
                row[p] = c * x - s * y;
                row[q] = s * x + c * y;
            }
            let (row_p, row_q) = (a[p], a[q]);
            for k in 0..3 {
                a[p][k] = c * row_p[k] - s * row_q[k];
                a[q][k] = s * row_p[k] + c * row_q[k];
            }
        }
    }
    let mut e = [a[0][0], a[1][1], a[2][2]];
    e.sort_by(f64::total_cmp);
    e
}
