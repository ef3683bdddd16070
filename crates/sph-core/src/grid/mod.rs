//! Uniform neighbour grid with Morton-ordered cells, and CSR neighbour lists.
//!
//! **Invariant:** this module knows nothing of SPH. It works on positions, radii and a
//! [`Domain`] only.
//!
//! Cells have an edge of at least the largest search radius, so a query visits the 3x3x3 block
//! of cells around its own (fewer along a periodic axis with fewer than three cells); a grid
//! built [`NeighborGrid::with_radius`] has smaller cells and a 5x5x5 stencil. Particles
//! are ordered by the Morton code of their cell ([`NeighborGrid::order`]); the particle store
//! applies that order every few steps so neighbours sit close in memory.

mod cell_lists;
mod displacement;
pub mod morton;
mod neighbor_lists;
mod neighbors;

pub use displacement::{BuildPositions, RelativeDisplacement};
pub use neighbor_lists::NeighborLists;
pub use neighbors::{Chunk, Chunks, Entry, EntryChunks, Neighbors, Pairs};

use crate::domain::Domain;
use crate::math::{Real, Vec3};
use rayon::prelude::*;

/// Largest number of cells a grid may have (dense cell table of 8 bytes per cell).
pub const MAX_CELLS: u64 = 1 << 27;

/// Largest reach of a stencil ([`NeighborGrid::with_radius`]): 5x5x5 cells.
pub const MAX_REACH: u32 = 2;

/// Cells in the largest stencil.
const MAX_STENCIL: usize =
    ((2 * MAX_REACH + 1) * (2 * MAX_REACH + 1) * (2 * MAX_REACH + 1)) as usize;

/// A uniform grid over a [`Domain`], rebuilt from positions with [`NeighborGrid::update`].
#[derive(Clone, Debug)]
pub struct NeighborGrid {
    domain: Domain,
    origin: Vec3,
    inv_cell: Vec3,
    dims: [u32; 3],
    /// Cells a query reaches along each axis: the stencil is `(2 reach + 1)^3` cells.
    reach: u32,
    /// Whether `order` is the identity (the points were reordered by it since the last update).
    identity: bool,
    /// Point indices sorted by (Morton code of their cell, index): within a cell, points are
    /// in ascending index order (a counting sort, stable by index).
    order: Vec<u32>,
    /// `(start, count)` into `order` for each cell, by linear cell index.
    cells: Vec<(u32, u32)>,
    /// Linear indices of the non-empty cells, in Morton order.
    occupied: Vec<u32>,
}

/// Reason a grid cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GridError {
    /// The domain is too large for the cell size.
    #[error(
        "the domain {size:?} m with cell edge {cell} m needs {cells} grid cells; at most {max} are allowed (enlarge the particle spacing or shrink the domain)"
    )]
    TooManyCells {
        /// Domain size.
        size: [Real; 3],
        /// Requested cell edge.
        cell: Real,
        /// Cells needed.
        cells: u64,
        /// The limit, [`MAX_CELLS`].
        max: u64,
    },
    /// A periodic axis is shorter than twice the search radius, so a pair could see two images.
    #[error(
        "periodic axis {axis} is {length} m long; it must be at least twice the search radius, {min} m"
    )]
    PeriodicTooShort {
        /// 0, 1 or 2.
        axis: usize,
        /// Length of that axis.
        length: Real,
        /// Twice the radius.
        min: Real,
    },
}

impl NeighborGrid {
    /// A grid over `domain` whose cells are at least `cell` wide, for search radii up to
    /// `cell` (a 3x3x3 stencil).
    pub fn new(domain: Domain, cell: Real) -> Result<Self, GridError> {
        Self::with_radius(domain, cell, cell)
    }

    /// A grid with cells at least `cell` wide for search radii up to `radius >= cell`: a query
    /// reaches `ceil(radius / cell)` cells along each axis (at most [`MAX_REACH`]). Cells of
    /// the smaller of two supports keep the candidates of the many small-support queries of a
    /// two-scale scene few, at the price of a wider stencil for the large-support ones.
    pub fn with_radius(domain: Domain, cell: Real, radius: Real) -> Result<Self, GridError> {
        let radius = radius.max(cell);
        let reach = ((radius / cell).ceil() as u32).clamp(1, MAX_REACH);
        let cell = cell.max(radius / reach as Real);
        let size = domain.size();
        let mut dims = [1u32; 3];
        let mut inv_cell = Vec3::ZERO;
        let mut total: u64 = 1;
        for k in 0..3 {
            if domain.periodic[k] {
                if size[k] < 2.0 * radius {
                    return Err(GridError::PeriodicTooShort {
                        axis: k,
                        length: size[k],
                        min: 2.0 * radius,
                    });
                }
                let n = (size[k] / cell).floor().max(1.0);
                dims[k] = n as u32;
                inv_cell[k] = n / size[k];
            } else {
                let n = (size[k] / cell).ceil().max(1.0) + 1.0;
                if n > (1u64 << 21) as Real {
                    total = u64::MAX;
                } else {
                    dims[k] = n as u32;
                }
                inv_cell[k] = 1.0 / cell;
            }
            total = total.saturating_mul(dims[k] as u64);
        }
        if total > MAX_CELLS {
            return Err(GridError::TooManyCells {
                size: size.to_array(),
                cell,
                cells: total,
                max: MAX_CELLS,
            });
        }
        Ok(Self {
            domain,
            origin: domain.min,
            inv_cell,
            dims,
            reach,
            identity: false,
            order: Vec::new(),
            cells: vec![(0, 0); total as usize],
            occupied: Vec::new(),
        })
    }

