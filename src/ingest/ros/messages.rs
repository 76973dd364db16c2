//! The two message types read: `sensor_msgs/Imu` and `sensor_msgs/Temperature`, in ROS 1 serialization (ROS wiki
//! "roscpp/Overview/MessagesSerializationAndAdaptingTypes": little-endian, no padding, strings as u32 length +
//! bytes) and in ROS 2 CDR (OMG DDS-XTypes 1.3 §7.4.3, XCDR1: a 4-byte encapsulation header, then each primitive
//! aligned to its own size from the header's end, strings as u32 length with the NUL + bytes).

/// How a channel's messages are serialized.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Encoding {
    Ros1,
    Cdr,
}

/// A header stamp, in nanoseconds since the epoch (ROS 1 `time` and ROS 2 `builtin_interfaces/Time` alike).
pub(super) type Stamp = i64;

#[derive(Debug)]
/// What a `sensor_msgs/Imu` message gives: the stamp, then angular velocity (rad/s) and linear acceleration (m/s²).
pub(super) struct Imu {
    pub stamp: Stamp,
    pub values: [f64; 6],
}

/// A cursor over a message's bytes.
struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
    /// CDR: where alignment counts from, the largest alignment, and the byte order.
    origin: usize,
    max_align: usize,
    big_endian: bool,
}

impl<'a> Cursor<'a> {
    fn new(bytes: &'a [u8], encoding: Encoding) -> Result<Self, String> {
        match encoding {
            Encoding::Ros1 => Ok(Self {
                bytes,
                at: 0,
                origin: 0,
                max_align: 1,
                big_endian: false,
            }),
            Encoding::Cdr => {
                let header = bytes
                    .get(..4)
                    .ok_or("shorter than its 4-byte CDR encapsulation header")?;
                // 0x0000/0x0001: XCDR1 big/little endian; 0x0006/0x0007: XCDR2 plain, where 8-byte values align to 4.
                let (big_endian, max_align) = match (header[0], header[1]) {
                    (0, 0) => (true, 8),
                    (0, 1) => (false, 8),
                    (0, 6) => (true, 4),
                    (0, 7) => (false, 4),
                    (a, b) => {
                        return Err(format!(
                            "CDR encapsulation {a:02x} {b:02x} is not plain CDR (expected 00 01)"
                        ))
                    }
                };
                Ok(Self {
                    bytes,
                    at: 4,
                    origin: 4,
                    max_align,
                    big_endian,
                })
            }
        }
    }

    fn take<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let align = N.min(self.max_align);
        let offset = (self.at - self.origin) % align;
        if offset != 0 {
            self.at += align - offset;
        }
        let bytes: [u8; N] = self
            .bytes
            .get(self.at..self.at + N)
            .and_then(|b| b.try_into().ok())
            .ok_or_else(|| {
                format!(
                    "cut short: {} bytes, a field needs bytes {}..{}",
                    self.bytes.len(),
                    self.at,
                    self.at + N
                )
            })?;
        self.at += N;
        Ok(if self.big_endian {
            let mut b = bytes;
            b.reverse();
            b
        } else {
            bytes
        })
    }

    fn u32(&mut self) -> Result<u32, String> {
        self.take::<4>().map(u32::from_le_bytes)
    }

    fn f64(&mut self) -> Result<f64, String> {
        self.take::<8>().map(f64::from_le_bytes)
    }

    fn skip_string(&mut self) -> Result<(), String> {
        let len = self.u32()? as usize;
        if len > self.bytes.len() - self.at.min(self.bytes.len()) {
            return Err(format!(
                "a string declares {len} bytes, more than the message holds"
            ));
        }
        self.at += len;
        Ok(())
    }

    /// `std_msgs/Header`'s stamp (ROS 1 also has a leading seq; ROS 2 has none), with the frame_id skipped.
    fn header(&mut self, encoding: Encoding) -> Result<Stamp, String> {
        if encoding == Encoding::Ros1 {
            self.u32()?;
        }
        let sec = self.u32()?;
        let nsec = self.u32()?;
        if nsec >= 1_000_000_000 {
            return Err(format!("header.stamp has {nsec} nanoseconds (at most 999999999)"));
        }
        // ROS 1 stamps are unsigned seconds, ROS 2's signed: both fit i64 nanoseconds until 2262.
        let sec = match encoding {
            Encoding::Ros1 => sec as i64,
            Encoding::Cdr => sec as i32 as i64,
        };
        self.skip_string()?;
        Ok(sec * 1_000_000_000 + nsec as i64)
    }
}

/// `sensor_msgs/Imu`: Header, orientation (4), its covariance (9), angular_velocity (3), covariance (9),
/// linear_acceleration (3), covariance (9), all float64.
pub(super) fn imu(bytes: &[u8], encoding: Encoding) -> Result<Imu, String> {
    let mut c = Cursor::new(bytes, encoding)?;
    let stamp = c.header(encoding)?;
    let mut all = [0.0; 37];
    for v in &mut all {
        *v = c.f64()?;
    }
    Ok(Imu {
        stamp,
        values: [all[13], all[14], all[15], all[25], all[26], all[27]],
    })
}

/// `sensor_msgs/Temperature`: Header, temperature (°C), variance.
pub(super) fn temperature(bytes: &[u8], encoding: Encoding) -> Result<(Stamp, f64), String> {
    let mut c = Cursor::new(bytes, encoding)?;
    let stamp = c.header(encoding)?;
    Ok((stamp, c.f64()?))
}

/// What a message type is to the reader, by its ROS 1 (`pkg/Type`) or ROS 2 (`pkg/msg/Type`) name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Role {
    Imu,
    Temperature,
    Other,
}

impl Role {
    pub fn of(type_name: &str) -> Self {
        match type_name {
            "sensor_msgs/Imu" | "sensor_msgs/msg/Imu" => Self::Imu,
            "sensor_msgs/Temperature" | "sensor_msgs/msg/Temperature" => Self::Temperature,
            _ => Self::Other,
        }
    }
}
