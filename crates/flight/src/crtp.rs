//! CRTP, the Crazyflie's packet protocol: one header byte (port, channel) and up to 30
//! bytes of payload. Over UDP (cflib's `udp://`, CrazySim, the firmware's SITL builds) one
//! datagram carries exactly one packet, header first.
//!
//! Header layout: bits 7-4 port, bits 3-2 link bits (sent as `0b11` for compatibility with
//! old firmware that checked them), bits 1-0 channel. `0xFF` alone is the null packet
//! (port 15, channel 3) used by link keep-alives and by cflib's UDP scan.

/// Largest payload of one packet (bytes).
pub const MAX_PAYLOAD: usize = 30;

/// Console text from the vehicle.
pub const PORT_CONSOLE: u8 = 0;
/// Parameters: TOC (channel 0), read (1), write (2), misc (3).
pub const PORT_PARAM: u8 = 2;
/// The legacy roll / pitch / yaw-rate / thrust commander.
pub const PORT_COMMANDER: u8 = 3;
/// Memories.
pub const PORT_MEMORY: u8 = 4;
/// Logging: TOC (channel 0), control (1), data (2).
pub const PORT_LOG: u8 = 5;
/// Generic setpoints (channel 0) and meta commands (channel 1).
pub const PORT_SETPOINT_GENERIC: u8 = 7;
/// Platform services: platform commands (channel 0), version queries (channel 1).
pub const PORT_PLATFORM: u8 = 13;
/// Link layer: echo (channel 0), source (1), sink (2), null (3 on port 15).
pub const PORT_LINK: u8 = 15;

/// Log and parameter TOC command: one item, version 2 (16-bit ids).
pub const TOC_GET_ITEM_V2: u8 = 2;
/// Log and parameter TOC command: count and CRC, version 2.
pub const TOC_GET_INFO_V2: u8 = 3;

/// Generic setpoint type: stop the motors.
pub const SETPOINT_STOP: u8 = 0;
/// Generic setpoint type: legacy hover, whose yaw rate is clockwise-positive.
pub const SETPOINT_HOVER_LEGACY: u8 = 5;
/// Generic setpoint type: hover (body vx, vy in m/s, yaw rate deg/s CCW-positive, z in m).
pub const SETPOINT_HOVER: u8 = 10;

/// The value the Multi-ranger deck logs when a beam has no return (mm).
pub const RANGE_NO_RETURN_MM: u16 = 32767;

/// One CRTP packet.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Packet {
    /// Port (0-15).
    pub port: u8,
    /// Channel (0-3).
    pub channel: u8,
    /// Payload (at most [`MAX_PAYLOAD`] bytes).
    pub data: Vec<u8>,
}

/// Why bytes are not a packet.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CrtpError {
    /// Zero bytes.
    #[error("empty datagram: a CRTP packet has at least its header byte")]
    Empty,
    /// More than header + 30 bytes.
    #[error("CRTP packet of {0} bytes; at most 31 (header + 30) are allowed")]
    TooLong(usize),
}

impl Packet {
    /// A packet; the port and channel are masked to their bit widths.
    pub fn new(port: u8, channel: u8, data: Vec<u8>) -> Self {
        Self { port: port & 0x0f, channel: channel & 0x03, data }
    }

    /// The header byte.
    pub fn header(&self) -> u8 {
        ((self.port & 0x0f) << 4) | 0x0c | (self.channel & 0x03)
    }

    /// Whether this is the link layer's null packet (port 15, channel 3).
    pub fn is_null(&self) -> bool {
        self.port == PORT_LINK && self.channel == 3
    }

    /// Header + payload, as sent in one datagram.
    pub fn encode(&self) -> Result<Vec<u8>, CrtpError> {
        if self.data.len() > MAX_PAYLOAD {
            return Err(CrtpError::TooLong(self.data.len() + 1));
        }
        let mut out = Vec::with_capacity(1 + self.data.len());
        out.push(self.header());
        out.extend_from_slice(&self.data);
        Ok(out)
    }

    /// Parses one datagram.
    pub fn decode(bytes: &[u8]) -> Result<Self, CrtpError> {
        let (&h, rest) = bytes.split_first().ok_or(CrtpError::Empty)?;
        if rest.len() > MAX_PAYLOAD {
            return Err(CrtpError::TooLong(bytes.len()));
        }
        Ok(Self { port: h >> 4, channel: h & 0x03, data: rest.to_vec() })
    }
}

/// The firmware's log variable types (`log.h`), as they appear in the log TOC and in
/// block-creation requests (low nibble: the type sent; high nibble: the type stored).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogType {
    /// uint8
    U8 = 1,
    /// uint16
    U16 = 2,
    /// uint32
    U32 = 3,
    /// int8
    I8 = 4,
    /// int16
    I16 = 5,
    /// int32
    I32 = 6,
    /// float32
    F32 = 7,
    /// float16
    F16 = 8,
}

impl LogType {
    /// From the low nibble of a type byte.
    pub fn from_nibble(b: u8) -> Option<Self> {
        Some(match b & 0x0f {
            1 => Self::U8,
            2 => Self::U16,
            3 => Self::U32,
            4 => Self::I8,
            5 => Self::I16,
            6 => Self::I32,
            7 => Self::F32,
            8 => Self::F16,
            _ => return None,
        })
    }

