//! ROS 1 bags and MCAP files through the Reader: every IMU message of the real recordings in `../shared/realdata`
//! against the CSVs their owners' tools decoded (skipped where absent), and bags and MCAP files written here with
//! every chunk compression, cut, corrupted and mislabelled.

mod common;

use common::ros_files::{Bag, Mcap};
use common::shared::{csv_columns, read_text, shared_file};
use davar::ingest::{recording_topics, ColumnSelector, Format, ReadReport, Reader, ReaderOptions};
use common::ros_files::{cdr_imu, ros1_imu, ros1_temperature};

const SIX: [&str; 6] = ["gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"];

fn six_columns() -> Vec<ColumnSelector> {
    SIX.iter().map(|c| ColumnSelector::Name(c.to_string())).collect()
}

/// The whole file through a Reader in pieces of `piece` bytes: the frames and the report.
fn read(bytes: &[u8], options: ReaderOptions, piece: usize) -> Result<(Vec<f64>, ReadReport), String> {
    let mut reader = Reader::new(options).map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    for chunk in bytes.chunks(piece.max(1)) {
        out.extend(reader.push(chunk).map_err(|e| e.to_string())?);
    }
    out.extend(reader.finish().map_err(|e| e.to_string())?);
    Ok((out, reader.report().clone()))
}

fn six(topic: Option<&str>) -> ReaderOptions {
    ReaderOptions {
        columns: six_columns(),
        topic: topic.map(String::from),
        ..ReaderOptions::default()
    }
}

/// Real bags and MCAP files, each with the CSV of its IMU messages, the topic, and the messages on every topic.
const REAL: [(&str, &str, &str, &[(&str, u64)]); 10] = [
    ("ros1_robot_localization/test1.bag", "ros1_robot_localization/test1_imu.csv.gz", "/imu/data",
        &[("/imu/data", 11865), ("/husky_velocity_controller/odom", 3952), ("/fix", 989)]),
    ("ros1_robot_localization/test3_2014-10-02.bag", "ros1_robot_localization/test3_2014-10-02_imu.csv.gz",
        "/ardrone/imu", &[("/ardrone/imu", 25217), ("/ardrone/odometry/raw", 25217)]),
    ("ros1_imu_tools_samples/phidgets_imu_upside_down.bag", "ros1_imu_tools_samples/phidgets_imu_upside_down_imu.csv.gz",
        "/imu/data_raw", &[("/imu/data_raw", 13964), ("/imu/mag", 13964)]),
    ("ros1_imu_tools_samples/ardrone_imu.bag", "ros1_imu_tools_samples/ardrone_imu_imu.csv.gz", "/ardrone/imu",
        &[("/ardrone/imu", 4308), ("/ardrone/mag", 4308)]),
    ("ros1_imu_tools_samples/ardrone_imu_2012_uncompressed.bag", "ros1_imu_tools_samples/ardrone_imu_imu.csv.gz",
        "/ardrone/imu", &[("/ardrone/imu", 4308), ("/ardrone/mag", 4308)]),
    ("ros1_imu_tools_samples/sparkfun_razor.bag", "ros1_imu_tools_samples/sparkfun_razor_imu.csv.gz", "/imu/data_raw",
        &[("/imu/data_raw", 2144), ("/imu/mag", 2144)]),
    ("ros1_imu_tools_samples/sparkfun_razor_2012_uncompressed.bag", "ros1_imu_tools_samples/sparkfun_razor_imu.csv.gz",
        "/imu/data_raw", &[("/imu/data_raw", 2144), ("/imu/mag", 2144)]),
    ("mcap_husky_test1_derived/test1_lz4.bag", "ros1_robot_localization/test1_imu.csv.gz", "/imu/data",
        &[("/imu/data", 11865), ("/husky_velocity_controller/odom", 3952), ("/fix", 989)]),
    ("mcap_husky_test1_derived/test1_lz4.mcap", "ros1_robot_localization/test1_imu.csv.gz", "/imu/data",
        &[("/imu/data", 11865), ("/husky_velocity_controller/odom", 3952), ("/fix", 989)]),
    ("mcap_husky_test1_derived/test1_zstd.mcap", "ros1_robot_localization/test1_imu.csv.gz", "/imu/data",
        &[("/imu/data", 11865), ("/husky_velocity_controller/odom", 3952), ("/fix", 989)]),
];

