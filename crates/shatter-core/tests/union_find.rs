//! Fragment identification by union–find on constructed graphs (docs/experiments.md, Validation,
//! Breaking and fragments): chains, rings, isolated elements.

use shatter_core::union_find::UnionFind;

fn components(n: usize, edges: &[(u32, u32)]) -> (Vec<u32>, usize) {
    let mut uf = UnionFind::new(n);
    for &(a, b) in edges {
        uf.union(a, b);
    }
    uf.labels()
}

#[test]
fn chain_is_one_component() {
    let edges: Vec<(u32, u32)> = (0..99).map(|i| (i, i + 1)).collect();
    let (labels, count) = components(100, &edges);
    assert_eq!(count, 1);
    assert!(labels.iter().all(|&l| l == 0));
}

#[test]
fn ring_and_broken_ring() {
    let n = 12u32;
    let ring: Vec<(u32, u32)> = (0..n).map(|i| (i, (i + 1) % n)).collect();
    assert_eq!(components(n as usize, &ring).1, 1);
    // One cut leaves a chain (still one piece); two cuts make two arcs.
    assert_eq!(components(n as usize, &ring[1..]).1, 1);
    let two_cuts: Vec<(u32, u32)> = ring
        .iter()
        .copied()
        .filter(|&(a, _)| a != 3 && a != 8)
        .collect();
    let (labels, count) = components(n as usize, &two_cuts);
    assert_eq!(count, 2);
    // Arc 4..=8 versus the rest, which holds element 0 and is labelled first.
    let expected: Vec<u32> = (0..n).map(|i| u32::from((4..=8).contains(&i))).collect();
    assert_eq!(labels, expected);
}

#[test]
fn isolated_elements_are_their_own_fragments() {
    let (labels, count) = components(5, &[]);
    assert_eq!(count, 5);
    assert_eq!(labels, vec![0, 1, 2, 3, 4]);
    let (labels, count) = components(0, &[]);
    assert_eq!((labels.len(), count), (0, 0));
}

#[test]
fn labels_follow_first_appearance_whatever_the_union_order() {
    // Components {0, 5, 7}, {1, 2}, {3}, {4, 6, 8, 9}.
    let edges = [(7, 5), (0, 7), (2, 1), (9, 8), (4, 6), (8, 6)];
    let expected = vec![0, 1, 1, 2, 3, 0, 3, 0, 3, 3];
    let (labels, count) = components(10, &edges);
    assert_eq!(count, 4);
    assert_eq!(labels, expected);
    let mut reversed: Vec<(u32, u32)> = edges.iter().rev().map(|&(a, b)| (b, a)).collect();
    assert_eq!(components(10, &reversed).0, expected);
    reversed.extend_from_slice(&edges); // redundant unions change nothing
    assert_eq!(components(10, &reversed).0, expected);
}

#[test]
fn fragment_masses_sum_to_the_sample_mass() {
    // A 30 × 30 grid with every third bond missing: the per-fragment sums of the
    // masses, accumulated in fixed order, add up to the sample mass exactly
    // when the masses are exact binary fractions.
    let side = 30u32;
    let n = (side * side) as usize;
    let mut edges = Vec::new();
    for y in 0..side {
        for x in 0..side {
            let i = y * side + x;
            if x + 1 < side && !i.is_multiple_of(3) {
                edges.push((i, i + 1));
            }
            if y + 1 < side && (i % 5 == 1) {
                edges.push((i, i + side));
            }
        }
    }
    let (labels, count) = components(n, &edges);
    assert!(count > 1);
    let mass: Vec<f64> = (0..n).map(|i| 0.25 * (1 + i % 7) as f64).collect();
    let mut fragment_mass = vec![0.0; count];
    for (i, &l) in labels.iter().enumerate() {
        fragment_mass[l as usize] += mass[i];
    }
    assert_eq!(fragment_mass.iter().sum::<f64>(), mass.iter().sum::<f64>());
    // Every label appears, and connected elements share one.
    let mut uf = UnionFind::new(n);
    for &(a, b) in &edges {
        uf.union(a, b);
        assert!(uf.connected(a, b));
    }
    assert!(fragment_mass.iter().all(|&m| m > 0.0));
}
