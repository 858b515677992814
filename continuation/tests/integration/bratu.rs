//! Bratu's problem around its fold with both algorithms and both schemes.

use crate::common::*;
use bvp_core::{AutoDiff, Scheme, SolverOptions, Threading};
use bvp_testset::{Bratu, BratuWithPulse};
use continuation::*;

/// λ_c of Bratu's problem, from the closed form (θ_c/4) tanh(θ_c/4) = 1.
const LAMBDA_C: f64 = 3.513830719125162;

fn check_branch(branch: &Branch, label: &str) -> (f64, f64) {
    let folds: Vec<_> = branch.folds().collect();
    assert_eq!(
        folds.len(),
        1,
        "{label}: one fold expected, got {}",
        folds.len()
    );
    let fold = folds[0];
    let err = (fold.lambda - LAMBDA_C).abs();
    eprintln!(
        "{label}: fold λ = {:.15} error {:.3e} τ = {:.2e}",
        fold.lambda, err, fold.tau
    );
    let tolerance = verified_tolerance(LAMBDA_C);
    assert!(
        err < tolerance,
        "{label}: fold at {} (error {err:e}, tolerance {tolerance:e})",
        fold.lambda
    );
    let users: Vec<_> = branch.lambda_points().collect();
    assert_eq!(users.len(), 2, "{label}: λ = 2 crossed on both branches");
    let mut slopes: Vec<f64> = users.iter().map(|p| p.monitors[0]).collect();
    slopes.sort_by(f64::total_cmp);
    for u in &users {
        assert!(
            (u.lambda - 2.0).abs() < 1e-12,
            "{label}: user point λ = {}",
            u.lambda
        );
    }
    let (lo, hi) = (
        Bratu::slope_at_zero(2.0, true),
        Bratu::slope_at_zero(2.0, false),
    );
    eprintln!(
        "{label}: u'(0) at λ = 2: {:.12} (exact {:.12}), {:.12} (exact {:.12})",
        slopes[0], lo, slopes[1], hi
    );
    assert!((slopes[0] - lo).abs() < 1e-6 * lo, "{label}: lower u'(0)");
    assert!((slopes[1] - hi).abs() < 1e-6 * hi, "{label}: upper u'(0)");
    // Every regular point lies on the exact branch: u'(0) matches the
    // closed form for its λ, on the side given by the sign of τ.
    for p in &branch.points[1..] {
        if (p.lambda - LAMBDA_C).abs() < 1e-3 {
            continue;
        }
        let exact = Bratu::slope_at_zero(p.lambda, p.tau > 0.0);
        assert!(
            (p.monitors[0] - exact).abs() < 1e-6 * exact.max(1.0),
            "{label}: point at λ = {} has u'(0) = {}, exact {exact}",
            p.lambda,
            p.monitors[0]
        );
    }
    (slopes[0], slopes[1])
}

fn run(scheme: Scheme, algorithm: Algorithm) -> Branch {
    let p = bratu();
    let start = bratu_start(scheme);
    let cont = Continuation::new(&p, options(scheme))
        .quiet(true)
        .event(Event::lambda(2.0))
        .monitor("u'(0)", |s| s.eval(0.0)[1]);
    completed(cont.run(&start, algorithm))
}

fn run_sweep(scheme: Scheme) -> Branch {
    run(scheme, sweep(vec![1.5; 8], Direction::IncreasingLambda))
}

fn run_pac(scheme: Scheme) -> Branch {
    run(scheme, predictor_corrector(30))
}

