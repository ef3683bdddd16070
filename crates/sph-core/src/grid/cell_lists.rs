//! The walk of [`NeighborLists::build_with_static`](super::NeighborLists::build_with_static)
//! one grid cell at a time, for points stored in grid order.
//!
//! The points of a cell share their stencil, so its candidates are gathered once, in visiting
//! order, into structure-of-arrays buffers, and every point of the cell tests them [`LANES`] at
//! a time: the distance test of a run is branch-free, on four lanes ([`Simd`]), it yields a bit
//! mask per run, and a branch-free left-pack ([`Simd::compress`]) writes the passing
//! candidates out in order (a loop over the set bits mispredicted its exit once per run: the
//! walk took 1.3-1.4 x as long, measured with `lists_micro`). The radius
//! test, its floating-point operations and the visiting order are those of the per-point walk:
//! the lists are the same, index for index. Each block runs through [`vectorised`] (AVX-512 or
//! AVX2 where the CPU has them).

use super::NeighborGrid;
use super::NeighborLists;
use super::neighbor_lists::{Block, ListMut, ListsMut, one_pair_radius};
use super::neighbors::{Entry, sure_front};
use crate::domain::Domain;
use crate::math::{Real, Vec3};
use crate::simd::{Lanes4, Simd, Vectorised, vectorised};
use rayon::prelude::*;
use std::ops::Range;

/// Candidates tested together: a run, one bit each in a `u8` mask.
const LANES: usize = 8;

/// Points per parallel block, in whole cells; blocks are assembled in order, so the lists do
/// not depend on the thread count.
const BLOCK: usize = 512;

/// The minimum image of [`Domain::separation`], per axis: `half` is `L / 2` along a periodic
/// axis and infinite along the others.
#[derive(Clone, Copy)]
pub(super) struct Image {
    half: [Real; 3],
    len: [Real; 3],
}

impl Image {
    pub(super) fn of(domain: &Domain) -> Self {
        let l = domain.size();
        Self {
            half: [0, 1, 2].map(|k| {
                if domain.periodic[k] {
                    0.5 * l[k]
                } else {
                    Real::INFINITY
                }
            }),
            len: l.to_array(),
        }
    }

    /// `|x_i - x_j|^2` as [`Domain::separation`] and `Vec3::length_squared` compute it.
    #[inline(always)]
    pub(super) fn d2<const PERIODIC: bool>(&self, xi: Vec3, xj: Vec3) -> Real {
        let dx = self.wrap::<PERIODIC>(0, xi.x - xj.x);
        let dy = self.wrap::<PERIODIC>(1, xi.y - xj.y);
        let dz = self.wrap::<PERIODIC>(2, xi.z - xj.z);
        dx * dx + dy * dy + dz * dz
    }

    /// Component `k` of the separation, from `d = xi - xj` as [`Domain::separation`] does it.
    #[inline(always)]
    fn wrap<const PERIODIC: bool>(&self, k: usize, d: Real) -> Real {
        if !PERIODIC {
            d
        } else if d >= self.half[k] {
            d - self.len[k]
        } else if d <= -self.half[k] {
            d + self.len[k]
        } else {
            d
        }
    }

    /// [`Image::wrap`] on four lanes (the same operations; `d` is never NaN).
    #[inline(always)]
    fn wrap_lanes<S: Simd, const PERIODIC: bool>(&self, s: S, k: usize, d: S::V) -> S::V {
        if !PERIODIC {
            return d;
        }
        let (half, len) = (s.splat(self.half[k]), s.splat(self.len[k]));
        let below = S::V::lt_select(d, half, d, d - len);
        S::V::lt_select(-half, d, below, d + len)
    }
}

/// The candidates of one stencil in visiting order, padded to a multiple of [`LANES`] with
/// points at infinity (which pass no radius test).
///
/// The buffers only grow: `len` counts the candidates, and a gather writes each cell's points
/// into room made once per cell, one loop for all columns. (Filled a `Vec::extend` per
/// column and cell, a two-class stencil of 125 cells of ~3.5 points cost ~1.5 us per Large
/// query, five times its distance tests: session 22.)
#[derive(Default)]
struct Candidates {
    x: Vec<Real>,
    y: Vec<Real>,
    z: Vec<Real>,
    index: Vec<u32>,
    /// Squared pair radius `max(r_i, r_j)^2` of each candidate for the query class the
    /// buffer serves (filled for two-class lists only).
    r2: Vec<Real>,
    /// The same for the sure radius ([`Sure`]), when there is one.
    sr2: Vec<Real>,
    len: usize,
}

