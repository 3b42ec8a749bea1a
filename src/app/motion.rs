//! Moving the arm by hand, the same from the CLI (`ffpick move`) and the TUI: jog by a chosen
//! step, open and close the jaws, retract (straight up to the approach height, then level the
//! hand), go home (the taught pose) and go to the move-and-stop's start over the pick bin. The
//! paths are pure functions of the profile and the hand pose; the moves stream through whatever
//! rig they are given (the guarded rig of [`crate::rigs::open`]), at `cell.jog_speed_mm_s`.
//!
//! Every target is checked against the workspace box before the first set-point goes out, so a
//! refused move says why and leaves the hand where it was.

use super::AppError;
use crate::motion::move_linear;
use crate::pipeline::move_stop_start;
use crate::pose::Pose;
use crate::profile::{MAX_JOG_SPEED_MM_S, Profile};
use crate::rig::{Rig, RigError};
use crate::safety::Limits;

/// The jog steps offered, mm (x, y, z) and degrees (rz).
pub const STEPS_MM: [f64; 3] = [0.1, 1.0, 10.0];
pub const STEPS_DEG: [f64; 2] = [1.0, 5.0];

/// Ramps of a technician's move: a tenth of a second to jog speed.
const JOG_RAMP_S: f64 = 0.1;
/// A move has arrived when the measured hand is this close to its target (step metric), mm.
const ARRIVED_MM: f64 = 0.05;
/// Longest wait for the measured hand to arrive after the last set-point, s of rig time.
const SETTLE_MAX_S: f64 = 2.0;

/// What a jog moves: base-frame x, y, z, or the hand's yaw.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JogAxis {
    X,
    Y,
    Z,
    Rz,
}

impl JogAxis {
    pub fn name(self) -> &'static str {
        match self {
            JogAxis::X => "x",
            JogAxis::Y => "y",
            JogAxis::Z => "z",
            JogAxis::Rz => "rz",
        }
    }
}

/// One jog: `amount` mm along x, y, z or degrees about the hand's z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jog {
    pub axis: JogAxis,
    pub amount: f64,
}

/// Where a jog from `from` ends. Pure.
pub fn jog_target(from: Pose, jog: Jog) -> Pose {
    let mut to = from;
    match jog.axis {
        JogAxis::X => to.x += jog.amount,
        JogAxis::Y => to.y += jog.amount,
        JogAxis::Z => to.z += jog.amount,
        JogAxis::Rz => to.rz += jog.amount,
    }
    to
}

/// The height every retract reaches: the pick bin's floor plus `control.approach_height_mm`.
pub fn approach_z(profile: &Profile) -> f64 {
    profile.rig().bin.center_mm[2] + profile.control().approach_height_mm
}

/// The retract from `from`: straight up to the approach height (if below it), then level the
/// hand (rx, ry to 0, yaw kept). Pure; legs of no length are left out.
pub fn retract_path(profile: &Profile, from: Pose) -> Vec<Pose> {
    let up = Pose {
        z: from.z.max(approach_z(profile)),
        ..from
    };
    let level = Pose {
        rx: 0.0,
        ry: 0.0,
        ..up
    };
    legs(from, [up, level])
}

/// The taught home pose (`cell.home_mm`, `cell.home_rz_deg`), or over the pick bin's centre,
/// the approach height above its rim.
pub fn home_pose(profile: &Profile) -> Pose {
    let cell = profile.cell();
    let bin = &profile.rig().bin;
    let [x, y, z] = cell.home_mm.unwrap_or([
        bin.center_mm[0],
        bin.center_mm[1],
        bin.center_mm[2] + bin.size_mm[2] + profile.control().approach_height_mm,
    ]);
    Pose {
        x,
        y,
        z,
        rx: 0.0,
        ry: 0.0,
        rz: cell.home_rz_deg.unwrap_or(bin.yaw_deg),
    }
}

/// Where a technician's capture runs its move-and-stop from: the profile's move-and-stop start
/// over the (taught) pick bin, at the approach height — never wherever the hand happens to be.
pub fn capture_start(profile: &Profile) -> Pose {
    move_stop_start(profile, approach_z(profile))
}

