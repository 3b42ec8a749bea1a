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
