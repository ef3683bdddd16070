//! Split and merge mechanics (paper §4.4, SPEC §3): pure functions that turn one Large
//! particle into `n` Small ones and a group of Small particles into one Large one, and
//! [`apply_events`], which applies a batch of them to the store.
//!
//! *When* to split or merge is decided elsewhere (the refinement criteria of `sph-wavelet`);
//! this module only guarantees the bookkeeping:
//!
//! - **Mass** is conserved to round-off by every event (masses are per particle, so a merge of
//!   fewer than `n` particles is conserved too).
//! - **Linear momentum** is conserved to round-off: children inherit the parent's velocity,
//!   and a merged particle takes the *mass-weighted* mean velocity (the paper weights by
//!   volume, which conserves momentum only when all members have the same density).
//! - **Centre of mass** is conserved by a split (the children's offsets have zero mean) and by
//!   a merge with [`MergeWeighting::Mass`]; [`MergeWeighting::Volume`] is the paper's
//!   volume-weighted centre `sum x_j V_j / sum V_j`.
//!
//! **Child placement** (the paper places the children "randomly within the radius of the
//! original large particle"): the children sit on a sphere of radius `radius` around the
//! parent, at the vertices of a fixed symmetric template (a segment for `n = 2`, an
//! equilateral triangle for 3, a tetrahedron for 4, an octahedron for 6, a cube for 8, a
//! golden-spiral set otherwise), turned by a uniformly random rotation (Shoemake 1992) drawn
//! from a [`SplitMix64`] stream seeded by `(seed, parent id, step)`. Symmetric templates keep
//! the children apart (no density spike from two children landing on top of each other), their
//! mean offset is zero (centre of mass exact), and the seed makes the placement reproducible
//! and independent of the thread count and of the order in which parents are processed.

use crate::domain::Domain;
use crate::math::{PI, Real, Vec3};
use crate::particles::{Layer, NewParticle, ParticleId, Particles};
use crate::rng::SplitMix64;
use rayon::prelude::*;

/// The state of a particle that takes part in an event.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Member {
    /// Position (m).
    pub x: Vec3,
    /// Velocity (m/s).
    pub v: Vec3,
    /// Mass (kg).
    pub mass: Real,
    /// Density (kg/m^3); the volume is `mass / density`.
    pub density: Real,
    /// Material index.
    pub material: u16,
}

impl Member {
    /// Reads particle `i` of the store.
    pub fn of(p: &Particles, i: usize) -> Self {
        Self {
            x: p.x[i],
            v: p.v[i],
            mass: p.mass[i],
            density: p.density[i],
            material: p.material[i],
        }
    }

    /// Volume `m / rho` (m^3).
    pub fn volume(&self) -> Real {
        self.mass / self.density
    }
}

/// How a merge places the new particle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MergeWeighting {
    /// The paper's volume-weighted centre `sum x_j V_j / sum V_j` (§4.4).
    #[default]
    Volume,
    /// The centre of mass `sum x_j m_j / sum m_j`: conserves the centre of mass exactly.
    Mass,
}

/// The seed of the placement of the children of `parent` split in step `step`.
pub fn split_stream(seed: u64, parent: ParticleId, step: u64) -> SplitMix64 {
    SplitMix64::stream(
        seed ^ step.wrapping_mul(0xd6e8_feb8_6659_fd93),
        parent.0 as u64,
    )
}

