//! Time integration of a step's end: the velocity update (symplectic Euler, `v += a dt`),
//! advection (`x += v dt`, wrapped on periodic axes), and what the step checks of the result,
//! in one parallel pass over the particles.
//!
//! Fused (issue #9: "fuse passes where the data allow"): separately, the largest
//! acceleration, the velocity update, advection with its status, the status counts and the
//! largest speed were five passes over the same columns. Together, interleaved with the
//! separate build, 2 threads, min / median ms per step of the integration and checks rows:
//! 118k from rest 2.74 / 3.03 -> 2.46 / 2.75 (4 rounds), 16k flowing 0.590 -> 0.563 (min, 3
//! rounds); on 1 thread at 118k 4.07 -> 3.96. Less than the columns' traffic suggests: the
//! per-particle work (a square root, the finiteness and domain tests), not the memory, is
//! most of it. The velocity update joins only when no
//! [`Stage::AfterVelocity`](crate::pass::Stage) pass runs in between.

use crate::domain::Domain;
use crate::force::acceleration_magnitude;
use crate::math::{Real, Vec3};
use crate::reduce::CHUNK;
use rayon::prelude::*;

/// Per-particle status of [`advance`]: fine.
pub(crate) const FINE: u8 = 0;
/// The velocity is not finite.
pub(crate) const VELOCITY_NOT_FINITE: u8 = 1;
/// The position is not finite.
pub(crate) const POSITION_NOT_FINITE: u8 = 2;
/// The particle left the domain (it is removed).
pub(crate) const OUTSIDE: u8 = 3;
/// The acceleration is not finite (only with the velocity update).
pub(crate) const ACCELERATION_NOT_FINITE: u8 = 4;

/// What [`advance`] found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Advanced {
    /// The largest `|a|` (infinite when some magnitude is NaN), 0 without the velocity update.
    pub max_accel: Real,
    /// The largest `|v|^2` of the particles that stay, and the store index of the first that
    /// has it; `None` when none stays.
    pub fastest: Option<(Real, usize)>,
    /// Particles whose acceleration, velocity or position is not finite.
    pub not_finite: usize,
    /// Particles that left the domain.
    pub outside: usize,
}

impl Advanced {
    const NONE: Advanced = Advanced {
        max_accel: 0.0,
        fastest: None,
        not_finite: 0,
        outside: 0,
    };

    /// Both parts' findings; associative and commutative (maxima, counts, ties to the
    /// smaller index), so the result does not depend on how the chunks were split.
    fn join(a: Advanced, b: Advanced) -> Advanced {
        let fastest = match (a.fastest, b.fastest) {
            (Some(p), Some(q)) => {
                let (first, second) = if p.1 <= q.1 { (p, q) } else { (q, p) };
                Some(if second.0 > first.0 { second } else { first })
            }
            (p, q) => p.or(q),
        };
        Advanced {
            max_accel: a.max_accel.max(b.max_accel),
            fastest,
            not_finite: a.not_finite + b.not_finite,
            outside: a.outside + b.outside,
        }
    }
}

/// With `a`, `v += a dt` first; then `x = wrap(x + v dt)` and each particle's status (the
/// constants above, the first that applies in their order of severity: acceleration,
/// velocity, position, outside) into `status`, and the findings. The same operations as the
/// separate passes, so the same bits.
pub(crate) fn advance(
    domain: &Domain,
    dt: Real,
    a: Option<&[Vec3]>,
    x: &mut [Vec3],
    v: &mut [Vec3],
    status: &mut Vec<u8>,
) -> Advanced {
    // Every entry is written below.
    status.resize(x.len(), FINE);
    x.par_chunks_mut(CHUNK)
        .zip(v.par_chunks_mut(CHUNK))
        .zip(status.par_chunks_mut(CHUNK))
        .enumerate()
        .map(|(c, ((x, v), status))| {
            let start = c * CHUNK;
            let a = a.map(|a| &a[start..start + x.len()]);
            let mut found = Advanced::NONE;
            for k in 0..x.len() {
                let mut s = FINE;
                if let Some(a) = a {
                    let a = a[k];
                    found.max_accel = found.max_accel.max(acceleration_magnitude(a));
                    if !a.is_finite() {
                        s = ACCELERATION_NOT_FINITE;
                    }
                    v[k] += a * dt;
                }
                x[k] = domain.wrap(x[k] + v[k] * dt);
                if s == FINE {
                    s = if !v[k].is_finite() {
                        VELOCITY_NOT_FINITE
                    } else if !x[k].is_finite() {
                        POSITION_NOT_FINITE
                    } else if !domain.contains(x[k]) {
                        OUTSIDE
                    } else {
                        FINE
                    };
                }
                status[k] = s;
                match s {
                    FINE => {
                        let v2 = v[k].length_squared();
                        if found.fastest.is_none_or(|(f, _)| v2 > f) {
                            found.fastest = Some((v2, start + k));
                        }
                    }
                    OUTSIDE => found.outside += 1,
                    _ => found.not_finite += 1,
                }
            }
            found
        })
        .reduce(|| Advanced::NONE, Advanced::join)
}
