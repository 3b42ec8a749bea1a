//! The COBOTTA session: the exact b-CAP call sequence of the DENSO manuals, and the fixed transform
//! between ffpick's hand pose and the controller's tool pose.
//!
//! Pose mapping: ffpick's hand frame has z up with the fingers hanging down, so its identity is
//! "gripper vertical". The COBOTTA reports the tool flange with z pointing out of the flange, i.e.
//! down when the gripper is vertical (rx = 180° in its Rz·Ry·Rx angles). The two frames differ by a
//! half turn about the tool x axis: `R_cobotta = R_ffpick · Rx(180°)`, positions identical (the
//! tool point is set on the controller). The map is its own inverse.

use super::bcap::{BcapClient, BcapError, Func, Variant};
use crate::pose::Pose;
use nalgebra::{Isometry3, UnitQuaternion};
use std::time::{Duration, Instant};

/// `Service_Start` option: the controller halts the arm if no packet arrives for 400 ms.
pub const SERVICE_OPTIONS: &str = ",WDT=400,InvokeTimeout=180000";
pub const PROVIDER: &str = "CaoProv.DENSO.VRC";
/// slvChangeMode argument: pose (P) type, overwrite mode.
pub const SLAVE_POSE_OVERWRITE: i32 = 0x201;
/// The controller's fixed slave cycle.
pub const SLAVE_CYCLE: Duration = Duration::from_millis(8);

/// The electric gripper: HandMoveA speed 100 % and HandMoveH force 100 % (assumption); the real
/// rig scales its commands by these and the virtual controller its jaws.
pub const HAND_MAX_SPEED_MM_S: f64 = 100.0;
pub const HAND_MAX_FORCE_N: f64 = 20.0;
/// Jaw stroke of the electric gripper, mm (assumption, used as the fully open width).
pub const JAW_STROKE_MM: f64 = 30.0;

fn flip() -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0)
}

/// ffpick hand pose → COBOTTA tool pose (x, y, z mm; rx, ry, rz degrees).
pub fn to_cobotta(p: &Pose) -> Pose {
    let iso = p.to_isometry();
    Pose::from_isometry(&Isometry3::from_parts(
        iso.translation,
        iso.rotation * flip(),
    ))
}

/// COBOTTA tool pose → ffpick hand pose.
pub fn from_cobotta(p: &Pose) -> Pose {
    to_cobotta(p)
}

/// A COBOTTA pose with its figure (arm configuration) as the controller's 7-vector.
pub fn pose7(p: &Pose, fig: i32) -> Vec<f64> {
    vec![p.x, p.y, p.z, p.rx, p.ry, p.rz, fig as f64]
}

/// Parse a 7-vector (x, y, z, rx, ry, rz, fig).
pub fn parse_pose7(v: &Variant) -> Option<(Pose, i32)> {
    let a = v.as_f64_vec()?;
    match a.get(6) {
        Some(fig) if fig.is_finite() => Some((Pose::from_slice(&a)?, *fig as i32)),
        _ => None,
    }
}

/// The `@P P(...)` pose string of Robot_Move.
pub fn move_string(p: &Pose, fig: i32) -> String {
    format!(
        "@P P({:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{fig})",
        p.x, p.y, p.z, p.rx, p.ry, p.rz
    )
}

/// An open session: controller and robot handles over one b-CAP connection.
pub struct Session {
    pub client: BcapClient,
    addr: String,
    controller_host: String,
    ctrl: Variant,
    robot: Variant,
    /// Figure of the arm at connect; kept for every pose we send.
    pub fig: i32,
    armed: bool,
    slave: bool,
}

fn reply_err(call: &str, what: &str) -> BcapError {
    BcapError::BadReply {
        call: call.to_string(),
        reason: format!("unexpected reply: {}", crate::fsio::quote(what)),
    }
}

