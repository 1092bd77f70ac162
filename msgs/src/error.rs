//! The crate's error type.

use std::fmt::Display;

/// Every error of `pumpsph-msgs`: CDR decoding of untrusted payloads, and the rare
/// serialisation failure of a foreign [`RosMessage`](crate::RosMessage) implementation.
///
/// Offsets are byte offsets into the CDR body, counted from the end of the 4-byte
/// encapsulation header (the origin of CDR alignment).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MsgsError {
    /// The payload is shorter than the 4-byte encapsulation header.
    #[error("payload of {len} bytes is shorter than the 4-byte CDR encapsulation header")]
    MissingHeader {
        /// Length of the payload in bytes.
        len: usize,
    },
    /// The encapsulation identifier is neither CDR_BE (`00 00`) nor CDR_LE (`00 01`).
    #[error(
        "unsupported encapsulation {id:02x?}: only CDR_BE (00 00) and CDR_LE (00 01) are supported"
    )]
    UnsupportedEncapsulation {
        /// The first two bytes of the payload.
        id: [u8; 2],
    },
    /// The body ends before a value (or the padding in front of it) is complete.
    #[error("truncated payload: {needed} bytes needed at offset {offset}, {available} available")]
    Truncated {
        /// Bytes needed (padding plus value).
        needed: usize,
        /// Where the value (with its padding) starts.
        offset: usize,
        /// Bytes left in the body at `offset`.
        available: usize,
    },
    /// A string or sequence length prefix exceeds what the remaining bytes could hold.
    #[error("{what} length {len} at offset {offset} exceeds the {remaining} bytes left")]
    LengthTooLarge {
        /// `"string"`, `"sequence"` or `"bytes"`.
        what: &'static str,
        /// The length read from the prefix.
        len: u32,
        /// Offset of the length prefix.
        offset: usize,
        /// Bytes left after the prefix.
        remaining: usize,
    },
    /// A string is not NUL-terminated.
    #[error("string at offset {offset} is not NUL-terminated")]
    MissingNul {
        /// Offset of the string's length prefix.
        offset: usize,
    },
    /// A string is not valid UTF-8.
    #[error("string at offset {offset} is not valid UTF-8")]
    InvalidUtf8 {
        /// Offset of the string's length prefix.
        offset: usize,
    },
    /// A `bool` byte other than 0 or 1.
    #[error("invalid bool byte {value} at offset {offset}")]
    InvalidBool {
        /// The byte read.
        value: u8,
        /// Its offset.
        offset: usize,
    },
    /// A `char` that is not a Unicode scalar value.
    #[error("invalid char code {value:#x} at offset {offset}")]
    InvalidChar {
        /// The code read.
        value: u32,
        /// Its offset.
        offset: usize,
    },
    /// More bytes follow the message than the at most 3 bytes of padding CDR allows.
    #[error("{count} unexpected bytes after the end of the message")]
    TrailingBytes {
        /// Number of bytes left over.
        count: usize,
    },
    /// The Rust type asks for something CDR cannot provide (e.g. a self-describing value).
    #[error("unsupported by CDR: {what}")]
    Unsupported {
        /// What was asked for.
        what: &'static str,
    },
    /// A length does not fit the u32 prefix of CDR (serialisation only).
    #[error("length {len} does not fit a CDR u32 length prefix")]
    LengthOverflow {
        /// The length.
        len: usize,
    },
    /// An error reported by a `Serialize`/`Deserialize` implementation.
    #[error("{0}")]
    Custom(String),
}

impl From<cdr_encoding::Error> for MsgsError {
    /// Errors of `cdr-encoding` that the checks in front of it leave: a `Serialize` or
    /// `Deserialize` impl's own message comes back as it was, anything else as its text.
    fn from(e: cdr_encoding::Error) -> Self {
        match e {
            cdr_encoding::Error::Message(m) => MsgsError::Custom(m),
            other => MsgsError::Custom(format!("cdr-encoding: {other}")),
        }
    }
}

impl serde::de::Error for MsgsError {
    fn custom<T: Display>(msg: T) -> Self {
        MsgsError::Custom(msg.to_string())
    }
}

impl serde::ser::Error for MsgsError {
    fn custom<T: Display>(msg: T) -> Self {
        MsgsError::Custom(msg.to_string())
    }
}
