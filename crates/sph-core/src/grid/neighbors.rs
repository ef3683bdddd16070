//! The neighbour sets of one step, as every pass reads them: exact lists, or Verlet lists
//! whose candidates behind the sure front are partitioned in place every step.
//!
//! A Verlet list of radius `r + skin` starts with the pairs closer than `r - skin`, which
//! stay neighbours until the next rebuild ([`NeighborLists::build_verlet`]). Every step the
//! filter moves the other candidates that are neighbours now to just behind that front, in
//! their order, and the others behind them. A point's neighbours are then one slice of its
//! Verlet list, read in place: neither the front (most of the pairs) nor the tested rest is
//! copied into lists of their own (which held ~50 bytes per particle at 120k, and whose two
//! slices cost every pair loop a partial chunk at their seam).

use super::NeighborLists;
use super::cell_lists::{Filter, Image, filter_blocks};
use crate::domain::Domain;
use crate::math::{Real, Vec3};

/// For each point, its neighbours of this step: the lists of the last build (exact), or the
/// sure front of its Verlet list followed by the candidates behind it that passed the last
/// [`Neighbors::filter_with_static`].
#[derive(Clone, Debug, Default)]
pub struct Neighbors {
    /// The lists of the last build: exact, or Verlet lists of a wider radius whose candidates
    /// behind the sure front the filter reorders.
    built: NeighborLists,
    /// Verlet lists: per point, the sure pairs at the front of its `built` list (empty: none).
    sure: Vec<u16>,
    /// Verlet lists: per point, the candidates behind the sure front that passed the last
    /// filter; they come first behind it (empty before the first filter: none).
    kept: Vec<u32>,
    verlet: bool,
}

impl Neighbors {
    /// Exact lists: each point's neighbours are its list.
    pub fn exact(lists: NeighborLists) -> Self {
        Self {
            built: lists,
            ..Self::default()
        }
    }

    /// Superset lists to be filtered ([`Neighbors::filter_with_static`]) before use; the first
    /// `sure[i]` pairs of list `i` are kept untested (`sure` empty: every pair is tested).
    ///
    /// The counts are held as `u16`: a front longer than `u16::MAX` is cut there, and the
    /// filter tests the pairs behind the cut (the front only spares tests).
    pub fn verlet(lists: NeighborLists, sure: Vec<u32>) -> Self {
        debug_assert!(sure.is_empty() || sure.len() == lists.len());
        Self {
            built: lists,
            sure: sure
                .iter()
                .map(|&s| s.min(u16::MAX.into()) as u16)
                .collect(),
            kept: Vec::new(),
            verlet: true,
        }
    }

    /// The lists of the last build (a superset of the neighbours for Verlet lists; the
    /// filter reorders each list behind its sure front).
    pub fn built(&self) -> &NeighborLists {
        &self.built
    }

    /// Neighbours of point `i`.
    #[inline(always)]
    pub fn of(&self, i: usize) -> Pairs<'_> {
        let list = self.built.of(i);
        if !self.verlet {
            return Pairs(list);
        }
        let kept = self.kept.get(i).map_or(0, |&k| k as usize);
        Pairs(&list[..sure_front(&self.sure, i) + kept])
    }

    /// The untested front of each list and the candidates behind it (exact lists: all, none).
    #[cfg(test)]
    pub(super) fn split(&self, i: usize) -> (&[u32], &[u32]) {
        self.built.of(i).split_at(sure_front(&self.sure, i))
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.built.len()
    }

    /// `true` when there are no points.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Total number of neighbour pairs of this step.
    pub fn pair_count(&self) -> usize {
        if self.verlet {
            let sure: usize = self.sure.iter().map(|&s| s as usize).sum();
            sure + self.kept.iter().map(|&k| k as usize).sum::<usize>()
        } else {
            self.built.pair_count()
        }
    }

    /// Bytes held by the lists and the per-point counts.
    pub fn memory_bytes(&self) -> usize {
        self.built.memory_bytes() + self.sure.capacity() * 2 + self.kept.capacity() * 4
    }

    /// Filters Verlet lists (of [`NeighborLists::build_verlet`], or any superset lists of
    /// [`NeighborLists::build_with_static`] at larger radii) to this step's neighbours: moves,
    /// in each list, the candidates behind the sure front that pass the radius tests of
    /// `build_with_static` with radii `radius` at positions `x` to just behind the front, in
    /// their order, and the others behind them, in theirs. The sure front is kept without a
    /// test (its points have moved less than half the skin since the build). The order of a
    /// list's neighbours thus depends on the steps since the build, never on the thread count.
    /// No allocation after the first call. Exact lists are left as they are.
    #[allow(clippy::too_many_arguments)]
    pub fn filter_with_static(
        fluid: &mut Self,
        walls: &mut Self,
        domain: &Domain,
        x: &[Vec3],
        class: impl Fn(usize) -> usize + Sync,
        radius: &[Real],
        static_x: &[Vec3],
    ) {
        if !fluid.verlet && !walls.verlet {
            return;
        }
        assert!(
            fluid.verlet && walls.verlet,
            "fluid and wall lists of different builds"
        );
        let n = x.len();
        debug_assert!(fluid.len() == n && walls.len() == n);
        let (r2, single) = super::neighbor_lists::pair_radii2(radius);
        let filter = Filter {
            sure: [&fluid.sure, &walls.sure],
            x,
            class,
            radius,
            r2: &r2,
            single,
            static_x,
            image: Image::of(domain),
        };
        fluid.kept.resize(n, 0);
        walls.kept.resize(n, 0);
        let lists = [&mut fluid.built, &mut walls.built];
        let kept = [&mut fluid.kept[..], &mut walls.kept[..]];
        if domain.is_periodic() {
            filter_blocks::<true, _>(&filter, lists, kept);
        } else {
            filter_blocks::<false, _>(&filter, lists, kept);
        }
    }
}

