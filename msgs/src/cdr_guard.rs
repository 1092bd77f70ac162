//! Checks in front of `cdr-encoding`'s deserializer, for payloads from the network.
//!
//! `cdr-encoding` does the decoding (alignment, byte order, primitives, strings). This
//! wrapper walks the same serde calls and, before handing each value to it, checks what it
//! is about to read against the bytes that are really there:
//!
//! - every value (and its alignment padding) must fit in the body: [`MsgsError::Truncated`]
//!   with the offset, instead of `cdr-encoding`'s bare end-of-input error;
//! - a string or sequence length prefix may not exceed the bytes left after it
//!   ([`MsgsError::LengthTooLarge`]). `cdr-encoding` itself gives serde no size hint, so
//!   a `Vec` grows only as elements decode and a hostile count ends in an end-of-input
//!   error; the check makes that a typed error at the prefix, and it bounds the size hint
//!   this wrapper does give (every element of a ROS type takes at least one byte: an empty
//!   ROS message carries a one-byte placeholder), so nothing is pre-allocated beyond the
//!   input's size even if a serde visitor trusts the hint;
//! - a string must end in its NUL ([`MsgsError::MissingNul`]; `cdr-encoding` logs a warning
//!   and drops the last character) and be UTF-8 ([`MsgsError::InvalidUtf8`]);
//! - bools must be 0 or 1, chars Unicode scalar values, with their offsets.
//!
//! Structs, tuples and sequences are walked here (their fields are elements of a
//! [`SeqAccess`](de::SeqAccess) that hands out guarded deserializers again), so the checks
//! apply at every depth. CDR enums are not used by ROS messages and are refused.
//!
//! Offsets count from the start of the CDR body (after the encapsulation header), like
//! CDR alignment.

use byteorder::ByteOrder;
use cdr_encoding::CdrDeserializer;
use serde::de::{self, DeserializeSeed, Visitor};
use serde::Deserialize;

use crate::error::MsgsError;

/// A guarded view of a `cdr-encoding` deserializer over `body`.
pub(crate) struct Guarded<'a, 'de, BO> {
    de: &'a mut CdrDeserializer<'de, BO>,
    body: &'de [u8],
}

impl<'a, 'de, BO: ByteOrder> Guarded<'a, 'de, BO> {
    /// Guards `de`, which must have been created over `body` (and not read from yet).
    pub(crate) fn new(de: &'a mut CdrDeserializer<'de, BO>, body: &'de [u8]) -> Self {
        Self { de, body }
    }

    /// A guarded reborrow, for the next element of a struct or sequence.
    fn reborrow(&mut self) -> Guarded<'_, 'de, BO> {
        Guarded {
            de: &mut *self.de,
            body: self.body,
        }
    }

    fn pos(&self) -> usize {
        self.de.bytes_consumed()
    }

    /// Checks that `n` bytes aligned to `align` follow; returns where they start.
    fn need(&self, align: usize, n: usize) -> Result<usize, MsgsError> {
        let pos = self.pos();
        let pad = (align - pos % align) % align;
        let available = self.body.len().saturating_sub(pos);
        let needed = pad + n;
        if needed > available {
            return Err(MsgsError::Truncated {
                needed,
                offset: pos,
                available,
            });
        }
        Ok(pos + pad)
    }

    /// Reads (without consuming) a u32 length prefix and checks that `len` bytes can follow
    /// it. Returns the prefix's offset and the length.
    fn peek_len(&self, what: &'static str) -> Result<(usize, usize), MsgsError> {
        let offset = self.need(4, 4)?;
        let prefix = self
            .body
            .get(offset..offset + 4)
            .ok_or(MsgsError::Truncated {
                needed: 4,
                offset,
                available: 0,
            })?;
        let len = BO::read_u32(prefix);
        let remaining = self.body.len().saturating_sub(offset + 4);
        match usize::try_from(len) {
            Ok(n) if n <= remaining => Ok((offset, n)),
            _ => Err(MsgsError::LengthTooLarge {
                what,
                len,
                offset,
                remaining,
            }),
        }
    }

    /// Consumes a u32 (a length prefix or a discriminant already checked) through
    /// `cdr-encoding`.
    fn take_u32(&mut self) -> Result<u32, MsgsError> {
        self.need(4, 4)?;
        u32::deserialize(&mut *self.de).map_err(MsgsError::from)
    }

    /// Checks a string at the current position: length within the body, NUL-terminated,
    /// UTF-8 (an empty string without its NUL is not what ROS 2 writes, but unambiguous).
    fn check_str(&self) -> Result<(), MsgsError> {
        let (offset, len) = self.peek_len("string")?;
        let start = offset + 4;
        let Some(bytes) = self.body.get(start..start + len) else {
            return Err(MsgsError::Truncated {
                needed: len,
                offset: start,
                available: self.body.len().saturating_sub(start),
            });
        };
        match bytes.split_last() {
            None => Ok(()),
            Some((0, text)) => std::str::from_utf8(text)
                .map(|_| ())
                .map_err(|_| MsgsError::InvalidUtf8 { offset }),
            Some(_) => Err(MsgsError::MissingNul { offset }),
        }
    }
}

/// Delegates a fixed-size primitive to `cdr-encoding` after checking that it is there.
macro_rules! primitive {
    ($method:ident, $n:expr) => {
        fn $method<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, MsgsError> {
            self.need($n, $n)?;
            self.de.$method(visitor).map_err(MsgsError::from)
        }
    };
}

impl<'de, BO: ByteOrder> de::Deserializer<'de> for Guarded<'_, 'de, BO> {
    type Error = MsgsError;

