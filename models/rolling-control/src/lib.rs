//! The optimal control problems of Putkaradze and Rogers as
//! [`optimal_control::OptimalControlProblem`]s: trajectory tracking for the
//! rolling disk (Section 2) and obstacle avoidance for the rolling ball
//! (Section 3), each with the paper's homotopies and with a displacement
//! homotopy that starts from the robot at rest.

pub mod ball;
pub mod disk;
pub mod homotopy;

pub use ball::{BallHomotopy, BallObstacles, Obstacle};
pub use disk::{DiskHomotopy, DiskTracking};
