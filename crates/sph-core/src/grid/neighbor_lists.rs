//! Compressed (CSR) neighbour lists, built once per step and shared by every pass.

use super::NeighborGrid;
use super::cell_lists::Sure;
use super::neighbors::wide_index;
use super::{Neighbors, Pairs};
use crate::domain::Domain;
use crate::math::{Real, Vec3};
use rayon::prelude::*;
use std::ops::Range;

/// Queries per parallel block when building lists; the assembly is in block order, so the
/// result does not depend on the thread count.
const BLOCK: usize = 256;

/// For each query point `i`, the target points `j` with `|x_i - x_j| < max(r_i, r_j)`, in the
/// grid's fixed visiting order.
///
/// The lists are held as 16-bit units: a **narrow** list, one whose indices span less than
/// `2^16` (in a Morton-sorted store nearly every fluid list: all but 0.4 % at 118k), starts
/// with its smallest index `b` as two units and holds `j - b` per neighbour, one unit each;
/// a **wide** list holds each `j` as two units, low half first. Pair loops read a narrow
/// chunk as four units widened and offset in lanes, in half the memory of four `u32` (the
/// fluid lists were 135 of 342 bytes per particle at 118k).
#[derive(Clone, Debug, Default)]
pub struct NeighborLists {
    /// Per point, the first unit of its list, with [`WIDE`] set for a wide list; then the
    /// end of the units.
    offsets: Vec<u32>,
    units: Vec<u16>,
    pairs: usize,
}

/// The flag of a wide list in [`NeighborLists`]' offsets.
const WIDE: u32 = 1 << 31;

/// The units of a narrow list's header, its base index.
const HEADER: usize = 2;

/// The base index of a narrow list for `list`, its smallest index, if it spans less than
/// `2^16` (an empty list is narrow, without a header).
#[inline]
fn narrow_base(list: &[u32]) -> Option<u32> {
    let (min, max) = (list.iter()).fold((u32::MAX, 0), |(lo, hi), &j| (lo.min(j), hi.max(j)));
    if list.is_empty() {
        Some(0)
    } else {
        (max - min <= u32::from(u16::MAX)).then_some(min)
    }
}

/// Writes `list` to `units`: narrow from `base` (header first), or wide.
#[inline]
fn encode(list: &[u32], base: Option<u32>, units: &mut [u16]) {
    match base {
        // An empty list has no units.
        _ if list.is_empty() => {}
        Some(base) => {
            let (header, rest) = units.split_at_mut(HEADER);
            header.copy_from_slice(&[base as u16, (base >> 16) as u16]);
            for (u, &j) in rest.iter_mut().zip(list) {
                *u = (j - base) as u16;
            }
        }
        None => {
            for (u, &j) in units.chunks_exact_mut(2).zip(list) {
                u.copy_from_slice(&[j as u16, (j >> 16) as u16]);
            }
        }
    }
}

/// Where the list with offset `o` (which holds the [`WIDE`] flag) and end `end` keeps its
/// entries in `units` (which start at offset `first`), the base of a narrow list, and
/// whether it is wide.
#[inline(always)]
fn layout(units: &[u16], first: u32, o: u32, end: u32) -> (Range<usize>, u32, bool) {
    let (start, end) = (
        ((o & !WIDE) - first) as usize,
        ((end & !WIDE) - first) as usize,
    );
    if o & WIDE != 0 {
        (start..end, 0, true)
    } else if end - start < HEADER {
        (start..end, 0, false)
    } else {
        let base = wide_index(units[start], units[start + 1]);
        (start + HEADER..end, base, false)
    }
}

#[inline(always)]
fn sep<const PERIODIC: bool>(domain: &Domain, xi: Vec3, xj: Vec3) -> Vec3 {
    domain.separation_as::<PERIODIC>(xi, xj)
}

/// A list buffer written without a branch per candidate: every candidate is stored at the end
/// and the length advances only for those that pass, so a pass/fail pattern the branch
/// predictor cannot learn costs nothing.
struct Compact {
    buf: Vec<u32>,
    len: usize,
}

