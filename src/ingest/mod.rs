//! Ingest: byte chunks of a recording in, rate samples out, with chunk boundaries anywhere.
//!
//! A missing or unreadable sample becomes `NaN` (never 0), and the reader says what it did in its report.

mod binary;
mod text;

pub use binary::BinaryFormat;

use crate::OptionError;

/// Which column (text) or channel (binary) to read: a 0-based index or a header name.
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
                    format!("unknown format \"{other}\"; expected auto, text, f32le, f64le, i16le or i32le"),
                ))
            }
        })
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct ReaderOptions {
    pub format: Format,
    pub column: ColumnSelector,
    pub time_column: Option<ColumnSelector>,
    pub channels: usize,
    pub scale: f64,
}

impl Default for ReaderOptions {
    fn default() -> Self {
        Self { format: Format::Auto, column: ColumnSelector::Index(0), time_column: None, channels: 1, scale: 1.0 }
    }
}

/// What the reader did, for the user.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReadReport {
    pub samples: u64,
    pub unreadable: u64,
    /// Sampling interval from the time column, when there is one.
    pub tau0: Option<f64>,
    pub columns: Option<Vec<String>>,
    pub warnings: Vec<String>,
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
    }
}

enum Decoder {
    Undecided,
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
        if !(options.scale.is_finite() && options.scale != 0.0) {
            return Err(OptionError::new("scale", format!("must be a finite, non-zero factor (got {})", options.scale)));
        }
        let decoder = match options.format {
            Format::Auto => Decoder::Undecided,
            Format::Text => Decoder::Text(text::TextDecoder::new(&options)),
            Format::Binary(format) => Decoder::Binary(binary::BinaryDecoder::new(format, &options)?),
        };
        Ok(Self { options, decoder, report: ReadReport::default() })
    }

    /// Decodes a chunk; returns the samples it completed.
    pub fn push(&mut self, bytes: &[u8]) -> Result<Vec<f64>, ReadError> {
        if let Decoder::Undecided = self.decoder {
            if bytes.is_empty() {
                return Ok(Vec::new());
            }
            if looks_binary(bytes) {
                return Err(ReadError(
                    "the file does not look like text (byte 0 onwards has control bytes); choose its binary format \
                     (f32le, f64le, i16le or i32le)"
                        .into(),
                ));
            }
            self.decoder = Decoder::Text(text::TextDecoder::new(&self.options));
        }
        let mut out = Vec::new();
        match &mut self.decoder {
            Decoder::Text(d) => d.push(bytes, &mut out, &mut self.report)?,
            Decoder::Binary(d) => d.push(bytes, &mut out, &mut self.report),
            Decoder::Undecided => unreachable!("decided above"),
        }
        self.report.samples += out.len() as u64;
        Ok(out)
    }

    /// Decodes what is left (a last line without newline, or reports a truncated binary frame).
    pub fn finish(&mut self) -> Result<Vec<f64>, ReadError> {
        let mut out = Vec::new();
        match &mut self.decoder {
            Decoder::Text(d) => d.finish(&mut out, &mut self.report)?,
            Decoder::Binary(d) => d.finish(&mut self.report),
            Decoder::Undecided => {}
        }
        self.report.samples += out.len() as u64;
        Ok(out)
    }

    pub fn report(&self) -> &ReadReport {
        &self.report
    }
}

/// NUL or other control bytes (besides tab, CR, LF) in the first KiB mean binary.
fn looks_binary(bytes: &[u8]) -> bool {
    bytes.iter().take(1024).any(|&b| b < 0x20 && !matches!(b, b'\t' | b'\r' | b'\n'))
}
