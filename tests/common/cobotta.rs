//! Start-up shared by the COBOTTA tests: a virtual COBOTTA on loopback with the cobotta profile
//! pointed at it, the client rig with a watchdog slack, and the `ffpick sim-cobotta` process with
//! its pty links.

use ffpick::hw::CobottaRig;
use ffpick::hw::virtual_cobotta::{FaultPlan, Options, VirtualCobotta};
use ffpick::profile::{Profile, RawProfile};
use ffpick::rig::Rig;
use ffpick::rigs::kinematic::KinematicRig;
use ffpick::safety::{Guarded, Limits};
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// A shared 2-core CI machine deschedules threads for tens of ms; the profile's 20 ms watchdog is
/// tested on its own (src/safety.rs and the backstop test in cobotta_virtual.rs), here it must not
/// pre-empt the faults. Profiles refuse more than 50 ms, so the slack is given to the rig and
/// the guard directly.
pub const SLACK_WATCHDOG_MS: f64 = 1000.0;

/// The shipped cobotta profile, as the CLI tests read it (path relative to the crate).
pub fn cobotta_profile() -> Profile {
    Profile::load("profiles/m6-cobotta.toml").unwrap()
}

/// [`serve`] the cobotta profile from the physics-free arm at its home pose, misbehaving as
/// `faults` says.
pub fn serve_kinematic(
    faults: FaultPlan,
    edit: impl FnOnce(&mut RawProfile),
) -> (VirtualCobotta, Profile) {
    let base = cobotta_profile();
    let arm = Box::new(KinematicRig::new(&base, KinematicRig::home(&base)));
    let options = Options {
        faults,
        ..Options::default()
    };
    serve(&base, arm, options, edit)
}

/// Start a virtual COBOTTA backed by `backing` and point a copy of `base` at it (its b-CAP
/// address and both TK-01 ptys); `edit` changes the copy further.
pub fn serve(
    base: &Profile,
    backing: Box<dyn Rig>,
    options: Options,
    edit: impl FnOnce(&mut RawProfile),
) -> (VirtualCobotta, Profile) {
    let server = VirtualCobotta::start(
        TcpListener::bind("127.0.0.1:0").unwrap(),
        backing,
        base.period_s(),
        options,
    )
    .unwrap();
    let addr = server.addr().to_string();
    let ports = server.pty_paths().clone();
    let profile = base
        .edited(|raw| {
            let c = raw.rig.cobotta.as_mut().unwrap();
            c.bcap_addr = addr;
            c.sensor_ports = [
                ports[0].display().to_string(),
                ports[1].display().to_string(),
            ];
            edit(raw);
        })
        .unwrap();
    (server, profile)
}

/// The client rig with `watchdog_ms` on its own sensor watchdog and the guard's, the profile's
/// other safety limits unchanged.
pub fn slack_guarded(profile: &Profile, watchdog_ms: f64) -> Guarded<CobottaRig> {
    Guarded::with_limits(
        CobottaRig::connect_with(profile, watchdog_ms).unwrap(),
        Limits {
            watchdog_ms,
            ..Limits::from_profile(profile)
        },
    )
}

/// The cobotta profile's text with its TK-01 links moved into `dir`, written to
/// `dir/cobotta.toml`: the text, its path and the two link paths.
pub fn profile_with_links(dir: &Path) -> (String, PathBuf, [PathBuf; 2]) {
    let links = [dir.join("tk01-1"), dir.join("tk01-2")];
    let text = std::fs::read_to_string("profiles/m6-cobotta.toml")
        .unwrap()
        .replace("/tmp/ffpick-tk01-1", &links[0].display().to_string())
        .replace("/tmp/ffpick-tk01-2", &links[1].display().to_string());
    let path = dir.join("cobotta.toml");
    std::fs::write(&path, &text).unwrap();
    (text, path, links)
}

/// `ffpick sim-cobotta --backing kinematic` on an ephemeral port, stdout piped.
pub fn spawn_sim_cobotta(profile: &Path, stderr: Stdio) -> Child {
    Command::new(env!("CARGO_BIN_EXE_ffpick"))
        .args([
            "sim-cobotta",
            "--backing",
            "kinematic",
            "--listen",
            "127.0.0.1:0",
        ])
        .arg("--profile")
        .arg(profile)
        .stdout(Stdio::piped())
        .stderr(stderr)
        .spawn()
        .unwrap()
}
