//! Runtime choice of the widest vector instructions the CPU has, for the hot pair loops.
//!
//! The crate is compiled for baseline x86-64 (two `f64` lanes, SSE2) so that it runs on any
//! x86-64 machine. [`vectorised`] runs a piece of work inside a function compiled for AVX-512 or
//! AVX2 with FMA when the CPU has them (checked once, then cached by the standard library), so
//! the loops it inlines use eight or four lanes. The vector width changes no result:
//! every lane does the same IEEE operations in the same order, and Rust never fuses a multiply
//! and an add on its own, so the bits are those of the baseline build.
//!
//! The work must be the body of a parallel task (one call per rayon job), not a function that
//! spawns jobs: the jobs' bodies are separate functions, compiled for the baseline.
//!
//! Loops the compiler does not vectorise on its own (pair sums into register accumulators:
//! LLVM's superword vectoriser starts from stores) take four lanes explicitly: the work gets a
//! [`Simd`] token, whose [`Simd::V`] is four `Real` lanes held in one AVX register where the CPU
//! has AVX ([`Avx`]) and an array elsewhere ([`Portable`]). Every lane operation is the IEEE
//! operation of the scalar code, so both give the same bits; a fused multiply-add is only ever
//! the explicit [`Lanes4::mul_add`] (`f64::mul_add` lane by lane on the array, one `vfmadd`
//! on AVX: the same single rounding).

use crate::math::{Real, Vec3};
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A piece of work to compile for the widest vector instructions: [`Vectorised::run`] must be
/// `#[inline(always)]`, so that its body, and the loops it inlines, are compiled inside the
/// wide function (a closure would stay a separate function, compiled for the baseline).
pub trait Vectorised {
    /// What the work returns.
    type Output;
    /// Does the work; `s` makes the lanes of this instruction set.
    fn run<S: Simd>(self, s: S) -> Self::Output;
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
            && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU supports every feature the function is compiled for (checked
            // on the lines above).
            return unsafe { avx512(work) };
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: as above, for AVX2 and FMA.
            return unsafe { avx2(work) };
        }
    }
    work.run(Portable)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq,fma")]
fn avx512<W: Vectorised>(work: W) -> W::Output {
    // AVX-512 includes AVX (checked by the caller).
    work.run(Avx(()))
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn avx2<W: Vectorised>(work: W) -> W::Output {
    // AVX2 includes AVX; FMA checked by the caller.
    work.run(Avx(()))
}

/// Makes four-lane values ([`Simd::V`]) of one instruction set; handed to [`Vectorised::run`].
pub trait Simd: Copy + Send + Sync {
    /// Four `Real` lanes.
    type V: Lanes4;
    /// Every lane `v`.
    fn splat(self, v: Real) -> Self::V;
    /// Lane `l` is `a[l]`.
    fn load(self, a: [Real; 4]) -> Self::V;
    /// `o - p[j]` for the four `j` of `idx`, one vector per component: lane `l` of vector `k`
    /// is component `k` of `o - p[idx[l]]` (the IEEE subtraction of the scalar code).
    #[inline(always)]
    fn differences(self, o: Vec3, p: &[Vec3], idx: &[u32; 4]) -> [Self::V; 3] {
        let d = idx.map(|j| o - p[j as usize]);
        [
            self.load(d.map(|v| v.x)),
            self.load(d.map(|v| v.y)),
            self.load(d.map(|v| v.z)),
        ]
    }
    /// The entries `idx[k]` whose bit `k` of `keep` (eight bits) is set, in order, first (a
    /// left-pack, or stream compaction, of eight indices), and their number; the entries past
    /// them are unspecified.
    #[inline(always)]
    fn compress(self, idx: &[u32; 8], keep: u32) -> ([u32; 8], usize) {
        let mut out = [0; 8];
        let mut n = 0;
        for (k, &j) in idx.iter().enumerate() {
            // Branch-free: a rejected entry is overwritten by the next.
            out[n] = j;
            n += (keep >> k) as usize & 1;
        }
        (out, n)
    }
}

/// Per 8-bit mask, the positions of its set bits in order, three bits each (lowest first),
/// and from bit 24 their number: the permutation of [`Simd::compress`] and its count (the
/// baseline build has no `popcnt`; `count_ones` there took 23 % of a list build's
/// instructions).
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
const COMPRESS: [u32; 256] = {
    let mut table = [0; 256];
    let mut mask = 0;
    while mask < 256 {
        let (mut packed, mut n, mut k) = (0u32, 0, 0);
        while k < 8 {
            if (mask >> k) & 1 == 1 {
                packed |= (k as u32) << (3 * n);
                n += 1;
            }
            k += 1;
        }
        table[mask] = packed | (n << 24);
        mask += 1;
    }
    table
};

/// Four `Real` lanes, each operation the scalar IEEE operation lane by lane.
pub trait Lanes4:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// Square root of each lane.
    fn sqrt(self) -> Self;
    /// `self * a + b` with one rounding, lane by lane.
    fn mul_add(self, a: Self, b: Self) -> Self;
    /// `self.max(o)` lane by lane (as `Real::max` where neither is NaN).
    fn max(self, o: Self) -> Self;
    /// `self.min(o)` lane by lane (as `Real::min` where neither is NaN).
    fn min(self, o: Self) -> Self;
    /// `if a < b { t } else { f }` lane by lane (a select, not a branch).
    fn lt_select(a: Self, b: Self, t: Self, f: Self) -> Self;
    /// Bit `l` set where lane `l` of `a` is less than that of `b` (false for NaN).
    fn lt_mask(a: Self, b: Self) -> u32;
    /// Bit `l` set where lane `l` has its sign bit set (`-0` included).
    fn sign_mask(self) -> u32;
    /// `if m.is_sign_negative() { t } else { f }` lane by lane (`-0` included).
    fn sign_select(m: Self, t: Self, f: Self) -> Self;
    /// `|self|` lane by lane (the sign bit cleared, as `Real::abs`).
    fn abs(self) -> Self;
    /// The lanes.
    fn to_array(self) -> [Real; 4];
    /// `(l0 + l1) + (l2 + l3)`: the partial sums of the lanes added in a fixed order.
    #[inline(always)]
    fn total(self) -> Real {
        let a = self.to_array();
        (a[0] + a[1]) + (a[2] + a[3])
    }
}

