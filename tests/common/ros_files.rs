//! ROS 1 bags (format 2.0) and MCAP files written for the tests, with every chunk compression the reader knows.

use std::io::Write;

/// A chunk's records compressed as `compression` names it.
pub fn compress(compression: &str, plain: &[u8]) -> Vec<u8> {
    match compression {
        "" | "none" => plain.to_vec(),
        "bz2" => {
            let mut e = bzip2::write::BzEncoder::new(Vec::new(), bzip2::Compression::fast());
            e.write_all(plain).unwrap();
            e.finish().unwrap()
        }
        "lz4" => {
            let mut e = lz4_flex::frame::FrameEncoder::new(Vec::new());
            e.write_all(plain).unwrap();
            e.finish().unwrap()
        }
        "zstd" => ruzstd::encoding::compress_to_vec(plain, ruzstd::encoding::CompressionLevel::Fastest),
        other => panic!("no compression {other}"),
    }
}

/// `sensor_msgs/Imu` in ROS 1 serialization: angular velocity and linear acceleration from `values`.
pub fn ros1_imu(stamp_ns: i64, values: [f64; 6]) -> Vec<u8> {
    let mut b = Vec::new();
    b.extend(0u32.to_le_bytes());
    b.extend(((stamp_ns / 1_000_000_000) as u32).to_le_bytes());
    b.extend(((stamp_ns % 1_000_000_000) as u32).to_le_bytes());
    let frame = frame_id(stamp_ns);
    b.extend((frame.len() as u32).to_le_bytes());
    b.extend(frame.as_bytes());
    push_imu_values(&mut b, values);
    b
}

/// `sensor_msgs/msg/Imu` in little-endian CDR.
pub fn cdr_imu(stamp_ns: i64, values: [f64; 6]) -> Vec<u8> {
    let mut b = vec![0, 1, 0, 0];
    b.extend(((stamp_ns / 1_000_000_000) as i32).to_le_bytes());
    b.extend(((stamp_ns % 1_000_000_000) as u32).to_le_bytes());
    let frame = frame_id(stamp_ns);
    b.extend((frame.len() as u32 + 1).to_le_bytes());
    b.extend(frame.as_bytes());
    b.push(0);
    // CDR aligns the float64 that follow to 8 bytes from the end of the encapsulation header.
    while (b.len() - 4) % 8 != 0 {
        b.push(0);
    }
    push_imu_values(&mut b, values);
    b
}

/// A frame_id of 0 to 9 characters, so that every CDR padding occurs.
fn frame_id(stamp_ns: i64) -> String {
    "imu_link_x"[..(stamp_ns / 10_000_000 % 10) as usize].to_string()
}

fn push_imu_values(b: &mut Vec<u8>, values: [f64; 6]) {
    let mut all = [0.0; 37];
    all[3] = 1.0;
    all[13..16].copy_from_slice(&values[..3]);
    all[25..28].copy_from_slice(&values[3..]);
    for v in all {
        b.extend(v.to_le_bytes());
    }
}

/// `sensor_msgs/Temperature` in ROS 1 serialization.
pub fn ros1_temperature(stamp_ns: i64, celsius: f64) -> Vec<u8> {
    let mut b = Vec::new();
    b.extend(0u32.to_le_bytes());
    b.extend(((stamp_ns / 1_000_000_000) as u32).to_le_bytes());
    b.extend(((stamp_ns % 1_000_000_000) as u32).to_le_bytes());
    b.extend(0u32.to_le_bytes());
    b.extend(celsius.to_le_bytes());
    b.extend(0.0f64.to_le_bytes());
    b
}

/// A bag: its connections (id, topic, type), its messages (connection, record time ns, bytes) in order.
pub struct Bag {
    pub connections: Vec<(u32, String, String)>,
    pub messages: Vec<(u32, u64, Vec<u8>)>,
    pub compression: &'static str,
    pub messages_per_chunk: usize,
}