/// Unit template of `n` points with zero mean and the largest norm 1.
fn template(n: usize) -> Vec<Vec3> {
    let s3 = 1.0 / (3.0 as Real).sqrt();
    let mut t: Vec<Vec3> = match n {
        1 => vec![Vec3::ZERO],
        2 => vec![Vec3::X, -Vec3::X],
        3 => (0..3)
            .map(|k| {
                let a = 2.0 * PI * k as Real / 3.0;
                Vec3::new(a.cos(), a.sin(), 0.0)
            })
            .collect(),
        4 => vec![
            Vec3::new(1.0, 1.0, 1.0) * s3,
            Vec3::new(1.0, -1.0, -1.0) * s3,
            Vec3::new(-1.0, 1.0, -1.0) * s3,
            Vec3::new(-1.0, -1.0, 1.0) * s3,
        ],
        6 => vec![Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z],
        8 => (0..8)
            .map(|k| {
                let c = |b: usize| if k >> b & 1 == 0 { -1.0 } else { 1.0 };
                Vec3::new(c(0), c(1), c(2)) * s3
            })
            .collect(),
        _ => {
            // Golden-spiral (Fibonacci) points on the unit sphere.
            let golden = PI * (3.0 - (5.0 as Real).sqrt());
            (0..n)
                .map(|k| {
                    let z = 1.0 - 2.0 * (k as Real + 0.5) / n as Real;
                    let r = (1.0 - z * z).sqrt();
                    let a = golden * k as Real;
                    Vec3::new(r * a.cos(), r * a.sin(), z)
                })
                .collect()
        }
    };
    centre_and_bound(&mut t, 1.0);
    t
}

/// Subtracts the mean and scales down so that no point is farther than `radius`.
fn centre_and_bound(pts: &mut [Vec3], radius: Real) {
    let mean = pts.iter().copied().sum::<Vec3>() / pts.len() as Real;
    let mut far: Real = 0.0;
    for p in pts.iter_mut() {
        *p -= mean;
        far = far.max(p.length());
    }
    if far > radius {
        let s = radius / far;
        for p in pts.iter_mut() {
            *p *= s;
        }
    }
}

/// A uniformly random rotation (Shoemake 1992, "Uniform random rotations").
fn random_rotation(rng: &mut SplitMix64) -> glam::DQuat {
    let (u1, u2, u3) = (rng.uniform(), rng.uniform(), rng.uniform());
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    let (t2, t3) = (2.0 * PI * u2, 2.0 * PI * u3);
    glam::DQuat::from_xyzw(a * t2.sin(), a * t2.cos(), b * t3.sin(), b * t3.cos()).normalize()
}

/// Offsets of `n` children from their parent: on the sphere of radius `radius`, zero mean.
pub fn child_offsets(n: usize, radius: Real, rng: &mut SplitMix64) -> Vec<Vec3> {
    let q = random_rotation(rng);
    let mut pts: Vec<Vec3> = template(n).into_iter().map(|p| q * p * radius).collect();
    centre_and_bound(&mut pts, radius);
    pts
}

/// Splits `parent` into `n` Small children (§4.4): `m_j = m_i / n`, `u_j = u_i`, positions at
/// [`child_offsets`]. The support `h_j = cbrt(h_i^3 / n)` comes with the Small layer.
pub fn split(
    domain: &Domain,
    parent: &Member,
    n: usize,
    radius: Real,
    rng: &mut SplitMix64,
) -> Vec<NewParticle> {
    let m = parent.mass / n as Real;
    child_offsets(n, radius, rng)
        .into_iter()
        .map(|d| NewParticle {
            x: domain.wrap(parent.x + d),
            v: parent.v,
            mass: m,
            layer: Layer::Small,
            material: parent.material,
            density: parent.density,
        })
        .collect()
}

/// Merges a group of particles into one Large particle (§4.4): `m = sum m_j`, mass-weighted
/// velocity (so momentum is exact), position by `weighting`, density `sum m_j / sum V_j`.
/// Positions are averaged through minimum-image separations from the first member, so a
/// group that straddles a periodic face merges correctly. Particles of different materials
/// never merge (the refinement decision groups by material), so the merged particle has the
/// members' common material.
///
/// # Panics
/// If `members` is empty, or (debug builds) if they are of different materials.
pub fn merge(domain: &Domain, members: &[Member], weighting: MergeWeighting) -> NewParticle {
    let first = members.first().expect("a merge group is never empty");
    debug_assert!(
        members.iter().all(|m| m.material == first.material),
        "a merge group mixes materials"
    );
    let mass: Real = members.iter().map(|m| m.mass).sum();
    let volume: Real = members.iter().map(Member::volume).sum();
    let momentum: Vec3 = members.iter().map(|m| m.v * m.mass).sum();
    let weight = |m: &Member| match weighting {
        MergeWeighting::Volume => m.volume(),
        MergeWeighting::Mass => m.mass,
    };
    let wsum: Real = members.iter().map(weight).sum();
    let shift: Vec3 = members
        .iter()
        .map(|m| domain.separation(m.x, first.x) * weight(m))
        .sum();
    NewParticle {
        x: domain.wrap(first.x + shift / wsum),
        v: momentum / mass,
        mass,
        layer: Layer::Large,
        material: first.material,
        density: mass / volume,
    }
}