#[test]
fn bratu_both_algorithms_both_schemes_agree() {
    let mut results = Vec::new();
    for scheme in [Scheme::Order4, Scheme::Order6] {
        let b = run_sweep(scheme);
        for p in &b.points {
            eprintln!(
                "sweep {scheme:?}: λ = {:.6} σ = {:.3} τ = {:.3} u'(0) = {:.6} mesh {}",
                p.lambda, p.sigma, p.tau, p.monitors[0], p.mesh_intervals
            );
        }
        results.push(check_branch(&b, &format!("sweep {scheme:?}")));
        let b = run_pac(scheme);
        for p in &b.points {
            eprintln!(
                "pac {scheme:?}: λ = {:.6} σ = {:.3} τ = {:.3} u'(0) = {:.6} mesh {} its {}",
                p.lambda, p.sigma, p.tau, p.monitors[0], p.mesh_intervals, p.newton_iterations
            );
        }
        results.push(check_branch(&b, &format!("pac {scheme:?}")));
    }
    for r in &results[1..] {
        assert!((r.0 - results[0].0).abs() < 1e-6 * results[0].0);
        assert!((r.1 - results[0].1).abs() < 1e-6 * results[0].1);
    }
}

/// Sub-steps held to 64 times the tolerances only carry a sweep along: its
/// points are solved again and verified at the tolerances themselves, so
/// both sweeps' points lie on the exact branch, the fold and the λ events
/// are located as before, and the regular points agree to the tolerance.
#[test]
fn sub_steps_at_coarser_tolerances_leave_the_reported_points_unchanged() {
    let branches: Vec<Branch> = [1.0, 64.0]
        .into_iter()
        .map(|factor| {
            let mut algorithm =
                SweepOptions::new(vec![1.5; 8]).with_direction(Direction::IncreasingLambda);
            algorithm.substeps.tolerance_factor = factor;
            let b = run(Scheme::Order6, Algorithm::Sweep(algorithm));
            check_branch(&b, &format!("tolerance factor {factor}"));
            b
        })
        .collect();
    let regular = |b: &Branch| -> Vec<(f64, f64)> {
        b.points
            .iter()
            .filter(|p| p.kind == PointKind::Regular)
            .map(|p| (p.sigma, p.monitors[0]))
            .collect()
    };
    let (tight, coarse) = (regular(&branches[0]), regular(&branches[1]));
    assert_eq!(tight.len(), coarse.len());
    for ((sa, ua), (sb, ub)) in tight.iter().zip(&coarse) {
        assert_eq!(sa, sb);
        assert!(
            (ua - ub).abs() < 1e-7 * ua.abs().max(1.0),
            "σ = {sa}: u'(0) = {ua} and {ub}"
        );
    }
}

/// Both algorithms, their tangents and their events evaluate the augmented
/// problems point by point with the same arithmetic on whichever thread:
/// every pass on the calling thread and every pass on the pool give the
/// same branch bit for bit.
#[test]
fn branches_are_identical_on_one_thread_and_on_the_pool() {
    let solve = |threading: Threading, algorithm: Algorithm| -> Branch {
        let options = SolverOptions {
            threading,
            ..options(Scheme::Order6)
        };
        let start = bratu_start(Scheme::Order6);
        let p = bratu();
        let cont = Continuation::new(&p, options)
            .quiet(true)
            .event(Event::lambda(2.0))
            .monitor("u'(0)", |s| s.eval(0.0)[1]);
        completed(cont.run(&start, algorithm))
    };
    let algorithms = || {
        [
            sweep(vec![1.5; 8], Direction::IncreasingLambda),
            predictor_corrector(30),
        ]
    };
    for (one, pool) in algorithms().into_iter().zip(algorithms()) {
        let label = format!("{one:?}");
        let (a, b) = (
            solve(Threading::Sequential, one),
            solve(Threading::Parallel, pool),
        );
        assert!(!a.points.is_empty(), "{label}: no points");
        assert_eq!(a.points.len(), b.points.len(), "{label}: points");
        assert_eq!(a.special.len(), b.special.len(), "{label}: special points");
        for (p, q) in a
            .points
            .iter()
            .chain(&a.special)
            .zip(b.points.iter().chain(&b.special))
        {
            assert_eq!(p.kind, q.kind, "{label}: point {}", p.index);
            assert_eq!(
                (p.lambda.to_bits(), p.sigma.to_bits(), p.tau.to_bits()),
                (q.lambda.to_bits(), q.sigma.to_bits(), q.tau.to_bits()),
                "{label}: point {} at λ = {} and {}",
                p.index,
                p.lambda,
                q.lambda
            );
            assert_eq!(
                p.solution.function.mesh, q.solution.function.mesh,
                "{label}"
            );
            let bits = |y: &[f64]| y.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(&p.solution.function.y),
                bits(&q.solution.function.y),
                "{label}: point {}",
                p.index
            );
        }
    }
}

