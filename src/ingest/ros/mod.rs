//! Robotics recordings: ROS 1 bags (format 2.0) and MCAP files, read record by record as the bytes stream in, so
//! that memory stays bounded by one chunk whatever the file's size. A `sensor_msgs/Imu` topic becomes six channels
//! (gyro in rad/s, accelerometer in m/s², REP 103) stamped by `header.stamp`, which goes through the same clock as a
//! text time column (τ0, dropouts, repeats, jitter); a `sensor_msgs/Temperature` topic may join as a seventh.
//!
//! The container formats are read by hand (`bag`, `mcap`): the records are a few fixed layouts, and the crates
//! that read them either hold the file in memory (rosbag readers) or decompress through C libraries that do not
//! build for wasm32 (the `mcap` crate's lz4 and zstd). Decompression is the crates' (`chunk`).

mod bag;
mod chunk;
mod mcap;
mod messages;

use std::collections::{HashMap, VecDeque};

use super::timestamps::Timeline;
use super::{warn, ColumnSelector, ReadError, ReadReport, ReaderOptions};
use messages::{Encoding, Role, Stamp};

/// The channels of a `sensor_msgs/Imu` topic, in order, and their units.
pub const IMU_COLUMNS: [&str; 6] = ["gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"];
const IMU_UNITS: [&str; 6] = ["rad/s", "rad/s", "rad/s", "m/s2", "m/s2", "m/s2"];
/// The column a `temperatureTopic` adds, after the six.
pub const TEMPERATURE_COLUMN: &str = "temperature";

/// A topic of a bag or MCAP file: its name, message type and message count.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Topic {
    pub topic: String,
    pub message_type: String,
    pub messages: u64,
}

/// The container around the messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Container {
    RosBag,
    Mcap,
}

impl Container {
    /// The container a file's first bytes announce.
    pub fn detect(first: &[u8]) -> Option<Self> {
        if first.starts_with(bag::MAGIC) {
            Some(Self::RosBag)
        } else if first.starts_with(mcap::MAGIC) {
            Some(Self::Mcap)
        } else {
            None
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::RosBag => "rosbag",
            Self::Mcap => "mcap",
        }
    }
}

/// The topics of a bag (its index: connection and chunk-info records from `index_pos`, which the bag header at
/// the file's start gives) or an MCAP file (its summary section, which the footer at the file's end locates):
/// `head` is the file's first bytes (4 KiB hold a bag's header), `tail` its last bytes from byte `tail_start`
/// (the last 4 MiB hold any recording's index).
pub fn topics(head: &[u8], tail: &[u8], tail_start: u64) -> Result<Vec<Topic>, String> {
    match Container::detect(head) {
        Some(Container::RosBag) => bag::index_topics(head, tail, tail_start),
        Some(Container::Mcap) => mcap::summary_topics(tail, tail_start),
        None => Err("the file is neither a ROS 1 bag (#ROSBAG V2.0) nor an MCAP file".into()),
    }
}

/// What a container's parser makes of the bytes at a record's start.
pub(super) enum Next {
    /// The record is not complete yet.
    More,
    /// A record of this many bytes was read.
    Took(u64),
    /// A record of this many bytes is not needed: it is skipped as it arrives, never held.
    Skip(u64),
    /// The data are over (MCAP's data-end record): nothing after is read.
    End,
}

impl Next {
    /// What to do with a record of `total` bytes (`declared` of them its body) that `available` bytes have
    /// arrived of: skip it if not `wanted`, refuse a body beyond a chunk's bound (`what` names the record), wait
    /// for the rest; None once it is complete and wanted.
    pub fn framing(
        wanted: bool,
        declared: u64,
        total: u64,
        available: usize,
        what: impl Fn() -> String,
    ) -> Result<Option<Next>, ReadError> {
        if !wanted {
            return Ok(Some(Next::Skip(total)));
        }
        if declared > chunk::MAX_CHUNK_BYTES {
            return Err(ReadError(format!(
                "{} declares {declared} bytes, more than a chunk holds ({}): the file is corrupt",
                what(),
                chunk::MAX_CHUNK_BYTES
            )));
        }
        Ok(((available as u64) < total).then_some(Next::More))
    }
}

/// A file's bytes as they arrive, cut into records after its magic: each record is handed over once complete, so
/// the bytes held are at most one record.
pub(super) struct Records {
    magic: &'static [u8],
    pending: Vec<u8>,
    /// The file offset of `pending[0]`.
    at: u64,
    /// Bytes still to skip of a record not needed.
    skip: u64,
    opened: bool,
    ended: bool,
}

impl Records {
    pub fn new(magic: &'static [u8]) -> Self {
        Self {
            magic,
            pending: Vec::new(),
            at: 0,
            skip: 0,
            opened: false,
            ended: false,
        }
    }

