//! MCAP (mcap.dev specification, format version 0): the magic `\x89MCAP0\r\n`, then records of
//! `opcode: u8, length: u64, content`, little-endian, strings and byte arrays u32-length-prefixed. Schema (0x03),
//! channel (0x04) and message (0x05) records come at the top level or inside chunk records (0x06, compressed as a
//! whole, with a CRC-32 of their records unless 0); after the data-end record (0x0F) the summary section repeats
//! schemas and channels and counts the messages (statistics, 0x0B), which lists the topics.

use std::collections::HashMap;

use super::chunk::decompress;
use super::messages::Encoding;
use super::{Next, Records, Sink, Topic};
use crate::ingest::{ReadError, ReadReport};

pub(super) const MAGIC: &[u8] = b"\x89MCAP0\r\n";
const OP_FOOTER: u8 = 0x02;
const OP_SCHEMA: u8 = 0x03;
const OP_CHANNEL: u8 = 0x04;
const OP_MESSAGE: u8 = 0x05;
const OP_CHUNK: u8 = 0x06;
const OP_STATISTICS: u8 = 0x0B;
const OP_DATA_END: u8 = 0x0F;
/// opcode and length.
const RECORD_PREFIX: usize = 9;

/// A little-endian reader over one record's content.
struct Content<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Content<'a> {
    fn new(bytes: &'a [u8]) -> Self {
        Self { bytes, at: 0 }
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let b = self
            .bytes
            .get(self.at..self.at.saturating_add(n))
            .ok_or_else(|| format!("a field of {n} bytes runs past the record's {} bytes", self.bytes.len()))?;
        self.at += n;
        Ok(b)
    }

    fn u16(&mut self) -> Result<u16, String> {
        Ok(u16::from_le_bytes(self.take(2)?.try_into().unwrap_or_default()))
    }

    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap_or_default()))
    }

    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap_or_default()))
    }

    fn string(&mut self) -> Result<String, String> {
        let n = self.u32()? as usize;
        Ok(String::from_utf8_lossy(self.take(n)?).into_owned())
    }

    fn rest(&mut self) -> &'a [u8] {
        let b = &self.bytes[self.at.min(self.bytes.len())..];
        self.at = self.bytes.len();
        b
    }
}

/// A channel record: id, schema id, topic, message encoding.
fn channel(content: &[u8]) -> Result<(u16, u16, String, String), String> {
    let mut c = Content::new(content);
    Ok((c.u16()?, c.u16()?, c.string()?, c.string()?))
}

/// A schema record: id and name.
fn schema(content: &[u8]) -> Result<(u16, String), String> {
    let mut c = Content::new(content);
    Ok((c.u16()?, c.string()?))
}

/// The state the records build: schema names by id.
#[derive(Default)]
struct Schemas(HashMap<u16, String>);

impl Schemas {
    /// Hands a schema, channel or message record to the sink.
    fn record(
        &mut self,
        op: u8,
        content: &[u8],
        at: &dyn Fn() -> String,
        sink: &mut Sink,
        out: &mut Vec<f64>,
        report: &mut ReadReport,
    ) -> Result<(), ReadError> {
        let bad = |what: &str, e: String| ReadError(format!("{}: an MCAP {what} record: {e}", at()));
        match op {
            OP_SCHEMA => {
                let (id, name) = schema(content).map_err(|e| bad("schema", e))?;
                self.0.insert(id, name);
            }
            OP_CHANNEL => {
                let (id, schema_id, topic, encoding) =
                    channel(content).map_err(|e| bad("channel", e))?;
                let message_type = self.0.get(&schema_id).cloned().unwrap_or_default();
                let encoding = match encoding.as_str() {
                    "cdr" => Some(Encoding::Cdr),
                    "ros1" => Some(Encoding::Ros1),
                    _ => None,
                };
                sink.channel(id as u32, &topic, &message_type, encoding)?;
            }
            OP_MESSAGE => {
                let mut c = Content::new(content);
                let id = c.u16().map_err(|e| bad("message", e))?;
                let (_sequence, log_time) = c
                    .u32()
                    .and_then(|s| Ok((s, c.u64()?)))
                    .and_then(|p| c.u64().map(|_publish| p))
                    .map_err(|e| bad("message", e))?;
                sink.message(id as u32, log_time, c.rest(), at, out, report)?;
            }
            _ => {}
        }
        Ok(())
    }