/// Algorithm 1 without the polish (C.35): its points are the Newton
/// iterates of the corrector (C.24), whose adaptive solves meet the residual
/// indicators (a global-error verification of a correction would verify
/// nothing that is kept), and its fold and λ events are located by their
/// own solves. A point is as accurate as the corrector's test (C.25) makes
/// it: Newton's error after a last correction of relative size γ is about
/// γ², 1e-6 at the default γ = 1e-3, the size of the branch check's own
/// bound; at γ = 1e-5 both schemes find the fold, the λ = 2 points and
/// every regular point on the exact branch within that bound.
#[test]
fn unpolished_points_lie_on_the_branch() {
    for scheme in [Scheme::Order4, Scheme::Order6] {
        let b = run(
            scheme,
            Algorithm::PredictorCorrector(PredictorCorrectorOptions {
                max_steps: 30,
                polish: false,
                max_corrections: 5,
                correction_tolerance: 1e-5,
                ..PredictorCorrectorOptions::default()
            }),
        );
        check_branch(&b, &format!("unpolished {scheme:?}"));
    }
}

/// Along Bratu's branch, round the fold, each algorithm's meshes stay
/// within twice what a direct solve at the point's λ needs at the same
/// tolerances (the augmentation's accumulator refines none of them), and
/// every regular point's u is within its tolerance of the closed form on
/// its side of the fold.
#[test]
fn branch_meshes_stay_within_twice_a_direct_solve() {
    let opts = options(Scheme::Order6);
    let problem = bratu();
    for (name, branch) in [
        ("sweep", run_sweep(Scheme::Order6)),
        ("pac", run_pac(Scheme::Order6)),
    ] {
        let regular: Vec<_> = branch
            .points
            .iter()
            .filter(|p| p.kind == PointKind::Regular)
            .collect();
        assert!(regular.len() >= 8, "{name}: {} points", regular.len());
        for p in regular {
            let sol = &p.solution;
            let guess = |s: f64, y: &mut [f64]| sol.eval_into(s, y);
            let direct = match solve_from_ten_intervals(&problem, p.lambda, &guess, &opts) {
                Ok(d) => d,
                Err(e) => panic!("{name}: direct solve at λ = {}: {e}", p.lambda),
            };
            assert!(
                p.mesh_intervals <= 2 * direct.n_intervals(),
                "{name}: {} intervals at λ = {}, a direct solve {}",
                p.mesh_intervals,
                p.lambda,
                direct.n_intervals()
            );
            if (p.lambda - LAMBDA_C).abs() < 1e-3 {
                continue;
            }
            let lower = p.tau > 0.0;
            let error = sol
                .function
                .mesh
                .iter()
                .enumerate()
                .map(|(k, s)| {
                    let exact = Bratu::exact(p.lambda, lower, *s)[0];
                    (sol.node(k)[0] - exact).abs() / (opts.atol + opts.rtol * exact.abs())
                })
                .fold(0.0, f64::max);
            assert!(
                error <= 1.0,
                "{name}: u at λ = {} off the closed form by {error:.3} tolerances",
                p.lambda
            );
        }
    }
}

