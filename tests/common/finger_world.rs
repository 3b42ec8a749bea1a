//! Worlds whose finger and sensors differ from what the client's profile says (issue 41): the
//! simulation built from a hidden "world" profile, the pipeline from the client's, and the
//! identification and sensor check run on that world.

use ffpick::app::identify::{self, IdentifyTraces};
use ffpick::identify::Identification;
use ffpick::identify::rest::RestReport;
use ffpick::profile::{ChannelOffsets, Profile, SensorOffsets, SheetSection};
use ffpick::rig::Rig;

/// A shipped profile with an empty bin (identification needs no pile, and settles none).
pub fn empty_bin(name: &str) -> Profile {
    super::profile(name)
        .edited(|r| r.rig.sim.as_mut().unwrap().bolts = 0)
        .unwrap()
}

/// Every stiffness and damping of `s` scaled by `k`.
pub fn scaled(s: &SheetSection, k: f64) -> SheetSection {
    SheetSection {
        t1_stiffness_nm_per_rad: s.t1_stiffness_nm_per_rad * k,
        t1_damping_nms_per_rad: s.t1_damping_nms_per_rad * k.sqrt(),
        t2_stiffness_nm_per_rad: s.t2_stiffness_nm_per_rad * k,
        t2_damping_nms_per_rad: s.t2_damping_nms_per_rad * k.sqrt(),
        d_stiffness_n_per_m: s.d_stiffness_n_per_m * k,
        d_damping_ns_per_m: s.d_damping_ns_per_m * k.sqrt(),
    }
}

/// The hidden world: the client's finger `stiff`× as stiff (damping ×√stiff, the same
/// damping ratio), sensor rests of 0.55 and 0.90 mm and a 0.4° t1 offset on finger 2.
pub fn hidden_world(client: &Profile, stiff: f64) -> Profile {
    let rest = client.sensor().depression_rest_mm;
    client
        .edited(|r| {
            r.finger.bar = scaled(&r.finger.bar, stiff);
            r.finger.cross = scaled(&r.finger.cross, stiff);
            r.rig.sim.as_mut().unwrap().sensor_offsets = Some(SensorOffsets {
                finger1: ChannelOffsets {
                    d_mm: 0.55 - rest,
                    ..ChannelOffsets::default()
                },
                finger2: ChannelOffsets {
                    t1_deg: 0.4,
                    t2_deg: 0.0,
                    d_mm: 0.90 - rest,
                },
            });
        })
        .unwrap()
}

/// Identify the finger of `world`'s simulation with the client's profile `client` driving
/// (the weighing uses `bolts` of the client's bolt mass).
pub fn identify_on(
    world: &Profile,
    client: &Profile,
    bolts: u32,
) -> (Identification, IdentifyTraces) {
    let mut rig = ffpick::rigs::open_sim(world).unwrap();
    rig.begin_task(1).unwrap();
    identify::identify(&mut rig, client, bolts, &mut identify::stage_on_sim).unwrap()
}

/// The sensor check of `world`'s simulation over `seconds`, read with `client`.
pub fn sensor_check_on(world: &Profile, client: &Profile, seconds: f64) -> RestReport {
    let mut rig = ffpick::rigs::open_sim(world).unwrap();
    rig.begin_task(1).unwrap();
    identify::sensor_check(&mut rig, client, seconds, &mut |_| {})
        .unwrap()
        .0
}

/// |a/b − 1|.
pub fn rel_err(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// `client` with the identified sheet constants (t1 damping kept: it is not measured) and `tare`.
pub fn apply_identified(
    client: &Profile,
    id: &Identification,
    tare: Option<SensorOffsets>,
) -> Profile {
    client
        .edited(|r| {
            let s = match r.finger.sheet {
                ffpick::profile::SheetShape::Bar => &mut r.finger.bar,
                ffpick::profile::SheetShape::Cross => &mut r.finger.cross,
            };
            s.t1_stiffness_nm_per_rad = id.t1.stiffness;
            s.t2_stiffness_nm_per_rad = id.t2.stiffness;
            s.t2_damping_nms_per_rad = id.t2.damping;
            s.d_stiffness_n_per_m = id.d.stiffness;
            r.sensor.tare = tare;
        })
        .unwrap()
}

/// What a short campaign on `world`'s sim, driven by `client`, did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Score {
    pub tasks: usize,
    /// Exactly one bolt placed.
    pub success: usize,
    pub mean_time_s: f64,
    pub attempts: usize,
}

/// Run tasks 0..`tasks` of `client`'s campaign (5-DoF only) on `world`'s simulation.
pub fn campaign_on(world: &Profile, client: &Profile, tasks: u64) -> Score {
    let client = client.edited(|r| r.campaign.estimation = false).unwrap();
    let factory = || -> Result<Box<dyn Rig>, ffpick::campaign::RigFactoryError> {
        Ok(Box::new(ffpick::rigs::open_sim(world)?))
    };
    let mut recs: Vec<ffpick::campaign::TaskRecord> = Vec::new();
    let opts = ffpick::campaign::Options {
        jobs: 1,
        first: 0,
        end: Some(tasks),
    };
    let control = ffpick::campaign::CampaignControl::new();
    ffpick::campaign::run(
        &client,
        None,
        &factory,
        opts,
        &control,
        &mut recs,
        &|_, _| {},
    )
    .unwrap();
    Score {
        tasks: recs.len(),
        success: recs
            .iter()
            .filter(|r| r.outcome.success() == Some(true))
            .count(),
        mean_time_s: recs.iter().map(|r| r.outcome.time_s).sum::<f64>() / recs.len().max(1) as f64,
        attempts: recs.iter().map(|r| r.outcome.attempts.len()).sum(),
    }
}

/// The hidden world's own profile: its finger, and a tare equal to its sensors' true offsets.
pub fn world_truth(world: &Profile) -> Profile {
    world
        .edited(|r| r.sensor.tare = r.rig.sim.as_ref().unwrap().sensor_offsets)
        .unwrap()
}
