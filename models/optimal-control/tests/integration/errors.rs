//! Bad input gives its typed error, never a panic escaping the layer.

use crate::common::DoubleIntegrator;
use bvp_core::BvpFunctions;
use bvp_core::Scalar;
use optimal_control::{IndirectProblem, OcpError, OptimalControlProblem, Time};

/// A configurable double-integrator-like problem for bad inputs.
struct Bad {
    declared_n: usize,
    k1: usize,
    initial: Time,
    final_: Time,
    /// L = u (linear: H_uu ≡ 0) instead of u²/2.
    linear_cost: bool,
    /// L = u²/2 + 1/x₁, infinite at x₁ = 0.
    singular_cost: bool,
}

impl Default for Bad {
    fn default() -> Self {
        Self {
            declared_n: 2,
            k1: 2,
            initial: Time::Fixed(0.0),
            final_: Time::Fixed(1.0),
            linear_cost: false,
            singular_cost: false,
        }
    }
}

impl OptimalControlProblem for Bad {
    fn n_state(&self) -> usize {
        self.declared_n
    }
    fn n_control(&self) -> usize {
        1
    }
    fn n_initial_conditions(&self) -> usize {
        self.k1
    }
    fn n_final_conditions(&self) -> usize {
        1
    }
    fn initial_time(&self) -> Time {
        self.initial
    }
    fn final_time(&self) -> Time {
        self.final_
    }
    fn running_cost<D: Scalar>(&self, _t: D, x: &[D], u: &[D], _mu: D) -> D {
        if self.linear_cost {
            u[0]
        } else if self.singular_cost {
            u[0] * u[0] * 0.5 + x[0].recip()
        } else {
            u[0] * u[0] * 0.5
        }
    }
    fn dynamics<D: Scalar>(&self, _t: D, x: &[D], u: &[D], _mu: D, f: &mut [D]) {
        // Always writes exactly two components.
        f[0] = x[1];
        f[1] = u[0];
    }
    fn initial_conditions<D: Scalar>(&self, _a: D, xa: &[D], _mu: D, sigma: &mut [D]) {
        for (s, x) in sigma.iter_mut().zip(xa) {
            *s = *x;
        }
    }
    fn final_conditions<D: Scalar>(&self, _b: D, xb: &[D], _mu: D, psi: &mut [D]) {
        psi[0] = xb[0] - 1.0;
    }
}

/// A dynamics that writes past its declared state fails in its own
/// indexing, as a slice of the declared length would, when the problem is
/// built.
#[test]
#[should_panic(expected = "index out of bounds")]
fn dynamics_writing_past_the_declared_state_panics_in_its_own_indexing() {
    let _ = IndirectProblem::new(Bad {
        declared_n: 1,
        k1: 1,
        ..Bad::default()
    });
}

#[test]
fn dynamics_writing_fewer_than_declared_is_reported() {
    let err = IndirectProblem::new(Bad {
        declared_n: 3,
        k1: 3,
        ..Bad::default()
    })
    .err();
    assert_eq!(
        err,
        Some(OcpError::Unwritten {
            function: "dynamics",
            component: 2,
            len: 3
        })
    );
}

#[test]
fn too_many_initial_conditions_for_a_prescribed_time() {
    let err = IndirectProblem::new(Bad {
        k1: 3,
        ..Bad::default()
    })
    .err();
    assert!(
        matches!(err, Some(OcpError::InvalidSizes { .. })),
        "{err:?}"
    );
}

#[test]
fn empty_interval() {
    let err = IndirectProblem::new(Bad {
        final_: Time::Free { guess: -1.0 },
        ..Bad::default()
    })
    .err();
    assert_eq!(err, Some(OcpError::InvalidInterval { a: 0.0, b: -1.0 }));
}

#[test]
fn singular_huu_with_newton() {
    let prob = IndirectProblem::new(Bad {
        linear_cost: true,
        ..Bad::default()
    })
    .unwrap();
    let err = prob.control(0.5, &[0.0, 0.0], &[1.0, 1.0], 0.0).err();
    assert_eq!(err, Some(OcpError::SingularHuu { t: 0.5, pivot: 0 }));
    // Inside the solver's callbacks the failure is the callback's error,
    // with the point in the message.
    let mut f = [0.0; 4];
    let err = prob
        .ode(0.5, &[0.0, 0.0, 1.0, 1.0], &[0.0; 3], 0.0, &mut f)
        .err()
        .and_then(|e| e.downcast::<OcpError>().ok());
    assert_eq!(
        err.as_deref(),
        Some(&OcpError::SingularHuu { t: 0.5, pivot: 0 })
    );
}

#[test]
fn non_finite_values() {
    let prob = IndirectProblem::new(Bad {
        singular_cost: true,
        ..Bad::default()
    })
    .unwrap();
    // 1/x₁ at x₁ = 0.
    let err = prob
        .hamiltonian(0.25, &[0.0, 0.0], &[1.0, 1.0], &[0.0], 0.0)
        .err();
    assert_eq!(
        err,
        Some(OcpError::NonFinite {
            what: "Hamiltonian",
            t: 0.25
        })
    );
    let err = prob
        .guess_from_states(&[0.0, 1.0], &|_t, x| x.fill(f64::NAN))
        .err();
    assert_eq!(
        err,
        Some(OcpError::NonFinite {
            what: "guessed state",
            t: 0.0
        })
    );
}

#[test]
fn guess_and_evaluation_sizes() {
    let prob = IndirectProblem::new(DoubleIntegrator { newton: false }).unwrap();
    let err = prob
        .guess_from_state_table(&[0.0, 0.5, 1.0], &[0.0; 5])
        .err();
    assert_eq!(
        err,
        Some(OcpError::Dimension {
            what: "tabulated states",
            expected: 6,
            found: 5
        })
    );
    let err = prob
        .guess_from_nodes(&[0.0, 1.0], &[0.0; 8], &[0.0; 3])
        .err();
    assert_eq!(
        err,
        Some(OcpError::Dimension {
            what: "solution parameters",
            expected: 4,
            found: 3
        })
    );
    let err = prob.control(0.0, &[0.0], &[0.0, 0.0], 0.0).err();
    assert_eq!(
        err,
        Some(OcpError::Dimension {
            what: "state",
            expected: 2,
            found: 1
        })
    );
    let err = prob
        .guess_from_states(&[0.0, 0.5], &|_t, x| x.fill(0.0))
        .err();
    assert!(matches!(err, Some(OcpError::InvalidMesh { .. })), "{err:?}");
}
