//! Whether Verlet lists still hold, from the *relative* displacements of the points.
//!
//! Lists of radius `R + s` built at positions `x0` (pair radius `R`, skin `s`; sure pairs
//! closer than `R - s` first, [`super::NeighborLists::build_verlet`]) hold at positions
//! `x = x0 + d` if `|d_i - d_j| < s` for every pair that can matter: a pair missing from the
//! lists was at least `R + s` apart, so it is still farther than `R`; a sure pair was closer
//! than `R - s`, so it is still within `R`. The usual test, `max |d| < s / 2` (molecular
//! dynamics codes, e.g. Allen & Tildesley, *Computer Simulation of Liquids*, §5.3.1), bounds
//! `|d_i - d_j|` by `2 max |d|`; in a flow that carries neighbours along together (a dam
//! break's collapsing column moves at metres per second with small velocity differences
//! between neighbours) that bound forces a rebuild every few steps though no pair came close
//! to entering. Here the pairs that matter are those closer than `R + 2 D` at the build
//! (`D = max |d|`; only they can be within `R` now, and the sure pairs are among them), so
//! their cells in the build grid are at most `k = ceil((R + 2 D) / e)` cells apart (`e` the
//! smallest cell edge). Per cell, the box of the displacements of its points bounds
//! `|d_i - d_j|` for every pair of points of two cells; static points (walls) do not move, so
//! a cell holding some has `0` in its box. The lists hold if every pair of cells within `k`
//! whose boxes can be closer than `R + 2 D` has a bound below `s`.

use super::NeighborGrid;
use crate::math::{Real, Vec3};
use rayon::prelude::*;

/// Largest cell distance checked: beyond it (`R + 2 D > 2 e`) the lists are rebuilt.
const MAX_REACH: i32 = 2;

/// No box in this cell (the slot table's empty entry).
const EMPTY: u32 = u32::MAX;

/// The positions lists were built at, in single precision relative to an origin (12 bytes a
/// point instead of 24), with the largest rounding error of a coordinate:
/// [`RelativeDisplacement::lists_hold`] widens its test by it.
#[derive(Clone, Debug, Default)]
pub struct BuildPositions {
    origin: Vec3,
    x: Vec<[f32; 3]>,
    round: Real,
}

impl BuildPositions {
    /// Stores `x` relative to `origin` (e.g. the domain's lower corner), reusing the buffer.
    pub fn set(&mut self, origin: Vec3, x: &[Vec3]) {
        self.origin = origin;
        self.x.clear();
        self.x
            .par_extend(x.par_iter().map(|&p| (p - origin).as_vec3().to_array()));
        self.round = (0..x.len())
            .into_par_iter()
            .map(|i| (x[i] - self.get(i)).abs().max_element())
            .reduce(|| 0.0, Real::max);
    }

    /// Position `i` as stored.
    #[inline]
    pub fn get(&self, i: usize) -> Vec3 {
        self.origin + glam::Vec3::from_array(self.x[i]).as_dvec3()
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// `true` without points.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.x.capacity() * std::mem::size_of::<[f32; 3]>()
    }
}

/// The cells of a build grid that hold points or static points, with the displacement box of
/// each cell with points; made at a rebuild ([`RelativeDisplacement::new`]), checked every
/// step ([`RelativeDisplacement::lists_hold`]).
#[derive(Clone, Debug, Default)]
pub struct RelativeDisplacement {
    /// Per linear cell of the grid, its slot, or [`EMPTY`]: slots below `cells.len()` are
    /// cells with points, the others cells with static points only (displacement 0).
    slot: Vec<u32>,
    /// Per cell with points (in `grid.occupied()` order): linear cell, and whether static
    /// points are in it.
    cells: Vec<(u32, bool)>,
    /// Per cell with points, the smallest [`Offsets`] gap (in squared cell edges, 0 to 3) to a
    /// cell with static points only within [`MAX_REACH`] cells, or [`NO_WALL`].
    wall_gap: Vec<u8>,
    /// Per cell with points, the bounds of the displacements of its points (`lo`, `hi`);
    /// scratch of the last check.
    boxes: Vec<[Vec3; 2]>,
}

