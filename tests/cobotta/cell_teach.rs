//! The hidden-world test: a virtual COBOTTA serves a cell W that differs from the client's
//! profile (pick bin 15 mm away and turned 4°, output bin 10 mm away, floors 5 mm lower). A
//! scripted teach through the application layer — the hand jogged to each corner as a technician
//! would, the floors found by the guarded descent — writes a profile whose bins are within 2 mm
//! and 1° of W's; then 10 tasks on W place at least 9 bolts with it and fewer with the untaught
//! profile.
//!
//! The teach runs through the virtual COBOTTA in real time (b-CAP, TK-01 over ptys), on W with an
//! empty pick bin as a technician teaches floors before filling it. The two 10-task campaigns run
//! directly on W's simulation (the same physics behind the same guard, faster than real time):
//! 20 real-time tasks would take about six minutes of CI.

use crate::common::cobotta::{SLACK_WATCHDOG_MS, cobotta_profile, serve, slack_guarded};
use crate::common::world::{bin_error, corner_touch, hidden_world, scratch};
use ffpick::app::{motion, teach};
use ffpick::campaign::{self, CampaignControl, RigFactoryError, TaskRecord};
use ffpick::hw::virtual_cobotta::Options;
use ffpick::pose::Pose;
use ffpick::profile::Profile;
use ffpick::rig::Rig;
use ffpick::safety::Guarded;
use ffpick::sim::SimRig;

/// A smaller pile than the shipped 60 bolts keeps the two campaigns short.
const PILE_BOLTS: u32 = 30;

/// Moves between taught points, mm/s (the guard's limits still hold).
const TRANSIT_MM_S: f64 = 150.0;

/// 10 tasks of campaign seed 77, 5-DoF only (no model in CI).
fn ten_tasks(p: &Profile) -> Profile {
    p.edited(|r| {
        r.campaign.estimation = false;
        r.campaign.trials = 10;
        r.campaign.seed = 77;
    })
    .unwrap()
}

/// The client's profile: the shipped COBOTTA cell with room below its typed-in floor to find the
/// real one (the teach's grown box replaces it).
fn client() -> Profile {
    ten_tasks(&cobotta_profile())
        .edited(|r| r.safety.workspace_min_mm[2] = -15.0)
        .unwrap()
}

/// Teach `client` on a virtual COBOTTA serving `world` (bins empty); the points.
fn teach_points(client: &Profile, world: &Profile) -> teach::Points {
    let sim = Box::new(SimRig::new(world).unwrap());
    let (_server, served) = serve(client, sim, Options::default(), |_| {});
    let mut rig = slack_guarded(&served, SLACK_WATCHDOG_MS);
    let tip = client.finger().tip_size_mm;
    let mut pts = teach::Points::default();
    let go = |rig: &mut dyn Rig, to: Pose| {
        let path = motion::path_to(&served, rig.pose(), to);
        motion::follow(rig, &served, &path, TRANSIT_MM_S).unwrap();
    };
    motion::close(&mut rig, &served).unwrap();
    use teach::Step::*;
    let bins = [
        (&world.rig().bin, [Corner1, Corner2, Corner3], Floor),
        (
            &world.rig().output_bin,
            [OutputCorner1, OutputCorner2, OutputCorner3],
            OutputFloor,
        ),
    ];
    for (bin, [c1, c2, c3], floor) in bins {
        for (step, (a, b)) in [(c1, (-1.0, -1.0)), (c2, (1.0, 1.0)), (c3, (1.0, -1.0))] {
            go(&mut rig, corner_touch(bin, tip, a, b));
            pts.set(step, teach::record(&mut rig, &served, step).unwrap());
        }
        // Jogged down to 10 mm above where the profile believes the floor is, then the descent.
        let believed = served.rig().bin.center_mm[2].max(served.rig().output_bin.center_mm[2]);
        let over = Pose {
            z: believed + 10.0,
            ..corner_touch(bin, tip, 0.0, 0.0)
        };
        go(&mut rig, over);
        pts.set(floor, teach::record(&mut rig, &served, floor).unwrap());
    }
    go(&mut rig, Pose::at(230.0, 0.0, 120.0));
    pts.set(Home, teach::record(&mut rig, &served, Home).unwrap());
    rig.shutdown().unwrap();
    pts
}

/// Bolts placed in the output bin (by the simulation's truth) in 10 tasks of `profile` on
/// `world`, and the tasks that placed exactly one.
fn placed(profile: &Profile, world: &Profile) -> (u32, usize) {
    let factory = {
        let (p, w) = (profile.clone(), world.clone());
        move || -> Result<Box<dyn Rig>, RigFactoryError> {
            Ok(Box::new(Guarded::new(SimRig::new(&w).unwrap(), &p)))
        }
    };
    let mut records: Vec<TaskRecord> = Vec::new();
    let opts = campaign::Options {
        jobs: 2,
        ..Default::default()
    };
    let control = CampaignControl::new();
    campaign::run(
        profile,
        None,
        &factory,
        opts,
        &control,
        &mut records,
        &|_, _| {},
    )
    .unwrap();
    for r in &records {
        eprintln!(
            "task {}: {:?} placed {:?}",
            r.index, r.outcome.end, r.outcome.placed_true
        );
    }
    let bolts = records.iter().filter_map(|r| r.outcome.placed_true).sum();
    let one = records
        .iter()
        .filter(|r| r.outcome.success() == Some(true))
        .count();
    (bolts, one)
}

#[test]
fn a_taught_hidden_cell_places_nine_of_ten_and_the_untaught_profile_fewer() {
    let client = client();
    let world = hidden_world(&client, PILE_BOLTS);
    let pts = teach_points(&client, &hidden_world(&client, 0));
    let dir = scratch("hidden-cell");
    let text = std::fs::read_to_string(&client.source).unwrap();
    let prop = teach::propose(&client, &text, &pts, true, "2026-12-24").unwrap();
    assert_eq!(prop.misfits, Vec::<String>::new());
    let out = dir.join("taught.toml");
    let taught = teach::write::save(&out, &prop.text).unwrap();
    eprintln!("{}", prop.diff);
    for (name, t, w) in [
        ("pick", &taught.rig().bin, &world.rig().bin),
        ("output", &taught.rig().output_bin, &world.rig().output_bin),
    ] {
        let (mm, deg) = bin_error(t, w);
        eprintln!("{name} bin taught {t:?} world {w:?}: {mm:.2} mm {deg:.2}°");
        assert!(mm <= 2.0 && deg <= 1.0, "{name}: {mm} mm {deg}°");
    }
    let (with, with_one) = placed(&ten_tasks(&taught), &world);
    let (without, without_one) = placed(&client, &world);
    eprintln!(
        "bolts placed in 10 tasks: taught {with} ({with_one} tasks exactly one), untaught \
         {without} ({without_one})"
    );
    assert!(with >= 9, "taught placed {with} bolts");
    assert!(without < with, "untaught {without} bolts vs taught {with}");
}
