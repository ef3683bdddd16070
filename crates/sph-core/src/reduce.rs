//! Reductions whose result does not depend on the thread count: sums are taken over fixed
//! chunks in parallel and the chunk sums are added in chunk order, never by work stealing.

use crate::math::{Real, Vec3};
use rayon::prelude::*;

/// Chunk length of every deterministic reduction.
pub const CHUNK: usize = 4096;

/// `sum f(i)` for `i in 0..n`, chunked.
pub fn sum_idx(n: usize, f: impl Fn(usize) -> Real + Sync) -> Real {
    let chunks = n.div_ceil(CHUNK);
    let parts: Vec<Real> = (0..chunks)
        .into_par_iter()
        .map(|c| (c * CHUNK..((c + 1) * CHUNK).min(n)).map(&f).sum())
        .collect();
    parts.into_iter().sum()
}

/// `sum f(x)` over a slice, chunked.
pub fn sum<T: Sync>(xs: &[T], f: impl Fn(&T) -> Real + Sync) -> Real {
    sum_idx(xs.len(), |i| f(&xs[i]))
}

/// Vector `sum f(i)`, chunked.
pub fn sum_vec(n: usize, f: impl Fn(usize) -> Vec3 + Sync) -> Vec3 {
    let chunks = n.div_ceil(CHUNK);
    let parts: Vec<Vec3> = (0..chunks)
        .into_par_iter()
        .map(|c| (c * CHUNK..((c + 1) * CHUNK).min(n)).map(&f).sum())
        .collect();
    parts.into_iter().sum()
}

/// The first `i` in `0..n` with `pred(i)`, whatever the thread count. Fixed chunks are
/// scanned serially and the first chunk with a hit answers: rayon's `position_first` over
/// the items themselves pays its bookkeeping per item (1.3-1.6 ms for 118k items on two
/// threads, measured, against 0.1 ms for a chunked sum).
pub fn first_idx(n: usize, pred: impl Fn(usize) -> bool + Sync) -> Option<usize> {
    (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .find_map_first(|c| (c * CHUNK..((c + 1) * CHUNK).min(n)).find(|&i| pred(i)))
}

/// `max f(i)` (0 for empty input). Max is exact, so no chunking is needed for determinism.
pub fn max_idx(n: usize, f: impl Fn(usize) -> Real + Sync + Send) -> Real {
    (0..n).into_par_iter().map(f).reduce(|| 0.0, Real::max)
}