/// The length of point `i`'s sure front, of the per-point counts `sure` of Verlet lists
/// (empty: no fronts).
#[inline(always)]
pub(super) fn sure_front(sure: &[u16], i: usize) -> usize {
    sure.get(i).map_or(0, |&s| s as usize)
}

/// The neighbours of one point, one slice of its list ([`Neighbors::of`]).
#[derive(Clone, Copy, Debug)]
pub struct Pairs<'a>(&'a [u32]);

impl<'a> Pairs<'a> {
    /// Number of neighbours.
    #[inline]
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// `true` without neighbours.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The neighbours' indices, in order.
    #[inline]
    pub fn iter(&self) -> std::slice::Iter<'a, u32> {
        self.0.iter()
    }

    /// The neighbours in chunks of `N` (the last one shorter), for lane-parallel pair loops.
    #[inline]
    pub fn chunks<const N: usize>(self) -> Chunks<'a, N> {
        Chunks(self.0)
    }

    /// The neighbours as one vector.
    pub fn to_vec(&self) -> Vec<u32> {
        self.0.to_vec()
    }
}

impl<'a> IntoIterator for Pairs<'a> {
    type Item = &'a u32;
    type IntoIter = std::slice::Iter<'a, u32>;
    #[inline]
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

/// Iterator of [`Pairs::chunks`].
pub struct Chunks<'a, const N: usize>(&'a [u32]);

/// Up to `N` neighbour indices; dereferences to the slice of them.
#[derive(Clone, Copy, Debug)]
pub struct Chunk<const N: usize> {
    idx: [u32; N],
    len: usize,
}

impl<const N: usize> std::ops::Deref for Chunk<N> {
    type Target = [u32];
    #[inline(always)]
    fn deref(&self) -> &[u32] {
        &self.idx[..self.len]
    }
}

impl<const N: usize> Chunk<N> {
    /// The `N` index slots; those from [`Chunk::len`] on are padding (0).
    #[inline(always)]
    pub fn slots(&self) -> &[u32; N] {
        &self.idx
    }

    /// `true` for a chunk of `N` neighbours (every chunk but a list's last).
    #[inline(always)]
    pub fn is_full(&self) -> bool {
        self.len == N
    }
}

/// `for_each_lane!(chunk, |l, j| { ... })` runs the block for each neighbour of a
/// [`Chunk`] with its lane `l` and its index `j` (`usize`). A whole chunk takes a loop of
/// constant trip count, which the compiler unrolls into loads straight into vector
/// registers; only a list's last chunk walks a variable count. A macro, not a method taking
/// a closure: LLVM left such closures out of line (one call per lane, compiled without the
/// vector features) once their bodies grew, as in the two-layer force and continuity
/// loops (measured, session 13).
#[macro_export]
macro_rules! for_each_lane {
    ($chunk:expr, |$l:ident, $j:ident| $body:block) => {{
        let chunk = &$chunk;
        let slots = chunk.slots();
        if chunk.is_full() {
            for $l in 0..slots.len() {
                let $j = slots[$l] as usize;
                $body
            }
        } else {
            for $l in 0..chunk.len() {
                let $j = slots[$l] as usize;
                $body
            }
        }
    }};
}

