//! Compressed (CSR) neighbour lists, built once per step and shared by every pass.

use super::NeighborGrid;
use crate::math::{Real, Vec3};
use rayon::prelude::*;

/// Queries per parallel block when building lists; the assembly is in block order, so the
/// result does not depend on the thread count.
const BLOCK: usize = 256;

/// For each query point `i`, the target points `j` with `|x_i - x_j| < max(r_i, r_j)`, in the
/// grid's fixed visiting order.
#[derive(Clone, Debug, Default)]
pub struct NeighborLists {
    offsets: Vec<u32>,
    indices: Vec<u32>,
}

impl NeighborLists {
    /// Builds lists of `queries` against the points in `grid` (whose positions are `targets`).
    ///
    /// `query_radius(i)` and `target_radius(j)` are search radii, at most the grid's cell edge;
    /// with `exclude_self`, a query never lists its own index (queries and targets are the same
    /// set).
    pub fn build(
        grid: &NeighborGrid,
        queries: &[Vec3],
        query_radius: impl Fn(usize) -> Real + Sync,
        targets: &[Vec3],
        target_radius: impl Fn(usize) -> Real + Sync,
        exclude_self: bool,
    ) -> Self {
        let domain = *grid.domain();
        let n = queries.len();
        let blocks: Vec<(Vec<u32>, Vec<u32>)> = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .map(|b| {
                let range = b * BLOCK..((b + 1) * BLOCK).min(n);
                let mut counts = Vec::with_capacity(range.len());
                let mut idx = Vec::with_capacity(range.len() * 40);
                for i in range {
                    let xi = queries[i];
                    let ri = query_radius(i);
                    let before = idx.len();
                    grid.for_each_candidate(xi, |j| {
                        if exclude_self && j as usize == i {
                            return;
                        }
                        let r = ri.max(target_radius(j as usize));
                        if domain.separation(xi, targets[j as usize]).length_squared() < r * r {
                            idx.push(j);
                        }
                    });
                    counts.push((idx.len() - before) as u32);
                }
                (counts, idx)
            })
            .collect();
        let total: usize = blocks.iter().map(|b| b.1.len()).sum();
        let mut offsets = Vec::with_capacity(n + 1);
        let mut indices = Vec::with_capacity(total);
        offsets.push(0u32);
        for (counts, idx) in blocks {
            let mut o = *offsets.last().unwrap();
            for c in counts {
                o += c;
                offsets.push(o);
            }
            indices.extend_from_slice(&idx);
        }
        Self { offsets, indices }
    }

    /// Number of query points.
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// `true` when there are no query points.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Neighbours of query `i`.
    #[inline]
    pub fn of(&self, i: usize) -> &[u32] {
        &self.indices[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// Total number of stored pairs.
    pub fn pair_count(&self) -> usize {
        self.indices.len()
    }

    /// Bytes held by the lists.
    pub fn memory_bytes(&self) -> usize {
        (self.offsets.capacity() + self.indices.capacity()) * 4
    }
}

#[cfg(test)]
mod tests {
    //! The grid against a brute-force O(n^2) oracle (habit 5 of STYLE.md).
    use super::*;
    use crate::domain::Domain;

    /// A small deterministic generator (xorshift), to avoid a test dependency.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> Real {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as Real / (1u64 << 53) as Real
        }
        fn vec(&mut self, lo: Vec3, hi: Vec3) -> Vec3 {
            lo + (hi - lo) * Vec3::new(self.next(), self.next(), self.next())
        }
    }

    fn brute(domain: &Domain, x: &[Vec3], r: &[Real]) -> Vec<Vec<u32>> {
        (0..x.len())
            .map(|i| {
                let mut v: Vec<u32> = (0..x.len())
                    .filter(|&j| j != i && domain.separation(x[i], x[j]).length() < r[i].max(r[j]))
                    .map(|j| j as u32)
                    .collect();
                v.sort();
                v
            })
            .collect()
    }

