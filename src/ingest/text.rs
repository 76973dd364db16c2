//! Delimited text: one record a line, columns split by comma, semicolon, tab or spaces, optional header.

use super::{warn, ColumnSelector, ReadError, ReadReport, ReaderOptions};

/// A line longer than this is not a recording's line; refusing it bounds memory on a wrong file.
const MAX_LINE_BYTES: usize = 1 << 20;

pub(super) struct TextDecoder {
    column: ColumnSelector,
    time_column: Option<ColumnSelector>,
    scale: f64,
    /// Bytes of the line cut by the chunk boundary.
    carry: Vec<u8>,
    line: u64,
    /// Resolved once the first content line is seen.
    layout: Option<Layout>,
    first_time: Option<f64>,
    last_time: Option<(f64, u64)>,
}

#[derive(Clone, Copy)]
struct Layout {
    delimiter: Delimiter,
    column: usize,
    time_column: Option<usize>,
}

#[derive(Clone, Copy, PartialEq)]
enum Delimiter {
    Char(char),
    Whitespace,
}

impl Delimiter {
    fn detect(line: &str) -> Self {
        [',', ';', '\t'].into_iter().find(|&c| line.contains(c)).map_or(Self::Whitespace, Self::Char)
    }

    fn split(self, line: &str) -> Vec<&str> {
        match self {
            Self::Char(c) => line.split(c).map(str::trim).collect(),
            Self::Whitespace => line.split_whitespace().collect(),
        }
    }
}

impl TextDecoder {
    pub fn new(options: &ReaderOptions) -> Self {
        Self {
            column: options.column.clone(),
            time_column: options.time_column.clone(),
            scale: options.scale,
            carry: Vec::new(),
            line: 0,
            layout: None,
            first_time: None,
            last_time: None,
        }
    }

    pub fn push(&mut self, bytes: &[u8], out: &mut Vec<f64>, report: &mut ReadReport) -> Result<(), ReadError> {
        let mut rest = bytes;
        while let Some(nl) = rest.iter().position(|&b| b == b'\n') {
            let (head, tail) = rest.split_at(nl);
            rest = &tail[1..];
            if self.carry.is_empty() {
                self.line_bytes(head, out, report)?;
            } else {
                let mut line = std::mem::take(&mut self.carry);
                line.extend_from_slice(head);
                self.line_bytes(&line, out, report)?;
            }
        }
        if self.carry.len() + rest.len() > MAX_LINE_BYTES {
            return Err(ReadError(format!(
                "line {} is longer than {} bytes: this is not a line-per-sample text recording",
                self.line + 1,
                MAX_LINE_BYTES
            )));
        }
        self.carry.extend_from_slice(rest);
        Ok(())
    }

    pub fn finish(&mut self, out: &mut Vec<f64>, report: &mut ReadReport) -> Result<(), ReadError> {
        let last = std::mem::take(&mut self.carry);
        if !last.is_empty() {
            self.line_bytes(&last, out, report)?;
        }
        if let (Some(first), Some((last, n))) = (self.first_time, self.last_time) {
            if n > 1 && last > first {
                report.tau0 = Some((last - first) / (n - 1) as f64);
            }
        }
        Ok(())
    }

    fn line_bytes(&mut self, bytes: &[u8], out: &mut Vec<f64>, report: &mut ReadReport) -> Result<(), ReadError> {
        self.line += 1;
        let text = String::from_utf8_lossy(bytes);
        let line = text.trim();
        if line.is_empty() || line.starts_with('#') || line.starts_with('%') {
            return Ok(());
        }
        let layout = match self.layout {
            Some(layout) => layout,
            None => return self.first_content_line(line, out, report),
        };
        let fields = layout.delimiter.split(line);
        let value = match fields.get(layout.column) {
            // An explicit NaN is a logger's mark for a lost sample: missing, but not unreadable.
            Some(field) if field.eq_ignore_ascii_case("nan") => f64::NAN,
            Some(field) => match parse_number(field) {
                Some(v) => v * self.scale,
                None => {
                    report.unreadable += 1;
                    warn(report, format!("line {}: unreadable value \"{}\" taken as missing", self.line, clip(field)));
                    f64::NAN
                }
            },
            None => {
                report.unreadable += 1;
                warn(report, format!("line {}: no column {} (the line has {}); taken as missing", self.line, layout.column, fields.len()));
                f64::NAN
            }
        };
        if let Some(t) = layout.time_column.and_then(|c| fields.get(c)).and_then(|f| parse_number(f)) {
            let n = self.last_time.map_or(0, |(_, n)| n) + 1;
            self.first_time.get_or_insert(t);
            self.last_time = Some((t, n));
        }
        out.push(value);
        Ok(())
    }