/// The lanes as an array: any CPU.
#[derive(Clone, Copy, Debug)]
pub struct Portable;

/// Four lanes in an array ([`Portable`]).
#[derive(Clone, Copy, Debug)]
pub struct P4([Real; 4]);

impl Simd for Portable {
    type V = P4;
    #[inline(always)]
    fn splat(self, v: Real) -> P4 {
        P4([v; 4])
    }
    #[inline(always)]
    fn load(self, a: [Real; 4]) -> P4 {
        P4(a)
    }
}

/// A lane-by-lane binary operator of [`P4`].
macro_rules! p4_binary {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for P4 {
            type Output = P4;
            #[inline(always)]
            fn $f(self, o: P4) -> P4 {
                let (a, b) = (self.0, o.0);
                P4([a[0] $op b[0], a[1] $op b[1], a[2] $op b[2], a[3] $op b[3]])
            }
        }
    };
}
p4_binary!(Add, add, +);
p4_binary!(Sub, sub, -);
p4_binary!(Mul, mul, *);
p4_binary!(Div, div, /);

impl Neg for P4 {
    type Output = P4;
    #[inline(always)]
    fn neg(self) -> P4 {
        let a = self.0;
        P4([-a[0], -a[1], -a[2], -a[3]])
    }
}

impl P4 {
    /// `f` lane by lane.
    #[inline(always)]
    fn zip(self, o: P4, f: impl Fn(Real, Real) -> Real) -> P4 {
        let (a, b) = (self.0, o.0);
        P4([f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])])
    }
}

impl Lanes4 for P4 {
    #[inline(always)]
    fn sqrt(self) -> P4 {
        self.zip(self, |a, _| a.sqrt())
    }
    #[inline(always)]
    fn mul_add(self, a: P4, b: P4) -> P4 {
        let (x, y, z) = (self.0, a.0, b.0);
        P4(std::array::from_fn(|l| x[l].mul_add(y[l], z[l])))
    }
    #[inline(always)]
    fn max(self, o: P4) -> P4 {
        self.zip(o, Real::max)
    }
    #[inline(always)]
    fn min(self, o: P4) -> P4 {
        self.zip(o, Real::min)
    }
    #[inline(always)]
    fn lt_select(a: P4, b: P4, t: P4, f: P4) -> P4 {
        let lane = |l: usize| if a.0[l] < b.0[l] { t.0[l] } else { f.0[l] };
        P4([lane(0), lane(1), lane(2), lane(3)])
    }
    #[inline(always)]
    fn lt_mask(a: P4, b: P4) -> u32 {
        (0..4).map(|l| u32::from(a.0[l] < b.0[l]) << l).sum()
    }
    #[inline(always)]
    fn sign_mask(self) -> u32 {
        (0..4)
            .map(|l| u32::from(self.0[l].is_sign_negative()) << l)
            .sum()
    }
    #[inline(always)]
    fn sign_select(m: P4, t: P4, f: P4) -> P4 {
        let lane = |l: usize| {
            if m.0[l].is_sign_negative() {
                t.0[l]
            } else {
                f.0[l]
            }
        };
        P4([lane(0), lane(1), lane(2), lane(3)])
    }
    #[inline(always)]
    fn abs(self) -> P4 {
        let a = self.0;
        P4([a[0].abs(), a[1].abs(), a[2].abs(), a[3].abs()])
    }
    #[inline(always)]
    fn to_array(self) -> [Real; 4] {
        self.0
    }
}

