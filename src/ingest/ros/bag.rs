//! ROS 1 bag format 2.0 (ROS wiki "Bags/Format/2.0"): the line `#ROSBAG V2.0`, then records of
//! `header_len: u32, header (fields "name=value", each u32-length-prefixed), data_len: u32, data`, the field `op`
//! saying what a record is. Connection (0x07) and message (0x02) records come at the top level or inside chunk
//! records (0x05, compressed as a whole); the index (0x04) and chunk-info (0x06) records are skipped while
//! streaming and read only to list the topics.

use super::chunk::decompress;
use super::messages::Encoding;
use super::{Next, Records, Sink, Topic};
use crate::ingest::{ReadError, ReadReport};

pub(super) const MAGIC: &[u8] = b"#ROSBAG V2.0\n";
const OP_MESSAGE: u8 = 0x02;
const OP_BAG_HEADER: u8 = 0x03;
const OP_CHUNK: u8 = 0x05;
const OP_CHUNK_INFO: u8 = 0x06;
const OP_CONNECTION: u8 = 0x07;
/// A record header holds a few short fields; a longer one is a corrupt length.
const MAX_HEADER_BYTES: u64 = 1 << 20;

/// A record header's fields.
struct Fields<'a>(Vec<(&'a [u8], &'a [u8])>);

impl<'a> Fields<'a> {
    fn parse(mut bytes: &'a [u8]) -> Result<Self, String> {
        let mut fields = Vec::new();
        while !bytes.is_empty() {
            let len = bytes
                .get(..4)
                .map(|b| u32::from_le_bytes(b.try_into().unwrap_or_default()) as usize)
                .ok_or("a header field is cut short")?;
            let field = bytes
                .get(4..4 + len)
                .ok_or_else(|| format!("a header field declares {len} bytes, more than the header holds"))?;
            let eq = field
                .iter()
                .position(|&b| b == b'=')
                .ok_or("a header field has no '='")?;
            fields.push((&field[..eq], &field[eq + 1..]));
            bytes = &bytes[4 + len..];
        }
        Ok(Self(fields))
    }

    fn get(&self, name: &str) -> Option<&'a [u8]> {
        self.0
            .iter()
            .find(|(n, _)| *n == name.as_bytes())
            .map(|(_, v)| *v)
    }

    fn text(&self, name: &str) -> Option<String> {
        self.get(name).map(|v| String::from_utf8_lossy(v).into_owned())
    }

    fn u32(&self, name: &str) -> Result<u32, String> {
        self.get(name)
            .and_then(|v| v.try_into().ok())
            .map(u32::from_le_bytes)
            .ok_or_else(|| format!("its header has no 4-byte field {name}"))
    }

    fn u64(&self, name: &str) -> Result<u64, String> {
        self.get(name)
            .and_then(|v| v.try_into().ok())
            .map(u64::from_le_bytes)
            .ok_or_else(|| format!("its header has no 8-byte field {name}"))
    }

    fn op(&self) -> Result<u8, String> {
        match self.get("op") {
            Some([op]) => Ok(*op),
            _ => Err("its header has no one-byte field op".into()),
        }
    }

    /// A ROS 1 `time` field (u32 seconds, u32 nanoseconds) in nanoseconds.
    fn time(&self, name: &str) -> Result<u64, String> {
        let t = self.u64(name)?;
        Ok((t & 0xffff_ffff) * 1_000_000_000 + (t >> 32))
    }
}

/// The lengths of the record starting at `bytes` (header length, data length), once 8 + header bytes are there.
fn lengths(bytes: &[u8]) -> Result<Option<(u64, Option<u64>)>, String> {
    let Some(h) = bytes.get(..4) else {
        return Ok(None);
    };
    let header_len = u32::from_le_bytes(h.try_into().unwrap_or_default()) as u64;
    if header_len > MAX_HEADER_BYTES {
        return Err(format!(
            "a record header declares {header_len} bytes (a header holds a few fields): the file is corrupt"
        ));
    }
    let data_len = bytes
        .get(4 + header_len as usize..8 + header_len as usize)
        .map(|d| u32::from_le_bytes(d.try_into().unwrap_or_default()) as u64);
    Ok(Some((header_len, data_len)))
}