/// A batch of events, by store index. No index may appear twice across the whole batch.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Events {
    /// Large particles to split.
    pub splits: Vec<usize>,
    /// Groups of Small particles to merge, each into one Large particle.
    pub merges: Vec<Vec<usize>>,
    /// The child radius of each split, in the order of `splits` (e.g. from
    /// [`wall_safe_split_radius`]); empty: [`EventSettings::split_radius`] for every split.
    pub split_radius: Vec<Real>,
}

/// The child radius of a split next to walls, or `None` if the parent is too close to one to
/// split: at most `radius`, and small enough that every child stays at least `c_b` from every
/// wall particle `b` (`walls` gives each one's distance from the parent and its clearance
/// `c_b`, the wall's sampling spacing `cbrt(V_b)`: a point that far from every wall particle
/// is inside the fluid, not in or behind the wall). `None` when that radius would be below
/// `min_radius` (children too close to each other). Without this, a split beside a wall
/// placed children beyond the wall surface, from where they fell through it (measured on the
/// adaptive Martin & Moyce dam break: 344 of 4,135 particles inside the walls at t = 0.09 s,
/// every one of them a child; the uniform fine run: none).
pub fn wall_safe_split_radius(
    radius: Real,
    walls: impl IntoIterator<Item = (Real, Real)>,
    min_radius: Real,
) -> Option<Real> {
    let room = walls
        .into_iter()
        .map(|(d, c)| d - c)
        .fold(radius, Real::min);
    (room >= min_radius).then_some(room)
}

/// Settings of [`apply_events`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventSettings {
    /// Children per split, `n`.
    pub split_count: usize,
    /// Distance of the children from the parent (m).
    pub split_radius: Real,
    /// Merge placement.
    pub weighting: MergeWeighting,
    /// Scene seed of the child placement.
    pub seed: u64,
    /// Step number (part of the placement seed).
    pub step: u64,
    /// Steps `K >= 1` over which the mass moves from the old particles to the new ones
    /// ([`Blend`]); 1 is the paper's instantaneous event.
    pub blend_steps: u32,
    /// Whether this call may finish blends (their last stage empties the donors, which are
    /// removed). Otherwise a blend's last stage waits for a call that may: the adaptive pass
    /// lets only the steps its criteria run finish blends, when the neighbour lists are
    /// rebuilt anyway. (Finished 19 steps after their event, with `K = 20` and the criteria
    /// every 4 steps, blends made the lists be rebuilt twice per interval:
    /// `scenes/dam_break_adaptive.toml`, session 21. An empty donor cannot wait instead: the
    /// multi-fluid force divides by the mass.)
    pub remove_empty: bool,
}

