//! Algorithm 1, PAC_BVP (C.10): pseudo-arclength tangent (C.12),
//! normalization (C.20)-(C.21), tangent predictor (C.22), Newton corrector
//! (C.24) with the convergence test (C.25), steplength control
//! (C.26)-(C.27), optional polish (C.35).

use bvp_core::{BvpProblem, InitialGuess, Solution, SolveError, Solver};
use serde::{Deserialize, Serialize};

use crate::augment::{lift, strip};
use crate::branch::{Branch, PointKind, StepDiagnostics};
use crate::checkpoint::State;
use crate::continuity::{After, StepGeometry};
use crate::corrector::newton_correction;
use crate::driver::{outside, positive, Continuation, Direction, Run};
use crate::error::ContinuationError;
use crate::inner_product::{point_norm, PointView, Tangent};
use crate::predictor::Combination;
use crate::step_control::StepControl;
use crate::sweep::{with_mesh_cap, Sample, SweepProblem};
use crate::tangent::pseudo_arclength_tangent;

/// Options of Algorithm 1, with the paper's values as defaults.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct PacOptions {
    /// J, the number of points after the first. Default 50.
    pub steps: usize,
    /// σ_init, the first tangent steplength. Default 0.1.
    pub sigma_init: f64,
    /// σ_min; below it the run fails (line 34). Default 1e-4 (C.7).
    pub sigma_min: f64,
    /// σ_max. Default 0.5 (C.7).
    pub sigma_max: f64,
    /// σ_r, steplength reduction (C.26). Default 1/4.
    pub sigma_r: f64,
    /// σ_i, steplength increase (C.27). Default 2.
    pub sigma_i: f64,
    /// K, the most Newton corrections (C.24) per predictor. Default 5.
    pub max_corrections: usize,
    /// k_fast: convergence in at most this many corrections increases σ.
    /// Default 3.
    pub k_fast: usize,
    /// γ of the convergence test (C.25). Default 1e-3.
    pub gamma: f64,
    /// d, the direction of the first tangent (lines 8-10); ±2 choose the
    /// sign of τ₁ as in Algorithm 2. Default [`Direction::Forward`].
    pub direction: Direction,
    /// Polish the converged corrector by solving (C.35) (lines 20-21).
    /// Default true: the stored point is then a collocation solution with
    /// its own error estimate and adapted mesh; without polishing it is the
    /// Newton iterate y_{k+1}^c on the finest mesh of its terms with a cubic
    /// Hermite interpolant.
    pub polish: bool,
    /// Stop once λ leaves [lo, hi] (the point outside is kept). Default None.
    pub lambda_bounds: Option<[f64; 2]>,
}

impl Default for PacOptions {
    fn default() -> Self {
        Self {
            steps: 50,
            sigma_init: 0.1,
            sigma_min: 1e-4,
            sigma_max: 0.5,
            sigma_r: 0.25,
            sigma_i: 2.0,
            max_corrections: 5,
            k_fast: 3,
            gamma: 1e-3,
            direction: Direction::Forward,
            polish: true,
            lambda_bounds: None,
        }
    }
}

impl PacOptions {
    fn validate(&self) -> Result<(), ContinuationError> {
        positive("sigma_min", self.sigma_min)?;
        positive("sigma_max", self.sigma_max)?;
        positive("sigma_init", self.sigma_init)?;
        positive("gamma", self.gamma)?;
        let bad = |name, value: f64, reason| {
            Err(ContinuationError::InvalidOption {
                name,
                value,
                reason,
            })
        };
        if self.sigma_init < self.sigma_min || self.sigma_init > self.sigma_max {
            return bad(
                "sigma_init",
                self.sigma_init,
                "must lie in [sigma_min, sigma_max]",
            );
        }
        if self.sigma_r.is_nan() || self.sigma_r <= 0.0 || self.sigma_r >= 1.0 {
            return bad("sigma_r", self.sigma_r, "must lie in (0, 1)");
        }
        if self.sigma_i.is_nan() || self.sigma_i < 1.0 {
            return bad("sigma_i", self.sigma_i, "must be at least 1");
        }
        if self.max_corrections == 0 || self.k_fast == 0 || self.k_fast > self.max_corrections {
            return bad(
                "k_fast",
                self.k_fast as f64,
                "need 1 ≤ k_fast ≤ max_corrections (K)",
            );
        }
        Ok(())
    }
}

fn solver_err(step: usize, stage: &'static str, run: &Run, e: SolveError) -> ContinuationError {
    ContinuationError::Solver {
        step,
        stage,
        source: e,
        branch: Box::new(run.branch.clone()),
    }
}

/// Tangent (C.12) from `prev`, normalized by (C.20)-(C.21) with the sign
/// `sign`.
fn normalized_tangent<P: BvpProblem + ?Sized>(
    problem: &P,
    point: &Solution,
    prev: &Tangent,
    sign: impl Fn(f64) -> f64,
    run: &mut Run,
) -> Result<Tangent, SolveError> {
    let mut t = pseudo_arclength_tangent(problem, point, prev, &mut run.solver)?;
    let kappa = t.norm()? * sign(t.tau);
    t.scale(1.0 / kappa);
    Ok(t)
}

