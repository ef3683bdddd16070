//! The neighbour sets of one step, as every pass reads them: exact lists, or Verlet lists
//! whose sure front is read in place and whose other candidates are filtered every step.
//!
//! A Verlet list of radius `r + skin` starts with the pairs closer than `r - skin`, which
//! stay neighbours until the next rebuild ([`NeighborLists::build_verlet`]). Copying that
//! front into exact lists every step would hold it twice (most of the pairs, ~75 bytes per
//! particle at 120k); instead a point's neighbours are two slices, the front of its Verlet
//! list and the tested rest ([`Pairs`]), in the order the exact lists had, so every sum over
//! them is the same.

use super::NeighborLists;
use super::cell_lists::{Filter, Image, filter_blocks};
use crate::domain::Domain;
use crate::math::{Real, Vec3};

/// For each point, its neighbours of this step: the lists of the last build (exact), or the
/// sure front of its Verlet list followed by the candidates behind it that passed the last
/// [`Neighbors::filter_with_static`].
#[derive(Clone, Debug, Default)]
pub struct Neighbors {
    /// The lists of the last build: exact, or Verlet lists of a wider radius.
    built: NeighborLists,
    /// Verlet lists: per point, the sure pairs at the front of its `built` list (empty: none).
    sure: Vec<u16>,
    /// Verlet lists: per point, the pairs behind the sure front that passed the last filter.
    rest: NeighborLists,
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
            rest: NeighborLists::default(),
            verlet: true,
        }
    }

    /// The lists of the last build (a superset of the neighbours for Verlet lists).
    pub fn built(&self) -> &NeighborLists {
        &self.built
    }

    /// Neighbours of point `i`.
    #[inline(always)]
    pub fn of(&self, i: usize) -> Pairs<'_> {
        let list = self.built.of(i);
        if !self.verlet {
            return Pairs {
                head: list,
                tail: &[],
            };
        }
        let sure = self.sure.get(i).map_or(0, |&s| s as usize);
        Pairs {
            head: &list[..sure],
            tail: self.rest.of(i),
        }
    }

    /// The untested front of each list and the candidates behind it (exact lists: all, none).
    pub(super) fn split(&self, i: usize) -> (&[u32], &[u32]) {
        let sure = self.sure.get(i).map_or(0, |&s| s as usize);
        self.built.of(i).split_at(sure)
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
            self.sure.iter().map(|&s| s as usize).sum::<usize>() + self.rest.pair_count()
        } else {
            self.built.pair_count()
        }
    }

    /// Bytes held by the lists, the sure counts and the filtered rest.
    pub fn memory_bytes(&self) -> usize {
        self.built.memory_bytes() + self.sure.capacity() * 2 + self.rest.memory_bytes()
    }

    /// Filters Verlet lists (of [`NeighborLists::build_verlet`], or any superset lists of
    /// [`NeighborLists::build_with_static`] at larger radii) to this step's neighbours: keeps,
    /// in their order, the pairs that pass the radius tests of `build_with_static` with radii
    /// `radius` at positions `x`. The sure front of each list is kept without a test (its
    /// points have moved less than half the skin since the build); the rest's buffers are
    /// reused (no allocation after the first call). Exact lists are left as they are.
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
            lists: fluid,
            static_lists: walls,
            x,
            class,
            radius,
            r2: &r2,
            single,
            static_x,
            image: Image::of(domain),
        };
        let parts = if domain.is_periodic() {
            filter_blocks::<true, _>(&filter)
        } else {
            filter_blocks::<false, _>(&filter)
        };
        let (f, s): (Vec<_>, Vec<_>) = parts.into_iter().unzip();
        fluid.rest.assemble_from(n, f);
        walls.rest.assemble_from(n, s);
    }
}

/// The neighbours of one point: two slices read one after the other (the sure front of a
/// Verlet list, then the filtered rest; exact lists have an empty second one).
#[derive(Clone, Copy, Debug)]
pub struct Pairs<'a> {
    head: &'a [u32],
    tail: &'a [u32],
}

impl<'a> Pairs<'a> {
    /// Number of neighbours.
    #[inline]
    pub fn len(&self) -> usize {
        self.head.len() + self.tail.len()
    }

    /// `true` without neighbours.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The neighbours in order.
    #[inline]
    pub fn iter(&self) -> std::iter::Chain<std::slice::Iter<'a, u32>, std::slice::Iter<'a, u32>> {
        self.head.iter().chain(self.tail)
    }

    /// The two slices, in order.
    #[inline]
    pub fn parts(&self) -> [&'a [u32]; 2] {
        [self.head, self.tail]
    }

    /// The neighbours `N` at a time, the last chunk shorter: the chunks of the two slices
    /// concatenated (a chunk may take the end of the first and the start of the second), so a
    /// pair loop over lanes sums in the order it would over one list.
    #[inline]
    pub fn chunks<const N: usize>(self) -> Chunks<'a, N> {
        Chunks {
            head: self.head,
            tail: self.tail,
        }
    }

    /// The neighbours as one vector.
    pub fn to_vec(&self) -> Vec<u32> {
        [self.head, self.tail].concat()
    }
}

impl<'a> IntoIterator for Pairs<'a> {
    type Item = &'a u32;
    type IntoIter = std::iter::Chain<std::slice::Iter<'a, u32>, std::slice::Iter<'a, u32>>;
    #[inline]
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

/// Iterator of [`Pairs::chunks`].
pub struct Chunks<'a, const N: usize> {
    head: &'a [u32],
    tail: &'a [u32],
}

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
        if self.head.is_empty() {
            self.head = std::mem::take(&mut self.tail);
        }
        let mut idx = [0u32; N];
        // The common case, a whole chunk from one slice: a copy of constant length (inline
        // moves; the copy of variable length before compiled to two calls to `memcpy` per
        // chunk).
        if let Some((whole, rest)) = self.head.split_first_chunk::<N>() {
            self.head = rest;
            return Some(Chunk {
                idx: *whole,
                len: N,
            });
        }
        // The end of the first slice, then the start of the second, one index at a time.
        let mut len = 0;
        while len < N {
            let slice = if self.head.is_empty() {
                &mut self.tail
            } else {
                &mut self.head
            };
            let Some((&j, rest)) = slice.split_first() else {
                break;
            };
            idx[len] = j;
            *slice = rest;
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
    fn chunks_cross_the_two_slices_as_one_list() {
        let all: Vec<u32> = (0..23).collect();
        for cut in 0..=all.len() {
            for end in cut..=all.len() {
                let p = Pairs {
                    head: &all[..cut],
                    tail: &all[cut..end],
                };
                let want: Vec<Vec<u32>> = all[..end].chunks(4).map(<[u32]>::to_vec).collect();
                let got: Vec<Vec<u32>> = p.chunks::<4>().map(|c| c.to_vec()).collect();
                assert_eq!(got, want, "cut {cut} end {end}");
                assert_eq!(p.iter().copied().collect::<Vec<_>>(), all[..end]);
                assert_eq!(p.len(), end);
            }
        }
    }
}
