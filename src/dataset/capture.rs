//! One labelled sample on any rig: stage the grasp (simulated rigs), then the profile's
//! move-and-stop. On the real rig the technician places the bolts; the CLI asks for that and
//! then calls [`record_move_stop`].

use crate::motion::move_linear;
use crate::movestop::move_and_stop;
use crate::profile::Profile;
use crate::rig::{GraspPose, Rig, RigError};
use crate::trace::Trace;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CaptureError {
    #[error("count {0} is not a class (0, 1 or 2)")]
    BadCount(u32),
    /// The rig cannot stage grasps: a person has to place the bolts.
    #[error("this rig cannot stage grasps; place the bolts by hand and record the move-and-stop")]
    NeedsTechnician,
    /// A picked sample on a rig without ground truth, and no one asked to count the bolts.
    #[error(
        "picked samples on a rig without ground truth need the technician's count at each pick"
    )]
    NeedsCount,
    /// The rig knows what it holds (simulation) and it is not what was staged: the sample
    /// would be mislabelled, so it is not returned.
    #[error("staged {staged} bolt(s) but {held} held after the move-and-stop; sample discarded")]
    NotHeld { staged: u32, held: u32 },
    #[error("the gripper did not settle within 5 s")]
    GripperStuck,
    #[error(transparent)]
    Rig(RigError),
    #[error(transparent)]
    Dataset(super::DatasetError),
    /// The blind pick of a pick capture failed.
    #[error("pick: {0}")]
    Pipeline(String),
}

impl From<RigError> for CaptureError {
    fn from(e: RigError) -> CaptureError {
        match e {
            RigError::Unsupported(_) => CaptureError::NeedsTechnician,
            e => CaptureError::Rig(e),
        }
    }
}

/// Stage `count` bolts in `pose` (default pose 1; classes 0 and 2 ignore or vary it as the rig
/// sees fit) and record the move-and-stop. A rig with ground truth must still hold `count` bolts
/// at the end, or the sample is refused ([`CaptureError::NotHeld`]).
pub fn capture_one(
    rig: &mut dyn Rig,
    profile: &Profile,
    count: u32,
    pose: Option<GraspPose>,
) -> Result<Trace, CaptureError> {
    if count > 2 {
        return Err(CaptureError::BadCount(count));
    }
    rig.stage_grasp(count, pose.unwrap_or(GraspPose::HeadHorizontal))?;
    let trace = record_move_stop(rig, profile)?;
    if let Some(truth) = rig.ground_truth()
        && truth.held != count
    {
        return Err(CaptureError::NotHeld {
            staged: count,
            held: truth.held,
        });
    }
    Ok(trace)
}

/// The profile's move-and-stop from where the hand is now, via [`move_and_stop`].
pub fn record_move_stop(rig: &mut dyn Rig, profile: &Profile) -> Result<Trace, CaptureError> {
    let start = rig.pose();
    let (trace, _end) = move_and_stop(
        rig,
        profile.move_stop(),
        start,
        profile.period_s(),
        &mut |_| {},
    )?;
    Ok(trace)
}

/// Advance samples until the jaws stop (at most 5 s of rig time).
pub fn wait_jaws(rig: &mut dyn Rig, profile: &Profile) -> Result<(), CaptureError> {
    for _ in 0..(5.0 / profile.period_s()) as u32 {
        if !rig.jaws_busy() {
            return Ok(());
        }
        rig.next_sample()?;
    }
    Err(CaptureError::GripperStuck)
}

/// Real rig: the technician has placed the bolts between the open fingers. Close on them, record
/// the move-and-stop, come back at ≤ 100 mm/s and open again.
pub fn technician_sample(rig: &mut dyn Rig, profile: &Profile) -> Result<Trace, CaptureError> {
    let g = profile.grasp();
    rig.grip(g.close_force_n, g.close_speed_mm_s)?;
    wait_jaws(rig, profile)?;
    let start = rig.pose();
    let trace = record_move_stop(rig, profile)?;
    let m = profile.move_stop();
    let here = rig.pose();
    move_linear(
        rig,
        here,
        start,
        m.speed_mm_s.min(100.0),
        m.accel_mm_s2,
        profile.period_s(),
        &mut |_| {},
    )?;
    rig.open_to(g.open_width_mm, g.close_speed_mm_s)?;
    wait_jaws(rig, profile)?;
    Ok(trace)
}
