//! The direction of the first step, the paper's d.

use serde::{Deserialize, Serialize};

/// Direction of the first step, the paper's d.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Direction {
    /// d = 1: the tangent as it comes out of its problem. For Algorithm 1
    /// that is the one with τ₁ > 0 (λ increases in the first step), since
    /// (v₀, τ₀) = (0, 1) borders (C.12); for Algorithm 2 the sign Newton's
    /// method on (D.2) converged to.
    #[default]
    Forward,
    /// d = −1: the reversed tangent.
    Backward,
    /// d = 2: the sign that makes λ increase in the first step.
    IncreasingLambda,
    /// d = −2: the sign that makes λ decrease in the first step.
    DecreasingLambda,
}

impl Direction {
    /// From the paper's d ∈ {−2, −1, 1, 2}.
    pub fn from_paper(d: i32) -> Option<Self> {
        match d {
            1 => Some(Direction::Forward),
            -1 => Some(Direction::Backward),
            2 => Some(Direction::IncreasingLambda),
            -2 => Some(Direction::DecreasingLambda),
            _ => None,
        }
    }

    /// The sign applied to the first tangent with λ component `tau`
    /// (lines 6-9 of Algorithm 2).
    pub fn sign(self, tau: f64) -> f64 {
        match self {
            Direction::Forward => 1.0,
            Direction::Backward => -1.0,
            Direction::IncreasingLambda => {
                if tau < 0.0 {
                    -1.0
                } else {
                    1.0
                }
            }
            Direction::DecreasingLambda => {
                if tau < 0.0 {
                    1.0
                } else {
                    -1.0
                }
            }
        }
    }
}
