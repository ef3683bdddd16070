//! # sph-wavelet
//!
//! Refinement criteria of the paper (§4.1-4.3): the wavelet-transformed kinetic energy
//! (eqs 9-11) and the approximate distance field to the free surface (eq 12, Algorithm 1),
//! and the passes of the adaptive step (Algorithm 2) that split and merge by them, using the
//! conservative mechanics of [`sph_core::refine`].
//!
//! - [`criterion`]: pure functions over a neighbourhood view;
//! - [`refine`]: [`refine::AdaptivityConfig`] (validated plain data) and the passes
//!   "surface detection", "distance field", "wavelet energy" and "split/merge", added to a
//!   simulation by [`refine::install`];
//! - [`scenes`]: the timing scene of the overhead example and the `refine` benchmark.

#![warn(missing_docs)]

pub mod criterion;
pub mod refine;
pub mod scenes;

pub use refine::{AdaptivityConfig, EnergyThreshold, InterfaceThresholds, install};
