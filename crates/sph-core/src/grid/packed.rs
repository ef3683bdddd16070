//! Neighbour lists in two bytes per pair: each list as `u16` offsets from its smallest index.
//!
//! In a grid-ordered store (cells in Morton order) the neighbours of a point have indices
//! close together, so a list fits offsets from its smallest index (its base) unless it spans
//! 65,536 indices or more. Such a wide list keeps full indices, each split into two `u16`
//! halves. Measured on the dam break after three steps: 0.4 % of the lists are wide at 118k
//! points, 14.6 % at 954k. The Verlet candidate lists, the largest array of a step, take
//! 8 + 2 k bytes per point instead of 4 + 4 k (`k` candidates, about 31).

use super::NeighborLists;
use rayon::prelude::*;

/// The base of a wide list: its slots hold full indices, two halves each.
const WIDE: u32 = u32::MAX;

/// Lists of [`NeighborLists`] packed in `u16` slots (module docs); same lists, same order.
#[derive(Clone, Debug, Default)]
pub struct PackedLists {
    /// Slot range of list `i`: `offsets[i]..offsets[i + 1]`.
    offsets: Vec<u32>,
    /// Smallest index of each list (0 for an empty one), or [`WIDE`].
    base: Vec<u32>,
    slots: Vec<u16>,
}

/// Lists packed per block of this many, in parallel.
const BLOCK: usize = 4096;

impl PackedLists {
    /// Packs `lists`.
    pub fn pack(lists: &NeighborLists) -> Self {
        let n = lists.len();
        let blocks: Vec<(Vec<u32>, Vec<u32>, Vec<u16>)> = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .map(|b| {
                let range = b * BLOCK..((b + 1) * BLOCK).min(n);
                let (mut counts, mut base) = (Vec::with_capacity(range.len()), Vec::new());
                base.reserve(range.len());
                let mut slots = Vec::with_capacity(lists.of(range.start).len() * range.len());
                for i in range {
                    let list = lists.of(i);
                    let lo = list.iter().copied().min().unwrap_or(0);
                    let hi = list.iter().copied().max().unwrap_or(0);
                    let before = slots.len();
                    if hi - lo <= u32::from(u16::MAX) {
                        base.push(lo);
                        slots.extend(list.iter().map(|&j| (j - lo) as u16));
                    } else {
                        base.push(WIDE);
                        slots.extend(list.iter().flat_map(|&j| [j as u16, (j >> 16) as u16]));
                    }
                    counts.push((slots.len() - before) as u32);
                }
                (counts, base, slots)
            })
            .collect();
        let mut offsets = Vec::new();
        super::neighbor_lists::push_offsets(n, blocks.iter().flat_map(|b| &b.0), &mut offsets);
        let base = blocks.iter().flat_map(|b| b.1.iter().copied()).collect();
        let mut slots = Vec::new();
        super::neighbor_lists::concat_blocks(blocks.iter().map(|b| &b.2[..]), &mut slots);
        Self {
            offsets,
            base,
            slots,
        }
    }

    /// Number of lists.
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// `true` without lists.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// List `i`.
    #[inline(always)]
    pub fn of(&self, i: usize) -> Run<'_> {
        let slots = &self.slots[self.offsets[i] as usize..self.offsets[i + 1] as usize];
        match self.base[i] {
            WIDE => Run::Halves(slots),
            base => Run::Offsets { base, slots },
        }
    }

    /// Total number of pairs.
    pub fn pair_count(&self) -> usize {
        (0..self.len()).map(|i| self.of(i).len()).sum()
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        (self.offsets.capacity() + self.base.capacity()) * 4 + self.slots.capacity() * 2
    }
}

/// A run of neighbour indices as stored: full `u32` indices ([`NeighborLists`]), or packed
/// ([`PackedLists`]). Read front to back.
#[derive(Clone, Copy, Debug)]
pub enum Run<'a> {
    /// Full indices.
    Plain(&'a [u32]),
    /// Index `base + slot`.
    Offsets {
        /// Smallest index of the list.
        base: u32,
        /// Offsets from `base`.
        slots: &'a [u16],
    },
    /// Full indices, the low half first.
    Halves(&'a [u16]),
}

impl Default for Run<'_> {
    fn default() -> Self {
        Run::Plain(&[])
    }
}

impl<'a> Run<'a> {
    /// Number of indices.
    #[inline(always)]
    pub fn len(&self) -> usize {
        match self {
            Run::Plain(s) => s.len(),
            Run::Offsets { slots, .. } => slots.len(),
            Run::Halves(h) => h.len() / 2,
        }
    }

    /// `true` without indices.
    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The first `k` indices and the rest (`k <= len`).
    #[inline(always)]
    pub fn split_at(self, k: usize) -> (Self, Self) {
        match self {
            Run::Plain(s) => {
                let (a, b) = s.split_at(k);
                (Run::Plain(a), Run::Plain(b))
            }
            Run::Offsets { base, slots } => {
                let (a, b) = slots.split_at(k);
                (
                    Run::Offsets { base, slots: a },
                    Run::Offsets { base, slots: b },
                )
            }
            Run::Halves(h) => {
                let (a, b) = h.split_at(2 * k);
                (Run::Halves(a), Run::Halves(b))
            }
        }
    }

