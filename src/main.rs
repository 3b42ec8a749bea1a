//! The `ffpick` command line. Library modules use thiserror; anyhow lives only here and in `cli`.

mod cli;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// Vision-sensorless bin picking of small bolts with compliant F-Fingers read by TK-01 proximity
/// sensors: teach-and-run TUI, physics simulation (rapier3d) and DENSO COBOTTA rig.
#[derive(Debug, Parser)]
#[command(name = "ffpick", version, about, long_about = None)]
struct Cli {
    /// Profile for the TUI when no subcommand is given.
    #[arg(long, default_value = ffpick::profile::DEFAULT_PROFILE)]
    profile: PathBuf,
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Open the teach-and-run terminal UI (the default).
    Tui(cli::tui::Args),
    /// Validate a profile and print it fully resolved.
    Check(cli::check::Args),
    /// Capture labelled move-and-stop samples into a dataset.
    Capture(cli::capture::Args),
    /// Manage datasets (add a campaign's picks).
    Dataset(cli::dataset::Args),
    /// Train the bolt-count SVM on a dataset and report its accuracy.
    Train(cli::train::Args),
    /// Classify one recorded move-and-stop trace with a model.
    Estimate(cli::estimate::Args),
    /// Run an N-trial pick campaign (paper Table II).
    Campaign(cli::campaign::Args),
    /// Re-run a simulated campaign from its record and check every task.
    Replay(cli::replay::Args),
    /// Print a campaign record's summary and draw its charts.
    Report(cli::report::Args),
    /// Compare two campaign records of the same tasks pair by pair (McNemar, paired bootstrap).
    Compare(cli::compare::Args),
    /// Search the control gains, d_ref, tolerances and the grasp threshold on simulated campaigns.
    Tune(cli::tune::Args),
    /// Measure control, estimation, simulation and campaign speed on this machine.
    Bench(cli::bench::Args),
    /// Run one simulated move-and-stop or blind pick and write its trace.
    Sim(cli::sim::Args),
    /// Sensor check: live TK-01 readout, rests, noise, saturation, frame rate; `--tare` writes them.
    Sensors(cli::sensors::Args),
    /// Identify the finger (t1, t2, d stiffness, t2 damping) and write a new profile.
    Identify(cli::identify::Args),
    /// Move the arm once: home, retract, by dx,dy,dz, open or close the jaws.
    Move(cli::motion::Args),
    /// Teach the cell from the arm (bin corners, floors, home, workspace) into a new profile.
    Teach(cli::teach::Args),
    /// Serve a virtual COBOTTA (b-CAP + TK-01 pseudo-terminals) backed by the simulation.
    SimCobotta(cli::sim_cobotta::Args),
    /// Check a real cell: controller, b-CAP session, arm, gripper, TK-01 ports and frames, reach.
    Doctor(cli::doctor::Args),
    /// Run the same tasks directly on the simulation and through the virtual COBOTTA (scored from
    /// its truth) and print both, task by task.
    VsDirect(cli::vs_direct::Args),
}

fn main() -> ExitCode {
    // Die quietly on a closed pipe (`ffpick check P | head`) instead of panicking in println!.
    // SAFETY: restoring the default disposition of SIGPIPE before any thread exists.
    unsafe {
        let _ = nix::sys::signal::signal(
            nix::sys::signal::Signal::SIGPIPE,
            nix::sys::signal::SigHandler::SigDfl,
        );
    }
    let cli = Cli::parse();
    cli::logging::init();
    let command = cli.command.unwrap_or(Command::Tui(cli::tui::Args {
        profile: cli.profile,
    }));
    let result = match command {
        Command::Tui(a) => cli::tui::run(a),
        Command::Check(a) => cli::check::run(a),
        Command::Capture(a) => cli::capture::run(a),
        Command::Dataset(a) => cli::dataset::run(a),
        Command::Train(a) => cli::train::run(a),
        Command::Estimate(a) => cli::estimate::run(a),
        Command::Campaign(a) => cli::campaign::run(a),
        Command::Replay(a) => cli::replay::run(a),
        Command::Report(a) => cli::report::run(a),
        Command::Compare(a) => cli::compare::run(a),
        Command::Bench(a) => cli::bench::run(a),
        Command::Tune(a) => cli::tune::run(a),
        Command::Sim(a) => cli::sim::run(a),
        Command::SimCobotta(a) => cli::sim_cobotta::run(a),
        Command::Sensors(a) => cli::sensors::run(a),
        Command::Identify(a) => cli::identify::run(a),
        Command::Doctor(a) => cli::doctor::run(a),
        Command::VsDirect(a) => cli::vs_direct::run(a),
        Command::Move(a) => cli::motion::run(a),
        Command::Teach(a) => cli::teach::run(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("ffpick: {e:#}");
            ExitCode::FAILURE
        }
    }
}