    /// Encoded size (bytes).
    pub fn size(self) -> usize {
        match self {
            Self::U8 | Self::I8 => 1,
            Self::U16 | Self::I16 | Self::F16 => 2,
            Self::U32 | Self::I32 | Self::F32 => 4,
        }
    }

    /// Appends `v` converted to this type (integers saturate, as C casts of in-range
    /// values do; float16 is written as the nearest half).
    pub fn push(self, v: f64, out: &mut Vec<u8>) {
        match self {
            Self::U8 => out.push(v.clamp(0.0, u8::MAX as f64) as u8),
            Self::U16 => out.extend_from_slice(&(v.clamp(0.0, u16::MAX as f64) as u16).to_le_bytes()),
            Self::U32 => out.extend_from_slice(&(v.clamp(0.0, u32::MAX as f64) as u32).to_le_bytes()),
            Self::I8 => out.extend_from_slice(&(v as i8).to_le_bytes()),
            Self::I16 => out.extend_from_slice(&(v as i16).to_le_bytes()),
            Self::I32 => out.extend_from_slice(&(v as i32).to_le_bytes()),
            Self::F32 => out.extend_from_slice(&(v as f32).to_le_bytes()),
            Self::F16 => out.extend_from_slice(&f32_to_f16_bits(v as f32).to_le_bytes()),
        }
    }
}

/// IEEE half-precision bits of `x` (round toward zero; enough for telemetry).
fn f32_to_f16_bits(x: f32) -> u16 {
    let b = x.to_bits();
    let sign = ((b >> 16) & 0x8000) as u16;
    let exp = ((b >> 23) & 0xff) as i32 - 127 + 15;
    let mant = b & 0x7f_ffff;
    if x.is_nan() {
        return sign | 0x7e00;
    }
    if exp >= 31 {
        return sign | 0x7c00;
    }
    if exp <= 0 {
        return sign;
    }
    sign | ((exp as u16) << 10) | ((mant >> 13) as u16)
}

/// The firmware's parameter types (`param.h`): bits 0-1 size, bit 2 float, bit 3
/// unsigned; bit 6 read-only.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamType {
    /// uint8
    U8,
    /// float32
    F32,
}

impl ParamType {
    /// The TOC type byte.
    pub fn toc_byte(self, read_only: bool) -> u8 {
        let t = match self {
            Self::U8 => 0x08,
            Self::F32 => 0x06,
        };
        t | if read_only { 0x40 } else { 0 }
    }

    /// Encoded size (bytes).
    pub fn size(self) -> usize {
        match self {
            Self::U8 => 1,
            Self::F32 => 4,
        }
    }

    /// Little-endian bytes of `v`.
    pub fn encode(self, v: f64) -> Vec<u8> {
        match self {
            Self::U8 => vec![v.clamp(0.0, 255.0) as u8],
            Self::F32 => (v as f32).to_le_bytes().to_vec(),
        }
    }

    /// Value of little-endian bytes (`None` if the length is wrong).
    pub fn decode(self, b: &[u8]) -> Option<f64> {
        match self {
            Self::U8 => (b.len() == 1).then(|| b[0] as f64),
            Self::F32 => b.try_into().ok().map(|a: [u8; 4]| f32::from_le_bytes(a) as f64),
        }
    }
}

/// CRC-32 (IEEE), used as a TOC's fingerprint so clients can cache it.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 { (c >> 1) ^ 0xedb8_8320 } else { c >> 1 };
        }
    }
    !c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_round_trips_and_matches_the_firmware_layout() {
        let p = Packet::new(PORT_LOG, 2, vec![1, 2, 3]);
        assert_eq!(p.header(), 0x5e);
        let bytes = p.encode().unwrap();
        assert_eq!(bytes, vec![0x5e, 1, 2, 3]);
        assert_eq!(Packet::decode(&bytes).unwrap(), p);
        let null = Packet::decode(&[0xff]).unwrap();
        assert!(null.is_null());
        assert!(null.data.is_empty());
    }

    #[test]
    fn bad_datagrams_are_refused() {
        assert_eq!(Packet::decode(&[]), Err(CrtpError::Empty));
        assert_eq!(Packet::decode(&[0u8; 32]), Err(CrtpError::TooLong(32)));
        assert!(Packet::new(0, 0, vec![0; 31]).encode().is_err());
    }

    #[test]
    fn crc32_matches_the_standard_check_value() {
        assert_eq!(crc32(b"123456789"), 0xcbf4_3926);
    }

    #[test]
    fn log_types_encode_little_endian_and_saturate() {
        let mut out = Vec::new();
        LogType::U16.push(1234.0, &mut out);
        LogType::U16.push(1e9, &mut out);
        LogType::F32.push(1.5, &mut out);
        assert_eq!(out, [0xd2, 0x04, 0xff, 0xff, 0, 0, 0xc0, 0x3f]);
        let mut h = Vec::new();
        LogType::F16.push(1.0, &mut h);
        assert_eq!(h, [0x00, 0x3c]);
    }
}