    fn chunk(
        &mut self,
        content: &[u8],
        chunk_at: u64,
        sink: &mut Sink,
        out: &mut Vec<f64>,
        report: &mut ReadReport,
    ) -> Result<(), ReadError> {
        let bad = |e: String| ReadError(format!("byte {chunk_at}: an MCAP chunk {e}"));
        let mut c = Content::new(content);
        let (_start, _end) = (c.u64().map_err(bad)?, c.u64().map_err(bad)?);
        let size = c.u64().map_err(bad)?;
        let crc = c.u32().map_err(bad)?;
        let compression = c.string().map_err(bad)?;
        let len = c.u64().map_err(bad)?;
        let records = c.take(len.min(usize::MAX as u64) as usize).map_err(bad)?;
        let plain = decompress(&compression, records, size).map_err(bad)?;
        if crc != 0 {
            let mut check = flate2::Crc::new();
            check.update(&plain);
            if check.sum() != crc {
                return Err(bad(format!(
                    "fails its CRC-32 ({:08x}, not {crc:08x}): the file is corrupt",
                    check.sum()
                )));
            }
        }
        let mut pos = 0usize;
        while pos < plain.len() {
            let place = || format!("byte {pos} of the chunk at byte {chunk_at}");
            let rest = &plain[pos..];
            let Some(prefix) = rest.get(..RECORD_PREFIX) else {
                return Err(ReadError(format!("{}: a record is cut short", place())));
            };
            let len = u64::from_le_bytes(prefix[1..].try_into().unwrap_or_default());
            let end = (RECORD_PREFIX as u64).saturating_add(len);
            if end > rest.len() as u64 {
                return Err(ReadError(format!(
                    "{}: a record of {len} bytes runs past the chunk's end",
                    place()
                )));
            }
            self.record(prefix[0], &rest[RECORD_PREFIX..end as usize], &place, sink, out, report)?;
            pos += end as usize;
        }
        Ok(())
    }
}

/// The MCAP file's records as the bytes arrive (`Records`): the data section is read, the summary after its
/// data-end record not (it repeats what the data held).
pub(super) struct McapParser {
    records: Records,
    schemas: Schemas,
}

impl McapParser {
    pub fn new() -> Self {
        Self {
            records: Records::new(MAGIC),
            schemas: Schemas::default(),
        }
    }

    pub fn push(
        &mut self,
        bytes: &[u8],
        sink: &mut Sink,
        out: &mut Vec<f64>,
        report: &mut ReadReport,
    ) -> Result<(), ReadError> {
        let not_mcap = "the file does not start with the MCAP magic (89 4D 43 41 50 30 0D 0A): it is not an MCAP file";
        let schemas = &mut self.schemas;
        self.records.push(bytes, not_mcap, |rest, at| {
            let Some(prefix) = rest.get(..RECORD_PREFIX) else {
                return Ok(Next::More);
            };
            let op = prefix[0];
            let len = u64::from_le_bytes(prefix[1..].try_into().unwrap_or_default());
            let total = (RECORD_PREFIX as u64).saturating_add(len);
            if op == OP_DATA_END || op == OP_FOOTER {
                return Ok(Next::End);
            }
            let wanted = matches!(op, OP_SCHEMA | OP_CHANNEL | OP_MESSAGE | OP_CHUNK);
            let what = || format!("byte {at}: an MCAP record (opcode 0x{op:02x})");
            if let Some(next) = Next::framing(wanted, len, total, rest.len(), what)? {
                return Ok(next);
            }
            let content = &rest[RECORD_PREFIX..total as usize];
            if op == OP_CHUNK {
                schemas.chunk(content, at, sink, out, report)?;
            } else {
                schemas.record(op, content, &|| format!("byte {at}"), sink, out, report)?;
            }
            Ok(Next::Took(total))
        })
    }

