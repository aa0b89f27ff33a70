//! Disjoint sets for fragment identification (docs/model.md §1.3): elements joined by
//! an intact beam belong to the same fragment.
//!
//! No hashing and no dependence on thread count: the same sequence of unions gives
//! the same partition, and [`UnionFind::labels`] numbers the components in a fixed
//! order.

/// Union–find over elements 0..n with path halving and union by size.
#[derive(Clone, Debug)]
pub struct UnionFind {
    parent: Vec<u32>,
    size: Vec<u32>,
}

impl UnionFind {
    /// `n` singletons.
    ///
    /// # Panics
    /// If `n` does not fit in a u32.
    pub fn new(n: usize) -> Self {
        let n32 = u32::try_from(n).expect("UnionFind: more than u32::MAX elements");
        UnionFind {
            parent: (0..n32).collect(),
            size: vec![1; n],
        }
    }

    pub fn len(&self) -> usize {
        self.parent.len()
    }

    pub fn is_empty(&self) -> bool {
        self.parent.is_empty()
    }

    /// The representative of `i`'s set. Halves the path on the way.
    pub fn find(&mut self, mut i: u32) -> u32 {
        loop {
            let p = self.parent[i as usize];
            if p == i {
                return i;
            }
            let gp = self.parent[p as usize];
            self.parent[i as usize] = gp;
            i = gp;
        }
    }

    /// Merges the sets of `a` and `b`; the smaller tree goes under the larger
    /// (ties: under the smaller root index, so the result is deterministic).
    pub fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return;
        }
        let (sa, sb) = (self.size[ra as usize], self.size[rb as usize]);
        let (root, child) = if sa > sb || (sa == sb && ra < rb) {
            (ra, rb)
        } else {
            (rb, ra)
        };
        self.parent[child as usize] = root;
        self.size[root as usize] = sa + sb;
    }

    /// Whether `a` and `b` are in the same set.
    pub fn connected(&mut self, a: u32, b: u32) -> bool {
        self.find(a) == self.find(b)
    }

    /// The component label of every element and the number of components.
    /// Labels run 0.. in order of first appearance by element index: element 0
    /// has label 0, the lowest element not in its component has label 1, and so
    /// on — independent of the order of the unions.
    pub fn labels(&mut self) -> (Vec<u32>, usize) {
        let n = self.parent.len();
        let mut label_of_root = vec![u32::MAX; n];
        let mut labels = Vec::with_capacity(n);
        let mut count = 0u32;
        for i in 0..n as u32 {
            let r = self.find(i) as usize;
            if label_of_root[r] == u32::MAX {
                label_of_root[r] = count;
                count += 1;
            }
            labels.push(label_of_root[r]);
        }
        (labels, count as usize)
    }
}