#[test]
fn real_bags_and_mcap_files_give_every_imu_message() {
    let uncompressed_mcap = (
        "mcap_husky_test1_derived/test1_ros2/test1_ros2.mcap",
        "ros1_robot_localization/test1_imu.csv.gz",
        "/imu/data",
        REAL[0].3,
    );
    for (file, csv, topic, counts) in REAL.iter().copied().chain([uncompressed_mcap]) {
        let (Some(path), Some(csv)) = (shared_file(&format!("realdata/{file}")), shared_file(&format!("realdata/{csv}")))
        else {
            return;
        };
        let bytes = std::fs::read(&path).unwrap();
        let (header, columns) = csv_columns(&read_text(&csv));
        let at = |name: &str| header.iter().position(|h| h == name).unwrap();
        let expected: Vec<[f64; 6]> = (0..columns[0].len())
            .map(|i| {
                let c = |n: &str| columns[at(n)][i];
                [
                    c("angular_velocity_x"), c("angular_velocity_y"), c("angular_velocity_z"),
                    c("linear_acceleration_x"), c("linear_acceleration_y"), c("linear_acceleration_z"),
                ]
            })
            .collect();
        // The one IMU topic is found without being named; pieces of any size give the same frames.
        let (frames, report) = read(&bytes, six(None), 1 << 16).unwrap_or_else(|e| panic!("{file}: {e}"));
        let (again, _) = read(&bytes, six(Some(topic)), 4093).unwrap();
        assert_eq!(frames.len(), again.len(), "{file}");
        assert!(frames.iter().zip(&again).all(|(a, b)| a.to_bits() == b.to_bits()), "{file}: chunking");
        let read_rows: Vec<&[f64]> = frames.chunks_exact(6).filter(|r| !r[0].is_nan()).collect();
        // Messages whose stamp repeats or goes back are dropped (and counted); the rest are exact.
        assert_eq!(
            read_rows.len() as u64 + report.time_errors,
            expected.len() as u64,
            "{file}: {:?}",
            report.warnings
        );
        if report.time_errors == 0 {
            for (i, (r, e)) in read_rows.iter().zip(&expected).enumerate() {
                assert_eq!(&r[..], &e[..], "{file}: message {}", i + 1);
            }
        }
        assert_eq!(report.units.as_ref().unwrap()[0], "rad/s");
        assert_eq!(report.units.as_ref().unwrap()[3], "m/s2");
        let topics = report.topics.clone().unwrap();
        for &(name, messages) in counts {
            let t = topics.iter().find(|t| t.topic == name).unwrap_or_else(|| panic!("{file}: {name}"));
            assert_eq!(t.messages, messages, "{file}: {name}");
        }
        // The listing from the file's two ends (the bag index, the MCAP summary) gives the same counts.
        let tail_start = bytes.len().saturating_sub(4 << 20);
        let listed = recording_topics(&bytes[..4096.min(bytes.len())], &bytes[tail_start..], tail_start as u64)
            .unwrap_or_else(|e| panic!("{file}: {e}"));
        for &(name, messages) in counts {
            let t = listed.iter().find(|t| t.topic == name).unwrap_or_else(|| panic!("{file}: listed {name}"));
            assert_eq!(t.messages, messages, "{file}: listed {name}");
            assert!(t.message_type.contains('/'), "{file}: {name} {}", t.message_type);
        }
        let tau0 = report.tau0.unwrap();
        eprintln!(
            "{file}: {} messages, τ0 {tau0} s, jitter {:.3e} s, {} dropouts ({} inserted), {} time errors",
            read_rows.len(), report.jitter.unwrap_or(f64::NAN), report.dropouts, report.inserted, report.time_errors
        );
    }
}

/// A value of message i on axis a: distinct everywhere.
fn value(i: i64, a: usize) -> f64 {
    i as f64 * 10.0 + a as f64 + 0.25
}

const T0: i64 = 1_700_000_000_000_000_000;
const STEP: i64 = 10_000_000;

