//! The reader on what the field writes: gzip and zip containers streamed at any chunking, LAS 2.0 logs, and the
//! formats that are not recordings refused by name.
#![cfg(not(target_arch = "wasm32"))]

mod common;
use common::archives::{gzip, las, zip, Way, DEFLATE, STORED};
use davar::ingest::{
    zip_entries, BinaryFormat, ColumnSelector, Format, ReadReport, Reader, ReaderOptions,
};

/// Samples and report of `input` pushed `chunk` bytes at a time.
fn read(
    input: &[u8],
    options: &ReaderOptions,
    chunk: usize,
) -> Result<(Vec<f64>, ReadReport), String> {
    let mut reader = Reader::new(options.clone()).map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    for part in input.chunks(chunk.max(1)) {
        out.extend(reader.push(part).map_err(|e| e.to_string())?);
    }
    out.extend(reader.finish().map_err(|e| e.to_string())?);
    Ok((out, reader.report().clone()))
}

fn same(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

fn csv(rows: usize) -> String {
    let mut s = String::from("time_s,gx,gy\n");
    for j in 0..rows {
        s += &format!(
            "{:.2},{:.6},{:.6}\n",
            j as f64 * 0.01,
            (j as f64 * 0.37).sin(),
            (j as f64 * 0.11).cos()
        );
    }
    s
}

fn gyro_columns() -> ReaderOptions {
    ReaderOptions {
        columns: vec![
            ColumnSelector::Name("gx".into()),
            ColumnSelector::Name("gy".into()),
        ],
        time_column: Some(ColumnSelector::Name("time_s".into())),
        ..Default::default()
    }
}

#[test]
fn gzip_gives_the_plain_file_s_samples_at_any_chunking() {
    let text = csv(20_000);
    let options = gyro_columns();
    let (plain, plain_report) = read(text.as_bytes(), &options, usize::MAX).unwrap();
    let packed = gzip(text.as_bytes());
    for chunk in [1, 7, 4096, 65_536, usize::MAX] {
        let (got, r) = read(&packed, &options, chunk).unwrap();
        assert!(same(&got, &plain), "chunk {chunk}");
        assert_eq!(r.container.as_deref(), Some("gzip"));
        assert_eq!(
            (r.samples, r.tau0, r.format.as_str()),
            (plain_report.samples, plain_report.tau0, "text")
        );
    }
    // Two members in a row are one stream (gzip -c a >> f; gzip -c b >> f), trailing zero padding ignored.
    let (head, tail) = text.split_at(text.find("\n1.00,").unwrap() + 1);
    let mut two = [gzip(head.as_bytes()), gzip(tail.as_bytes())].concat();
    two.extend([0u8; 512]);
    assert!(same(&read(&two, &options, 1000).unwrap().0, &plain));
    // Binary content: a gzip of f32 samples read with its explicit format.
    let values: Vec<f32> = (0..10_000).map(|i| i as f32 * 0.5).collect();
    let raw: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    let f32le = ReaderOptions {
        format: Format::Binary(BinaryFormat::F32Le),
        ..Default::default()
    };
    let (got, r) = read(&gzip(&raw), &f32le, 333).unwrap();
    assert_eq!(got, values.iter().map(|&v| v as f64).collect::<Vec<_>>());
    assert_eq!(r.container.as_deref(), Some("gzip"));
}

#[test]
fn broken_gzip_says_what_and_where() {
    let packed = gzip(csv(5000).as_bytes());
    let options = gyro_columns();
    let truncated = &packed[..packed.len() / 2];
    let e = read(truncated, &options, 100).unwrap_err();
    assert!(e.contains("gzip data ends early at compressed byte"), "{e}");
    let mut corrupt = packed.clone();
    for b in &mut corrupt[40..60] {
        *b ^= 0x5a;
    }
    let e = read(&corrupt, &options, 100).unwrap_err();
    assert!(
        e.contains("compressed byte")
            && (e.contains("corrupt deflate data") || e.contains("fails its check")),
        "{e}"
    );
    let mut bad_crc = packed.clone();
    let n = bad_crc.len();
    bad_crc[n - 8] ^= 1;
    let e = read(&bad_crc, &options, usize::MAX).unwrap_err();
    assert!(e.contains("fails its check (CRC-32 or length)"), "{e}");
    let mut garbage_after = packed.clone();
    garbage_after.extend(b"not gzip at all");
    let e = read(&garbage_after, &options, usize::MAX).unwrap_err();
    assert!(e.contains("not another gzip member"), "{e}");
}

#[test]
fn a_gzip_that_inflates_to_hundreds_of_megabytes_streams() {
    // 64 MiB of "0\n" compresses about a thousandfold; pushed 64 KiB at a time, each push inflates a bounded step
    // at a time and hands back at most what its bytes can hold.
    let line = b"0\n".repeat(1 << 25);
    let packed = gzip(&line);
    assert!(packed.len() < 1 << 20, "{} compressed bytes", packed.len());
    let mut reader = Reader::new(ReaderOptions::default()).unwrap();
    let (mut samples, mut largest) = (0usize, 0usize);
    for part in packed.chunks(64 << 10) {
        let out = reader.push(part).unwrap();
        largest = largest.max(out.len());
        samples += out.len();
    }
    samples += reader.finish().unwrap().len();
    assert_eq!(samples, 1 << 25);
    assert!(
        largest <= (64 << 10) * 1032 / 2,
        "{largest} samples from one push"
    );
}

#[test]
fn zip_entries_are_read_by_name_or_alone() {
    let a = csv(3000);
    let b = csv(1500);
    let options = gyro_columns();
    let (plain_a, _) = read(a.as_bytes(), &options, usize::MAX).unwrap();
    let (plain_b, _) = read(b.as_bytes(), &options, usize::MAX).unwrap();
    let descriptor = Way {
        descriptor: true,
        ..DEFLATE
    };
    let zip64 = Way {
        zip64: true,
        ..DEFLATE
    };
    let stored_zip64 = Way {
        zip64: true,
        ..STORED
    };
    for way in [DEFLATE, STORED, descriptor, zip64, stored_zip64] {
        let archive = zip(&[
            ("__MACOSX/._a.csv", b"junk", STORED),
            ("run/a.csv", a.as_bytes(), way),
        ]);
        for chunk in [13, 4096, usize::MAX] {
            let (got, r) = read(&archive, &options, chunk).unwrap();
            assert!(
                same(&got, &plain_a),
                "method {} descriptor {} zip64 {}",
                way.method,
                way.descriptor,
                way.zip64
            );
            assert_eq!(r.container.as_deref(), Some("zip"));
            assert_eq!(r.entries.as_deref(), Some(&["run/a.csv".to_string()][..]));
        }
    }
    let both = zip(&[
        ("a.csv", a.as_bytes(), DEFLATE),
        ("b.csv", b.as_bytes(), descriptor),
    ]);
    let e = read(&both, &options, 100).unwrap_err();
    assert!(
        e.contains("the zip holds several files (a.csv, b.csv): choose one with the entry option"),
        "{e}"
    );
    let pick = |entry: &str| ReaderOptions {
        entry: Some(entry.into()),
        ..gyro_columns()
    };
    assert!(same(&read(&both, &pick("b.csv"), 100).unwrap().0, &plain_b));
    assert!(same(&read(&both, &pick("a.csv"), 100).unwrap().0, &plain_a));
    let e = read(&both, &pick("c.csv"), 100).unwrap_err();
    assert!(
        e.contains("entry \"c.csv\" is not in the zip; it holds a.csv, b.csv"),
        "{e}"
    );
    // The page lists the entries from the central directory before reading one.
    let tail_start = both.len().saturating_sub(300);
    assert_eq!(
        zip_entries(&both[tail_start..], tail_start as u64).unwrap(),
        ["a.csv", "b.csv"]
    );
    assert!(zip_entries(b"plain text, no zip", 0)
        .unwrap_err()
        .contains("no zip end-of-directory"));
}

#[test]
fn zips_that_cannot_be_read_are_refused_by_name() {
    let a = csv(100);
    let options = gyro_columns();
    let cases: [(Vec<u8>, &str); 6] = [
        (
            zip(&[
                ("[Content_Types].xml", b"<xml/>", DEFLATE),
                ("xl/sheet1.xml", b"<xml/>", DEFLATE),
            ]),
            "an Excel workbook (XLSX)",
        ),
        (
            zip(&[(
                "mimetype",
                b"application/vnd.oasis.opendocument.spreadsheet",
                STORED,
            )]),
            "an OpenDocument file",
        ),
        (
            zip(&[("a.csv", a.as_bytes(), Way { flags: 1, ..STORED })]),
            "is encrypted",
        ),
        (
            zip(&[(
                "a.csv",
                a.as_bytes(),
                Way {
                    method: 12,
                    ..STORED
                },
            )]),
            "compression method 12 (bzip2)",
        ),
        (
            zip(&[(
                "a.csv",
                a.as_bytes(),
                Way {
                    descriptor: true,
                    ..STORED
                },
            )]),
            "stored with its size after the data",
        ),
        (zip(&[("folder/", b"", STORED)]), "the zip holds no file"),
    ];
    for (archive, want) in cases {
        let e = read(&archive, &options, 50).unwrap_err();
        assert!(e.contains(want), "{want}: {e}");
    }
    let archive = zip(&[("a.csv", a.as_bytes(), DEFLATE)]);
    let e = read(&archive[..archive.len() / 2], &options, 50).unwrap_err();
    assert!(e.contains("the zip ends inside entry \"a.csv\""), "{e}");
    // A bomb's declared size means nothing: sizes are checked against what was inflated.
    let mut lying = archive.clone();
    lying[22..26].copy_from_slice(&u32::MAX.to_le_bytes());
    let e = read(&lying, &options, 50).unwrap_err();
    assert!(e.contains("fails its check (CRC-32 or size)"), "{e}");
}

#[test]
fn las_logs_are_read_by_curve_with_units_and_null_values() {
    let rows: Vec<Vec<Option<f64>>> = (0..2000)
        .map(|j| {
            let g = (j as f64 * 0.3).sin();
            vec![
                Some(j as f64 * 0.01),
                if j == 700 { None } else { Some(g) },
                Some(-g),
            ]
        })
        .collect();
    let file = las("S", &["GX", "GY"], &rows);
    let options = ReaderOptions {
        columns: vec![ColumnSelector::Name("GX".into())],
        ..Default::default()
    };
    for chunk in [9, 1024, usize::MAX] {
        let (got, r) = read(file.as_bytes(), &options, chunk).unwrap();
        assert_eq!(r.format, "las");
        assert_eq!(
            r.columns.as_deref(),
            Some(&["TIME".to_string(), "GX".into(), "GY".into()][..])
        );
        assert_eq!(
            r.units.as_deref(),
            Some(&["S".to_string(), "DEG/H".into(), "DEG/H".into()][..])
        );
        // The time index is the time column: τ0 from it.
        assert_eq!(r.tau0, Some(0.01));
        assert_eq!(got.len(), 2000);
        assert!(got[700].is_nan() && got[699].is_finite());
        assert_eq!(r.unreadable, 0);
        assert!(
            r.warnings
                .iter()
                .any(|w| w.starts_with("1 value(s) equal to the LAS NULL value (-999.25)")),
            "{:?}",
            r.warnings
        );
    }
    // An index in ms is converted; an explicit "las" format reads the same.
    let ms_rows: Vec<Vec<Option<f64>>> = rows
        .iter()
        .map(|r| vec![r[0].map(|t| t * 1000.0), r[1], r[2]])
        .collect();
    let explicit = ReaderOptions {
        format: Format::Las,
        ..options.clone()
    };
    let (got, r) = read(
        las("MS", &["GX", "GY"], &ms_rows).as_bytes(),
        &explicit,
        500,
    )
    .unwrap();
    assert_eq!((got.len(), r.tau0), (2000, Some(0.01)));
    // A LAS inside gzip.
    let (got, r) = read(&gzip(file.as_bytes()), &options, 777).unwrap();
    assert_eq!(
        (got.len(), r.format.as_str(), r.container.as_deref()),
        (2000, "las", Some("gzip"))
    );
    // Ragged data lines are named by their line in the file.
    let ragged = file.replacen("0.01   ", "0.01   1 2 3   ", 1);
    let (_, r) = read(ragged.as_bytes(), &options, usize::MAX).unwrap();
    let line = file.lines().position(|l| l.starts_with("0.01 ")).unwrap() + 1;
    assert!(
        r.warnings[0].starts_with(&format!("line {line}: 6 field(s) where 3 were expected")),
        "{:?}",
        r.warnings
    );
}

#[test]
fn las_files_that_cannot_be_read_say_why() {
    let rows = vec![vec![Some(0.0), Some(1.0)], vec![Some(0.5), Some(2.0)]];
    let good = las("S", &["GX"], &rows);
    let gx = ReaderOptions {
        columns: vec![ColumnSelector::Name("GX".into())],
        ..Default::default()
    };
    let cases: Vec<(String, ReaderOptions, &str)> = vec![
        (
            good.replace("TIME.S", "DEPT.M"),
            gx.clone(),
            "indexed by depth (DEPT, M)",
        ),
        (
            good.replace("WRAP.   NO", "WRAP.   YES"),
            gx.clone(),
            "wrapped (WRAP. YES",
        ),
        (
            good.replace("VERS.   2.0", "VERS.   3.0"),
            gx.clone(),
            "this is LAS 3.0, which is not read",
        ),
        (
            good.replace("-999.25 : NULL", "none : NULL"),
            gx.clone(),
            "the NULL value \"none\" is not a number",
        ),
        (
            good[..good.find("~A").unwrap()].to_string(),
            gx.clone(),
            "without its ~A (data) section",
        ),
        (
            good.replace(
                "~CURVE INFORMATION\n TIME.S  : ELAPSED TIME\n GX.DEG/H  : GYRO RATE\n",
                "",
            ),
            gx.clone(),
            "~A before any curve",
        ),
        (
            good.clone(),
            ReaderOptions::default(),
            "column TIME is this LAS log's time index; choose one of its curves: GX",
        ),
    ];
    for (file, options, want) in cases {
        let e = read(file.as_bytes(), &options, 64).unwrap_err();
        assert!(e.contains(want), "{want}: {e}");
    }
}

#[test]
fn known_formats_that_are_not_recordings_are_refused_by_name() {
    let cases: [(&[u8], &str); 10] = [
        (b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR", "a PNG image"),
        (b"\xff\xd8\xff\xe0\0\x10JFIF\0", "a JPEG image"),
        (b"%PDF-1.7\n%\xe2\xe3\xcf\xd3\n", "a PDF document"),
        (b"\x89HDF\r\n\x1a\n\0\0\0\0\0\x08\x08\0", "an HDF5 file"),
        (b"SQLite format 3\0\x10\0\x01\x01", "an SQLite database"),
        (b"7z\xbc\xaf\x27\x1c\0\x04", "a 7-Zip archive"),
        (b"\xfd7zXZ\0\0\x04\xe6\xd6\xb4\x46", "an xz-compressed file"),
        (b"BZh91AY&SY\x12\x34\x56\x78", "a bzip2-compressed file"),
        (
            b"\x28\xb5\x2f\xfd\x24\x00\x01\x00",
            "a zstd-compressed file",
        ),
        (b"#ROSBAG V1.2\nE\0\0\0", "a ROS bag of format 1.2"),
    ];
    for (head, want) in cases {
        let mut file = head.to_vec();
        file.resize(4096, 7);
        let e = read(&file, &ReaderOptions::default(), 5).unwrap_err();
        assert!(
            e.starts_with("the file is ") && e.contains(want),
            "{want}: {e}"
        );
        // Inside a gzip it is refused too.
        let e = read(&gzip(&file), &ReaderOptions::default(), 5).unwrap_err();
        assert!(e.contains(want), "gzip of {want}: {e}");
    }
    // A raw binary recording stays readable with its explicit format, whatever its first bytes happen to be.
    let mut raw = b"\x89PNG\r\n\x1a\n".to_vec();
    raw.resize(4000, 0);
    let f32le = ReaderOptions {
        format: Format::Binary(BinaryFormat::F32Le),
        ..Default::default()
    };
    assert_eq!(read(&raw, &f32le, 100).unwrap().0.len(), 1000);
}

#[test]
fn the_preview_sees_the_plain_lines_of_a_container() {
    let text = csv(2000);
    let head = |bytes: &[u8]| davar::ingest::plain_head(&bytes[..bytes.len().min(4096)], None, 64);
    assert_eq!(head(&gzip(text.as_bytes())), text.as_bytes()[..64]);
    assert_eq!(
        head(&zip(&[("a.csv", text.as_bytes(), DEFLATE)])),
        text.as_bytes()[..64]
    );
    assert_eq!(head(text.as_bytes()), text.as_bytes()[..64]);
    let two = zip(&[
        ("a.csv", b"first\n", STORED),
        ("b.csv", b"second\n", STORED),
    ]);
    assert_eq!(
        davar::ingest::plain_head(&two, Some("b.csv".into()), 64),
        b"second\n"
    );
}

#[test]
fn a_gzip_that_inflates_to_2_gib_streams_in_bounded_steps() {
    // 32 gzip members of 64 MiB of zeros each (gzip -c >> f, 32 times): 2 GiB of f32 zeros from about 2 MiB.
    let member = gzip(&vec![0u8; 64 << 20]);
    let f32le = ReaderOptions {
        format: Format::Binary(BinaryFormat::F32Le),
        ..Default::default()
    };
    let mut reader = Reader::new(f32le).unwrap();
    let (mut samples, mut largest) = (0usize, 0usize);
    for _ in 0..32 {
        for part in member.chunks(64 << 10) {
            let out = reader.push(part).unwrap();
            largest = largest.max(out.len());
            samples += out.len();
        }
    }
    samples += reader.finish().unwrap().len();
    assert_eq!(samples, 1 << 29);
    assert_eq!(reader.report().samples, 1 << 29);
    // One 64 KiB push holds at most 64 KiB × 1032 plain bytes: 16.5 M samples, never the whole 2 GiB.
    assert!(
        largest <= (64 << 10) * 1032 / 4,
        "{largest} samples from one push"
    );
}
