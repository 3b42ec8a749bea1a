use super::*;

fn shipped(name: &str) -> Profile {
    let path = format!("{}/profiles/{name}", env!("CARGO_MANIFEST_DIR"));
    Profile::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn shipped_profiles_load_with_the_papers_numbers() {
    let m6 = shipped("m6-sim.toml");
    assert_eq!(m6.object().name, "M6");
    assert_eq!(m6.object().mass_g, 4.8);
    assert_eq!(m6.move_stop().speed_mm_s, 240.0);
    assert_eq!(m6.move_stop().distance_mm, 100.0);
    assert_eq!(m6.estimator().band_hz, [2.0, 20.0]);
    assert_eq!(m6.estimator().train_fraction, 0.75);
    assert_eq!(m6.sensor().period_ms, 5.0);
    assert_eq!(m6.finger().sheet, SheetShape::Bar);
    let m3 = shipped("m3-sim.toml");
    assert_eq!(
        (m3.object().screw_diameter_mm, m3.object().mass_g),
        (3.0, 1.0)
    );
    for p in ["m6-cobotta.toml", "m3-cobotta.toml"] {
        assert_eq!(shipped(p).rig().kind, RigKind::Cobotta);
    }
}

#[test]
fn range_error_names_file_key_value_and_rule() {
    let m6 = shipped("m6-sim.toml");
    let err = m6.edited(|r| r.control.kz = -3.0).unwrap_err();
    let msg = err.to_string();
    assert!(msg.ends_with("control.kz = -3.0: must be > 0"), "{msg}");
    assert!(msg.contains("m6-sim.toml"), "{msg}");
    assert_eq!(err.key(), Some("control.kz"));
}

#[test]
fn unknown_key_and_wrong_type_are_parse_errors_naming_the_key() {
    let text = std::fs::read_to_string(format!(
        "{}/profiles/m6-sim.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let unknown = text.replace("kz = 0.2", "kz = 0.2\nkzz = 1.0");
    let msg = Profile::from_toml(&unknown, "x.toml")
        .unwrap_err()
        .to_string();
    assert!(msg.starts_with("x.toml:") && msg.contains("kzz"), "{msg}");
    let wrong = text.replace("kz = 0.2", "kz = \"fast\"");
    let msg = Profile::from_toml(&wrong, "x.toml")
        .unwrap_err()
        .to_string();
    assert!(msg.contains("kz"), "{msg}");
}

#[test]
fn set_gain_validates_and_leaves_the_profile_unchanged_on_error() {
    let mut p = shipped("m6-sim.toml");
    p.set_gain(Gain::Kx, 0.05).unwrap();
    assert_eq!(p.control().kx, 0.05);
    assert_eq!(p.gain(Gain::Kx), 0.05);
    let before = p.clone();
    assert!(p.set_gain(Gain::GraspThreshold, 0.0).is_err());
    assert_eq!(p, before);
}

#[test]
fn resolved_profile_round_trips_through_toml() {
    let p = shipped("m3-sim.toml");
    let again = Profile::from_toml(&p.to_toml(), "again.toml").unwrap();
    assert_eq!(again.raw(), p.raw());
    assert_eq!(again.hash(), p.hash());
    assert_ne!(p.section_hash("estimator"), p.section_hash("control"));
}

#[test]
fn over_long_fixed_arrays_are_refused_naming_the_key() {
    let text = std::fs::read_to_string(format!(
        "{}/profiles/m6-sim.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    // A million-element tip size: refused at the fourth element, naming the key.
    let huge = format!("tip_size_mm = [{}]", vec!["1.0"; 1_000_000].join(","));
    let long = text.replace("tip_size_mm = [10.0, 2.0, 25.0]", &huge);
    let msg = Profile::from_toml(&long, "x.toml").unwrap_err().to_string();
    assert!(
        msg.contains("tip_size_mm") && msg.contains("more than 3 values"),
        "{}",
        &msg[..msg.len().min(300)]
    );
    assert!(
        msg.len() < 1000,
        "the message quotes the whole array: {} bytes",
        msg.len()
    );
    let short = text.replace("band_hz = [2.0, 20.0]", "band_hz = [2.0]");
    let msg = Profile::from_toml(&short, "x.toml")
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("band_hz") && msg.contains("exactly 2"),
        "{msg}"
    );
}

#[test]
fn every_safety_value_is_finite_and_inside_its_physical_range() {
    let m6 = shipped("m6-cobotta.toml");
    type Edit = Box<dyn Fn(&mut RawProfile)>;
    let cases: Vec<(&str, Edit)> = vec![
        (
            "safety.workspace_max_mm[0]",
            Box::new(|r| r.safety.workspace_max_mm[0] = f64::INFINITY),
        ),
        (
            "safety.workspace_min_mm[2]",
            Box::new(|r| r.safety.workspace_min_mm[2] = -1e300),
        ),
        (
            "safety.workspace_max_mm[1]",
            Box::new(|r| r.safety.workspace_max_mm[1] = 400.0),
        ),
        (
            "safety.workspace_min_mm[0]",
            Box::new(|r| r.safety.workspace_min_mm[0] = f64::NAN),
        ),
        (
            "safety.max_speed_mm_s",
            Box::new(|r| r.safety.max_speed_mm_s = 251.0),
        ),
        (
            "safety.max_accel_mm_s2",
            Box::new(|r| r.safety.max_accel_mm_s2 = 1e300),
        ),
        (
            "safety.watchdog_ms",
            Box::new(|r| r.safety.watchdog_ms = 51.0),
        ),
        (
            "rig.cobotta.timeout_ms",
            Box::new(|r| r.rig.cobotta.as_mut().unwrap().timeout_ms = 600_000),
        ),
        (
            "rig.cobotta.keepalive_cap_ms",
            Box::new(|r| r.rig.cobotta.as_mut().unwrap().keepalive_cap_ms = 100),
        ),
        (
            "estimator.band_hz[1]",
            Box::new(|r| r.estimator.band_hz[1] = f64::NAN),
        ),
    ];
    for (key, edit) in cases {
        let e = m6.edited(|r| edit(r)).unwrap_err();
        assert_eq!(e.key(), Some(key), "{e}");
    }
    // The limits themselves are accepted.
    m6.edited(|r| {
        r.safety.max_speed_mm_s = 250.0;
        r.safety.watchdog_ms = 50.0;
        r.safety.workspace_max_mm = [342.5, 342.5, 520.0];
        r.rig.cobotta.as_mut().unwrap().timeout_ms = 1000;
    })
    .unwrap();
}

#[test]
fn set_changes_one_value_and_adds_an_optional_key() {
    let m6 = shipped("m6-sim.toml");
    let set = |a: &[&str]| m6.with_set(&a.iter().map(|s| s.to_string()).collect::<Vec<_>>());
    let p = set(&[
        "grasp.close_force_n=0.6",
        "finger.tip_size_mm=[20.0, 1.0, 25.0]",
        "grasp.rule=before_move",
        "rig.sim.bolts = 120",
    ])
    .unwrap();
    assert_eq!(p.grasp().close_force_n, 0.6);
    assert_eq!(p.finger().tip_size_mm, [20.0, 1.0, 25.0]);
    assert_eq!(p.grasp().rule, GraspRule::BeforeMove);
    assert_eq!(p.rig().sim.as_ref().unwrap().bolts, 120);
    assert_eq!(p.object(), m6.object(), "nothing else changes");
    assert_ne!(p.hash(), m6.hash());
    // An optional key the profile leaves out, and no assignment at all.
    let no_min = m6.edited(|r| r.estimator.min_evidence = None).unwrap();
    let with = no_min
        .with_set(&["estimator.min_evidence=0.2".to_string()])
        .unwrap();
    assert_eq!(with.estimator().min_evidence, Some(0.2));
    assert_eq!(m6.with_set(&[]).unwrap(), m6);
}

#[test]
fn set_refuses_what_a_file_would_naming_the_assignment() {
    let m6 = shipped("m6-sim.toml");
    let err = |a: &str| m6.with_set(&[a.to_string()]).unwrap_err().to_string();
    for (a, says) in [
        ("grasp.nope=1", "--set grasp.nope=1: unknown field `nope`"),
        (
            "grasp.close_force_n=abc",
            "--set grasp.close_force_n=abc: invalid type",
        ),
        ("grasp.close_force_n", "expected SECTION.KEY=VALUE"),
        ("grasp=1", "expected SECTION.KEY=VALUE"),
        ("grasp.close_force_n=", "no value after `=`"),
        ("rig.simx.seed=2", "the profile has no table [rig.simx]"),
        ("finger.bar=2", "[finger.bar] is a table, not a value"),
        ("control.kx=[1,2", "not a TOML value"),
        ("control.kx=1\nkz = 2", "one value on one line"),
        ("grasp.rule=sideways", "unknown variant `sideways`"),
    ] {
        let e = err(a);
        assert!(e.contains(says), "{a:?}: {e}");
    }
    // Past the format, the same range checks as a file, naming the key.
    let e = m6.with_set(&["control.kx=-1".to_string()]).unwrap_err();
    assert_eq!(e.key(), Some("control.kx"), "{e}");
    // The first wrong one of several is the one named.
    let e = m6
        .with_set(&["control.kx=0.03".to_string(), "control.kq=1".to_string()])
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("--set control.kq=1:"), "{e}");
    let long = format!("control.kx={}", "9".repeat(5000));
    assert!(err(&long).contains("longer than 1024 bytes"));
}