/// Hands each connection and message record to the sink; `at` is the record's place for the findings.
fn record(
    fields: &Fields,
    data: &[u8],
    at: &dyn Fn() -> String,
    sink: &mut Sink,
    out: &mut Vec<f64>,
    report: &mut ReadReport,
) -> Result<(), ReadError> {
    let bad = |e: String| ReadError(format!("{}: a bag record {e}", at()));
    match fields.op().map_err(bad)? {
        OP_CONNECTION => {
            let id = fields.u32("conn").map_err(bad)?;
            let connection = Fields::parse(data).map_err(|e| bad(format!("'s connection header: {e}")))?;
            // The 2012 recorder wrote the topic only in the record header.
            let topic = fields
                .text("topic")
                .or_else(|| connection.text("topic"))
                .unwrap_or_default();
            let message_type = connection.text("type").unwrap_or_default();
            sink.channel(id, &topic, &message_type, Some(Encoding::Ros1))
        }
        OP_MESSAGE => {
            let id = fields.u32("conn").map_err(bad)?;
            let time = fields.time("time").map_err(bad)?;
            sink.message(id, time, data, at, out, report)
        }
        _ => Ok(()),
    }
}

/// The records of a decompressed chunk, complete in memory.
fn chunk_records(
    plain: &[u8],
    chunk_at: u64,
    sink: &mut Sink,
    out: &mut Vec<f64>,
    report: &mut ReadReport,
) -> Result<(), ReadError> {
    let mut pos = 0usize;
    while pos < plain.len() {
        let place = |p: usize| format!("byte {p} of the chunk at byte {chunk_at}");
        let rest = &plain[pos..];
        let (header_len, data_len) = match lengths(rest) {
            Ok(Some((h, Some(d)))) => (h as usize, d as usize),
            Ok(_) => return Err(ReadError(format!("{}: a record is cut short", place(pos)))),
            Err(e) => return Err(ReadError(format!("{}: {e}", place(pos)))),
        };
        let end = 8 + header_len + data_len;
        if end > rest.len() {
            return Err(ReadError(format!(
                "{}: a record of {end} bytes runs past the chunk's end",
                place(pos)
            )));
        }
        let fields = Fields::parse(&rest[4..4 + header_len])
            .map_err(|e| ReadError(format!("{}: {e}", place(pos))))?;
        record(&fields, &rest[8 + header_len..end], &|| place(pos), sink, out, report)?;
        pos += end;
    }
    Ok(())
}

/// The bag's records as the bytes arrive (`Records`): connection, message and chunk records are decoded once
/// complete, the others skipped.
pub(super) struct BagParser(Records);

impl BagParser {
    pub fn new() -> Self {
        Self(Records::new(MAGIC))
    }

    pub fn push(
        &mut self,
        bytes: &[u8],
        sink: &mut Sink,
        out: &mut Vec<f64>,
        report: &mut ReadReport,
    ) -> Result<(), ReadError> {
        let not_bag = "the file does not start with #ROSBAG V2.0: it is not a ROS 1 bag of format 2.0";
        self.0.push(bytes, not_bag, |rest, at| {
            let at_byte = |e: String| ReadError(format!("byte {at}: {e}"));
            let (header_len, data_len) = match lengths(rest).map_err(at_byte)? {
                Some((h, Some(d))) => (h, d),
                _ => return Ok(Next::More),
            };
            let fields = Fields::parse(&rest[4..4 + header_len as usize])
                .map_err(|e| at_byte(format!("a bag record's header: {e}")))?;
            let op = fields.op().map_err(|e| at_byte(format!("a bag record: {e}")))?;
            let total = 8 + header_len + data_len;
            let wanted = matches!(op, OP_MESSAGE | OP_CHUNK | OP_CONNECTION);
            if let Some(next) = Next::framing(wanted, data_len, total, rest.len(), || format!("byte {at}: a bag record"))? {
                return Ok(next);
            }
            let data = &rest[8 + header_len as usize..total as usize];
            if op == OP_CHUNK {
                let compression = fields.text("compression").unwrap_or_default();
                let size = fields.u32("size").map_err(|e| at_byte(format!("a chunk record: {e}")))?;
                let plain = decompress(&compression, data, size as u64)
                    .map_err(|e| at_byte(format!("the {compression} chunk {e}")))?;
                chunk_records(&plain, at, sink, out, report)?;
            } else {
                record(&fields, data, &|| format!("byte {at}"), sink, out, report)?;
            }
            Ok(Next::Took(total))
        })
    }

