//! b-CAP codec: golden bytes derived by hand from the format, round-trips, and bad input.

use ffpick::hw::bcap::codec::{CodecError, Packet, Variant, decode_arg};
use ffpick::hw::bcap::wire::{WireError, read_packet};
use ffpick::rng::Rng;

/// Hex with any whitespace, to bytes.
fn hex(s: &str) -> Vec<u8> {
    let s: String = s.chars().filter(|c| !c.is_whitespace()).collect();
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&s[i..i + 2], 16).unwrap())
        .collect()
}

#[test]
fn service_start_empty_is_the_worked_example() {
    let p = Packet::new(1, 1, vec![Variant::bstr("")]);
    let golden = hex("01 1E000000 0100 0000 01000000 0100 0A000000 0800 01000000 00000000 04");
    assert_eq!(golden.len(), 30);
    assert_eq!(p.encode(), golden);
    assert_eq!(Packet::decode(&golden).unwrap(), p);
}

#[test]
fn service_stop_without_arguments() {
    // 15 header bytes + EOT = 16.
    let golden = hex("01 10000000 0200 0000 02000000 0000 04");
    assert_eq!(Packet::new(2, 2, vec![]).encode(), golden);
}

#[test]
fn keepalive_and_failure_replies() {
    let keepalive = hex("01 10000000 0500 0000 00090000 0000 04");
    let p = Packet::decode(&keepalive).unwrap();
    assert_eq!((p.serial, p.id), (5, 0x900));
    let failed = hex("01 10000000 0700 0000 57000780 0000 04");
    let p = Packet::decode(&failed).unwrap();
    assert_eq!(p.id as u32, 0x8007_0057);
    assert!(p.id < 0);
}

