//! The periodic-orbit boundary value problem of a vector field, in
//! AUTO-07p's formulation: time rescaled to s ∈ [0, 1], the period T an
//! unknown parameter, periodicity conditions, and the integral phase
//! condition against a reference orbit (the previous one on a branch).

use std::cell::RefCell;
use std::sync::{PoisonError, RwLock};

use bvp_core::ad::with_buffer;
use bvp_core::{AdFunctions, Dims, Evaluated, InitialGuess, PiecewisePolynomial, Scalar, Solution};

use crate::error::PeriodicError;
use crate::shooting::IntegratedOrbit;
use crate::vector_field::VectorField;

/// Weight of the phase accumulator relative to x (see [`PeriodicOrbit`]).
const PHASE_WEIGHT: f64 = 1e-9;

thread_local! {
    /// The reference orbit and its derivative at one point.
    static REFERENCE_AT: RefCell<Vec<f64>> = const { RefCell::new(Vec::new()) };
}

/// The periodic orbits of x' = f(x, λ) as a TPBVP in y = (x, z) on
/// [0, 1] with p = (T):
///
/// ```text
/// x' = T f(x, λ)
/// z' = κ (x(s) − x_ref(s)) · x_ref'(s)
/// x(0) − x(1) = 0,   z(0)/κ = 0,   z(1)/κ = 0
/// ```
///
/// z(1) = 0 is AUTO-07p's integral phase condition
/// ∫₀¹ (x − x_ref) · x_ref' ds = 0 (the orbit's phase is the one closest to
/// the reference's); z accumulates it, since the problem trait has no
/// integral conditions. z only fixes the phase, a gauge whose accuracy
/// nobody reads, so the error control leaves it out
/// ([`AdFunctions::error_controlled`]): the mesh is never refined for the
/// accumulator's integrand, whose reference is only a piecewise
/// polynomial. κ = 10⁻⁹ / ‖x_ref'‖ keeps the z of the points a branch
/// stores, measured against the reference of their own step, negligible
/// next to a step when the reference moves on. (Row and column scaling
/// leave the pivoted elimination's accuracy unchanged, and the boundary
/// rows divide z by κ, so the phase condition keeps its natural scale.)
///
/// Wrap it in [`bvp_core::AutoDiff`] for exact Jacobians. The reference is
/// behind a lock so that a continuation borrowing the problem can still
/// move it ([`PeriodicOrbit::set_reference`]).
#[derive(Debug)]
pub struct PeriodicOrbit<F> {
    field: F,
    reference: RwLock<Reference>,
}

/// The reference orbit x_ref (the x part of a function of n + 1
/// components) and the phase weight κ.
#[derive(Clone, Debug)]
struct Reference {
    function: PiecewisePolynomial,
    weight: f64,
}

impl Reference {
    /// The reference of a first solve from `guess`.
    fn of_guess(guess: &OrbitGuess, n: usize) -> Result<Self, PeriodicError> {
        Self::new(guess.function(n)?, n)
    }

    /// The reference `function` (its first `n` components are x) with κ
    /// from its derivative's L² norm.
    fn new(function: PiecewisePolynomial, n: usize) -> Result<Self, PeriodicError> {
        let (a, b) = function.interval();
        if (a, b) != (0.0, 1.0) {
            return Err(PeriodicError::InvalidOrbit(format!(
                "the orbit must be given on s ∈ [0, 1], not [{a}, {b}]"
            )));
        }
        let mut slope = vec![0.0; function.dims.n];
        let mut norm2 = 0.0;
        let points = bvp_core::quadrature::GAUSS6_NODES;
        let weights = bvp_core::quadrature::GAUSS6_WEIGHTS;
        for k in 0..function.n_intervals() {
            let (s0, s1) = (function.mesh[k], function.mesh[k + 1]);
            for (theta, w) in points.iter().zip(weights) {
                function.eval_derivative_into(s0 + theta * (s1 - s0), &mut slope);
                norm2 += w * (s1 - s0) * slope[..n].iter().map(|v| v * v).sum::<f64>();
            }
        }
        let norm = norm2.sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(PeriodicError::InvalidOrbit(format!(
                "the reference orbit's derivative has L² norm {norm}: it must be a non-constant, finite orbit"
            )));
        }
        Ok(Self {
            function,
            weight: PHASE_WEIGHT / norm,
        })
    }
}

