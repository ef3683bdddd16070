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
            return list;
        }
        let kept = self.kept.get(i).map_or(0, |&k| k as usize);
        list.prefix(sure_front(&self.sure, i) + kept)
    }

    /// The untested front of each list and the candidates behind it (exact lists: all, none).
    #[cfg(test)]
    pub(super) fn split(&self, i: usize) -> (Pairs<'_>, Pairs<'_>) {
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
        let (r2, _) = super::neighbor_lists::pair_radii2(radius);
        let filter = Filter {
            sure: [&fluid.sure, &walls.sure],
            x,
            class,
            radius,
            r2: &r2,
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

/// The neighbours of one point, one slice of its list ([`Neighbors::of`]): the 16-bit units
/// of a narrow or a wide list ([`NeighborLists`]).
#[derive(Clone, Copy, Debug)]
pub struct Pairs<'a> {
    units: &'a [u16],
    /// Narrow: the index unit 0 stands for (the list's smallest); wide: unused.
    base: u32,
    wide: bool,
}

impl<'a> Pairs<'a> {
    #[inline(always)]
    pub(super) fn new(units: &'a [u16], base: u32, wide: bool) -> Self {
        Self { units, base, wide }
    }

    /// The units of `n` entries of this list's kind.
    #[inline(always)]
    fn units(&self, n: usize) -> usize {
        if self.wide { 2 * n } else { n }
    }

    /// Number of neighbours.
    #[inline]
    pub fn len(&self) -> usize {
        if self.wide {
            self.units.len() / 2
        } else {
            self.units.len()
        }
    }

    /// `true` without neighbours.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.units.is_empty()
    }

    /// The first `n` neighbours.
    #[inline(always)]
    pub(super) fn prefix(self, n: usize) -> Self {
        let units = &self.units[..self.units(n)];
        Self { units, ..self }
    }

    /// The first `n` neighbours and the rest.
    #[cfg(test)]
    pub(super) fn split_at(self, n: usize) -> (Self, Self) {
        let (a, b) = self.units.split_at(self.units(n));
        (Self { units: a, ..self }, Self { units: b, ..self })
    }

    /// The neighbours' indices, in order.
    #[inline]
    pub fn iter(&self) -> Iter<'a> {
        Iter(*self)
    }

    /// The neighbours in chunks of `N` (the last one shorter), for lane-parallel pair loops;
    /// [`for_each_chunk!`](crate::for_each_chunk) runs a loop body over them with one test
    /// of the list's kind per list, not per chunk.
    #[inline(always)]
    pub fn chunks<const N: usize>(self) -> Chunks<'a, N> {
        if self.wide {
            Chunks::Wide(EntryChunks(self.units.as_chunks().0, 0))
        } else {
            Chunks::Narrow(EntryChunks(self.units.as_chunks().0, self.base))
        }
    }

    /// The neighbours as one vector.
    pub fn to_vec(&self) -> Vec<u32> {
        self.iter().collect()
    }
}

impl<'a> IntoIterator for Pairs<'a> {
    type Item = u32;
    type IntoIter = Iter<'a>;
    #[inline]
    fn into_iter(self) -> Iter<'a> {
        self.iter()
    }
}

/// Iterator of [`Pairs::iter`]: the indices, in order.
#[derive(Clone, Debug)]
pub struct Iter<'a>(Pairs<'a>);

impl Iterator for Iter<'_> {
    type Item = u32;

    #[inline]
    fn next(&mut self) -> Option<u32> {
        let p = &mut self.0;
        let n = p.units(1);
        let (entry, rest) = (p.units.get(..n)?, &p.units[n..]);
        p.units = rest;
        Some(if p.wide {
            wide_index(entry[0], entry[1])
        } else {
            [entry[0]].index(p.base)
        })
    }

    #[inline]
    fn size_hint(&self) -> (usize, Option<usize>) {
        (self.0.len(), Some(self.0.len()))
    }

    /// The list's kind tested once, not per index (`for_each`, `sum`, ... run through this;
    /// a `for` loop tests it per index).
    #[inline(always)]
    fn fold<B, F: FnMut(B, u32) -> B>(self, init: B, f: F) -> B {
        fn indices<E: Entry>(entries: &[E], base: u32) -> impl Iterator<Item = u32> + '_ {
            entries.iter().map(move |&e| e.index(base))
        }
        let p = self.0;
        if p.wide {
            indices::<[u16; 2]>(p.units.as_chunks().0, 0).fold(init, f)
        } else {
            indices::<[u16; 1]>(p.units.as_chunks().0, p.base).fold(init, f)
        }
    }
}