impl Session {
    /// Service_Start … CurPos: connect, take the arm, motors on, set the external speed. Replies
    /// are due within `timeout`; keep-alives stretch a call to at most 10 × `timeout`.
    pub fn open(
        addr: &str,
        controller_host: &str,
        timeout: Duration,
        ext_speed_pct: [f64; 3],
    ) -> Result<Session, BcapError> {
        Self::open_capped(addr, controller_host, timeout, timeout * 10, ext_speed_pct)
    }

    /// [`Session::open`] with keep-alives capped at `keepalive_cap` per call.
    pub fn open_capped(
        addr: &str,
        controller_host: &str,
        timeout: Duration,
        keepalive_cap: Duration,
        ext_speed_pct: [f64; 3],
    ) -> Result<Session, BcapError> {
        let mut client = BcapClient::connect_capped(addr, timeout, keepalive_cap)?;
        let (ctrl, robot) = open_handles(&mut client, controller_host)?;
        let mut s = Session {
            client,
            addr: addr.to_string(),
            controller_host: controller_host.to_string(),
            ctrl,
            robot,
            fig: -1,
            armed: false,
            slave: false,
        };
        // Clears an earlier error stop; only firmware ≥ 2.8 knows it, so a refusal is not fatal.
        if let Err(e) = s.controller_execute("ManualResetPreparation", Variant::bstr("")) {
            if e.link_dead() {
                return Err(e);
            }
            tracing::warn!("ManualResetPreparation refused (firmware < 2.8?): {e}");
        }
        let r = (|| {
            s.robot_execute("TakeArm", Variant::I4Array(vec![0, 0]))?;
            s.armed = true;
            s.robot_execute("Motor", Variant::I4Array(vec![1, 0]))?;
            s.robot_execute(
                "ExtSpeed",
                Variant::R4Array(ext_speed_pct.iter().map(|v| *v as f32).collect()),
            )?;
            let (_, fig) = s.cur_pos()?;
            s.fig = fig;
            Ok(())
        })();
        match r {
            Ok(()) => Ok(s),
            Err(e) => {
                s.teardown();
                Err(e)
            }
        }
    }

    pub fn robot_execute(&mut self, cmd: &str, param: Variant) -> Result<Vec<Variant>, BcapError> {
        self.client.call(
            Func::RobotExecute,
            &format!("{cmd:?}"),
            vec![self.robot.clone(), Variant::bstr(cmd), param],
        )
    }

    pub fn controller_execute(
        &mut self,
        cmd: &str,
        param: Variant,
    ) -> Result<Vec<Variant>, BcapError> {
        self.client.call(
            Func::ControllerExecute,
            &format!("{cmd:?}"),
            vec![self.ctrl.clone(), Variant::bstr(cmd), param],
        )
    }

    /// Current tool pose in the COBOTTA's own convention, with its figure.
    pub fn cur_pos(&mut self) -> Result<(Pose, i32), BcapError> {
        let r = self.robot_execute("CurPos", Variant::bstr(""))?;
        r.first()
            .and_then(parse_pose7)
            .ok_or_else(|| reply_err("Robot_Execute \"CurPos\"", "not a 7-vector"))
    }

    /// Current hand pose in ffpick's convention.
    pub fn hand_pose(&mut self) -> Result<Pose, BcapError> {
        Ok(from_cobotta(&self.cur_pos()?.0))
    }

    /// A blocking linear move (comp = 2) to an ffpick hand pose; the controller answers with
    /// S_EXECUTING keep-alives until it arrives.
    pub fn move_linear(&mut self, hand: &Pose) -> Result<(), BcapError> {
        let target = move_string(&to_cobotta(hand), self.fig);
        self.client.call(
            Func::RobotMove,
            "",
            vec![
                self.robot.clone(),
                Variant::I4(2),
                Variant::Bstr(target),
                Variant::bstr(""),
            ],
        )?;
        Ok(())
    }

    pub fn enter_slave(&mut self) -> Result<(), BcapError> {
        self.robot_execute("slvChangeMode", Variant::I4(SLAVE_POSE_OVERWRITE))?;
        self.slave = true;
        Ok(())
    }