impl Candidates {
    #[inline(always)]
    fn clear(&mut self) {
        self.len = 0;
    }

    #[inline(always)]
    fn len(&self) -> usize {
        self.len
    }

    /// Room for `n` more candidates and the padding behind them.
    #[inline(always)]
    fn room(&mut self, n: usize) {
        let want = self.len + n + LANES;
        if self.index.len() < want {
            let want = want.max(2 * self.index.len());
            self.x.resize(want, 0.0);
            self.y.resize(want, 0.0);
            self.z.resize(want, 0.0);
            self.index.resize(want, 0);
            self.r2.resize(want, 0.0);
            self.sr2.resize(want, 0.0);
        }
    }

    /// Appends the points `span` of `x` (a cell of a grid-ordered store).
    #[inline(always)]
    fn push_span(&mut self, x: &[Vec3], span: Range<usize>) {
        self.room(span.len());
        let (k, n) = (self.len, span.len());
        let (xs, ys, zs) = (
            &mut self.x[k..k + n],
            &mut self.y[k..k + n],
            &mut self.z[k..k + n],
        );
        for (m, p) in x[span.clone()].iter().enumerate() {
            (xs[m], ys[m], zs[m]) = (p.x, p.y, p.z);
        }
        for (i, j) in self.index[k..k + n].iter_mut().zip(span) {
            *i = j as u32;
        }
        self.len += n;
    }

    /// Appends the points `span` of `x` (a cell of a grid-ordered store) for which
    /// `keep(j)`, in order.
    #[inline(always)]
    fn push_span_if(&mut self, x: &[Vec3], span: Range<usize>, keep: impl Fn(usize) -> bool) {
        self.room(span.len());
        for j in span {
            let (k, p) = (self.len, x[j]);
            (self.x[k], self.y[k], self.z[k], self.index[k]) = (p.x, p.y, p.z, j as u32);
            self.len += usize::from(keep(j));
        }
    }

    /// Appends the points `points` of `x`.
    #[inline(always)]
    fn push_points(&mut self, x: &[Vec3], points: &[u32]) {
        self.room(points.len());
        let k = self.len;
        let n = points.len();
        let (xs, ys, zs) = (
            &mut self.x[k..k + n],
            &mut self.y[k..k + n],
            &mut self.z[k..k + n],
        );
        for (m, &j) in points.iter().enumerate() {
            let p = x[j as usize];
            (xs[m], ys[m], zs[m]) = (p.x, p.y, p.z);
        }
        self.index[k..k + n].copy_from_slice(points);
        self.len += n;
    }

    /// Writes the squared pair radii `row[class(j)]` (and `sure_row[class(j)]`) of the
    /// candidates from position `from` on.
    #[inline(always)]
    fn limits(
        &mut self,
        from: usize,
        class: impl Fn(usize) -> usize,
        row: &[Real],
        sure_row: Option<&[Real]>,
    ) {
        let n = self.len;
        for k in from..n {
            let c = class(self.index[k] as usize);
            self.r2[k] = row[c];
            if let Some(sr) = sure_row {
                self.sr2[k] = sr[c];
            }
        }
    }

    #[inline(always)]
    fn pad(&mut self) {
        let n = self.len.next_multiple_of(LANES);
        for k in self.len..n {
            (self.x[k], self.y[k], self.z[k]) = (Real::INFINITY, Real::INFINITY, Real::INFINITY);
            (self.index[k], self.r2[k], self.sr2[k]) = (u32::MAX, 0.0, 0.0);
        }
        self.len = n;
    }

