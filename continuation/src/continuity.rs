//! Continuity checks: a converged solve is accepted as the next point of a
//! branch only if it continues the path it was predicted from.
//!
//! Newton's method converges to whichever solution's basin the predictor
//! falls in. Where two branches lie close (the rolling robots' extremals
//! differ by a revolution of one mass round its rail), a long step can
//! converge on the neighbour and look like a perfectly good point. Three
//! measurements of each step guard against it, after COCO's maximum
//! tangent angle and residual of the predictor:
//!
//! - the distance ratio ‖x − x_pred‖ / ‖x_pred − x_from‖ in the (C.4) norm:
//!   on a smooth path it is about half the angle the path turns over the
//!   step, so a point far from its predictor did not come from it;
//! - the angle between the path's direction before the step (the tangent,
//!   or the previous secant) and after it (the new tangent, or secant): a
//!   smooth path turns little over a short step, and a small angle limit
//!   bounds the steplength by the path's curvature, which keeps predictors
//!   out of the basins of neighbouring branches (a jump to a branch at
//!   distance d needs a predictor error of d/2, that is κσ² > d);
//! - user guards on quantities that cannot jump along a branch (how often
//!   a mass goes round its rail), [`Guard`].
//!
//! A rejected solve shortens the step; below the step floor the run stops
//! with the reason.

use std::fmt;

use bvp_core::{Solution, SolveError};
use serde::{Deserialize, Serialize};

use crate::inner_product::{gram, PointView};

/// Thresholds of the continuity checks, with measured defaults.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ContinuityOptions {
    /// Whether converged solves are checked at all. Default true; false
    /// accepts any converged solve, as Algorithms 1 and 2 are written.
    pub enabled: bool,
    /// Largest accepted ‖x − x_pred‖ / ‖x_pred − x_from‖. Default 0.5.
    pub max_distance_ratio: f64,
    /// Largest accepted angle between the path's directions before and
    /// after a step, in degrees. Default 20.
    pub max_angle_degrees: f64,
    /// A sweep ends at a turning point in σ of (D.14) when the cosine
    /// between its path and the tangent it sweeps along, dσ/ds, falls below
    /// this: beyond that point the path turns back in σ. Default 0.2.
    pub fold_cosine: f64,
}

impl Default for ContinuityOptions {
    fn default() -> Self {
        Self {
            enabled: true,
            max_distance_ratio: 0.5,
            max_angle_degrees: 20.0,
            fold_cosine: 0.2,
        }
    }
}

impl ContinuityOptions {
    /// Options that accept every converged solve.
    pub fn off() -> Self {
        Self {
            enabled: false,
            ..Self::default()
        }
    }
}

/// The geometry of one step: how far the converged point lies from its
/// predictor, and how much the path turned.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepGeometry {
    /// ‖x − x_pred‖ / ‖x_pred − x_from‖.
    pub distance_ratio: f64,
    /// Angle between the path's direction before and after the step,
    /// degrees; 0 when the step is too short for its direction to stand out
    /// of the solves' tolerances.
    pub angle_degrees: f64,
}

/// Why a converged solve was not accepted as the next point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Rejection {
    /// The point lies too far from its predictor.
    Distance {
        /// ‖x − x_pred‖ / ‖x_pred − x_from‖.
        ratio: f64,
        /// The limit.
        max: f64,
    },
    /// The path turned too much over the step.
    Angle {
        /// The angle, degrees.
        degrees: f64,
        /// The limit.
        max: f64,
    },
    /// A guarded quantity jumped.
    Guard {
        /// The guard's name.
        name: String,
        /// |change| over the step.
        change: f64,
        /// The limit.
        max: f64,
    },
}

impl fmt::Display for Rejection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Rejection::Distance { ratio, max } => write!(
                f,
                "the point lies {ratio:.3} steplengths from its predictor (limit {max})"
            ),
            Rejection::Angle { degrees, max } => {
                write!(
                    f,
                    "the path turned {degrees:.2}° over the step (limit {max}°)"
                )
            }
            Rejection::Guard { name, change, max } => {
                write!(f, "guard {name} changed by {change:.4e} (limit {max:.4e})")
            }
        }
    }
}