    /// The domain the grid covers.
    pub fn domain(&self) -> &Domain {
        &self.domain
    }

    /// Cells per axis.
    pub fn dims(&self) -> [u32; 3] {
        self.dims
    }

    /// Cells a query reaches along each axis ([`NeighborGrid::with_radius`]).
    pub fn reach(&self) -> u32 {
        self.reach
    }

    /// The smallest cell edge (m): two points whose cells are `o` apart (the largest of the
    /// three axis distances, [`Stencil::rings`]) are at least `(o - 1)` edges apart.
    pub fn min_cell_edge(&self) -> Real {
        1.0 / self.inv_cell.max_element()
    }

    /// Integer cell of a position, clamped into the grid.
    #[inline]
    pub fn cell_of(&self, x: Vec3) -> [u32; 3] {
        let c = (x - self.origin) * self.inv_cell;
        let mut out = [0u32; 3];
        for k in 0..3 {
            // `max(0) as u32` truncates a non-negative value, which is `floor` (and maps NaN
            // to 0 as `floor().max(0.0)` did), without a libm call on baseline x86-64.
            out[k] = (c[k].max(0.0) as u32).min(self.dims[k] - 1);
        }
        out
    }

    #[inline]
    fn linear(&self, c: [u32; 3]) -> usize {
        (c[0] as usize)
            + self.dims[0] as usize * (c[1] as usize + self.dims[1] as usize * c[2] as usize)
    }

    /// Rebuilds the cell table for `x`.
    ///
    /// A counting sort by cell: the points of a cell are in ascending index order and the
    /// non-empty cells in Morton order, which is the order of sorting `(Morton code, index)`,
    /// in `O(n + m log m)` for `m` non-empty cells. Only the previously occupied cells are
    /// cleared, so the cost does not grow with the size of the dense cell table.
    pub fn update(&mut self, x: &[Vec3]) {
        let n = x.len();
        for &c in &self.occupied {
            self.cells[c as usize] = (0, 0);
        }
        self.occupied.clear();
        // The linear cell of each point: allocated per update, not held between them (updates
        // are rare with Verlet lists; 4 bytes a point).
        let point_cell: Vec<u32> = x
            .par_iter()
            .map(|&p| self.linear(self.cell_of(p)) as u32)
            .collect();
        for &c in &point_cell {
            let e = &mut self.cells[c as usize].1;
            if *e == 0 {
                self.occupied.push(c);
            }
            *e += 1;
        }
        // Each cell's code once (as a sort key it was computed, with three divisions, twice
        // per comparison: the sort was 79 % of an update's instructions at 16k points).
        let mut keyed: Vec<(u64, u32)> = self
            .occupied
            .par_iter()
            .map(|&c| (morton::encode(self.cell_coords(c)), c))
            .collect();
        // Codes are unique per cell: the unstable sort has one result.
        keyed.par_sort_unstable_by_key(|&(code, _)| code);
        self.occupied.clear();
        self.occupied.extend(keyed.iter().map(|&(_, c)| c));
        // Cell starts in Morton order; the counts restart at 0 and count the scatter below.
        let mut start = 0u32;
        for &c in &self.occupied {
            let e = &mut self.cells[c as usize];
            let count = e.1;
            *e = (start, 0);
            start += count;
        }
        self.order.clear();
        self.order.resize(n, 0);
        for (i, &c) in point_cell.iter().enumerate() {
            let e = &mut self.cells[c as usize];
            self.order[(e.0 + e.1) as usize] = i as u32;
            e.1 += 1;
        }
        self.identity = self.order.iter().enumerate().all(|(k, &o)| o as usize == k);
    }

    /// Tells the grid that the points were just reordered by [`NeighborGrid::order`]: point
    /// `k` is now the one that was `order[k]`. The cell table stays valid.
    pub fn points_reordered(&mut self) {
        for (k, o) in self.order.iter_mut().enumerate() {
            *o = k as u32;
        }
        self.identity = true;
    }

    /// Point indices in Morton order of their cells.
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// Calls `f(j)` for every point `j` in the cells around position `x`, in a fixed order
    /// (stencil cells z-major, then the points of a cell in grid order).
    #[inline]
    pub fn for_each_candidate(&self, x: Vec3, mut f: impl FnMut(u32)) {
        let st = self.stencil(x);
        for &c in st.cells() {
            for &j in self.cell_points(c) {
                f(j);
            }
        }
    }