    pub fn finish(&mut self) -> Result<(), ReadError> {
        self.0.finish("bag", false)
    }
}

/// The topics of a bag from its index: the bag header (at byte 13 of `head`) gives `index_pos`, from where the
/// connection records name the topics and the chunk-info records count each connection's messages.
pub(super) fn index_topics(head: &[u8], tail: &[u8], tail_start: u64) -> Result<Vec<Topic>, String> {
    let bag_header = head.get(MAGIC.len()..).unwrap_or_default();
    let header_len = match lengths(bag_header)? {
        Some((h, Some(_))) => h as usize,
        _ => return Err("the bag header record is cut short".into()),
    };
    let fields = Fields::parse(&bag_header[4..4 + header_len])?;
    if fields.op()? != OP_BAG_HEADER {
        return Err("the bag's first record is not its bag header".into());
    }
    let index_pos = fields.u64("index_pos")?;
    if index_pos == 0 {
        return Err("the bag has no index (it was not closed): rosbag reindex makes one".into());
    }
    let start = index_pos
        .checked_sub(tail_start)
        .filter(|&s| s <= tail.len() as u64)
        .ok_or_else(|| format!("the bag's index starts at byte {index_pos}, outside the bytes given"))? as usize;
    let mut topics: Vec<(u32, Topic)> = Vec::new();
    let mut pos = start;
    while pos < tail.len() {
        let rest = &tail[pos..];
        let at = tail_start + pos as u64;
        let (header_len, data_len) = match lengths(rest)? {
            Some((h, Some(d))) if 8 + h + d <= rest.len() as u64 => (h as usize, d as usize),
            _ => return Err(format!("byte {at}: an index record is cut short")),
        };
        let fields = Fields::parse(&rest[4..4 + header_len]).map_err(|e| format!("byte {at}: {e}"))?;
        let data = &rest[8 + header_len..8 + header_len + data_len];
        match fields.op()? {
            OP_CONNECTION => {
                let id = fields.u32("conn")?;
                let connection = Fields::parse(data)?;
                let topic = fields.text("topic").or_else(|| connection.text("topic")).unwrap_or_default();
                topics.push((
                    id,
                    Topic {
                        topic,
                        message_type: connection.text("type").unwrap_or_default(),
                        messages: 0,
                    },
                ));
            }
            OP_CHUNK_INFO => {
                for pair in data.chunks_exact(8) {
                    let id = u32::from_le_bytes(pair[..4].try_into().unwrap_or_default());
                    let count = u32::from_le_bytes(pair[4..].try_into().unwrap_or_default());
                    if let Some((_, t)) = topics.iter_mut().find(|(c, _)| *c == id) {
                        t.messages += count as u64;
                    }
                }
            }
            _ => {}
        }
        pos += 8 + header_len + data_len;
    }
    // Several connections (publishers) may share a topic: one line a topic.
    let mut merged: Vec<Topic> = Vec::new();
    for (_, t) in topics {
        match merged.iter_mut().find(|m| m.topic == t.topic) {
            Some(m) => m.messages += t.messages,
            None => merged.push(t),
        }
    }
    Ok(merged)
}
