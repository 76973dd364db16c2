//! A chunk's records, decompressed whole (a chunk is a bounded block, 768 KiB to a few MiB as recorders write
//! them): ROS 1 bags use "none", "bz2" and "lz4" (the LZ4 frame format), MCAP "", "lz4" (frame) and "zstd".
//! The decoders are pure Rust and build for wasm32: `bzip2` on libbz2-rs-sys, `lz4_flex`, `ruzstd`.

use std::borrow::Cow;
use std::io::Read;

/// The most bytes a chunk may hold, compressed or not: it is decoded in memory, so a declared size beyond this is a
/// corrupt file, not a recording (recorders write chunks of 768 KiB to 4 MiB).
pub(super) const MAX_CHUNK_BYTES: u64 = 64 << 20;

/// `data` decompressed to exactly `size` bytes.
pub(super) fn decompress<'a>(
    compression: &str,
    data: &'a [u8],
    size: u64,
) -> Result<Cow<'a, [u8]>, String> {
    if size > MAX_CHUNK_BYTES {
        return Err(format!(
            "declares {size} uncompressed bytes, more than a chunk holds ({MAX_CHUNK_BYTES}): the file is corrupt"
        ));
    }
    let reader: Box<dyn Read + 'a> = match compression {
        "" | "none" => {
            if data.len() as u64 != size {
                return Err(format!(
                    "declares {size} bytes but holds {} (uncompressed)",
                    data.len()
                ));
            }
            return Ok(Cow::Borrowed(data));
        }
        "bz2" => Box::new(bzip2::read::BzDecoder::new(data)),
        "lz4" => Box::new(lz4_flex::frame::FrameDecoder::new(data)),
        "zstd" => Box::new(
            ruzstd::decoding::StreamingDecoder::new(data)
                .map_err(|e| format!("is not zstd data ({e})"))?,
        ),
        other => {
            return Err(format!(
                "uses compression \"{other}\", which is not one of none, bz2, lz4 or zstd"
            ))
        }
    };
    let mut plain = Vec::with_capacity(size as usize);
    reader
        .take(size + 1)
        .read_to_end(&mut plain)
        .map_err(|e| format!("does not decompress as {compression} ({e})"))?;
    if plain.len() as u64 != size {
        return Err(format!(
            "decompresses to {}{} bytes, not the {size} it declares",
            plain.len(),
            if plain.len() as u64 > size { "+" } else { "" }
        ));
    }
    Ok(Cow::Owned(plain))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn every_compression_round_trips_and_a_wrong_size_is_refused() {
        let plain: Vec<u8> = (0..100_000u32).flat_map(|i| (i % 251).to_le_bytes()).collect();
        let mut bz = bzip2::write::BzEncoder::new(Vec::new(), bzip2::Compression::fast());
        bz.write_all(&plain).unwrap();
        let bz = bz.finish().unwrap();
        let mut lz = lz4_flex::frame::FrameEncoder::new(Vec::new());
        lz.write_all(&plain).unwrap();
        let lz = lz.finish().unwrap();
        let zs = ruzstd::encoding::compress_to_vec(&plain[..], ruzstd::encoding::CompressionLevel::Fastest);
        let n = plain.len() as u64;
        for (name, data) in [("none", &plain), ("bz2", &bz), ("lz4", &lz), ("zstd", &zs)] {
            assert_eq!(decompress(name, data, n).unwrap(), &plain[..], "{name}");
            assert!(decompress(name, data, n - 1).is_err(), "{name} longer than declared");
            assert!(decompress(name, data, n + 1).is_err(), "{name} shorter than declared");
            assert!(decompress(name, &data[..data.len() / 2], n).is_err(), "{name} cut");
        }
        assert!(decompress("brotli", &plain, n).unwrap_err().contains("brotli"));
        assert!(decompress("lz4", &lz, 1 << 40).unwrap_err().contains("corrupt"));
    }
}