    /// The first content line fixes the delimiter and, if it is not numeric, names the columns.
    fn first_content_line(&mut self, line: &str, out: &mut Vec<f64>, report: &mut ReadReport) -> Result<(), ReadError> {
        let delimiter = Delimiter::detect(line);
        let fields = delimiter.split(line);
        let is_header = fields.iter().any(|f| parse_number(f).is_none());
        let names: Option<Vec<String>> = is_header.then(|| fields.iter().map(|f| f.trim_matches('"').to_string()).collect());
        let resolve = |selector: &ColumnSelector, option: &str| -> Result<usize, ReadError> {
            match selector {
                ColumnSelector::Index(i) if *i < fields.len() => Ok(*i),
                ColumnSelector::Index(i) => Err(ReadError(format!(
                    "{option} {i} does not exist: line {} has {} column(s) (columns count from 0)",
                    self.line,
                    fields.len()
                ))),
                ColumnSelector::Name(name) => match &names {
                    Some(names) => names.iter().position(|n| n == name).ok_or_else(|| {
                        ReadError(format!("{option} \"{name}\" is not in the header on line {}: {}", self.line, names.join(", ")))
                    }),
                    None => Err(ReadError(format!("{option} \"{name}\" given by name, but the file has no header line"))),
                },
            }
        };
        let column = resolve(&self.column, "column")?;
        let time_column = self.time_column.as_ref().map(|c| resolve(c, "timeColumn")).transpose()?;
        self.layout = Some(Layout { delimiter, column, time_column });
        if let Some(names) = names {
            report.columns = Some(names);
            Ok(())
        } else {
            self.line -= 1;
            self.line_bytes(line.as_bytes(), out, report)
        }
    }
}

/// A finite number, or `None` for an unreadable word (`NaN`, `inf` and garbage alike).
fn parse_number(field: &str) -> Option<f64> {
    field.trim_matches('"').parse::<f64>().ok().filter(|v| v.is_finite())
}

fn clip(field: &str) -> String {
    field.chars().take(40).collect()
}

#[cfg(test)]
mod tests {
    use super::super::{Reader, ReaderOptions};
    use super::*;

    fn read_in_chunks(input: &str, options: ReaderOptions, chunk: usize) -> (Vec<f64>, super::super::ReadReport) {
        let mut reader = Reader::new(options).unwrap();
        let mut out = Vec::new();
        for part in input.as_bytes().chunks(chunk) {
            out.extend(reader.push(part).unwrap());
        }
        out.extend(reader.finish().unwrap());
        (out, reader.report().clone())
    }

    fn same(a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x == y || (x.is_nan() && y.is_nan()))
    }

    #[test]
    fn chunk_boundaries_anywhere_give_the_same_samples() {
        let input = "time,gx,gy\r\n0,1.5,2\n0.01,-2e-3,3\n# note\n0.02,x@#,4\n0.03,7\n0.04,8,9\n0.05,NaN,1";
        let opts = ReaderOptions { column: ColumnSelector::Name("gx".into()), time_column: Some(ColumnSelector::Index(0)), ..Default::default() };
        let (whole, report) = read_in_chunks(input, opts.clone(), input.len());
        assert!(same(&whole, &[1.5, -2e-3, f64::NAN, 7.0, 8.0, f64::NAN]), "{whole:?}");
        for chunk in 1..8 {
            assert!(same(&read_in_chunks(input, opts.clone(), chunk).0, &whole), "chunk {chunk}");
        }
        assert_eq!(report.unreadable, 1);
        assert_eq!(report.columns.as_deref(), Some(&["time".to_string(), "gx".into(), "gy".into()][..]));
        assert!(report.warnings[0].starts_with("line 5:"), "{:?}", report.warnings);
        assert!((report.tau0.unwrap() - 0.01).abs() < 1e-12);
    }

    #[test]
    fn missing_columns_and_bad_selectors_are_reported_with_their_place() {
        let (v, r) = read_in_chunks("1 2\n3\n", ReaderOptions { column: ColumnSelector::Index(1), ..Default::default() }, 3);
        assert!(same(&v, &[2.0, f64::NAN]));
        assert!(r.warnings[0].contains("line 2"));
        let mut reader = Reader::new(ReaderOptions { column: ColumnSelector::Index(5), ..Default::default() }).unwrap();
        let e = reader.push(b"1,2\n").unwrap_err();
        assert!(e.0.contains("column 5") && e.0.contains("line 1"), "{e}");
        let mut reader = Reader::new(ReaderOptions { column: ColumnSelector::Name("gz".into()), ..Default::default() }).unwrap();
        assert!(reader.push(b"gx,gy\n1,2\n").unwrap_err().0.contains("\"gz\""));
    }

    #[test]
    fn binary_looking_input_in_auto_mode_asks_for_a_format() {
        let mut reader = Reader::new(ReaderOptions::default()).unwrap();
        assert!(reader.push(&[0, 0, 128, 63]).unwrap_err().0.contains("binary format"));
    }

    #[test]
    fn endless_lines_are_refused() {
        let mut reader = Reader::new(ReaderOptions::default()).unwrap();
        let chunk = vec![b'1'; 1 << 19];
        reader.push(&chunk).unwrap();
        assert!(reader.push(&chunk).and_then(|_| reader.push(&chunk)).unwrap_err().0.contains("longer than"));
    }
}