impl<P: BvpProblem + ?Sized> Continuation<'_, P> {
    /// Algorithm 1 from the solution `start` (at λ₁ = `start.lambda`).
    pub fn pac(&self, start: &Solution, options: &PacOptions) -> Result<Branch, ContinuationError> {
        options.validate()?;
        let mut run = self.start_run(None);
        let start = self.checked_start(start, &mut run)?;
        // Line 4: (v₀, τ₀) = (0, 1) forces τ₁ = 1 before normalization.
        let t0 = Tangent::initial(&start);
        let dir = options.direction;
        let t = normalized_tangent(self.problem, &start, &t0, |tau| dir.sign(tau), &mut run)
            .map_err(|e| solver_err(1, "tangent (C.12) at the first point", &run, e))?;
        let diagnostics = StepDiagnostics {
            determinant_sign: t.determinant_sign,
            ..StepDiagnostics::default()
        };
        let first = self.make_point(
            &run,
            PointKind::Regular,
            0,
            start,
            0.0,
            t.tau,
            0,
            0,
            diagnostics,
        );
        run.progress.point(
            "pac",
            0,
            options.steps,
            first.lambda,
            0.0,
            0,
            first.mesh_intervals,
        );
        run.branch.points.push(first);
        self.save(
            &run,
            State::Pac {
                options: options.clone(),
                sigma: options.sigma_init,
                tangent: t.clone(),
            },
        )?;
        self.pac_loop(run, options, options.sigma_init, t)
    }

    pub(crate) fn pac_loop(
        &self,
        mut run: Run,
        options: &PacOptions,
        sigma: f64,
        mut t: Tangent,
    ) -> Result<Branch, ContinuationError> {
        let mut ctl = StepControl {
            step: sigma,
            min: options.sigma_min,
            max: options.sigma_max,
            reduce: options.sigma_r,
            increase: options.sigma_i,
        };
        while run.branch.points.len() <= options.steps {
            let j = run.branch.points.len();
            if j > 1 {
                if let Some(last) = run.branch.points.last() {
                    if outside(options.lambda_bounds, last.lambda) {
                        break;
                    }
                }
            }
            let base = match run.branch.points.last() {
                Some(p) => p.solution.clone(),
                None => break,
            };
            let mut step = StepWork::default();
            let accepted = loop {
                match self.attempt(&base, &t, ctl.step, options, &mut run, &mut step) {
                    Some(a) => break a,
                    None => {
                        let budget = step.solves >= self.budget.max_solves;
                        if budget || !ctl.reduce() {
                            let mut last_failure = step.last_failure.unwrap_or_default();
                            if budget {
                                last_failure = format!(
                                    "the step's budget of {} solves is spent; {last_failure}",
                                    self.budget.max_solves
                                );
                            }
                            return Err(ContinuationError::StepTooSmall {
                                step: j,
                                sigma: ctl.step,
                                sigma_min: options.sigma_min,
                                last_failure,
                                branch: Box::new(run.branch),
                            });
                        }
                    }
                }
            };
            if accepted.corrections <= options.k_fast {
                ctl.increase();
            }
            let base_sample = Sample {
                sigma: 0.0,
                solution: lift(&base, base.lambda),
            };
            let samples = vec![base_sample, accepted.sample];
            self.segment_events(
                &mut run,
                j - 1,
                &base,
                &t,
                &samples,
                accepted.next.tau,
                "pac",
            );
            let diagnostics = StepDiagnostics {
                distance_ratio: Some(accepted.geometry.distance_ratio),
                angle_degrees: Some(accepted.geometry.angle_degrees),
                tangent_angle_degrees: Some(accepted.geometry.angle_degrees),
                rejected: step.rejected,
                last_failure: step.last_failure,
                determinant_sign: accepted.next.determinant_sign,
                ..StepDiagnostics::default()
            };
            let bp = self.make_point(
                &run,
                PointKind::Regular,
                j,
                accepted.point,
                accepted.sigma,
                accepted.next.tau,
                step.iterations,
                accepted.corrections,
                diagnostics,
            );
            run.progress.point(
                "pac",
                j,
                options.steps,
                bp.lambda,
                bp.sigma,
                bp.newton_iterations,
                bp.mesh_intervals,
            );
            run.branch.points.push(bp);
            t = accepted.next;
            self.save(
                &run,
                State::Pac {
                    options: options.clone(),
                    sigma: ctl.step,
                    tangent: t.clone(),
                },
            )?;
        }
        Ok(run.branch)
    }

    /// One try of lines 14-31 at steplength σ: the tangent predictor
    /// (C.22), at most K Newton corrections (C.24) with the test (C.25),
    /// the polish (C.35), the tangent (C.12) at the new point, and the
    /// continuity checks of the step. Every solve is held to the work
    /// budget's mesh cap and counted in `work`; a failure or rejection is
    /// recorded there and gives None.
    fn attempt(
        &self,
        base: &Solution,
        t: &Tangent,
        sigma: f64,
        options: &PacOptions,
        run: &mut Run,
        work: &mut StepWork,
    ) -> Option<Accepted> {
        let rules = self.rules();
        let cap = rules.mesh_cap(base.n_intervals(), run.solver.options().max_intervals);
        // Line 14, the tangent predictor (C.22).
        let mut iterate = Combination::predictor(base, base.lambda, t, sigma);
        let norm1 = match iterate.norm() {
            Ok(v) => v,
            Err(e) => return work.failed(e),
        };
        let mut converged = None;
        for k in 1..=options.max_corrections {
            work.solves += 1;
            let correction = with_mesh_cap(&mut run.solver, cap, |solver| {
                newton_correction(self.problem, &iterate, t, solver)
            });
            match correction {
                Ok((dy, dl)) => {
                    work.iterations += dy.stats.newton_iterations;
                    let dn = match point_norm(&dy.function, dl) {
                        Ok(v) => v,
                        Err(e) => return work.failed(e),
                    };
                    iterate.push(1.0, dy.function, dl);
                    // (C.25).
                    if dn / norm1 < options.gamma {
                        converged = Some(k);
                        break;
                    }
                }
                Err(e) => return work.failed(e),
            }
        }
        let Some(corrections) = converged else {
            return work.failed(format!(
                "the corrector (C.24) did not meet (C.25) in K = {} corrections",
                options.max_corrections
            ));
        };
        let (point, sample) = if options.polish {
            work.solves += 1;
            let polished = with_mesh_cap(&mut run.solver, cap, |solver| {
                self.polish(base, t, &iterate, sigma, solver)
            });
            match polished {
                Ok((p, s)) => {
                    work.iterations += s.solution.stats.newton_iterations;
                    (p, s)
                }
                Err(e) => return work.failed(e),
            }
        } else {
            let mut p = iterate.materialize(iterate.finest_mesh());
            p.lambda = iterate.lambda;
            let s = Sample {
                sigma,
                solution: lift(&p, p.lambda),
            };
            (p, s)
        };
        // Line 6 of the next step: its tangent from t_j; (C.11) makes
        // ⟨t_j, t_{j+1}⟩ > 0, so no sign choice is needed.
        work.solves += 1;
        let next = match normalized_tangent(self.problem, &point, t, |_| 1.0, run) {
            Ok(next) => next,
            Err(e) => return work.failed(e),
        };
        let predictor = [
            (1.0, PointView::new(&base.function, base.lambda)),
            (sigma, PointView::tangent(t)),
        ];
        let noise = match rules.noise(&run.solver, &sample.solution) {
            Ok(v) => v,
            Err(e) => return work.failed(e),
        };
        let geometry = match StepGeometry::measure(
            PointView::new(&base.function, base.lambda),
            &predictor,
            PointView::new(&point.function, point.lambda),
            After::Tangent {
                scale: 1.0,
                direction: PointView::tangent(&next),
            },
            noise,
        ) {
            Ok(g) => g,
            Err(e) => return work.failed(e),
        };
        if let Err(r) = geometry
            .verdict(rules.continuity)
            .and_then(|()| rules.guards_pass(base, &point))
        {
            work.rejected += 1;
            return work.failed(format!("σ = {sigma:.4e}: {r}"));
        }
        Some(Accepted {
            point,
            sample,
            next,
            sigma,
            corrections,
            geometry,
        })
    }

    /// Polish (C.35): the sweep problem at the predictor's σ, from the
    /// converged corrector.
    fn polish(
        &self,
        base: &Solution,
        t: &Tangent,
        iterate: &Combination,
        sigma: f64,
        solver: &mut Solver,
    ) -> Result<(Solution, Sample), SolveError> {
        let d = self.problem.dims();
        let sp = SweepProblem::new(self.problem, base, t);
        let n = d.n;
        let guess = |s: f64, out: &mut [f64]| {
            iterate.eval_into(s, &mut out[..n]);
            out[n] = 0.0;
        };
        let mut params = iterate.params();
        params.push(iterate.lambda);
        let aug = solver.solve(
            &sp,
            sigma,
            InitialGuess::Function {
                mesh: iterate.finest_mesh().to_vec(),
                y: &guess,
                params,
            },
        )?;
        let (p, _) = strip(&aug, d, None);
        Ok((
            p,
            Sample {
                sigma,
                solution: aug,
            },
        ))
    }
}

/// What one step of Algorithm 1 has spent over its tries.
#[derive(Default)]
struct StepWork {
    solves: usize,
    iterations: usize,
    rejected: usize,
    last_failure: Option<String>,
}

impl StepWork {
    /// Records why a try failed.
    fn failed<T>(&mut self, why: impl std::fmt::Display) -> Option<T> {
        self.last_failure = Some(why.to_string());
        None
    }
}

/// An accepted try.
struct Accepted {
    point: Solution,
    sample: Sample,
    next: Tangent,
    sigma: f64,
    corrections: usize,
    geometry: StepGeometry,
}
