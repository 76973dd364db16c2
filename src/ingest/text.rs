//! Delimited text: one record a line, columns split by comma, semicolon, tab or spaces (detected), optional
//! header line, `#`/`%` comments, CRLF or LF, UTF-8 with or without BOM, decimal comma with `;`.

use super::timestamps::Timeline;
use super::{warn, ColumnSelector, ReadError, ReadReport, ReaderOptions};

/// A line longer than this is not a recording's line; refusing it bounds memory on a wrong file.
const MAX_LINE_BYTES: usize = 1 << 20;
/// Columns one reader can deliver together (three gyros and three accelerometers fit with room to spare).
pub(super) const MAX_COLUMNS: usize = 16;

pub(super) struct TextDecoder {
    columns: Vec<ColumnSelector>,
    time_column: Option<ColumnSelector>,
    scale: f64,
    /// Bytes of the line cut by the chunk boundary.
    carry: Vec<u8>,
    line: u64,
    /// Fixed by the first content line.
    layout: Option<Layout>,
    timeline: Option<Timeline>,
    /// Field text with a decimal comma turned into a point.
    scratch: String,
    /// The record being decoded (one value per selected column).
    record: Vec<f64>,
    /// For each field of a line, its position in the record if it is a selected column.
    column_slots: Vec<Option<usize>>,
    /// LAS: the value that means "missing", the values found equal to it, and the time column's unit in s.
    null: Option<f64>,
    nulls: u64,
    time_scale: f64,
}

#[derive(Clone, Copy)]
struct Layout {
    delimiter: Delimiter,
    fields: usize,
    time_column: Option<usize>,
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum Delimiter {
    Byte(u8),
    Whitespace,
}

impl Delimiter {
    fn detect(line: &[u8]) -> Self {
        [b'\t', b';', b',']
            .into_iter()
            .find(|c| line.contains(c))
            .map_or(Self::Whitespace, Self::Byte)
    }

