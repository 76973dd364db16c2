//! Raw little-endian binary: interleaved frames of `channels` values of one numeric type.

use super::{warn, ColumnSelector, ReadReport, ReaderOptions};
use crate::OptionError;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinaryFormat {
    F32Le,
    F64Le,
    I16Le,
    I32Le,
}

impl BinaryFormat {
    pub fn name(self) -> &'static str {
        match self {
            Self::F32Le => "f32le",
            Self::F64Le => "f64le",
            Self::I16Le => "i16le",
            Self::I32Le => "i32le",
        }
    }

    /// The likeliest type of a binary recording from its first bytes. f32 is tried first: true f64 data read
    /// as f32 shows the random low halves of its mantissas as wild exponents (or, for round values, zeros in
    /// every other place), while f32 data read as f64 can look plausible. Then f64, then 32-bit integers that
    /// stay small, else 16-bit integers.
    pub fn guess(bytes: &[u8]) -> Self {
        let head = &bytes[..bytes.len().min(4096)];
        let values = |format: Self| -> Vec<f64> {
            head.chunks_exact(format.width())
                .map(|b| format.decode(b))
                .collect()
        };
        let plausible = |v: &f64| *v == 0.0 || (v.is_finite() && (1e-9..1e9).contains(&v.abs()));
        let share = |v: &[f64], keep: &dyn Fn(&f64) -> bool| {
            if v.is_empty() {
                0.0
            } else {
                v.iter().filter(|x| keep(x)).count() as f64 / v.len() as f64
            }
        };
        let as_f32 = values(Self::F32Le);
        let low_halves: Vec<f64> = as_f32.iter().step_by(2).copied().collect();
        let f64_round_values =
            share(&low_halves, &|v| *v == 0.0) > 0.5 && share(&as_f32, &|v| *v == 0.0) < 0.75;
        if !as_f32.is_empty() && share(&as_f32, &plausible) >= 0.95 && !f64_round_values {
            Self::F32Le
        } else if head.len() >= 8 && share(&values(Self::F64Le), &plausible) >= 0.95 {
            Self::F64Le
        } else if share(&values(Self::I32Le), &|v| v.abs() < (1 << 24) as f64) >= 0.95 {
            Self::I32Le
        } else {
            Self::I16Le
        }
    }

    fn width(self) -> usize {
        match self {
            Self::I16Le => 2,
            Self::F32Le | Self::I32Le => 4,
            Self::F64Le => 8,
        }
    }

    fn decode(self, b: &[u8]) -> f64 {
        match self {
            Self::F32Le => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Self::F64Le => f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]),
            Self::I16Le => i16::from_le_bytes([b[0], b[1]]) as f64,
            Self::I32Le => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        }
    }
}

pub(super) struct BinaryDecoder {
    format: BinaryFormat,
    selected: Vec<usize>,
    frame: usize,
    scale: f64,
    /// Bytes of the frame cut by the chunk boundary.
    carry: Vec<u8>,
    frames: u64,
    /// Header bytes still to skip.
    skip: usize,
}

impl BinaryDecoder {
    pub fn new(format: BinaryFormat, options: &ReaderOptions) -> Result<Self, OptionError> {
        let selected = options
            .columns
            .iter()
            .map(|c| match c {
                ColumnSelector::Index(i) if *i < options.channels => Ok(*i),
                ColumnSelector::Index(i) => Err(OptionError::new(
                    "column",
                    format!(
                        "channel {i} does not exist in {} channel(s) (channels count from 0)",
                        options.channels
                    ),
                )),
                ColumnSelector::Name(name) => Err(OptionError::new(
                    "column",
                    format!("binary files have no header; give a channel index, not \"{name}\""),
                )),
            })
            .collect::<Result<Vec<_>, _>>()?;
        let frame = format.width() * options.channels;
        Ok(Self {
            format,
            selected,
            frame,
            scale: options.scale,
            carry: Vec::with_capacity(frame),
            frames: 0,
            skip: options.header_bytes,
        })
    }

