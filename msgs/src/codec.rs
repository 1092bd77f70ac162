//! CDR encoding and decoding of whole ROS 2 payloads (encapsulation header plus body).
//!
//! The CDR body is written and read by the `cdr-encoding` crate (the codec ros2-client uses)
//! through serde; this module adds the 4-byte encapsulation header, both byte orders on
//! decode, the trailing-padding rule and, through [`Guarded`], the checks that make
//! decoding safe on untrusted payloads.

use byteorder::{BigEndian, ByteOrder, LittleEndian};
use cdr_encoding::CdrDeserializer;

use crate::cdr_guard::Guarded;
use crate::error::MsgsError;
use crate::std_msgs::Float64;
use crate::RosMessage;

/// Encapsulation identifier of CDR big endian (`CDR_BE`).
pub const CDR_BE: [u8; 2] = [0x00, 0x00];
/// Encapsulation identifier of CDR little endian (`CDR_LE`), the one [`encode`] writes.
pub const CDR_LE: [u8; 2] = [0x00, 0x01];
/// Trailing bytes tolerated after a message: RTPS pads serialized payloads to a multiple of 4.
pub const MAX_TRAILING_PADDING: usize = 3;
/// Length of the encapsulation header: identifier (2 bytes) and options (2 bytes, zero).
const HEADER_LEN: usize = 4;

/// Encodes `msg` as a ROS 2 payload: `00 01 00 00` (CDR little endian), then the CDR body
/// with alignment counted from the end of that header and all padding bytes zero.
///
/// The output is deterministic: equal messages give identical bytes.
/// Encoding cannot fail for the message types of this crate. A foreign [`RosMessage`]
/// whose `Serialize` impl reports an error yields an empty `Vec` (which every decoder
/// rejects); use [`try_encode`] to see the error.
pub fn encode<T: RosMessage>(msg: &T) -> Vec<u8> {
    try_encode(msg).unwrap_or_default()
}

/// Like [`encode`], but returns the error of a failing `Serialize` implementation.
///
/// # Errors
/// [`MsgsError::Custom`] from the message's `Serialize` impl, or
/// [`MsgsError::LengthOverflow`] for a body longer than `u32::MAX` bytes (the only way a
/// string or sequence can outgrow its u32 length prefix, which `cdr-encoding` would
/// truncate).
pub fn try_encode<T: RosMessage>(msg: &T) -> Result<Vec<u8>, MsgsError> {
    let mut out = Vec::with_capacity(HEADER_LEN + std::mem::size_of::<T>() * 2);
    out.extend_from_slice(&[CDR_LE[0], CDR_LE[1], 0, 0]);
    // The serializer counts alignment from its own first byte, i.e. after the header.
    cdr_encoding::to_writer::<T, LittleEndian, _>(&mut out, msg)?;
    let body = out.len() - HEADER_LEN;
    if u32::try_from(body).is_err() {
        return Err(MsgsError::LengthOverflow { len: body });
    }
    Ok(out)
}

/// Decodes a ROS 2 payload (encapsulation header plus CDR body) of either byte order.
///
/// Safe on untrusted input: never panics, and allocates at most in proportion to
/// `payload.len()`. At most [`MAX_TRAILING_PADDING`] bytes may follow the message.
///
/// # Errors
/// [`MsgsError::MissingHeader`], [`MsgsError::UnsupportedEncapsulation`] for anything but
/// CDR_BE / CDR_LE, [`MsgsError::TrailingBytes`], or the error of the first bad value
/// (e.g. [`MsgsError::Truncated`], [`MsgsError::LengthTooLarge`]).
pub fn decode<T: RosMessage>(payload: &[u8]) -> Result<T, MsgsError> {
    let (id, body) = match payload {
        [a, b, _, _, body @ ..] => ([*a, *b], body),
        _ => return Err(MsgsError::MissingHeader { len: payload.len() }),
    };
    debug_assert_eq!(payload.len() - body.len(), HEADER_LEN);
    match id {
        CDR_BE => decode_body::<T, BigEndian>(body),
        CDR_LE => decode_body::<T, LittleEndian>(body),
        _ => Err(MsgsError::UnsupportedEncapsulation { id }),
    }
}

/// Decodes a CDR body in byte order `BO`, alignment counted from its first byte.
fn decode_body<T: RosMessage, BO: ByteOrder>(body: &[u8]) -> Result<T, MsgsError> {
    let mut de = CdrDeserializer::<BO>::new(body);
    let msg = T::deserialize(Guarded::new(&mut de, body))?;
    match body.len().saturating_sub(de.bytes_consumed()) {
        n if n <= MAX_TRAILING_PADDING => Ok(msg),
        count => Err(MsgsError::TrailingBytes { count }),
    }
}

