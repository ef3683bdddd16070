//! Times each refinement criterion alone on the dam-break column (no step around it), the
//! fastest of `repeats` calls: `cargo run --release -p sph-wavelet --example criteria_micro --
//! [particles] [repeats]` (default 120000, 20). Set `RAYON_NUM_THREADS` for the thread count.
//! Ends with a digest of the three results (equal digests: bitwise equal results).

use sph_core::Real;
use sph_wavelet::criterion::{
    Neighborhood, SurfaceDetector, WaveletForm, detect_surface, distance_field, wavelet_energy,
};
use sph_wavelet::scenes::dam_break_column;
use std::time::Instant;

fn fastest(repeats: usize, mut f: impl FnMut()) -> f64 {
    (0..repeats)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let n = args.first().copied().unwrap_or(120_000);
    let repeats = args.get(1).copied().unwrap_or(20);
    let mut sim = dam_break_column(n);
    for _ in 0..3 {
        sim.step().expect("the column steps");
    }
    let p = sim.particles();
    let nb = Neighborhood {
        domain: &sim.params().domain,
        layers: sim.layers(),
        x: &p.x,
        layer: &p.layer,
        lists: sim.neighbor_lists(),
        boundary: Some((sim.boundary(), sim.boundary_neighbor_lists())),
    };
    let volume: Vec<Real> = p.mass.iter().zip(&p.density).map(|(m, r)| m / r).collect();
    let mut flags = vec![false; p.len()];
    let mut d = vec![0.0; p.len()];
    let mut e = vec![0.0; p.len()];
    let cap = 0.05f64.next_up();
    for round in 0..4 {
        let ts = fastest(repeats, || {
            detect_surface(&nb, &volume, SurfaceDetector::default(), &mut flags)
        });
        let td = fastest(repeats, || {
            distance_field(&nb, &flags, cap, &mut d);
        });
        let te = fastest(repeats, || {
            wavelet_energy(&nb, &p.v, &p.mass, WaveletForm::Relative, &mut e)
        });
        println!(
            "round {round}: {} particles, {} threads: surface detection {ts:.2} ms, distance field {td:.2} ms, wavelet energy {te:.2} ms",
            p.len(),
            rayon::current_num_threads()
        );
    }
    // FNV-1a over the flags and the bits of the distances and energies.
    let bytes = flags
        .iter()
        .map(|&f| u64::from(f))
        .chain(d.iter().chain(&e).map(|v| v.to_bits()));
    let digest = bytes.fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b).wrapping_mul(0x0100_0000_01b3)
    });
    println!("digest {digest:016x}");
}
