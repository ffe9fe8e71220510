//! The motor module's errors: an invalid drive, period or length is refused with a message
//! that names the item, the value and what was expected; a massless rotor is fine for the
//! inversion of eq. 8 but not for the discrete motor model, which divides by I_m.

mod common;

use common::models::shoulder;
use common::motor::H;
use flextraj::dynamics::Drive;
use flextraj::motor::{
    validate_drive, DiscreteMotor, DiscreteTorque, ElasticInversion, HoldInstant, LinkHold,
    MotorError, MotorInversion,
};

#[test]
fn a_negative_stiffness_is_named() {
    let bad = Drive {
        stiffness: -3.0,
        ..shoulder(0.0)
    };
    let err = ElasticInversion::new(4, &bad, H).unwrap_err();
    assert_eq!(
        err.to_string(),
        "drive of joint 4: stiffness K = -3 N·m/rad, expected a finite value > 0"
    );
}

#[test]
fn a_non_finite_link_damping_is_a_drive_error() {
    assert!(matches!(
        validate_drive(
            0,
            &Drive {
                link_damping: f64::NAN,
                ..shoulder(0.0)
            }
        ),
        Err(MotorError::Drive {
            field: "link damping b_l",
            ..
        })
    ));
}

#[test]
fn a_zero_period_is_an_error() {
    assert_eq!(
        ElasticInversion::new(0, &shoulder(0.0), 0.0),
        Err(MotorError::Period { value: 0.0 })
    );
}

/// The shoulder drive without rotor inertia.
fn massless() -> Drive {
    Drive {
        motor_inertia: 0.0,
        ..shoulder(0.0)
    }
}

#[test]
fn the_inversion_accepts_a_massless_rotor() {
    assert!(ElasticInversion::new(0, &massless(), H).is_ok());
}

#[test]
fn the_discrete_motor_refuses_a_massless_rotor() {
    assert!(DiscreteMotor::new(2, &massless(), H, LinkHold::Linear)
        .unwrap_err()
        .to_string()
        .contains("I_m = 0 kg·m², expected > 0"));
}

#[test]
fn a_demand_of_the_wrong_length_is_an_error() {
    let mut inv = MotorInversion::new(&[shoulder(0.0); 2], H, HoldInstant::Midpoint).unwrap();
    assert_eq!(
        inv.start(&[[0.0; 3]], &mut [[0.0; 3]; 2]),
        Err(MotorError::Length {
            what: "demand",
            got: 1,
            expected: 2
        })
    );
}

#[test]
fn a_pinned_start_without_its_torques_is_an_error() {
    let mut dt = DiscreteTorque::new(&[shoulder(0.0)], H, LinkHold::Zero).unwrap();
    assert!(dt.start_pinned(&[[0.0; 3]], &[[0.0; 2]], &[]).is_err());
}