/// No cell with static points only near this cell ([`RelativeDisplacement::wall_gap`]).
const NO_WALL: u8 = u8::MAX;

/// Cell offsets within a reach, each with its gap: cells `o` apart along an axis are at least
/// `(|o| - 1) e` apart along it, so two cells' points are at least `e sqrt(gap)` apart, `gap`
/// the sum of `max(|o| - 1, 0)^2` (0 to 3 within a reach of 2).
struct Offsets {
    reach: i32,
    offset: Vec<[i32; 3]>,
    gap: Vec<u8>,
    /// The linear index change of each offset, for cells `reach` or more from the grid's faces.
    linear: Vec<isize>,
}

impl Offsets {
    /// The offsets within `reach` (`-reach..=reach` per axis) for which `keep(offset, gap)`,
    /// z-major.
    fn new(grid: &NeighborGrid, reach: i32, keep: impl Fn([i32; 3], u8) -> bool) -> Self {
        let dims = grid.dims().map(|d| d as isize);
        let mut o = Self {
            reach,
            offset: Vec::new(),
            gap: Vec::new(),
            linear: Vec::new(),
        };
        for oz in -reach..=reach {
            for oy in -reach..=reach {
                for ox in -reach..=reach {
                    let offset = [ox, oy, oz];
                    let gap = offset
                        .map(|v| (v.abs() - 1).max(0).pow(2))
                        .iter()
                        .sum::<i32>();
                    if keep(offset, gap as u8) {
                        o.offset.push(offset);
                        o.gap.push(gap as u8);
                        let [x, y, z] = offset.map(|v| v as isize);
                        o.linear.push(x + dims[0] * (y + dims[1] * z));
                    }
                }
            }
        }
        o
    }

    /// Whether `f(k, linear)` holds for some offset `k` from cell `c` (coordinates), the
    /// neighbour cell's linear index wrapped along periodic axes; offsets leaving the grid
    /// along the other axes are skipped.
    #[inline]
    fn any(
        &self,
        grid: &NeighborGrid,
        c: [u32; 3],
        mut f: impl FnMut(usize, usize) -> bool,
    ) -> bool {
        let dims = grid.dims().map(|d| d as i32);
        let c = c.map(|v| v as i32);
        if (0..3).all(|k| c[k] >= self.reach && c[k] + self.reach < dims[k]) {
            // No neighbour leaves the grid: linear steps.
            let base = (c[0] + dims[0] * (c[1] + dims[1] * c[2])) as isize;
            return (0..self.linear.len()).any(|k| f(k, (base + self.linear[k]) as usize));
        }
        let periodic = grid.domain().periodic;
        self.offset.iter().enumerate().any(|(k, o)| {
            let mut n = [0i32; 3];
            for a in 0..3 {
                let v = c[a] + o[a];
                n[a] = if periodic[a] {
                    v.rem_euclid(dims[a])
                } else if (0..dims[a]).contains(&v) {
                    v
                } else {
                    return false;
                };
            }
            f(k, (n[0] + dims[0] * (n[1] + dims[1] * n[2])) as usize)
        })
    }
}

/// The sum of `gap` squared cell edges `e2`, as [`RelativeDisplacement::lists_hold`] sums them.
fn gap_length2(gap: u8, e2: Real) -> Real {
    (0..gap).fold(0.0, |s, _| s + e2)
}

/// Offset `o` comes after the zero offset in z-major order (or is it): each unordered pair
/// of cells is one such offset from one of them.
fn forward(o: [i32; 3]) -> bool {
    [o[2], o[1], o[0]] >= [0, 0, 0]
}