/// A first guess of a periodic orbit: x at mesh points of s ∈ [0, 1]
/// (one period, the last point equal to the first) and the period.
#[derive(Clone, Debug, PartialEq)]
pub struct OrbitGuess {
    /// Mesh 0 = s₀ < … < s_N = 1.
    pub mesh: Vec<f64>,
    /// x at the mesh points, node-major (n per point).
    pub x: Vec<f64>,
    /// The period T.
    pub period: f64,
}

impl OrbitGuess {
    /// The guess as a function of n + 1 components (z = 0) with its
    /// derivative by periodic central differences, the phase reference of
    /// a first solve.
    fn function(&self, n: usize) -> Result<PiecewisePolynomial, PeriodicError> {
        let nodes = self.mesh.len();
        if nodes < 3 || self.x.len() != nodes * n {
            return Err(PeriodicError::InvalidOrbit(format!(
                "a guess needs at least 3 mesh points and n = {n} values at each: {nodes} points, {} values",
                self.x.len()
            )));
        }
        if !(self.period.is_finite() && self.period > 0.0) {
            return Err(PeriodicError::InvalidOrbit(format!(
                "the period must be finite and positive, not {}",
                self.period
            )));
        }
        let m = n + 1;
        let mut y = vec![0.0; nodes * m];
        let mut yp = vec![0.0; nodes * m];
        let last = nodes - 1;
        for k in 0..nodes {
            // Node N is node 0 again: both have the neighbours N − 1 and 1.
            let end = k == 0 || k == last;
            let (prev, next) = if end { (last - 1, 1) } else { (k - 1, k + 1) };
            let h_prev = self.mesh[if end { last } else { k }] - self.mesh[prev];
            let h_next = self.mesh[next] - self.mesh[if end { 0 } else { k }];
            for i in 0..n {
                y[k * m + i] = self.x[k * n + i];
                yp[k * m + i] = (self.x[next * n + i] - self.x[prev * n + i]) / (h_prev + h_next);
            }
        }
        let function = PiecewisePolynomial {
            dims: Dims { n: m, n_params: 1 },
            mesh: self.mesh.clone(),
            y,
            yp,
            ypp: Vec::new(),
            params: vec![self.period],
        };
        function
            .validate(function.dims)
            .map_err(|e| PeriodicError::InvalidOrbit(e.to_string()))?;
        Ok(function)
    }
}

impl From<IntegratedOrbit> for OrbitGuess {
    /// The sampled period of an integrated orbit.
    fn from(orbit: IntegratedOrbit) -> Self {
        Self {
            mesh: orbit.times,
            x: orbit.samples,
            period: orbit.period,
        }
    }
}

impl<F: VectorField> PeriodicOrbit<F> {
    /// The problem of `field`'s periodic orbits with `guess` as the phase
    /// reference.
    pub fn new(field: F, guess: &OrbitGuess) -> Result<Self, PeriodicError> {
        // A scalar autonomous ODE has no periodic orbits but equilibria, and
        // the Floquet multipliers need a direction besides the orbit's.
        if field.dim() < 2 {
            return Err(PeriodicError::InvalidOrbit(format!(
                "a periodic orbit needs a field of dimension at least 2, not {}",
                field.dim()
            )));
        }
        let reference = Reference::of_guess(guess, field.dim())?;
        Ok(Self {
            field,
            reference: RwLock::new(reference),
        })
    }

    /// The vector field.
    pub fn field(&self) -> &F {
        &self.field
    }

    /// The dimension n of x (the problem has n + 1 components).
    pub fn dim(&self) -> usize {
        self.field.dim()
    }