/// A bag with two IMUs and a thermometer at a tenth of the rate; `stamps` gives each IMU message's stamp.
fn two_imus(compression: &'static str, stamps: &[i64]) -> Bag {
    let mut messages = Vec::new();
    for (i, &stamp) in stamps.iter().enumerate() {
        let i = i as i64;
        if i % 10 == 0 {
            messages.push((2, stamp as u64, ros1_temperature(stamp, 20.0 + i as f64 / 10.0)));
        }
        messages.push((0, stamp as u64 + 500, ros1_imu(stamp, std::array::from_fn(|a| value(i, a)))));
        messages.push((1, stamp as u64 + 700, ros1_imu(stamp, [-1.0; 6])));
    }
    Bag {
        connections: vec![
            (0, "/imu0".into(), "sensor_msgs/Imu".into()),
            (1, "/imu1".into(), "sensor_msgs/Imu".into()),
            (2, "/temp".into(), "sensor_msgs/Temperature".into()),
        ],
        messages,
        compression,
        messages_per_chunk: 50,
    }
}

fn regular(n: i64) -> Vec<i64> {
    (0..n).map(|i| T0 + i * STEP).collect()
}

fn mcap(compression: &'static str, crc: bool, stamps: &[i64]) -> Mcap {
    Mcap {
        schemas: vec![(1, "sensor_msgs/msg/Imu".into()), (2, "nav_msgs/msg/Odometry".into())],
        channels: vec![(3, 1, "/imu".into(), "cdr".into()), (4, 2, "/odom".into(), "cdr".into())],
        messages: stamps
            .iter()
            .enumerate()
            .flat_map(|(i, &s)| {
                let i = i as i64;
                [(3, s as u64, cdr_imu(s, std::array::from_fn(|a| value(i, a)))), (4, s as u64, vec![0, 1, 0, 0])]
            })
            .collect(),
        compression,
        crc,
        messages_per_chunk: 64,
    }
}

#[test]
fn every_chunk_compression_gives_the_same_frames() {
    let stamps = regular(300);
    let expected: Vec<f64> = (0..300).flat_map(|i| (0..6).map(move |a| value(i, a))).collect();
    for compression in ["none", "bz2", "lz4"] {
        let bytes = two_imus(compression, &stamps).bytes();
        for piece in [1, 13, 4096, usize::MAX] {
            let (frames, report) = read(&bytes, six(Some("/imu0")), piece).unwrap();
            assert_eq!(frames, expected, "bag {compression}, pieces of {piece}");
            assert_eq!(report.format, "rosbag");
            assert_eq!(report.tau0, Some(0.01));
            assert_eq!((report.dropouts, report.time_errors), (0, 0));
        }
        let topics = recording_topics(&bytes[..4096], &bytes, 0).unwrap();
        assert_eq!(topics.iter().map(|t| t.messages).collect::<Vec<_>>(), [300, 300, 30]);
    }
    for (compression, crc) in [("", false), ("lz4", true), ("zstd", true), ("zstd", false)] {
        let bytes = mcap(compression, crc, &stamps).bytes();
        for piece in [1, 13, 4096, usize::MAX] {
            let (frames, report) = read(&bytes, six(None), piece).unwrap();
            assert_eq!(frames, expected, "mcap {compression:?}, pieces of {piece}");
            assert_eq!(report.format, "mcap");
        }
        let topics = recording_topics(&bytes[..4096.min(bytes.len())], &bytes, 0).unwrap();
        assert_eq!(topics[0].topic, "/imu");
        assert_eq!((topics[0].message_type.as_str(), topics[0].messages), ("sensor_msgs/msg/Imu", 300));
    }
    // Inside gzip, by their magic.
    let gz = common::archives::gzip(&mcap("zstd", true, &stamps).bytes());
    let (frames, report) = read(&gz, six(None), 777).unwrap();
    assert_eq!((frames, report.container.as_deref()), (expected, Some("gzip")));
}

#[test]
fn the_topic_is_asked_for_where_two_imus_record() {
    let bytes = two_imus("bz2", &regular(40)).bytes();
    let e = read(&bytes, six(None), 4096).unwrap_err();
    assert!(e.contains("more than one sensor_msgs/Imu topic (/imu0, /imu1)"), "{e}");
    let e = read(&bytes, six(Some("/imu9")), 4096).unwrap_err();
    assert!(e.contains("topic /imu9 is not in the rosbag file; its topics: /imu0 (sensor_msgs/Imu)"), "{e}");
    let e = read(&bytes, six(Some("/temp")), 4096).unwrap_err();
    assert!(e.contains("topic /temp is sensor_msgs/Temperature, not sensor_msgs/Imu"), "{e}");
    let (frames, _) = read(&bytes, six(Some("/imu1")), 4096).unwrap();
    assert!(frames.iter().all(|&v| v == -1.0) && frames.len() == 240);
    let wrong = ReaderOptions {
        columns: vec![ColumnSelector::Name("gyro_w".into())],
        format: Format::from_name("rosbag").unwrap(),
        ..ReaderOptions::default()
    };
    let e = Reader::new(wrong).err().unwrap().to_string();
    assert!(e.contains("gyro_x, gyro_y, gyro_z, accel_x, accel_y, accel_z"), "{e}");
}

