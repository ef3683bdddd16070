//! The criteria on configurations with a known answer: uniform translation, a shear layer in
//! a still block, and the surface and depth of a sphere and a box of fluid; and the lane forms
//! of the pair sums against the same sums written one pair at a time.

use sph_core::simd::{Lanes4, Portable, Simd};
use sph_core::{Domain, Layer, LayerParams, Real, SimParams, SimulationBuilder, Vec3};
use sph_wavelet::criterion::{
    Neighborhood, SurfaceDetector, WaveletForm, build_lists, detect_surface, distance_field,
    mexican_hat, wavelet_energy,
};

const S: Real = 0.02;

struct Cloud {
    domain: Domain,
    layers: LayerParams,
    x: Vec<Vec3>,
    layer: Vec<Layer>,
    mass: Vec<Real>,
    lists: sph_core::grid::Neighbors,
}

impl Cloud {
    fn new(x: Vec<Vec3>) -> Self {
        Self::in_domain(x, Domain::new(Vec3::splat(-1.0), Vec3::splat(1.0)))
    }
    fn in_domain(x: Vec<Vec3>, domain: Domain) -> Self {
        let layers = SimParams::new(domain, S).layers();
        let layer = vec![Layer::Large; x.len()];
        let lists = build_lists(&domain, &layers, &x, &layer);
        let mass = vec![layers.mass[0]; x.len()];
        Self {
            domain,
            layers,
            x,
            layer,
            mass,
            lists,
        }
    }
    fn nb(&self) -> Neighborhood<'_> {
        Neighborhood {
            domain: &self.domain,
            layers: &self.layers,
            x: &self.x,
            layer: &self.layer,
            lists: &self.lists,
            boundary: None,
        }
    }
    fn energy(&self, v: &[Vec3], form: WaveletForm) -> Vec<Real> {
        let mut e = vec![0.0; self.x.len()];
        wavelet_energy(&self.nb(), v, &self.mass, form, &mut e);
        e
    }
    fn surface(&self, det: SurfaceDetector) -> Vec<bool> {
        let vol = vec![S * S * S; self.x.len()];
        let mut s = vec![false; self.x.len()];
        detect_surface(&self.nb(), &vol, det, &mut s);
        s
    }
}

fn block(n: [usize; 3]) -> Vec<Vec3> {
    let max = Vec3::new(n[0] as Real, n[1] as Real, n[2] as Real) * S;
    SimulationBuilder::lattice(-max / 2.0, max / 2.0, S)
}

/// The four partial sums of `sph_core::lanes` added in their fixed order.
fn total(a: [Real; 4]) -> Real {
    Portable.load(a).total()
}

/// Eqs 9-11 (relative form) one pair at a time: pair `k` of a list into the partial sums of
/// lane `k mod 4`, as the lane loop adds it.
fn energy_pairwise(c: &Cloud, v: &[Vec3]) -> Vec<Real> {
    let m = c.layers.mass[0];
    (0..c.x.len())
        .map(|i| {
            let s = c.layers.support[c.layer[i].index()];
            let inv_s2 = 1.0 / (s * s);
            let (mut psi, mut acc) = ([0.0; 4], [[0.0; 4]; 3]);
            for (k, j) in c.lists.of(i).iter().enumerate() {
                let j = j as usize;
                let q2 = c.domain.separation(c.x[i], c.x[j]).length_squared() * inv_s2;
                let p = if q2 < 1.0 { mexican_hat(q2) } else { 0.0 };
                let u = v[j] - v[i];
                psi[k % 4] += p;
                for (a, u) in acc.iter_mut().zip([u.x, u.y, u.z]) {
                    a[k % 4] += u * p;
                }
            }
            let acc = Vec3::new(total(acc[0]), total(acc[1]), total(acc[2]));
            // `u_i - u_i + acc` of the relative form.
            let u_hat = (Vec3::ZERO + acc) / (s.sqrt() * (1.0 + total(psi)));
            0.5 * m * u_hat.length_squared()
        })
        .collect()
}

/// The offset detector one pair at a time, in the same lane order, with volume `vol`.
fn surface_pairwise(c: &Cloud, vol: Real, threshold: Real) -> Vec<bool> {
    (0..c.x.len())
        .map(|i| {
            let h = c.layers.support[c.layer[i].index()];
            let (mut volume, mut first) = ([0.0; 4], [[0.0; 4]; 3]);
            for (k, j) in c.lists.of(i).iter().enumerate() {
                let d = c.domain.separation(c.x[j as usize], c.x[i]);
                let w = if d.length_squared() < h * h { vol } else { 0.0 };
                volume[k % 4] += w;
                for (f, d) in first.iter_mut().zip([d.x, d.y, d.z]) {
                    f[k % 4] += d * w;
                }
            }
            let f = Vec3::new(total(first[0]), total(first[1]), total(first[2]));
            (f / (vol + total(volume))).length() > threshold * h
        })
        .collect()
}