/// A mass transfer in progress: temporal blending after Orthmann & Kolb (2012), "Temporal
/// blending for adaptive SPH", Computer Graphics Forum 31(8).
///
/// An event does not swap particles at once: the new particles (the *receivers*: the `n`
/// children of a split, the one merged particle of a merge) start empty and the old ones (the
/// *donors*: the parent, the merge members) stay in the simulation and hand their mass over
/// in `K` equal stages, one per step, so the density (eq 4, linear in the masses) moves
/// from the old configuration to the new one gradually and the pressure has `K` steps to
/// rearrange the particles instead of one.
///
/// At stage `t` donor `d` holds `m_d (K - t) / K` of its mass `m_d` at the event; the mass
/// `delta` it gave up in this stage goes to the receivers in equal shares, so the total
/// mass is conserved to round-off at every step (and to the last bit when the shares are
/// exact). The mass arrives with the donors' mass-weighted mean velocity `v_D`, mixed
/// inelastically into the receiver (`v_r <- (m_r v_r + delta_r v_D) / (m_r + delta_r)`),
/// so linear momentum is conserved to round-off too. After stage `K` the donors are empty and
/// are removed.
#[derive(Clone, Debug, PartialEq)]
pub struct Blend {
    /// Donors and their mass at the event.
    pub donors: Vec<(ParticleId, Real)>,
    /// Receivers, each taking an equal share.
    pub receivers: Vec<ParticleId>,
    /// Stages done.
    pub done: u32,
    /// Stages in all, `K`.
    pub steps: u32,
}

impl Blend {
    /// Whether `K` stages are done.
    pub fn finished(&self) -> bool {
        self.done >= self.steps
    }
}

/// Store index of every id (`u32::MAX` where the id is not in the store).
pub fn index_by_id(p: &Particles) -> Vec<u32> {
    let top = p.id.iter().map(|i| i.0 as usize + 1).max().unwrap_or(0);
    let mut at = vec![u32::MAX; top];
    for (k, id) in p.id.iter().enumerate() {
        at[id.0 as usize] = k as u32;
    }
    at
}

/// Runs one stage of every blend and returns the mask of donors that are now empty (to be
/// removed by the caller); without `remove_empty` a blend's last stage waits. Finished
/// blends, and blends whose receivers all left the domain, are dropped from `blends`; a
/// donor that left the domain took its mass with it.
fn advance_blends(p: &mut Particles, blends: &mut Vec<Blend>, remove_empty: bool) -> Vec<bool> {
    let mut keep = vec![true; p.len()];
    if blends.is_empty() {
        return keep;
    }
    let at = index_by_id(p);
    let find = |id: ParticleId| {
        at.get(id.0 as usize)
            .copied()
            .filter(|&k| k != u32::MAX)
            .map(|k| k as usize)
    };
    // Blends touch disjoint particles, so running them in order is the same as any order.
    blends.retain_mut(|b| {
        let receivers: Vec<usize> = b.receivers.iter().filter_map(|&r| find(r)).collect();
        if receivers.is_empty() {
            return false;
        }
        if b.done + 1 >= b.steps && !remove_empty {
            return true;
        }
        b.done += 1;
        let (t, k) = (b.done as Real, b.steps as Real);
        let (mut delta, mut momentum, mut single) = (0.0, Vec3::ZERO, None);
        for (n, &(id, m0)) in b.donors.iter().enumerate() {
            let Some(d) = find(id) else { continue };
            let now = if b.finished() { 0.0 } else { m0 * (k - t) / k };
            let gave = p.mass[d] - now;
            p.mass[d] = now;
            delta += gave;
            momentum += p.v[d] * gave;
            single = if n == 0 { Some(p.v[d]) } else { None };
            if b.finished() {
                keep[d] = false;
            }
        }
        // One donor (a split): its velocity exactly, not momentum / mass.
        let v_donor = single.unwrap_or(momentum / delta);
        let share = delta / receivers.len() as Real;
        if share > 0.0 {
            for &r in &receivers {
                let m = p.mass[r];
                p.v[r] = if m == 0.0 {
                    v_donor
                } else {
                    (p.v[r] * m + v_donor * share) / (m + share)
                };
                p.mass[r] = m + share;
            }
        }
        !b.finished()
    });
    keep
}

/// What [`apply_events`] created, as store indices after the call.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Applied {
    /// Indices of the children, `split_count` per split in the order of `Events::splits`.
    pub children: std::ops::Range<usize>,
    /// Indices of the merged particles, one per group in order.
    pub merged: std::ops::Range<usize>,
    /// Donors removed (their blends finished in this call).
    pub removed: usize,
}