impl RelativeDisplacement {
    /// The slots of the cells of `grid` (just updated with the build positions) and of
    /// `static_grid` (same cells) that hold points.
    pub fn new(grid: &NeighborGrid, static_grid: &NeighborGrid) -> Self {
        debug_assert!(grid.same_cells(static_grid));
        let total = grid.dims().iter().map(|&d| d as usize).product();
        let mut slot = vec![EMPTY; total];
        let mut cells = Vec::with_capacity(grid.occupied().len());
        for &c in grid.occupied() {
            slot[c as usize] = cells.len() as u32;
            cells.push((c, !static_grid.cell_points(c).is_empty()));
        }
        let static_only = cells.len() as u32;
        for &c in static_grid.occupied() {
            if slot[c as usize] == EMPTY {
                slot[c as usize] = static_only;
            }
        }
        let near = Offsets::new(grid, MAX_REACH, |_, _| true);
        let wall_gap = cells
            .par_iter()
            .map(|&(c, _)| {
                let mut gap = NO_WALL;
                near.any(grid, grid.cell_coords(c), |k, linear| {
                    if slot[linear] == static_only {
                        gap = gap.min(near.gap[k]);
                    }
                    gap == 0
                });
                gap
            })
            .collect();
        let boxes = vec![[Vec3::ZERO; 2]; cells.len()];
        Self {
            slot,
            cells,
            wall_gap,
            boxes,
        }
    }