    /// Calls `f(index, field)` for each field, trimmed; returns the field count.
    fn for_each<'a>(self, line: &'a [u8], mut f: impl FnMut(usize, &'a [u8])) -> usize {
        let mut n = 0;
        match self {
            Self::Byte(d) => {
                for field in line.split(|&b| b == d) {
                    f(n, field.trim_ascii());
                    n += 1;
                }
            }
            Self::Whitespace => {
                for field in line
                    .split(|b| b.is_ascii_whitespace())
                    .filter(|f| !f.is_empty())
                {
                    f(n, field);
                    n += 1;
                }
            }
        }
        n
    }
}

/// A field's value, or `None` when it cannot be read as a finite number.
fn parse_field(field: &[u8], decimal_comma: bool, scratch: &mut String) -> Option<f64> {
    let field = field
        .strip_prefix(b"\"")
        .and_then(|f| f.strip_suffix(b"\""))
        .unwrap_or(field);
    let text = std::str::from_utf8(field).ok()?;
    let text = if decimal_comma && text.contains(',') {
        scratch.clear();
        scratch.extend(text.chars().map(|c| if c == ',' { '.' } else { c }));
        scratch.as_str()
    } else {
        text
    };
    text.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// `# …` or `% …`; a line that starts with `##` is an unreadable word (`####`), not a comment.
fn is_comment(line: &[u8]) -> bool {
    matches!(line, [b'%', ..]) || (line[0] == b'#' && line.get(1) != Some(&b'#'))
}

fn shown(field: &[u8]) -> String {
    String::from_utf8_lossy(&field[..field.len().min(40)]).into_owned()
}

impl TextDecoder {
    pub fn new(options: &ReaderOptions) -> Self {
        Self {
            columns: options.columns.clone(),
            time_column: options.time_column.clone(),
            scale: options.scale,
            carry: Vec::new(),
            line: 0,
            layout: None,
            timeline: options
                .time_column
                .as_ref()
                .map(|_| Timeline::new(options.columns.len(), "line")),
            scratch: String::new(),
            record: Vec::new(),
            column_slots: Vec::new(),
            null: None,
            nulls: 0,
            time_scale: 1.0,
        }
    }

    /// A LAS log's data: `null` is a missing sample, and the time column is in units of `time_scale` s.
    pub fn las_values(&mut self, null: Option<f64>, time_scale: f64) {
        self.null = null;
        self.time_scale = time_scale;
    }

    /// Numbers the next line `line + 1` (data that starts inside a file).
    pub fn start_at_line(&mut self, line: u64) {
        self.line = line;
    }

    /// Values equal to the LAS NULL value, delivered as missing.
    pub fn nulls(&self) -> u64 {
        self.nulls
    }

    pub fn push(
        &mut self,
        bytes: &[u8],
        out: &mut Vec<f64>,
        report: &mut ReadReport,
    ) -> Result<(), ReadError> {
        if self.line == 0 {
            // Text never holds NUL bytes; in line 1 they mean UTF-16 or binary data, which should not be read
            // as a megabyte-long unreadable line first.
            let head = &bytes[..bytes
                .iter()
                .position(|&b| b == b'\n')
                .unwrap_or(bytes.len())];
            if head.contains(&0) {
                return Err(ReadError(
                    "line 1 holds NUL bytes: this is UTF-16 text or a binary file; save it as UTF-8 text or choose \
                     its binary format"
                        .into(),
                ));
            }
        }
        let mut rest = bytes;
        while let Some(nl) = rest.iter().position(|&b| b == b'\n') {
            let (head, tail) = rest.split_at(nl);
            rest = &tail[1..];
            if self.carry.is_empty() {
                self.line(head, out, report)?;
            } else {
                let mut line = std::mem::take(&mut self.carry);
                line.extend_from_slice(head);
                self.line(&line, out, report)?;
                line.clear();
                self.carry = line;
            }
        }
        if self.carry.len() + rest.len() > MAX_LINE_BYTES {
            return Err(ReadError(format!(
                "line {} is longer than {MAX_LINE_BYTES} bytes: this is not a line-per-sample text recording",
                self.line + 1
            )));
        }
        self.carry.extend_from_slice(rest);
        Ok(())
    }

    pub fn finish(&mut self, out: &mut Vec<f64>, report: &mut ReadReport) -> Result<(), ReadError> {
        let last = std::mem::take(&mut self.carry);
        if !last.is_empty() {
            self.line(&last, out, report)?;
        }
        if let Some(timeline) = &mut self.timeline {
            timeline.finish(out, report);
        }
        Ok(())
    }

    fn line(
        &mut self,
        raw: &[u8],
        out: &mut Vec<f64>,
        report: &mut ReadReport,
    ) -> Result<(), ReadError> {
        self.line += 1;
        let mut line = raw.strip_suffix(b"\r").unwrap_or(raw);
        if self.line == 1 {
            line = line.strip_prefix("\u{feff}".as_bytes()).unwrap_or(line);
        }
        // Leading separators are empty fields (a tab-separated line may start with one), so only blank and
        // comment lines are judged on the trimmed text.
        let trimmed = line.trim_ascii();
        let separators_only = matches!(self.layout, Some(Layout { delimiter: Delimiter::Byte(d), .. }) if line.contains(&d));
        if (trimmed.is_empty() && !separators_only) || (!trimmed.is_empty() && is_comment(trimmed))
        {
            return Ok(());
        }
        let layout = match self.layout {
            Some(layout) => layout,
            None => match self.first_content_line(line, report)? {
                Some(layout) => layout,
                None => return Ok(()), // a header
            },
        };
        let decimal_comma = layout.delimiter == Delimiter::Byte(b';');
        let mut time_field = None;
        let mut value_fields: [Option<&[u8]>; MAX_COLUMNS] = [None; MAX_COLUMNS];
        let fields = layout.delimiter.for_each(line, |i, field| {
            if let Some(slot) = self.column_slots.get(i).copied().flatten() {
                value_fields[slot] = Some(field);
            }
            if Some(i) == layout.time_column {
                time_field = Some(field);
            }
        });
        self.record.clear();
        if fields != layout.fields {
            report.unreadable += 1;
            warn(
                report,
                format!(
                    "line {}: {fields} field(s) where {} were expected; taken as missing",
                    self.line, layout.fields
                ),
            );
            self.record.resize(self.columns.len(), f64::NAN);
        } else {
            for field in value_fields.iter().take(self.columns.len()) {
                let field =
                    field.expect("every selected column exists when the field count matches");
                let value = match parse_field(field, decimal_comma, &mut self.scratch) {
                    Some(v) if Some(v) == self.null => {
                        self.nulls += 1;
                        f64::NAN
                    }
                    Some(v) => v * self.scale,
                    None => {
                        report.unreadable += 1;
                        warn(
                            report,
                            format!(
                                "line {}: unreadable value \"{}\" taken as missing",
                                self.line,
                                shown(field)
                            ),
                        );
                        f64::NAN
                    }
                };
                self.record.push(value);
            }
        }
        match &mut self.timeline {
            Some(timeline) => {
                let time = time_field
                    .and_then(|f| parse_field(f, decimal_comma, &mut self.scratch))
                    .filter(|&t| Some(t) != self.null)
                    .map(|t| t * self.time_scale);
                timeline.push(time, &self.record, self.line, out, report);
            }
            None => out.extend_from_slice(&self.record),
        }
        Ok(())
    }

    /// The first content line fixes the delimiter and the field count, and names the columns if it is not
    /// numeric. Returns the layout, or `None` when the line was a header.
    fn first_content_line(
        &mut self,
        line: &[u8],
        report: &mut ReadReport,
    ) -> Result<Option<Layout>, ReadError> {
        let delimiter = Delimiter::detect(line);
        let decimal_comma = delimiter == Delimiter::Byte(b';');
        let mut fields: Vec<&[u8]> = Vec::new();
        delimiter.for_each(line, |_, f| fields.push(f));
        let mut scratch = String::new();
        // A header names every column: no field of it is a number.
        let is_header = fields
            .iter()
            .all(|f| parse_field(f, decimal_comma, &mut scratch).is_none())
            && fields
                .iter()
                .any(|f| f.iter().any(|b| b.is_ascii_alphabetic()));
        let names: Option<Vec<String>> = is_header.then(|| {
            fields
                .iter()
                .map(|f| String::from_utf8_lossy(f).trim_matches('"').to_string())
                .collect()
        });
        let line_no = self.line;
        let resolve = |selector: &ColumnSelector, option: &str| -> Result<usize, ReadError> {
            match selector {
                ColumnSelector::Index(i) if *i < fields.len() => Ok(*i),
                ColumnSelector::Index(i) => Err(ReadError(format!(
                    "{option} {i} does not exist: line {line_no} has {} column(s) (columns count from 0)",
                    fields.len()
                ))),
                ColumnSelector::Name(name) => match &names {
                    Some(names) => names.iter().position(|n| n == name).ok_or_else(|| {
                        ReadError(format!("{option} \"{name}\" is not in the header on line {line_no}: {}", names.join(", ")))
                    }),
                    None => Err(ReadError(format!("{option} \"{name}\" given by name, but the file has no header line"))),
                },
            }
        };
        let columns = self
            .columns
            .iter()
            .map(|c| resolve(c, "column"))
            .collect::<Result<Vec<_>, _>>()?;
        let time_column = self
            .time_column
            .as_ref()
            .map(|c| resolve(c, "timeColumn"))
            .transpose()?;
        // Field index → position in the record.
        self.column_slots = vec![None; fields.len()];
        for (slot, &field) in columns.iter().enumerate() {
            if self.column_slots[field].is_some() {
                return Err(ReadError(format!("column {field} is chosen twice")));
            }
            self.column_slots[field] = Some(slot);
        }
        let layout = Layout {
            delimiter,
            fields: fields.len(),
            time_column,
        };
        self.layout = Some(layout);
        report.columns = names;
        Ok(if is_header { None } else { Some(layout) })
    }
}