/// Applies a batch and one stage of every blend in progress: pushes the children and the
/// merged particles empty (children first, in the order of the events, so ids are assigned
/// deterministically), copies each new particle's extra columns from its parent (from the
/// first member for a merge), appends one [`Blend`] per event to `blends`, runs a stage of
/// every blend (old ones first) and removes the donors that are empty, in one compaction.
/// With `blend_steps = 1` that is the paper's instantaneous split and merge.
pub fn apply_events(
    particles: &mut Particles,
    domain: &Domain,
    events: &Events,
    s: &EventSettings,
    blends: &mut Vec<Blend>,
) -> Applied {
    assert!(s.blend_steps >= 1, "blend_steps must be >= 1");
    let n0 = particles.len();
    let p = &*particles;
    assert!(
        events.split_radius.is_empty() || events.split_radius.len() == events.splits.len(),
        "one split radius per split"
    );
    // Children are computed in parallel; each parent has its own seeded stream.
    let children: Vec<Vec<NewParticle>> = events
        .splits
        .par_iter()
        .enumerate()
        .map(|(k, &i)| {
            let mut rng = split_stream(s.seed, p.id[i], s.step);
            let radius = events
                .split_radius
                .get(k)
                .copied()
                .unwrap_or(s.split_radius);
            split(domain, &Member::of(p, i), s.split_count, radius, &mut rng)
        })
        .collect();
    let merged: Vec<NewParticle> = events
        .merges
        .par_iter()
        .map(|g| {
            let members: Vec<Member> = g.iter().map(|&i| Member::of(p, i)).collect();
            merge(domain, &members, s.weighting)
        })
        .collect();
    let mut claimed = vec![false; n0];
    let mut add = |particles: &mut Particles, donors: &[usize], born: &[NewParticle]| {
        let blend = Blend {
            donors: donors
                .iter()
                .map(|&i| {
                    debug_assert!(!claimed[i], "particle {i} claimed twice");
                    claimed[i] = true;
                    (particles.id[i], particles.mass[i])
                })
                .collect(),
            receivers: born
                .iter()
                .map(|c| {
                    let id = particles.push(NewParticle { mass: 0.0, ..*c });
                    particles.copy_extra_columns(donors[0], particles.len() - 1);
                    id
                })
                .collect(),
            done: 0,
            steps: s.blend_steps,
        };
        blends.push(blend);
    };
    for (&i, kids) in events.splits.iter().zip(&children) {
        add(particles, &[i], kids);
    }
    let n_children = particles.len() - n0;
    for (g, m) in events.merges.iter().zip(&merged) {
        add(particles, g, std::slice::from_ref(m));
    }
    let keep = advance_blends(particles, blends, s.remove_empty);
    let removed = keep.iter().filter(|k| !**k).count();
    if removed > 0 {
        particles.retain(&keep);
    }
    let start = n0 - removed;
    Applied {
        children: start..start + n_children,
        merged: start + n_children..particles.len(),
        removed,
    }
}

#[cfg(test)]
mod tests {
    //! Conservation through split and merge, as property tests over random configurations
    //! (STYLE.md habit 6).
    use super::*;
    use proptest::prelude::*;

    fn domain() -> Domain {
        Domain::new(Vec3::splat(-1.0), Vec3::splat(2.0)).with_periodic([true, false, false])
    }

    /// Random particles in a 0.4 m cube that straddles the periodic x face, so every group
    /// is closer than half the period (as neighbours always are).
    fn store(seed: u64, n: usize, small_every: usize) -> Particles {
        let d = domain();
        let mut rng = SplitMix64::new(seed);
        let mut p = Particles::new();
        for k in 0..n {
            let layer = if k % small_every == 0 {
                Layer::Small
            } else {
                Layer::Large
            };
            p.push(NewParticle {
                x: d.wrap(Vec3::new(
                    rng.range(1.8, 2.2),
                    rng.range(0.0, 0.4),
                    rng.range(0.0, 0.4),
                )),
                v: Vec3::new(
                    rng.range(-3.0, 3.0),
                    rng.range(-3.0, 3.0),
                    rng.range(-3.0, 3.0),
                ),
                mass: rng.range(0.5, 2.0),
                layer,
                material: 0,
                density: rng.range(900.0, 1100.0),
            });
        }
        p
    }

