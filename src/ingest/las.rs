//! LAS 2.0 (Log ASCII Standard, Canadian Well Logging Society, 2009): `~V` version, `~W` well (NULL value),
//! `~C` curves (mnemonic.unit per line, the first one the index), `~P`, `~O`, then `~A` data, one depth or time
//! step a line. Curves become the columns by their mnemonics; the NULL value is a missing sample; a time index in
//! s or ms is the time column unless another one is chosen; a depth index is refused, since a DAVAR needs time.

use super::text::TextDecoder;
use super::{warn, ColumnSelector, ReadError, ReadReport, ReaderOptions};

/// Header lines a LAS file may have before `~A` (a well header is a few hundred at most).
const MAX_HEADER_LINES: u64 = 100_000;
/// Bytes of one header line, at most.
const MAX_HEADER_LINE: usize = 1 << 16;

pub(super) struct LasDecoder {
    options: ReaderOptions,
    carry: Vec<u8>,
    line: u64,
    section: u8,
    version: Option<String>,
    wrapped: bool,
    null: Option<f64>,
    /// (mnemonic, unit) of each curve.
    curves: Vec<(String, String)>,
    /// The `~A` lines, once they begin.
    data: Option<TextDecoder>,
}

/// A header line `MNEM.UNIT  VALUE : DESCRIPTION` → (mnemonic, unit, value).
fn header_fields(line: &str) -> Option<(String, String, String)> {
    let dot = line.find('.')?;
    let mnemonic = line[..dot].trim().to_string();
    let rest = &line[dot + 1..];
    let unit_end = rest.find(char::is_whitespace).unwrap_or(rest.len());
    let unit = rest[..unit_end].to_string();
    let after = &rest[unit_end..];
    let value = after
        .rfind(':')
        .map_or(after, |c| &after[..c])
        .trim()
        .to_string();
    Some((mnemonic, unit, value))
}

impl LasDecoder {
    pub fn new(options: &ReaderOptions) -> Self {
        Self {
            options: options.clone(),
            carry: Vec::new(),
            line: 0,
            section: 0,
            version: None,
            wrapped: false,
            null: None,
            curves: Vec::new(),
            data: None,
        }
    }

    pub fn push(
        &mut self,
        bytes: &[u8],
        out: &mut Vec<f64>,
        report: &mut ReadReport,
    ) -> Result<(), ReadError> {
        if let Some(data) = &mut self.data {
            return data.push(bytes, out, report);
        }
        let mut rest = bytes;
        while let Some(nl) = rest.iter().position(|&b| b == b'\n') {
            let mut line = std::mem::take(&mut self.carry);
            line.extend_from_slice(&rest[..nl]);
            rest = &rest[nl + 1..];
            self.header_line(&line, report)?;
            if let Some(data) = &mut self.data {
                return data.push(rest, out, report);
            }
        }
        if self.carry.len() + rest.len() > MAX_HEADER_LINE {
            return Err(ReadError(format!(
                "LAS line {} is longer than {MAX_HEADER_LINE} bytes before the ~A section: not a LAS header",
                self.line + 1
            )));
        }
        self.carry.extend_from_slice(rest);
        Ok(())
    }

    pub fn finish(&mut self, out: &mut Vec<f64>, report: &mut ReadReport) -> Result<(), ReadError> {
        if self.data.is_none() {
            let last = std::mem::take(&mut self.carry);
            if !last.is_empty() {
                self.header_line(&last, report)?;
            }
        }
        match &mut self.data {
            Some(data) => {
                data.finish(out, report)?;
                let nulls = data.nulls();
                if nulls > 0 {
                    warn(
                        report,
                        format!(
                            "{nulls} value(s) equal to the LAS NULL value ({}) taken as missing",
                            self.null.unwrap_or(f64::NAN)
                        ),
                    );
                }
                Ok(())
            }
            None => Err(ReadError(format!(
                "the LAS file ends after {} line(s) without its ~A (data) section",
                self.line
            ))),
        }
    }

