//! # sph-wavelet
//!
//! Refinement criteria of the paper (§4.1-4.3): the wavelet-transformed kinetic energy
//! (eqs 9-11) and the approximate distance field to the free surface (eq 12, Algorithm 1).