    fn check(domain: Domain, x: Vec<Vec3>, r: Vec<Real>) {
        let cell = r.iter().cloned().fold(0.0, Real::max);
        let cell = if cell > 0.0 { cell } else { 0.1 };
        let mut grid = NeighborGrid::new(domain, cell).unwrap();
        grid.update(&x);
        let lists = NeighborLists::build(&grid, &x, |i| r[i], &x, |j| r[j], true);
        let oracle = brute(&domain, &x, &r);
        for i in 0..x.len() {
            let mut got = lists.of(i).to_vec();
            got.sort();
            assert_eq!(got, oracle[i], "particle {i} at {:?}", x[i]);
        }
        // Reordering the points by the grid's Morton order gives the same neighbour sets.
        let order = grid.order().to_vec();
        let xs: Vec<Vec3> = order.iter().map(|&i| x[i as usize]).collect();
        let rs: Vec<Real> = order.iter().map(|&i| r[i as usize]).collect();
        grid.update(&xs);
        let sorted = NeighborLists::build(&grid, &xs, |i| rs[i], &xs, |j| rs[j], true);
        for (k, &i) in order.iter().enumerate() {
            let mut got: Vec<u32> = sorted.of(k).iter().map(|&j| order[j as usize]).collect();
            got.sort();
            assert_eq!(got, oracle[i as usize]);
        }
    }

    #[test]
    fn random_points() {
        let mut rng = Rng(0x9e3779b97f4a7c15);
        let d = Domain::new(Vec3::ZERO, Vec3::new(1.0, 0.7, 0.4));
        let x: Vec<Vec3> = (0..1500).map(|_| rng.vec(d.min, d.max)).collect();
        check(d, x, vec![0.08; 1500]);
    }

    #[test]
    fn clustered_points_in_one_cell() {
        let mut rng = Rng(7);
        let d = Domain::new(Vec3::ZERO, Vec3::ONE);
        let x: Vec<Vec3> = (0..400)
            .map(|_| rng.vec(Vec3::splat(0.5), Vec3::splat(0.52)))
            .collect();
        check(d, x, vec![0.1; 400]);
    }

    #[test]
    fn points_on_cell_boundaries() {
        let d = Domain::new(Vec3::ZERO, Vec3::ONE);
        let mut x = Vec::new();
        for i in 0..=10 {
            for j in 0..=10 {
                for k in 0..=3 {
                    x.push(Vec3::new(i as Real, j as Real, k as Real) * 0.1);
                }
            }
        }
        let n = x.len();
        check(d, x, vec![0.1; n]);
    }

    #[test]
    fn mixed_radii_two_layers() {
        let mut rng = Rng(12345);
        let d = Domain::new(Vec3::ZERO, Vec3::new(0.6, 0.6, 0.3));
        let x: Vec<Vec3> = (0..1200).map(|_| rng.vec(d.min, d.max)).collect();
        let r: Vec<Real> = (0..1200)
            .map(|i| if i % 3 == 0 { 0.06 } else { 0.06 / 3f64.cbrt() })
            .collect();
        check(d, x, r);
    }

    #[test]
    fn periodic_axes_including_a_two_cell_slab() {
        let mut rng = Rng(99);
        let d =
            Domain::new(Vec3::ZERO, Vec3::new(1.0, 0.5, 0.17)).with_periodic([true, false, true]);
        let x: Vec<Vec3> = (0..1000).map(|_| rng.vec(d.min, d.max)).collect();
        check(d, x, vec![0.08; 1000]);
    }

    #[test]
    fn empty_and_single() {
        let d = Domain::new(Vec3::ZERO, Vec3::ONE);
        check(d, vec![], vec![]);
        check(d, vec![Vec3::splat(0.5)], vec![0.1]);
    }

    #[test]
    fn rejects_bad_grids() {
        let d =
            Domain::new(Vec3::ZERO, Vec3::new(1.0, 1.0, 0.1)).with_periodic([false, false, true]);
        assert!(matches!(
            NeighborGrid::new(d, 0.06),
            Err(GridError::PeriodicTooShort { axis: 2, .. })
        ));
        let big = Domain::new(Vec3::ZERO, Vec3::splat(100.0));
        assert!(matches!(
            NeighborGrid::new(big, 0.001),
            Err(GridError::TooManyCells { .. })
        ));
    }

    use super::super::GridError;
}