impl ExactSizeIterator for Iter<'_> {}

/// A wide list's index from its two units, low half first.
#[inline(always)]
pub(super) fn wide_index(lo: u16, hi: u16) -> u32 {
    u32::from(lo) | u32::from(hi) << 16
}

/// One entry of a list ([`NeighborLists`]): a narrow list's one unit, a wide list's two.
pub trait Entry: Copy + Default {
    /// The index the entry stands for, `base` the index of a narrow list's unit 0.
    fn index(self, base: u32) -> u32;
}

impl Entry for [u16; 1] {
    #[inline(always)]
    fn index(self, base: u32) -> u32 {
        base.wrapping_add(self[0].into())
    }
}

impl Entry for [u16; 2] {
    #[inline(always)]
    fn index(self, _: u32) -> u32 {
        wide_index(self[0], self[1])
    }
}

/// [`Pairs::chunks`] of a narrow or a wide list.
pub enum Chunks<'a, const N: usize> {
    /// Of a narrow list.
    Narrow(EntryChunks<'a, [u16; 1], N>),
    /// Of a wide list.
    Wide(EntryChunks<'a, [u16; 2], N>),
}

impl<const N: usize> Iterator for Chunks<'_, N> {
    type Item = Chunk<N>;

    #[inline(always)]
    fn next(&mut self) -> Option<Chunk<N>> {
        match self {
            Chunks::Narrow(c) => c.next(),
            Chunks::Wide(c) => c.next(),
        }
    }
}

/// The chunks of one list: its entries ([`Entry`]) and the index a narrow list's unit 0
/// stands for.
pub struct EntryChunks<'a, E, const N: usize>(&'a [E], u32);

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

impl<E: Entry, const N: usize> Iterator for EntryChunks<'_, E, N> {
    type Item = Chunk<N>;

    #[inline(always)]
    fn next(&mut self) -> Option<Chunk<N>> {
        let base = self.1;
        // The common case, a whole chunk: a copy of constant length (inline moves, decoded
        // in lanes).
        if let Some((whole, rest)) = self.0.split_first_chunk::<N>() {
            self.0 = rest;
            let idx = whole.map(|e| e.index(base));
            return Some(Chunk { idx, len: N });
        }
        // The last, shorter chunk, one index at a time: a copy of variable length would be a
        // call to `memcpy`, and a call in a pair loop spills its vector accumulators.
        let mut idx = [0u32; N];
        let mut len = 0;
        while len < N {
            let Some((&e, rest)) = self.0.split_first() else {
                break;
            };
            idx[len] = e.index(base);
            self.0 = rest;
            len += 1;
        }
        (len > 0).then_some(Chunk { idx, len })
    }
}

