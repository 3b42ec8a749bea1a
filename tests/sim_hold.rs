//! Grasps hold by friction through the move-and-stop: one M6 in each of the paper's four poses,
//! and two side by side (rolling resistance comes from the faceted shaft).

mod common;
use common::*;
use ffpick::movestop::move_and_stop;
use ffpick::rig::{Arm, GraspPose, Rig};
use ffpick::sim::SimRig;
use nalgebra::Point3;

/// Bolt positions in the hand frame, for the staged bolts (the last `count`).
fn in_hand(rig: &SimRig, count: usize) -> Vec<Point3<f64>> {
    let inv = rig.pose().to_isometry().inverse();
    let all = rig.bolt_positions();
    all[all.len() - count..]
        .iter()
        .map(|p| inv * Point3::new(p[0], p[1], p[2]))
        .collect()
}

fn survives(name: &str, count: u32, pose: GraspPose) {
    let p = small(name, 4);
    let mut rig = SimRig::new(&p).expect("rig");
    rig.begin_task(3).expect("task");
    rig.stage_grasp(count, pose).expect("stage");
    assert_eq!(
        rig.ground_truth().unwrap().held,
        count,
        "{pose:?}: not held after staging"
    );
    let before = in_hand(&rig, count as usize);
    let start = rig.pose();
    move_and_stop(&mut rig, p.move_stop(), start, p.period_s(), &mut |_| {}).expect("move");
    let truth = rig.ground_truth().unwrap();
    assert_eq!(truth.held, count, "{name} {count} in {pose:?}: {truth:?}");
    for (a, b) in before.iter().zip(in_hand(&rig, count as usize)) {
        let slip = (b - a).norm();
        assert!(
            slip < 2.0,
            "{name} {count} in {pose:?}: slipped {slip:.2} mm"
        );
    }
}

#[test]
fn one_m6_survives_the_move_and_stop_in_all_four_poses() {
    for pose in GraspPose::ALL {
        survives("m6-sim", 1, pose);
    }
}

#[test]
fn two_m6_side_by_side_survive_the_move_and_stop() {
    for pose in GraspPose::ALL {
        survives("m6-sim", 2, pose);
    }
}

#[test]
fn one_m3_survives_the_move_and_stop_in_all_four_poses() {
    for pose in GraspPose::ALL {
        survives("m3-sim", 1, pose);
    }
}

#[test]
fn two_m3_survive_the_move_and_stop() {
    for pose in GraspPose::ALL {
        survives("m3-sim", 2, pose);
    }
}
