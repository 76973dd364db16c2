//! Ingest: byte chunks of a recording in, rate samples out, with chunk boundaries anywhere.
//!
//! A missing or unreadable sample becomes `NaN` (never 0), and the reader says what it did in its report.

mod binary;
mod text;
mod timestamps;

pub use binary::BinaryFormat;

use crate::OptionError;

/// A column (text) or channel (binary) to read: a 0-based index or a header name.
#[derive(Debug, Clone, PartialEq)]
pub enum ColumnSelector {
    Index(usize),
    Name(String),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Format {
    /// Text unless the first bytes are clearly binary (then an explicit binary format is required).
    #[default]
    Auto,
    Text,
    Binary(BinaryFormat),
}

impl Format {
    pub fn from_name(name: &str) -> Result<Self, OptionError> {
        Ok(match name {
            "auto" => Self::Auto,
            "text" => Self::Text,
            "f32le" => Self::Binary(BinaryFormat::F32Le),
            "f64le" => Self::Binary(BinaryFormat::F64Le),
            "i16le" => Self::Binary(BinaryFormat::I16Le),
            "i32le" => Self::Binary(BinaryFormat::I32Le),
            other => {
                return Err(OptionError::new(
                    "format",
                    format!(
                    "unknown format \"{other}\"; expected auto, text, f32le, f64le, i16le or i32le"
                ),
                ))
            }
        })
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct ReaderOptions {
    pub format: Format,
    /// The columns to read; with several, samples come out interleaved (one frame per record).
    pub columns: Vec<ColumnSelector>,
    pub time_column: Option<ColumnSelector>,
    pub channels: usize,
    pub scale: f64,
    /// Bytes to skip at the start of a binary file (an acquisition system's header).
    pub header_bytes: usize,
}

impl Default for ReaderOptions {
    fn default() -> Self {
        Self {
            format: Format::Auto,
            columns: vec![ColumnSelector::Index(0)],
            time_column: None,
            channels: 1,
            scale: 1.0,
            header_bytes: 0,
        }
    }
}

/// What the reader did, for the user.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReadReport {
    /// The format read: "text", "f32le", … (what `auto` chose).
    pub format: String,
    /// Samples delivered per column, including the NaN inserted for dropouts.
    pub samples: u64,
    /// Values that could not be read (each delivered as NaN).
    pub unreadable: u64,
    /// Sampling interval inferred from the time column (median interval).
    pub tau0: Option<f64>,
    /// Standard deviation of the regular sampling intervals (s).
    pub jitter: Option<f64>,
    /// Dropouts found in the time column, and the NaN samples inserted for them.
    pub dropouts: u64,
    pub inserted: u64,
    /// Repeated, backward or implausible timestamps.
    pub time_errors: u64,
    pub columns: Option<Vec<String>>,
    /// The first few findings, each with its line or byte.
    pub warnings: Vec<String>,
    /// Findings beyond those kept in `warnings`.
    pub more_warnings: u64,
}

/// A malformed recording: says what and where.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadError(pub String);

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ReadError {}

/// Warnings kept in the report; later ones are only counted.
const MAX_WARNINGS: usize = 20;

fn warn(report: &mut ReadReport, message: String) {
    if report.warnings.len() < MAX_WARNINGS {
        report.warnings.push(message);
    } else {
        report.more_warnings += 1;
    }
}

/// Bytes `format: "auto"` looks at before choosing (fewer only when the file is shorter).
const SNIFF_BYTES: usize = 1024;

enum Decoder {
    /// `auto`, until SNIFF_BYTES have arrived.
    Undecided(Vec<u8>),
    Text(text::TextDecoder),
    Binary(binary::BinaryDecoder),
}

pub struct Reader {
    options: ReaderOptions,
    decoder: Decoder,
    report: ReadReport,
}

impl Reader {
    pub fn new(options: ReaderOptions) -> Result<Self, OptionError> {
        if options.channels == 0 {
            return Err(OptionError::new("channels", "must be at least 1"));
        }
        if options.columns.is_empty() || options.columns.len() > text::MAX_COLUMNS {
            return Err(OptionError::new(
                "column",
                format!("choose between 1 and {} columns", text::MAX_COLUMNS),
            ));
        }
        if !(options.scale.is_finite() && options.scale != 0.0) {
            return Err(OptionError::new(
                "scale",
                format!("must be a finite, non-zero factor (got {})", options.scale),
            ));
        }
        let mut report = ReadReport::default();
        let decoder = match options.format {
            Format::Auto => Decoder::Undecided(Vec::new()),
            Format::Text => Decoder::Text(text::TextDecoder::new(&options)),
            Format::Binary(format) => {
                Decoder::Binary(binary::BinaryDecoder::new(format, &options)?)
            }
        };
        report.format = match options.format {
            Format::Auto => String::new(),
            Format::Text => "text".into(),
            Format::Binary(format) => format.name().into(),
        };
        Ok(Self {
            options,
            decoder,
            report,
        })
    }

