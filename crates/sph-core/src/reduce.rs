//! Reductions whose result does not depend on the thread count: sums are taken over fixed
//! chunks in parallel and the chunk sums are added in chunk order, never by work stealing.

use crate::math::{Real, Vec3};
use rayon::prelude::*;

/// Chunk length of every deterministic reduction.
pub const CHUNK: usize = 4096;

/// The fixed chunks of `0..n`, in order: every reduction here works on these, so its result
/// does not depend on how rayon splits the work.
fn chunks(n: usize) -> impl IndexedParallelIterator<Item = std::ops::Range<usize>> {
    (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(move |c| c * CHUNK..((c + 1) * CHUNK).min(n))
}

/// `sum f(i)` for `i in 0..n`, chunked.
pub fn sum_idx(n: usize, f: impl Fn(usize) -> Real + Sync) -> Real {
    let parts: Vec<Real> = chunks(n).map(|r| r.map(&f).sum()).collect();
    parts.into_iter().sum()
}

/// `sum f(x)` over a slice, chunked.
pub fn sum<T: Sync>(xs: &[T], f: impl Fn(&T) -> Real + Sync) -> Real {
    sum_idx(xs.len(), |i| f(&xs[i]))
}

/// Vector `sum f(i)`, chunked.
pub fn sum_vec(n: usize, f: impl Fn(usize) -> Vec3 + Sync) -> Vec3 {
    let parts: Vec<Vec3> = chunks(n).map(|r| r.map(&f).sum()).collect();
    parts.into_iter().sum()
}

/// The first `i` in `0..n` with `pred(i)`, whatever the thread count. Fixed chunks are
/// scanned serially and the first chunk with a hit answers: rayon's `position_first` over
/// the items themselves pays its bookkeeping per item (1.3-1.6 ms for 118k items on two
/// threads, measured, against 0.1 ms for a chunked sum).
pub fn first_idx(n: usize, pred: impl Fn(usize) -> bool + Sync) -> Option<usize> {
    chunks(n).find_map_first(|mut r| r.find(|&i| pred(i)))
}

/// `(sum a, max b)` over `(a, b) = f(i)` for `i in 0..n` in one pass: the sum chunked as
/// [`sum_idx`] (the same bits), the max exact (0 for empty input, as [`max_idx`]).
pub fn sum_and_max_idx(n: usize, f: impl Fn(usize) -> (Real, Real) + Sync) -> (Real, Real) {
    let parts: Vec<(Real, Real)> = chunks(n)
        .map(|r| {
            r.map(&f)
                .fold((0.0, 0.0), |(s, m), (a, b)| (s + a, Real::max(m, b)))
        })
        .collect();
    parts
        .into_iter()
        .fold((0.0, 0.0), |(s, m), (a, b)| (s + a, m.max(b)))
}

/// `max f(i)` (0 for empty input). Max is exact, so no chunking is needed for determinism.
pub fn max_idx(n: usize, f: impl Fn(usize) -> Real + Sync + Send) -> Real {
    (0..n).into_par_iter().map(f).reduce(|| 0.0, Real::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool")
            .install(f)
    }

    /// The first hit in index order for any thread count, hits at chunk edges included.
    #[test]
    fn first_idx_is_the_first_hit_whatever_the_threads() {
        let n = 5 * CHUNK + 17;
        for hits in [
            vec![],
            vec![0],
            vec![CHUNK - 1, 3],
            vec![2 * CHUNK, n - 1],
            vec![n - 1],
        ] {
            let want = hits.iter().copied().min();
            for threads in [1, 2, 4] {
                let got = in_pool(threads, || first_idx(n, |i| hits.contains(&i)));
                assert_eq!(got, want, "hits {hits:?}, {threads} threads");
            }
        }
        assert_eq!(first_idx(0, |_| true), None);
    }

    /// The fused sum and max give the bits of `sum_idx` and `max_idx`.
    #[test]
    fn sum_and_max_give_the_bits_of_the_separate_reductions() {
        let n = 3 * CHUNK + 101;
        let f = |i: usize| {
            (
                (i as Real * 0.37).sin() * 1e-3,
                (i as Real * 0.11).cos() - 0.5,
            )
        };
        for threads in [1, 2, 4] {
            let (s, m) = in_pool(threads, || sum_and_max_idx(n, f));
            assert_eq!(s.to_bits(), sum_idx(n, |i| f(i).0).to_bits());
            assert_eq!(m.to_bits(), max_idx(n, |i| f(i).1).to_bits());
        }
        assert_eq!(sum_and_max_idx(0, f), (0.0, 0.0));
    }
}