/// The path's direction at the end of a step, against which the
/// direction it was predicted along is measured.
#[derive(Clone, Copy, Debug)]
pub(crate) enum After<'a> {
    /// The path's tangent at the new point, `scale` times `direction`
    /// (any length; the scale's sign orients it along the step).
    Tangent {
        /// Multiplies `direction`.
        scale: f64,
        /// The tangent's direction.
        direction: PointView<'a>,
    },
    /// Only the chord from the point the step started at to the new one is
    /// known; the step was predicted along the secant of a previous chord
    /// of length `previous` (0 when it was predicted along the tangent).
    Chord {
        /// Length of the previous chord.
        previous: f64,
    },
}

impl StepGeometry {
    /// Measures the step from `from` to `point` whose predictor is the
    /// combination `predictor` (which includes `from` with its coefficient).
    /// The direction before the step is x_pred − x_from, the path's tangent
    /// at `from` when the predictor follows it.
    ///
    /// The angle is the path's turn over the step. With the tangents at
    /// both ends it is the angle from the first tangent to the chord plus
    /// the angle from the chord to the second: on a smooth arc both are
    /// half the turn, while a point on a neighbouring branch that happens
    /// to lie where the predictor pointed has a tangent of its own, at a
    /// large angle to the chord that reached it. Without the second tangent
    /// it is estimated from chords: on a path of curvature κ, the secant of
    /// a chord of length a and the next chord, of length b, meet at
    /// θ = κ(a + b)/2, while the tangent turns by κb over the second, so
    /// the turn is 2θ b/(a + b) (2θ after a tangent predictor, a = 0).
    ///
    /// `noise` is the distance below which two solves cannot be told apart
    /// (their tolerances): it is taken off the predictor's miss, and a chord
    /// shorter than ten times it has no direction of its own.
    pub(crate) fn measure(
        from: PointView<'_>,
        predictor: &[(f64, PointView<'_>)],
        point: PointView<'_>,
        after: After<'_>,
        noise: f64,
    ) -> Result<Self, SolveError> {
        let mut miss: Vec<(f64, PointView<'_>)> = vec![(1.0, point)];
        miss.extend(predictor.iter().map(|(c, v)| (-c, *v)));
        let mut before: Vec<(f64, PointView<'_>)> = predictor.to_vec();
        before.push((-1.0, from));
        let chord = [(1.0, point), (-1.0, from)];
        let direction: Vec<(f64, PointView<'_>)> = match after {
            After::Tangent { scale, direction } => vec![(scale, direction)],
            After::Chord { .. } => Vec::new(),
        };
        // One pass over the functions for every norm and angle of the step.
        let g = gram([&miss[..], &before[..], &chord[..], &direction[..]])?;
        let (miss_norm, before_norm, chord_norm) = (
            g[0][0].max(0.0).sqrt(),
            g[1][1].max(0.0).sqrt(),
            g[2][2].max(0.0).sqrt(),
        );
        let turn = |i: usize, j: usize| angle_of(g[i][i], g[j][j], g[i][j]);
        let resolved = chord_norm > 10.0 * noise && before_norm > 10.0 * noise;
        let angle_degrees = match after {
            After::Tangent { .. } if resolved => turn(1, 2) + turn(2, 3),
            After::Tangent { .. } => turn(1, 3),
            After::Chord { previous } if resolved => {
                2.0 * turn(1, 2) * chord_norm / (previous + chord_norm)
            }
            After::Chord { .. } => 0.0,
        };
        Ok(Self {
            distance_ratio: (miss_norm - noise).max(0.0) / before_norm,
            angle_degrees,
        })
    }

    /// Whether the step passes the checks of `options` (always, when they
    /// are disabled). A non-finite measurement fails.
    pub fn verdict(&self, options: &ContinuityOptions) -> Result<(), Rejection> {
        if !options.enabled {
            return Ok(());
        }
        let (ratio, max) = (self.distance_ratio, options.max_distance_ratio);
        if ratio.is_nan() || ratio > max {
            return Err(Rejection::Distance { ratio, max });
        }
        let (degrees, max) = (self.angle_degrees, options.max_angle_degrees);
        if degrees.is_nan() || degrees > max {
            return Err(Rejection::Angle { degrees, max });
        }
        Ok(())
    }
}

/// The angle between two directions, degrees.
pub(crate) fn angle(
    a: &[(f64, PointView<'_>)],
    b: &[(f64, PointView<'_>)],
) -> Result<f64, SolveError> {
    let g = gram([a, b])?;
    Ok(angle_of(g[0][0], g[1][1], g[0][1]))
}

/// The angle between a and b from ⟨a, a⟩, ⟨b, b⟩ and ⟨a, b⟩, degrees:
/// atan2(|a ∧ b|, a·b). Its absolute accuracy is about 1e-8 rad (the
/// rounding of ⟨a, a⟩⟨b, b⟩ − ⟨a, b⟩²), far below any angle limit.
fn angle_of(aa: f64, bb: f64, ab: f64) -> f64 {
    let wedge = (aa * bb - ab * ab).max(0.0).sqrt();
    wedge.atan2(ab).to_degrees()
}

pub(crate) type GuardFn<'a> = Box<dyn Fn(&Solution) -> f64 + 'a>;

/// A quantity that cannot jump along a branch, such as the final angle of
/// a mass on its rail, which a branch of neighbouring extremals offsets by
/// a whole revolution: a step over which it changes by more than
/// `max_change` is rejected.
pub struct Guard<'a> {
    /// Name in diagnostics.
    pub name: String,
    /// The quantity, of a solution of the user's problem.
    pub quantity: GuardFn<'a>,
    /// Largest change over one step (or sweep sub-step).
    pub max_change: f64,
}

impl Guard<'_> {
    /// Whether the change from `before` to `after` is within the limit.
    pub(crate) fn check(&self, before: &Solution, after: &Solution) -> Result<(), Rejection> {
        let change = ((self.quantity)(after) - (self.quantity)(before)).abs();
        if change <= self.max_change {
            Ok(())
        } else {
            Err(Rejection::Guard {
                name: self.name.clone(),
                change,
                max: self.max_change,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bvp_core::{Dims, PiecewisePolynomial};
    use proptest::prelude::*;

    /// The angle from the Gram entries of |a| = 1, |b| = 2 at angles from
    /// 1e-6 rad to π, to the accuracy its formula claims (1e-8 rad).
    #[test]
    fn angle_of_gram_entries() {
        for theta in [1e-6, 1e-3, 0.3, 1.0, 2.0, std::f64::consts::PI] {
            let got = angle_of(1.0, 4.0, 2.0 * f64::cos(theta)).to_radians();
            assert!((got - theta).abs() < 1e-8, "{theta}: {got}");
        }
    }

    /// The point x ∈ R² as a constant function of two components on [0, 1]
    /// (so that the (C.4) norm is the Euclidean one), λ = 0.
    fn point(x: [f64; 2]) -> PiecewisePolynomial {
        PiecewisePolynomial {
            dims: Dims { n: 2, n_params: 0 },
            y: [x, x, x].concat(),
            yp: vec![0.0; 6],
            mesh: vec![0.0, 0.5, 1.0],
            ypp: vec![],
            params: vec![],
        }
    }

    fn view(s: &PiecewisePolynomial) -> PointView<'_> {
        PointView::new(s, 0.0)
    }

    /// A tangent step of length σ from a point of a circle of radius r,
    /// corrected onto the circle orthogonally to the tangent (Algorithm 1's
    /// corrector): the geometry in closed form.
    fn circle_step(r: f64, sigma: f64) -> StepGeometry {
        let from = point([r, 0.0]);
        let t = point([0.0, 1.0]);
        // The corrector keeps y = σ and lands on x = √(r² − σ²).
        let on = point([(r * r - sigma * sigma).sqrt(), sigma]);
        let after = point([-sigma / r, (r * r - sigma * sigma).sqrt() / r]);
        let predictor = [(1.0, view(&from)), (sigma, view(&t))];
        match StepGeometry::measure(
            view(&from),
            &predictor,
            view(&on),
            After::Tangent {
                scale: 1.0,
                direction: view(&after),
            },
            0.0,
        ) {
            Ok(g) => g,
            Err(e) => panic!("{e}"),
        }
    }

    proptest! {
        /// On a circle the distance ratio is (r − √(r² − σ²))/σ and the
        /// angle between the tangents is asin(σ/r), whatever the radius.
        #[test]
        fn circle_geometry_is_exact(r in 0.1f64..100.0, f in 0.01f64..0.95) {
            let sigma = f * r;
            let g = circle_step(r, sigma);
            let ratio = (r - (r * r - sigma * sigma).sqrt()) / sigma;
            let angle = (sigma / r).asin().to_degrees();
            prop_assert!((g.distance_ratio - ratio).abs() < 1e-9, "{g:?} vs {ratio}");
            prop_assert!((g.angle_degrees - angle).abs() < 1e-7, "{g:?} vs {angle}");
        }

        /// A step on a circle passes exactly when its tangents turn by no
        /// more than the limit (the distance ratio, below tan(φ/2) < 0.5,
        /// never decides for limits below 53°).
        #[test]
        fn smooth_steps_pass_up_to_the_angle_limit(
            r in 0.1f64..100.0,
            phi in 0.5f64..50.0,
            limit in 1.0f64..50.0,
        ) {
            let g = circle_step(r, r * phi.to_radians().sin());
            let options = ContinuityOptions { max_angle_degrees: limit, ..ContinuityOptions::default() };
            prop_assume!((phi - limit).abs() > 1e-6);
            prop_assert_eq!(g.verdict(&options).is_ok(), phi < limit);
        }

        /// A step that lands on a parallel copy of a straight path, offset
        /// by d = kσ across it, with the same tangent there: the chord
        /// leaves the tangent at atan k and meets the new one at atan k
        /// again, so the path would have turned by 2 atan k, and the step
        /// is rejected once that or k itself exceeds its limit.
        #[test]
        fn jumps_to_a_parallel_branch_are_rejected(sigma in 0.01f64..10.0, k in 0.0f64..3.0) {
            let d = k * sigma;
            let from = point([0.0, 0.0]);
            let t = point([1.0, 0.0]);
            let landed = point([sigma, d]);
            let predictor = [(1.0, view(&from)), (sigma, view(&t))];
            let g = match StepGeometry::measure(view(&from), &predictor, view(&landed), After::Tangent { scale: 1.0, direction: view(&t) }, 0.0) {
                Ok(g) => g,
                Err(e) => panic!("{e}"),
            };
            let turn = 2.0 * k.atan().to_degrees();
            prop_assert!((g.distance_ratio - k).abs() < 1e-9);
            prop_assert!((g.angle_degrees - turn).abs() < 1e-7, "{g:?} vs {turn}");
            let options = ContinuityOptions::default();
            let limit = k > options.max_distance_ratio || turn > options.max_angle_degrees;
            prop_assume!((turn - options.max_angle_degrees).abs() > 1e-6);
            prop_assert_eq!(g.verdict(&options).is_err(), limit);
            prop_assert!(g.verdict(&ContinuityOptions::off()).is_ok());
        }

        /// Scaling the whole picture changes neither measurement.
        #[test]
        fn geometry_is_scale_invariant(scale in 1e-3f64..1e3, a in -3.0f64..3.0, b in -3.0f64..3.0) {
            let measure = |c: f64| {
                let from = point([0.0, 0.0]);
                let dir = point([c, 0.0]);
                let landed = point([c * (1.0 + 0.1 * a), c * 0.2 * b]);
                let predictor = [(1.0, view(&from)), (1.0, view(&dir))];
                match StepGeometry::measure(view(&from), &predictor, view(&landed), After::Chord { previous: 0.0 }, 0.0) {
                    Ok(g) => g,
                    Err(e) => panic!("{e}"),
                }
            };
            let (g1, g2) = (measure(1.0), measure(scale));
            prop_assert!((g1.distance_ratio - g2.distance_ratio).abs() < 1e-9 * g1.distance_ratio.max(1.0));
            prop_assert!((g1.angle_degrees - g2.angle_degrees).abs() < 1e-6);
        }
    }

    #[test]
    fn non_finite_geometry_is_rejected() {
        let g = StepGeometry {
            distance_ratio: f64::NAN,
            angle_degrees: 1.0,
        };
        assert!(g.verdict(&ContinuityOptions::default()).is_err());
    }
}
