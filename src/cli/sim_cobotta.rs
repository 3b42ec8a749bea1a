use anyhow::Context;
use ffpick::hw::virtual_cobotta::{Options, VirtualCobotta};
use ffpick::rig::Rig;
use ffpick::rigs::Backing;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Profile file (TOML).
    #[arg(long, default_value = ffpick::profile::DEFAULT_PROFILE)]
    pub profile: PathBuf,
    /// b-CAP listen address.
    #[arg(long, default_value = "127.0.0.1:5007")]
    pub listen: String,
    /// Time scale of the world: 1 is real time (what a real client expects).
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// What backs the arm: "sim" (the physics simulation) or "kinematic" (no bolts, no contacts).
    #[arg(long, default_value = "sim")]
    pub backing: String,
    /// Step the world at real-time priority (for the kinematic backing: its frames then keep
    /// time on a busy host, so a watchdog trip is the client's).
    #[arg(long)]
    pub realtime: bool,
}

/// The rig behind the virtual controller, guarded (`rigs::open_backing`).
fn backing_rig(profile: &ffpick::profile::Profile, which: &str) -> anyhow::Result<Box<dyn Rig>> {
    let backing = match which {
        "kinematic" => Backing::Kinematic,
        "sim" => Backing::Sim,
        other => anyhow::bail!("--backing must be \"sim\" or \"kinematic\", not {other:?}"),
    };
    Ok(ffpick::rigs::open_backing(profile, backing)?)
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let profile = super::load_profile(&args.profile)?;
    anyhow::ensure!(
        args.speed.is_finite() && args.speed > 0.0 && args.speed <= 100.0,
        "--speed must be in (0, 100]"
    );
    let listener = std::net::TcpListener::bind(&args.listen)
        .with_context(|| format!("listen on {}", args.listen))?;
    let rig = backing_rig(&profile, &args.backing)?;
    let server = VirtualCobotta::start(
        listener,
        rig,
        profile.period_s(),
        Options {
            speed: args.speed,
            realtime: args.realtime,
            ..Options::default()
        },
    )?;
    ffpick::hw::signals::install();
    println!("virtual COBOTTA: b-CAP on {}", server.addr());
    let links: Vec<PathBuf> = profile
        .rig()
        .cobotta
        .as_ref()
        .map(|c| c.sensor_ports.iter().map(PathBuf::from).collect())
        .unwrap_or_default();
    let ptys = server.pty_paths().clone();
    // Only the links this instance made, and only while they still lead to its ptys.
    let unlink = {
        let (ptys, links) = (ptys.clone(), links.clone());
        move || {
            for (pty, link) in ptys.iter().zip(&links) {
                ffpick::hw::pty::Pty::unlink_own(pty, link);
            }
        }
    };
    let _on_exit = ffpick::hw::signals::on_exit(unlink.clone());
    // The links' locks, held while this instance serves them.
    let mut held = Vec::new();
    for (i, pty) in ptys.iter().enumerate() {
        match links.get(i) {
            Some(link) => {
                match ffpick::hw::pty::Pty::link_at(pty, link) {
                    Ok(lock) => held.push(lock),
                    Err(e) => {
                        unlink();
                        return Err(e.into());
                    }
                }
                println!(
                    "TK-01 finger {}: {} (linked as {})",
                    i + 1,
                    pty.display(),
                    link.display()
                );
            }
            None => println!("TK-01 finger {}: {}", i + 1, pty.display()),
        }
    }
    println!("Ctrl-C to stop.");
    // Say when the world falls behind real time (at most every 5 s), so a client's watchdog
    // trip can be told from this server pausing its frames.
    let mut said = server.lateness().slips;
    let mut last_said = std::time::Instant::now();
    while !ffpick::hw::signals::stop_requested() {
        std::thread::sleep(Duration::from_millis(50));
        let late = server.lateness();
        if late.slips > said && last_said.elapsed() >= Duration::from_secs(5) {
            println!("virtual COBOTTA late: {late}");
            said = late.slips;
            last_said = std::time::Instant::now();
        }
    }
    let late = server.lateness();
    drop(server);
    unlink();
    drop(held);
    println!("virtual COBOTTA stopped; lateness: {late}");
    Ok(ExitCode::SUCCESS)
}
