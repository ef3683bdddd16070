//! Thread scaling of the dam-break step, measured in one process: `cargo run --release -p
//! sph-benches --example thread_scaling -- [across] [steps] [warmup] [threads]`.
//!
//! The same simulation steps alternately on a pool of 1 thread and on a pool of `threads`
//! (default 2) in the order 1 T T 1 1 T T 1 ..., so both see the same particles and the same
//! machine within milliseconds: on a machine whose speed drifts by tens of percent between
//! runs (ours, `benches/README.md`), two separate runs cannot show a ratio such as issue #9's
//! "2 threads at least 1.85 x faster than 1". It prints per pass the minimum, the median and
//! the mean ms of each pool and their ratios `1 thread / T threads` (the speed-up). The
//! minimum is the step least disturbed by other work on the machine; the mean counts the
//! steps that rebuild the neighbour lists (about one in five); the median is a step without
//! one. The result does not depend on the pool (bitwise, `tests/determinism.rs`), so the
//! alternation changes no bit of the run.

use sph_benches::dam_break;
use std::collections::BTreeMap;

fn main() {
    let args = sph_benches::integer_args();
    let across = args.first().copied().unwrap_or(sph_benches::ACROSS_120K);
    let steps = args.get(1).copied().unwrap_or(40);
    let warmup = args.get(2).copied().unwrap_or(3);
    let threads = args.get(3).copied().unwrap_or(2);
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .expect("thread pool")
    };
    let pools = [pool(1), pool(threads)];
    let mut sim = dam_break(across);
    for k in 0..warmup {
        pools[k % 2].install(|| sim.step()).expect("stable");
    }
    // Per (pool, pass): ms of every step.
    let mut per: BTreeMap<(usize, &'static str), Vec<f64>> = BTreeMap::new();
    for k in 0..steps {
        let which = ((k / 2) % 2) ^ (k % 2);
        sim.reset_timings();
        let t = std::time::Instant::now();
        pools[which].install(|| sim.step()).expect("stable");
        let wall = t.elapsed().as_secs_f64() * 1e3;
        for e in sim.timings().entries() {
            per.entry((which, e.name))
                .or_default()
                .push(e.total.as_secs_f64() * 1e3);
        }
        per.entry((which, "step")).or_default().push(wall);
    }
    let median = |x: &[f64]| {
        let mut y = x.to_vec();
        y.sort_by(f64::total_cmp);
        y[y.len() / 2]
    };
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    let min = |x: &[f64]| x.iter().copied().fold(f64::INFINITY, f64::min);
    println!(
        "fluid {}, {steps} steps alternating 1 and {threads} threads; ms per step, min / median / mean",
        sim.particles().len()
    );
    println!(
        "{:28} {:>26} {:>26} {:>22}",
        "pass",
        "1 thread",
        format!("{threads} threads"),
        "speed-up"
    );
    let names: Vec<&str> = per.keys().filter(|k| k.0 == 0).map(|k| k.1).collect();
    for n in names {
        let (Some(a), Some(b)) = (per.get(&(0, n)), per.get(&(1, n))) else {
            continue;
        };
        let [sa, sb] = [a, b].map(|x| [min(x), median(x), mean(x)]);
        println!(
            "{n:28} {:8.3} / {:6.3} / {:6.3} {:8.3} / {:6.3} / {:6.3} {:6.2} / {:5.2} / {:5.2}",
            sa[0],
            sa[1],
            sa[2],
            sb[0],
            sb[1],
            sb[2],
            sa[0] / sb[0],
            sa[1] / sb[1],
            sa[2] / sb[2]
        );
    }
}