    /// Appends `bytes` and hands each record start to `next(bytes from it, its file offset)`; `not_this` is the
    /// message for a file without the magic.
    pub fn push(
        &mut self,
        bytes: &[u8],
        not_this: &str,
        mut next: impl FnMut(&[u8], u64) -> Result<Next, ReadError>,
    ) -> Result<(), ReadError> {
        if self.ended {
            return Ok(());
        }
        let skipped = self.skip.min(bytes.len() as u64);
        self.skip -= skipped;
        self.at += skipped;
        self.pending.extend_from_slice(&bytes[skipped as usize..]);
        let mut pos = 0usize;
        let result = loop {
            let rest = &self.pending[pos..];
            if !self.opened {
                if rest.len() < self.magic.len() {
                    break Ok(());
                }
                if !rest.starts_with(self.magic) {
                    break Err(ReadError(not_this.into()));
                }
                self.opened = true;
                pos += self.magic.len();
                continue;
            }
            match next(rest, self.at + pos as u64) {
                Ok(Next::More) => break Ok(()),
                Ok(Next::Took(n)) => pos += n as usize,
                Ok(Next::Skip(n)) if n <= rest.len() as u64 => pos += n as usize,
                Ok(Next::Skip(n)) => {
                    self.skip = n - rest.len() as u64;
                    pos = self.pending.len();
                    break Ok(());
                }
                Ok(Next::End) => {
                    self.ended = true;
                    pos = self.pending.len();
                    break Ok(());
                }
                Err(e) => break Err(e),
            }
        };
        self.pending.drain(..pos);
        self.at += pos as u64;
        result
    }

    /// At the file's end: an error where it was too short for its magic, or cut inside a record, or (where
    /// `must_end`) without the record that ends its data.
    pub fn finish(&self, what: &str, must_end: bool) -> Result<(), ReadError> {
        if !self.opened {
            return Err(ReadError(format!(
                "the file holds {} bytes: too short for {what}",
                self.pending.len()
            )));
        }
        if !self.pending.is_empty() || self.skip > 0 {
            return Err(ReadError(format!(
                "the {what} is cut short: its record at byte {} is incomplete",
                self.at
            )));
        }
        if must_end && !self.ended {
            return Err(ReadError(format!(
                "the {what} is cut short: it ends at byte {} without the record that ends its data",
                self.at
            )));
        }
        Ok(())
    }
}

enum Parser {
    Bag(bag::BagParser),
    Mcap(mcap::McapParser),
}

/// A bag or MCAP file's bytes in, the chosen IMU columns out (interleaved, one frame a message).
pub(super) struct RosDecoder {
    parser: Parser,
    sink: Sink,
}

impl RosDecoder {
    pub fn new(
        container: Container,
        options: &ReaderOptions,
        report: &mut ReadReport,
    ) -> Result<Self, ReadError> {
        let sink = Sink::new(container, options)?;
        sink.describe(report);
        let parser = match container {
            Container::RosBag => Parser::Bag(bag::BagParser::new()),
            Container::Mcap => Parser::Mcap(mcap::McapParser::new()),
        };
        Ok(Self { parser, sink })
    }

    pub fn push(
        &mut self,
        bytes: &[u8],
        out: &mut Vec<f64>,
        report: &mut ReadReport,
    ) -> Result<(), ReadError> {
        let pushed = match &mut self.parser {
            Parser::Bag(p) => p.push(bytes, &mut self.sink, out, report),
            Parser::Mcap(p) => p.push(bytes, &mut self.sink, out, report),
        };
        report.topics = Some(self.sink.topics.clone());
        pushed
    }

    pub fn finish(&mut self, out: &mut Vec<f64>, report: &mut ReadReport) -> Result<(), ReadError> {
        match &mut self.parser {
            Parser::Bag(p) => p.finish()?,
            Parser::Mcap(p) => p.finish()?,
        }
        self.sink.finish(out, report)?;
        report.topics = Some(self.sink.topics.clone());
        Ok(())
    }
}

/// What the reader makes of one connection (bag) or channel (MCAP).
struct Channel {
    /// Its index in `Sink::topics`.
    topic: usize,
    role: Role,
    encoding: Encoding,
    /// The chosen IMU topic, or the temperature topic.
    chosen: bool,
}

