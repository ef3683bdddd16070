//! Runtime choice of the widest vector instructions the CPU has, for the hot pair loops.
//!
//! The crate is compiled for baseline x86-64 (two `f64` lanes, SSE2) so that it runs on any
//! x86-64 machine. [`vectorised`] runs a piece of work inside a function compiled for AVX-512 or
//! AVX2 when the CPU has them (checked once, then cached by the standard library), so the
//! loops it inlines use eight or four lanes. The vector width changes no result:
//! every lane does the same IEEE operations in the same order, and Rust never fuses a multiply
//! and an add on its own, so the bits are those of the baseline build.
//!
//! The work must be the body of a parallel task (one call per rayon job), not a function that
//! spawns jobs: the jobs' bodies are separate functions, compiled for the baseline.

/// A piece of work to compile for the widest vector instructions: [`Vectorised::run`] must be
/// `#[inline(always)]`, so that its body, and the loops it inlines, are compiled inside the
/// wide function (a closure would stay a separate function, compiled for the baseline).
pub trait Vectorised {
    /// What the work returns.
    type Output;
    /// Does the work.
    fn run(self) -> Self::Output;
}

/// Runs `work` compiled for the widest instruction set available (see the module docs).
#[inline(always)]
#[allow(unsafe_code)]
pub fn vectorised<W: Vectorised>(work: W) -> W::Output {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512vl")
            && std::arch::is_x86_feature_detected!("avx512bw")
            && std::arch::is_x86_feature_detected!("avx512dq")
        {
            // SAFETY: the CPU supports every feature the function is compiled for (checked
            // on the lines above).
            return unsafe { avx512(work) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: as above, for AVX2.
            return unsafe { avx2(work) };
        }
    }
    work.run()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq")]
fn avx512<W: Vectorised>(work: W) -> W::Output {
    work.run()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn avx2<W: Vectorised>(work: W) -> W::Output {
    work.run()
}

/// A per-particle computation for [`par_map`]: [`ParticleMap::at`] must be
/// `#[inline(always)]` (see [`Vectorised`]).
pub trait ParticleMap: Sync {
    /// The value computed for one particle.
    type Out: Send;
    /// The value of particle `i`.
    fn at(&self, i: usize) -> Self::Out;
}

/// Particles per parallel block of [`par_map`].
const MAP_BLOCK: usize = 256;

/// One block of [`par_map`]: `out[k] = map.at(start + k)`.
struct MapBlock<'a, M: ParticleMap> {
    map: &'a M,
    start: usize,
    out: &'a mut [M::Out],
}

impl<M: ParticleMap> Vectorised for MapBlock<'_, M> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        for (k, o) in self.out.iter_mut().enumerate() {
            *o = self.map.at(self.start + k);
        }
    }
}

/// `out[i] = map.at(i)` for every `i`, in parallel blocks, each [`vectorised`]. Each value
/// depends on `i` only, so the result does not depend on the thread count.
pub fn par_map<M: ParticleMap>(map: &M, out: &mut [M::Out]) {
    use rayon::prelude::*;
    out.par_chunks_mut(MAP_BLOCK)
        .enumerate()
        .for_each(|(b, out)| {
            vectorised(MapBlock {
                map,
                start: b * MAP_BLOCK,
                out,
            })
        });
}

#[cfg(test)]
mod tests {
    use super::{Vectorised, vectorised};

    struct Body<'a>(&'a [f64]);

    impl Vectorised for Body<'_> {
        type Output = Vec<f64>;
        #[inline(always)]
        fn run(self) -> Vec<f64> {
            self.0
                .iter()
                .map(|&v| (v * v + 0.1).sqrt() / (v + 2.0))
                .collect()
        }
    }

    /// The vector build gives the bits of the scalar one on a loop the compiler vectorises.
    #[test]
    fn same_bits_as_scalar() {
        let x: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.37).sin() + 1.5).collect();
        assert_eq!(vectorised(Body(&x)), Body(&x).run());
    }
}
