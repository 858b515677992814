//! Special points on a step's segment of the branch: turning points (folds
//! in λ) and user points at given λ (AUTO's LP and UZ).
//!
//! Between the point (y_j, λ_j) and the next one, the branch is the family
//! of solutions of the sweep problem (D.14) through (y_j, λ_j) along t_j,
//! parameterized by σ (the hyperplanes are transversal to the branch there,
//! also at a fold in λ). On this family the pseudo-arclength tangent (C.12)
//! with t_{j-1} = t_j is exactly d(y, p, λ)/dσ (differentiate (D.13) in σ),
//! so its τ is dλ/dσ: a fold is a root of τ(σ) and a user point a root of
//! λ(σ) − λ_u. Both are found by the Illinois variant of regula falsi on a
//! bracket from the step's samples, each evaluation a solve of (D.14).

use bvp_core::{BvpProblem, InitialGuess, Solution, SolveError, Solver};

use crate::augment::strip;
use crate::continuity::{Rejection, StepGeometry};
use crate::inner_product::{combination_norm, PointView, Tangent};
use crate::sweep::{solve_at, Sample, StepFailure, StepRules};
use crate::tangent::pseudo_arclength_tangent;

/// How many solves an [`approach`] to a σ or a λ may take.
const APPROACH_ATTEMPTS: usize = 16;

/// What to locate.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Target {
    /// λ(σ) = λ_u.
    Lambda(f64),
    /// τ(σ) = dλ/dσ = 0.
    Fold,
}

/// A located special point.
pub(crate) struct Located {
    pub sigma: f64,
    pub point: Solution,
    pub lambda: f64,
    pub tau: f64,
    pub determinant_sign: Option<i8>,
    pub newton_iterations: usize,
    pub evaluations: usize,
}

struct Ctx<'a, 'r, 'g, P: ?Sized> {
    problem: &'a P,
    base: &'a Solution,
    tangent: &'a Tangent,
    rules: &'a StepRules<'r, 'g>,
    solver: &'a mut Solver,
    samples: Vec<Sample>,
    iterations: usize,
}

impl<P: BvpProblem + ?Sized> Ctx<'_, '_, '_, P> {
    fn value(&mut self, target: Target, sol: &Solution) -> Result<(f64, f64), SolveError> {
        let d = self.problem.dims();
        let (point, lambda) = strip(sol, d, None);
        Ok(match target {
            Target::Lambda(l) => (lambda - l, lambda),
            Target::Fold => {
                let t = pseudo_arclength_tangent(self.problem, &point, self.tangent, self.solver)?;
                (t.tau, lambda)
            }
        })
    }

    /// Solves (D.14) at σ, checked for continuity with the samples around
    /// it. When that fails from the samples' prediction (the sweep's
    /// sub-steps can be far apart where the branch bends fast), σ is
    /// approached from the nearest sample below in steps that halve after a
    /// failure, each accepted one becoming a sample that improves the next
    /// prediction ([`approach`], at most [`APPROACH_ATTEMPTS`] solves).
    fn solve(&mut self, sigma: f64) -> Result<Solution, SolveError> {
        let first = match self.solve_once(sigma) {
            Ok(sol) => return Ok(sol),
            Err(e) => e,
        };
        let below = self
            .samples
            .iter()
            .map(|s| s.sigma)
            .filter(|&s| s < sigma)
            .fold(f64::NEG_INFINITY, f64::max);
        if !below.is_finite() {
            return Err(into_solve_error(first));
        }
        approach(below, sigma, APPROACH_ATTEMPTS, |at| {
            self.solve_once(at).ok()
        })
        .ok_or_else(|| into_solve_error(first))
    }

    fn solve_once(&mut self, sigma: f64) -> Result<Solution, StepFailure> {
        let (sol, _) = solve_at(
            self.problem,
            self.base,
            self.tangent,
            &self.samples,
            sigma,
            self.rules,
            self.solver,
        )?;
        self.iterations += sol.stats.newton_iterations;
        let pos = self.samples.partition_point(|s| s.sigma < sigma);
        self.samples.insert(
            pos,
            Sample {
                sigma,
                solution: sol.clone(),
            },
        );
        Ok(sol)
    }
}

/// A rejection reported where a solver error is expected: the location
/// gives up on that σ as if the solve had failed.
fn into_solve_error(f: StepFailure) -> SolveError {
    match f {
        StepFailure::Solve(e) => e,
        StepFailure::Rejected(r) => SolveError::InvalidOption {
            name: "continuity of an event solve",
            value: f64::NAN,
            reason: match r {
                Rejection::Distance { .. } => "the solution lies too far from its predictor",
                Rejection::Angle { .. } => "the path turned too much",
                Rejection::Guard { .. } => "a guarded quantity jumped",
            },
        },
    }
}