/// The messages of both containers, turned into samples: topics chosen, Imu and Temperature decoded, the
/// temperature joined to the IMU's stamps, and the stamps put through the clock.
pub(super) struct Sink {
    container: Container,
    /// The IMU topic read: the option's, or the first found.
    topic: Option<String>,
    explicit_topic: bool,
    temperature_topic: Option<String>,
    /// For each selected column, its index in IMU_COLUMNS (6: the temperature).
    slots: Vec<usize>,
    channels: HashMap<u32, Channel>,
    topics: Vec<Topic>,
    timeline: Timeline,
    /// The first IMU stamp: times are counted from it, so that they keep nanosecond resolution in f64.
    origin: Option<Stamp>,
    imu_messages: u64,
    /// IMU messages unreadable since the last readable one (or the start). Between readable messages their times
    /// become a dropout and their values are counted unreadable; before the first readable one or after the last
    /// they are outside the record, which a warning says.
    unreadable_since: u64,
    zero_stamps: u64,
    /// Temperatures not yet reached by the IMU's stamps, and the latest one that was.
    temperatures: VecDeque<(Stamp, f64)>,
    temperature: f64,
    record: Vec<f64>,
}

/// Temperatures held ahead of the IMU stamps; beyond, the oldest is taken as reached.
const MAX_HELD_TEMPERATURES: usize = 4096;

impl Sink {
    fn new(container: Container, options: &ReaderOptions) -> Result<Self, ReadError> {
        let temperature_topic = options.temperature_topic.clone();
        let names: Vec<&str> = IMU_COLUMNS
            .iter()
            .copied()
            .chain(temperature_topic.as_ref().map(|_| TEMPERATURE_COLUMN))
            .collect();
        let slots = options
            .columns
            .iter()
            .map(|c| match c {
                ColumnSelector::Index(i) if *i < names.len() => Ok(*i),
                ColumnSelector::Name(n) if names.contains(&n.as_str()) => {
                    Ok(names.iter().position(|m| m == n).unwrap_or(0))
                }
                other => Err(ReadError(format!(
                    "column {}: a {} file's IMU gives the columns {}{}",
                    match other {
                        ColumnSelector::Index(i) => i.to_string(),
                        ColumnSelector::Name(n) => format!("\"{n}\""),
                    },
                    container.name(),
                    names.join(", "),
                    if temperature_topic.is_none() {
                        " (and temperature with temperatureTopic)"
                    } else {
                        ""
                    }
                ))),
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            container,
            topic: options.topic.clone(),
            explicit_topic: options.topic.is_some(),
            temperature_topic,
            record: vec![0.0; slots.len()],
            timeline: Timeline::new(slots.len(), "message"),
            slots,
            channels: HashMap::new(),
            topics: Vec::new(),
            origin: None,
            imu_messages: 0,
            unreadable_since: 0,
            zero_stamps: 0,
            temperatures: VecDeque::new(),
            temperature: f64::NAN,
        })
    }

    /// The columns and their units, for the report.
    fn describe(&self, report: &mut ReadReport) {
        report.format = self.container.name().into();
        let with_temperature = self.temperature_topic.is_some();
        let columns = IMU_COLUMNS
            .iter()
            .chain(with_temperature.then_some(&TEMPERATURE_COLUMN));
        report.columns = Some(columns.map(|c| c.to_string()).collect());
        let units = IMU_UNITS.iter().chain(with_temperature.then_some(&"degC"));
        report.units = Some(units.map(|u| u.to_string()).collect());
    }

    /// A connection or channel `id` on `topic`, of `message_type`, serialized as `encoding` (None: one this
    /// reader cannot decode).
    fn channel(
        &mut self,
        id: u32,
        topic: &str,
        message_type: &str,
        encoding: Option<Encoding>,
    ) -> Result<(), ReadError> {
        if self.channels.contains_key(&id) {
            return Ok(());
        }
        let index = match self.topics.iter().position(|t| t.topic == topic) {
            Some(i) => i,
            None => {
                self.topics.push(Topic {
                    topic: topic.to_string(),
                    message_type: message_type.to_string(),
                    messages: 0,
                });
                self.topics.len() - 1
            }
        };
        let role = Role::of(message_type);
        let mut chosen = false;
        if role == Role::Imu {
            match self.topic.as_deref() {
                Some(t) if t == topic => chosen = true,
                Some(_) if self.explicit_topic => {}
                Some(_) => {
                    let imus: Vec<&str> = self
                        .topics
                        .iter()
                        .filter(|t| Role::of(&t.message_type) == Role::Imu)
                        .map(|t| t.topic.as_str())
                        .collect();
                    return Err(ReadError(format!(
                        "the file has more than one sensor_msgs/Imu topic ({}): choose one with the topic option",
                        imus.join(", ")
                    )));
                }
                None => {
                    self.topic = Some(topic.to_string());
                    chosen = true;
                }
            }
        } else if self.topic.as_deref() == Some(topic) {
            return Err(ReadError(format!(
                "topic {topic} is {message_type}, not sensor_msgs/Imu"
            )));
        }
        if self.temperature_topic.as_deref() == Some(topic) {
            if role != Role::Temperature {
                return Err(ReadError(format!(
                    "temperatureTopic {topic} is {message_type}, not sensor_msgs/Temperature"
                )));
            }
            chosen = true;
        }
        if chosen && encoding.is_none() {
            return Err(ReadError(format!(
                "topic {topic} is not serialized as ROS 1 or CDR, the encodings this reader decodes"
            )));
        }
        self.channels.insert(
            id,
            Channel {
                topic: index,
                role,
                encoding: encoding.unwrap_or(Encoding::Ros1),
                chosen,
            },
        );
        Ok(())
    }