    pub fn leave_slave(&mut self) -> Result<(), BcapError> {
        self.slave = false;
        self.robot_execute("slvChangeMode", Variant::I4(0))?;
        Ok(())
    }

    /// One slave-mode set-point (ffpick hand pose); returns the measured hand pose if the
    /// controller reports one. A reported pose that is not seven finite numbers is an error:
    /// the arm's state is unknown, so nothing may move on it.
    pub fn slv_move(&mut self, hand: &Pose) -> Result<Option<Pose>, BcapError> {
        let r = self.robot_execute(
            "slvMove",
            Variant::R8Array(pose7(&to_cobotta(hand), self.fig)),
        )?;
        match r.first() {
            None | Some(Variant::Empty) => Ok(None),
            Some(v) => parse_pose7(v)
                .map(|(p, _)| Some(from_cobotta(&p)))
                .ok_or_else(|| BcapError::BadReply {
                    call: "Robot_Execute \"slvMove\"".into(),
                    reason: format!(
                        "reported pose is not 7 finite numbers: {}",
                        crate::fsio::quote(&format!("{v:?}"))
                    ),
                }),
        }
    }

    pub fn halt(&mut self) -> Result<(), BcapError> {
        self.client.call(
            Func::RobotHalt,
            "",
            vec![self.robot.clone(), Variant::bstr("")],
        )?;
        Ok(())
    }

    /// Halt the arm whatever state the link is in: Robot_Halt on this connection while it is
    /// usable; otherwise (or when that fails on the link) close it and halt over a fresh one,
    /// all within `budget`.
    pub fn emergency_halt(&mut self, budget: Duration) -> Result<(), BcapError> {
        let deadline = Instant::now() + budget;
        if self.client.broken().is_none() {
            self.client.set_outer_deadline(Some(deadline));
            let r = self.halt();
            self.client.set_outer_deadline(None);
            match r {
                Ok(()) => return Ok(()),
                Err(e) if !e.link_dead() => return Err(e),
                Err(e) => tracing::error!("COBOTTA: Robot_Halt on the session failed: {e}"),
            }
        }
        self.client.close();
        let left = deadline.saturating_duration_since(Instant::now());
        halt_on_fresh_connection(
            &self.addr,
            &self.controller_host,
            self.client.timeout(),
            left,
        )
    }

    /// HandMoveA: jaws to `width_mm` at `speed_pct` (position mode).
    pub fn hand_move_a(&mut self, width_mm: f64, speed_pct: f64) -> Result<(), BcapError> {
        self.controller_execute(
            "HandMoveA",
            Variant::VariantArray(vec![
                Variant::R8(width_mm),
                Variant::I4(speed_pct.round().clamp(1.0, 100.0) as i32),
            ]),
        )?;
        Ok(())
    }

    /// HandMoveH: grip with `force_pct` of the maximum force, closing (`true`) or opening.
    pub fn hand_move_h(&mut self, force_pct: f64, close: bool) -> Result<(), BcapError> {
        self.controller_execute(
            "HandMoveH",
            Variant::VariantArray(vec![
                Variant::I4(force_pct.round().clamp(1.0, 100.0) as i32),
                Variant::Bool(close),
            ]),
        )?;
        Ok(())
    }

    pub fn hand_cur_pos(&mut self) -> Result<f64, BcapError> {
        let r = self.controller_execute("HandCurPos", Variant::bstr(""))?;
        r.first()
            .and_then(Variant::as_f64)
            .ok_or_else(|| reply_err("Controller_Execute \"HandCurPos\"", "not a number"))
    }

