//! Algorithm 2, PAC_s3_BVP (D.5): unit tangent (D.2) from (0, 1), direction
//! (D.10)-(D.11), and a monotone sweep of σ in (D.14) up to σ_max(j).

use bvp_core::{BvpProblem, Solution, SolveError};
use serde::{Deserialize, Serialize};

use crate::augment::strip;
use crate::branch::{Branch, PointKind, StepDiagnostics};
use crate::checkpoint::State;
use crate::driver::{outside, positive, Continuation, Direction, Run};
use crate::error::ContinuationError;
use crate::inner_product::{combination_dot, PointView, Tangent};
use crate::sweep::{sweep, SubSolverOptions};
use crate::tangent::unit_tangent;

/// Options of Algorithm 2.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SweepPacOptions {
    /// σ_max(j), the largest steplength of step j; its length is J, the
    /// number of points after the first (e.g. the paper's [40, 40, 40, 5,
    /// 1, 1]).
    pub sigma_max: Vec<f64>,
    /// Direction d of the first step. Default [`Direction::Forward`] (d = 1).
    pub direction: Direction,
    /// The monotone-σ sub-solver. Default [`SubSolverOptions::default`].
    pub sub: SubSolverOptions,
    /// Stop once λ leaves [lo, hi] (the point outside is kept). Default None.
    pub lambda_bounds: Option<[f64; 2]>,
}

