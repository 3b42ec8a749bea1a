//! Seating and check 1 on the physics: a descent that leaves one tip resting on a bolt and the
//! other hanging ends, under Eqs. 1–5 (with the Eq. 2 insertion term and Eq. 4), with both sheets
//! loaded; and fingertips closed on nothing while pressed on a floor read over the Eq. 6
//! threshold, but no longer once lifted: the jaws shut a few mm up, where the check lift ends.

use crate::common::seating;
use crate::common::*;
use ffpick::grasp::l2_norm;
use ffpick::motion::move_linear_until;
use ffpick::pose::Pose;
use ffpick::rig::{Arm, Gripper, Rig, SensorStream};
use ffpick::sensor::Sample;
use ffpick::sim::SimRig;

/// Servo to `pose` and run `k` samples; the last one.
fn go(rig: &mut SimRig, pose: Pose, k: usize) -> Sample {
    rig.servo(pose).unwrap();
    let mut s = Sample::default();
    for _ in 0..k {
        s = rig.next_sample().unwrap();
    }
    s
}

#[test]
fn a_one_finger_start_ends_with_both_sheets_loaded() {
    let p = profile("m6-sim");
    let mut rig = SimRig::new(&p).expect("rig");
    let found = seating::one_finger_starts(&mut rig, &p, 1..=40, 2, &|_| None);
    assert_eq!(
        found.len(),
        2,
        "two one-finger starts among the first 40 tasks"
    );
    for r in found {
        assert!(
            r.seated && r.end.loaded == [true, true],
            "task {}: one finger loaded after the D_z descent, still {:?} after the 5-DoF feedback (d {:.2} / {:.2}) at {}",
            r.seed,
            r.end.loaded,
            r.last.fingers[0].d,
            r.last.fingers[1].d,
            r.pose
        );
    }
}

#[test]
fn closing_on_air_pressed_on_a_floor_fails_check_1_once_lifted() {
    let p = profile("m6-sim");
    let g = p.grasp().clone();
    let mut rig = SimRig::new(&p).expect("rig");
    rig.begin_task(1).unwrap();
    let out = &p.rig().output_bin;
    let above = Pose::at(out.center_mm[0], out.center_mm[1], out.center_mm[2] + 10.0);
    let here = rig.pose();
    go(&mut rig, Pose { z: 80.0, ..here }, 100);
    go(&mut rig, Pose { z: 80.0, ..above }, 150);
    go(&mut rig, above, 150);
    // Press both tips 1 mm into the empty bin's floor (well past d_ref), then close on nothing.
    let pressed = Pose {
        z: out.center_mm[2] - 1.0,
        ..above
    };
    go(&mut rig, pressed, 100);
    rig.grip(g.close_force_n, g.close_speed_mm_s).unwrap();
    let mut s = rig.next_sample().unwrap();
    for _ in 0..400 {
        if !rig.jaws_busy() {
            break;
        }
        s = rig.next_sample().unwrap();
    }
    let s_pressed = go(&mut rig, pressed, 20);
    assert!(
        l2_norm(&s_pressed) > g.l2_threshold,
        "pressed on the floor, the empty close reads {:.2} (threshold {}), jaws {:.1} mm: friction deflects the sheets",
        l2_norm(&s_pressed),
        g.l2_threshold,
        rig.jaw_width()
    );
    // The pipeline's check lift: the force-mode jaws close again once the squeeze fades, so the
    // tips meet with unloaded sheets within a few mm and the lift ends there.
    let lifted = Pose {
        z: pressed.z + g.check_lift_mm,
        ..pressed
    };
    let accel = p.move_stop().accel_mm_s2;
    let stop = &mut |s: &Sample, r: &dyn Rig| r.jaw_width() <= 0.5 && l2_norm(s) <= g.l2_threshold;
    let (end, met) = move_linear_until(
        &mut rig,
        pressed,
        lifted,
        g.check_lift_speed_mm_s,
        accel,
        p.period_s(),
        stop,
    )
    .unwrap();
    assert!(met, "the tips never met on the way up");
    assert!(
        end.z - pressed.z < 8.0,
        "the tips met {:.1} mm above the floor",
        end.z - pressed.z
    );
    let s_lifted = go(&mut rig, lifted, 200);
    assert!(
        l2_norm(&s_lifted) < g.l2_threshold,
        "lifted {} mm, the empty close still reads {:.2} (last sample before the lift {:.2})",
        g.check_lift_mm,
        l2_norm(&s_lifted),
        l2_norm(&s)
    );
}