    pub fn push(&mut self, mut bytes: &[u8], out: &mut Vec<f64>, report: &mut ReadReport) {
        let skipped = self.skip.min(bytes.len());
        self.skip -= skipped;
        bytes = &bytes[skipped..];
        if !self.carry.is_empty() {
            let need = (self.frame - self.carry.len()).min(bytes.len());
            self.carry.extend_from_slice(&bytes[..need]);
            bytes = &bytes[need..];
            if self.carry.len() < self.frame {
                return;
            }
            let frame = std::mem::take(&mut self.carry);
            self.decode_frames(&frame, out, report);
        }
        let whole = bytes.len() / self.frame * self.frame;
        out.reserve(whole / self.frame * self.selected.len());
        self.decode_frames(&bytes[..whole], out, report);
        self.carry.extend_from_slice(&bytes[whole..]);
    }

    fn frames_of<const W: usize>(
        &mut self,
        bytes: &[u8],
        out: &mut Vec<f64>,
        report: &mut ReadReport,
        decode: impl Fn([u8; W]) -> f64,
    ) {
        let value = |frame: &[u8], channel: usize| {
            decode(
                frame[channel * W..(channel + 1) * W]
                    .try_into()
                    .expect("W bytes"),
            )
        };
        if let [channel] = self.selected[..] {
            // The common case, one channel: a plain decoding loop (f32 in wasm: four at a time), then a pass to find
            // the non-finite values if there are any.
            let first = out.len();
            let scale = self.scale;
            let all_finite = match () {
                #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
                () if self.frame == 4 && self.format == BinaryFormat::F32Le => {
                    f32_samples(bytes, scale, out)
                }
                () => {
                    out.extend(
                        bytes
                            .chunks_exact(self.frame)
                            .map(|frame| value(frame, channel) * scale),
                    );
                    out[first..].iter().all(|v| v.is_finite())
                }
            };
            if !all_finite {
                for i in first..out.len() {
                    if !out[i].is_finite() {
                        let frame = self.frames + (i - first) as u64;
                        self.report_missing(frame, channel, report);
                        out[i] = f64::NAN;
                    }
                }
            }
            self.frames += (out.len() - first) as u64;
            return;
        }
        for frame in bytes.chunks_exact(self.frame) {
            for &channel in &self.selected {
                let v = value(frame, channel);
                if v.is_finite() {
                    out.push(v * self.scale);
                } else {
                    self.report_missing(self.frames, channel, report);
                    out.push(f64::NAN);
                }
            }
            self.frames += 1;
        }
    }

    fn report_missing(&self, frame: u64, channel: usize, report: &mut ReadReport) {
        report.unreadable += 1;
        let byte = frame * self.frame as u64 + (channel * self.format.width()) as u64;
        warn(
            report,
            format!(
                "frame {frame} (byte {byte} after the header): non-finite value taken as missing"
            ),
        );
    }

    pub fn finish(&mut self, report: &mut ReadReport) {
        if !self.carry.is_empty() {
            warn(
                report,
                format!(
                    "the file ends inside frame {} ({} of {} bytes); that frame was dropped",
                    self.frames,
                    self.carry.len(),
                    self.frame
                ),
            );
            self.carry.clear();
        }
    }

    /// Decodes whole frames; one monomorphic loop per type, since a per-value match costs more than decoding.
    fn decode_frames(&mut self, frames: &[u8], out: &mut Vec<f64>, report: &mut ReadReport) {
        match self.format {
            BinaryFormat::F32Le => {
                self.frames_of::<4>(frames, out, report, |b| f32::from_le_bytes(b) as f64)
            }
            BinaryFormat::F64Le => self.frames_of::<8>(frames, out, report, f64::from_le_bytes),
            BinaryFormat::I16Le => {
                self.frames_of::<2>(frames, out, report, |b| i16::from_le_bytes(b) as f64)
            }
            BinaryFormat::I32Le => {
                self.frames_of::<4>(frames, out, report, |b| i32::from_le_bytes(b) as f64)
            }
        }
    }
}