/// Locates `target` between samples `lo` and `hi` of the step (indices into
/// `samples`, σ increasing) whose values have opposite signs (or are found
/// to); returns None when no sign change is found.
#[allow(clippy::too_many_arguments)]
pub(crate) fn locate<P: BvpProblem + ?Sized>(
    problem: &P,
    base: &Solution,
    tangent: &Tangent,
    samples: &[Sample],
    target: Target,
    rules: &StepRules<'_, '_>,
    solver: &mut Solver,
    sigma_tol: f64,
    value_tol: f64,
) -> Result<Option<Located>, SolveError> {
    if samples.len() < 2 {
        return Ok(None);
    }
    let mut ctx = Ctx {
        problem,
        base,
        tangent,
        rules,
        solver,
        samples: samples.to_vec(),
        iterations: 0,
    };
    // Bracket: for a user point, consecutive samples with a sign change of
    // λ − λ_u; for a fold, around the λ-extremal sample, widened to all
    // samples if that fails.
    let lambdas: Vec<f64> = samples
        .iter()
        .map(|s| {
            s.solution
                .function
                .params
                .last()
                .copied()
                .unwrap_or(f64::NAN)
        })
        .collect();
    let mut candidates: Vec<(usize, usize)> = Vec::new();
    match target {
        Target::Lambda(l) => {
            for k in 0..samples.len() - 1 {
                if (lambdas[k] - l) * (lambdas[k + 1] - l) <= 0.0 {
                    candidates.push((k, k + 1));
                }
            }
        }
        Target::Fold => {
            let sense = if lambdas[1] >= lambdas[0] { 1.0 } else { -1.0 };
            let mut best = 0;
            for k in 0..samples.len() {
                if sense * lambdas[k] > sense * lambdas[best] {
                    best = k;
                }
            }
            let lo = best.saturating_sub(1);
            let hi = (best + 1).min(samples.len() - 1);
            candidates.push((lo, hi));
            candidates.push((0, samples.len() - 1));
        }
    }
    let mut found = None;
    for (lo, hi) in candidates {
        let (sa, sb) = (samples[lo].sigma, samples[hi].sigma);
        let (ga, la) = ctx.value(target, &samples[lo].solution)?;
        let (gb, lb) = ctx.value(target, &samples[hi].solution)?;
        if ga == 0.0 {
            found = Some((sa, samples[lo].solution.clone(), ga, la));
            break;
        }
        if gb == 0.0 {
            found = Some((sb, samples[hi].solution.clone(), gb, lb));
            break;
        }
        if ga * gb > 0.0 {
            continue;
        }
        found = Some(illinois(
            &mut ctx,
            target,
            (sa, ga),
            (sb, gb),
            sigma_tol,
            value_tol,
        )?);
        break;
    }
    let evaluations = ctx.samples.len() - samples.len();
    let mut iterations = ctx.iterations;
    let Some((sigma, sol, _, lambda)) = found else {
        return Ok(None);
    };
    let (mut point, _) = strip(&sol, problem.dims(), None);
    let mut lambda = lambda;
    if let Target::Lambda(l) = target {
        // The bracketed point lies on the branch to the accuracy of the
        // solves along σ, whose meshes differ from one evaluation to the
        // next; the user asked for λ = λ_u exactly, so finish with a solve
        // of the problem itself at λ_u from it (τ ≠ 0 here, so λ is a
        // valid local parameter), kept only if it moved by less than the
        // distance limit times the spacing of the samples around it.
        let spacing = nearest_spacing(&ctx.samples, sigma)?;
        if let Some(exact) = march(problem, ctx.solver, point.clone(), l, &mut iterations) {
            let moved = combination_norm(&[
                (1.0, PointView::new(&exact.function, l)),
                (-1.0, PointView::new(&point.function, lambda)),
            ])?;
            let noise = ctx.rules.noise(ctx.solver, &sol)?;
            let geometry = StepGeometry {
                distance_ratio: (moved - noise).max(0.0) / spacing,
                angle_degrees: 0.0,
            };
            if geometry.verdict(ctx.rules.continuity).is_ok() {
                point = exact;
                lambda = l;
            }
        }
    }
    // The unit tangent at the located point, oriented along the step's: its
    // τ (zero at a fold, to the location's accuracy) and the sign of the
    // bordered determinant.
    let mut at = point.clone();
    at.lambda = lambda;
    let mut t = pseudo_arclength_tangent(problem, &at, tangent, ctx.solver)?;
    let kappa = t.norm()?;
    t.scale(1.0 / kappa);
    Ok(Some(Located {
        sigma,
        point,
        lambda,
        tau: t.tau,
        determinant_sign: t.determinant_sign,
        newton_iterations: iterations,
        evaluations,
    }))
}