/// The user's choice of components reaches the augmented problems: Bratu
/// with an uncounted accumulator of a narrow pulse, continued to λ = 2, has
/// meshes within twice a direct solve of Bratu alone at each point's λ;
/// with the accumulator counted, the pulse refines them beyond that.
#[test]
fn a_users_uncounted_component_stays_uncounted_along_the_branch() {
    let opts = options(Scheme::Order6);
    let alone = bratu();
    let largest_ratio = |counted: bool| -> f64 {
        let problem = AutoDiff::new(BratuWithPulse {
            width: 0.01,
            counted,
        });
        let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
        let start = solve_from_ten_intervals(&problem, 0.0, &zero, &opts)
            .unwrap_or_else(|e| panic!("the start: {e}"));
        let cont = Continuation::new(&problem, opts.clone())
            .quiet(true)
            .event(Event::lambda(2.0).and_stop());
        let branch = completed(cont.run(&start, predictor_corrector(30)));
        assert!(branch.points.len() > 3, "{} points", branch.points.len());
        branch
            .points
            .iter()
            .map(|p| {
                let u = |s: f64, y: &mut [f64]| y.copy_from_slice(&p.solution.eval(s)[..2]);
                let direct = solve_from_ten_intervals(&alone, p.lambda, &u, &opts)
                    .unwrap_or_else(|e| panic!("Bratu alone at λ = {}: {e}", p.lambda));
                p.mesh_intervals as f64 / direct.n_intervals() as f64
            })
            .fold(0.0, f64::max)
    };
    let uncounted = largest_ratio(false);
    let counted = largest_ratio(true);
    assert!(
        uncounted <= 2.0,
        "uncounted: up to {uncounted:.2}× Bratu's mesh"
    );
    assert!(counted > 2.0, "counted: up to {counted:.2}× Bratu's mesh");
}

/// Algorithm 1 without corrections (K = 0, the default): the polish
/// corrects each predictor itself. Both schemes find the fold within the
/// tolerance and the user points at λ = 2 on both branches, as with the
/// paper's K = 5 corrections before the polish.
#[test]
fn the_polish_alone_corrects_the_predictor() {
    for scheme in [Scheme::Order4, Scheme::Order6] {
        let corrections = |k: usize| {
            let branch = run(
                scheme,
                Algorithm::PredictorCorrector(PredictorCorrectorOptions {
                    max_steps: 30,
                    max_corrections: k,
                    ..PredictorCorrectorOptions::default()
                }),
            );
            check_branch(&branch, &format!("K = {k} {scheme:?}"))
        };
        let (lo, hi) = corrections(0);
        let (lo_c, hi_c) = corrections(5);
        assert!((lo - lo_c).abs() < 1e-6 * lo_c, "{scheme:?}: lower u'(0)");
        assert!((hi - hi_c).abs() < 1e-6 * hi_c, "{scheme:?}: upper u'(0)");
    }
}

#[test]
fn no_corrections_need_the_polish() {
    let unpolished = PredictorCorrectorOptions {
        max_corrections: 0,
        polish: false,
        ..PredictorCorrectorOptions::default()
    };
    let p = bratu();
    let start = bratu_start(Scheme::Order6);
    let result = Continuation::new(&p, options(Scheme::Order6))
        .quiet(true)
        .run(&start, Algorithm::PredictorCorrector(unpolished));
    match result {
        Err(e) => assert!(e.to_string().contains("max_corrections"), "{e}"),
        Ok(r) => panic!("K = 0 without the polish ran: {}", r.stop),
    }
}

/// The located fold's error against λ_c and its notes, from a run of
/// `algorithm` with `solver` from u = 0 and the turning points refined at
/// `factor` times the tolerances.
fn refined_fold(solver: &SolverOptions, algorithm: Algorithm, factor: f64) -> (f64, Vec<String>) {
    let p = bratu();
    let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
    let start = solve_from_ten_intervals(&p, 0.0, &zero, solver)
        .unwrap_or_else(|e| panic!("{:?} start: {e}", solver.scheme));
    let location = LocationOptions {
        refinement_factor: factor,
        ..LocationOptions::default()
    };
    let branch = completed(
        Continuation::new(&p, solver.clone())
            .quiet(true)
            .location(location)
            .run(&start, algorithm),
    );
    let folds: Vec<_> = branch.folds().collect();
    assert_eq!(folds.len(), 1, "{:?}, factor {factor}", solver.scheme);
    let error = (folds[0].lambda - LAMBDA_C).abs();
    (error, folds[0].diagnostics.notes.clone())
}