/// Appends the f32 samples of `bytes` (one channel), times `scale`, to `out`; returns whether all are finite.
/// simd128, four samples a step: promoted exactly and scaled as the scalar code does (the same bits), their
/// finiteness kept as a lane mask instead of a second pass.
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
fn f32_samples(bytes: &[u8], scale: f64, out: &mut Vec<f64>) -> bool {
    use core::arch::wasm32::*;
    let samples = bytes.len() / 4;
    let first = out.len();
    out.reserve(samples);
    let blocks = samples / 4;
    let (factor, infinity) = (f64x2_splat(scale), f64x2_splat(f64::INFINITY));
    let mut finite = i64x2_splat(-1);
    // SAFETY: block b reads bytes[16b..16b + 16] (within `bytes`) and writes out[first + 4b..first + 4b + 4],
    // within the capacity reserved above; the length is set once they are written.
    unsafe {
        let (from, to) = (bytes.as_ptr(), out.as_mut_ptr().add(first));
        for b in 0..blocks {
            let four = v128_load(from.add(16 * b) as *const v128);
            let low = f64x2_mul(f64x2_promote_low_f32x4(four), factor);
            let high = f64x2_mul(
                f64x2_promote_low_f32x4(i64x2_shuffle::<1, 1>(four, four)),
                factor,
            );
            v128_store(to.add(4 * b) as *mut v128, low);
            v128_store(to.add(4 * b + 2) as *mut v128, high);
            finite = v128_and(
                finite,
                v128_and(
                    f64x2_lt(f64x2_abs(low), infinity),
                    f64x2_lt(f64x2_abs(high), infinity),
                ),
            );
        }
        out.set_len(first + 4 * blocks);
    }
    let rest = &bytes[16 * blocks..4 * samples];
    out.extend(
        rest.chunks_exact(4)
            .map(|b| BinaryFormat::F32Le.decode(b) * scale),
    );
    i64x2_all_true(finite) && out[first + 4 * blocks..].iter().all(|v| v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::super::{Format, Reader, ReaderOptions};
    use super::*;

    #[test]
    fn interleaved_channels_with_frames_cut_anywhere() {
        let mut bytes = Vec::new();
        for j in 0..10i16 {
            for ch in 0..3i16 {
                bytes.extend_from_slice(&(j * 10 + ch).to_le_bytes());
            }
        }
        bytes.push(0); // a truncated last frame
        for chunk in [1, 2, 5, 7, 64] {
            let opts = ReaderOptions {
                format: Format::Binary(BinaryFormat::I16Le),
                columns: vec![ColumnSelector::Index(2)],
                channels: 3,
                scale: 0.5,
                ..Default::default()
            };
            let mut reader = Reader::new(opts).unwrap();
            let mut out = Vec::new();
            for part in bytes.chunks(chunk) {
                out.extend(reader.push(part).unwrap());
            }
            out.extend(reader.finish().unwrap());
            assert_eq!(
                out,
                (0..10)
                    .map(|j| (j * 10 + 2) as f64 * 0.5)
                    .collect::<Vec<_>>(),
                "chunk {chunk}"
            );
            assert!(reader.report().warnings[0].contains("frame 10"));
        }
    }

    #[test]
    fn non_finite_floats_are_missing_and_bad_channels_are_option_errors() {
        let mut bytes = Vec::new();
        for v in [1.0f32, f32::NAN, f32::INFINITY, 2.0] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        let mut reader = Reader::new(ReaderOptions {
            format: Format::Binary(BinaryFormat::F32Le),
            ..Default::default()
        })
        .unwrap();
        let out = reader.push(&bytes).unwrap();
        assert_eq!((out[0], out[3], reader.report().unreadable), (1.0, 2.0, 2));
        assert!(out[1].is_nan() && out[2].is_nan());
        let e = Reader::new(ReaderOptions {
            format: Format::Binary(BinaryFormat::F64Le),
            columns: vec![ColumnSelector::Index(3)],
            channels: 2,
            ..Default::default()
        })
        .err()
        .unwrap();
        assert_eq!(e.option, "column");
    }
}