impl Compact {
    fn with_capacity(n: usize) -> Self {
        Self {
            buf: vec![0; n],
            len: 0,
        }
    }

    /// Makes room for `m` more candidates.
    #[inline(always)]
    fn reserve(&mut self, m: usize) {
        if self.buf.len() < self.len + m {
            self.buf.resize((self.len + m).max(2 * self.buf.len()), 0);
        }
    }

    /// Stores `j`; keeps it when `keep`. Room must have been reserved.
    #[inline(always)]
    fn put(&mut self, j: u32, keep: bool) {
        self.buf[self.len] = j;
        self.len += keep as usize;
    }

    fn into_vec(mut self) -> Vec<u32> {
        self.buf.truncate(self.len);
        self.buf
    }
}

/// The `nc x nc` table of squared pair radii `max(r_a, r_b)^2` of the radius classes, computed
/// as `build` does (`r * r`), and whether every class has the same radius.
pub(super) fn pair_radii2(radius: &[Real]) -> (Vec<Real>, bool) {
    let nc = radius.len();
    let mut r2 = vec![0.0; nc * nc];
    for a in 0..nc {
        for b in 0..nc {
            let r = radius[a].max(radius[b]);
            r2[a * nc + b] = r * r;
        }
    }
    (r2, nc == 1 || (1..nc).all(|c| radius[c] == radius[0]))
}

/// Whether a query of class `a < nc` has one pair radius for every candidate in the table
/// `r2` of [`pair_radii2`]: one class, or the class of the largest radius (`max(r_a, r_b) =
/// r_a`). Its candidates then need no limits of their own.
pub(super) fn one_pair_radius(r2: &[Real], nc: usize, a: usize) -> bool {
    a < nc && r2[a * nc..(a + 1) * nc].iter().all(|&r| r == r2[a * nc])
}

/// The lists of consecutive points, mutable ([`NeighborLists::blocks_mut`]).
pub(super) struct ListsMut<'a> {
    /// The lists' offsets into the whole unit array, one more than there are points.
    offsets: &'a [u32],
    /// The units from `offsets[0]` to the last offset.
    units: &'a mut [u16],
}

/// One list, mutable: its units and its kind ([`NeighborLists`]).
pub(super) enum ListMut<'a> {
    /// A narrow list, one unit per neighbour, and the index unit 0 stands for.
    Narrow(&'a mut [[u16; 1]], u32),
    /// A wide list, two units per neighbour.
    Wide(&'a mut [[u16; 2]]),
}

impl ListsMut<'_> {
    /// Number of points.
    pub(super) fn len(&self) -> usize {
        self.offsets.len() - 1
    }

    /// The list of the block's `k`-th point.
    #[inline(always)]
    pub(super) fn of_mut(&mut self, k: usize) -> ListMut<'_> {
        let (o, end) = (self.offsets[k], self.offsets[k + 1]);
        let (range, base, wide) = layout(self.units, self.offsets[0] & !WIDE, o, end);
        let entries = &mut self.units[range];
        if wide {
            ListMut::Wide(entries.as_chunks_mut().0)
        } else {
            ListMut::Narrow(entries.as_chunks_mut().0, base)
        }
    }
}

/// Per-block results: list lengths and concatenated indices.
pub(super) type Block = (Vec<u32>, Vec<u32>);

impl NeighborLists {
    /// Builds lists of `queries` against the points in `grid` (whose positions are `targets`).
    ///
    /// `query_radius(i)` and `target_radius(j)` are search radii, at most the grid's cell edge;
    /// with `exclude_self`, a query never lists its own index (queries and targets are the same
    /// set, and the lists narrow where they fit).
    pub fn build(
        grid: &NeighborGrid,
        queries: &[Vec3],
        query_radius: impl Fn(usize) -> Real + Sync,
        targets: &[Vec3],
        target_radius: impl Fn(usize) -> Real + Sync,
        exclude_self: bool,
    ) -> Self {
        if grid.domain().periodic != [false; 3] {
            Self::build_impl::<true>(
                grid,
                queries,
                query_radius,
                targets,
                target_radius,
                exclude_self,
            )
        } else {
            Self::build_impl::<false>(
                grid,
                queries,
                query_radius,
                targets,
                target_radius,
                exclude_self,
            )
        }
    }

