//! Grasps hold by friction through the move-and-stop (one M6 in each of the paper's four poses,
//! and two side by side: rolling resistance comes from the faceted shaft), and weigh what they
//! hold on the still hand.

use crate::common::*;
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
    assert_eq!(held_after_move_stop(&small(name, 4), count, pose), count);
}

/// Stage `count` bolts in `pose` and run the move-and-stop; the bolts still held after it (those
/// held, in place within 2 mm).
fn held_after_move_stop(p: &ffpick::profile::Profile, count: u32, pose: GraspPose) -> u32 {
    let name = &p.object().name;
    let mut rig = SimRig::new(p).expect("rig");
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
    if truth.held != count {
        return truth.held;
    }
    for (a, b) in before.iter().zip(in_hand(&rig, count as usize)) {
        let slip = (b - a).norm();
        assert!(
            slip < 2.0,
            "{name} {count} in {pose:?}: slipped {slip:.2} mm"
        );
    }
    count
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
fn two_m3_survive_the_move_and_stop_and_the_wide_plate_holds_side_by_side_shafts() {
    for pose in GraspPose::ALL {
        survives("m3-sim", 2, pose);
    }
    // Two shafts side by side counter-roll out of the profile's 0.4 N grip between 10 mm wide
    // plates (part of why that grip placed fewer M3 doubles); the 20 mm plate holds them.
    let p = small("m3-sim", 4);
    assert_eq!(p.grasp().close_force_n, 0.4);
    assert_eq!(p.finger().tip_size_mm[0], 20.0);
    let narrow = p
        .edited(|r| {
            r.finger.tip_size_mm = [10.0, 2.0, 25.0];
        })
        .expect("10 mm plate");
    assert_eq!(
        held_after_move_stop(&narrow, 2, GraspPose::ShaftHorizontal),
        0
    );
    let firm = narrow
        .edited(|r| r.grasp.close_force_n = 0.5)
        .expect("0.5 N");
    assert_eq!(
        held_after_move_stop(&firm, 2, GraspPose::ShaftHorizontal),
        2
    );
}

#[test]
fn held_bolts_released_over_the_output_bin_land_in_it() {
    use ffpick::motion::{dwell, move_linear};
    use ffpick::pose::Pose;
    use ffpick::rig::Gripper;
    let p = small("m6-sim", 4);
    let out = &p.rig().output_bin;
    for pose in GraspPose::ALL {
        for count in 1..=2 {
            let mut rig = SimRig::new(&p).expect("rig");
            rig.begin_task(1).unwrap();
            rig.stage_grasp(count, pose).unwrap();
            let a = rig.pose();
            // Released 45 mm above the rim: a fall fast enough to tunnel if the step were coarse.
            let over = Pose::at(out.center_mm[0], out.center_mm[1], out.size_mm[2] + 45.0);
            move_linear(&mut rig, a, over, 240.0, 2400.0, p.period_s(), &mut |_| {}).unwrap();
            rig.open_to(20.0, 60.0).unwrap();
            dwell(&mut rig, 1.0, p.period_s(), &mut |_| {}).unwrap();
            let t = rig.ground_truth().unwrap();
            assert_eq!(
                (t.held, t.in_output_bin, t.lost),
                (0, count, 0),
                "{pose:?} x{count}"
            );
        }
    }
}

/// What check 2's weighing reads on the still hand: d1 + d2 averaged over 0.1 s (20 samples)
/// falls below twice the rest by the held weight over the d stiffness. The sheets must not
/// reach the sensor's floor while holding, or the pulled sheet reads less stretch than it bears.
fn weighed(p: &ffpick::profile::Profile, count: u32, pose: GraspPose) -> (f64, f64) {
    use ffpick::rig::SensorStream;
    let mut rig = SimRig::new(p).expect("rig");
    rig.begin_task(3).expect("task");
    rig.stage_grasp(count, pose).expect("stage");
    let s = p.sensor();
    let (mut sum, mut lowest) = (0.0, f64::INFINITY);
    for _ in 0..20 {
        let x = rig.next_sample().expect("sample");
        sum += x.d_sum();
        lowest = lowest.min(x.fingers[0].d).min(x.fingers[1].d);
    }
    let load = (2.0 * s.depression_rest_mm - sum / 20.0) / p.bolt_load_mm();
    (load, lowest)
}

#[test]
fn staged_grasps_weigh_what_they_hold_with_no_sheet_at_the_floor() {
    for name in ["m6-sim", "m3-sim"] {
        let p = small(name, 4);
        let floor = p.sensor().depression_min_mm;
        for count in 1..=2u32 {
            for pose in GraspPose::ALL {
                let (load, lowest) = weighed(&p, count, pose);
                assert!(
                    (load - f64::from(count)).abs() < 0.15,
                    "{name} {count} in {pose:?}: weighed {load:.2} bolts"
                );
                assert!(
                    lowest > floor + 0.1,
                    "{name} {count} in {pose:?}: a sheet read {lowest:.2} mm"
                );
            }
        }
    }
    // Why the shipped rest sits well above the floor: at 0.30 mm the lower sheet of two M6
    // heads side by side reads the floor, and the pair weighs light.
    let low = small("m6-sim", 4)
        .edited(|r| r.sensor.depression_rest_mm = 0.30)
        .expect("0.30 mm rest");
    let (load, lowest) = weighed(&low, 2, GraspPose::HeadHorizontal);
    assert_eq!(lowest, low.sensor().depression_min_mm);
    assert!(load < 1.8, "weighed {load:.2} bolts");
}