    /// Appends to `out` the candidates `j` with `|x_i - x_j|^2 < lim(k)` (`k` the position of
    /// `j` in the buffers; `lim(k)` the limits of `k..k + 4`), except the one at position
    /// `skip`, in buffer order; with `SURE`, those also within `slim(k)` (`slim <= lim`)
    /// first, each part in buffer order. Returns the number of the first part (0 without
    /// `SURE`).
    ///
    /// The distance test runs on four lanes and yields a bit mask per run of [`LANES`]
    /// candidates ([`Runs`]); each part is then written a run at a time by
    /// [`Simd::compress`], branch-free (a rejected candidate is overwritten by the next
    /// run's), from the runs that keep some, listed branch-free. Before session 17 the test
    /// wrote a byte flag per candidate and the compaction spread each run's flags by a
    /// multiply and eight scalar stores, skipping the runs that kept none by a branch: 47 %
    /// of the build's samples, against the test's 26 %.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn select<S: Simd, const PERIODIC: bool, const SURE: bool>(
        &self,
        s: S,
        xi: Vec3,
        image: &Image,
        lim: impl Fn(usize) -> S::V,
        slim: impl Fn(usize) -> S::V,
        skip: usize,
        Runs { masks, some }: &mut Runs,
        out: &mut Written,
    ) -> usize {
        let o = [xi.x, xi.y, xi.z].map(|c| s.splat(c));
        let runs = self.len() / LANES;
        // Sized first: a push could call the allocator, around which the loop's vectors
        // would be spilled.
        masks.clear();
        masks.resize(runs, [0; 2]);
        let n = runs * LANES;
        let (x, y, z) = (&self.x[..n], &self.y[..n], &self.z[..n]);
        for (r, run) in masks.iter_mut().enumerate() {
            let mut m = [0; 2];
            for h in [0, 4] {
                let k = r * LANES + h;
                let dx = image.wrap_lanes::<S, PERIODIC>(s, 0, o[0] - quad(s, x, k));
                let dy = image.wrap_lanes::<S, PERIODIC>(s, 1, o[1] - quad(s, y, k));
                let dz = image.wrap_lanes::<S, PERIODIC>(s, 2, o[2] - quad(s, z, k));
                // `Vec3::length_squared`'s order: (x x + y y) + z z.
                let d2 = dx * dx + dy * dy + dz * dz;
                m[0] |= (S::V::lt_mask(d2, lim(k)) << h) as u8;
                if SURE {
                    m[1] |= (S::V::lt_mask(d2, slim(k)) << h) as u8;
                }
            }
            *run = m;
        }
        if let Some(m) = masks.get_mut(skip / LANES) {
            let others = !(1u8 << (skip % LANES));
            m.iter_mut().for_each(|b| *b &= others);
        }
        // The runs that keep some (most of the stencil lies beyond the radius), listed
        // branch-free; only they are written.
        some.clear();
        // Run `r` is written at `count <= r`.
        some.resize(runs, 0);
        let mut count = 0;
        for (r, m) in masks.iter().enumerate() {
            some[count] = r as u32;
            count += usize::from(m[0] != 0);
        }
        let some = &some[..count];
        out.make_room(self.len() + LANES);
        let start = out.len;
        let run = |r: u32| -> &[u32; LANES] {
            let k = r as usize * LANES;
            self.index[k..k + LANES].try_into().unwrap()
        };
        if SURE {
            for &r in some {
                out.put(s, run(r), u32::from(masks[r as usize][1]));
            }
        }
        let sure = out.len - start;
        for &r in some {
            let m = masks[r as usize];
            out.put(s, run(r), u32::from(m[0] & !m[1]));
        }
        sure
    }
}

/// The four lanes `c[k..k + 4]` (one vector load: a fixed-size slice has no bounds check per
/// lane, and indexing each lane compiled to four scalar loads and two inserts).
#[inline(always)]
fn quad<S: Simd>(s: S, c: &[Real], k: usize) -> S::V {
    let q: &[Real; 4] = c[k..k + 4].try_into().unwrap();
    s.load(*q)
}

/// Scratch of [`Candidates::select`]: per run, its masks (within `lim`, within `slim`); the
/// runs that keep some.
#[derive(Default)]
struct Runs {
    masks: Vec<[u8; 2]>,
    some: Vec<u32>,
}

/// An index array written a run of [`LANES`] at a time ([`Candidates::select`]): `buf[..len]`
/// are the indices, the rest room for the next runs (zeroed as it grows, not per query:
/// resizing before every query zeroed its whole stencil's room, 6 % of the build).
struct Written {
    buf: Vec<u32>,
    len: usize,
}

impl Written {
    /// Empty, with capacity for `n` indices (the transient memory of a block's lists), not
    /// yet touched: zeroing it at once made fresh pages fault in the walk's first queries.
    fn with_room(n: usize) -> Self {
        Self {
            buf: Vec::with_capacity(n),
            len: 0,
        }
    }

