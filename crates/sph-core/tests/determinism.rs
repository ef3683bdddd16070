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