/// From `from` to `to` without dragging through the bins: retract, across at the higher of the
/// two heights, then down (or up) to `to`. Pure.
pub fn path_to(profile: &Profile, from: Pose, to: Pose) -> Vec<Pose> {
    let mut path = retract_path(profile, from);
    let here = path.last().copied().unwrap_or(from);
    let z = here.z.max(to.z);
    let above = Pose { z, ..to };
    let lifted = Pose { z, ..here };
    path.extend(legs(here, [lifted, above, to]));
    path
}

/// `points` without the ones that repeat the point before them.
fn legs<const N: usize>(from: Pose, points: [Pose; N]) -> Vec<Pose> {
    let mut out: Vec<Pose> = Vec::new();
    let mut at = from;
    for p in points {
        if at.step_mm(&p) > 1e-9 {
            out.push(p);
            at = p;
        }
    }
    out
}

/// The jog speed of the profile, mm/s, never above [`MAX_JOG_SPEED_MM_S`].
pub fn jog_speed(profile: &Profile) -> f64 {
    profile.cell().jog_speed_mm_s.min(MAX_JOG_SPEED_MM_S)
}

/// What a move did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moved {
    pub from: Pose,
    /// Measured at the end.
    pub to: Pose,
}

/// Run `path` from the hand's pose at `speed` mm/s, each leg straight, and wait for the measured
/// hand to arrive. Every point is checked against the workspace first: a refused move does not
/// start.
pub fn follow(
    rig: &mut dyn Rig,
    profile: &Profile,
    path: &[Pose],
    speed: f64,
) -> Result<Moved, AppError> {
    let lim = Limits::from_profile(profile);
    for p in path {
        lim.check_target(p)?;
    }
    let from = rig.pose();
    let period = profile.period_s();
    let accel = speed / JOG_RAMP_S;
    let mut at = from;
    for &p in path {
        at = move_linear(rig, at, p, speed, accel, period, &mut |_| {})?;
    }
    settle(rig, profile, at)?;
    Ok(Moved {
        from,
        to: rig.pose(),
    })
}

/// Hold `target` until the measured hand is there (a real arm lags its set-points).
fn settle(rig: &mut dyn Rig, profile: &Profile, target: Pose) -> Result<(), RigError> {
    for _ in 0..(SETTLE_MAX_S / profile.period_s()) as u32 {
        if rig.pose().step_mm(&target) <= ARRIVED_MM {
            return Ok(());
        }
        rig.servo(target)?;
        rig.next_sample()?;
    }
    Ok(())
}

/// Jog the hand from where it is.
pub fn jog(rig: &mut dyn Rig, profile: &Profile, jog: Jog) -> Result<Moved, AppError> {
    let to = jog_target(rig.pose(), jog);
    follow(rig, profile, &[to], jog_speed(profile))
}

/// Move by `(dx, dy, dz)` mm in the base frame (`ffpick move --by`).
pub fn move_by(rig: &mut dyn Rig, profile: &Profile, d: [f64; 3]) -> Result<Moved, AppError> {
    let from = rig.pose();
    let to = Pose {
        x: from.x + d[0],
        y: from.y + d[1],
        z: from.z + d[2],
        ..from
    };
    follow(rig, profile, &[to], jog_speed(profile))
}

/// Retract: forget a latched fault (so a hand halted in the pile can be moved out), go straight
/// up to the approach height, then level the hand.
pub fn retract(rig: &mut dyn Rig, profile: &Profile) -> Result<Moved, AppError> {
    rig.clear_fault();
    let path = retract_path(profile, rig.pose());
    follow(rig, profile, &path, jog_speed(profile))
}

/// Go to the home pose (retracting first).
pub fn home(rig: &mut dyn Rig, profile: &Profile) -> Result<Moved, AppError> {
    let path = path_to(profile, rig.pose(), home_pose(profile));
    follow(rig, profile, &path, jog_speed(profile))
}

/// Go to [`capture_start`] at the travel speed (retracting first).
pub fn to_capture_start(rig: &mut dyn Rig, profile: &Profile) -> Result<Moved, AppError> {
    let path = path_to(profile, rig.pose(), capture_start(profile));
    follow(rig, profile, &path, profile.grasp().travel_speed_mm_s)
}