    /// At least `n` entries of room past the indices: doubled within the capacity, past it
    /// only as far as needed (`Vec` then grows its capacity as it does).
    #[inline(always)]
    fn make_room(&mut self, n: usize) {
        let want = self.len + n;
        if self.buf.len() < want {
            let doubled = (2 * self.buf.len()).min(self.buf.capacity());
            self.buf.resize(want.max(doubled), 0);
        }
    }

    /// Writes the entries of `run` whose bit is set in `keep` at the end.
    #[inline(always)]
    fn put<S: Simd>(&mut self, s: S, run: &[u32; LANES], keep: u32) {
        let dst: &mut [u32; LANES] = (&mut self.buf[self.len..self.len + LANES])
            .try_into()
            .unwrap();
        let n;
        (*dst, n) = s.compress(run, keep);
        self.len += n;
    }

    /// The indices written.
    fn into_vec(mut self) -> Vec<u32> {
        self.buf.truncate(self.len);
        self.buf
    }
}

/// The sure radii of Verlet lists: pairs closer than these at a rebuild stay within the list
/// radius until the next one ([`super::NeighborLists::build_verlet`]).
pub(super) struct Sure<'a> {
    /// The `nc x nc` table of squared sure pair radii.
    pub(super) r2: &'a [Real],
    /// Per class, the squared sure radius against static points.
    pub(super) wall_r2: &'a [Real],
}

/// What every block of [`build_blocks`] reads.
struct Walk<'a, F> {
    grid: &'a NeighborGrid,
    x: &'a [Vec3],
    class: F,
    radius: &'a [Real],
    r2: &'a [Real],
    static_grid: &'a NeighborGrid,
    static_x: &'a [Vec3],
    image: Image,
    /// Per query class, how far into the stencil its neighbours can lie.
    reach: [Reach; 2],
    /// Verlet lists: sure pairs first.
    sure: Option<Sure<'a>>,
}

/// The farthest rings of the stencil ([`super::Stencil::rings`]) where a neighbour of a query
/// of one class can lie.
#[derive(Clone, Copy, Default)]
struct Reach {
    /// For a point of each class.
    class: [u8; 2],
    /// For a static point.
    wall: u8,
    /// For a point of any class (rings up to it are kept whole).
    every: u8,
    /// For a point of some class (rings beyond it are skipped).
    some: u8,
}

/// Per-block lists of the walk: fluid, static, and the sure counts of each (empty without
/// [`Sure`]).
pub(super) type WalkBlock = (Block, Block, [Vec<u32>; 2]);

