//! Scalar and vector types. Nothing else in the workspace names `f64` or a concrete vector
//! type for simulation state: change the precision here and nowhere else.
//!
//! The choice is `f64`. On this kind of machine the pair loops are latency-bound rather than
//! bandwidth-bound, so `f64` costs little next to `f32`, while it keeps mass, momentum and
//! long hydrostatic runs (50,000 steps) exact to far below the tolerances the tests check.

/// The floating-point type of every simulated quantity.
pub type Real = f64;

/// A 3-D vector of [`Real`].
pub type Vec3 = glam::DVec3;

/// Number of spatial dimensions.
pub const DIM: usize = 3;

/// pi in [`Real`].
pub const PI: Real = std::f64::consts::PI;
