//! Integration tests.

// Stability stress suite of issue #6: CFL sweep, impacts, long run, refinement storm,
// disorder, extreme parameters, and the state after a failed step.
mod stability;
