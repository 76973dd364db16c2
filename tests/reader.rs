//! The streaming reader: one test per rule with the exact report, and chunking properties.
#![cfg(not(target_arch = "wasm32"))]

use davar::ingest::{BinaryFormat, ColumnSelector, Format, ReadReport, Reader, ReaderOptions};
use proptest::prelude::*;

fn read(
    input: &[u8],
    options: ReaderOptions,
    chunks: &[usize],
) -> Result<(Vec<f64>, ReadReport), String> {
    let mut reader = Reader::new(options).map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    let mut rest = input;
    for &c in chunks.iter().cycle() {
        if rest.is_empty() {
            break;
        }
        let (now, later) = rest.split_at(c.clamp(1, rest.len()));
        out.extend(reader.push(now).map_err(|e| e.to_string())?);
        rest = later;
    }
    out.extend(reader.finish().map_err(|e| e.to_string())?);
    Ok((out, reader.report().clone()))
}

fn whole(input: &[u8], options: ReaderOptions) -> (Vec<f64>, ReadReport) {
    read(input, options, &[usize::MAX]).unwrap()
}

fn column(name: &str) -> ReaderOptions {
    ReaderOptions {
        columns: vec![ColumnSelector::Name(name.into())],
        ..Default::default()
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter()
        .map(|x| if x.is_nan() { u64::MAX } else { x.to_bits() })
        .collect()
}

#[test]
fn header_comments_crlf_bom_and_name_selection() {
    let input =
        "\u{feff}# logger v2\r\ntime\tgx\tgy\r\n0\t1.5\t2\r\n% note\r\n\r\n0.01\t-2e-3\t3\r\n";
    let (v, r) = whole(input.as_bytes(), column("gy"));
    assert_eq!(v, vec![2.0, 3.0]);
    assert_eq!(r.format, "text");
    assert_eq!(
        r.columns,
        Some(vec!["time".into(), "gx".into(), "gy".into()])
    );
    assert_eq!((r.samples, r.unreadable), (2, 0));
    assert!(r.warnings.is_empty());
}

#[test]
fn decimal_comma_with_semicolons() {
    let (v, r) = whole(
        b"t;rate\n0,00;1,25\n0,01;-3,5e-1\n",
        ReaderOptions {
            columns: vec![ColumnSelector::Index(1)],
            time_column: Some(ColumnSelector::Index(0)),
            ..Default::default()
        },
    );
    assert_eq!(v, vec![1.25, -0.35]);
    assert_eq!(r.tau0, Some(0.01));
}

#[test]
fn every_kind_of_unreadable_word_is_a_counted_gap() {
    let mut input = b"w\n1\n####\nERR\n\"\"\nnan\n-\n1e999\n".to_vec();
    input.extend_from_slice(&[0xFF, 0xFE, b'3', b'\n']);
    input.extend_from_slice(b"2\n");
    let (v, r) = whole(&input, ReaderOptions::default());
    assert_eq!(
        bits(&v),
        bits(&[
            1.0,
            f64::NAN,
            f64::NAN,
            f64::NAN,
            f64::NAN,
            f64::NAN,
            f64::NAN,
            f64::NAN,
            2.0
        ])
    );
    assert_eq!((r.samples, r.unreadable), (9, 7));
    assert_eq!(
        r.warnings[0],
        "line 3: unreadable value \"####\" taken as missing"
    );
    assert!(
        r.warnings[6].starts_with("line 9: unreadable value"),
        "{:?}",
        r.warnings
    );
}

#[test]
fn a_line_with_the_wrong_number_of_fields_is_a_gap() {
    let (v, r) = whole(b"a,b\n1,2\n3\n4,5,6\n7,8\n", ReaderOptions::default());
    assert_eq!(bits(&v), bits(&[1.0, f64::NAN, f64::NAN, 7.0]));
    assert_eq!(r.unreadable, 2);
    assert_eq!(
        r.warnings,
        vec![
            "line 3: 1 field(s) where 2 were expected; taken as missing".to_string(),
            "line 4: 3 field(s) where 2 were expected; taken as missing".to_string(),
        ]
    );
}

#[test]
fn utf16_and_binary_given_as_text_are_clear_errors() {
    let utf16: Vec<u8> = "rate\n1.0\n2.0\n"
        .encode_utf16()
        .flat_map(|u| u.to_le_bytes())
        .collect();
    let with_bom = [&[0xFF, 0xFE][..], &utf16].concat();
    for input in [&utf16, &with_bom] {
        let e = read(input, ReaderOptions::default(), &[7]).unwrap_err();
        assert!(e.contains("UTF-16"), "{e}");
    }
    let e = read(
        &[1, 0, 0, 0, 9, 9],
        ReaderOptions {
            format: Format::Text,
            ..Default::default()
        },
        &[3],
    )
    .unwrap_err();
    assert!(e.contains("NUL bytes") && e.contains("line 1"), "{e}");
}

#[test]
fn auto_reads_binary_floats_and_says_so() {
    let values = [15.0f32, 15.2, 14.9, -3.5e-2, 0.0, 15.1, 16.0, 14.0];
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    let (v, r) = whole(&bytes, ReaderOptions::default());
    assert_eq!(r.format, "f32le");
    assert_eq!(v, values.iter().map(|&x| x as f64).collect::<Vec<_>>());
    assert!(r.warnings[0].contains("read as f32le"));
}

#[test]
fn binary_header_scale_channels_and_nan() {
    let mut bytes = vec![0xAB; 12]; // an acquisition header
    for (a, b) in [(1i16, -2i16), (3, 4), (5, 6)] {
        bytes.extend_from_slice(&a.to_le_bytes());
        bytes.extend_from_slice(&b.to_le_bytes());
    }
    let opts = ReaderOptions {
        format: Format::Binary(BinaryFormat::I16Le),
        channels: 2,
        columns: vec![ColumnSelector::Index(1)],
        scale: 0.25,
        header_bytes: 12,
        ..Default::default()
    };
    for chunk in [1, 5, 100] {
        let (v, r) = read(&bytes, opts.clone(), &[chunk]).unwrap();
        assert_eq!(v, vec![-0.5, 1.0, 1.5]);
        assert_eq!((r.format.as_str(), r.samples), ("i16le", 3));
    }
    let floats: Vec<u8> = [1.0f64, f64::NAN, 3.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let (v, r) = whole(
        &floats,
        ReaderOptions {
            format: Format::Binary(BinaryFormat::F64Le),
            ..Default::default()
        },
    );
    assert_eq!(bits(&v), bits(&[1.0, f64::NAN, 3.0]));
    assert_eq!(
        r.warnings,
        vec!["frame 1 (byte 8 after the header): non-finite value taken as missing".to_string()]
    );
}

/// 400 Hz with jitter, a dropout of 7 samples, a repeated and a backward timestamp.
#[test]
fn timestamps_give_tau0_fill_dropouts_and_drop_bad_stamps() {
    let mut lines = vec!["t,gx".to_string()];
    let mut expected = Vec::new();
    for j in 0..1000u32 {
        if (500..507).contains(&j) {
            expected.push(f64::NAN);
            continue;
        }
        let jitter = if j % 2 == 0 { 1e-5 } else { -1e-5 };
        lines.push(format!("{},{}", j as f64 * 0.0025 + jitter, j));
        expected.push(j as f64);
        if j == 700 {
            lines.push(format!("{},{}", j as f64 * 0.0025 + jitter, 9999)); // repeated
        }
        if j == 800 {
            lines.push(format!("{},{}", 0.5, 8888)); // backward
        }
    }
    let input = lines.join("\n");
    let opts = ReaderOptions {
        columns: vec![ColumnSelector::Name("gx".into())],
        time_column: Some(ColumnSelector::Name("t".into())),
        ..Default::default()
    };
    let (v, r) = whole(input.as_bytes(), opts.clone());
    assert_eq!(bits(&v), bits(&expected));
    assert!((r.tau0.unwrap() - 0.0025).abs() < 3e-5, "{:?}", r.tau0);
    assert_eq!((r.dropouts, r.inserted, r.time_errors), (1, 7, 2));
    assert!(
        r.jitter.unwrap() > 5e-6 && r.jitter.unwrap() < 3e-5,
        "{:?}",
        r.jitter
    );
    // Line numbers count the header: sample j is on line j + 2 until the inserted lines.
    assert!(
        r.warnings
            .iter()
            .any(|w| w.starts_with("line 502: dropout of 7 sample(s)")),
        "{:?}",
        r.warnings
    );
    assert!(
        r.warnings
            .iter()
            .any(|w| w.starts_with("line 696: timestamp") && w.contains("repeats")),
        "{:?}",
        r.warnings
    );
    assert!(
        r.warnings
            .iter()
            .any(|w| w.starts_with("line 797: timestamp 0.5 goes back in time")),
        "{:?}",
        r.warnings
    );
    for chunk in [1, 3, 64, 4096] {
        assert_eq!(
            bits(&read(input.as_bytes(), opts.clone(), &[chunk]).unwrap().0),
            bits(&expected),
            "chunk {chunk}"
        );
    }
}

#[test]
fn splits_inside_crlf_numbers_and_utf8_sequences_do_not_matter() {
    let input = "température,vitesse°\r\n1.25,2.5\r\n-3.75,4e1\r\n";
    let opts = column("vitesse°");
    let reference = whole(input.as_bytes(), opts.clone());
    assert_eq!(reference.0, vec![2.5, 40.0]);
    for chunk in 1..input.len() {
        let got = read(input.as_bytes(), opts.clone(), &[chunk]).unwrap();
        assert_eq!(got.0, reference.0);
        assert_eq!(got.1, reference.1);
    }
}

#[test]
fn bad_selectors_and_endless_lines_are_errors_with_their_place() {
    assert!(read(
        b"1,2\n",
        ReaderOptions {
            columns: vec![ColumnSelector::Index(5)],
            ..Default::default()
        },
        &[9]
    )
    .unwrap_err()
    .contains("line 1"));
    assert!(read(b"gx,gy\n1,2\n", column("gz"), &[9])
        .unwrap_err()
        .contains("\"gz\" is not in the header on line 1"));
    assert!(read(b"1\n2\n", column("gz"), &[9])
        .unwrap_err()
        .contains("no header"));
    let long = vec![b'1'; 3 << 20];
    assert!(read(&long, ReaderOptions::default(), &[1 << 19])
        .unwrap_err()
        .contains("line 1 is longer than"));
}

fn field_strategy() -> impl Strategy<Value = (String, Option<f64>)> {
    prop_oneof![
        4 => (-1e6f64..1e6).prop_map(|v| (format!("{v}"), Some(v))),
        1 => (-1000i32..1000).prop_map(|v| (format!("{v}"), Some(v as f64))),
        1 => prop::sample::select(vec!["####", "ERR", "", "nan", "-", "1e999", "x@#"]).prop_map(|s| (s.to_string(), None)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn random_text_files_read_the_same_in_any_chunks(
        rows in prop::collection::vec(prop::collection::vec(field_strategy(), 3), 1..60),
        separator in prop::sample::select(vec![",", "\t", " ", ";"]),
        header in any::<bool>(), crlf in any::<bool>(), column in 0usize..3,
        chunks in prop::collection::vec(1usize..50, 1..8),
    ) {
        let eol = if crlf { "\r\n" } else { "\n" };
        let mut text = String::new();
        if header {
            text.push_str(&["a", "b", "c"].join(separator));
            text.push_str(eol);
        }
        // Whitespace separation cannot carry empty fields; such rows are written with a placeholder.
        let mut expected = Vec::new();
        for row in &rows {
            let fields: Vec<String> = row.iter().map(|(f, _)| if separator == " " && f.is_empty() { "-".into() } else if separator == ";" { f.replace('.', ",") } else { f.clone() }).collect();
            text.push_str(&fields.join(separator));
            text.push_str(eol);
            expected.push(row[column].1.unwrap_or(f64::NAN));
        }
        // A first data row without any number would be taken as a header: keep the property about data.
        prop_assume!(header || row_has_number(&rows[0]));
        let opts = ReaderOptions { columns: vec![ColumnSelector::Index(column)], ..Default::default() };
        let (whole_read, report) = read(text.as_bytes(), opts.clone(), &[usize::MAX]).unwrap();
        prop_assert_eq!(bits(&whole_read), bits(&expected));
        prop_assert_eq!(report.unreadable as usize, expected.iter().filter(|v| v.is_nan()).count());
        let (chunked, chunked_report) = read(text.as_bytes(), opts, &chunks).unwrap();
        prop_assert_eq!(bits(&chunked), bits(&whole_read));
        prop_assert_eq!(chunked_report, report);
    }

    #[test]
    fn binary_formats_round_trip(
        values in prop::collection::vec(-30000i32..30000, 1..200),
        format in prop::sample::select(vec![BinaryFormat::F32Le, BinaryFormat::F64Le, BinaryFormat::I16Le, BinaryFormat::I32Le]),
        channels in 1usize..4, header in 0usize..16,
        chunks in prop::collection::vec(1usize..40, 1..6),
    ) {
        let mut bytes = vec![7u8; header];
        for &v in &values {
            for ch in 0..channels {
                let x = v + ch as i32;
                match format {
                    BinaryFormat::F32Le => bytes.extend_from_slice(&(x as f32).to_le_bytes()),
                    BinaryFormat::F64Le => bytes.extend_from_slice(&(x as f64).to_le_bytes()),
                    BinaryFormat::I16Le => bytes.extend_from_slice(&(x as i16).to_le_bytes()),
                    BinaryFormat::I32Le => bytes.extend_from_slice(&x.to_le_bytes()),
                }
            }
        }
        let channel = channels - 1;
        let opts = ReaderOptions { format: Format::Binary(format), channels, columns: vec![ColumnSelector::Index(channel)], header_bytes: header, ..Default::default() };
        let (got, _) = read(&bytes, opts, &chunks).unwrap();
        prop_assert_eq!(got, values.iter().map(|&v| (v + channel as i32) as f64).collect::<Vec<_>>());
    }
}

fn row_has_number(row: &[(String, Option<f64>)]) -> bool {
    row.iter().any(|(_, v)| v.is_some())
}

#[test]
fn several_columns_come_out_interleaved_with_dropouts_filled_per_record() {
    let mut text = String::from("t,gx,gy,gz\n");
    for j in 0..300 {
        if j == 100 {
            continue; // a lost record
        }
        text.push_str(&format!(
            "{},{},{},{}\n",
            j as f64 * 0.01,
            j,
            if j == 50 {
                "ERR".to_string()
            } else {
                (-j).to_string()
            },
            j * 10
        ));
    }
    let opts = ReaderOptions {
        columns: vec![
            ColumnSelector::Name("gz".into()),
            ColumnSelector::Name("gx".into()),
            ColumnSelector::Index(2),
        ],
        time_column: Some(ColumnSelector::Name("t".into())),
        ..Default::default()
    };
    for chunk in [5, 1 << 20] {
        let (v, r) = read(text.as_bytes(), opts.clone(), &[chunk]).unwrap();
        assert_eq!(v.len(), 300 * 3);
        assert_eq!(&v[3 * 99..3 * 99 + 3], &[990.0, 99.0, -99.0]);
        assert!(
            v[300..303].iter().all(|x| x.is_nan()),
            "record 100 was lost"
        );
        assert!(v[3 * 50 + 2].is_nan() && v[3 * 50] == 500.0);
        assert_eq!(
            (r.samples, r.unreadable, r.dropouts, r.inserted),
            (300, 1, 1, 1)
        );
    }
    let bytes: Vec<u8> = (0..4i32)
        .flat_map(|j| [j, 10 * j, 100 * j])
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let opts = ReaderOptions {
        format: Format::Binary(BinaryFormat::I32Le),
        channels: 3,
        columns: vec![ColumnSelector::Index(2), ColumnSelector::Index(0)],
        ..Default::default()
    };
    assert_eq!(
        whole(&bytes, opts).0,
        vec![0.0, 0.0, 100.0, 1.0, 200.0, 2.0, 300.0, 3.0]
    );
    let twice = ReaderOptions {
        columns: vec![ColumnSelector::Index(0), ColumnSelector::Index(0)],
        ..Default::default()
    };
    assert!(read(b"1,2\n", twice, &[4])
        .unwrap_err()
        .contains("chosen twice"));
}

#[test]
fn auto_tells_the_binary_types_apart() {
    let series: Vec<f64> = (0..300)
        .map(|j| 15.0 + (j as f64 * 0.37).sin() * 3.0)
        .collect();
    let f32s: Vec<u8> = series
        .iter()
        .flat_map(|&v| (v as f32).to_le_bytes())
        .collect();
    let f64s: Vec<u8> = series.iter().flat_map(|&v| v.to_le_bytes()).collect();
    let round_f64s: Vec<u8> = (0..300).flat_map(|j| (j as f64).to_le_bytes()).collect();
    let i32s: Vec<u8> = (0..300)
        .flat_map(|j: i32| (j * 1000 - 150_000).to_le_bytes())
        .collect();
    let i16s: Vec<u8> = (0..600)
        .flat_map(|j: i16| (j * 50 - 15_000).to_le_bytes())
        .collect();
    for (bytes, want) in [
        (&f32s, "f32le"),
        (&f64s, "f64le"),
        (&round_f64s, "f64le"),
        (&i32s, "i32le"),
        (&i16s, "i16le"),
    ] {
        assert_eq!(whole(bytes, ReaderOptions::default()).1.format, want);
    }
}
