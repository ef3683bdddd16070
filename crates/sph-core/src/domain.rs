//! The simulation box: bounds and per-axis periodicity.

use crate::math::Vec3;

/// An axis-aligned box. Along a periodic axis particles wrap around and pairs use the
/// minimum-image separation; along a non-periodic axis a particle that leaves the box is
/// removed and counted (never advanced to NaN).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Domain {
    /// Lower corner (m).
    pub min: Vec3,
    /// Upper corner (m).
    pub max: Vec3,
    /// Periodicity of x, y, z.
    pub periodic: [bool; 3],
}

impl Domain {
    /// A non-periodic box.
    pub fn new(min: Vec3, max: Vec3) -> Self {
        Self {
            min,
            max,
            periodic: [false; 3],
        }
    }

    /// The same box with the given periodic axes.
    pub fn with_periodic(mut self, periodic: [bool; 3]) -> Self {
        self.periodic = periodic;
        self
    }

    /// Edge lengths.
    pub fn size(&self) -> Vec3 {
        self.max - self.min
    }

    /// Separation `xi - xj`, by minimum image along periodic axes.
    ///
    /// Positions are wrapped into the box, so `|xi - xj| < L` per axis and one shift by `L`
    /// is the whole minimum image: two compares instead of a division and a `round` (which
    /// was 13 % of an adaptive dam-break step, measured with perf).
    #[inline]
    pub fn separation(&self, xi: Vec3, xj: Vec3) -> Vec3 {
        let mut d = xi - xj;
        if self.periodic != [false; 3] {
            let l = self.size();
            for k in 0..3 {
                if self.periodic[k] {
                    let half = 0.5 * l[k];
                    if d[k] >= half {
                        d[k] -= l[k];
                    } else if d[k] <= -half {
                        d[k] += l[k];
                    }
                }
            }
        }
        d
    }

    /// [`Domain::separation`] with the periodicity test hoisted out of the pair loop: a pass
    /// checks [`Domain::is_periodic`] once and calls the matching variant. With `PERIODIC =
    /// false` it is `xi - xj`, which is what `separation` returns for a non-periodic box.
    #[inline(always)]
    pub fn separation_as<const PERIODIC: bool>(&self, xi: Vec3, xj: Vec3) -> Vec3 {
        if PERIODIC {
            self.separation(xi, xj)
        } else {
            xi - xj
        }
    }

    /// Whether any axis is periodic.
    #[inline]
    pub fn is_periodic(&self) -> bool {
        self.periodic != [false; 3]
    }

    /// Wraps a position into the box along periodic axes.
    #[inline]
    pub fn wrap(&self, mut x: Vec3) -> Vec3 {
        if !self.is_periodic() {
            return x;
        }
        let l = self.size();
        for k in 0..3 {
            if self.periodic[k] {
                x[k] = self.min[k] + (x[k] - self.min[k]).rem_euclid(l[k]);
            }
        }
        x
    }

    /// Whether `x` lies inside the box along every non-periodic axis.
    #[inline]
    pub fn contains(&self, x: Vec3) -> bool {
        if !self.is_periodic() {
            return x.cmpge(self.min).all() && x.cmple(self.max).all();
        }
        (0..3).all(|k| self.periodic[k] || (x[k] >= self.min[k] && x[k] <= self.max[k]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_image_and_wrap() {
        let d =
            Domain::new(Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0)).with_periodic([true, false, true]);
        let s = d.separation(Vec3::new(0.05, 0.1, 2.9), Vec3::new(0.95, 1.9, 0.1));
        assert!((s - Vec3::new(0.1, -1.8, -0.2)).length() < 1e-12);
        let w = d.wrap(Vec3::new(1.25, 5.0, -0.5));
        assert!((w - Vec3::new(0.25, 5.0, 2.5)).length() < 1e-12);
        assert!(d.contains(Vec3::new(7.0, 1.0, -4.0)));
        assert!(!d.contains(Vec3::new(0.5, 2.1, 1.0)));
    }
}