fn bag_record(fields: &[(&str, Vec<u8>)], data: &[u8]) -> Vec<u8> {
    let mut header = Vec::new();
    for (name, value) in fields {
        header.extend(((name.len() + 1 + value.len()) as u32).to_le_bytes());
        header.extend(name.as_bytes());
        header.push(b'=');
        header.extend(value);
    }
    let mut r = Vec::new();
    r.extend((header.len() as u32).to_le_bytes());
    r.extend(header);
    r.extend((data.len() as u32).to_le_bytes());
    r.extend(data);
    r
}

fn ros_time(ns: u64) -> Vec<u8> {
    let mut t = ((ns / 1_000_000_000) as u32).to_le_bytes().to_vec();
    t.extend(((ns % 1_000_000_000) as u32).to_le_bytes());
    t
}

impl Bag {
    fn connection(&self, &(id, ref topic, ref kind): &(u32, String, String)) -> Vec<u8> {
        let data = bag_record(
            &[
                ("topic", topic.as_bytes().to_vec()),
                ("type", kind.as_bytes().to_vec()),
                ("md5sum", b"*".to_vec()),
            ],
            &[],
        );
        // The connection header is the record's data, without the data-length prefix the helper adds.
        let data = &data[4..data.len() - 4];
        bag_record(
            &[("op", vec![0x07]), ("conn", id.to_le_bytes().to_vec()), ("topic", topic.as_bytes().to_vec())],
            data,
        )
    }

    pub fn bytes(&self) -> Vec<u8> {
        let mut body = Vec::new();
        let mut infos = Vec::new();
        for (i, messages) in self.messages.chunks(self.messages_per_chunk.max(1)).enumerate() {
            let mut plain = Vec::new();
            if i == 0 {
                for c in &self.connections {
                    plain.extend(self.connection(c));
                }
            }
            for (conn, time, data) in messages {
                plain.extend(bag_record(
                    &[("op", vec![0x02]), ("conn", conn.to_le_bytes().to_vec()), ("time", ros_time(*time))],
                    data,
                ));
            }
            let chunk_pos = 4096 + 13 + body.len() as u64;
            body.extend(bag_record(
                &[
                    ("op", vec![0x05]),
                    ("compression", self.compression.as_bytes().to_vec()),
                    ("size", (plain.len() as u32).to_le_bytes().to_vec()),
                ],
                &compress(self.compression, &plain),
            ));
            let mut counts = Vec::new();
            for &(id, ..) in &self.connections {
                let n = messages.iter().filter(|m| m.0 == id).count() as u32;
                if n > 0 {
                    counts.extend(id.to_le_bytes());
                    counts.extend(n.to_le_bytes());
                }
            }
            infos.push(bag_record(
                &[
                    ("op", vec![0x06]),
                    ("ver", 1u32.to_le_bytes().to_vec()),
                    ("chunk_pos", chunk_pos.to_le_bytes().to_vec()),
                    ("start_time", ros_time(messages[0].1)),
                    ("end_time", ros_time(messages[messages.len() - 1].1)),
                    ("count", ((counts.len() / 8) as u32).to_le_bytes().to_vec()),
                ],
                &counts,
            ));
        }
        let index_pos = 13 + 4096 + body.len() as u64;
        let fields = [
            ("op", vec![0x03]),
            ("index_pos", index_pos.to_le_bytes().to_vec()),
            ("conn_count", (self.connections.len() as u32).to_le_bytes().to_vec()),
            ("chunk_count", (infos.len() as u32).to_le_bytes().to_vec()),
        ];
        let bare = bag_record(&fields, &[]).len();
        let mut file = b"#ROSBAG V2.0\n".to_vec();
        file.extend(bag_record(&fields, &vec![b' '; 4096 - bare]));
        file.extend(body);
        for c in &self.connections {
            file.extend(self.connection(c));
        }
        for info in infos {
            file.extend(info);
        }
        file
    }
}

/// An MCAP file: schemas (id, name), channels (id, schema id, topic, encoding), messages (channel, log time, bytes).
pub struct Mcap {
    pub schemas: Vec<(u16, String)>,
    pub channels: Vec<(u16, u16, String, String)>,
    pub messages: Vec<(u16, u64, Vec<u8>)>,
    pub compression: &'static str,
    pub crc: bool,
    pub messages_per_chunk: usize,
}