    fn build_impl<const PERIODIC: bool>(
        grid: &NeighborGrid,
        queries: &[Vec3],
        query_radius: impl Fn(usize) -> Real + Sync,
        targets: &[Vec3],
        target_radius: impl Fn(usize) -> Real + Sync,
        exclude_self: bool,
    ) -> Self {
        let domain = *grid.domain();
        let n = queries.len();
        let blocks: Vec<Block> = (0..n.div_ceil(BLOCK))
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
                        if sep::<PERIODIC>(&domain, xi, targets[j as usize]).length_squared()
                            < r * r
                        {
                            idx.push(j);
                        }
                    });
                    counts.push((idx.len() - before) as u32);
                }
                (counts, idx)
            })
            .collect();
        Self::assemble(n, blocks, exclude_self)
    }

    /// The lists of [`NeighborLists::build`] for a point set against itself (`exclude_self`)
    /// and against a second, static point set, from one walk over the stencil cells.
    ///
    /// Point `i` has radius class `class(i)` with radius `radius[class(i)]`; a pair `(i, j)`
    /// of the set is listed when `|x_i - x_j| < max(r_i, r_j)`, a pair `(i, b)` with a static
    /// point when `|x_i - x_b| < r_i` (static points have radius 0). Both grids must have the
    /// same cells ([`NeighborGrid::same_cells`]). The result equals two calls of `build`,
    /// index for index.
    pub fn build_with_static(
        grid: &NeighborGrid,
        x: &[Vec3],
        class: impl Fn(usize) -> usize + Sync,
        radius: &[Real],
        static_grid: &NeighborGrid,
        static_x: &[Vec3],
    ) -> (Self, Self) {
        let (fluid, stat, _) =
            Self::build_with_static_sure(grid, x, class, radius, static_grid, static_x, None);
        (fluid, stat)
    }

    /// Verlet lists for [`Neighbors::filter_with_static`]: the lists of `build_with_static`
    /// at radii `radius + skin` with, for a grid-ordered store (`grid.order_is_identity()`;
    /// else none), the sure pairs at the front of each fluid and static list: the pairs that
    /// pass the radius test at `radius` for as long as no point moves `skin / 2` or more from
    /// `x`, those closer than `max(r_i, r_j) - skin` (static: `r_i - skin`; less a margin of
    /// 1e-9 for round-off), each part in walk order. The filter keeps them without a test.
    /// Without a skin, exact lists ([`Neighbors::exact`]).
    pub fn build_verlet(
        grid: &NeighborGrid,
        x: &[Vec3],
        class: impl Fn(usize) -> usize + Sync,
        radius: &[Real],
        skin: Real,
        static_grid: &NeighborGrid,
        static_x: &[Vec3],
    ) -> (Neighbors, Neighbors) {
        let wide: Vec<Real> = radius.iter().map(|r| r + skin.max(0.0)).collect();
        let sure: Vec<Real> = radius
            .iter()
            .map(|r| ((r - skin) * (1.0 - 1e-9)).max(0.0))
            .collect();
        let (sure_r2, _) = pair_radii2(&sure);
        let wall_r2: Vec<Real> = sure.iter().map(|r| r * r).collect();
        // Without a skin the lists are exact: nothing to filter, no sure pairs to order.
        let sure = (skin > 0.0).then_some(Sure {
            r2: &sure_r2,
            wall_r2: &wall_r2,
        });
        let (fluid, stat, [sf, ss]) =
            Self::build_with_static_sure(grid, x, class, &wide, static_grid, static_x, sure);
        if skin > 0.0 {
            (Neighbors::verlet(fluid, sf), Neighbors::verlet(stat, ss))
        } else {
            (Neighbors::exact(fluid), Neighbors::exact(stat))
        }
    }

    fn build_with_static_sure(
        grid: &NeighborGrid,
        x: &[Vec3],
        class: impl Fn(usize) -> usize + Sync,
        radius: &[Real],
        static_grid: &NeighborGrid,
        static_x: &[Vec3],
        sure: Option<Sure<'_>>,
    ) -> (Self, Self, [Vec<u32>; 2]) {
        assert!(grid.same_cells(static_grid), "grids with different cells");
        if grid.domain().periodic != [false; 3] {
            Self::build_with_static_impl::<true>(
                grid,
                x,
                class,
                radius,
                static_grid,
                static_x,
                sure,
            )
        } else {
            Self::build_with_static_impl::<false>(
                grid,
                x,
                class,
                radius,
                static_grid,
                static_x,
                sure,
            )
        }
    }

    fn build_with_static_impl<const PERIODIC: bool>(
        grid: &NeighborGrid,
        x: &[Vec3],
        class: impl Fn(usize) -> usize + Sync,
        radius: &[Real],
        static_grid: &NeighborGrid,
        static_x: &[Vec3],
        sure: Option<Sure<'_>>,
    ) -> (Self, Self, [Vec<u32>; 2]) {
        let domain = *grid.domain();
        let n = x.len();
        let nc = radius.len();
        let (r2, single) = pair_radii2(radius);
        let identity = grid.order_is_identity();
        let order = grid.order();
        if identity && n > 0 {
            let parts = super::cell_lists::build_blocks::<PERIODIC>(
                grid,
                x,
                class,
                radius,
                &r2,
                static_grid,
                static_x,
                sure,
            );
            let (mut fluid, mut stat) = (Vec::with_capacity(parts.len()), Vec::new());
            let mut counts = [Vec::new(), Vec::new()];
            for (f, st, [sf, ss]) in parts {
                fluid.push(f);
                stat.push(st);
                counts[0].extend(sf);
                counts[1].extend(ss);
            }
            return (
                Self::assemble(n, fluid, true),
                Self::assemble(n, stat, false),
                counts,
            );
        }
        let parts: Vec<(Block, Block)> = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .map(|blk| {
                let range = blk * BLOCK..((blk + 1) * BLOCK).min(n);
                let mut counts = Vec::with_capacity(range.len());
                let mut idx = Compact::with_capacity(range.len() * 36 + 1024);
                let mut scounts = Vec::with_capacity(range.len());
                let mut sidx = Compact::with_capacity(range.len() * 4 + 1024);
                for i in range {
                    let xi = x[i];
                    let ci = class(i);
                    let ri = radius[ci].max(0.0);
                    let rs2 = ri * ri;
                    let row = &r2[ci * nc..(ci + 1) * nc];
                    let (before, sbefore) = (idx.len, sidx.len);
                    let st = grid.stencil(xi);
                    for &c in st.cells() {
                        let span = grid.cell_span(c);
                        idx.reserve(span.len());
                        if identity {
                            // Points stored in grid order: a cell is a contiguous index range.
                            for (j, &xj) in x[span.clone()].iter().enumerate() {
                                let j = j + span.start;
                                let d2 = sep::<PERIODIC>(&domain, xi, xj).length_squared();
                                let lim = if single { row[0] } else { row[class(j)] };
                                idx.put(j as u32, (d2 < lim) & (j != i));
                            }
                        } else {
                            for &j in &order[span] {
                                let d2 =
                                    sep::<PERIODIC>(&domain, xi, x[j as usize]).length_squared();
                                let lim = if single {
                                    row[0]
                                } else {
                                    row[class(j as usize)]
                                };
                                idx.put(j, (d2 < lim) & (j as usize != i));
                            }
                        }
                        let pts = static_grid.cell_points(c);
                        sidx.reserve(pts.len());
                        for &b in pts {
                            let d2 =
                                sep::<PERIODIC>(&domain, xi, static_x[b as usize]).length_squared();
                            sidx.put(b, d2 < rs2);
                        }
                    }
                    counts.push((idx.len - before) as u32);
                    scounts.push((sidx.len - sbefore) as u32);
                }
                ((counts, idx.into_vec()), (scounts, sidx.into_vec()))
            })
            .collect();
        let (fluid, stat): (Vec<Block>, Vec<Block>) = parts.into_iter().unzip();
        // No sure pairs here: the filter tests every pair.
        (
            Self::assemble(n, fluid, true),
            Self::assemble(n, stat, false),
            Default::default(),
        )
    }

    /// The reverse lists: for each of `n_targets` targets `b`, the queries `i` whose list holds
    /// `b`, in ascending query index (a counting sort: one serial pass, so the order does not
    /// depend on the thread count). From lists of a symmetric radius test, as
    /// `build_with_static`'s static lists, these are the sets [`NeighborLists::build`] with
    /// queries `targets` would list, in another order. (Sorting each list into that build's
    /// cell-visiting order took as long as the cell walk of the rebuild; nothing needs it.)
    pub fn transpose(&self, n_targets: usize) -> Self {
        let mut offsets = vec![0u32; n_targets + 1];
        for i in 0..self.len() {
            self.of(i).iter().for_each(|b| offsets[b as usize + 1] += 1);
        }
        let counts = offsets[1..].to_vec();
        for b in 0..n_targets {
            offsets[b + 1] += offsets[b];
        }
        let mut indices = vec![0u32; self.pairs];
        for i in 0..self.len() {
            self.of(i).iter().for_each(|b| {
                let c = &mut offsets[b as usize];
                indices[*c as usize] = i as u32;
                *c += 1;
            });
        }
        Self::assemble(n_targets, vec![(counts, indices)], false)
    }

    /// Concatenates per-block results in block order (thread-count independent). Lists of a
    /// point set against itself (`same_set`) are narrow where they fit; lists against another
    /// set are wide, so that a pair loop over them never switches kind (a narrow fit there
    /// is chance: the kinds came out mixed, and the per-list test mispredicted).
    pub(super) fn assemble(n: usize, blocks: Vec<Block>, same_set: bool) -> Self {
        // Each list's base (narrow) or none (wide), per block in parallel.
        let bases: Vec<Vec<Option<u32>>> = blocks
            .par_iter()
            .map(|(counts, idx)| {
                let mut rest = &idx[..];
                let mut bases = Vec::with_capacity(counts.len());
                for &c in counts {
                    let (list, tail) = rest.split_at(c as usize);
                    rest = tail;
                    bases.push(narrow_base(list).filter(|_| same_set));
                }
                bases
            })
            .collect();
        let size = |c: u32, base: Option<u32>| match base {
            _ if c == 0 => 0,
            Some(_) => HEADER + c as usize,
            None => 2 * c as usize,
        };
        let mut offsets = Vec::with_capacity(n + 1);
        let mut o = 0usize;
        let mut block_units = Vec::with_capacity(blocks.len());
        for ((counts, _), bases) in blocks.iter().zip(&bases) {
            let start = o;
            for (&c, &base) in counts.iter().zip(bases) {
                offsets.push(o as u32 | if base.is_some() { 0 } else { WIDE });
                o += size(c, base);
                assert!(
                    o < WIDE as usize,
                    "neighbour lists of more than 2^31 units are not supported"
                );
            }
            block_units.push(o - start);
        }
        assert_eq!(
            offsets.len(),
            n,
            "blocks of {} lists for {n} points",
            offsets.len()
        );
        offsets.push(o as u32);
        let mut units = Vec::new();
        // A little headroom, not `Vec`'s doubling: the pair count drifts up by a few pairs
        // from step to step, and doubling would hold twice the lists.
        units.reserve_exact(o + o / 64);
        units.resize(o, 0);
        let mut rest: &mut [u16] = &mut units;
        let mut dst = Vec::with_capacity(blocks.len());
        for &len in &block_units {
            let (d, tail) = std::mem::take(&mut rest).split_at_mut(len);
            dst.push(d);
            rest = tail;
        }
        dst.into_par_iter()
            .zip(blocks.par_iter().zip(&bases))
            .for_each(|(mut d, ((counts, idx), bases))| {
                let mut rest = &idx[..];
                for (&c, &base) in counts.iter().zip(bases) {
                    let (list, tail) = rest.split_at(c as usize);
                    rest = tail;
                    let (out, dtail) = std::mem::take(&mut d).split_at_mut(size(c, base));
                    d = dtail;
                    encode(list, base, out);
                }
            });
        let pairs = blocks.iter().map(|(_, idx)| idx.len()).sum();
        Self {
            offsets,
            units,
            pairs,
        }
    }

    /// The lists `lists`, in order (tests).
    #[cfg(test)]
    pub(super) fn from_lists(lists: Vec<Vec<u32>>) -> Self {
        let counts = lists.iter().map(|l| l.len() as u32).collect();
        Self::assemble(lists.len(), vec![(counts, lists.concat())], true)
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
    #[inline(always)]
    pub fn of(&self, i: usize) -> Pairs<'_> {
        let (o, end) = (self.offsets[i], self.offsets[i + 1]);
        let (range, base, wide) = layout(&self.units, 0, o, end);
        Pairs::new(&self.units[range], base, wide)
    }

    /// The share of the lists that are wide ([`NeighborLists`]), in `[0, 1]`.
    pub fn wide_share(&self) -> Real {
        let wide = self.offsets[..self.len()]
            .iter()
            .filter(|&&o| o & WIDE != 0)
            .count();
        wide as Real / self.len().max(1) as Real
    }

    /// The lists of the points `k * block..(k + 1) * block` for every block `k`, each block
    /// as one mutable view of its units (blocks can be rewritten in parallel).
    pub(super) fn blocks_mut(&mut self, block: usize) -> Vec<ListsMut<'_>> {
        let n = self.len();
        let mut views = Vec::with_capacity(n.div_ceil(block));
        let mut rest: &mut [u16] = &mut self.units;
        for first in (0..n).step_by(block.max(1)) {
            let offsets = &self.offsets[first..=(first + block).min(n)];
            let len = ((offsets[offsets.len() - 1] & !WIDE) - (offsets[0] & !WIDE)) as usize;
            let (units, tail) = std::mem::take(&mut rest).split_at_mut(len);
            rest = tail;
            views.push(ListsMut { offsets, units });
        }
        views
    }

    /// Total number of stored pairs.
    pub fn pair_count(&self) -> usize {
        self.pairs
    }

    /// Bytes held by the lists.
    pub fn memory_bytes(&self) -> usize {
        self.offsets.capacity() * 4 + self.units.capacity() * 2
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
            let mut got: Vec<u32> = sorted.of(k).iter().map(|j| order[j as usize]).collect();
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

    /// `build_with_static` gives exactly the lists (contents and order) of separate `build`
    /// calls, and `transpose` the sets of the wall-side `build` in ascending index, with two radius classes, periodic or not, on a grid of cells
    /// `cell` wide for radii up to the larger radius; with `sorted`, the points are first put
    /// in grid order, so `build_with_static` takes the cell-by-cell walk of `cell_lists`.
    fn check_fused(domain: Domain, seed: u64, cell: Real, sorted: bool) {
        let mut rng = Rng(seed);
        let mut x: Vec<Vec3> = (0..900).map(|_| rng.vec(domain.min, domain.max)).collect();
        let s: Vec<Vec3> = (0..700).map(|_| rng.vec(domain.min, domain.max)).collect();
        let radius = [0.08, 0.08 / 3f64.cbrt()];
        let mut cls: Vec<usize> = (0..x.len()).map(|i| usize::from(i % 3 == 1)).collect();
        let mut grid = NeighborGrid::with_radius(domain, cell, 0.08).unwrap();
        grid.update(&x);
        if sorted {
            let order = grid.order().to_vec();
            x = order.iter().map(|&i| x[i as usize]).collect();
            cls = order.iter().map(|&i| cls[i as usize]).collect();
            grid.update(&x);
            assert!(grid.order_is_identity());
        }
        let class = |i: usize| cls[i];
        let mut sgrid = grid.clone();
        sgrid.update(&s);
        let (f, b) = NeighborLists::build_with_static(&grid, &x, class, &radius, &sgrid, &s);
        let rf = |i: usize| radius[class(i)];
        let f0 = NeighborLists::build(&grid, &x, rf, &x, rf, true);
        let b0 = NeighborLists::build(&sgrid, &x, rf, &s, |_| 0.0, false);
        let w0 = NeighborLists::build(&grid, &s, |_| 0.0, &x, rf, false);
        let w = b.transpose(s.len());
        for (what, got, want) in [("fluid", &f, &f0), ("static", &b, &b0)] {
            assert_eq!(got.len(), want.len());
            for i in 0..got.len() {
                assert_eq!(
                    got.of(i).to_vec(),
                    want.of(i).to_vec(),
                    "{what} list {i}, cell {cell}, sorted {sorted}"
                );
            }
        }
        // The transpose: the same sets, in ascending query index.
        assert_eq!(w.len(), w0.len());
        for b in 0..w.len() {
            let mut want = w0.of(b).to_vec();
            want.sort();
            assert_eq!(
                w.of(b).to_vec(),
                want,
                "wall list {b}, cell {cell}, sorted {sorted}"
            );
        }
        assert!(w.pair_count() > 1000);
        // And the sets are the brute-force ones.
        let r: Vec<Real> = (0..x.len()).map(rf).collect();
        let oracle = brute(&domain, &x, &r);
        for (i, want) in oracle.iter().enumerate() {
            let mut got = f.of(i).to_vec();
            got.sort();
            assert_eq!(&got, want, "point {i}");
        }
    }

    /// Lists built with a skin, after the points moved by less than half of it, filter to the
    /// exact neighbour sets, on an open and on a periodic domain.
    #[test]
    fn skin_lists_filter_to_exact_sets() {
        let open = Domain::new(Vec3::ZERO, Vec3::new(0.6, 0.5, 0.3));
        check_filter(open);
        check_filter(open.with_periodic([true, false, true]));
    }

    fn check_filter(d: Domain) {
        let mut rng = Rng(11);
        let x0: Vec<Vec3> = (0..900).map(|_| rng.vec(d.min, d.max)).collect();
        let s: Vec<Vec3> = (0..700).map(|_| rng.vec(d.min, d.max)).collect();
        let (radius, skin) = ([0.08, 0.08 / 3f64.cbrt()], 0.02);
        let class = |i: usize| usize::from(i % 3 == 1);
        let wide = radius.map(|r| r + skin);
        let mut grid = NeighborGrid::new(d, 0.08 + skin).unwrap();
        grid.update(&x0);
        let mut sgrid = grid.clone();
        sgrid.update(&s);
        let (v, vs) = NeighborLists::build_with_static(&grid, &x0, class, &wide, &sgrid, &s);
        // Superset lists without sure fronts: every pair tested.
        let (mut f, mut b) = (Neighbors::verlet(v, vec![]), Neighbors::verlet(vs, vec![]));
        // The same points in grid order: the cell walk's Verlet lists, sure pairs first.
        let order: Vec<usize> = grid.order().iter().map(|&i| i as usize).collect();
        let xs: Vec<Vec3> = order.iter().map(|&i| x0[i]).collect();
        let cs = |k: usize| class(order[k]);
        let mut gs = grid.clone();
        gs.update(&xs);
        let (mut fo, mut bo) = NeighborLists::build_verlet(&gs, &xs, cs, &radius, skin, &sgrid, &s);
        let sure = |l: &Neighbors| (0..l.len()).map(|i| l.split(i).0.len()).sum::<usize>();
        assert!(sure(&fo) > 1000 && sure(&bo) > 1000);
        let x: Vec<Vec3> = x0
            .iter()
            .map(|&p| d.wrap(p + rng.vec(Vec3::splat(-1.0), Vec3::ONE).normalize() * 0.0099))
            .map(|p| p.clamp(d.min, d.max))
            .collect();
        Neighbors::filter_with_static(&mut f, &mut b, &d, &x, class, &radius, &s);
        // Sure pairs kept untested: the same sets.
        let xm: Vec<Vec3> = order.iter().map(|&i| x[i]).collect();
        Neighbors::filter_with_static(&mut fo, &mut bo, &d, &xm, cs, &radius, &s);
        let rf = |i: usize| radius[class(i)];
        let mut g2 = NeighborGrid::new(d, 0.08).unwrap();
        g2.update(&x);
        let mut sg2 = g2.clone();
        sg2.update(&s);
        let f0 = NeighborLists::build(&g2, &x, rf, &x, rf, true);
        let b0 = NeighborLists::build(&sg2, &x, rf, &s, |_| 0.0, false);
        let sorted = |l: &[u32], map: &dyn Fn(u32) -> u32| {
            let mut v: Vec<u32> = l.iter().map(|&j| map(j)).collect();
            v.sort();
            v
        };
        let same = |j: u32| j;
        let back = |j: u32| order[j as usize] as u32;
        for i in 0..x.len() {
            assert_eq!(
                sorted(&f.of(i).to_vec(), &same),
                sorted(&f0.of(i).to_vec(), &same),
                "fluid list {i}"
            );
            assert_eq!(
                sorted(&b.of(i).to_vec(), &same),
                sorted(&b0.of(i).to_vec(), &same),
                "static list {i}"
            );
        }
        for (k, &i) in order.iter().enumerate() {
            let want = sorted(&f0.of(i).to_vec(), &same);
            assert_eq!(
                sorted(&fo.of(k).to_vec(), &back),
                want,
                "sure-first fluid list {i}"
            );
            let want = sorted(&b0.of(i).to_vec(), &same);
            assert_eq!(
                sorted(&bo.of(k).to_vec(), &same),
                want,
                "sure-first static list {i}"
            );
        }
    }

    #[test]
    fn fused_and_transposed_lists_equal_separate_builds() {
        let open = Domain::new(Vec3::ZERO, Vec3::new(0.6, 0.5, 0.3));
        let slab =
            Domain::new(Vec3::ZERO, Vec3::new(0.6, 0.17, 0.3)).with_periodic([true, true, false]);
        for sorted in [false, true] {
            check_fused(open, 3, 0.08, sorted);
            check_fused(slab, 4, 0.08, sorted);
            // Cells of the small radius, a 5x5x5 stencil (two-scale grids of `Simulation`).
            let small = 0.08 / 3f64.cbrt();
            check_fused(open, 5, small, sorted);
            check_fused(slab, 6, small, sorted);
            check_fused(slab, 7, 0.04, sorted);
        }
    }

    /// A grid with cells of half the radius reaches two cells along each axis.
    #[test]
    fn reach_of_fine_grids() {
        let d = Domain::new(Vec3::ZERO, Vec3::ONE);
        assert_eq!(NeighborGrid::new(d, 0.1).unwrap().reach(), 1);
        assert_eq!(NeighborGrid::with_radius(d, 0.05, 0.1).unwrap().reach(), 2);
        assert_eq!(NeighborGrid::with_radius(d, 0.07, 0.1).unwrap().reach(), 2);
        // Beyond the largest reach the cells grow to radius / MAX_REACH.
        let g = NeighborGrid::with_radius(d, 0.01, 0.1).unwrap();
        assert_eq!(g.reach(), super::super::MAX_REACH);
        assert!(g.min_cell_edge() >= 0.05 - 1e-12);
    }
}