impl<F: Fn(usize) -> usize> Walk<'_, F> {
    /// The fluid and static lists of the points of `cells` (consecutive in Morton order).
    ///
    /// A query of class `a` gets one candidate buffer per cell: the points of the stencil's
    /// cells in visiting order, each kept if its ring is within `reach[a].class[its class]` (a
    /// point farther away cannot pass the radius test). On a one-class grid (reach 1)
    /// every point is kept.
    #[inline(always)]
    fn block<S: Simd, const PERIODIC: bool, const SURE: bool>(
        &self,
        s: S,
        cells: &[u32],
    ) -> WalkBlock {
        let (grid, x, class, r2) = (self.grid, self.x, &self.class, self.r2);
        let (sr2, wall_sr2): (&[Real], &[Real]) = match &self.sure {
            Some(s) => (s.r2, s.wall_r2),
            None => (&[], &[]),
        };
        let mut sure = [Vec::new(), Vec::new()];
        let nc = self.radius.len();
        // Per query class, whether every candidate has its pair radius and sure radius.
        let one: [bool; 2] =
            [0, 1].map(|a| one_pair_radius(r2, nc, a) && (!SURE || one_pair_radius(sr2, nc, a)));
        let n = grid.cell_span(cells[0]).start..grid.cell_span(cells[cells.len() - 1]).end;
        let mut counts = Vec::with_capacity(n.len());
        let mut idx = Written::with_room(n.len() * 40);
        let mut scounts = Vec::with_capacity(n.len());
        let mut sidx = Written::with_room(n.len() * 8);
        let mut fluid: [Candidates; 2] = Default::default();
        let mut wall: [Candidates; 2] = Default::default();
        let mut runs = Runs::default();
        for &cell in cells {
            let span = grid.cell_span(cell);
            let stencil = grid.cell_stencil(grid.cell_coords(cell));
            let mut own = [0; 2];
            for a in 0..nc {
                if !span.clone().any(|i| class(i) == a) {
                    continue;
                }
                let (f, w, reach) = (&mut fluid[a], &mut wall[a], &self.reach[a]);
                f.clear();
                w.clear();
                for (&c, &ring) in stencil.cells().iter().zip(stencil.rings()) {
                    if ring == 0 {
                        own[a] = f.len();
                    }
                    let from = f.len();
                    if ring <= reach.every {
                        f.push_span(x, grid.cell_span(c));
                    } else if ring <= reach.some {
                        f.push_span_if(x, grid.cell_span(c), |j| ring <= reach.class[class(j)]);
                    }
                    if !one[a] {
                        let sure_row = SURE.then(|| &sr2[a * nc..(a + 1) * nc]);
                        f.limits(from, class, &r2[a * nc..(a + 1) * nc], sure_row);
                    }
                    if ring <= reach.wall {
                        w.push_points(self.static_x, self.static_grid.cell_points(c));
                    }
                }
                f.pad();
                w.pad();
            }
            let runs = &mut runs;
            for i in span.clone() {
                let xi = x[i];
                let ci = class(i);
                let ri = self.radius[ci].max(0.0);
                let skip = own[ci] + (i - span.start);
                let before = idx.len;
                let image = &self.image;
                let f = &fluid[ci];
                let n_sure = if one[ci] {
                    let lim = s.splat(r2[ci * nc]);
                    let slim = s.splat(if SURE { sr2[ci * nc] } else { 0.0 });
                    let (lim, slim) = (|_| lim, |_| slim);
                    f.select::<S, PERIODIC, SURE>(s, xi, image, lim, slim, skip, runs, &mut idx)
                } else {
                    let (lim, slim) = (|k| quad(s, &f.r2, k), |k| quad(s, &f.sr2, k));
                    f.select::<S, PERIODIC, SURE>(s, xi, image, lim, slim, skip, runs, &mut idx)
                };
                counts.push((idx.len - before) as u32);
                let before = sidx.len;
                let w = &wall[ci];
                let lim = s.splat(ri * ri);
                let slim = s.splat(if SURE { wall_sr2[ci] } else { 0.0 });
                let (lim, slim) = (|_| lim, |_| slim);
                let w_sure = w.select::<S, PERIODIC, SURE>(
                    s,
                    xi,
                    image,
                    lim,
                    slim,
                    usize::MAX,
                    runs,
                    &mut sidx,
                );
                scounts.push((sidx.len - before) as u32);
                if SURE {
                    sure[0].push(n_sure as u32);
                    sure[1].push(w_sure as u32);
                }
            }
        }
        ((counts, idx.into_vec()), (scounts, sidx.into_vec()), sure)
    }
}