    /// A message on channel `id`, recorded at `record_time` (ns; the bag's or MCAP's log time), at the place `at`
    /// says (made only for a finding).
    fn message(
        &mut self,
        id: u32,
        record_time: u64,
        data: &[u8],
        at: &dyn Fn() -> String,
        out: &mut Vec<f64>,
        report: &mut ReadReport,
    ) -> Result<(), ReadError> {
        let Some(channel) = self.channels.get(&id) else {
            warn(
                report,
                format!("{}: a message of connection {id}, which no connection record declared; skipped", at()),
            );
            return Ok(());
        };
        self.topics[channel.topic].messages += 1;
        if !channel.chosen {
            return Ok(());
        }
        let (role, encoding, topic_index) = (channel.role, channel.encoding, channel.topic);
        // The topic's name, only for a finding: not copied for every message.
        let topic = |s: &Self| s.topics[topic_index].topic.clone();
        if role == Role::Temperature {
            match messages::temperature(data, encoding) {
                Ok((stamp, t)) => {
                    if self.temperatures.len() == MAX_HELD_TEMPERATURES {
                        self.temperature = self.temperatures.pop_front().map_or(f64::NAN, |t| t.1);
                    }
                    self.temperatures.push_back((stamp, t));
                }
                Err(e) => warn(report, format!("{}: a {} message is unreadable ({e})", at(), topic(self))),
            }
            return Ok(());
        }
        self.imu_messages += 1;
        let number = self.imu_messages;
        let imu = match messages::imu(data, encoding) {
            Ok(imu) => imu,
            Err(e) => {
                self.unreadable_since += 1;
                warn(
                    report,
                    format!(
                        "message {number} ({}, {}) is unreadable ({e}); between readable messages its time becomes a dropout",
                        topic(self),
                        at()
                    ),
                );
                return Ok(());
            }
        };
        let skipped = std::mem::take(&mut self.unreadable_since);
        if skipped > 0 && self.origin.is_some() {
            report.unreadable += skipped * self.slots.len() as u64;
        } else if skipped > 0 {
            warn(
                report,
                format!("the record starts at message {number} of {}, the first readable one: the {skipped} before it are unreadable", topic(self)),
            );
        }
        let mut stamp = imu.stamp;
        if stamp == 0 {
            self.zero_stamps += 1;
            if self.zero_stamps == 1 {
                warn(
                    report,
                    format!("message {number} ({}): header.stamp is 0; the record time is used where it is", topic(self)),
                );
            }
            stamp = record_time.min(i64::MAX as u64) as i64;
        }
        while let Some(&(t, value)) = self.temperatures.front() {
            if t > stamp {
                break;
            }
            self.temperature = value;
            self.temperatures.pop_front();
        }
        for (value, &slot) in self.record.iter_mut().zip(&self.slots) {
            *value = imu.values.get(slot).copied().unwrap_or(self.temperature);
        }
        let origin = *self.origin.get_or_insert(stamp);
        let time = (stamp - origin) as f64 * 1e-9;
        self.timeline
            .push(Some(time), &self.record, number, out, report);
        Ok(())
    }

    fn finish(&mut self, out: &mut Vec<f64>, report: &mut ReadReport) -> Result<(), ReadError> {
        let skipped = self.unreadable_since;
        if skipped > 0 && self.origin.is_some() {
            let last = self.imu_messages - skipped;
            warn(report, format!("the record ends at message {last}, the last readable one: the {skipped} after it are unreadable"));
        }
        self.timeline.finish(out, report);
        let listed = || {
            self.topics
                .iter()
                .map(|t| format!("{} ({})", t.topic, t.message_type))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let found = |name: &str| self.topics.iter().any(|t| t.topic == name);
        if let Some(topic) = self.topic.as_deref().filter(|t| !found(t)) {
            return Err(ReadError(format!(
                "topic {topic} is not in the {} file; its topics: {}",
                self.container.name(),
                listed()
            )));
        }
        if self.topic.is_none() {
            return Err(ReadError(format!(
                "the {} file holds no sensor_msgs/Imu topic; its topics: {}",
                self.container.name(),
                if self.topics.is_empty() { "none".into() } else { listed() }
            )));
        }
        if let Some(topic) = self.temperature_topic.as_deref().filter(|t| !found(t)) {
            return Err(ReadError(format!(
                "temperatureTopic {topic} is not in the file; its topics: {}",
                listed()
            )));
        }
        Ok(())
    }
}