fn mcap_record(op: u8, content: &[u8]) -> Vec<u8> {
    let mut r = vec![op];
    r.extend((content.len() as u64).to_le_bytes());
    r.extend(content);
    r
}

fn string(s: &str) -> Vec<u8> {
    let mut b = (s.len() as u32).to_le_bytes().to_vec();
    b.extend(s.as_bytes());
    b
}

impl Mcap {
    fn schema(&self, (id, name): &(u16, String)) -> Vec<u8> {
        let mut c = id.to_le_bytes().to_vec();
        c.extend(string(name));
        c.extend(string("ros2msg"));
        c.extend(string("float64 x"));
        mcap_record(0x03, &c)
    }

    fn channel(&self, (id, schema, topic, encoding): &(u16, u16, String, String)) -> Vec<u8> {
        let mut c = id.to_le_bytes().to_vec();
        c.extend(schema.to_le_bytes());
        c.extend(string(topic));
        c.extend(string(encoding));
        c.extend(0u32.to_le_bytes());
        mcap_record(0x04, &c)
    }

    pub fn bytes(&self) -> Vec<u8> {
        let mut file = b"\x89MCAP0\r\n".to_vec();
        let mut header = string("ros2");
        header.extend(string("davar tests"));
        file.extend(mcap_record(0x01, &header));
        for (i, messages) in self.messages.chunks(self.messages_per_chunk.max(1)).enumerate() {
            let mut plain = Vec::new();
            if i == 0 {
                plain.extend(self.schemas.iter().flat_map(|s| self.schema(s)));
                plain.extend(self.channels.iter().flat_map(|c| self.channel(c)));
            }
            for (channel, time, data) in messages {
                let mut m = channel.to_le_bytes().to_vec();
                m.extend(0u32.to_le_bytes());
                m.extend(time.to_le_bytes());
                m.extend(time.to_le_bytes());
                m.extend(data);
                plain.extend(mcap_record(0x05, &m));
            }
            let crc = if self.crc {
                let mut c = flate2::Crc::new();
                c.update(&plain);
                c.sum()
            } else {
                0
            };
            let compressed = compress(self.compression, &plain);
            let mut c = Vec::new();
            c.extend(messages[0].1.to_le_bytes());
            c.extend(messages[messages.len() - 1].1.to_le_bytes());
            c.extend((plain.len() as u64).to_le_bytes());
            c.extend(crc.to_le_bytes());
            c.extend(string(self.compression));
            c.extend((compressed.len() as u64).to_le_bytes());
            c.extend(compressed);
            file.extend(mcap_record(0x06, &c));
        }
        file.extend(mcap_record(0x0F, &0u32.to_le_bytes()));
        let summary_start = file.len() as u64;
        for s in &self.schemas {
            file.extend(self.schema(s));
        }
        for c in &self.channels {
            file.extend(self.channel(c));
        }
        let mut stats = (self.messages.len() as u64).to_le_bytes().to_vec();
        stats.extend((self.schemas.len() as u16).to_le_bytes());
        stats.extend((self.channels.len() as u32).to_le_bytes());
        // attachment, metadata and chunk counts; message start and end times.
        stats.extend([0u8; 12]);
        stats.extend([0u8; 16]);
        let mut map = Vec::new();
        for &(id, ..) in &self.channels {
            map.extend(id.to_le_bytes());
            map.extend((self.messages.iter().filter(|m| m.0 == id).count() as u64).to_le_bytes());
        }
        stats.extend((map.len() as u32).to_le_bytes());
        stats.extend(map);
        file.extend(mcap_record(0x0B, &stats));
        let mut footer = summary_start.to_le_bytes().to_vec();
        footer.extend(0u64.to_le_bytes());
        footer.extend(0u32.to_le_bytes());
        file.extend(mcap_record(0x02, &footer));
        file.extend(b"\x89MCAP0\r\n");
        file
    }
}
