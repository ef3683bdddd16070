//! The particle store: one structure of arrays that owns every per-particle column.
//!
//! **Invariant:** every column has the same length, and [`Particles::permute`],
//! [`Particles::retain`] and [`Particles::push`] are the only operations that reorder, remove
//! or add particles. Passes that need per-particle state of their own register an extra column
//! ([`Particles::register_column`]) instead of keeping a private array, so a Morton re-sort or a
//! split/merge can never leave a column behind.

use crate::math::{Real, Vec3};

/// A particle's identity, stable through sorting, splitting and merging (a split particle's
/// children and a merged particle get fresh ids).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ParticleId(pub u32);

impl std::fmt::Display for ParticleId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "#{}", self.0)
    }
}

/// The two particle scales of the paper (§4.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
#[repr(u8)]
pub enum Layer {
    /// Coarse particles: mass `m_L`, support `h_L`.
    #[default]
    Large = 0,
    /// Fine particles: mass `m_L / n`, support `h_L / cbrt(n)` (§4.4).
    Small = 1,
}

impl Layer {
    /// Both layers, in index order.
    pub const ALL: [Layer; 2] = [Layer::Large, Layer::Small];

    /// `0` for Large, `1` for Small.
    #[inline]
    pub fn index(self) -> usize {
        self as usize
    }

    /// The name used in output and scene files.
    pub fn name(self) -> &'static str {
        match self {
            Layer::Large => "large",
            Layer::Small => "small",
        }
    }
}

/// Handle of an extra per-particle column registered by a pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ColumnId(usize);

/// A column registered by a pass (wavelet energy, surface distance, colour field, ...).
#[derive(Clone, Debug)]
struct ExtraColumn {
    name: &'static str,
    default: Real,
    data: Vec<Real>,
}

/// One particle to add, for [`Particles::push`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewParticle {
    /// Position (m).
    pub x: Vec3,
    /// Velocity (m/s).
    pub v: Vec3,
    /// Mass (kg).
    pub mass: Real,
    /// Scale layer.
    pub layer: Layer,
    /// Material index (0 for single-fluid scenes).
    pub material: u16,
    /// Initial density (kg/m^3); the next density pass overwrites it.
    pub density: Real,
}

/// Structure-of-arrays particle store.
///
/// The columns are public for reading and for writing values in place; change their lengths
/// only through the methods of this type.
#[derive(Clone, Debug, Default)]
pub struct Particles {
    /// Positions (m).
    pub x: Vec<Vec3>,
    /// Velocities (m/s).
    pub v: Vec<Vec3>,
    /// Accelerations of the current step (m/s^2).
    pub a: Vec<Vec3>,
    /// Masses (kg). Per particle, so that a merge of fewer than `n` particles conserves mass.
    pub mass: Vec<Real>,
    /// Densities (kg/m^3), eq 4.
    pub density: Vec<Real>,
    /// Pressures (Pa), eq 13.
    pub pressure: Vec<Real>,
    /// Scale layers; a layer fixes the support radius `h`.
    pub layer: Vec<Layer>,
    /// Material indices.
    pub material: Vec<u16>,
    /// Stable identities.
    pub id: Vec<ParticleId>,
    extra: Vec<ExtraColumn>,
    next_id: u32,
}

impl Particles {
    /// An empty store.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of particles.
    #[inline]
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// `true` when there are no particles.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Adds one particle and returns its fresh id. Extra columns get their default value.
    pub fn push(&mut self, p: NewParticle) -> ParticleId {
        let id = ParticleId(self.next_id);
        self.next_id += 1;
        self.x.push(p.x);
        self.v.push(p.v);
        self.a.push(Vec3::ZERO);
        self.mass.push(p.mass);
        self.density.push(p.density);
        self.pressure.push(0.0);
        self.layer.push(p.layer);
        self.material.push(p.material);
        self.id.push(id);
        for c in &mut self.extra {
            c.data.push(c.default);
        }
        id
    }

    /// Registers an extra column filled with `default`, or returns the existing one of that
    /// name.
    pub fn register_column(&mut self, name: &'static str, default: Real) -> ColumnId {
        if let Some(i) = self.extra.iter().position(|c| c.name == name) {
            return ColumnId(i);
        }
        self.extra.push(ExtraColumn {
            name,
            default,
            data: vec![default; self.len()],
        });
        ColumnId(self.extra.len() - 1)
    }

    /// The column registered under `name`, if any.
    pub fn find_column(&self, name: &str) -> Option<ColumnId> {
        self.extra.iter().position(|c| c.name == name).map(ColumnId)
    }

