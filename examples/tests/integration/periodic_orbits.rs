//! The periodic-orbits run with its defaults, against values computed
//! without the toolkit (`examples/references/rossler_period_doublings.py`:
//! the Routh–Hurwitz root for the Hopf point; scipy DOP853 shooting at
//! rtol 1e-12 with brentq on the flip multiplier for the period doublings)
//! and against the crate's own shooting at the located points.

use contbvp_examples::periodic_orbits::{run, Rossler, Settings};
use periodic::{shoot_periodic_orbit, ShootingOptions};

use crate::common::*;

/// scipy's period doublings (a, period) on the period-1 and the period-2
/// branch.
const PERIOD_DOUBLINGS: [(f64, f64); 2] = [
    (0.334_856_622_569_9, 6.179_933_981_209),
    (0.374_757_964_825_3, 12.412_674_951_747),
];

/// The root of the Routh–Hurwitz condition in [lo, hi] by bisection.
fn hopf_root(field: &Rossler, mut lo: f64, mut hi: f64) -> f64 {
    let g = |a: f64| field.hopf_condition(a).map_or(f64::NAN, |(h, _)| h);
    let g_lo = g(lo);
    assert!(g_lo * g(hi) < 0.0, "no sign change in [{lo}, {hi}]");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) * g_lo > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn periodic_orbits_from_the_hopf_point_through_two_period_doublings() {
    let _guard = heavy();
    let dir = scratch("periodic-orbits");
    let out = dir.join("out");
    let settings = Settings {
        quiet: true,
        ..Settings::default()
    };
    let report = run(&out, &settings).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(report.stopped_early, None);

    // The Hopf point, against the Routh–Hurwitz root and ω² = p2 there.
    let field = Rossler { b: 2.0, c: 4.0 };
    let a_hopf = hopf_root(&field, 0.1, 0.15);
    let h = &report.hopf;
    assert_eq!(h.located, 1);
    assert!(
        (h.a - a_hopf).abs() < 1e-9,
        "Hopf at a = {} vs {a_hopf}",
        h.a
    );
    let (_, p2) = field.hopf_condition(a_hopf).unwrap_or((f64::NAN, f64::NAN));
    assert!((h.omega * h.omega - p2).abs() < 1e-8, "ω = {}", h.omega);
    assert!(h.first_lyapunov < 0.0, "l1 = {}", h.first_lyapunov);

    // The first cycle: the normal form's period and amplitude to O(ε²).
    let s = &report.start;
    let eps2 = s.amplitude * s.amplitude;
    assert!(
        s.a > h.a,
        "a supercritical Hopf point's cycles lie at a > a_H"
    );
    assert!((s.period / s.period_guess - 1.0).abs() < eps2, "{s:?}");
    assert!(
        (s.x_amplitude / s.x_amplitude_guess - 1.0).abs() < eps2,
        "{s:?}"
    );

    // The two period doublings, against scipy's and the crate's shooting.
    let pd: Vec<_> = ["period-1", "period-2"]
        .iter()
        .map(|name| {
            let found: Vec<_> = report
                .period_doublings
                .iter()
                .filter(|p| p.branch == *name)
                .collect();
            assert_eq!(found.len(), 1, "{name}: {:?}", report.period_doublings);
            found[0]
        })
        .collect();
    for (p, (a, period)) in pd.iter().zip(PERIOD_DOUBLINGS) {
        assert!((p.a - a).abs() < 1e-8, "{}: a = {} vs {a}", p.branch, p.a);
        assert!(
            (p.period - period).abs() < 1e-7,
            "{}: T = {}",
            p.branch,
            p.period
        );
        let shot = shoot_periodic_orbit(&field, p.a, &p.x0, p.period, &ShootingOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e}", p.branch));
        assert!(
            (shot.period - p.period).abs() < 1e-8,
            "{}: {shot:?}",
            p.branch
        );
        let flip = shot
            .multipliers
            .iter()
            .map(|m| m.re)
            .fold(f64::INFINITY, f64::min);
        assert!(
            (flip + 1.0).abs() < 1e-7,
            "{}: shooting's flip {flip}",
            p.branch
        );
        assert!((p.flip + 1.0).abs() < 1e-7, "{}: flip {}", p.branch, p.flip);
    }

    // Stability changes where it must, once per branch: the equilibrium
    // at the Hopf point, the period-1 cycles at the first doubling, the
    // period-2 cycles (which start there) at theirs.
    for (name, at) in [
        ("equilibrium", h.a),
        ("period-1", pd[0].a),
        ("period-2", pd[1].a),
    ] {
        let b = report
            .branches
            .iter()
            .find(|b| b.name == name)
            .unwrap_or_else(|| panic!("no {name} branch"));
        assert!(b.finished, "{b:?}");
        assert_eq!(b.stability_changes.len(), 1, "{b:?}");
        let (lo, hi) = b.stability_changes[0];
        assert!(
            lo.min(hi) <= at && at <= lo.max(hi),
            "{name}: {at} not in {lo}..{hi}"
        );
    }
    // The switch: the period-2 cycles begin just past the first doubling
    // (a supercritical one: they exist on its unstable side).
    let p2 = report.branches.iter().find(|b| b.name == "period-2");
    assert!(
        p2.is_some_and(|b| b.a_range.0 > pd[0].a && b.a_range.0 < pd[0].a + 1e-2),
        "{p2:?}"
    );

    for name in ["bifurcation.png", "orbits.png"] {
        let png = std::fs::read(out.join(name)).unwrap_or_default();
        assert!(
            png.len() > 10_000 && png.starts_with(&[0x89, b'P', b'N', b'G']),
            "{name}: {} bytes",
            png.len()
        );
    }
    assert!(out.join("summary.md").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