/// One block of [`Walk::block`], as vectorised work.
struct BlockTask<'w, 'a, F, const PERIODIC: bool, const SURE: bool>(&'w Walk<'a, F>, &'w [u32]);

impl<F: Fn(usize) -> usize, const PERIODIC: bool, const SURE: bool> Vectorised
    for BlockTask<'_, '_, F, PERIODIC, SURE>
{
    type Output = WalkBlock;
    #[inline(always)]
    fn run<S: Simd>(self, s: S) -> WalkBlock {
        self.0.block::<S, PERIODIC, SURE>(s, self.1)
    }
}

/// The per-block fluid and static lists of `build_with_static` for a grid-ordered store
/// (`grid.order_is_identity()`), in block order. `r2` is the `nc x nc` table of squared pair
/// radii; with `sure`, each list has its sure pairs first.
#[allow(clippy::too_many_arguments)]
pub(super) fn build_blocks<const PERIODIC: bool>(
    grid: &NeighborGrid,
    x: &[Vec3],
    class: impl Fn(usize) -> usize + Sync,
    radius: &[Real],
    r2: &[Real],
    static_grid: &NeighborGrid,
    static_x: &[Vec3],
    sure: Option<Sure<'_>>,
) -> Vec<WalkBlock> {
    debug_assert!(grid.order_is_identity());
    debug_assert!(radius.len() <= 2);
    let nc = radius.len();
    // Ring `o` can hold a neighbour at radius `r` only if `(o - 1) e < r` (`e` the cell edge).
    let edge = grid.min_cell_edge();
    let ring_reach = |r: Real| {
        (0..=super::MAX_REACH as u8)
            .filter(|&o| o == 0 || (o - 1) as Real * edge < r)
            .max()
            .unwrap_or(0)
    };
    let mut reach = [Reach::default(); 2];
    for (a, r) in reach.iter_mut().enumerate().take(nc) {
        let ra = radius[a].max(0.0);
        for (rc, &rb) in r.class.iter_mut().zip(radius) {
            *rc = ring_reach(ra.max(rb));
        }
        r.wall = ring_reach(ra);
        r.every = r.class[..nc].iter().copied().min().unwrap_or(0);
        r.some = r.class[..nc].iter().copied().max().unwrap_or(0);
    }
    let walk = Walk {
        grid,
        x,
        class,
        radius,
        r2,
        static_grid,
        static_x,
        image: Image::of(grid.domain()),
        reach,
        sure,
    };
    // Blocks of whole cells, cut after BLOCK points: cells in Morton order hold consecutive
    // point ranges, so the blocks in order list the points 0..n in order.
    let occupied = grid.occupied();
    let mut cuts = vec![0usize];
    let mut points = 0;
    for (k, &c) in occupied.iter().enumerate() {
        points += grid.cell_span(c).len();
        if points >= BLOCK {
            cuts.push(k + 1);
            points = 0;
        }
    }
    if *cuts.last().unwrap() != occupied.len() {
        cuts.push(occupied.len());
    }
    let with_sure = walk.sure.is_some();
    cuts.par_windows(2)
        .map(|w| {
            let cells = &occupied[w[0]..w[1]];
            if with_sure {
                vectorised(BlockTask::<'_, '_, _, PERIODIC, true>(&walk, cells))
            } else {
                vectorised(BlockTask::<'_, '_, _, PERIODIC, false>(&walk, cells))
            }
        })
        .collect()
}

/// What every block of [`filter_blocks`] reads: the sure fronts of the fluid and static lists
/// (per point; empty: none), positions, radius class, radii, squared pair radii
/// ([`super::neighbor_lists`]'s `pair_radii2`), static positions and the minimum image.
pub(super) struct Filter<'a, F> {
    pub(super) sure: [&'a [u16]; 2],
    pub(super) x: &'a [Vec3],
    pub(super) class: F,
    pub(super) radius: &'a [Real],
    pub(super) r2: &'a [Real],
    pub(super) static_x: &'a [Vec3],
    pub(super) image: Image,
}

impl<F: Fn(usize) -> usize> Filter<'_, F> {
    /// Partitions the fluid and static lists of the points `first..` (one block) behind their
    /// sure fronts in place ([`partition`]) by the distance test of the cell walk, and writes
    /// the number of candidates kept per list to `kept`.
    #[inline(always)]
    fn block<S: Simd, const PERIODIC: bool>(
        &self,
        s: S,
        first: usize,
        mut lists: [ListsMut<'_>; 2],
        kept: [&mut [u32]; 2],
    ) {
        let (x, r2, nc) = (self.x, self.r2, self.radius.len());
        let mut scratch = Scratch::default();
        let [fluid, walls] = &mut lists;
        let [kept_fluid, kept_walls] = kept;
        debug_assert!(fluid.len() == kept_fluid.len() && walls.len() == kept_walls.len());
        // A query of one pair radius for every candidate takes the one-radius test on lanes.
        let one: [bool; 2] = [0, 1].map(|a| one_pair_radius(r2, nc, a));
        for (k, (kf, kw)) in kept_fluid.iter_mut().zip(kept_walls).enumerate() {
            let i = first + k;
            let xi = x[i];
            let ci = self.class(i);
            let ri = self.radius[ci].max(0.0);
            let row = &r2[ci * nc..(ci + 1) * nc];
            let fluid_limit = if one[ci] {
                Limit::One(row[0])
            } else {
                Limit::OfClass(row)
            };
            let front = sure_front(self.sure[0], i);
            let list = fluid.of_mut(k);
            *kf = self.partition::<S, PERIODIC>(s, list, front, &mut scratch, xi, x, fluid_limit);
            let (front, limit) = (sure_front(self.sure[1], i), Limit::One(ri * ri));
            let list = walls.of_mut(k);
            *kw = self.partition::<S, PERIODIC>(
                s,
                list,
                front,
                &mut scratch,
                xi,
                self.static_x,
                limit,
            );
        }
    }

    /// Partitions one list behind its first `front` entries ([`Filter::partition_entries`]),
    /// and returns the number kept.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn partition<S: Simd, const PERIODIC: bool>(
        &self,
        s: S,
        list: ListMut<'_>,
        front: usize,
        scratch: &mut Scratch,
        xi: Vec3,
        p: &[Vec3],
        limit: Limit<'_>,
    ) -> u32 {
        (match list {
            ListMut::Narrow(l, base) => self.partition_entries::<S, _, PERIODIC>(
                s,
                (&mut l[front..], base),
                scratch,
                xi,
                p,
                limit,
            ),
            ListMut::Wide(l) => self.partition_entries::<S, _, PERIODIC>(
                s,
                (&mut l[front..], 0),
                scratch,
                xi,
                p,
                limit,
            ),
        }) as u32
    }

    #[inline(always)]
    fn class(&self, i: usize) -> usize {
        (self.class)(i)
    }

    /// Partitions one list's candidates `(entries, base)` ([`Entry`]) by the distance test
    /// against the points `p` within `limit`: the candidates in range first ([`partition`]).
    /// One radius on an open domain: the distances four at a time ([`partition_within`]).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn partition_entries<S: Simd, E: InScratch, const PERIODIC: bool>(
        &self,
        s: S,
        (list, base): (&mut [E], u32),
        scratch: &mut Scratch,
        xi: Vec3,
        p: &[Vec3],
        limit: Limit<'_>,
    ) -> usize {
        let d2 = |j: usize| self.image.d2::<PERIODIC>(xi, p[j]);
        let scratch = E::scratch(scratch);
        match limit {
            Limit::One(lim) if !PERIODIC => {
                partition_within(s, &self.image, list, base, scratch, xi, p, lim)
            }
            Limit::One(lim) => partition(list, base, scratch, |j| d2(j) < lim),
            Limit::OfClass(row) => partition(list, base, scratch, |j| d2(j) < row[self.class(j)]),
        }
    }
}