/// Open the jaws to the descent's opening.
pub fn open(rig: &mut dyn Rig, profile: &Profile) -> Result<(), AppError> {
    let g = profile.grasp();
    rig.open_to(g.open_width_mm, g.open_speed_mm_s)?;
    crate::dataset::wait_jaws(rig, profile)?;
    Ok(())
}

/// Close the jaws in force mode, as a pick does.
pub fn close(rig: &mut dyn Rig, profile: &Profile) -> Result<(), AppError> {
    let g = profile.grasp();
    rig.grip(g.close_force_n, g.close_speed_mm_s)?;
    crate::dataset::wait_jaws(rig, profile)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig::Arm;
    use crate::rigs::kinematic::KinematicRig;
    use crate::safety::Guarded;

    fn profile() -> Profile {
        Profile::load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/profiles/m6-cobotta.toml"
        ))
        .unwrap()
    }

    #[test]
    fn a_retract_goes_straight_up_then_levels() {
        let p = profile();
        let tilted = Pose {
            x: 250.0,
            y: -60.0,
            z: 5.0,
            rx: 22.0,
            ry: -3.0,
            rz: 4.0,
        };
        let path = retract_path(&p, tilted);
        assert_eq!(path.len(), 2);
        assert_eq!((path[0].x, path[0].y, path[0].z), (250.0, -60.0, 45.0));
        assert_eq!((path[0].rx, path[0].ry), (22.0, -3.0));
        assert_eq!(
            (path[1].rx, path[1].ry, path[1].rz, path[1].z),
            (0.0, 0.0, 4.0, 45.0)
        );
        // Already above and level: nothing to do.
        assert!(retract_path(&p, Pose::at(250.0, 0.0, 90.0)).is_empty());
    }

    #[test]
    fn a_jog_moves_by_its_step_and_a_refused_one_does_not_start() {
        let p = profile();
        let home = home_pose(&p);
        let mut rig = Guarded::new(KinematicRig::new(&p, home), &p);
        let m = jog(
            &mut rig,
            &p,
            Jog {
                axis: JogAxis::Z,
                amount: -10.0,
            },
        )
        .unwrap();
        assert!((m.to.z - (home.z - 10.0)).abs() < ARRIVED_MM, "{:?}", m.to);
        let m = jog(
            &mut rig,
            &p,
            Jog {
                axis: JogAxis::Rz,
                amount: 5.0,
            },
        )
        .unwrap();
        assert!((m.to.rz - 5.0).abs() < 0.1, "{:?}", m.to);
        let before = rig.pose();
        let e = move_by(&mut rig, &p, [0.0, 0.0, -500.0]).unwrap_err();
        assert!(e.to_string().contains("outside the workspace box"), "{e}");
        assert_eq!(rig.pose(), before);
        assert_eq!(
            rig.stats.refused, 0,
            "refused before any set-point went out"
        );
    }

    #[test]
    fn home_and_capture_start_follow_the_taught_geometry() {
        let p = profile()
            .edited(|r| {
                r.rig.bin.center_mm = [240.0, -50.0, 2.0];
                r.rig.bin.yaw_deg = 10.0;
                r.cell = Some(crate::profile::CellSection {
                    home_mm: Some([200.0, 0.0, 150.0]),
                    ..Default::default()
                });
            })
            .unwrap();
        assert_eq!(
            home_pose(&p),
            Pose {
                rz: 10.0,
                ..Pose::at(200.0, 0.0, 150.0)
            }
        );
        let s = capture_start(&p);
        // Half the 100 mm move back from the bin centre along the turned bin's x.
        let (sn, cs) = 10f64.to_radians().sin_cos();
        assert!(
            (s.x - (240.0 - 50.0 * cs)).abs() < 1e-9 && (s.y - (-50.0 - 50.0 * sn)).abs() < 1e-9
        );
        assert_eq!((s.z, s.rz), (47.0, 10.0));
        // Over the output bin at rest: up is not needed, across at the higher height, down.
        let over_out = Pose::at(250.0, 70.0, 60.0);
        let path = path_to(&p, over_out, s);
        assert_eq!(path.last(), Some(&s));
        assert!(path.iter().all(|q| q.z >= 47.0));
    }
}
