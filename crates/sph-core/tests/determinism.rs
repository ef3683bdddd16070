//! Results are bitwise identical for 1, 2 and 4 threads (per-particle sums in a fixed order,
//! reductions in fixed chunks; ARCHITECTURE.md).

use sph_core::Vec3;
use sph_core::cases::martin_moyce::{martin_moyce, martin_moyce_sim};

fn run(threads: usize) -> (Vec<Vec3>, Vec<Vec3>, Vec<f64>, Vec<u32>) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut sim = martin_moyce_sim(martin_moyce(12, 0.2), 0.2);
        for _ in 0..150 {
            sim.step().unwrap();
        }
        let p = sim.particles();
        (
            p.x.clone(),
            p.v.clone(),
            p.density.clone(),
            p.id.iter().map(|i| i.0).collect(),
        )
    })
}

#[test]
fn bitwise_identical_for_1_2_4_threads() {
    let one = run(1);
    for t in [2, 4] {
        let other = run(t);
        assert_eq!(one.3, other.3, "particle order differs with {t} threads");
        assert!(
            one.0 == other.0 && one.1 == other.1 && one.2 == other.2,
            "state differs with {t} threads"
        );
    }
}

/// Records the rayon worker each call runs on (`None`: a thread outside every pool).
struct WorkerProbe(std::sync::Arc<std::sync::Mutex<Vec<Option<usize>>>>);

impl sph_core::Pass for WorkerProbe {
    fn name(&self) -> &'static str {
        "worker probe"
    }
    fn stage(&self) -> sph_core::Stage {
        sph_core::Stage::BeforeDensity
    }
    fn run(
        &mut self,
        _: &sph_core::StepContext<'_>,
        _: &mut sph_core::Particles,
    ) -> Result<sph_core::PassOutcome, sph_core::StepError> {
        self.0.lock().unwrap().push(rayon::current_thread_index());
        Ok(sph_core::PassOutcome::default())
    }
}

/// `Simulation::step` called from a thread outside every rayon pool runs on a worker of the
/// global pool (so its passes fork inside the pool), with the bits of steps run inside a pool.
#[test]
fn a_step_called_outside_a_pool_runs_on_a_worker_with_the_same_bits() {
    let seen = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let mut sim = martin_moyce_sim(martin_moyce(12, 0.2), 0.2);
    sim.add_pass(Box::new(WorkerProbe(seen.clone())));
    let outside = std::thread::spawn(move || {
        for _ in 0..150 {
            sim.step().unwrap();
        }
        sim
    })
    .join()
    .unwrap();
    let seen = seen.lock().unwrap();
    assert_eq!(seen.len(), 150);
    assert!(
        seen.iter().all(Option::is_some),
        "a step ran off the pool: {seen:?}"
    );
    let inside = run(2);
    let p = outside.particles();
    assert!(
        p.x == inside.0 && p.v == inside.1 && p.density == inside.2,
        "a step called outside a pool gives other bits"
    );
}

/// A pass after the velocity update that changes nothing: with one, the step takes the
/// separate velocity update; without, the one fused into advection (`advance.rs`).
struct IdleAfterVelocity;

impl sph_core::Pass for IdleAfterVelocity {
    fn name(&self) -> &'static str {
        "idle"
    }
    fn stage(&self) -> sph_core::Stage {
        sph_core::Stage::AfterVelocity
    }
    fn run(
        &mut self,
        _: &sph_core::StepContext<'_>,
        _: &mut sph_core::Particles,
    ) -> Result<sph_core::PassOutcome, sph_core::StepError> {
        Ok(sph_core::PassOutcome::default())
    }
}

/// From step `at` on, writes a NaN acceleration into particle `k` (store order).
struct NanForce {
    at: u64,
    k: usize,
}

impl sph_core::Force for NanForce {
    fn name(&self) -> &'static str {
        "nan"
    }
    fn apply(
        &mut self,
        ctx: &sph_core::StepContext<'_>,
        _: &mut sph_core::Particles,
        acc: &mut [Vec3],
    ) {
        if ctx.step >= self.at {
            acc[self.k].y = f64::NAN;
        }
    }
}

/// The fused velocity update and advection give the bits of the separate passes: step sizes
/// (from the largest acceleration) and largest speeds of every step, positions and velocities
/// of the last good one, and the same error, naming the same particle, when an acceleration
/// is not finite.
#[test]
fn the_fused_velocity_update_gives_the_bits_of_the_separate_one() {
    let run = |separate: bool| {
        let mut sim = martin_moyce_sim(martin_moyce(10, 0.2), 0.2);
        if separate {
            sim.add_pass(Box::new(IdleAfterVelocity));
        }
        sim.add_force(Box::new(NanForce { at: 120, k: 77 }));
        let (mut reports, mut last_good) = (Vec::new(), None);
        let err = loop {
            match sim.step() {
                Ok(r) => {
                    reports.push((r.dt.to_bits(), r.max_speed.to_bits()));
                    let p = sim.particles();
                    last_good = Some((p.x.clone(), p.v.clone()));
                }
                Err(e) => break e,
            }
        };
        // (The failed step leaves the particles partly advanced, differently in the two.)
        (reports, err.to_string(), last_good)
    };
    let (fused, separate) = (run(false), run(true));
    assert_eq!(fused.0.len(), 120, "the NaN stops the run at step 121");
    assert_eq!(fused.0, separate.0, "step sizes or largest speeds differ");
    assert!(fused.1.contains("non-finite acceleration"), "{}", fused.1);
    assert_eq!(fused.1, separate.1);
    assert!(fused.2 == separate.2, "positions or velocities differ");
}