    fn deserialize_any<V: Visitor<'de>>(self, _visitor: V) -> Result<V::Value, MsgsError> {
        Err(MsgsError::Unsupported {
            what: "self-describing (deserialize_any)",
        })
    }

    fn deserialize_bool<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, MsgsError> {
        let offset = self.need(1, 1)?;
        match self.body.get(offset) {
            Some(0 | 1) => self.de.deserialize_bool(visitor).map_err(MsgsError::from),
            Some(&value) => Err(MsgsError::InvalidBool { value, offset }),
            None => Err(MsgsError::Truncated {
                needed: 1,
                offset,
                available: 0,
            }),
        }
    }

    primitive!(deserialize_i8, 1);
    primitive!(deserialize_i16, 2);
    primitive!(deserialize_i32, 4);
    primitive!(deserialize_i64, 8);
    primitive!(deserialize_u8, 1);
    primitive!(deserialize_u16, 2);
    primitive!(deserialize_u32, 4);
    primitive!(deserialize_u64, 8);
    primitive!(deserialize_f32, 4);
    primitive!(deserialize_f64, 8);

    fn deserialize_char<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, MsgsError> {
        let offset = self.need(4, 4)?;
        let value =
            self.body
                .get(offset..offset + 4)
                .map(BO::read_u32)
                .ok_or(MsgsError::Truncated {
                    needed: 4,
                    offset,
                    available: 0,
                })?;
        if char::from_u32(value).is_none() {
            return Err(MsgsError::InvalidChar { value, offset });
        }
        self.de.deserialize_char(visitor).map_err(MsgsError::from)
    }

    fn deserialize_str<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, MsgsError> {
        self.check_str()?;
        self.de.deserialize_str(visitor).map_err(MsgsError::from)
    }

    fn deserialize_string<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, MsgsError> {
        self.check_str()?;
        self.de.deserialize_string(visitor).map_err(MsgsError::from)
    }

    fn deserialize_bytes<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, MsgsError> {
        self.peek_len("bytes")?;
        self.de.deserialize_bytes(visitor).map_err(MsgsError::from)
    }

    fn deserialize_byte_buf<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, MsgsError> {
        self.peek_len("bytes")?;
        self.de
            .deserialize_byte_buf(visitor)
            .map_err(MsgsError::from)
    }

    fn deserialize_option<V: Visitor<'de>>(mut self, visitor: V) -> Result<V::Value, MsgsError> {
        match self.take_u32()? {
            0 => visitor.visit_none(),
            1 => visitor.visit_some(self),
            n => Err(MsgsError::Custom(format!(
                "optional value with discriminant {n}"
            ))),
        }
    }

    fn deserialize_unit<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, MsgsError> {
        visitor.visit_unit()
    }

    fn deserialize_unit_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, MsgsError> {
        visitor.visit_unit()
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, MsgsError> {
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_seq<V: Visitor<'de>>(mut self, visitor: V) -> Result<V::Value, MsgsError> {
        let (_, len) = self.peek_len("sequence")?;
        self.take_u32()?;
        visitor.visit_seq(Elements {
            guard: self,
            left: len,
        })
    }

    fn deserialize_tuple<V: Visitor<'de>>(
        self,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, MsgsError> {
        visitor.visit_seq(Elements {
            guard: self,
            left: len,
        })
    }

    fn deserialize_tuple_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, MsgsError> {
        self.deserialize_tuple(len, visitor)
    }

    fn deserialize_map<V: Visitor<'de>>(mut self, visitor: V) -> Result<V::Value, MsgsError> {
        let (_, len) = self.peek_len("sequence")?;
        self.take_u32()?;
        visitor.visit_map(Elements {
            guard: self,
            left: len,
        })
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, MsgsError> {
        self.deserialize_tuple(fields.len(), visitor)
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        _visitor: V,
    ) -> Result<V::Value, MsgsError> {
        Err(MsgsError::Unsupported {
            what: "enums (ROS 2 messages have none)",
        })
    }

    fn deserialize_identifier<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, MsgsError> {
        self.deserialize_u32(visitor)
    }

    fn deserialize_ignored_any<V: Visitor<'de>>(self, _visitor: V) -> Result<V::Value, MsgsError> {
        Err(MsgsError::Unsupported {
            what: "skipping a value (deserialize_ignored_any)",
        })
    }

    fn is_human_readable(&self) -> bool {
        false
    }
}

/// A known number of consecutive values: struct fields, tuple or sequence elements, map
/// entries. Each is read through a guarded deserializer.
struct Elements<'a, 'de, BO> {
    guard: Guarded<'a, 'de, BO>,
    left: usize,
}

impl<'de, BO: ByteOrder> de::SeqAccess<'de> for Elements<'_, 'de, BO> {
    type Error = MsgsError;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, MsgsError> {
        if self.left == 0 {
            return Ok(None);
        }
        self.left -= 1;
        seed.deserialize(self.guard.reborrow()).map(Some)
    }

    fn size_hint(&self) -> Option<usize> {
        // Sequence counts were checked against the bytes left, so this hint is bounded by
        // the input's size.
        Some(self.left)
    }
}

impl<'de, BO: ByteOrder> de::MapAccess<'de> for Elements<'_, 'de, BO> {
    type Error = MsgsError;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, MsgsError> {
        if self.left == 0 {
            return Ok(None);
        }
        self.left -= 1;
        seed.deserialize(self.guard.reborrow()).map(Some)
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, MsgsError> {
        seed.deserialize(self.guard.reborrow())
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.left)
    }
}