    /// Whether lists of radius `radius + skin` built at `x0` (the positions `grid` was last
    /// updated with, in the store order of then) still hold at `x`: every pair within
    /// `radius` is in them and every sure pair still within `radius` (see the module doc).
    /// `radius` is the largest pair radius of the lists. A margin of `1e-9` of the skin
    /// covers round-off; the rounding of the stored `x0` (at most `e` per coordinate, so
    /// `sqrt(3) e` per displacement) is taken off the skin twice, once per point of a pair,
    /// and added to `D`.
    ///
    /// Each pair of cells with points is tested once, from the cell it lies forward of
    /// ([`forward`]); a cell's pairs with cells of static points only (box `0`) come down to
    /// its own box, tested once if such a cell is within reach ([`RelativeDisplacement::wall_gap`]).
    pub fn lists_hold(
        &mut self,
        grid: &NeighborGrid,
        x: &[Vec3],
        x0: &BuildPositions,
        radius: Real,
        skin: Real,
    ) -> bool {
        let domain = grid.domain();
        let e = Real::sqrt(3.0) * x0.round;
        let s = skin * (1.0 - 1e-9) - 2.0 * e;
        if s <= 0.0 {
            return false;
        }
        self.boxes
            .par_iter_mut()
            .zip(self.cells.par_iter())
            .for_each(|(b, &(c, walls))| {
                let (mut lo, mut hi) = if walls {
                    (Vec3::ZERO, Vec3::ZERO)
                } else {
                    (Vec3::INFINITY, Vec3::NEG_INFINITY)
                };
                for &i in grid.cell_points(c) {
                    let d = domain.separation(x[i as usize], x0.get(i as usize));
                    lo = lo.min(d);
                    hi = hi.max(d);
                }
                *b = [lo, hi];
            });
        // `D` from the boxes (each point's `|d|` is at most its box's farthest corner).
        let big_d2 = self
            .boxes
            .par_iter()
            .map(|[lo, hi]| lo.abs().max(hi.abs()).length_squared())
            .reduce(|| 0.0, Real::max);
        if big_d2 < 0.25 * s * s {
            // `|d_i - d_j| <= 2 D < s` for every pair.
            return true;
        }
        if !big_d2.is_finite() {
            return false;
        }
        let reach_len = radius + 2.0 * (big_d2.sqrt() + e);
        let edge = grid.min_cell_edge();
        let k = (reach_len / edge).ceil() as i32;
        if k > MAX_REACH {
            return false;
        }
        // Cells whose points can be closer than `reach_len`.
        let (e2, r2) = (edge * edge, reach_len * reach_len);
        let within = |gap: u8| gap != NO_WALL && gap_length2(gap, e2) < r2;
        let offsets = Offsets::new(grid, k, |o, gap| forward(o) && within(gap));
        let (slot, boxes, cells, wall_gap) = (&self.slot, &self.boxes, &self.cells, &self.wall_gap);
        let s2 = s * s;
        !(0..cells.len()).into_par_iter().any(|a| {
            let [lo_a, hi_a] = boxes[a];
            // Against static points (box 0) within reach: `|d_a - 0| < s`.
            let gap = if k < MAX_REACH && wall_gap[a] != 0 {
                NO_WALL
            } else {
                wall_gap[a]
            };
            if within(gap) && hi_a.max(-lo_a).length_squared() >= s2 {
                return true;
            }
            offsets.any(grid, grid.cell_coords(cells[a].0), |_, linear| {
                let Some(&[lo_b, hi_b]) = boxes.get(slot[linear] as usize) else {
                    return false;
                };
                let bound = (hi_a - lo_b).max(hi_b - lo_a);
                bound.length_squared() >= s2
            })
        })
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.slot.capacity() * 4
            + self.cells.capacity() * std::mem::size_of::<(u32, bool)>()
            + self.wall_gap.capacity()
            + self.boxes.capacity() * std::mem::size_of::<[Vec3; 2]>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::Domain;
    use crate::grid::{NeighborLists, Neighbors};
    use crate::rng::SplitMix64;

    /// `x0` as the solver stores it.
    fn stored(x0: &[Vec3]) -> BuildPositions {
        let mut b = BuildPositions::default();
        b.set(Vec3::splat(-0.25), x0);
        b
    }

    /// Seeded generator of the tests ([`SplitMix64`]) with a point in a box.
    struct Rng(SplitMix64);
    impl Rng {
        fn new(seed: u64) -> Self {
            Self(SplitMix64::new(seed))
        }
        fn next(&mut self) -> Real {
            self.0.uniform()
        }
        fn vec(&mut self, lo: Vec3, hi: Vec3) -> Vec3 {
            Vec3::new(
                self.0.range(lo.x, hi.x),
                self.0.range(lo.y, hi.y),
                self.0.range(lo.z, hi.z),
            )
        }
    }

    /// Whether the Verlet lists of `x0` filtered at `x` are the exact lists of `x`.
    fn lists_exact(d: Domain, x0: &[Vec3], x: &[Vec3], s: &[Vec3], r: Real, skin: Real) -> bool {
        let mut grid = NeighborGrid::new(d, r + skin).unwrap();
        grid.update(x0);
        let mut sgrid = grid.clone();
        sgrid.update(s);
        let (mut f, mut b) = NeighborLists::build_verlet(&grid, x0, |_| 0, &[r], skin, &sgrid, s);
        Neighbors::filter_with_static(&mut f, &mut b, &d, x, |_| 0, &[r], s);
        let mut g = NeighborGrid::new(d, r).unwrap();
        g.update(x);
        let mut sg = g.clone();
        sg.update(s);
        let f0 = NeighborLists::build(&g, x, |_| r, x, |_| r, true);
        let b0 = NeighborLists::build(&sg, x, |_| r, s, |_| 0.0, false);
        let sorted = |mut v: Vec<u32>| {
            v.sort();
            v
        };
        (0..x.len()).all(|i| {
            sorted(f.of(i).to_vec()) == sorted(f0.of(i).to_vec())
                && sorted(b.of(i).to_vec()) == sorted(b0.of(i).to_vec())
        })
    }

    /// Points in grid order (as the step keeps them) and walls on the floor.
    fn setup(d: Domain, seed: u64, cell: Real) -> (Vec<Vec3>, Vec<Vec3>) {
        let mut rng = Rng::new(seed);
        let x: Vec<Vec3> = (0..1500).map(|_| rng.vec(d.min, d.max)).collect();
        let mut grid = NeighborGrid::new(d, cell).unwrap();
        grid.update(&x);
        let x = grid.order().iter().map(|&i| x[i as usize]).collect();
        let s = (0..400)
            .map(|_| rng.vec(d.min, Vec3::new(d.max.x, d.max.y, d.min.z + 0.03)))
            .collect();
        (x, s)
    }

    /// Whenever the check says the lists hold, they filter to the exact lists, for moves far
    /// beyond half the skin (translations, rotation, shear, noise), on an open and a periodic
    /// domain; and a uniform translation by 3 skins away from the walls keeps them.
    #[test]
    fn lists_hold_only_when_they_filter_to_exact_lists() {
        let open = Domain::new(Vec3::ZERO, Vec3::new(0.6, 0.5, 0.4));
        let (r, skin) = (0.08, 0.008);
        let mut held = 0;
        for d in [open, open.with_periodic([true, false, true])] {
            for seed in 1..4 {
                let (x0, s) = setup(d, seed, r + skin);
                let mut grid = NeighborGrid::new(d, r + skin).unwrap();
                grid.update(&x0);
                let mut sgrid = grid.clone();
                sgrid.update(&s);
                let mut check = RelativeDisplacement::new(&grid, &sgrid);
                let mut rng = Rng::new(seed + 10);
                let centre = (d.min + d.max) * 0.5;
                for trial in 0..40 {
                    let scale = skin * (0.2 + 3.0 * rng.next());
                    let dir = rng.vec(Vec3::splat(-1.0), Vec3::ONE).normalize();
                    let shear = skin * 2.0 * rng.next() / r;
                    let noise = skin * 0.3 * rng.next();
                    let x: Vec<Vec3> = x0
                        .iter()
                        .map(|&p| {
                            let q = p - centre;
                            let mv = match trial % 4 {
                                0 => dir * scale,
                                1 => Vec3::new(-q.y, q.x, 0.0) * (scale / 0.3),
                                2 => Vec3::X * (q.z * shear),
                                _ => dir * scale + rng.vec(-Vec3::ONE, Vec3::ONE) * noise,
                            };
                            d.wrap(p + mv).clamp(d.min, d.max)
                        })
                        .collect();
                    if check.lists_hold(&grid, &x, &stored(&x0), r, skin) {
                        held += 1;
                        assert!(
                            lists_exact(d, &x0, &x, &s, r, skin),
                            "lists said to hold but not exact (seed {seed}, trial {trial})"
                        );
                    }
                }
                // Without walls, a uniform translation keeps every pair.
                let x: Vec<Vec3> = x0.iter().map(|&p| p + Vec3::X * 3.0 * skin).collect();
                let mut no_walls = grid.clone();
                no_walls.update(&[]);
                let ok = RelativeDisplacement::new(&grid, &no_walls).lists_hold(
                    &grid,
                    &x,
                    &stored(&x0),
                    r,
                    skin,
                );
                assert!(
                    ok,
                    "a uniform translation of 3 skins held back ({d:?}, seed {seed})"
                );
            }
        }
        println!("{held} of 240 moves held");
        assert!(held > 20, "only {held} checks held");
    }

    /// Pair radius and skin of the single-box tests.
    const R: Real = 0.08;
    const SKIN: Real = 0.008;

    /// Seed 7's points in an open box (grid-ordered), their build grid and its check, with
    /// the walls of [`setup`].
    fn box_with_check() -> (Vec<Vec3>, NeighborGrid, RelativeDisplacement) {
        let d = Domain::new(Vec3::ZERO, Vec3::new(0.6, 0.5, 0.4));
        let (x0, s) = setup(d, 7, R + SKIN);
        let mut grid = NeighborGrid::new(d, R + SKIN).unwrap();
        grid.update(&x0);
        let mut sgrid = grid.clone();
        sgrid.update(&s);
        let check = RelativeDisplacement::new(&grid, &sgrid);
        (x0, grid, check)
    }

    /// Stored in single precision far from their origin, the build positions cannot resolve
    /// the skin: the check asks for a rebuild even without a move, instead of trusting them.
    #[test]
    fn positions_too_coarse_for_the_skin_ask_for_a_rebuild() {
        let (x0, grid, mut check) = box_with_check();
        let (r, skin) = (R, SKIN);
        assert!(check.lists_hold(&grid, &x0, &stored(&x0), r, skin));
        let mut far = BuildPositions::default();
        // f32 spacing at 1e5 m is 8 mm, so coordinates round by up to 4 mm, half the skin.
        far.set(Vec3::splat(-1.0e5), &x0);
        assert!(far.round > 0.25 * skin, "rounding {}", far.round);
        assert!(!check.lists_hold(&grid, &x0, &far, r, skin));
    }

    /// A displacement of one point by just over the skin, with the others still, is caught.
    #[test]
    fn one_point_moved_by_the_skin_is_caught() {
        let (x0, grid, mut check) = box_with_check();
        let (r, skin) = (R, SKIN);
        let mut x = x0.clone();
        x[700] += Vec3::Y * skin * 0.49;
        assert!(check.lists_hold(&grid, &x, &stored(&x0), r, skin));
        x[700] = x0[700] + Vec3::Y * skin * 1.01;
        assert!(!check.lists_hold(&grid, &x, &stored(&x0), r, skin));
    }

    /// A point whose only company within reach is a cell of static points, adjacent or two
    /// cells away: its pairs with them hold while it has moved less than the skin, towards
    /// them or not, and not once it has moved more.
    #[test]
    fn a_point_alone_with_walls_is_held_to_its_own_displacement() {
        let d = Domain::new(Vec3::ZERO, Vec3::new(0.5281, 0.2, 0.2));
        let (r, skin) = (0.08, 0.008);
        for cells_away in [1.0, 2.0] {
            let mut grid = NeighborGrid::new(d, r + skin).unwrap();
            let e = grid.min_cell_edge();
            let x0 = vec![Vec3::new((3.0 + cells_away) * e + 0.5 * e, 0.1, 0.1)];
            let walls = vec![Vec3::new(3.5 * e, 0.1, 0.1)];
            grid.update(&x0);
            let mut sgrid = grid.clone();
            sgrid.update(&walls);
            let mut check = RelativeDisplacement::new(&grid, &sgrid);
            for (moved, holds) in [(0.9, true), (1.01, false)] {
                for dir in [-Vec3::X, Vec3::Y] {
                    let x = vec![x0[0] + dir * (moved * skin)];
                    assert_eq!(
                        check.lists_hold(&grid, &x, &stored(&x0), r, skin),
                        holds,
                        "{cells_away} cells from the walls, moved {moved} skins along {dir}"
                    );
                }
            }
        }
    }

    /// Two slabs closing on each other across an empty column of cells (each moved by 0.6
    /// skins): the pairs that enter are in cells two apart, which a check of
    /// adjacent cells alone would miss.
    #[test]
    fn pairs_closing_across_an_empty_cell_are_caught() {
        // Six cells of just over `r + skin` along x.
        let d = Domain::new(Vec3::ZERO, Vec3::new(0.5281, 0.2, 0.2));
        let (r, skin) = (0.08, 0.008);
        let mut grid = NeighborGrid::new(d, r + skin).unwrap();
        let e = grid.min_cell_edge();
        assert!(e < r + 1.01 * skin);
        let mut x0 = Vec::new();
        for (px, side) in [
            (e - 0.01, 1.0),
            (2.0 * e - 2e-4, 1.0),
            (3.0 * e + 2e-4, -1.0),
        ] {
            for k in 0..8 {
                for l in 0..8 {
                    x0.push((
                        Vec3::new(px, 0.01 + 0.025 * k as Real, 0.01 + 0.025 * l as Real),
                        side,
                    ));
                }
            }
        }
        grid.update(&x0.iter().map(|p| p.0).collect::<Vec<_>>());
        let x0: Vec<(Vec3, Real)> = grid.order().iter().map(|&i| x0[i as usize]).collect();
        let (x0, side): (Vec<Vec3>, Vec<Real>) = x0.into_iter().unzip();
        grid.update(&x0);
        let mut no_walls = grid.clone();
        no_walls.update(&[]);
        let x: Vec<Vec3> = x0
            .iter()
            .zip(&side)
            .map(|(&p, &sd)| p + Vec3::X * (sd * 0.6 * skin))
            .collect();
        assert!(
            !lists_exact(d, &x0, &x, &[], r, skin),
            "the move must make new pairs"
        );
        let mut check = RelativeDisplacement::new(&grid, &no_walls);
        assert!(!check.lists_hold(&grid, &x, &stored(&x0), r, skin));
    }
}
