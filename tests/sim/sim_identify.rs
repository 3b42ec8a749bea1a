//! Finger identification and the sensor check on the simulation (issue 41): the shipped M6 and
//! M3 fingers are recovered from their own ringing and weighing.

use crate::common::finger_world::{empty_bin, identify_on, rel_err};

fn recovers(name: &str, bolts: u32) {
    let p = empty_bin(name);
    let (id, _) = identify_on(&p, &p, bolts);
    let s = p.sheet();
    let e = [
        rel_err(id.t2.stiffness, s.t2_stiffness_nm_per_rad),
        rel_err(id.d.stiffness, s.d_stiffness_n_per_m),
        rel_err(id.t1.stiffness, s.t1_stiffness_nm_per_rad),
        rel_err(id.t2.damping, s.t2_damping_nms_per_rad),
    ];
    eprintln!("{name}: {id:#?}\nerrors t2 k, d k, t1 k, t2 c: {e:.3?}");
    assert!(
        e[0] < 0.10 && e[1] < 0.10,
        "{name}: t2 / d stiffness off by {e:.3?}"
    );
    assert!(e[2] < 0.15, "{name}: t1 stiffness off by {:.3}", e[2]);
    // t1 rings far above the 100 Hz Nyquist frequency: only t2's damping is measured.
    assert!(e[3] < 0.30, "{name}: t2 damping off by {:.3}", e[3]);
}

#[test]
fn identification_recovers_the_shipped_m6_finger() {
    recovers("m6-sim", 4);
}

#[test]
fn identification_recovers_the_shipped_m3_finger() {
    recovers("m3-sim", 20);
}