    /// Takes the first `N` indices, if there are `N`.
    #[inline(always)]
    pub fn take_chunk<const N: usize>(&mut self) -> Option<[u32; N]> {
        // The fluid lists' case first: one compare and branch.
        if let Run::Offsets { base, slots } = self {
            let (whole, rest) = slots.split_first_chunk::<N>()?;
            *slots = rest;
            return Some(whole.map(|o| *base + u32::from(o)));
        }
        match self {
            Run::Plain(s) => {
                let (whole, rest) = s.split_first_chunk::<N>()?;
                *s = rest;
                Some(*whole)
            }
            Run::Offsets { base, slots } => {
                let (whole, rest) = slots.split_first_chunk::<N>()?;
                *slots = rest;
                Some(whole.map(|o| *base + u32::from(o)))
            }
            Run::Halves(h) => {
                if h.len() < 2 * N {
                    return None;
                }
                let (whole, rest) = h.split_at(2 * N);
                *h = rest;
                Some(std::array::from_fn(|l| {
                    join(whole[2 * l], whole[2 * l + 1])
                }))
            }
        }
    }

    /// Takes the first index.
    #[inline(always)]
    pub fn pop(&mut self) -> Option<u32> {
        match self {
            Run::Plain(s) => {
                let (&j, rest) = s.split_first()?;
                *s = rest;
                Some(j)
            }
            Run::Offsets { base, slots } => {
                let (&o, rest) = slots.split_first()?;
                *slots = rest;
                Some(*base + u32::from(o))
            }
            Run::Halves(h) => {
                let (&[lo, hi], rest) = h.split_first_chunk::<2>()?;
                *h = rest;
                Some(join(lo, hi))
            }
        }
    }

    /// Calls `f` on each index in order: one match, then a loop over the slice.
    #[inline(always)]
    pub fn for_each(self, mut f: impl FnMut(u32)) {
        match self {
            Run::Plain(s) => s.iter().for_each(|&j| f(j)),
            Run::Offsets { base, slots } => slots.iter().for_each(|&o| f(base + u32::from(o))),
            Run::Halves(h) => h.chunks_exact(2).for_each(|p| f(join(p[0], p[1]))),
        }
    }
}

impl Iterator for Run<'_> {
    type Item = u32;
    #[inline(always)]
    fn next(&mut self) -> Option<u32> {
        self.pop()
    }
    #[inline(always)]
    fn size_hint(&self) -> (usize, Option<usize>) {
        (self.len(), Some(self.len()))
    }
}

impl ExactSizeIterator for Run<'_> {}

/// The index of two halves.
#[inline(always)]
fn join(lo: u16, hi: u16) -> u32 {
    u32::from(lo) | (u32::from(hi) << 16)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lists whose spans cross the packable limit, empty ones included.
    fn lists() -> NeighborLists {
        let spans: [&[u32]; 6] = [
            &[5, 3, 9],
            &[],
            &[70_000, 4, 65_539],
            &[65_535, 0],
            &[100_000, 100_001, 99_999, 100_002, 100_010, 100_003],
            &[u32::MAX - 1, 1],
        ];
        NeighborLists::from_lists(spans.iter().map(|s| s.to_vec()).collect())
    }

    #[test]
    fn packed_lists_read_back_the_same_indices_in_order() {
        let plain = lists();
        let packed = PackedLists::pack(&plain);
        assert_eq!(packed.len(), plain.len());
        assert_eq!(packed.pair_count(), plain.pair_count());
        for i in 0..plain.len() {
            let want = plain.of(i);
            assert_eq!(packed.of(i).collect::<Vec<_>>(), want, "list {i}");
            let mut each = Vec::new();
            packed.of(i).for_each(|j| each.push(j));
            assert_eq!(each, want, "list {i}, for_each");
            for k in 0..=want.len() {
                let (a, b) = packed.of(i).split_at(k);
                assert_eq!(a.collect::<Vec<_>>(), want[..k], "list {i}, front {k}");
                assert_eq!(b.collect::<Vec<_>>(), want[k..], "list {i}, back {k}");
            }
            let mut run = packed.of(i);
            let mut chunked = Vec::new();
            while let Some(c) = run.take_chunk::<2>() {
                chunked.extend(c);
            }
            chunked.extend(run);
            assert_eq!(chunked, want, "list {i}, chunks");
        }
        // Lists 2 and 5 span more than a u16: full indices; the others two bytes a pair.
        let wide: Vec<_> = (0..plain.len())
            .filter(|&i| matches!(packed.of(i), Run::Halves(_)))
            .collect();
        assert_eq!(wide, [2, 5]);
    }
}