    /// Best-effort orderly end: leave slave mode, motors off, give the arm back, release,
    /// disconnect, stop the service. Stops early once the link is dead; returns the first error.
    pub fn teardown(&mut self) -> Option<BcapError> {
        let mut first: Option<BcapError> = None;
        let note = |r: Result<(), BcapError>, first: &mut Option<BcapError>| -> bool {
            match r {
                Ok(()) => true,
                Err(e) => {
                    let dead = e.link_dead();
                    tracing::warn!("teardown: {e}");
                    first.get_or_insert(e);
                    !dead
                }
            }
        };
        let ok = !self.slave || note(self.leave_slave(), &mut first);
        let ok = ok
            && (!self.armed
                || (note(
                    self.robot_execute("Motor", Variant::I4Array(vec![0, 0]))
                        .map(|_| ()),
                    &mut first,
                ) && note(
                    self.robot_execute("GiveArm", Variant::bstr("")).map(|_| ()),
                    &mut first,
                )));
        self.armed = false;
        let robot = self.robot.clone();
        let ok = ok
            && note(
                self.client
                    .call(Func::RobotRelease, "", vec![robot])
                    .map(|_| ()),
                &mut first,
            );
        let ctrl = self.ctrl.clone();
        let ok = ok
            && note(
                self.client
                    .call(Func::ControllerDisconnect, "", vec![ctrl])
                    .map(|_| ()),
                &mut first,
            );
        if ok {
            note(
                self.client.call(Func::ServiceStop, "", vec![]).map(|_| ()),
                &mut first,
            );
        }
        self.client.close();
        first
    }
}

/// Service_Start, Controller_Connect and Controller_GetRobot: the controller's and the arm's
/// handles, each the integer first value of its reply.
pub(super) fn open_handles(
    c: &mut BcapClient,
    controller_host: &str,
) -> Result<(Variant, Variant), BcapError> {
    c.call(Func::ServiceStart, "", vec![Variant::bstr(SERVICE_OPTIONS)])?;
    let handle = |reply: Vec<Variant>, call: &str, what: &str| {
        reply
            .into_iter()
            .next()
            .filter(|v| v.as_i32().is_some())
            .ok_or_else(|| reply_err(call, what))
    };
    let connect = vec![
        Variant::bstr(""),
        Variant::bstr(PROVIDER),
        Variant::bstr(controller_host),
        Variant::bstr(""),
    ];
    let ctrl = handle(
        c.call(Func::ControllerConnect, "", connect)?,
        "Controller_Connect",
        "no controller handle",
    )?;
    let arm = vec![ctrl.clone(), Variant::bstr("Arm"), Variant::bstr("")];
    let robot = handle(
        c.call(Func::ControllerGetRobot, "", arm)?,
        "Controller_GetRobot",
        "no robot handle",
    )?;
    Ok((ctrl, robot))
}

/// Robot_Halt over a new connection, for when a session's own link is wedged: Service_Start,
/// Controller_Connect, Controller_GetRobot, Robot_Halt, then release and disconnect; the whole
/// sequence within `budget`. The session's link must be closed first: a controller serves one
/// client at a time.
pub fn halt_on_fresh_connection(
    addr: &str,
    controller_host: &str,
    timeout: Duration,
    budget: Duration,
) -> Result<(), BcapError> {
    let deadline = Instant::now() + budget;
    let fail = |call: &str| BcapError::Timeout {
        call: format!("{call} (emergency halt on a fresh connection)"),
        ms: budget.as_millis() as u64,
    };
    if budget.is_zero() {
        return Err(fail("Robot_Halt"));
    }
    let mut c = BcapClient::connect(addr, timeout.min(budget))?;
    c.set_outer_deadline(Some(deadline));
    let (ctrl, robot) = open_handles(&mut c, controller_host)?;
    let halted = c.call(Func::RobotHalt, "", vec![robot.clone(), Variant::bstr("")]);
    // Tidy up, best effort: the halt is what matters.
    let _ = c
        .call(Func::RobotRelease, "", vec![robot])
        .and_then(|_| c.call(Func::ControllerDisconnect, "", vec![ctrl]))
        .and_then(|_| c.call(Func::ServiceStop, "", vec![]));
    c.close();
    halted.map(|_| ())
}