/// The lane loops (vector loads of the neighbours' positions and velocities, padding lanes
/// masked) give every bit of the sums written one pair at a time, in a closed box and in one
/// periodic along x and y (the minimum image), on a jittered lattice with random velocities.
#[test]
fn lane_forms_give_the_bits_of_the_pairwise_sums() {
    let mut rng = sph_core::rng::SplitMix64::new(7);
    for periodic in [false, true] {
        let half = Vec3::new(0.1, 0.1, 0.06);
        let domain = Domain::new(-half, half).with_periodic([periodic, periodic, false]);
        let x: Vec<Vec3> = SimulationBuilder::lattice(-half, half, S)
            .into_iter()
            .map(|p| {
                let j = Vec3::new(rng.range(-0.3, 0.3), rng.range(-0.3, 0.3), 0.0) * S;
                domain.wrap(p + j)
            })
            .collect();
        let c = Cloud::in_domain(x, domain);
        let v: Vec<Vec3> = (0..c.x.len())
            .map(|_| {
                Vec3::new(
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                )
            })
            .collect();
        let (lanes, pairs) = (c.energy(&v, WaveletForm::Relative), energy_pairwise(&c, &v));
        let same = lanes
            .iter()
            .zip(&pairs)
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "periodic {periodic}: energies differ");
        let threshold = 0.2;
        let flags = c.surface(SurfaceDetector::Offset { threshold });
        assert_eq!(
            flags,
            surface_pairwise(&c, S * S * S, threshold),
            "periodic {periodic}"
        );
        let n_surface = flags.iter().filter(|&&f| f).count();
        println!(
            "periodic {periodic}: {} particles, {n_surface} on the surface, energies and flags equal",
            c.x.len()
        );
        // The periodic box has no surface across x and y, the closed one has.
        assert!(n_surface > 0 && n_surface < c.x.len());
    }
}

#[test]
fn uniform_translation_has_zero_energy_only_in_the_relative_form() {
    let c = Cloud::new(block([10, 10, 10]));
    let u = Vec3::new(1.5, -0.5, 0.25);
    let v = vec![u; c.x.len()];
    let rel = c.energy(&v, WaveletForm::Relative);
    assert!(
        rel.iter().all(|e| *e == 0.0),
        "relative form must vanish exactly"
    );
    let paper = c.energy(&v, WaveletForm::Paper);
    // The normalised sum reproduces u: e^ = m |u|^2 / (2 s) with s = h.
    let expect = 0.5 * c.layers.mass[0] * u.length_squared() / c.layers.support[0];
    for e in &paper {
        assert!((e - expect).abs() < 1e-12 * expect, "{e} vs {expect}");
    }
    println!(
        "uniform translation |u| = {:.3} m/s: relative e^ = 0, paper e^ = {expect:.4e} J/m",
        u.length()
    );
}

#[test]
fn a_shear_layer_in_a_still_block_has_the_highest_energy() {
    let c = Cloud::new(block([16, 16, 16]));
    // A thin moving sheet |z| < s in still fluid.
    let v: Vec<Vec3> =
        c.x.iter()
            .map(|x| if x.z.abs() < S { Vec3::X } else { Vec3::ZERO })
            .collect();
    let e = c.energy(&v, WaveletForm::Relative);
    let h = c.layers.support[0];
    let near = |x: Vec3| x.z.abs() < S + h;
    let emax_far = (0..c.x.len())
        .filter(|&i| !near(c.x[i]))
        .map(|i| e[i])
        .fold(0.0, Real::max);
    let emin_sheet = (0..c.x.len())
        .filter(|&i| c.x[i].z.abs() < S && c.x[i].x.abs() < 0.1 && c.x[i].y.abs() < 0.1)
        .map(|i| e[i])
        .fold(Real::INFINITY, Real::min);
    assert_eq!(
        emax_far, 0.0,
        "still fluid farther than h from the layer has no energy"
    );
    assert!(emin_sheet > 0.0);
    // The top-energy particles are those of the sheet and its edge.
    let mut order: Vec<usize> = (0..c.x.len()).collect();
    order.sort_by(|&a, &b| e[b].total_cmp(&e[a]));
    let sheet = c.x.iter().filter(|x| x.z.abs() < S).count();
    assert!(order[..sheet].iter().all(|&i| near(c.x[i])));
    println!(
        "shear layer: min e^ in the sheet {emin_sheet:.3e} J/m, max e^ farther than h: {emax_far}"
    );
}

#[test]
fn energy_stays_finite_for_isolated_and_mixed_scale_particles() {
    let mut x = block([4, 4, 4]);
    x.push(Vec3::splat(0.9)); // isolated
    let mut c = Cloud::new(x);
    for i in (0..c.x.len()).step_by(2) {
        c.layer[i] = Layer::Small;
        c.mass[i] = c.layers.mass[1];
    }
    c.lists = build_lists(&c.domain, &c.layers, &c.x, &c.layer);
    let v: Vec<Vec3> = (0..c.x.len()).map(|i| Vec3::X * (i % 7) as Real).collect();
    for form in [WaveletForm::Paper, WaveletForm::Relative] {
        assert!(c.energy(&v, form).iter().all(|e| e.is_finite()));
    }
}

