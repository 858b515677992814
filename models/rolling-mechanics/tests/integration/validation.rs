//! Constructors reject invalid user data with a descriptive error, and the flat state layouts
//! round-trip.

use rolling_mechanics::rail::CircularRail;
use rolling_mechanics::{Ball, BallState, Disk, DiskState, MechanicsError};

fn planar(r: f64) -> CircularRail {
    CircularRail::planar(r).unwrap()
}

#[test]
fn paper_models_are_valid() {
    let disk = Disk::section_2_1().unwrap();
    assert_eq!(disk.total_mass(), 8.0);
    assert!((disk.rails()[1].radius() - 0.633_333_333_333_333_3).abs() < 1e-15);
    assert!((disk.rails()[2].radius() - 0.366_666_666_666_666_7).abs() < 1e-15);
    let ball = Ball::section_3_1().unwrap();
    assert_eq!(ball.total_mass(), 7.0);
    assert_eq!(ball.rails().map(|r| r.radius()), [0.95, 0.9, 0.85]);
}

#[test]
fn disk_rejects_invalid_parameters() {
    let rails = [planar(0.5), planar(0.3)];
    let err = Disk::new(4.0, 1.0, 1.0, [0.0; 3], 9.81, [1.0, -2.0], rails).unwrap_err();
    assert_eq!(
        err,
        MechanicsError::NonPositiveMass {
            index: 2,
            value: -2.0
        }
    );
    assert!(err.to_string().contains("m_2"));
    assert!(matches!(
        Disk::new(0.0, 1.0, 1.0, [0.0; 3], 9.81, [1.0; 2], rails),
        Err(MechanicsError::NonPositive {
            what: "body mass m_0",
            ..
        })
    ));
    assert!(matches!(
        Disk::new(4.0, f64::NAN, 1.0, [0.0; 3], 9.81, [1.0; 2], rails),
        Err(MechanicsError::NonPositive { .. })
    ));
    assert!(matches!(
        Disk::new(4.0, 1.0, 1.0, [0.0, 0.1, 0.0], 9.81, [1.0; 2], rails),
        Err(MechanicsError::NonPlanarOffset { .. })
    ));
    assert!(matches!(
        Disk::new(4.0, 1.0, 1.0, [0.0; 3], f64::INFINITY, [1.0; 2], rails),
        Err(MechanicsError::NonFinite { .. })
    ));
}

#[test]
fn ball_rejects_invalid_parameters() {
    let rails = [planar(0.5)];
    assert!(matches!(
        Ball::new(4.0, 1.0, [1.0, 0.0, 1.0], [0.0; 3], 9.81, [1.0], rails),
        Err(MechanicsError::NonPositive { .. })
    ));
    assert!(matches!(
        Ball::new(4.0, 1.0, [1.0; 3], [0.0, f64::NAN, 0.0], 9.81, [1.0], rails),
        Err(MechanicsError::NonFinite { .. })
    ));
    assert!(matches!(
        Ball::new(4.0, 1.0, [1.0; 3], [0.0; 3], 9.81, [0.0], rails),
        Err(MechanicsError::NonPositiveMass { index: 1, .. })
    ));
}

#[test]
fn flat_layouts_round_trip_and_check_length() {
    let flat: Vec<f64> = (0..10).map(f64::from).collect();
    let x = DiskState::<f64, 4>::from_slice(&flat).unwrap();
    assert_eq!(x.theta_dot, [4.0, 5.0, 6.0, 7.0]);
    assert_eq!((x.phi, x.phi_dot), (8.0, 9.0));
    assert_eq!(x.to_vec(), flat);
    assert_eq!(
        DiskState::<f64, 4>::from_slice(&flat[..9]),
        Err(MechanicsError::WrongLength {
            expected: 10,
            found: 9
        })
    );
    let flat: Vec<f64> = (0..15).map(f64::from).collect();
    let x = BallState::<f64, 3>::from_slice(&flat).unwrap();
    assert_eq!(x.theta_dot, [3.0, 4.0, 5.0]);
    assert_eq!(x.q, [6.0, 7.0, 8.0, 9.0]);
    assert_eq!(x.omega, [10.0, 11.0, 12.0]);
    assert_eq!(x.z, [13.0, 14.0]);
    assert_eq!(x.to_vec(), flat);
    assert_eq!(BallState::<f64, 3>::DIM, 15);
    assert!(BallState::<f64, 3>::from_slice(&[0.0; 16]).is_err());
}