#[test]
fn a_temperature_topic_joins_at_or_before_each_stamp() {
    let bytes = two_imus("lz4", &regular(100)).bytes();
    let options = ReaderOptions {
        columns: vec![ColumnSelector::Name("gyro_z".into()), ColumnSelector::Name("temperature".into())],
        topic: Some("/imu0".into()),
        temperature_topic: Some("/temp".into()),
        ..ReaderOptions::default()
    };
    let (frames, report) = read(&bytes, options.clone(), 999).unwrap();
    for (i, frame) in frames.chunks_exact(2).enumerate() {
        // A temperature every tenth IMU stamp: message i takes the one at stamp ⌊i/10⌋·10.
        assert_eq!(frame, [value(i as i64, 2), 20.0 + (i / 10 * 10) as f64 / 10.0], "message {i}");
    }
    assert_eq!(report.units.as_ref().unwrap().last().unwrap(), "degC");
    let e = read(&bytes, ReaderOptions { temperature_topic: Some("/imu1".into()), ..options }, 999).unwrap_err();
    assert!(e.contains("temperatureTopic /imu1 is sensor_msgs/Imu, not sensor_msgs/Temperature"), "{e}");
}

#[test]
fn stamps_with_gaps_repeats_and_reversals_are_reported() {
    let mut stamps = regular(400);
    stamps.drain(100..103); // a dropout of 3 samples
    stamps[200] = stamps[199]; // a repeat
    stamps[300] = stamps[298] - 1; // back in time
    let (frames, report) = read(&two_imus("none", &stamps).bytes(), six(Some("/imu0")), 5000).unwrap();
    // The repeated and the reversed stamp each lose their sample's tick: two more dropouts of one.
    assert_eq!((report.dropouts, report.inserted, report.time_errors), (3, 5, 2), "{:?}", report.warnings);
    assert_eq!(frames.len(), (397 - 2 + 5) * 6);
    assert!(report.warnings.iter().any(|w| w.starts_with("message 101: dropout of 3 sample(s)")), "{:?}", report.warnings);
    assert!(report.warnings.iter().any(|w| w.starts_with("message 201: timestamp") && w.contains("repeats")));
    let (frames, report) = read(&mcap("lz4", true, &stamps).bytes(), six(None), 5000).unwrap();
    assert_eq!((report.dropouts, report.inserted, report.time_errors, frames.len()), (3, 5, 2, 400 * 6));
}