    fn close(a: Real, b: Real, scale: Real) -> bool {
        (a - b).abs() <= 1e-12 * scale
    }

    /// The child radius shrinks so that children keep the walls' clearance, and a parent
    /// too close to a wall is not split.
    #[test]
    fn split_radius_keeps_children_off_walls() {
        // No wall within reach: the full radius.
        assert_eq!(wall_safe_split_radius(0.4, [], 0.1), Some(0.4));
        assert_eq!(wall_safe_split_radius(0.4, [(2.0, 1.0)], 0.1), Some(0.4));
        // The nearest wall particle 1.3 away with clearance 1: children at most 0.3 away.
        let r = wall_safe_split_radius(0.4, [(1.5, 1.0), (1.3, 1.0)], 0.1).unwrap();
        assert!((r - 0.3).abs() < 1e-12);
        // Every child of a split at that radius is at least the clearance from the wall.
        let wall = Vec3::new(1.3, 0.0, 0.0);
        for seed in 0..20 {
            for d in child_offsets(8, r, &mut split_stream(seed, ParticleId(1), 0)) {
                assert!((d - wall).length() >= 1.0 - 1e-12);
            }
        }
        // Closer than clearance + min_radius: no split.
        assert_eq!(wall_safe_split_radius(0.4, [(1.05, 1.0)], 0.1), None);
    }

    #[test]
    fn templates_have_zero_mean_and_unit_radius() {
        for n in 1..=20 {
            let t = template(n);
            assert_eq!(t.len(), n);
            let mean = t.iter().copied().sum::<Vec3>() / n as Real;
            assert!(mean.length() < 1e-15, "n={n} mean {mean}");
            let far = t.iter().map(|p| p.length()).fold(0.0, Real::max);
            assert!(n == 1 || (far - 1.0).abs() < 1e-12, "n={n} radius {far}");
        }
    }

