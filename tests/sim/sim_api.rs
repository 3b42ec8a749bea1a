//! The rig contract: Send, refusals, speed limits, task isolation.

use crate::common::*;
use ffpick::pose::Pose;
use ffpick::rig::{Arm, BetweenTips, GraspPose, Gripper, Rig, RigError, SensorStream};
use ffpick::sim::SimRig;
use ffpick::sim::bolt::BoltShape;
use ffpick::sim::staging::section_height;

fn assert_send<T: Send>() {}

#[test]
fn the_rig_is_send_and_refuses_what_it_cannot_do() {
    assert_send::<SimRig>();
    let p = small("m6-sim", 4);
    let mut rig = SimRig::new(&p).expect("rig");
    let hi = p.safety().workspace_max_mm;
    let out = Pose::at(hi[0] + 1.0, 0.0, 100.0);
    assert!(matches!(rig.servo(out), Err(RigError::Refused(_))));
    assert!(matches!(
        rig.servo(Pose {
            z: f64::NAN,
            ..rig.pose()
        }),
        Err(RigError::Refused(_))
    ));
    assert!(matches!(rig.open_to(31.0, 20.0), Err(RigError::Refused(_))));
    assert!(matches!(rig.grip(-1.0, 20.0), Err(RigError::Refused(_))));
    assert!(matches!(
        rig.stage_grasp(3, GraspPose::HeadHorizontal),
        Err(RigError::Refused(_))
    ));
    assert!(rig.describe().contains("M6"));
}

#[test]
fn the_hand_tracks_within_the_safety_limits() {
    let p = small("m6-sim", 4);
    let mut rig = SimRig::new(&p).expect("rig");
    let a = rig.pose();
    let far = Pose {
        z: a.z + 150.0,
        ..a
    };
    rig.servo(far).unwrap();
    let dt = p.period_s();
    let (mut prev, mut v_prev, mut vmax, mut amax) = (a, 0.0, 0.0f64, 0.0f64);
    for _ in 0..400 {
        rig.next_sample().unwrap();
        let now = rig.pose();
        let v = now.distance_mm(&prev) / dt;
        vmax = vmax.max(v);
        amax = amax.max((v - v_prev).abs() / dt);
        (prev, v_prev) = (now, v);
    }
    assert!(
        rig.pose().distance_mm(&far) < 0.01,
        "did not arrive: {}",
        rig.pose()
    );
    assert!(vmax <= p.safety().max_speed_mm_s * 1.001, "speed {vmax}");
    assert!(amax <= p.safety().max_accel_mm_s2 * 1.001, "accel {amax}");
    assert!(
        vmax > 0.9 * p.safety().max_speed_mm_s,
        "never reached cruise: {vmax}"
    );
}

#[test]
fn each_task_starts_from_the_same_pile() {
    let p = small("m6-sim", 12);
    let mut rig = SimRig::new(&p).expect("rig");
    rig.begin_task(5).unwrap();
    let before = rig.bolt_positions();
    // Dig into the pile.
    let a = rig.pose();
    rig.servo(Pose { z: 2.0, ..a }).unwrap();
    for _ in 0..300 {
        rig.next_sample().unwrap();
    }
    rig.stage_grasp(2, GraspPose::ShaftVertical).unwrap();
    assert_eq!(rig.ground_truth().unwrap().held, 2);
    rig.begin_task(5).unwrap();
    assert_eq!(rig.bolt_positions(), before);
    assert_eq!(rig.ground_truth().unwrap().held, 0);
    assert_eq!(rig.time_s(), 0.0);
}

#[test]
fn the_rig_sees_what_lies_between_the_tips() {
    let p = small("m3-sim", 12);
    let mut rig = SimRig::new(&p).expect("rig");
    rig.begin_task(5).unwrap();
    // At the approach height, over the pile, nothing is between the tips.
    let none = BetweenTips {
        bolts: 0,
        top_axis_mm: None,
    };
    assert_eq!(rig.between_tips(), Some(none));
    // A shaft held across its middle lies between the tips, its axis at the gripped section's
    // height over their bottoms.
    rig.stage_nominal(1, GraspPose::ShaftHorizontal).unwrap();
    assert_eq!(rig.ground_truth().unwrap().held, 1);
    let b = rig.between_tips().unwrap();
    assert_eq!(b.bolts, 1);
    let want = section_height(&BoltShape::new(p.object()), GraspPose::ShaftHorizontal);
    let z = b.top_axis_mm.unwrap();
    assert!(
        (z - want).abs() < 1.0,
        "axis {z:.2} mm over the tips, staged at {want:.2}"
    );
    // A rig without ground truth sees nothing.
    assert_eq!(
        ffpick::rigs::kinematic::KinematicRig::new(&p, Pose::at(250.0, 0.0, 50.0)).between_tips(),
        None
    );
}