#[test]
fn broken_bags_and_mcap_files_say_what_and_where() {
    let stamps = regular(200);
    let mut bag = two_imus("bz2", &stamps);
    bag.connections.truncate(1);
    bag.messages.retain(|m| m.0 == 0);
    let bag = bag.bytes();
    let file = mcap("zstd", true, &stamps).bytes();
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("bag cut", bag[..bag.len() / 2].to_vec(), "the bag is cut short: its record at byte"),
        ("mcap cut", file[..file.len() / 2].to_vec(), "the MCAP file is cut short"),
        ("bag header length", { let mut b = bag.clone(); b[13..17].copy_from_slice(&u32::MAX.to_le_bytes()); b }, "byte 13: a record header declares 4294967295 bytes"),
        ("mcap huge record", { let mut b = file.clone(); let at = 8 + 9 + 4 + 4 + 4 + 11; b[at + 1..at + 9].copy_from_slice(&(1u64 << 40).to_le_bytes()); b }, "declares 1099511627776 bytes, more than a chunk holds"),
        ("mcap crc", { let mut b = file.clone(); let n = b.len(); let at = 8 + 9 + 4 + 4 + 4 + 11 + 9 + 24; b[at] ^= 0xff; let _ = n; b }, "fails its CRC-32"),
        ("bag version", b"#ROSBAG V1.2\n".iter().copied().chain([0u8; 2000]).collect(), "format 1.2: only format 2.0 is read"),
        ("ros 2 sqlite", b"SQLite format 3\0".iter().copied().chain([0u8; 2000]).collect(), "convert it to MCAP"),
        ("no imu", Mcap { schemas: vec![(2, "nav_msgs/msg/Odometry".into())], channels: vec![(4, 2, "/odom".into(), "cdr".into())], messages: vec![(4, 1, vec![0, 1, 0, 0])], compression: "lz4", crc: true, messages_per_chunk: 1 }.bytes(), "holds no sensor_msgs/Imu topic; its topics: /odom (nav_msgs/msg/Odometry)"),
        ("json imu", Mcap { schemas: vec![(1, "sensor_msgs/msg/Imu".into())], channels: vec![(3, 1, "/imu".into(), "json".into())], messages: vec![(3, 1, b"{}".to_vec())], compression: "", crc: false, messages_per_chunk: 1 }.bytes(), "topic /imu is not serialized as ROS 1 or CDR"),
    ];
    for (name, input, want) in cases {
        for piece in [7, usize::MAX] {
            let e = read(&input, six(None), piece).expect_err(name);
            assert!(e.contains(want), "{name}: {e}");
        }
    }
    // A message cut short inside its record is unreadable: counted, reported, its time a dropout.
    let mut one_short = two_imus("none", &stamps);
    let fifth = one_short.messages.iter().enumerate().filter(|m| m.1 .0 == 0).nth(4).unwrap().0;
    one_short.messages[fifth].2.truncate(100);
    let (frames, report) = read(&one_short.bytes(), six(Some("/imu0")), 5000).unwrap();
    assert_eq!(report.unreadable, 6, "{:?}", report.warnings);
    assert!(report.warnings[0].contains("is unreadable (cut short"), "{:?}", report.warnings);
    assert_eq!(frames.len(), 200 * 6);
    // Unreadable messages before the first readable one and after the last are outside the record: not counted,
    // not dropouts, and a warning says where the record starts and ends.
    let imu0: Vec<usize> = (one_short.messages.iter().enumerate()).filter(|m| m.1 .0 == 0).map(|m| m.0).collect();
    for &at in [&imu0[..2], &imu0[imu0.len() - 3..]].concat().iter() {
        one_short.messages[at].2.truncate(100);
    }
    for piece in [7, 5000] {
        let (frames, report) = read(&one_short.bytes(), six(Some("/imu0")), piece).unwrap();
        assert_eq!(report.unreadable, 6, "{:?}", report.warnings);
        assert_eq!(frames.len(), (200 - 5) * 6);
        let said = |text: &str| report.warnings.iter().any(|w| w.contains(text));
        assert!(said("the record starts at message 3 of /imu0, the first readable one: the 2 before it are unreadable"), "{:?}", report.warnings);
        assert!(said("the record ends at message 197, the last readable one: the 3 after it are unreadable"), "{:?}", report.warnings);
    }
}

#[test]
fn an_analysis_of_a_bag_carries_its_thermometer_beside_the_six_axes() {
    use davar::analysis::{Analysis, AnalysisConfig};
    use davar::stats::DavarConfig;
    let bytes = two_imus("bz2", &regular(2000)).bytes();
    let mut config = AnalysisConfig::new(DavarConfig::new(0.01, 400, 200));
    config.reader = ReaderOptions { temperature_topic: Some("/temp".into()), ..six(Some("/imu0")) };
    config.temperature = Some(ColumnSelector::Name("temperature".into()));
    let mut analysis = Analysis::new(config).unwrap();
    for piece in bytes.chunks(10_000) {
        analysis.push(piece).unwrap();
        while analysis.work(1000).unwrap() {}
    }
    analysis.finish().unwrap();
    while analysis.work(1000).unwrap() {}
    let meta = analysis.meta().unwrap().clone();
    assert_eq!(meta.channels, SIX);
    assert_eq!(meta.temperature.as_deref(), Some("temperature"));
    assert_eq!(meta.units[0].map(|u| u.name()), Some("rad/s"));
    assert_eq!(meta.units[5].map(|u| u.name()), Some("m/s2"));
    let w = analysis.take_windows(0);
    assert_eq!(w.temperature.len(), w.windows.count());
    // Window k covers messages 200k … 200k + 399, whose temperatures step 0.1 °C every ten messages.
    for (i, &k) in w.windows.k.iter().enumerate() {
        let mean = (200 * k as usize..200 * k as usize + 400).map(|j| 20.0 + (j / 10 * 10) as f64 / 10.0).sum::<f64>() / 400.0;
        assert!((w.temperature[i] - mean).abs() < 1e-9, "window {k}: {} vs {mean}", w.temperature[i]);
    }
}
