//! The b-CAP subset the virtual COBOTTA answers: one request in, one HRESULT and reply out.

use super::{MOVE_ACCEL_MM_S2, MOVE_SPEED_MM_S, Plan, SlaveTarget, State};
use crate::hw::bcap::codec::{Packet, Variant};
use crate::hw::bcap::{E_INVALID_STATE, E_INVALIDARG, E_NOTIMPL, Func, S_OK};
use crate::hw::cobotta::{
    HAND_MAX_FORCE_N, HAND_MAX_SPEED_MM_S, JAW_STROKE_MM, from_cobotta, pose7, to_cobotta,
};
use crate::pose::Pose;
use crate::trapezoid::Trapezoid;

pub(super) fn call_name(req: &Packet) -> String {
    let f = Func::from_id(req.id).map(|f| f.name()).unwrap_or("unknown");
    match Func::from_id(req.id) {
        Some(Func::RobotExecute | Func::ControllerExecute) => {
            let cmd = req.args.get(1).and_then(Variant::as_str).unwrap_or("?");
            format!("{f} {cmd:?}")
        }
        _ => f.to_string(),
    }
}

fn cur_pos(s: &State) -> Variant {
    Variant::R8Array(pose7(&to_cobotta(&s.rig.pose()), 5))
}

pub(super) fn dispatch(s: &mut State, req: &Packet) -> (i32, Vec<Variant>) {
    let Some(f) = Func::from_id(req.id) else {
        return (E_NOTIMPL, vec![]);
    };
    let arg = |i: usize| req.args.get(i);
    match f {
        Func::ServiceStart
        | Func::ServiceStop
        | Func::ControllerDisconnect
        | Func::RobotRelease => (S_OK, vec![]),
        Func::ControllerConnect => (S_OK, vec![Variant::I4(1)]),
        Func::ControllerGetRobot => (S_OK, vec![Variant::I4(2)]),
        Func::RobotHalt => {
            s.halt("Robot_Halt");
            s.slave = false;
            (S_OK, vec![])
        }
        Func::RobotMove => {
            let target = arg(2).and_then(Variant::as_str).and_then(parse_move);
            match target {
                None => (E_INVALIDARG, vec![]),
                // Out of the arm's reach: the controller refuses the move instead of planning a
                // path that never ends.
                Some(p) if !in_reach(&p) => (E_INVALIDARG, vec![]),
                Some(_) if !(s.motor && s.armed) || s.error_stop => (E_INVALID_STATE, vec![]),
                Some(p) => {
                    let from = s.rig.pose();
                    let to = from_cobotta(&p);
                    let dist = from.step_mm(&to);
                    let v = MOVE_SPEED_MM_S * s.ext_speed / 100.0;
                    s.plan = Some(Plan {
                        from,
                        to,
                        profile: Trapezoid::new(dist, v, MOVE_ACCEL_MM_S2),
                        dist,
                        t: 0.0,
                    });
                    (S_OK, vec![])
                }
            }
        }
        Func::ControllerExecute => {
            let cmd = arg(1).and_then(Variant::as_str).unwrap_or("");
            let param = arg(2).cloned().unwrap_or(Variant::Empty);
            let nums = param.as_f64_vec().unwrap_or_default();
            match cmd {
                "ManualResetPreparation" => {
                    s.error_stop = false;
                    (S_OK, vec![])
                }
                "HandMoveA" if nums.len() == 2 => {
                    let speed = HAND_MAX_SPEED_MM_S * nums[1] / 100.0;
                    match s.rig.open_to(nums[0], speed) {
                        Ok(()) => (S_OK, vec![]),
                        Err(_) => (E_INVALIDARG, vec![]),
                    }
                }
                "HandMoveH" if nums.len() == 2 => {
                    let force = HAND_MAX_FORCE_N * nums[0] / 100.0;
                    let r = if nums[1] != 0.0 {
                        s.rig.grip(force, HAND_MAX_SPEED_MM_S * 0.2)
                    } else {
                        s.rig.open_to(JAW_STROKE_MM, HAND_MAX_SPEED_MM_S * 0.2)
                    };
                    match r {
                        Ok(()) => (S_OK, vec![]),
                        Err(_) => (E_INVALIDARG, vec![]),
                    }
                }
                "HandCurPos" => (S_OK, vec![Variant::R8(s.rig.jaw_width())]),
                "HandBusyState" => (S_OK, vec![Variant::Bool(s.rig.jaws_busy())]),
                _ => (E_INVALIDARG, vec![]),
            }
        }
        Func::RobotExecute => {
            let cmd = arg(1).and_then(Variant::as_str).unwrap_or("");
            let param = arg(2).cloned().unwrap_or(Variant::Empty);
            let nums = param.as_f64_vec();
            match cmd {
                "TakeArm" => {
                    s.armed = true;
                    (S_OK, vec![])
                }
                "GiveArm" => {
                    s.armed = false;
                    (S_OK, vec![])
                }
                "Motor" => {
                    let on = nums.and_then(|v| v.first().copied()).unwrap_or(0.0) != 0.0;
                    if !on && (s.slave || s.plan.is_some()) {
                        s.halt("motor off");
                        s.slave = false;
                    }
                    s.motor = on && s.armed;
                    if on && !s.armed {
                        (E_INVALID_STATE, vec![])
                    } else {
                        (S_OK, vec![])
                    }
                }
                "ExtSpeed" => match nums.and_then(|v| v.first().copied()) {
                    Some(v) if (0.0..=100.0).contains(&v) && v > 0.0 => {
                        s.ext_speed = v;
                        (S_OK, vec![])
                    }
                    _ => (E_INVALIDARG, vec![]),
                },
                "CurPos" => (S_OK, vec![cur_pos(s)]),
                "slvChangeMode" => match param.as_i32() {
                    Some(0) => {
                        s.slave = false;
                        s.setpoint = None;
                        (S_OK, vec![])
                    }
                    Some(0x201) if s.motor && s.armed && !s.error_stop => {
                        s.slave = true;
                        s.setpoint = None;
                        (S_OK, vec![])
                    }
                    Some(0x201) => (E_INVALID_STATE, vec![]),
                    _ => (E_INVALIDARG, vec![]),
                },
                "slvMove" => {
                    if !s.slave || s.error_stop {
                        return (E_INVALID_STATE, vec![]);
                    }
                    let target = nums
                        .filter(|v| v.len() == 7 && v[6].is_finite())
                        .and_then(|v| Pose::from_slice(&v));
                    match target {
                        Some(p) => {
                            let now = s.samples as f64 * s.period_s;
                            let from = s
                                .setpoint
                                .map(|sp| sp.at_time(now))
                                .unwrap_or_else(|| s.rig.pose());
                            s.setpoint = Some(SlaveTarget {
                                from,
                                to: from_cobotta(&p),
                                at: now,
                            });
                            (S_OK, vec![cur_pos(s)])
                        }
                        _ => (E_INVALIDARG, vec![]),
                    }
                }
                _ => (E_INVALIDARG, vec![]),
            }
        }
    }
}

/// Inside the COBOTTA's reach box (its angles are any finite number).
fn in_reach(p: &Pose) -> bool {
    let (lo, hi) = crate::profile::REACH_BOX_MM;
    p.within(&lo, &hi)
}

/// Parse `@P P(x,y,z,rx,ry,rz,fig)` (also `P(...)`).
pub fn parse_move(s: &str) -> Option<Pose> {
    let s = s.trim();
    let s = s.strip_prefix("@P").unwrap_or(s).trim();
    let inner = s.strip_prefix("P(")?.strip_suffix(')')?;
    let v: Vec<f64> = inner
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .ok()?;
    if v.iter().any(|x| !x.is_finite()) {
        return None;
    }
    Pose::from_slice(&v)
}