    pub fn finish(&mut self) -> Result<(), ReadError> {
        self.records.finish("MCAP file", true)
    }
}

/// The topics of an MCAP file from its summary section: the footer (the 29-byte record before the closing magic)
/// gives where the summary starts; its schema and channel records name the topics and types, and its statistics
/// record counts each channel's messages.
pub(super) fn summary_topics(tail: &[u8], tail_start: u64) -> Result<Vec<Topic>, String> {
    const FOOTER: usize = RECORD_PREFIX + 20;
    if !tail.ends_with(MAGIC) || tail.len() < FOOTER + MAGIC.len() {
        return Err("the MCAP file does not end with its magic: it is cut short".into());
    }
    let footer_at = tail.len() - MAGIC.len() - FOOTER;
    let footer = &tail[footer_at..footer_at + FOOTER];
    if footer[0] != OP_FOOTER {
        return Err("the MCAP file has no footer before its closing magic".into());
    }
    let summary_start = u64::from_le_bytes(footer[9..17].try_into().unwrap_or_default());
    if summary_start == 0 {
        return Err("the MCAP file has no summary section: its topics are found as it is read".into());
    }
    let start = summary_start
        .checked_sub(tail_start)
        .filter(|&s| s <= footer_at as u64)
        .ok_or_else(|| format!("the MCAP summary starts at byte {summary_start}, outside the bytes given"))?
        as usize;
    let mut schemas = HashMap::new();
    let mut channels: Vec<(u16, u16, String)> = Vec::new();
    let mut counts: HashMap<u16, u64> = HashMap::new();
    let mut pos = start;
    while pos < footer_at {
        let at = tail_start + pos as u64;
        let rest = &tail[pos..footer_at];
        let prefix = rest.get(..RECORD_PREFIX).ok_or_else(|| format!("byte {at}: a summary record is cut short"))?;
        let len = u64::from_le_bytes(prefix[1..].try_into().unwrap_or_default());
        let end = (RECORD_PREFIX as u64).saturating_add(len);
        if end > rest.len() as u64 {
            return Err(format!("byte {at}: a summary record runs past the footer"));
        }
        let content = &rest[RECORD_PREFIX..end as usize];
        let bad = |e: String| format!("byte {at}: {e}");
        match prefix[0] {
            OP_SCHEMA => {
                let (id, name) = schema(content).map_err(bad)?;
                schemas.insert(id, name);
            }
            OP_CHANNEL => {
                let (id, schema_id, topic, _) = channel(content).map_err(bad)?;
                channels.push((id, schema_id, topic));
            }
            OP_STATISTICS => {
                let mut c = Content::new(content);
                // message_count, schema_count, channel_count, attachment_count, metadata_count, chunk_count,
                // message_start_time, message_end_time: 8 + 2 + 4·4 + 8 + 8 bytes.
                c.take(42).map_err(bad)?;
                let map_len = c.u32().map_err(bad)? as usize;
                let mut map = Content::new(c.take(map_len).map_err(bad)?);
                while map.at < map.bytes.len() {
                    let id = map.u16().map_err(bad)?;
                    counts.insert(id, map.u64().map_err(bad)?);
                }
            }
            _ => {}
        }
        pos += end as usize;
    }
    channels.sort_by_key(|c| c.0);
    Ok(channels
        .into_iter()
        .map(|(id, schema_id, topic)| Topic {
            topic,
            message_type: schemas.get(&schema_id).cloned().unwrap_or_default(),
            messages: counts.get(&id).copied().unwrap_or(0),
        })
        .collect())
}