    /// Makes `orbit` (a solution of this problem) the phase reference.
    pub fn set_reference(&self, orbit: &Solution) -> Result<(), PeriodicError> {
        let n = self.dim();
        orbit
            .validate(self.dims())
            .map_err(|e| PeriodicError::InvalidOrbit(e.to_string()))?;
        let reference = Reference::new(orbit.function.clone(), n)?;
        *self
            .reference
            .write()
            .unwrap_or_else(PoisonError::into_inner) = reference;
        Ok(())
    }

    /// Makes `guess` the phase reference.
    pub fn set_reference_guess(&self, guess: &OrbitGuess) -> Result<(), PeriodicError> {
        let reference = Reference::of_guess(guess, self.dim())?;
        *self
            .reference
            .write()
            .unwrap_or_else(PoisonError::into_inner) = reference;
        Ok(())
    }

    /// The guess as an initial guess of the solver (z = 0, p = (T)).
    pub fn initial_guess(
        &self,
        guess: &OrbitGuess,
    ) -> Result<InitialGuess<'static>, PeriodicError> {
        let function = guess.function(self.dim())?;
        Ok(InitialGuess::Table {
            mesh: function.mesh,
            y: function.y,
            params: function.params,
        })
    }
}

impl<F: VectorField> AdFunctions for PeriodicOrbit<F> {
    fn dims(&self) -> Dims {
        Dims {
            n: self.field.dim() + 1,
            n_params: 1,
        }
    }

    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }

    /// x, not the phase accumulator z.
    fn error_controlled(&self, component: usize) -> bool {
        component < self.field.dim()
    }

    /// x' = T f(x, λ), z' = κ (x − x_ref) · x_ref'.
    fn ode<D: Scalar>(&self, s: D, y: &[D], p: &[D], lambda: D, f: &mut [D]) -> Evaluated {
        let n = self.field.dim();
        let (x, fx) = (&y[..n], &mut f[..n]);
        self.field.eval(x, lambda, fx)?;
        for v in fx.iter_mut() {
            *v *= p[0];
        }
        let reference = self
            .reference
            .read()
            .unwrap_or_else(PoisonError::into_inner);
        let m = n + 1;
        f[n] = with_buffer(&REFERENCE_AT, 2 * m, 0.0, |buf| {
            let (value, slope) = buf.split_at_mut(m);
            reference.function.eval_into(s.re(), value);
            reference.function.eval_derivative_into(s.re(), slope);
            let mut phase = D::from(0.0);
            for i in 0..n {
                phase += (x[i] - value[i]) * slope[i];
            }
            phase * reference.weight
        });
        Ok(())
    }

    /// x(0) − x(1) = 0, z(0)/κ = 0, z(1)/κ = 0: the phase rows in the
    /// units of the phase integral, so that the phase direction is as far
    /// from singular in the Newton matrix as with κ = 1.
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], _p: &[D], _lambda: D, g: &mut [D]) -> Evaluated {
        let n = self.field.dim();
        for i in 0..n {
            g[i] = ya[i] - yb[i];
        }
        let weight = self
            .reference
            .read()
            .unwrap_or_else(PoisonError::into_inner)
            .weight;
        g[n] = ya[n] * weight.recip();
        g[n + 1] = yb[n] * weight.recip();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use bvp_core::{Evaluated, Scalar};

    use super::*;

    /// x' = 1 + 0·x: a scalar field.
    struct Scalar1;

    impl VectorField for Scalar1 {
        fn dim(&self) -> usize {
            1
        }
        fn eval<D: Scalar>(&self, x: &[D], _lambda: D, f: &mut [D]) -> Evaluated {
            f[0] = x[0] * 0.0 + 1.0;
            Ok(())
        }
    }

    #[test]
    fn a_scalar_field_is_refused() {
        let guess = OrbitGuess {
            mesh: vec![0.0, 0.5, 1.0],
            x: vec![0.0, 0.5, 0.0],
            period: 1.0,
        };
        match PeriodicOrbit::new(Scalar1, &guess) {
            Err(PeriodicError::InvalidOrbit(message)) => {
                assert!(message.contains("dimension at least 2"), "{message}")
            }
            other => panic!("{:?}", other.map(|_| "an orbit problem")),
        }
    }
}