/// `for_each_chunk!(pairs.chunks::<N>(), |chunk| { ... })` runs the block for each
/// [`Chunk`] of a list, the loop compiled once per list kind (narrow, wide) and the kind
/// tested once per list: [`Chunks`]' own `next` tests it per chunk.
#[macro_export]
macro_rules! for_each_chunk {
    ($chunks:expr, |$chunk:ident| $body:block) => {
        match $chunks {
            $crate::grid::Chunks::Narrow(chunks) => {
                for $chunk in chunks $body
            }
            $crate::grid::Chunks::Wide(chunks) => {
                for $chunk in chunks $body
            }
        }
    };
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
        assert!(fluid.of(0).iter().eq(1..n as u32));
        assert_eq!(fluid.built().wide_share(), 1.0 / n as Real);
        assert_eq!(fluid.pair_count(), n - 1);
    }

    /// Narrow and wide lists read the same indices, whole and in chunks, the kind tested
    /// per chunk or per list.
    #[test]
    fn chunks_cover_the_list_in_order() {
        // Point 0's list fits a narrow one; point 1's spans 2^17: wide.
        let narrow: Vec<u32> = (0..23).collect();
        let wide: Vec<u32> = (0..23).map(|k| if k == 5 { 1 << 17 } else { k }).collect();
        for end in 0..=narrow.len() {
            let lists =
                NeighborLists::from_lists(vec![narrow[..end].to_vec(), wide[..end].to_vec()]);
            let want_wide = if end > 5 { 0.5 } else { 0.0 };
            assert_eq!(lists.wide_share(), want_wide, "end {end}");
            for (i, all) in [&narrow, &wide].into_iter().enumerate() {
                let p = lists.of(i);
                assert_eq!(p.len(), end);
                assert_eq!(p.to_vec(), all[..end], "list {i}, end {end}");
                let want: Vec<Vec<u32>> = all[..end].chunks(4).map(<[u32]>::to_vec).collect();
                let got: Vec<Vec<u32>> = p.chunks::<4>().map(|c| c.to_vec()).collect();
                assert_eq!(got, want, "list {i}, end {end}");
                let mut per_list = Vec::new();
                crate::for_each_chunk!(p.chunks::<4>(), |c| {
                    assert!(c.slots()[c.len()..].iter().all(|&j| j == 0), "padding");
                    per_list.push(c.to_vec());
                });
                assert_eq!(per_list, want, "list {i}, end {end}");
            }
        }
    }

    /// A wide list filters to the neighbours a narrow one does, in the same order.
    #[test]
    fn a_wide_list_filters_as_a_narrow_one() {
        let n = 70_000;
        let mut x = vec![Vec3::splat(0.9); n];
        x[0] = Vec3::ZERO;
        // Point 0 at the origin, its candidates on the x axis; the far index makes it wide.
        let far = n as u32 - 1;
        let candidates = [2, 5, 1, far, 6, 3, 4];
        for (k, &j) in candidates.iter().enumerate() {
            x[j as usize] = Vec3::new(0.1 * (k + 1) as Real, 0.0, 0.0);
        }
        let filtered = |list: Vec<u32>| {
            let mut lists = vec![Vec::new(); n];
            lists[0] = list;
            let mut fluid = Neighbors::verlet(NeighborLists::from_lists(lists), vec![]);
            let empty = vec![Vec::new(); n];
            let mut walls = Neighbors::verlet(NeighborLists::from_lists(empty), vec![]);
            let domain = Domain::new(Vec3::splat(-1.0), Vec3::splat(1.0));
            // Two radius classes (a radius per candidate), then one (four at a time).
            let (two, class) = ([0.45, 0.46], |j: usize| j % 2);
            Neighbors::filter_with_static(&mut fluid, &mut walls, &domain, &x, class, &two, &[]);
            let (kind, classes) = (fluid.built().wide_share() > 0.0, fluid.of(0).to_vec());
            Neighbors::filter_with_static(&mut fluid, &mut walls, &domain, &x, |_| 0, &[0.45], &[]);
            (
                kind,
                classes,
                fluid.of(0).to_vec(),
                fluid.built().of(0).to_vec(),
            )
        };
        let wide = filtered(candidates.to_vec());
        let narrow = filtered(candidates.iter().copied().filter(|&j| j != far).collect());
        assert_eq!(narrow.1, [2, 5, 1]);
        assert!(wide.0 && !narrow.0);
        // In range (0.45): the first four candidates; `far` is the fourth.
        assert_eq!(wide.1, [2, 5, 1, far]);
        assert_eq!(wide.2, [2, 5, 1, far]);
        assert_eq!(wide.3, [2, 5, 1, far, 6, 3, 4]);
        assert_eq!(narrow.2, [2, 5, 1]);
        assert_eq!(narrow.3, [2, 5, 1, 6, 3, 4]);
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
        assert_eq!(fluid.built().of(0).to_vec(), [2, 1, 3, 5, 6, 4]);
        assert_eq!(fluid.pair_count(), 3);
        // 3 moves out of range, 6 and 4 into it.
        (x[3].x, x[6].x, x[4].x) = (0.5, 0.3, 0.2);
        Neighbors::filter_with_static(&mut fluid, &mut walls, &domain, &x, |_| 0, &radius, &[]);
        assert_eq!(fluid.of(0).to_vec(), [2, 1, 6, 4]);
        assert_eq!(fluid.built().of(0).to_vec(), [2, 1, 6, 4, 3, 5]);
        assert!(walls.of(0).is_empty());
    }
}