    /// Names of the extra columns, in registration order.
    pub fn column_names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.extra.iter().map(|c| c.name)
    }

    /// Values of an extra column.
    pub fn column(&self, c: ColumnId) -> &[Real] {
        &self.extra[c.0].data
    }

    /// Mutable values of an extra column.
    pub fn column_mut(&mut self, c: ColumnId) -> &mut [Real] {
        &mut self.extra[c.0].data
    }

    /// Copies the extra-column values of particle `from` to particle `to` (a split's children
    /// and a merged particle inherit their parent's criteria until the next evaluation).
    pub fn copy_extra_columns(&mut self, from: usize, to: usize) {
        for c in &mut self.extra {
            c.data[to] = c.data[from];
        }
    }

    /// Reorders every column so that new index `k` holds old particle `order[k]`.
    ///
    /// `order` must be a permutation of `0..len()`.
    pub fn permute(&mut self, order: &[u32]) {
        debug_assert_eq!(order.len(), self.len());
        fn apply<T: Copy + Send + Sync>(col: &mut Vec<T>, order: &[u32]) {
            use rayon::prelude::*;
            let next: Vec<T> = order.par_iter().map(|&i| col[i as usize]).collect();
            *col = next;
        }
        apply(&mut self.x, order);
        apply(&mut self.v, order);
        apply(&mut self.a, order);
        apply(&mut self.mass, order);
        apply(&mut self.density, order);
        apply(&mut self.pressure, order);
        apply(&mut self.layer, order);
        apply(&mut self.material, order);
        apply(&mut self.id, order);
        for c in &mut self.extra {
            apply(&mut c.data, order);
        }
    }

    /// Removes every particle whose `keep` flag is false, preserving the order of the rest.
    pub fn retain(&mut self, keep: &[bool]) {
        debug_assert_eq!(keep.len(), self.len());
        fn apply<T: Copy>(col: &mut Vec<T>, keep: &[bool]) {
            let mut k = keep.iter();
            col.retain(|_| *k.next().unwrap());
        }
        apply(&mut self.x, keep);
        apply(&mut self.v, keep);
        apply(&mut self.a, keep);
        apply(&mut self.mass, keep);
        apply(&mut self.density, keep);
        apply(&mut self.pressure, keep);
        apply(&mut self.layer, keep);
        apply(&mut self.material, keep);
        apply(&mut self.id, keep);
        for c in &mut self.extra {
            apply(&mut c.data, keep);
        }
    }

    /// Total mass, summed in index order.
    pub fn total_mass(&self) -> Real {
        crate::reduce::sum(&self.mass, |m| *m)
    }

    /// Total linear momentum, summed in fixed chunks (independent of the thread count).
    pub fn total_momentum(&self) -> Vec3 {
        crate::reduce::sum_vec(self.len(), |i| self.v[i] * self.mass[i])
    }

    /// Total kinetic energy `sum 1/2 m |v|^2` (J).
    pub fn kinetic_energy(&self) -> Real {
        crate::reduce::sum_idx(self.len(), |i| {
            0.5 * self.mass[i] * self.v[i].length_squared()
        })
    }

    /// Number of particles in each layer, `[large, small]`.
    pub fn count_per_layer(&self) -> [usize; 2] {
        let small = self.layer.iter().filter(|l| **l == Layer::Small).count();
        [self.len() - small, small]
    }

    /// The index of the one layer every particle is in (0 for no particles), or `None` when
    /// both layers are present.
    pub fn only_layer(&self) -> Option<usize> {
        match self.count_per_layer() {
            [_, 0] => Some(0),
            [0, _] => Some(1),
            _ => None,
        }
    }

    /// `true` when every particle is in one layer and has one mass: the pair loops then take
    /// the neighbours' mass from the particle itself instead of loading it per neighbour (the
    /// same values, so the same bits).
    pub fn one_layer_one_mass(&self) -> bool {
        let m = self.mass.first().copied().unwrap_or(0.0);
        self.count_per_layer().contains(&0) && self.mass.iter().all(|&x| x == m)
    }

    /// Index of the particle with id `id` (linear search).
    pub fn index_of(&self, id: ParticleId) -> Option<usize> {
        self.id.iter().position(|x| *x == id)
    }

    /// Bytes held by the columns (capacity, not length).
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        self.x.capacity() * size_of::<Vec3>() * 3
            + self.mass.capacity() * size_of::<Real>() * 3
            + self.layer.capacity() * size_of::<Layer>()
            + self.material.capacity() * size_of::<u16>()
            + self.id.capacity() * size_of::<ParticleId>()
            + self
                .extra
                .iter()
                .map(|c| c.data.capacity() * size_of::<Real>())
                .sum::<usize>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn store(n: usize) -> Particles {
        let mut p = Particles::new();
        for i in 0..n {
            p.push(NewParticle {
                x: Vec3::splat(i as Real),
                v: Vec3::X * i as Real,
                mass: 1.0 + i as Real,
                layer: if i % 2 == 0 {
                    Layer::Large
                } else {
                    Layer::Small
                },
                material: i as u16,
                density: 1000.0,
            });
        }
        p
    }

    /// Every column, extra ones included, follows a permutation (keyed on the particle id).
    #[test]
    fn permute_moves_every_column() {
        let mut p = store(7);
        let c = p.register_column("tag", -1.0);
        for i in 0..p.len() {
            p.column_mut(c)[i] = 10.0 * i as Real;
        }
        let order: Vec<u32> = vec![3, 1, 6, 0, 2, 5, 4];
        p.permute(&order);
        for (k, &o) in order.iter().enumerate() {
            let old = p.id[k].0 as usize;
            assert_eq!(old, o as usize);
            assert_eq!(p.x[k], Vec3::splat(old as Real));
            assert_eq!(p.v[k], Vec3::X * old as Real);
            assert_eq!(p.mass[k], 1.0 + old as Real);
            assert_eq!(p.material[k], old as u16);
            assert_eq!(p.layer[k] == Layer::Small, old % 2 == 1);
            assert_eq!(p.column(c)[k], 10.0 * old as Real);
        }
    }

    #[test]
    fn retain_compacts_every_column_and_push_fills_extra() {
        let mut p = store(5);
        let c = p.register_column("tag", 7.0);
        p.retain(&[true, false, true, false, true]);
        assert_eq!(p.len(), 3);
        assert_eq!(p.id, vec![ParticleId(0), ParticleId(2), ParticleId(4)]);
        assert_eq!(p.column(c).len(), 3);
        let id = p.push(NewParticle {
            x: Vec3::ZERO,
            v: Vec3::ZERO,
            mass: 1.0,
            layer: Layer::Large,
            material: 0,
            density: 1.0,
        });
        assert_eq!(id, ParticleId(5), "ids are never reused");
        assert_eq!(p.column(c)[3], 7.0);
        assert_eq!(p.register_column("tag", 0.0), c);
    }
}
