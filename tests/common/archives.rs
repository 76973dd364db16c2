//! gzip and zip files built in the tests (flate2 for deflate; the zip layout by hand, per PKWARE APPNOTE 6.3.10),
//! so that every container path can be exercised without fixtures.

use std::io::Write;

pub fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    e.write_all(bytes).unwrap();
    e.finish().unwrap()
}

pub fn deflate(bytes: &[u8]) -> Vec<u8> {
    let mut e = flate2::write::DeflateEncoder::new(Vec::new(), flate2::Compression::default());
    e.write_all(bytes).unwrap();
    e.finish().unwrap()
}

fn crc32(bytes: &[u8]) -> u32 {
    let mut c = flate2::Crc::new();
    c.update(bytes);
    c.sum()
}

/// How one zip entry is written.
#[derive(Clone, Copy)]
pub struct Way {
    /// 8 = deflate, 0 = stored (or any other method number, written stored).
    pub method: u16,
    /// Sizes in a data descriptor after the data (flag bit 3), zeros in the local header.
    pub descriptor: bool,
    /// Sizes in a zip64 extra field (0xFFFFFFFF in the header).
    pub zip64: bool,
    pub flags: u16,
}

pub const DEFLATE: Way = Way {
    method: 8,
    descriptor: false,
    zip64: false,
    flags: 0,
};
pub const STORED: Way = Way {
    method: 0,
    ..DEFLATE
};

/// A zip of `(name, content, way)` entries, with its central directory.
pub fn zip(entries: &[(&str, &[u8], Way)]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut central = Vec::new();
    for &(name, content, way) in entries {
        let data = if way.method == 8 {
            deflate(content)
        } else {
            content.to_vec()
        };
        let crc = crc32(content);
        let offset = out.len() as u32;
        let flags = way.flags | if way.descriptor { 8 } else { 0 };
        let (csize, size) = if way.zip64 {
            (u32::MAX, u32::MAX)
        } else if way.descriptor {
            (0, 0)
        } else {
            (data.len() as u32, content.len() as u32)
        };
        let extra: Vec<u8> = if way.zip64 {
            [
                &1u16.to_le_bytes()[..],
                &16u16.to_le_bytes(),
                &(content.len() as u64).to_le_bytes(),
                &(data.len() as u64).to_le_bytes(),
            ]
            .concat()
        } else {
            Vec::new()
        };
        let header = |sig: u32, central: bool| -> Vec<u8> {
            let mut h = sig.to_le_bytes().to_vec();
            if central {
                h.extend(20u16.to_le_bytes()); // made by
            }
            h.extend(20u16.to_le_bytes()); // needed
            h.extend(flags.to_le_bytes());
            h.extend(way.method.to_le_bytes());
            h.extend([0, 0, 0, 0]); // time, date
            h.extend(if way.descriptor && !central { 0 } else { crc }.to_le_bytes());
            h.extend(
                if central && !way.zip64 {
                    data.len() as u32
                } else {
                    csize
                }
                .to_le_bytes(),
            );
            h.extend(
                if central && !way.zip64 {
                    content.len() as u32
                } else {
                    size
                }
                .to_le_bytes(),
            );
            h.extend((name.len() as u16).to_le_bytes());
            h.extend((extra.len() as u16).to_le_bytes());
            if central {
                h.extend([0u8; 8]); // comment length, disk, internal and external attributes
                h.extend([0u8; 2]);
                h.extend(offset.to_le_bytes());
            }
            h.extend(name.as_bytes());
            h.extend(&extra);
            h
        };
        out.extend(header(0x0403_4b50, false));
        out.extend(&data);
        if way.descriptor {
            out.extend(0x0807_4b50u32.to_le_bytes());
            out.extend(crc.to_le_bytes());
            if way.zip64 {
                out.extend((data.len() as u64).to_le_bytes());
                out.extend((content.len() as u64).to_le_bytes());
            } else {
                out.extend((data.len() as u32).to_le_bytes());
                out.extend((content.len() as u32).to_le_bytes());
            }
        }
        central.extend(header(0x0201_4b50, true));
    }
    let (cd_offset, cd_size) = (out.len() as u32, central.len() as u32);
    out.extend(central);
    out.extend(0x0605_4b50u32.to_le_bytes());
    out.extend([0u8; 4]);
    out.extend((entries.len() as u16).to_le_bytes());
    out.extend((entries.len() as u16).to_le_bytes());
    out.extend(cd_size.to_le_bytes());
    out.extend(cd_offset.to_le_bytes());
    out.extend([0u8; 2]);
    out
}

/// A LAS 2.0 file: a time index (unit `index_unit`) and the curves, `rows` of values (NULL where `None`).
pub fn las(index_unit: &str, curves: &[&str], rows: &[Vec<Option<f64>>]) -> String {
    let mut s = String::from(
        "~VERSION INFORMATION\n VERS.   2.0 : CWLS LOG ASCII STANDARD - VERSION 2.0\n WRAP.   NO  : ONE LINE PER STEP\n",
    );
    s += "~WELL INFORMATION\n STRT.S  0 : START\n NULL.   -999.25 : NULL VALUE\n WELL.   TEST-1 : WELL\n";
    s += &format!("~CURVE INFORMATION\n TIME.{index_unit}  : ELAPSED TIME\n");
    for c in curves {
        s += &format!(" {c}.DEG/H  : GYRO RATE\n");
    }
    s += "~PARAMETER INFORMATION\n~OTHER\n free text here\n~A  TIME";
    for c in curves {
        s += &format!("  {c}");
    }
    s += "\n";
    for row in rows {
        let fields: Vec<String> = row
            .iter()
            .map(|v| v.map_or("-999.25".to_string(), |v| format!("{v}")))
            .collect();
        s += &fields.join("   ");
        s += "\n";
    }
    s
}