/// The squared radius of a list's distance test: one, or one per radius class of the
/// candidate.
#[derive(Clone, Copy)]
enum Limit<'a> {
    One(Real),
    OfClass(&'a [Real]),
}

/// An [`Entry`] kind's part of the [`Scratch`].
trait InScratch: Entry {
    fn scratch(s: &mut Scratch) -> &mut Vec<Self>;
}

impl InScratch for [u16; 1] {
    fn scratch(s: &mut Scratch) -> &mut Vec<Self> {
        &mut s.narrow
    }
}

impl InScratch for [u16; 2] {
    fn scratch(s: &mut Scratch) -> &mut Vec<Self> {
        &mut s.wide
    }
}

/// The second parts of [`partition`]s, one buffer per [`Entry`] kind.
#[derive(Default)]
struct Scratch {
    narrow: Vec<[u16; 1]>,
    wide: Vec<[u16; 2]>,
}

/// Reorders `list` (entries of `base`, [`Entry`]) so that the indices `j` with `keep(j)`
/// come first and the others after them, each part in its order, and returns the size of
/// the first part. Branch-free ([`Parts`]); `scratch` holds the second part meanwhile.
#[inline(always)]
fn partition<E: Entry>(
    list: &mut [E],
    base: u32,
    scratch: &mut Vec<E>,
    keep: impl Fn(usize) -> bool,
) -> usize {
    let mut parts = Parts::new(list, scratch);
    for k in 0..parts.list.len() {
        let e = parts.list[k];
        parts.put(e, keep(e.index(base) as usize));
    }
    parts.finish()
}

