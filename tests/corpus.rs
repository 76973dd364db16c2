//! A corpus of hostile and broken inputs, each with the exact outcome the reader must give (an error naming the
//! problem and where, or the samples, counts and warnings it must report), read whole and in 7-byte chunks.
#![cfg(not(target_arch = "wasm32"))]

mod common;
use common::archives::{gzip, las, zip, Way, DEFLATE};
use davar::ingest::{BinaryFormat, ColumnSelector, Format, ReadReport, Reader, ReaderOptions};

enum Outcome {
    /// The error message contains this.
    Error(&'static str),
    /// samples, unreadable, and a text the first warning must start with ("" = no warnings).
    Read {
        samples: u64,
        unreadable: u64,
        first_warning: &'static str,
    },
}
use Outcome::*;

struct Case {
    name: &'static str,
    input: Vec<u8>,
    options: ReaderOptions,
    outcome: Outcome,
}

fn text(name: &'static str, input: &str, outcome: Outcome) -> Case {
    Case {
        name,
        input: input.as_bytes().to_vec(),
        options: ReaderOptions::default(),
        outcome,
    }
}

fn with(
    name: &'static str,
    input: impl Into<Vec<u8>>,
    options: ReaderOptions,
    outcome: Outcome,
) -> Case {
    Case {
        name,
        input: input.into(),
        options,
        outcome,
    }
}

fn timed() -> ReaderOptions {
    ReaderOptions {
        columns: vec![ColumnSelector::Index(1)],
        time_column: Some(ColumnSelector::Index(0)),
        ..Default::default()
    }
}

fn binary(format: BinaryFormat) -> ReaderOptions {
    ReaderOptions {
        format: Format::Binary(format),
        ..Default::default()
    }
}

fn utf16le(s: &str) -> Vec<u8> {
    s.encode_utf16().flat_map(|u| u.to_le_bytes()).collect()
}

/// Containers and LAS logs, broken in the ways files break.
fn field_formats() -> Vec<Case> {
    let lines = "1\n2\n3\n4\n".repeat(500);
    let packed = gzip(lines.as_bytes());
    let mut corrupt = packed.clone();
    corrupt[30] ^= 0xff;
    corrupt[31] ^= 0x0f;
    let mut bomb = zip(&[("a.txt", lines.as_bytes(), DEFLATE)]);
    bomb[22..26].copy_from_slice(&u32::MAX.to_le_bytes());
    let rows: Vec<Vec<Option<f64>>> = (0..50)
        .map(|j| vec![Some(j as f64), Some(1.0), None])
        .collect();
    let log = las("S", &["GX", "GY"], &rows);
    let gx = ReaderOptions {
        columns: vec![ColumnSelector::Name("GX".into())],
        ..Default::default()
    };
    let gy = ReaderOptions {
        columns: vec![ColumnSelector::Name("GY".into())],
        ..Default::default()
    };
    vec![
        with(
            "gzip of text",
            packed.clone(),
            ReaderOptions::default(),
            Read {
                samples: 2000,
                unreadable: 0,
                first_warning: "",
            },
        ),
        with(
            "truncated gzip",
            packed[..packed.len() - 20].to_vec(),
            ReaderOptions::default(),
            Error("the gzip data ends early at compressed byte"),
        ),
        with(
            "corrupt deflate",
            corrupt,
            ReaderOptions::default(),
            Error("gzip member 1: corrupt deflate data"),
        ),
        with(
            "zip bomb with a huge declared size",
            bomb,
            ReaderOptions::default(),
            Error("fails its check (CRC-32 or size)"),
        ),
        with(
            "zip with a stored entry",
            zip(&[(
                "a.txt",
                lines.as_bytes(),
                Way {
                    method: 0,
                    ..DEFLATE
                },
            )]),
            ReaderOptions::default(),
            Read {
                samples: 2000,
                unreadable: 0,
                first_warning: "",
            },
        ),
        with(
            "LAS log, a curve",
            log.clone(),
            gx,
            Read {
                samples: 50,
                unreadable: 0,
                first_warning: "",
            },
        ),
        with(
            "LAS log, a curve of NULL values",
            log.clone(),
            gy.clone(),
            Read {
                samples: 50,
                unreadable: 0,
                first_warning: "50 value(s) equal to the LAS NULL value",
            },
        ),
        with(
            "LAS without ~V",
            log.replace("~VERSION INFORMATION", "~XVERSION"),
            ReaderOptions {
                format: Format::Las,
                ..gy.clone()
            },
            Error("~A before the ~V section declares VERS"),
        ),
        with(
            "LAS with a wrong NULL",
            log.replace("NULL.   -999.25", "NULL.   -999,25"),
            gy.clone(),
            Error("the NULL value \"-999,25\" is not a number"),
        ),
        with(
            "LAS with ragged ~A lines",
            log.replace("\n7   1   -999.25\n", "\n7   1\n"),
            gy,
            Read {
                samples: 50,
                unreadable: 1,
                first_warning: "line 23: 2 field(s) where 3 were expected",
            },
        ),
    ]
}

/// ROS 1 bags and MCAP files, broken in the ways they break: cut inside a chunk, a length made huge, a chunk's
/// bytes flipped under its CRC, an IMU topic of an unknown encoding, and the formats refused by name.
fn robotics() -> Vec<Case> {
    use common::ros_files::{cdr_imu, ros1_imu, Bag, Mcap};
    let imu = |i: i64| 1_700_000_000_000_000_000 + i * 10_000_000;
    let bag = Bag {
        connections: vec![(0, "/imu".into(), "sensor_msgs/Imu".into())],
        messages: (0..300).map(|i| (0, imu(i) as u64, ros1_imu(imu(i), [i as f64; 6]))).collect(),
        compression: "bz2",
        messages_per_chunk: 100,
    }
    .bytes();
    let mcap = |encoding: &str| Mcap {
        schemas: vec![(1, "sensor_msgs/msg/Imu".into())],
        channels: vec![(1, 1, "/imu".into(), encoding.into())],
        messages: (0..300).map(|i| (1, imu(i) as u64, cdr_imu(imu(i), [i as f64; 6]))).collect(),
        compression: "lz4",
        crc: true,
        messages_per_chunk: 100,
    }
    .bytes();
    let good = mcap("cdr");
    // IMU messages cut short: the first (before any readable one), the 151st (between readable ones: a dropout)
    // and the last two (after the last readable one): the record runs from message 2 to 298.
    let cut_short = Mcap {
        schemas: vec![(1, "sensor_msgs/msg/Imu".into())],
        channels: vec![(1, 1, "/imu".into(), "cdr".into())],
        messages: (0..300)
            .map(|i| {
                let mut data = cdr_imu(imu(i), [i as f64; 6]);
                if [0, 150, 298, 299].contains(&i) {
                    data.truncate(20);
                }
                (1, imu(i) as u64, data)
            })
            .collect(),
        compression: "zstd",
        crc: true,
        messages_per_chunk: 100,
    }
    .bytes();
    let mut flipped = good.clone();
    // Inside the first chunk's compressed records (after the magic, the header record and the chunk's fields).
    flipped[8 + 9 + 4 + 4 + 4 + 11 + 9 + 60] ^= 0x40;
    let mut huge = bag.clone();
    // The first chunk record's data length (after the magic and the 4096-byte bag header record).
    let chunk = 13 + 4096;
    let header_len = u32::from_le_bytes(huge[chunk..chunk + 4].try_into().unwrap()) as usize;
    huge[chunk + 4 + header_len..chunk + 8 + header_len].copy_from_slice(&u32::MAX.to_le_bytes());
    vec![
        with("a bz2 bag", bag.clone(), ReaderOptions::default(), Read { samples: 300, unreadable: 0, first_warning: "" }),
        with("an lz4 MCAP", good.clone(), ReaderOptions::default(), Read { samples: 300, unreadable: 0, first_warning: "" }),
        with("a bag cut inside a chunk", bag[..bag.len() / 2].to_vec(), ReaderOptions::default(), Error("the bag is cut short: its record at byte")),
        with("a bag chunk of 4 GiB", huge, ReaderOptions::default(), Error("a bag record declares 4294967295 bytes, more than a chunk holds")),
        with(
            "an MCAP with IMU messages cut short at its start, middle and end",
            cut_short,
            ReaderOptions::default(),
            Read { samples: 297, unreadable: 1, first_warning: "message 1 (/imu, byte" },
        ),
        with("an MCAP chunk flipped under its CRC", flipped, ReaderOptions::default(), Error("an MCAP chunk")),
        with("an MCAP IMU in JSON", mcap("json"), ReaderOptions::default(), Error("topic /imu is not serialized as ROS 1 or CDR")),
        with("a ROS 2 db3", b"SQLite format 3\0".iter().copied().chain([0u8; 100]).collect::<Vec<u8>>(), ReaderOptions::default(), Error("convert it to MCAP")),
        with(
            "an MCAP read as a bag",
            good,
            ReaderOptions { format: Format::from_name("rosbag").unwrap(), ..Default::default() },
            Error("it is not a ROS 1 bag of format 2.0"),
        ),
    ]
}

fn corpus() -> Vec<Case> {
    let html = "<img src=x onerror=alert(1)>";
    let mut cases = field_formats();
    cases.extend(robotics());
    cases.extend(vec![
        text(
            "empty file",
            "",
            Read {
                samples: 0,
                unreadable: 0,
                first_warning: "",
            },
        ),
        text(
            "header only",
            "gx,gy\n",
            Read {
                samples: 0,
                unreadable: 0,
                first_warning: "",
            },
        ),
        text(
            "one sample, no newline",
            "1.5",
            Read {
                samples: 1,
                unreadable: 0,
                first_warning: "",
            },
        ),
        text(
            "only unreadable words",
            "####\nERR\n-\n",
            Read {
                samples: 3,
                unreadable: 3,
                first_warning: "line 1: unreadable value \"####\"",
            },
        ),
        text(
            "NaN and Inf words",
            "1\nnan\ninf\n-inf\nInfinity\nNaN\n",
            Read {
                samples: 6,
                unreadable: 5,
                first_warning: "line 2: unreadable value \"nan\"",
            },
        ),
        text(
            "1e400 overflows f64",
            "1\n1e400\n",
            Read {
                samples: 2,
                unreadable: 1,
                first_warning: "line 2: unreadable value \"1e400\"",
            },
        ),
        text(
            "-0 is a number",
            "-0\n+3.5\n",
            Read {
                samples: 2,
                unreadable: 0,
                first_warning: "",
            },
        ),
        text(
            "hexadecimal is not a rate",
            "1\n0x10\n",
            Read {
                samples: 2,
                unreadable: 1,
                first_warning: "line 2: unreadable value \"0x10\"",
            },
        ),
        text(
            "1,2,3 in a ; file",
            "a;b\n1,2,3;4\n",
            Read {
                samples: 1,
                unreadable: 1,
                first_warning: "line 2: unreadable value \"1,2,3\"",
            },
        ),
        text(
            "mixed separators",
            "1,2\n3;4\n5\t6\n",
            Read {
                samples: 3,
                unreadable: 2,
                first_warning: "line 2: 1 field(s) where 2 were expected",
            },
        ),
        text(
            "ragged rows",
            "a,b,c\n1,2,3\n4,5\n6,7,8,9\n",
            Read {
                samples: 3,
                unreadable: 2,
                first_warning: "line 3: 2 field(s) where 3 were expected",
            },
        ),
        text(
            "separators only",
            "a,b,c\n,,\n1,2,3\n",
            Read {
                samples: 2,
                unreadable: 1,
                first_warning: "line 2: unreadable value \"\"",
            },
        ),
        text(
            "blank, CRLF and comment lines only",
            "\r\n\r\n# c\n% d\n#\n",
            Read {
                samples: 0,
                unreadable: 0,
                first_warning: "",
            },
        ),
        text(
            "BOM only",
            "\u{feff}",
            Read {
                samples: 0,
                unreadable: 0,
                first_warning: "",
            },
        ),
        text(
            "## is a word, not a comment",
            "1\n##\n2\n",
            Read {
                samples: 3,
                unreadable: 1,
                first_warning: "line 2: unreadable value \"##\"",
            },
        ),
        text(
            "quoted numbers",
            "\"a\",\"b\"\n\"1.5\",\"2\"\n",
            Read {
                samples: 1,
                unreadable: 0,
                first_warning: "",
            },
        ),
        text(
            "a 1000-digit number",
            &format!("1.{}1\n", "0".repeat(1000)),
            Read {
                samples: 1,
                unreadable: 0,
                first_warning: "",
            },
        ),
        text(
            "dangling exponent",
            "1\n1.5e\n",
            Read {
                samples: 2,
                unreadable: 1,
                first_warning: "line 2: unreadable value \"1.5e\"",
            },
        ),
        with(
            "a NUL inside a later line of text",
            "1\n2\u{0}\n3\n",
            ReaderOptions {
                format: Format::Text,
                ..Default::default()
            },
            Read {
                samples: 3,
                unreadable: 1,
                first_warning: "line 2: unreadable value",
            },
        ),
        with(
            "invalid UTF-8 in a value",
            [b'1', b'\n', 0xC3, 0x28, b'\n'].to_vec(),
            ReaderOptions::default(),
            Read {
                samples: 2,
                unreadable: 1,
                first_warning: "line 2: unreadable value",
            },
        ),
        with(
            "HTML as a column name",
            format!("{html},b\n1,2\n"),
            ReaderOptions {
                columns: vec![ColumnSelector::Name(html.into())],
                ..Default::default()
            },
            Read {
                samples: 1,
                unreadable: 0,
                first_warning: "",
            },
        ),
        with(
            "HTML in an unknown-column error",
            format!("{html},b\n1,2\n"),
            ReaderOptions {
                columns: vec![ColumnSelector::Name("gz".into())],
                ..Default::default()
            },
            Error("\"gz\" is not in the header on line 1: <img src=x onerror=alert(1)>, b"),
        ),
        with(
            "duplicate header names take the first",
            "a,a\n1,2\n",
            ReaderOptions {
                columns: vec![ColumnSelector::Name("a".into())],
                ..Default::default()
            },
            Read {
                samples: 1,
                unreadable: 0,
                first_warning: "",
            },
        ),
        with(
            "10,000 columns",
            format!(
                "{}\n{}\n",
                (0..10_000)
                    .map(|i| format!("c{i}"))
                    .collect::<Vec<_>>()
                    .join(","),
                vec!["1"; 10_000].join(",")
            ),
            ReaderOptions {
                columns: vec![ColumnSelector::Name("c9999".into())],
                ..Default::default()
            },
            Read {
                samples: 1,
                unreadable: 0,
                first_warning: "",
            },
        ),
        with(
            "column index out of range",
            "1,2\n",
            ReaderOptions {
                columns: vec![ColumnSelector::Index(2)],
                ..Default::default()
            },
            Error("column 2 does not exist: line 1 has 2 column(s)"),
        ),
        with(
            "column name without a header",
            "1,2\n",
            ReaderOptions {
                columns: vec![ColumnSelector::Name("gx".into())],
                ..Default::default()
            },
            Error("given by name, but the file has no header line"),
        ),
        with(
            "time column missing",
            "t,g\n0,1\n",
            ReaderOptions {
                time_column: Some(ColumnSelector::Name("time".into())),
                ..Default::default()
            },
            Error("timeColumn \"time\" is not in the header"),
        ),
        with(
            "a 10 MB single line",
            vec![b'7'; 10 << 20],
            ReaderOptions::default(),
            Error("line 1 is longer than 1048576 bytes"),
        ),
        with(
            "binary junk read as text",
            (0..4096u32)
                .map(|i| (i.wrapping_mul(2_654_435_761) >> 24) as u8)
                .collect::<Vec<u8>>(),
            ReaderOptions {
                format: Format::Text,
                ..Default::default()
            },
            Error("line 1 holds NUL bytes"),
        ),
        with(
            "UTF-16 LE with BOM",
            [&[0xFF, 0xFE][..], &utf16le("rate\n1.5\n2.5\n")].concat(),
            ReaderOptions::default(),
            Error("UTF-16"),
        ),
        with(
            "UTF-16 BE with BOM",
            [0xFE, 0xFF, 0, b'1', 0, b'\n'].to_vec(),
            ReaderOptions::default(),
            Error("UTF-16"),
        ),
        with(
            "UTF-16 LE without BOM",
            utf16le(&"rate\n1.5\n2.5\n".repeat(10)),
            ReaderOptions::default(),
            Error("UTF-16"),
        ),
        with(
            "timestamps going backwards",
            "t,g\n0,1\n1,2\n0.5,3\n2,4\n",
            timed(),
            Read {
                samples: 3,
                unreadable: 0,
                first_warning: "line 4: timestamp 0.5 goes back in time (1); the sample is dropped",
            },
        ),
        with(
            "timestamps repeating",
            "t,g\n0,1\n1,2\n1,3\n2,4\n",
            timed(),
            Read {
                samples: 3,
                unreadable: 0,
                first_warning:
                    "line 4: timestamp 1 repeats the previous timestamp (1); the sample is dropped",
            },
        ),
        with(
            "a huge jump in time",
            "t,g\n0,1\n1,2\n1e12,3\n",
            timed(),
            Read {
                samples: 3,
                unreadable: 0,
                first_warning: "line 4: a jump of 999999999999 s is not a plausible dropout",
            },
        ),
        with(
            "a dropout",
            "t,g\n0,1\n1,2\n4,3\n",
            timed(),
            Read {
                samples: 5,
                unreadable: 0,
                first_warning:
                    "line 4: dropout of 2 sample(s) between t = 1 and t = 4; filled with NaN",
            },
        ),
        with(
            "all timestamps equal",
            "t,g\n5,1\n5,2\n5,3\n",
            timed(),
            Read {
                samples: 3,
                unreadable: 0,
                first_warning: "the time column never increases",
            },
        ),
        with(
            "an unreadable timestamp",
            "t,g\n0,1\n1,2\nxx,3\n3,4\n",
            timed(),
            Read {
                samples: 4,
                unreadable: 0,
                first_warning: "line 4: unreadable timestamp; the sample is taken as the next tick",
            },
        ),
        with(
            "truncated binary",
            [1.5f32.to_le_bytes(), 2.5f32.to_le_bytes()].concat()[..6].to_vec(),
            binary(BinaryFormat::F32Le),
            Read {
                samples: 1,
                unreadable: 0,
                first_warning: "the file ends inside frame 1 (2 of 4 bytes)",
            },
        ),
        with(
            "zero bytes as binary",
            Vec::new(),
            binary(BinaryFormat::F64Le),
            Read {
                samples: 0,
                unreadable: 0,
                first_warning: "",
            },
        ),
        with(
            "Inf in f64 binary",
            [1.0f64, f64::INFINITY]
                .iter()
                .flat_map(|v| v.to_le_bytes())
                .collect::<Vec<u8>>(),
            binary(BinaryFormat::F64Le),
            Read {
                samples: 2,
                unreadable: 1,
                first_warning: "frame 1 (byte 8 after the header): non-finite value",
            },
        ),
        with(
            "channels not dividing the length",
            vec![0u8; 10],
            ReaderOptions {
                format: Format::Binary(BinaryFormat::I16Le),
                channels: 3,
                ..Default::default()
            },
            Read {
                samples: 1,
                unreadable: 0,
                first_warning: "the file ends inside frame 1 (4 of 6 bytes)",
            },
        ),
        with(
            "a header longer than the file",
            vec![1u8; 10],
            ReaderOptions {
                format: Format::Binary(BinaryFormat::I16Le),
                header_bytes: 64,
                ..Default::default()
            },
            Read {
                samples: 0,
                unreadable: 0,
                first_warning: "",
            },
        ),
        with(
            "zero scale",
            "1\n",
            ReaderOptions {
                scale: 0.0,
                ..Default::default()
            },
            Error("option `scale`: must be a finite, non-zero factor (got 0)"),
        ),
        with(
            "NaN scale",
            "1\n",
            ReaderOptions {
                scale: f64::NAN,
                ..Default::default()
            },
            Error("option `scale`"),
        ),
        with(
            "no channels",
            "1\n",
            ReaderOptions {
                channels: 0,
                ..Default::default()
            },
            Error("option `channels`: must be at least 1"),
        ),
        with(
            "a channel beyond the frame",
            vec![0u8; 8],
            ReaderOptions {
                format: Format::Binary(BinaryFormat::F32Le),
                channels: 2,
                columns: vec![ColumnSelector::Index(2)],
                ..Default::default()
            },
            Error("option `column`: channel 2 does not exist in 2 channel(s)"),
        ),
        with(
            "a named channel in binary",
            vec![0u8; 8],
            ReaderOptions {
                format: Format::Binary(BinaryFormat::F32Le),
                columns: vec![ColumnSelector::Name("gx".into())],
                ..Default::default()
            },
            Error("binary files have no header"),
        ),
        with(
            "no column at all",
            "1\n",
            ReaderOptions {
                columns: vec![],
                ..Default::default()
            },
            Error("option `column`: choose between 1 and 16 columns"),
        ),
    ]);
    cases
}

fn run(case: &Case, chunk: usize) -> Result<(usize, ReadReport), String> {
    let mut reader = Reader::new(case.options.clone()).map_err(|e| e.to_string())?;
    let mut n = 0;
    for part in case.input.chunks(chunk.max(1)) {
        n += reader.push(part).map_err(|e| e.to_string())?.len();
    }
    n += reader.finish().map_err(|e| e.to_string())?.len();
    Ok((n, reader.report().clone()))
}

#[test]
fn every_corpus_input_gives_its_outcome_whole_and_in_chunks() {
    let corpus = corpus();
    assert!(corpus.len() >= 40, "the corpus has {} inputs", corpus.len());
    for case in &corpus {
        for chunk in [usize::MAX, 7] {
            let got = run(case, chunk);
            let name = format!("{} (chunk {chunk})", case.name);
            match (&case.outcome, got) {
                (Error(want), Err(message)) => assert!(
                    message.contains(want),
                    "{name}: error {message:?} lacks {want:?}"
                ),
                (Error(want), Ok((_, r))) => {
                    panic!("{name}: expected an error with {want:?}, read {r:?}")
                }
                (Read { .. }, Err(message)) => panic!("{name}: unexpected error {message}"),
                (
                    Read {
                        samples,
                        unreadable,
                        first_warning,
                    },
                    Ok((n, r)),
                ) => {
                    assert_eq!(
                        (r.samples, r.unreadable),
                        (*samples, *unreadable),
                        "{name}: {r:?}"
                    );
                    assert_eq!(
                        n as u64,
                        r.samples * case.options.columns.len() as u64,
                        "{name}"
                    );
                    match r.warnings.first() {
                        Some(w) => assert!(
                            !first_warning.is_empty() && w.starts_with(first_warning),
                            "{name}: first warning {w:?}, expected {first_warning:?}"
                        ),
                        None => assert!(
                            first_warning.is_empty(),
                            "{name}: no warning, expected {first_warning:?}"
                        ),
                    }
                }
            }
        }
    }
}

#[test]
fn a_2_gb_sparse_file_streams_in_bounded_memory() {
    // All zeros, as a sparse file reads: as text it is refused at once; as auto it is read as binary zeros.
    let zeros = vec![0u8; 1 << 20];
    let mut text = Reader::new(ReaderOptions {
        format: Format::Text,
        ..Default::default()
    })
    .unwrap();
    assert!(text.push(&zeros).unwrap_err().0.contains("NUL bytes"));
    let mut auto = Reader::new(ReaderOptions::default()).unwrap();
    let mut samples = 0;
    for _ in 0..2048 {
        let out = auto.push(&zeros).unwrap();
        assert!(out.iter().all(|&v| v == 0.0));
        samples += out.len();
    }
    samples += auto.finish().unwrap().len();
    let r = auto.report();
    assert_eq!(
        (r.format.as_str(), samples as u64, r.samples, r.unreadable),
        ("f32le", 1 << 29, 1 << 29, 0)
    );
}