    #[test]
    fn placement_is_reproducible_and_seed_dependent() {
        let a = child_offsets(3, 0.1, &mut split_stream(7, ParticleId(5), 10));
        let b = child_offsets(3, 0.1, &mut split_stream(7, ParticleId(5), 10));
        let c = child_offsets(3, 0.1, &mut split_stream(7, ParticleId(6), 10));
        let d = child_offsets(3, 0.1, &mut split_stream(7, ParticleId(5), 11));
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_ne!(a, d);
        // An equilateral triangle of side sqrt(3) r.
        for k in 0..3 {
            let side = (a[k] - a[(k + 1) % 3]).length();
            assert!((side - 0.1 * (3.0 as Real).sqrt()).abs() < 1e-12);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Splitting any subset of Large particles and merging disjoint groups of Small ones
        /// conserves total mass and momentum to round-off; splits conserve the centre of mass.
        #[test]
        fn events_conserve_mass_and_momentum(
            seed in any::<u64>(),
            n in 20usize..120,
            split_count in 2usize..10,
            split_frac in 0.0f64..1.0,
            group in 2usize..6,
            mass_weighting in any::<bool>(),
        ) {
            let d = domain();
            let mut p = store(seed, n, 2);
            let large: Vec<usize> = (0..n).filter(|&i| p.layer[i] == Layer::Large).collect();
            let small: Vec<usize> = (0..n).filter(|&i| p.layer[i] == Layer::Small).collect();
            let splits: Vec<usize> =
                large.iter().copied().take((large.len() as f64 * split_frac) as usize).collect();
            let merges: Vec<Vec<usize>> = small.chunks(group).map(|c| c.to_vec()).collect();
            let weighting = if mass_weighting { MergeWeighting::Mass } else { MergeWeighting::Volume };
            let (m0, p0) = (p.total_mass(), p.total_momentum());
            let pscale: Real = (0..n).map(|i| p.mass[i] * p.v[i].length()).sum();
            let before = p.clone();
            let applied = apply_events(&mut p, &d, &Events { splits: splits.clone(), merges: merges.clone(), ..Events::default() },
                &EventSettings { split_count, split_radius: 0.01, weighting, seed, step: 3, blend_steps: 1, remove_empty: true },
                &mut Vec::new());
            let merged_away: usize = merges.iter().map(|g| g.len() - 1).sum();
            prop_assert_eq!(p.len(), n + splits.len() * (split_count - 1) - merged_away);
            prop_assert!(close(p.total_mass(), m0, m0));
            prop_assert!((p.total_momentum() - p0).length() <= 1e-12 * pscale);
            // Per-event centre of mass.
            for (k, &i) in splits.iter().enumerate() {
                let kids = applied.children.start + k * split_count..applied.children.start + (k + 1) * split_count;
                let com = kids.clone().map(|c| d.separation(p.x[c], before.x[i]) * p.mass[c]).sum::<Vec3>();
                prop_assert!(com.length() <= 1e-14 * before.mass[i]);
                prop_assert!(kids.clone().all(|c| p.layer[c] == Layer::Small && p.v[c] == before.v[i]));
                prop_assert!(kids.clone().all(|c| d.separation(p.x[c], before.x[i]).length() <= 0.01 * (1.0 + 1e-12)));
            }
            for (k, g) in merges.iter().enumerate() {
                let j = applied.merged.start + k;
                prop_assert_eq!(p.layer[j], Layer::Large);
                let mass: Real = g.iter().map(|&i| before.mass[i]).sum();
                prop_assert!(close(p.mass[j], mass, mass));
                if mass_weighting {
                    let com = g.iter().map(|&i| d.separation(before.x[i], p.x[j]) * before.mass[i]).sum::<Vec3>();
                    prop_assert!(com.length() <= 1e-12 * mass);
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]

        /// Blending over `K` steps (Orthmann & Kolb 2012): after every stage the total mass
        /// and momentum equal the initial ones to round-off, the donors are removed after
        /// stage `K` exactly, and the receivers then hold the donors' whole mass.
        #[test]
        fn blending_conserves_mass_and_momentum_at_every_stage(
            seed in any::<u64>(),
            n in 20usize..80,
            split_count in 2usize..6,
            blend_steps in 1u32..8,
        ) {
            let d = domain();
            let mut p = store(seed, n, 2);
            let large: Vec<usize> = (0..n).filter(|&i| p.layer[i] == Layer::Large).collect();
            let small: Vec<usize> = (0..n).filter(|&i| p.layer[i] == Layer::Small).collect();
            let splits: Vec<usize> = large.iter().copied().step_by(2).collect();
            let merges: Vec<Vec<usize>> = small.chunks_exact(split_count).map(|c| c.to_vec()).collect();
            let donor_mass: Real = splits.iter().chain(merges.iter().flatten()).map(|&i| p.mass[i]).sum();
            let (m0, p0) = (p.total_mass(), p.total_momentum());
            let pscale: Real = (0..n).map(|i| p.mass[i] * p.v[i].length()).sum();
            let s = EventSettings { split_count, split_radius: 0.01, weighting: MergeWeighting::Mass,
                seed, step: 0, blend_steps, remove_empty: true };
            let mut blends = Vec::new();
            let events = Events { splits: splits.clone(), merges: merges.clone(), ..Events::default() };
            let mut applied = apply_events(&mut p, &d, &events, &s, &mut blends);
            let born = applied.children.len() + applied.merged.len();
            let receivers: Vec<ParticleId> =
                p.id[applied.children.start..applied.merged.end].to_vec();
            for stage in 1..=blend_steps {
                prop_assert!(close(p.total_mass(), m0, m0), "stage {}", stage);
                prop_assert!((p.total_momentum() - p0).length() <= 1e-12 * pscale, "stage {}", stage);
                if stage < blend_steps {
                    // Donors and receivers are both present.
                    prop_assert_eq!(p.len(), n + born);
                    prop_assert_eq!(blends.len(), splits.len() + merges.len());
                    applied = apply_events(&mut p, &d, &Events::default(), &s, &mut blends);
                } else {
                    prop_assert!(blends.is_empty());
                }
            }
            let _ = applied;
            prop_assert_eq!(p.len(), n - splits.len() - merges.iter().map(Vec::len).sum::<usize>() + born);
            let got: Real = receivers.iter().map(|&r| p.mass[p.index_of(r).unwrap()]).sum();
            prop_assert!(close(got, donor_mass, donor_mass));
        }
    }

    #[test]
    fn merge_across_a_periodic_face() {
        let d = domain();
        let m = |x: Real| Member {
            x: Vec3::new(x, 0.5, 0.5),
            v: Vec3::X,
            mass: 1.0,
            density: 1000.0,
            material: 0,
        };
        let out = merge(&d, &[m(1.99), m(-0.99)], MergeWeighting::Mass);
        assert!((out.x.x - 2.0).abs() < 1e-12 || (out.x.x + 1.0).abs() < 1e-12);
        assert_eq!(out.v, Vec3::X);
    }

    #[test]
    fn extra_columns_follow_the_parent() {
        let d = domain();
        let mut p = store(1, 10, 2);
        let c = p.register_column("tag", -1.0);
        for i in 0..p.len() {
            p.column_mut(c)[i] = i as Real;
        }
        let a = apply_events(
            &mut p,
            &d,
            &Events {
                splits: vec![1],
                merges: vec![vec![0, 2, 4]],
                ..Events::default()
            },
            &EventSettings {
                split_count: 3,
                split_radius: 0.01,
                weighting: MergeWeighting::Volume,
                seed: 0,
                step: 0,
                blend_steps: 1,
                remove_empty: true,
            },
            &mut Vec::new(),
        );
        assert_eq!(p.len(), 10 + 2 - 2);
        for k in a.children {
            assert_eq!(p.column(c)[k], 1.0);
        }
        assert_eq!(p.column(c)[a.merged.start], 0.0);
    }

    /// A blend's last stage waits through calls that may not finish blends (the donor keeps
    /// its last share: no donor is ever left without mass) and is taken at the first one
    /// that may, which removes the donor; mass is conserved throughout.
    #[test]
    fn a_blend_finishes_only_in_a_call_that_may() {
        let d = domain();
        let mut p = store(7, 12, 1000);
        let m0 = p.total_mass();
        let parent = p.id[3];
        let settings = |remove_empty| EventSettings {
            split_count: 2,
            split_radius: 0.01,
            weighting: MergeWeighting::Mass,
            seed: 1,
            step: 0,
            blend_steps: 2,
            remove_empty,
        };
        let split = Events {
            splits: vec![3],
            ..Events::default()
        };
        let mut blends = Vec::new();
        // Stage 1 with the event; stage 2, the last, waits.
        let m_parent = p.mass[3];
        apply_events(&mut p, &d, &split, &settings(false), &mut blends);
        for _ in 0..2 {
            let a = apply_events(
                &mut p,
                &d,
                &Events::default(),
                &settings(false),
                &mut blends,
            );
            assert_eq!(a.removed, 0);
            let k =
                p.id.iter()
                    .position(|&id| id == parent)
                    .expect("the donor stays");
            assert_eq!(blends.len(), 1, "the last stage waits");
            assert!(close(p.total_mass(), m0, m0));
            assert_eq!(p.len(), 14);
            assert_eq!(p.mass[k], 0.5 * m_parent);
        }
        let a = apply_events(&mut p, &d, &Events::default(), &settings(true), &mut blends);
        assert_eq!(a.removed, 1);
        assert!(blends.is_empty());
        assert!(!p.id.contains(&parent));
        assert_eq!(p.len(), 13);
        assert!(close(p.total_mass(), m0, m0));
    }
}