/// [`partition`] by `|xi - p_j|^2 < lim` on an open domain, the distances of whole chunks of
/// four candidates in lanes ([`Simd::differences`]): the operations of [`Image::d2`], so the
/// same bits, and the lists of the cell walk.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn partition_within<S: Simd, E: Entry>(
    s: S,
    image: &Image,
    list: &mut [E],
    base: u32,
    scratch: &mut Vec<E>,
    xi: Vec3,
    p: &[Vec3],
    lim: Real,
) -> usize {
    let mut parts = Parts::new(list, scratch);
    let n = parts.list.len();
    let (limv, one, zero) = (s.splat(lim), s.splat(1.0), s.splat(0.0));
    let whole = n - n % 4;
    for k in (0..whole).step_by(4) {
        // Read before written: the writes reach at most position `k + 3`.
        let entries: [E; 4] = parts.list[k..k + 4].try_into().unwrap();
        let [dx, dy, dz] = s.differences(xi, p, &entries.map(|e| e.index(base)));
        let d2 = dx * dx + dy * dy + dz * dz;
        let flags = S::V::lt_select(d2, limv, one, zero).to_array();
        for (&e, &f) in entries.iter().zip(&flags) {
            parts.put(e, f != 0.0);
        }
    }
    for k in whole..n {
        let e = parts.list[k];
        parts.put(e, image.d2::<false>(xi, p[e.index(base) as usize]) < lim);
    }
    parts.finish()
}

/// The two parts of a [`partition`] while its list is read in order: every entry is written
/// to the end of both (the first part in place: its end never passes the entry read) and
/// only its own part's end advances.
struct Parts<'a, E> {
    list: &'a mut [E],
    other: &'a mut [E],
    kept: usize,
    rejected: usize,
}

impl<'a, E: Entry> Parts<'a, E> {
    #[inline(always)]
    fn new(list: &'a mut [E], scratch: &'a mut Vec<E>) -> Self {
        if scratch.len() < list.len() {
            scratch.resize(list.len(), E::default());
        }
        let other = &mut scratch[..list.len()];
        Self {
            list,
            other,
            kept: 0,
            rejected: 0,
        }
    }

    /// Puts the next entry read, `e`, in the first part if `keep`.
    #[inline(always)]
    fn put(&mut self, e: E, keep: bool) {
        self.list[self.kept] = e;
        self.other[self.rejected] = e;
        self.kept += usize::from(keep);
        self.rejected += usize::from(!keep);
    }

    /// Writes the second part behind the first; returns the first's size.
    #[inline(always)]
    fn finish(self) -> usize {
        self.list[self.kept..].copy_from_slice(&self.other[..self.rejected]);
        self.kept
    }
}

/// One block of [`Filter::block`], as vectorised work.
struct FilterTask<'w, 'a, F, const PERIODIC: bool> {
    filter: &'w Filter<'a, F>,
    first: usize,
    lists: [ListsMut<'w>; 2],
    kept: [&'w mut [u32]; 2],
}

impl<F: Fn(usize) -> usize, const PERIODIC: bool> Vectorised for FilterTask<'_, '_, F, PERIODIC> {
    type Output = ();
    #[inline(always)]
    fn run<S: Simd>(self, s: S) {
        self.filter
            .block::<S, PERIODIC>(s, self.first, self.lists, self.kept);
    }
}

/// [`super::Neighbors::filter_with_static`]'s work, in parallel blocks of points: partitions
/// the fluid and static `lists` (superset lists, e.g. Verlet lists of a larger radius) behind
/// their sure fronts in place, the candidates that pass the radius test of `build_with_static`
/// at the positions `x` first, and writes their number per point to `kept`. Each list is
/// rewritten by one task, from its own content: the result does not depend on the thread
/// count.
pub(super) fn filter_blocks<const PERIODIC: bool, F: Fn(usize) -> usize + Sync>(
    filter: &Filter<'_, F>,
    lists: [&mut NeighborLists; 2],
    kept: [&mut [u32]; 2],
) {
    let [fluid, walls] = lists;
    let [kept_fluid, kept_walls] = kept;
    fluid
        .blocks_mut(BLOCK)
        .into_par_iter()
        .zip(walls.blocks_mut(BLOCK))
        .zip(kept_fluid.par_chunks_mut(BLOCK))
        .zip(kept_walls.par_chunks_mut(BLOCK))
        .enumerate()
        .for_each(|(b, (((f, w), kf), kw))| {
            let task = FilterTask::<'_, '_, _, PERIODIC> {
                filter,
                first: b * BLOCK,
                lists: [f, w],
                kept: [kf, kw],
            };
            vectorised(task)
        });
}