impl SweepPacOptions {
    /// The given σ_max schedule with the other defaults.
    pub fn new(sigma_max: Vec<f64>) -> Self {
        Self {
            sigma_max,
            direction: Direction::Forward,
            sub: SubSolverOptions::default(),
            lambda_bounds: None,
        }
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

impl<P: BvpProblem + ?Sized> Continuation<'_, P> {
    /// Algorithm 2 from the solution `start` (at λ₁ = `start.lambda`).
    pub fn sweep_pac(
        &self,
        start: &Solution,
        options: &SweepPacOptions,
    ) -> Result<Branch, ContinuationError> {
        for s in &options.sigma_max {
            positive("sigma_max", *s)?;
        }
        let sub = &options.sub;
        positive("sub.initial_fraction", sub.initial_fraction)?;
        positive("sub.min_fraction", sub.min_fraction)?;
        if sub.grow.is_nan() || sub.grow < 1.0 {
            return Err(ContinuationError::InvalidOption {
                name: "sub.grow",
                value: sub.grow,
                reason: "must be at least 1",
            });
        }
        if sub.shrink.is_nan() || sub.shrink <= 0.0 || sub.shrink >= 1.0 {
            return Err(ContinuationError::InvalidOption {
                name: "sub.shrink",
                value: sub.shrink,
                reason: "must lie in (0, 1)",
            });
        }
        let mut run = self.start_run(None);
        let start = self.checked_start(start, &mut run)?;
        // Line 4 for j = 1, then lines 5-9: κ = d, flipped for d = ±2 when
        // τ₁ < 0.
        let mut t = unit_tangent(self.problem, &start, None, &mut run.solver)
            .map_err(|e| solver_err(1, "tangent (D.2) at the first point", &run, e))?;
        t.scale(options.direction.sign(t.tau));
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
        let steps = options.sigma_max.len();
        run.progress.point(
            "sweep",
            0,
            steps,
            first.lambda,
            0.0,
            0,
            first.mesh_intervals,
        );
        run.branch.points.push(first);
        let substep = sub.initial_fraction * options.sigma_max.first().copied().unwrap_or(1.0);
        self.save(
            &run,
            State::Sweep {
                options: options.clone(),
                substep,
                tangent: t.clone(),
            },
        )?;
        self.sweep_loop(run, options, substep, t)
    }

    pub(crate) fn sweep_loop(
        &self,
        mut run: Run,
        options: &SweepPacOptions,
        mut substep: f64,
        mut t: Tangent,
    ) -> Result<Branch, ContinuationError> {
        let steps = options.sigma_max.len();
        let d = self.problem.dims();
        while run.branch.points.len() <= steps {
            let j = run.branch.points.len();
            if let Some(last) = run.branch.points.last() {
                if outside(options.lambda_bounds, last.lambda) && j > 1 {
                    break;
                }
            }
            let base = match run.branch.points.last() {
                Some(p) => p.solution.clone(),
                None => break,
            };
            let sigma_max = options.sigma_max[j - 1];
            // Line 14: sweep σ from 0 in (D.14).
            let res = sweep(
                self.problem,
                &base,
                &t,
                sigma_max,
                substep,
                &options.sub,
                &self.rules(),
                &mut run.solver,
            );
            let last = match res.samples.last() {
                Some(s) if res.samples.len() >= 2 => s,
                _ => {
                    return Err(ContinuationError::SweepStuck {
                        step: j,
                        reason: res
                            .diagnostics
                            .last_failure
                            .unwrap_or_else(|| "no sub-step converged".into()),
                        branch: Box::new(run.branch),
                    })
                }
            };
            substep = res.last_step;
            let (point, lambda) = strip(&last.solution, d, None);
            // Line 4 for the next step, and lines 11-13: orient by (D.11).
            // Where the sweep halted at a turning point in σ, ⟨t_j, t_{j+1}⟩
            // is small and its sign is checked against the direction the
            // path was moving in, the last chord of the sweep.
            let mut next = unit_tangent(self.problem, &point, Some(&t), &mut run.solver)
                .map_err(|e| solver_err(j + 1, "tangent (D.2)", &run, e))?;
            let kappa = t
                .dot(&next)
                .map_err(|e| solver_err(j + 1, "tangent direction (D.11)", &run, e))?;
            let k = res.samples.len();
            let chord = [
                (
                    1.0,
                    PointView::augmented(&res.samples[k - 1].solution.function),
                ),
                (
                    -1.0,
                    PointView::augmented(&res.samples[k - 2].solution.function),
                ),
            ];
            let along = combination_dot(&chord, &[(1.0, PointView::tangent(&next))])
                .map_err(|e| solver_err(j + 1, "tangent direction (D.11)", &run, e))?;
            if (kappa < 0.0) != (along < 0.0) {
                run.progress.note(
                    "sweep",
                    &format!(
                        "step {j}: (D.11) κ = {kappa:.3e} and the sweep's last chord disagree on the tangent's orientation; the chord's is taken"
                    ),
                );
            }
            if along < 0.0 {
                next.scale(-1.0);
            }
            let tangent_angle = kappa.abs().min(1.0).acos().to_degrees();
            self.segment_events(&mut run, j - 1, &base, &t, &res.samples, next.tau, "sweep");
            let mut point = point;
            point.lambda = lambda;
            let sd = &res.diagnostics;
            let diagnostics = StepDiagnostics {
                distance_ratio: Some(sd.max_distance_ratio),
                angle_degrees: Some(sd.max_angle_degrees),
                tangent_angle_degrees: Some(tangent_angle),
                rejected: sd.rejected,
                last_failure: sd.last_failure.clone(),
                determinant_sign: next.determinant_sign,
                sweep_stop: Some(res.stop),
                sweep_end_cosine: sd.end_cosine,
                verified: sd.verified,
                determinant_changes: sd.determinant_changes.clone(),
            };
            let bp = self.make_point(
                &run,
                PointKind::Regular,
                j,
                point,
                last.sigma,
                next.tau,
                res.newton_iterations,
                res.substeps,
                diagnostics,
            );
            run.progress.point(
                "sweep",
                j,
                steps,
                bp.lambda,
                bp.sigma,
                bp.newton_iterations,
                bp.mesh_intervals,
            );
            run.branch.points.push(bp);
            t = next;
            self.save(
                &run,
                State::Sweep {
                    options: options.clone(),
                    substep,
                    tangent: t.clone(),
                },
            )?;
        }
        Ok(run.branch)
    }
}