    fn header_line(&mut self, raw: &[u8], report: &mut ReadReport) -> Result<(), ReadError> {
        self.line += 1;
        if self.line > MAX_HEADER_LINES {
            return Err(ReadError(format!(
                "no ~A section in the first {MAX_HEADER_LINES} lines: not a LAS file"
            )));
        }
        let text = String::from_utf8_lossy(raw);
        let line = text.trim_start_matches('\u{feff}').trim();
        if line.is_empty() || line.starts_with('#') {
            return Ok(());
        }
        if let Some(name) = line.strip_prefix('~') {
            self.section = name.bytes().next().unwrap_or(b' ').to_ascii_uppercase();
            if self.section == b'A' {
                return self.start_data(report);
            }
            return Ok(());
        }
        let Some((mnemonic, unit, value)) = header_fields(line) else {
            if self.section == b'O' {
                return Ok(()); // ~O is free text
            }
            return Err(ReadError(format!(
                "LAS line {}: \"{}\" is not a MNEM.UNIT VALUE : DESCRIPTION line",
                self.line,
                line.chars().take(60).collect::<String>()
            )));
        };
        match (self.section, mnemonic.to_ascii_uppercase().as_str()) {
            (b'V', "VERS") => self.version = Some(value),
            (b'V', "WRAP") => self.wrapped = value.eq_ignore_ascii_case("YES"),
            (b'W', "NULL") => {
                self.null = Some(value.parse().map_err(|_| {
                    ReadError(format!(
                        "LAS line {}: the NULL value \"{value}\" is not a number",
                        self.line
                    ))
                })?)
            }
            (b'C', _) => self.curves.push((mnemonic, unit)),
            _ => {}
        }
        Ok(())
    }

    /// At `~A`: checks what the header declared and hands the data lines to a text decoder that knows the
    /// curves by name.
    fn start_data(&mut self, report: &mut ReadReport) -> Result<(), ReadError> {
        let line = self.line;
        match self.version.as_deref().map(str::trim) {
            None => {
                return Err(ReadError(format!(
                    "LAS line {line}: ~A before the ~V section declares VERS: not a LAS 2.0 file"
                )))
            }
            Some(v) if v.starts_with('3') => {
                return Err(ReadError(format!(
                    "this is LAS {v}, which is not read: save the log as LAS 2.0 or CSV"
                )))
            }
            Some(v) if !(v.starts_with('2') || v.starts_with("1.2")) => {
                return Err(ReadError(format!(
                    "LAS version \"{v}\" is not read (LAS 2.0 is)"
                )))
            }
            _ => {}
        }
        if self.wrapped {
            return Err(ReadError(
                "this LAS file is wrapped (WRAP. YES: a step's values spread over several lines), which is not read: \
                 save it unwrapped (WRAP. NO) or as CSV"
                    .into(),
            ));
        }
        let Some((index, index_unit)) = self.curves.first().cloned() else {
            return Err(ReadError(format!(
                "LAS line {line}: ~A before any curve is declared in ~C"
            )));
        };
        let unit = index_unit.to_ascii_uppercase();
        let index_name = index.to_ascii_uppercase();
        let time_scale = match unit.as_str() {
            "S" | "SEC" | "SECONDS" => Some(1.0),
            "MS" | "MSEC" => Some(1e-3),
            _ if matches!(index_name.as_str(), "TIME" | "ETIM") => Some(1.0),
            _ => None,
        };
        if time_scale.is_none()
            && (matches!(index_name.as_str(), "DEPT" | "DEPTH" | "MD" | "TVD")
                || matches!(unit.as_str(), "M" | "FT" | "F"))
        {
            return Err(ReadError(format!(
                "this LAS log is indexed by depth ({index}, {index_unit}): a dynamic Allan variance needs samples in \
                 time; export a time-indexed log (TIME in s or ms)"
            )));
        }
        // The curves are known whatever follows: a preview can show them even when the options must change.
        report.columns = Some(self.curves.iter().map(|c| c.0.clone()).collect());
        report.units = Some(self.curves.iter().map(|c| c.1.clone()).collect());
        let mut options = self.options.clone();
        // A time index is the time column unless the user chose one; it is never a data column.
        if time_scale.is_some() {
            if options.time_column.is_none() {
                options.time_column = Some(ColumnSelector::Index(0));
            }
            let is_index = |c: &ColumnSelector| match c {
                ColumnSelector::Index(i) => *i == 0,
                ColumnSelector::Name(n) => n.eq_ignore_ascii_case(&index),
            };
            if options.columns.iter().any(is_index) {
                let curves: Vec<&str> = self.curves[1..].iter().map(|c| c.0.as_str()).collect();
                return Err(ReadError(format!(
                    "column {index} is this LAS log's time index; choose one of its curves: {}",
                    curves.join(", ")
                )));
            }
        }
        let mut data = TextDecoder::new(&options);
        data.las_values(self.null, time_scale.unwrap_or(1.0));
        self.begin(data, report)
    }

    fn begin(&mut self, mut data: TextDecoder, report: &mut ReadReport) -> Result<(), ReadError> {
        // The curve mnemonics as the data's header line, standing where the ~A line stands, so that every
        // later message names the file's own line numbers.
        let header: Vec<&str> = self.curves.iter().map(|c| c.0.as_str()).collect();
        data.start_at_line(self.line - 1);
        let mut none = Vec::new();
        data.push(
            format!("{}\n", header.join(" ")).as_bytes(),
            &mut none,
            report,
        )?;
        self.data = Some(data);
        Ok(())
    }
}