/// The distance from the sample at `sigma` to its nearest neighbour among
/// `samples` (σ increasing).
fn nearest_spacing(samples: &[Sample], sigma: f64) -> Result<f64, SolveError> {
    let k = samples
        .iter()
        .position(|s| s.sigma == sigma)
        .unwrap_or_else(|| {
            samples
                .partition_point(|s| s.sigma < sigma)
                .min(samples.len() - 1)
        });
    let mut best = f64::INFINITY;
    for j in [k.wrapping_sub(1), k + 1] {
        if let Some(other) = samples.get(j) {
            let d = combination_norm(&[
                (1.0, PointView::augmented(&samples[k].solution.function)),
                (-1.0, PointView::augmented(&other.solution.function)),
            ])?;
            best = best.min(d);
        }
    }
    Ok(best)
}

/// Steps from `from` to `target`: the step starts at half the distance and
/// halves after a failed `attempt`; it doubles after a success only until
/// the first failure, whose step size is then known to be too long. Returns
/// the result of the attempt at `target` itself, or None after `attempts`
/// tries.
fn approach<T>(
    from: f64,
    target: f64,
    attempts: usize,
    mut attempt: impl FnMut(f64) -> Option<T>,
) -> Option<T> {
    let mut at = from;
    let mut step = 0.5 * (target - from);
    let mut grow = true;
    for _ in 0..attempts {
        let next = if step.abs() >= (target - at).abs() {
            target
        } else {
            at + step
        };
        match attempt(next) {
            Some(result) if next == target => return Some(result),
            Some(_) => {
                at = next;
                if grow {
                    step *= 2.0;
                }
            }
            None => {
                step *= 0.5;
                grow = false;
            }
        }
    }
    None
}

/// Solves the problem at λ = `target` from `from` (a solution at nearby λ):
/// directly, else by [`approach`] in λ. A bracket can end short of λ_u
/// where the branch changes fast in y but slowly in λ, and one Newton solve
/// from there may not reach it.
fn march<P: BvpProblem + ?Sized>(
    problem: &P,
    solver: &mut Solver,
    from: Solution,
    target: f64,
    iterations: &mut usize,
) -> Option<Solution> {
    if let Ok(sol) = solver.solve(problem, target, InitialGuess::Solution(&from)) {
        *iterations += sol.stats.newton_iterations;
        return Some(sol);
    }
    let mut at = from;
    approach(at.lambda, target, APPROACH_ATTEMPTS, |lambda| {
        let sol = solver
            .solve(problem, lambda, InitialGuess::Solution(&at))
            .ok()?;
        *iterations += sol.stats.newton_iterations;
        at = sol;
        Some(())
    })?;
    Some(at)
}

/// Illinois regula falsi on g(σ) with g(a)·g(b) < 0.
fn illinois<P: BvpProblem + ?Sized>(
    ctx: &mut Ctx<'_, '_, '_, P>,
    target: Target,
    (mut a, mut ga): (f64, f64),
    (mut b, mut gb): (f64, f64),
    sigma_tol: f64,
    value_tol: f64,
) -> Result<(f64, Solution, f64, f64), SolveError> {
    let mut side = 0i8;
    let mut best: Option<(f64, Solution, f64, f64)> = None;
    for _ in 0..80 {
        let mut c = (a * gb - b * ga) / (gb - ga);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        let sol = ctx.solve(c)?;
        let (g, lambda) = ctx.value(target, &sol)?;
        let done = g.abs() <= value_tol || (b - a) <= sigma_tol;
        best = Some((c, sol, g, lambda));
        if done {
            break;
        }
        if g * gb > 0.0 {
            b = c;
            gb = g;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        } else {
            a = c;
            ga = g;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        }
    }
    best.ok_or(SolveError::InvalidOption {
        name: "event iterations",
        value: 0.0,
        reason: "no iteration ran",
    })
}

#[cfg(test)]
mod tests {
    use super::approach;

    /// An attempt converges only within 0.15 of the last converged point,
    /// like Newton within its basin: the approach halves down to that and
    /// then walks, doubling as far as it may.
    #[test]
    fn approach_walks_within_the_convergence_radius() {
        let mut last = 0.0;
        let mut tries = Vec::new();
        let reached = approach(0.0, 1.0, 16, |x: f64| {
            tries.push(x);
            if (x - last).abs() <= 0.15 {
                last = x;
                Some(x)
            } else {
                None
            }
        });
        assert_eq!(reached, Some(1.0), "tries {tries:?}");
        assert!(tries.windows(2).all(|w| w[1] > 0.0 && w[1] <= 1.0));
        let mut last = 0.0;
        let starved = approach(0.0, 1.0, 4, |x: f64| {
            ((x - last).abs() <= 0.15).then(|| {
                last = x;
                x
            })
        });
        assert_eq!(starved, None);
    }
}