    /// Decodes a chunk; returns the samples it completed.
    pub fn push(&mut self, bytes: &[u8]) -> Result<Vec<f64>, ReadError> {
        let mut out = Vec::new();
        if let Decoder::Undecided(sniffed) = &mut self.decoder {
            sniffed.extend_from_slice(bytes);
            if sniffed.len() < SNIFF_BYTES {
                return Ok(out);
            }
            let sniffed = std::mem::take(sniffed);
            self.decoder = self.choose(&sniffed)?;
            self.decode(&sniffed, &mut out)?;
        } else {
            self.decode(bytes, &mut out)?;
        }
        self.report.samples += (out.len() / self.options.columns.len()) as u64;
        Ok(out)
    }

    fn decode(&mut self, bytes: &[u8], out: &mut Vec<f64>) -> Result<(), ReadError> {
        match &mut self.decoder {
            Decoder::Text(d) => d.push(bytes, out, &mut self.report),
            Decoder::Binary(d) => {
                d.push(bytes, out, &mut self.report);
                Ok(())
            }
            Decoder::Undecided(_) => unreachable!("decoding starts once the format is chosen"),
        }
    }

    /// `format: "auto"`: text unless the first bytes are binary; then the likeliest binary type.
    fn choose(&mut self, first: &[u8]) -> Result<Decoder, ReadError> {
        if first.starts_with(&[0xFF, 0xFE])
            || first.starts_with(&[0xFE, 0xFF])
            || looks_utf16(first)
        {
            return Err(ReadError(
                "the file is UTF-16 text (byte 0 onwards); save it as UTF-8 and read it again"
                    .into(),
            ));
        }
        if !looks_binary(first) {
            self.report.format = "text".into();
            return Ok(Decoder::Text(text::TextDecoder::new(&self.options)));
        }
        let format = BinaryFormat::guess(&first[self.options.header_bytes.min(first.len())..]);
        self.report.format = format.name().into();
        warn(
            &mut self.report,
            format!("format \"auto\": the file is binary, read as {} (guessed from its first bytes; choose the format to be sure)", format.name()),
        );
        binary::BinaryDecoder::new(format, &self.options)
            .map(Decoder::Binary)
            .map_err(|e| ReadError(e.to_string()))
    }

    /// Decodes what is left (a last line without newline, or reports a truncated binary frame).
    pub fn finish(&mut self) -> Result<Vec<f64>, ReadError> {
        let mut out = Vec::new();
        if let Decoder::Undecided(sniffed) = &mut self.decoder {
            if sniffed.is_empty() {
                return Ok(out);
            }
            let sniffed = std::mem::take(sniffed);
            self.decoder = self.choose(&sniffed)?;
            self.decode(&sniffed, &mut out)?;
        }
        match &mut self.decoder {
            Decoder::Text(d) => d.finish(&mut out, &mut self.report)?,
            Decoder::Binary(d) => d.finish(&mut self.report),
            Decoder::Undecided(_) => {}
        }
        self.report.samples += (out.len() / self.options.columns.len()) as u64;
        Ok(out)
    }

    pub fn report(&self) -> &ReadReport {
        &self.report
    }
}

/// NUL or other control bytes (besides tab, CR, LF) in the first KiB mean binary.
fn looks_binary(bytes: &[u8]) -> bool {
    bytes
        .iter()
        .take(1024)
        .any(|&b| b < 0x20 && !matches!(b, b'\t' | b'\r' | b'\n'))
}

/// UTF-16 without a byte-order mark: ASCII text with a NUL after (or before) every character.
fn looks_utf16(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(1024) & !1];
    if head.len() < 8 {
        return false;
    }
    let pairs = head.chunks_exact(2);
    let n = pairs.len();
    let le = pairs
        .clone()
        .filter(|p| p[1] == 0 && (p[0].is_ascii_graphic() || p[0].is_ascii_whitespace()))
        .count();
    let be = pairs
        .filter(|p| p[0] == 0 && (p[1].is_ascii_graphic() || p[1].is_ascii_whitespace()))
        .count();
    le.max(be) * 10 >= n * 9
}