/// At the library's default tolerance 1e-6 the fold is located again at
/// the tolerances scaled by `LocationOptions::refinement_factor` (1e-3):
/// its λ then meets the verified bound at those tolerances, for both
/// schemes, and at least ten times more accurately than the same run with
/// the refinement off, whose fold meets only the branch's bound. A factor
/// the fold already meets, and one no solve can, leave the fold as located.
#[test]
fn a_located_fold_is_refined_to_the_tighter_tolerances() {
    for scheme in [Scheme::Order4, Scheme::Order6] {
        let solver = SolverOptions::with_tolerance(scheme, 1e-6);
        let fold = |factor: f64| refined_fold(&solver, predictor_corrector(30), factor);
        let default_factor = LocationOptions::default().refinement_factor;
        let branch_bound = solver.atol + solver.rtol * LAMBDA_C;
        let refined_bound = default_factor * branch_bound;
        let ((refined, notes), (unrefined, _)) = (fold(default_factor), fold(1.0));
        eprintln!("{scheme:?}: fold error {refined:.2e} refined, {unrefined:.2e} not");
        assert!(notes.is_empty(), "{scheme:?}: {notes:?}");
        assert!(refined < refined_bound, "{scheme:?}: {refined:e}");
        assert!(unrefined < branch_bound, "{scheme:?}: {unrefined:e}");
        assert!(
            10.0 * refined < unrefined,
            "{scheme:?}: {refined:e}, {unrefined:e}"
        );
        // At 0.5 times the tolerances the verification's estimate of the
        // fold's λ error already meets them, so the fold is not located
        // again.
        assert_eq!(fold(0.5), (unrefined, vec![]), "{scheme:?}");
        // Tolerances beyond double precision, which the refinement's solves
        // refuse: the fold located at the solver's tolerances is kept, with
        // a note that says so.
        let (kept, notes) = fold(1e-12);
        assert_eq!(kept, unrefined, "{scheme:?}");
        assert!(
            notes
                .iter()
                .any(|n| n.contains("kept at the solver's tolerances")),
            "{scheme:?}: {notes:?}"
        );
    }
}

/// Under residual control no verification estimates the fold's λ error, so
/// every fold is refined; the refined solves may grow the mesh past the
/// continuation's cap on a step's solves (the order-4 scheme needs 5–6
/// times the branch's mesh at 1e-3 times the tolerances). With either
/// algorithm the refined fold is at least ten times more accurate than the
/// unrefined one.
#[test]
fn a_residual_controlled_fold_is_refined() {
    for scheme in [Scheme::Order4, Scheme::Order6] {
        let solver = SolverOptions {
            error_control: bvp_core::ErrorControl::Residual,
            ..SolverOptions::with_tolerance(scheme, 1e-6)
        };
        for (name, algorithm) in [
            ("Algorithm 1", predictor_corrector(30)),
            (
                "Algorithm 2",
                sweep(vec![1.5; 8], Direction::IncreasingLambda),
            ),
        ] {
            let fold = |factor: f64| refined_fold(&solver, algorithm.clone(), factor);
            let ((refined, notes), (unrefined, _)) = (fold(1e-3), fold(1.0));
            eprintln!("{scheme:?} {name}: fold error {refined:.2e} refined, {unrefined:.2e} not");
            assert!(notes.is_empty(), "{scheme:?} {name}: {notes:?}");
            assert!(
                10.0 * refined < unrefined,
                "{scheme:?} {name}: {refined:e}, {unrefined:e}"
            );
        }
    }
}