/// Exact Euclidean distance from each particle to the nearest surface particle.
fn nearest_surface(x: &[Vec3], s: &[bool]) -> Vec<Real> {
    let surf: Vec<Vec3> = (0..x.len()).filter(|&i| s[i]).map(|i| x[i]).collect();
    x.iter()
        .map(|&p| {
            surf.iter()
                .map(|&q| (p - q).length())
                .fold(Real::INFINITY, Real::min)
        })
        .collect()
}

/// Checks the surface and the distance field against the exact depth `depth(x)` of a shape
/// whose outer lattice layer sits at depth s/2.
fn check_shape(name: &str, x: Vec<Vec3>, depth: impl Fn(Vec3) -> Real) {
    let c = Cloud::new(x);
    let cap = 0.2;
    for det in [SurfaceDetector::default(), SurfaceDetector::Implicit] {
        let s = c.surface(det);
        // Surface = outer layer.
        let (mut missed, mut extra) = (0, 0);
        for (&xi, &si) in c.x.iter().zip(&s) {
            let dp = depth(xi);
            if dp < 0.5 * S + 1e-9 && !si {
                missed += 1;
            }
            if dp > 1.5 * S && si {
                extra += 1;
            }
        }
        let count = s.iter().filter(|f| **f).count();
        println!(
            "{name} {det:?}: {count} surface particles of {}, {missed} of the outer layer missed, {extra} deeper than 1.5 s flagged",
            c.x.len()
        );
        // The offset detector finds the whole outer layer; eq 12 probed in 26 directions misses
        // a few particles whose outward normal falls between the probes (reported).
        let allowed = if det == SurfaceDetector::Implicit {
            count / 10
        } else {
            0
        };
        assert!(missed <= allowed, "{name} {det:?}: {missed} missed");
        assert_eq!(extra, 0, "{name} {det:?}");
        let mut d = vec![0.0; c.x.len()];
        let stats = distance_field(&c.nb(), &s, cap, &mut d);
        let exact = nearest_surface(&c.x, &s);
        let (mut worst_nn, mut sum_nn, mut worst_geo, mut sum_geo, mut k) =
            (0.0 as Real, 0.0, 0.0 as Real, 0.0, 0);
        for i in 0..c.x.len() {
            if d[i] >= cap {
                assert!(exact[i] > cap - 2.0 * c.layers.support[0]);
                continue;
            }
            // The graph path is never shorter than the straight line.
            assert!(d[i] >= exact[i] - 1e-12);
            let geo = (depth(c.x[i]) - 0.5 * S).max(0.0);
            worst_nn = worst_nn.max(d[i] - exact[i]);
            sum_nn += d[i] - exact[i];
            worst_geo = worst_geo.max((d[i] - geo).abs());
            sum_geo += (d[i] - geo).abs();
            k += 1;
        }
        println!(
            "  distance field: {} sweeps; vs nearest surface particle: max {:.2} s, mean {:.3} s; vs exact depth: max {:.2} s, mean {:.3} s",
            stats.iterations,
            worst_nn / S,
            sum_nn / k as Real / S,
            worst_geo / S,
            sum_geo / k as Real / S
        );
        assert!(worst_nn < 0.5 * S, "{name}: graph distance too long");
        // A lattice sphere's outer layer spans depths 0 to ~s, hence the loose bound.
        assert!(worst_geo < 1.25 * S, "{name}: depth error");
        // d grows with depth: mean d per depth bin of one spacing is increasing.
        let bins: Vec<Real> = (0..6)
            .filter_map(|b| {
                let sel: Vec<Real> = (0..c.x.len())
                    .filter(|&i| ((depth(c.x[i]) / S) as usize) == b)
                    .map(|i| d[i])
                    .collect();
                (!sel.is_empty()).then(|| sel.iter().sum::<Real>() / sel.len() as Real)
            })
            .collect();
        assert!(bins.windows(2).all(|w| w[1] > w[0]), "{name}: {bins:?}");
    }
}

#[test]
fn box_surface_is_the_outer_layer_and_distance_grows_with_depth() {
    let n = [14usize, 12, 10];
    let half = Vec3::new(n[0] as Real, n[1] as Real, n[2] as Real) * S / 2.0;
    check_shape("box", block(n), |x| {
        let d = half - x.abs();
        d.x.min(d.y).min(d.z)
    });
}

#[test]
fn sphere_surface_is_the_outer_layer_and_distance_grows_with_depth() {
    let r = 7.0 * S;
    let x: Vec<Vec3> = block([16, 16, 16])
        .into_iter()
        .filter(|p| p.length() < r)
        .collect();
    // Lattice points lie up to s/2 inside the sphere r; the outer layer's depth is measured
    // from the sphere r - s/2 + s/2.
    check_shape("sphere", x, |p| r - p.length());
}