#[test]
fn robot_execute_motor_on() {
    // Robot_Execute(handle 2, "Motor", [1, 0]) with serial 3.
    let golden = hex("01 48000000 0300 0000 40000000 0300
         0A000000 0300 01000000 02000000
         14000000 0800 01000000 0A000000 4D00 6F00 7400 6F00 7200
         0E000000 0320 02000000 01000000 00000000
         04");
    let p = Packet::new(
        3,
        64,
        vec![
            Variant::I4(2),
            Variant::bstr("Motor"),
            Variant::I4Array(vec![1, 0]),
        ],
    );
    assert_eq!(p.encode(), golden);
    assert_eq!(Packet::decode(&golden).unwrap(), p);
}

#[test]
fn variant_array_elements_carry_no_length() {
    // [R8 1.5, I4 30]: VT_ARRAY|VT_VARIANT, two elements of VARTYPE + count + data.
    let golden = hex("1E000000 0C20 02000000
         0500 01000000 000000000000F83F
         0300 01000000 1E000000");
    let v = Variant::VariantArray(vec![Variant::R8(1.5), Variant::I4(30)]);
    let mut out = Vec::new();
    v.encode_arg(&mut out);
    assert_eq!(out, golden);
    assert_eq!(decode_arg(&golden).unwrap(), (v, golden.len()));
}

#[test]
fn scalars_by_hand() {
    let cases = [
        (Variant::Bool(true), "08000000 0B00 01000000 FFFF"),
        (Variant::Bool(false), "08000000 0B00 01000000 0000"),
        (Variant::I2(-2), "08000000 0200 01000000 FEFF"),
        (Variant::R4(1.0), "0A000000 0400 01000000 0000803F"),
        (Variant::Empty, "06000000 0000 01000000"),
        (
            Variant::R8Array(vec![-2.0]),
            "0E000000 0520 01000000 00000000000000C0",
        ),
        (Variant::bstr("é"), "0C000000 0800 01000000 02000000 E900"),
    ];
    for (v, h) in cases {
        let mut out = Vec::new();
        v.encode_arg(&mut out);
        assert_eq!(out, hex(h), "{v:?}");
        assert_eq!(decode_arg(&out).unwrap().0, v);
    }
}

fn samples() -> Vec<Variant> {
    vec![
        Variant::Empty,
        Variant::I2(i16::MIN),
        Variant::I4(-123_456),
        Variant::R4(-0.25),
        Variant::R8(std::f64::consts::PI),
        Variant::bstr("@P P(250.000,-60.000,85.000,180.000,0.000,0.000,5)"),
        Variant::bstr("日本語 ✓"),
        Variant::Bool(true),
        Variant::I2Array(vec![1, -1, 7]),
        Variant::I4Array(vec![]),
        Variant::R4Array(vec![1.5, -2.5]),
        Variant::R8Array(vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 5.0]),
        Variant::BstrArray(vec!["a".into(), "".into(), "ß".into()]),
        Variant::BoolArray(vec![true, false]),
        Variant::VariantArray(vec![
            Variant::R8(10.0),
            Variant::bstr("x"),
            Variant::VariantArray(vec![Variant::I4Array(vec![3, 4]), Variant::Empty]),
        ]),
    ]
}

#[test]
fn every_variant_round_trips_alone_and_in_a_packet() {
    for v in samples() {
        let mut out = Vec::new();
        v.encode_arg(&mut out);
        assert_eq!(decode_arg(&out).unwrap(), (v.clone(), out.len()));
    }
    let p = Packet::new(65535, -1, samples());
    let bytes = p.encode();
    assert_eq!(Packet::decode(&bytes).unwrap(), p);
    assert_eq!(read_packet(&mut bytes.as_slice()).unwrap(), p);
}

#[test]
fn every_truncation_is_a_clear_error() {
    let bytes = Packet::new(9, 64, samples()).encode();
    for n in 0..bytes.len() {
        let e = Packet::decode(&bytes[..n]).unwrap_err();
        assert!(
            matches!(
                e,
                CodecError::Truncated { .. } | CodecError::LengthMismatch { .. }
            ),
            "prefix {n}: {e}"
        );
        // On a stream, a short packet is a closed connection, not a hang or a panic.
        assert!(matches!(
            read_packet(&mut &bytes[..n]),
            Err(WireError::Closed)
        ));
    }
}

#[test]
fn bad_headers_and_bodies_name_the_problem() {
    let good = Packet::new(1, 1, vec![Variant::bstr("")]).encode();
    let mut b = good.clone();
    b[0] = 0x02;
    assert_eq!(Packet::decode(&b).unwrap_err(), CodecError::BadSoh(0x02));
    let mut b = good.clone();
    *b.last_mut().unwrap() = 0xFF;
    assert_eq!(Packet::decode(&b).unwrap_err(), CodecError::BadEot(0xFF));
    let mut b = good.clone();
    b[1..5].copy_from_slice(&0xFFFF_FFF0u32.to_le_bytes());
    assert!(matches!(
        Packet::decode(&b).unwrap_err(),
        CodecError::BadLength(_)
    ));
    // Unknown VARTYPE 0x0007 (VT_DATE is not in the subset).
    let mut b = good.clone();
    b[19] = 0x07;
    assert_eq!(
        Packet::decode(&b).unwrap_err(),
        CodecError::UnknownVarType(7)
    );
    // An argument whose declared length is longer than its value.
    let bad = hex("01 20000000 0100 0000 01000000 0100 0C000000 0800 01000000 00000000 0000 04");
    assert!(matches!(
        Packet::decode(&bad).unwrap_err(),
        CodecError::ArgLength { .. }
    ));
    // A BSTR of odd byte length, and one that is not UTF-16.
    let odd = hex("0B000000 0800 01000000 01000000 41");
    assert_eq!(decode_arg(&odd).unwrap_err(), CodecError::OddBstr(1));
    let lone = hex("0C000000 0800 01000000 02000000 00D8");
    assert_eq!(decode_arg(&lone).unwrap_err(), CodecError::BadUtf16);
    // An array claiming four billion elements must not allocate them.
    let huge = hex("0A000000 0520 FFFFFFFF 00000000");
    assert!(matches!(
        decode_arg(&huge).unwrap_err(),
        CodecError::Truncated { .. }
    ));
    // A scalar with count 2.
    let two = hex("0A000000 0300 02000000 01000000");
    assert!(matches!(
        decode_arg(&two).unwrap_err(),
        CodecError::BadScalarCount { .. }
    ));
    for e in [CodecError::BadSoh(2), CodecError::UnknownVarType(7)] {
        assert!(!e.to_string().is_empty());
    }
}

#[test]
fn random_garbage_and_mutations_never_panic() {
    let mut rng = Rng::new(7);
    let good = Packet::new(3, 64, samples()).encode();
    let mut errors = 0;
    for i in 0..20_000 {
        let bytes: Vec<u8> = if i % 2 == 0 {
            let n = rng.below(64) as usize;
            (0..n).map(|_| rng.below(256) as u8).collect()
        } else {
            let mut b = good.clone();
            for _ in 0..1 + rng.below(4) {
                let at = rng.below(b.len() as u64) as usize;
                b[at] = rng.below(256) as u8;
            }
            b
        };
        if Packet::decode(&bytes).is_err() {
            errors += 1;
        }
        let _ = read_packet(&mut bytes.as_slice());
        let _ = decode_arg(&bytes);
    }
    // Most random input is rejected (a mutation inside an R8 payload is still a valid packet).
    assert!(errors > 10_000, "{errors}");
}
