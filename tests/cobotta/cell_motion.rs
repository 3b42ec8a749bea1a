//! Moving the arm by hand on the virtual COBOTTA (kinematic backing unless a test needs bolts):
//! halt now stops the arm within one 8 ms slave cycle during a jog and during a pick; a retract
//! after a fault comes out of the bin with no refused move; a capture after a pick that ended
//! over the output bin runs its move-and-stop from the taught start, inside the workspace.

use crate::common::cobotta::{
    SLACK_WATCHDOG_MS, cobotta_profile, serve, serve_kinematic, slack_guarded,
};
use crate::common::world::scratch;
use ffpick::app::{self, motion};
use ffpick::hw::virtual_cobotta::{FaultPlan, Options, VirtualCobotta};
use ffpick::pipeline::{PipelineError, run_task};
use ffpick::pose::Pose;
use ffpick::profile::Profile;
use ffpick::rig::{Arm, RigError, SensorStream};
use ffpick::safety::Limits;
use ffpick::sim::SimRig;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

const SLV_MOVE: &str = "Robot_Execute \"slvMove\"";

/// Request a halt on `flag` once the server has served `after` more slvMoves; the slvMoves it
/// served between the request and its halt.
fn halt_and_count(server: &VirtualCobotta, flag: &ffpick::halt::HaltFlag, after: usize) -> usize {
    let count = |log: &[String]| log.iter().filter(|l| *l == SLV_MOVE).count();
    let start = count(&server.log());
    let t0 = Instant::now();
    while count(&server.log()) < start + after {
        assert!(
            t0.elapsed() < Duration::from_secs(30),
            "the arm never moved"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    let at = server.log().len();
    flag.request();
    let t0 = Instant::now();
    loop {
        let log = server.log();
        if let Some(h) = log[at..].iter().position(|l| l == "halt: Robot_Halt") {
            return count(&log[at..at + h]);
        }
        assert!(
            t0.elapsed() < Duration::from_secs(3),
            "never halted: {:?}",
            &log[at..]
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// The backing arm holds still once halted: back in slave mode the client holds the pose the
/// controller reported, which the wire carries in single precision (a few µm off).
fn assert_still(server: &VirtualCobotta) {
    let a = server.with_rig(|r| r.pose()).unwrap();
    std::thread::sleep(Duration::from_millis(60));
    let b = server.with_rig(|r| r.pose()).unwrap();
    assert!(a.step_mm(&b) < 0.02, "still moving: {a:?} → {b:?}");
}

#[test]
fn halt_now_stops_a_jog_within_one_slave_cycle() {
    let (server, profile) = serve_kinematic(FaultPlan::default(), |_| {});
    let mut rig = slack_guarded(&profile, SLACK_WATCHDOG_MS);
    let flag = rig.halt_flag();
    let p = profile.clone();
    let jog = std::thread::spawn(move || {
        let down = motion::Jog {
            axis: motion::JogAxis::Z,
            amount: -30.0,
        };
        let r = motion::jog(&mut rig, &p, down);
        (r, rig)
    });
    // Mid-jog: 30 mm at 10 mm/s takes 3 s; 40 slave cycles are 0.32 s.
    let served = halt_and_count(&server, &flag, 40);
    let (r, mut rig) = jog.join().unwrap();
    assert!(
        matches!(r, Err(app::AppError::Rig(RigError::Halted))),
        "{r:?}"
    );
    assert!(served <= 1, "{served} slvMoves after the request");
    assert_still(&server);
    // The TUI stays open and the rig usable: the next move runs.
    let back = motion::retract(&mut rig, &profile).unwrap();
    assert!(
        back.to.z >= motion::approach_z(&profile) - 0.1,
        "{}",
        back.to
    );
}

#[test]
fn halt_now_stops_a_pick_within_one_slave_cycle() {
    let base = cobotta_profile().edited(|r| {
        r.rig.sim.as_mut().unwrap().bolts = 20;
        r.campaign.estimation = false;
    });
    let base = base.unwrap();
    let sim = Box::new(SimRig::new(&base).unwrap());
    let (server, profile) = serve(&base, sim, Options::default(), |_| {});
    let mut rig = slack_guarded(&profile, SLACK_WATCHDOG_MS);
    let flag = rig.halt_flag();
    let p = profile.clone();
    let pick = std::thread::spawn(move || {
        let stop = AtomicBool::new(false);
        run_task(&mut rig, &p, None, 5, &stop, &mut |_| {}).map(|_| ())
    });
    let served = halt_and_count(&server, &flag, 60);
    let r = pick.join().unwrap();
    assert!(
        matches!(r, Err(PipelineError::Rig(RigError::Halted))),
        "{r:?}"
    );
    assert!(served <= 1, "{served} slvMoves after the request");
    assert_still(&server);
}

/// Down into the bin, tilted as a feedback leaves it.
fn into_the_bin(profile: &Profile) -> Pose {
    let b = &profile.rig().bin;
    Pose {
        x: b.center_mm[0],
        y: b.center_mm[1],
        z: b.center_mm[2] + 8.0,
        rx: 20.0,
        ry: 0.0,
        rz: 3.0,
    }
}

#[test]
fn a_retract_after_a_fault_comes_up_and_levels_with_no_refused_move() {
    let (server, profile) = serve_kinematic(FaultPlan::default(), |_| {});
    // A short watchdog, so a pause while moving latches a fault (the rig's backstop is 5 ×).
    let mut rig = slack_guarded(&profile, 300.0);
    let down = motion::path_to(&profile, rig.pose(), into_the_bin(&profile));
    motion::follow(&mut rig, &profile, &down, 25.0).unwrap();
    let far = into_the_bin(&profile).translated_local(20.0, 0.0, 0.0);
    rig.servo(far).unwrap();
    rig.next_sample().unwrap();
    std::thread::sleep(Duration::from_millis(700));
    let e = rig.next_sample().unwrap_err();
    assert!(matches!(e, RigError::Watchdog(_)), "{e}");
    // Latched: nothing else moves …
    assert!(rig.servo(far).is_err());
    // … but a retract does.
    let m = motion::retract(&mut rig, &profile).unwrap();
    let top = motion::approach_z(&profile);
    assert!(m.to.z >= top - 0.1, "{}", m.to);
    assert!(m.to.rx.abs() < 0.1 && m.to.ry.abs() < 0.1, "{}", m.to);
    assert_eq!(rig.stats.refused, 0);
    let lim = Limits::from_profile(&profile);
    assert!(
        server
            .slave_targets()
            .iter()
            .all(|t| lim.check_target(t).is_ok())
    );
}

#[test]
fn a_capture_after_a_pick_starts_from_the_taught_start_inside_the_workspace() {
    let (server, profile) = serve_kinematic(FaultPlan::default(), |_| {});
    let mut rig = slack_guarded(&profile, SLACK_WATCHDOG_MS);
    // Where a pick leaves the hand: over the output bin, at transport height.
    let out = &profile.rig().output_bin;
    let over = Pose::at(out.center_mm[0] - 9.0, out.center_mm[1], 35.0);
    let path = motion::path_to(&profile, rig.pose(), over);
    motion::follow(&mut rig, &profile, &path, 25.0).unwrap();
    let ws = app::Workspace::at(scratch("capture-after-pick"));
    let mut ds = ws.dataset(&profile, Some("cell-capture")).unwrap();
    let n0 = server.slave_targets().len();
    app::capture::capture_sample(&mut rig, &profile, &mut ds, 1, None, &mut |_| {}).unwrap();
    let targets = &server.slave_targets()[n0..];
    let lim = Limits::from_profile(&profile);
    for t in targets {
        lim.check_target(t).unwrap();
    }
    // The move-and-stop's far end, 100 mm along the bin's x from the taught start, was reached.
    let start = motion::capture_start(&profile);
    let end = start.translated_local(profile.move_stop().distance_mm, 0.0, 0.0);
    let near = |p: &Pose| {
        targets
            .iter()
            .map(|t| t.distance_mm(p))
            .fold(f64::MAX, f64::min)
    };
    assert!(
        near(&start) < 0.5,
        "start {start} missed by {:.2} mm",
        near(&start)
    );
    assert!(near(&end) < 0.5, "end {end} missed by {:.2} mm", near(&end));
}