impl<const N: usize> Iterator for Chunks<'_, N> {
    type Item = Chunk<N>;

    #[inline(always)]
    fn next(&mut self) -> Option<Chunk<N>> {
        // The common case, a whole chunk: a copy of constant length (inline moves; a copy of
        // variable length compiles to a call to `memcpy` per chunk).
        let mut idx = [0u32; N];
        if let Some((whole, rest)) = self.0.split_first_chunk::<N>() {
            self.0 = rest;
            return Some(Chunk {
                idx: *whole,
                len: N,
            });
        }
        // The last, shorter chunk, one index at a time: a copy of variable length would be a
        // call, and a call in a pair loop spills its vector accumulators.
        let mut len = 0;
        while len < N {
            let Some((&j, rest)) = self.0.split_first() else {
                break;
            };
            idx[len] = j;
            self.0 = rest;
            len += 1;
        }
        (len > 0).then_some(Chunk { idx, len })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A front longer than a `u16` count is cut; the pairs behind the cut are tested and kept.
    #[test]
    fn a_sure_front_longer_than_u16_is_cut_and_the_rest_tested() {
        let n = 70_001;
        let x = vec![Vec3::ZERO; n];
        let mut lists = vec![Vec::new(); n];
        lists[0] = (1..n as u32).collect::<Vec<_>>();
        let mut sure = vec![0; n];
        sure[0] = n as u32 - 1;
        let mut fluid = Neighbors::verlet(NeighborLists::from_lists(lists), sure);
        let mut walls = Neighbors::verlet(NeighborLists::from_lists(vec![Vec::new(); n]), vec![]);
        let domain = Domain::new(Vec3::splat(-1.0), Vec3::splat(1.0));
        Neighbors::filter_with_static(&mut fluid, &mut walls, &domain, &x, |_| 0, &[0.1], &[]);
        assert_eq!(fluid.of(0).len(), n - 1);
        assert!(fluid.of(0).iter().copied().eq(1..n as u32));
        assert_eq!(fluid.pair_count(), n - 1);
    }

    #[test]
    fn chunks_cover_the_list_in_order() {
        let all: Vec<u32> = (0..23).collect();
        for end in 0..=all.len() {
            let p = Pairs(&all[..end]);
            let want: Vec<Vec<u32>> = all[..end].chunks(4).map(<[u32]>::to_vec).collect();
            let got: Vec<Vec<u32>> = p.chunks::<4>().map(|c| c.to_vec()).collect();
            assert_eq!(got, want, "end {end}");
            for c in p.chunks::<4>() {
                assert!(c.slots()[c.len()..].iter().all(|&j| j == 0), "padding");
            }
        }
    }

    /// The filter moves the candidates in range to just behind the sure front, each part in
    /// its order; a second filter after a move starts from that order.
    #[test]
    fn the_filter_partitions_each_list_in_place_keeping_order() {
        // Point 0 at the origin; points 1..=6 on the x axis at 0.1 .. 0.6.
        let mut x: Vec<Vec3> = (0..7)
            .map(|k| Vec3::new(0.1 * k as Real, 0.0, 0.0))
            .collect();
        let mut lists = vec![Vec::new(); x.len()];
        lists[0] = vec![2, 5, 1, 6, 3, 4];
        let sure = [vec![1], vec![0; 6]].concat();
        let mut fluid = Neighbors::verlet(NeighborLists::from_lists(lists), sure);
        let empty = vec![Vec::new(); x.len()];
        let mut walls = Neighbors::verlet(NeighborLists::from_lists(empty), vec![]);
        let domain = Domain::new(Vec3::splat(-1.0), Vec3::splat(1.0));
        let radius = [0.35];
        Neighbors::filter_with_static(&mut fluid, &mut walls, &domain, &x, |_| 0, &radius, &[]);
        // 2 is sure; 1 and 3 are in range; 5, 6, 4 are not.
        assert_eq!(fluid.of(0).to_vec(), [2, 1, 3]);
        assert_eq!(fluid.built().of(0), [2, 1, 3, 5, 6, 4]);
        assert_eq!(fluid.pair_count(), 3);
        // 3 moves out of range, 6 and 4 into it.
        (x[3].x, x[6].x, x[4].x) = (0.5, 0.3, 0.2);
        Neighbors::filter_with_static(&mut fluid, &mut walls, &domain, &x, |_| 0, &radius, &[]);
        assert_eq!(fluid.of(0).to_vec(), [2, 1, 6, 4]);
        assert_eq!(fluid.built().of(0), [2, 1, 6, 4, 3, 5]);
        assert!(walls.of(0).is_empty());
    }
}
