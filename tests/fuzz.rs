//! Fuzz-style property tests, sized for CI: random bytes into the reader and random options and data into the
//! engine must never panic and must keep the documented invariants.
#![cfg(not(target_arch = "wasm32"))]

mod common;
use common::archives::{gzip, zip, DEFLATE};
use common::ros_files::{cdr_imu, ros1_imu, Bag, Mcap};
use davar::ingest::{BinaryFormat, ColumnSelector, Format, Reader, ReaderOptions};
use davar::stats::{allan, Algorithm, AllanOptions, Davar, DavarConfig, GapPolicy, TauGrid};
use proptest::prelude::*;

fn format() -> impl Strategy<Value = Format> {
    prop_oneof![
        Just(Format::Auto),
        Just(Format::Text),
        Just(Format::Las),
        Just(Format::from_name("rosbag").unwrap()),
        Just(Format::from_name("mcap").unwrap()),
        Just(Format::Binary(BinaryFormat::F32Le)),
        Just(Format::Binary(BinaryFormat::F64Le)),
        Just(Format::Binary(BinaryFormat::I16Le)),
        Just(Format::Binary(BinaryFormat::I32Le)),
    ]
}

/// Bytes that look like text often enough to reach the text paths, and like anything else otherwise.
fn bytes() -> impl Strategy<Value = Vec<u8>> {
    let textish = prop::collection::vec(
        prop::sample::select(b"0123456789.,;\t -+eE#\"nNaI\r\n\n\n".to_vec()),
        0..3000,
    );
    let raw = prop::collection::vec(any::<u8>(), 0..3000);
    // Containers: whole, cut anywhere, or with bytes flipped; and random bytes behind their magic numbers.
    let packed = (
        textish.clone(),
        any::<bool>(),
        0usize..4000,
        prop::collection::vec(any::<u8>(), 0..4),
    )
        .prop_map(|(text, as_zip, cut, flips)| {
            let mut p = if as_zip {
                zip(&[("a.csv", &text, DEFLATE)])
            } else {
                gzip(&text)
            };
            for (i, f) in flips.iter().enumerate() {
                let at = (cut + 97 * i) % p.len().max(1);
                if let Some(b) = p.get_mut(at) {
                    *b ^= f | 1;
                }
            }
            if cut % 3 == 0 {
                p.truncate(cut % (p.len() + 1));
            }
            p
        });
    let behind_magic = (
        prop::sample::select(vec![
            &b"\x1f\x8b\x08"[..],
            b"PK\x03\x04",
            b"~VERSION\n VERS. 2.0 :\n",
        ]),
        raw.clone(),
    )
        .prop_map(|(magic, rest)| [magic, &rest].concat());
    let las_like = prop::collection::vec(
        prop::sample::select(vec![
            "~V\n",
            " VERS. 2.0 : v\n",
            " WRAP. NO : w\n",
            "~W\n",
            " NULL. -999.25 : n\n",
            "~C\n",
            " TIME.S : t\n",
            " GX.DEG/H : g\n",
            " DEPT.M : d\n",
            "~A\n",
            "0 1\n",
            "0.01 -999.25\n",
            "0.02 2 3\n",
            "x\n",
        ]),
        0..40,
    )
    .prop_map(|lines| lines.concat().into_bytes());
    // Bags and MCAP files of every chunk compression, cut, bit-flipped, with lengths made wrong or huge.
    let robotics = (
        any::<bool>(),
        prop::sample::select(vec!["none", "bz2", "lz4", "zstd"]),
        1usize..30,
        0usize..100_000,
        prop::collection::vec((any::<usize>(), any::<u8>()), 0..4),
    )
        .prop_map(|(as_bag, compression, n, cut, flips)| {
            let mut file = if as_bag {
                Bag {
                    connections: vec![(0, "/imu".into(), "sensor_msgs/Imu".into()), (1, "/odom".into(), "nav_msgs/Odometry".into())],
                    messages: (0..n as i64)
                        .map(|i| ((i % 3 == 2) as u32, 1 + i as u64, ros1_imu(1_000_000_000 + i * 10_000_000, [i as f64; 6])))
                        .collect(),
                    compression: if compression == "zstd" { "lz4" } else { compression },
                    messages_per_chunk: 7,
                }
                .bytes()
            } else {
                Mcap {
                    schemas: vec![(1, "sensor_msgs/msg/Imu".into())],
                    channels: vec![(1, 1, "/imu".into(), "cdr".into())],
                    messages: (0..n as i64).map(|i| (1, 1 + i as u64, cdr_imu(1_000_000_000 + i * 10_000_000, [i as f64; 6]))).collect(),
                    compression: if compression == "bz2" { "none" } else { compression },
                    crc: cut % 2 == 0,
                    messages_per_chunk: 7,
                }
                .bytes()
            };
            for (at, f) in flips {
                let len = file.len();
                file[at % len] ^= f | 1;
            }
            if cut % 3 == 0 {
                file.truncate(cut % (file.len() + 1));
            }
            file
        });
    prop_oneof![3 => textish, 2 => raw, 2 => packed, 1 => behind_magic, 2 => las_like, 2 => robotics]
}

