//! Dam break against Martin & Moyce (1952), Phil. Trans. R. Soc. A 244:312, `n^2 = 2`,
//! `a = 2.25 in`: surge front `Z = x/a` against `T = t sqrt(2g/a)`
//! (`shared/refdata/martin_moyce_1952_surge_front_n2_2_a2.25in_table.csv`).

mod common;

use common::reference;
use sph_core::cases::martin_moyce::{
    REFERENCE, martin_moyce, martin_moyce_sim, surge_error, surge_history,
};

fn run(across: usize) -> (usize, f64, Vec<(f64, f64)>) {
    let tank = 0.3;
    let mut sim = martin_moyce_sim(martin_moyce(across, tank), tank);
    let n = sim.particles().len();
    let h = surge_history(&mut sim, 3.0, 30).expect("dam break stays stable");
    (n, surge_error(&h, &reference(REFERENCE), 3.0).unwrap(), h)
}

#[test]
fn surge_front_within_ten_percent_at_two_resolutions() {
    for across in [20, 40] {
        let (n, err, h) = run(across);
        println!(
            "Martin & Moyce, {across} particles across a ({n} fluid particles): mean relative front error {:.2} % for T <= 3",
            100.0 * err
        );
        println!(
            "  (T, Z): {:?}",
            h.iter()
                .map(|(t, z)| (format!("{t:.2}"), format!("{z:.3}")))
                .collect::<Vec<_>>()
        );
        assert!(err < 0.10, "{across} across: mean relative error {err}");
    }
}