/// Decodes the node's speed command payload, a `std_msgs/msg/Float64` (rpm), and returns
/// its value as sent. No range check: NaN, infinities and absurd values come back as they
/// are, for the node to validate and report.
///
/// # Errors
/// As [`decode`].
pub fn decode_speed_command(payload: &[u8]) -> Result<f64, MsgsError> {
    decode::<Float64>(payload).map(|m| m.data)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::builtin_interfaces::Time;
    use crate::sensor_msgs::FluidPressure;
    use crate::std_msgs::Header;

    fn header() -> Header {
        Header {
            stamp: Time { sec: 1, nanosec: 2 },
            frame_id: "ab".into(),
        }
    }

    #[test]
    fn header_has_the_ros2_byte_layout() {
        let bytes = encode(&header());
        #[rustfmt::skip]
        let expected = [
            0x00, 0x01, 0x00, 0x00, // CDR_LE
            1, 0, 0, 0,             // sec
            2, 0, 0, 0,             // nanosec
            3, 0, 0, 0,             // frame_id length, NUL included
            b'a', b'b', 0,          // "ab\0", no trailing padding
        ];
        assert_eq!(bytes, expected);
    }

    #[test]
    fn fluid_pressure_aligns_doubles_to_8_after_the_header() {
        let msg = FluidPressure {
            header: header(),
            fluid_pressure: 1.5,
            variance: -2.0,
        };
        let bytes = encode(&msg);
        let mut expected = vec![0x00, 0x01, 0x00, 0x00, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0];
        expected.extend_from_slice(b"ab\0");
        // Body offset 15 -> pad to 16 for the f64.
        expected.push(0);
        expected.extend_from_slice(&1.5f64.to_le_bytes());
        expected.extend_from_slice(&(-2.0f64).to_le_bytes());
        assert_eq!(bytes, expected);
        assert_eq!(decode::<FluidPressure>(&bytes), Ok(msg));
    }

    #[test]
    fn big_endian_payloads_decode() {
        let mut be = vec![0x00, 0x00, 0x00, 0x00, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3];
        be.extend_from_slice(b"ab\0\0");
        be.extend_from_slice(&1.5f64.to_be_bytes());
        be.extend_from_slice(&(-2.0f64).to_be_bytes());
        let msg = decode::<FluidPressure>(&be);
        assert_eq!(
            msg,
            Ok(FluidPressure {
                header: header(),
                fluid_pressure: 1.5,
                variance: -2.0
            })
        );
        let mut cmd = vec![0x00, 0x00, 0x00, 0x00];
        cmd.extend_from_slice(&1450.0f64.to_be_bytes());
        assert_eq!(decode_speed_command(&cmd), Ok(1450.0));
    }

    #[test]
    fn speed_command_passes_nan_and_infinity_through() {
        let nan = encode(&Float64 { data: f64::NAN });
        assert!(decode_speed_command(&nan).is_ok_and(f64::is_nan));
        let inf = encode(&Float64 {
            data: f64::NEG_INFINITY,
        });
        assert_eq!(decode_speed_command(&inf), Ok(f64::NEG_INFINITY));
    }

    #[test]
    fn bad_headers_and_lengths_are_typed_errors() {
        assert_eq!(
            decode_speed_command(&[0, 1]),
            Err(MsgsError::MissingHeader { len: 2 })
        );
        assert_eq!(
            decode_speed_command(&[0, 7, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]),
            Err(MsgsError::UnsupportedEncapsulation { id: [0, 7] })
        );
        assert!(matches!(
            decode_speed_command(&[0, 1, 0, 0, 1, 2, 3]),
            Err(MsgsError::Truncated { .. })
        ));
        let mut long = encode(&Float64 { data: 1.0 });
        long.extend_from_slice(&[0; 4]);
        assert_eq!(
            decode_speed_command(&long),
            Err(MsgsError::TrailingBytes { count: 4 })
        );
        let mut padded = encode(&Float64 { data: 1.0 });
        padded.extend_from_slice(&[0; 3]);
        assert_eq!(decode_speed_command(&padded), Ok(1.0));
    }

    #[test]
    fn huge_length_prefixes_are_rejected_without_allocating() {
        // Header with frame_id length u32::MAX.
        let mut p = vec![
            0x00, 0x01, 0x00, 0x00, 1, 0, 0, 0, 2, 0, 0, 0, 0xff, 0xff, 0xff, 0xff, b'a',
        ];
        assert!(matches!(
            decode::<Header>(&p),
            Err(MsgsError::LengthTooLarge {
                what: "string",
                len: u32::MAX,
                ..
            })
        ));
        // DiagnosticArray with a status count of u32::MAX.
        p.truncate(12);
        p.extend_from_slice(&[1, 0, 0, 0, 0, 0, 0, 0]); // frame_id "" + padding
        p.extend_from_slice(&[0xff, 0xff, 0xff, 0xff]);
        assert!(matches!(
            decode::<crate::diagnostic_msgs::DiagnosticArray>(&p),
            Err(MsgsError::LengthTooLarge {
                what: "sequence",
                ..
            })
        ));
    }

    #[test]
    fn strings_must_be_nul_terminated_utf8() {
        let p = [
            0x00, 0x01, 0x00, 0x00, 0, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0, b'a', b'b',
        ];
        assert_eq!(
            decode::<Header>(&p),
            Err(MsgsError::MissingNul { offset: 8 })
        );
        let p = [
            0x00, 0x01, 0x00, 0x00, 0, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0, 0xff, 0,
        ];
        assert_eq!(
            decode::<Header>(&p),
            Err(MsgsError::InvalidUtf8 { offset: 8 })
        );
    }
}