fn read(
    input: &[u8],
    options: &ReaderOptions,
    chunks: &[usize],
) -> Result<(Vec<u64>, davar::ingest::ReadReport), String> {
    let mut reader = Reader::new(options.clone()).map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    let mut rest = input;
    let mut sizes = chunks.iter().cycle();
    while !rest.is_empty() {
        let (now, later) = rest.split_at((*sizes.next().unwrap()).clamp(1, rest.len()));
        out.extend(
            reader
                .push(now)
                .map_err(|e| e.to_string())?
                .iter()
                .map(|v| v.to_bits()),
        );
        rest = later;
    }
    out.extend(
        reader
            .finish()
            .map_err(|e| e.to_string())?
            .iter()
            .map(|v| v.to_bits()),
    );
    Ok((out, reader.report().clone()))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn the_reader_never_panics_and_chunking_never_matters(
        input in bytes(), format in format(), columns in prop::collection::vec(0usize..4, 1..3),
        time in prop::option::of(0usize..4), channels in 1usize..5, header in 0usize..9,
        chunks in prop::collection::vec(1usize..700, 1..6),
    ) {
        let options = ReaderOptions {
            format,
            columns: columns.into_iter().map(ColumnSelector::Index).collect(),
            time_column: time.map(ColumnSelector::Index),
            channels,
            header_bytes: header,
            ..Default::default()
        };
        let whole = read(&input, &options, &[usize::MAX]);
        let chunked = read(&input, &options, &chunks);
        match (&whole, &chunked) {
            (Ok((a, ra)), Ok((b, rb))) => {
                prop_assert_eq!(a, b);
                prop_assert_eq!(ra, rb);
                prop_assert_eq!(a.len() as u64, ra.samples * options.columns.len() as u64);
                // Records dropped for a bad timestamp still had their unreadable values counted.
                prop_assert!(ra.unreadable <= (ra.samples + ra.time_errors) * options.columns.len() as u64);
                prop_assert!(a.iter().all(|&bits| f64::from_bits(bits).is_finite() || f64::from_bits(bits).is_nan()));
            }
            (Err(a), Err(b)) => {
                prop_assert_eq!(a, b);
                prop_assert!(!a.is_empty());
            }
            (a, b) => prop_assert!(false, "chunking changed the outcome: {:?} vs {:?}", a.as_ref().err(), b.as_ref().err()),
        }
    }

    #[test]
    fn the_engine_never_panics_and_keeps_its_invariants(
        data in prop::collection::vec(prop_oneof![
            8 => -1e6f64..1e6, 1 => Just(f64::NAN), 1 => Just(0.0), 1 => Just(1e90), 1 => Just(-1e-310),
        ], 0..600),
        window in 0usize..300, step in 0usize..50, tau0 in prop_oneof![Just(0.0), Just(-1.0), Just(f64::NAN), 1e-6f64..10.0],
        grid in prop_oneof![Just(TauGrid::Octave), Just(TauGrid::All), prop::collection::vec(0u32..400, 0..5).prop_map(TauGrid::Explicit)],
        zero in any::<bool>(), min_coverage in -0.5f64..1.5, classical in any::<bool>(), chunk in 1usize..200,
    ) {
        let gaps = if zero { GapPolicy::Zero } else { GapPolicy::Omit };
        let algorithm = if classical { Algorithm::Classical } else { Algorithm::Fast };
        let cfg = DavarConfig { taus: grid.clone(), algorithm, gaps, min_coverage, ..DavarConfig::new(tau0, window, step) };
        if let Ok(mut davar) = Davar::new(&cfg) {
            let m = davar.m().to_vec();
            for part in data.chunks(chunk) {
                davar.push(part).unwrap();
            }
            let out = davar.finish();
            prop_assert_eq!(out.count(), if data.len() >= window { (data.len() - window) / step + 1 } else { 0 });
            for (cell, (&avar, &valid)) in out.avar.iter().zip(&out.terms_valid).enumerate() {
                let m = m[cell % m.len()] as usize;
                prop_assert!(valid as usize <= window - 2 * m + 1);
                prop_assert!(avar.is_nan() || avar >= 0.0, "AVAR {}", avar);
            }
        }
        if let Ok(r) = allan(&data, &AllanOptions { taus: grid, gaps, min_coverage, ..AllanOptions::new(tau0) }) {
            for i in 0..r.m.len() {
                prop_assert!(r.avar[i].is_nan() || r.avar[i] >= 0.0);
                prop_assert!(r.terms[i] as usize <= data.len() + 1 - 2 * r.m[i] as usize);
                prop_assert!(!(r.adev_lo[i] > r.adev[i]) && !(r.adev[i] > r.adev_hi[i]));
            }
        }
    }
}