    /// The linear indices of the cells around position `x`, in the visiting order of
    /// [`NeighborGrid::for_each_candidate`] (z-major; along a periodic axis
    /// `c - reach ..= c + reach` wrapped, without repeats).
    #[inline]
    pub fn stencil(&self, x: Vec3) -> Stencil {
        self.cell_stencil(self.cell_of(x))
    }

    /// [`NeighborGrid::stencil`] of the cell with integer coordinates `c`.
    #[inline]
    pub fn cell_stencil(&self, c: [u32; 3]) -> Stencil {
        let (nz, cz) = self.axis_stencil(c, 2);
        let (ny, cy) = self.axis_stencil(c, 1);
        let (nx, cx) = self.axis_stencil(c, 0);
        let mut out = Stencil {
            cells: [0; MAX_STENCIL],
            ring: [0; MAX_STENCIL],
            len: 0,
        };
        for &(z, rz) in &cz[..nz] {
            for &(y, ry) in &cy[..ny] {
                let row = self.dims[0] * (y + self.dims[1] * z);
                for &(xc, rx) in &cx[..nx] {
                    out.cells[out.len] = row + xc;
                    out.ring[out.len] = rx.max(ry).max(rz);
                    out.len += 1;
                }
            }
        }
        out
    }

    /// Linear indices of the non-empty cells, in Morton order (the order of their points in
    /// [`NeighborGrid::order`]).
    #[inline]
    pub fn occupied(&self) -> &[u32] {
        &self.occupied
    }

    /// Integer coordinates of the cell with linear index `cell`.
    #[inline]
    pub fn cell_coords(&self, cell: u32) -> [u32; 3] {
        let [dx, dy, _] = self.dims;
        [cell % dx, (cell / dx) % dy, cell / (dx * dy)]
    }

    /// The points of the cell with linear index `cell`, in grid order.
    #[inline]
    pub fn cell_points(&self, cell: u32) -> &[u32] {
        let (start, count) = self.cells[cell as usize];
        &self.order[start as usize..(start + count) as usize]
    }

    /// The positions in [`NeighborGrid::order`] of the points of cell `cell`.
    #[inline]
    pub fn cell_span(&self, cell: u32) -> std::ops::Range<usize> {
        let (start, count) = self.cells[cell as usize];
        start as usize..(start + count) as usize
    }

    /// Whether [`NeighborGrid::order`] is the identity, so a cell's points are the indices of
    /// its [`NeighborGrid::cell_span`].
    #[inline]
    pub fn order_is_identity(&self) -> bool {
        self.identity
    }

    /// Whether `other` has the same cells (origin, edge, dims, periodicity), so that linear
    /// cell indices of one are valid in the other.
    pub fn same_cells(&self, other: &NeighborGrid) -> bool {
        self.domain == other.domain && self.inv_cell == other.inv_cell && self.dims == other.dims
    }

    /// The distinct coordinates within `reach` of cell `c` along axis `k`, in visiting order
    /// (`c - reach ..= c + reach`, wrapped along a periodic axis without repeats), each with
    /// its distance in cells from `c` (the nearer way round a periodic axis).
    #[inline]
    fn axis_stencil(&self, c: [u32; 3], k: usize) -> (usize, [(u32, u8); 5]) {
        let (d, ck, r) = (self.dims[k], c[k], self.reach);
        let mut out = [(0u32, 0u8); 5];
        let mut n = 0;
        if self.domain.periodic[k] {
            for off in 0..=2 * r {
                // c + off - reach, wrapped.
                let v = (ck + off + r * d - r) % d;
                let ring = off.abs_diff(r) as u8;
                // A cell reached twice (an axis of fewer than 2 reach + 1 cells) keeps its
                // first place and its nearer distance.
                match out[..n].iter_mut().find(|(u, _)| *u == v) {
                    Some(seen) => seen.1 = seen.1.min(ring),
                    None => {
                        out[n] = (v, ring);
                        n += 1;
                    }
                }
            }
        } else {
            for v in ck.saturating_sub(r)..=(ck + r).min(d - 1) {
                out[n] = (v, v.abs_diff(ck) as u8);
                n += 1;
            }
        }
        (n, out)
    }

    /// Bytes held by the grid.
    pub fn memory_bytes(&self) -> usize {
        (self.order.capacity() + self.occupied.capacity()) * 4 + self.cells.capacity() * 8
    }
}

/// The cells around a position, from [`NeighborGrid::stencil`].
#[derive(Clone, Copy, Debug)]
pub struct Stencil {
    cells: [u32; MAX_STENCIL],
    ring: [u8; MAX_STENCIL],
    len: usize,
}

impl Stencil {
    /// Linear cell indices in visiting order.
    #[inline]
    pub fn cells(&self) -> &[u32] {
        &self.cells[..self.len]
    }

    /// For each cell of [`Stencil::cells`], its distance in cells from the query's cell (the
    /// largest of the three axis distances, 0 for the query's own cell).
    #[inline]
    pub fn rings(&self) -> &[u8] {
        &self.ring[..self.len]
    }
}
