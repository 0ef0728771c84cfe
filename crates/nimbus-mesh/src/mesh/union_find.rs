//! Disjoint sets over `0..n`: the one union-find of the crate (face merging, basin merging,
//! peak sweeps, corner fans).

/// Union-find with path halving and union by size.
#[derive(Debug, Clone)]
pub struct UnionFind {
    parent: Vec<u32>,
    size: Vec<u32>,
}

impl UnionFind {
    /// `n` singletons.
    pub fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n as u32).collect(),
            size: vec![1; n],
        }
    }

    /// The representative of `x`'s set.
    pub fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let gp = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = gp;
            x = gp;
        }
        x
    }

    /// Joins the sets of `a` and `b`; false when they were already one.
    pub fn union(&mut self, a: u32, b: u32) -> bool {
        let (mut a, mut b) = (self.find(a), self.find(b));
        if a == b {
            return false;
        }
        if self.size[a as usize] < self.size[b as usize] {
            std::mem::swap(&mut a, &mut b);
        }
        self.parent[b as usize] = a;
        self.size[a as usize] += self.size[b as usize];
        true
    }

    /// Makes the set of root `child` part of the set of root `parent`, whose root stays the
    /// representative (for sweeps where the survivor of a merge matters).
    ///
    /// # Panics
    /// In debug builds, when either is not a root.
    pub fn attach(&mut self, child: u32, parent: u32) {
        debug_assert!(
            self.parent[child as usize] == child && self.parent[parent as usize] == parent
        );
        self.parent[child as usize] = parent;
        self.size[parent as usize] += self.size[child as usize];
    }

    /// The labels: each element's representative.
    pub fn labels(mut self) -> Vec<u32> {
        (0..self.parent.len() as u32)
            .map(|x| self.find(x))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn union_find_joins() {
        let mut u = UnionFind::new(4);
        assert!(u.union(0, 1));
        assert!(!u.union(1, 0));
        assert!(u.union(2, 3));
        let l = u.labels();
        assert_eq!(l[0], l[1]);
        assert_ne!(l[1], l[2]);
    }

    #[test]
    fn attach_keeps_the_parent_as_representative() {
        let mut u = UnionFind::new(3);
        u.attach(2, 0);
        u.attach(0, 1);
        assert_eq!(u.find(2), 1);
        assert_eq!(u.labels(), vec![1, 1, 1]);
    }
}