/// The lanes in one AVX register. Only [`vectorised`] makes this token, after checking that
/// the CPU has AVX2 and FMA (AVX-512 includes both), and an [`A4`] can only be made through
/// it: every `A4` or `Avx` operation (an AVX, AVX2 or FMA instruction) runs on a CPU that has
/// it.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub struct Avx(());

/// Four lanes in an AVX register ([`Avx`]).
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub struct A4(std::arch::x86_64::__m256d);

#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod avx_lanes {
    //! SAFETY (every `unsafe` block below): an [`A4`] or an [`Avx`] exists only on a CPU with
    //! AVX2 and FMA (see [`Avx`]), and the intrinsics need nothing else; the loads and stores
    //! read and write exactly the arrays named (`compress`: eight `u32`, 32 bytes).
    use super::{A4, Avx, COMPRESS, Lanes4, Real, Simd, Vec3};
    use std::arch::x86_64::*;
    use std::ops::{Add, Div, Mul, Neg, Sub};

    impl Simd for Avx {
        type V = A4;
        #[inline(always)]
        fn splat(self, v: Real) -> A4 {
            A4(unsafe { _mm256_set1_pd(v) })
        }
        #[inline(always)]
        fn load(self, a: [Real; 4]) -> A4 {
            A4(unsafe { _mm256_loadu_pd(a.as_ptr()) })
        }
        /// Each point in one masked load of its three components (a scalar load per
        /// component, and the shuffles that build the lanes, took about twice the
        /// instructions), then a 4 x 3 transpose and one subtraction per component.
        #[inline(always)]
        fn differences(self, o: Vec3, p: &[Vec3], idx: &[u32; 4]) -> [A4; 3] {
            // `Vec3` is `#[repr(C)] { x, y, z }` of `f64` (checked below): the mask reads
            // exactly the three components of `p[j]`, never past them.
            const _: () = assert!(std::mem::size_of::<Vec3>() == 24);
            unsafe {
                let mask = _mm256_setr_epi64x(-1, -1, -1, 0);
                let row = |j: u32| _mm256_maskload_pd(p[j as usize].as_ref().as_ptr(), mask);
                let (r0, r1, r2, r3) = (row(idx[0]), row(idx[1]), row(idx[2]), row(idx[3]));
                // [x0 x1 z0 z1], [y0 y1 0 0], [x2 x3 z2 z3], [y2 y3 0 0].
                let (a, b) = (_mm256_unpacklo_pd(r0, r1), _mm256_unpackhi_pd(r0, r1));
                let (c, d) = (_mm256_unpacklo_pd(r2, r3), _mm256_unpackhi_pd(r2, r3));
                let x = _mm256_permute2f128_pd::<0x20>(a, c);
                let y = _mm256_permute2f128_pd::<0x20>(b, d);
                let z = _mm256_permute2f128_pd::<0x31>(a, c);
                [
                    A4(_mm256_sub_pd(_mm256_set1_pd(o.x), x)),
                    A4(_mm256_sub_pd(_mm256_set1_pd(o.y), y)),
                    A4(_mm256_sub_pd(_mm256_set1_pd(o.z), z)),
                ]
            }
        }
        /// One permutation of the eight indices (`vpermd`, AVX2), its lanes the three-bit
        /// fields of [`COMPRESS`].
        #[inline(always)]
        fn compress(self, idx: &[u32; 8], keep: u32) -> ([u32; 8], usize) {
            let table = COMPRESS[(keep & 0xff) as usize];
            let mut out = [0; 8];
            unsafe {
                let shifts = _mm256_setr_epi32(0, 3, 6, 9, 12, 15, 18, 21);
                let fields = _mm256_srlv_epi32(_mm256_set1_epi32(table as i32), shifts);
                let perm = _mm256_and_si256(fields, _mm256_set1_epi32(7));
                let v = _mm256_loadu_si256(idx.as_ptr().cast());
                let r = _mm256_permutevar8x32_epi32(v, perm);
                _mm256_storeu_si256(out.as_mut_ptr().cast(), r);
            }
            (out, (table >> 24) as usize)
        }
    }

    /// A binary operator of [`A4`] by its AVX instruction.
    macro_rules! a4_binary {
        ($tr:ident, $f:ident, $intr:ident) => {
            impl $tr for A4 {
                type Output = A4;
                #[inline(always)]
                fn $f(self, o: A4) -> A4 {
                    A4(unsafe { $intr(self.0, o.0) })
                }
            }
        };
    }
    a4_binary!(Add, add, _mm256_add_pd);
    a4_binary!(Sub, sub, _mm256_sub_pd);
    a4_binary!(Mul, mul, _mm256_mul_pd);
    a4_binary!(Div, div, _mm256_div_pd);

    impl Neg for A4 {
        type Output = A4;
        #[inline(always)]
        fn neg(self) -> A4 {
            // Flips the sign bit, as scalar negation.
            A4(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
        }
    }

    impl Lanes4 for A4 {
        #[inline(always)]
        fn sqrt(self) -> A4 {
            A4(unsafe { _mm256_sqrt_pd(self.0) })
        }
        #[inline(always)]
        fn mul_add(self, a: A4, b: A4) -> A4 {
            A4(unsafe { _mm256_fmadd_pd(self.0, a.0, b.0) })
        }
        #[inline(always)]
        fn max(self, o: A4) -> A4 {
            A4(unsafe { _mm256_max_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn min(self, o: A4) -> A4 {
            A4(unsafe { _mm256_min_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn lt_select(a: A4, b: A4, t: A4, f: A4) -> A4 {
            A4(unsafe {
                let m = _mm256_cmp_pd::<_CMP_LT_OQ>(a.0, b.0);
                _mm256_blendv_pd(f.0, t.0, m)
            })
        }
        #[inline(always)]
        fn lt_mask(a: A4, b: A4) -> u32 {
            unsafe { _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(a.0, b.0)) as u32 }
        }
        #[inline(always)]
        fn sign_mask(self) -> u32 {
            unsafe { _mm256_movemask_pd(self.0) as u32 }
        }
        #[inline(always)]
        fn sign_select(m: A4, t: A4, f: A4) -> A4 {
            // `blendv` reads the sign bit of each lane of its mask.
            A4(unsafe { _mm256_blendv_pd(f.0, t.0, m.0) })
        }
        #[inline(always)]
        fn abs(self) -> A4 {
            A4(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
        }
        #[inline(always)]
        fn to_array(self) -> [Real; 4] {
            let mut out = [0.0; 4];
            unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
            out
        }
    }
}

/// A per-particle computation for [`par_map`]: [`ParticleMap::at`] must be
/// `#[inline(always)]` (see [`Vectorised`]).
pub trait ParticleMap: Sync {
    /// The value computed for one particle.
    type Out: Send;
    /// The value of particle `i`; `s` makes lanes ([`Simd`]) for loops that take them.
    fn at<S: Simd>(&self, s: S, i: usize) -> Self::Out;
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
    fn run<S: Simd>(self, s: S) {
        for (k, o) in self.out.iter_mut().enumerate() {
            *o = self.map.at(s, self.start + k);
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
    use super::{Lanes4, Portable, Simd, Vectorised, vectorised};
    use crate::math::Vec3;

    struct Body<'a>(&'a [f64]);

    impl Vectorised for Body<'_> {
        type Output = Vec<f64>;
        #[inline(always)]
        fn run<S: Simd>(self, _: S) -> Vec<f64> {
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
        assert_eq!(vectorised(Body(&x)), Body(&x).run(Portable));
    }

    /// Every lane operation, on the running CPU's lanes, against the array lanes.
    struct LaneOps<'a>(&'a [f64]);

    impl Vectorised for LaneOps<'_> {
        type Output = Vec<f64>;
        #[inline(always)]
        fn run<S: Simd>(self, s: S) -> Vec<f64> {
            let mut out = Vec::new();
            for c in self.0.chunks_exact(8) {
                let a = s.load([c[0], c[1], c[2], c[3]]);
                let b = s.load([c[4], c[5], c[6], c[7]]);
                let v = (a * b + s.splat(0.5) - a / b).sqrt().max(-b).min(a);
                let v = v.mul_add(b, a);
                let v = S::V::lt_select(a, b, v, -a);
                out.extend(v.to_array());
                out.push(v.total());
            }
            out
        }
    }

    /// `Simd::differences` on the running CPU's lanes against the array lanes, on points whose
    /// last one ends the slice (the masked loads read nothing past it).
    struct Differences<'a>(&'a [Vec3]);

    impl Vectorised for Differences<'_> {
        type Output = Vec<f64>;
        #[inline(always)]
        fn run<S: Simd>(self, s: S) -> Vec<f64> {
            let n = self.0.len() as u32;
            let o = Vec3::new(0.3, -1.7, 2.9);
            let mut out = Vec::new();
            for k in 0..n {
                let idx = [k, (k * 7 + 3) % n, n - 1, (k * k) % n];
                for v in s.differences(o, self.0, &idx) {
                    out.extend(v.to_array());
                }
            }
            out
        }
    }

    #[test]
    fn differences_give_the_bits_of_scalar_code() {
        let p: Vec<Vec3> = (0..97)
            .map(|i| {
                let t = i as f64;
                Vec3::new((t * 0.37).sin(), (t * 1.3).cos() * 4.0, t * 1e-3 - 0.05)
            })
            .collect();
        let wide = vectorised(Differences(&p));
        let scalar = Differences(&p).run(Portable);
        assert_eq!(wide.len(), 97 * 12);
        for (a, b) in wide.iter().zip(&scalar) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        // Lane 2 of the x vector of the first chunk is `o.x - p[n - 1].x`.
        assert_eq!(scalar[2], 0.3 - p[96].x);
    }

    /// `Simd::compress` and `Lanes4::lt_mask` on the running CPU's lanes against the array
    /// lanes and a plain filter, for every 8-bit mask.
    struct Masks;

    impl Vectorised for Masks {
        type Output = Vec<u32>;
        #[inline(always)]
        fn run<S: Simd>(self, s: S) -> Vec<u32> {
            let idx = [7, 100, 3, 3_000_000_000, 0, 42, 9, u32::MAX];
            let mut out = Vec::new();
            for keep in 0..256 {
                let (packed, n) = s.compress(&idx, keep);
                out.extend_from_slice(&packed[..n]);
                out.push(n as u32);
            }
            let a = s.load([1.0, -0.0, f64::INFINITY, f64::NAN]);
            let b = s.load([1.5, 0.0, f64::INFINITY, 2.0]);
            out.extend([
                S::V::lt_mask(a, b),
                S::V::lt_mask(b, a),
                S::V::lt_mask(-b, a),
                a.sign_mask(),
                (-a).sign_mask(),
            ]);
            // The sign select and |x| as bits: -0 counts as negative, NaN keeps its payload.
            let c = s.load([-2.0, 0.0, -f64::INFINITY, -f64::NAN]);
            let picked = S::V::sign_select(a, b, c).to_array();
            let abs = a.abs().to_array();
            out.extend(
                picked
                    .iter()
                    .chain(&abs)
                    .map(|v| v.to_bits() as u32 ^ (v.to_bits() >> 32) as u32),
            );
            out
        }
    }

    #[test]
    fn compress_and_masks_give_the_portable_results() {
        let wide = vectorised(Masks);
        assert_eq!(wide, Masks.run(Portable));
        let idx = [7, 100, 3, 3_000_000_000, 0, 42, 9, u32::MAX];
        let mut want = Vec::new();
        for keep in 0..256u32 {
            let kept: Vec<u32> = (0..8)
                .filter(|k| keep >> k & 1 == 1)
                .map(|k| idx[k])
                .collect();
            want.push(kept.len() as u32);
            want.splice(want.len() - 1..want.len() - 1, kept);
        }
        // a < b: 1 < 1.5 only (-0 < 0 and inf < inf are false, NaN compares false); b < a:
        // none; -b < a: -1.5 < 1 and -inf < inf.
        want.extend([0b0001, 0b0000, 0b0101]);
        // Sign bits: -0 only in `a`; 1, inf and NaN (positive) in `-a`.
        want.extend([0b0010, 0b1101]);
        // `sign_select(a, b, c)`: c, b (a's -0), c, c; `|a|`: 1, 0, inf, NaN.
        let bits = |v: f64| v.to_bits() as u32 ^ (v.to_bits() >> 32) as u32;
        let (nan, inf) = (f64::NAN, f64::INFINITY);
        want.extend([-2.0, 0.0, -inf, -nan, 1.0, 0.0, inf, nan].map(bits));
        assert_eq!(wide, want);
    }

    #[test]
    fn lanes_give_the_bits_of_scalar_code() {
        let x: Vec<f64> = (0..800)
            .map(|i| (i as f64 * 0.731).sin() * 3.0 + 0.2)
            .collect();
        let wide = vectorised(LaneOps(&x));
        let scalar = LaneOps(&x).run(Portable);
        assert_eq!(wide.len(), scalar.len());
        for (a, b) in wide.iter().zip(&scalar) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
    }
}
