//! A serde `Deserializer` reading OMG CDR (XCDR1) bodies of either byte order.
//!
//! The mirror of [`cdr_ser`](crate::cdr_ser); see there for the mapping. Hostile input is
//! expected: every read is bounds-checked, and every length prefix is checked against the
//! bytes that remain before anything is allocated, so memory use is bounded by the input
//! size and nothing panics.

use serde::de::{self, DeserializeSeed, IntoDeserializer, Visitor};

use crate::error::MsgsError;

/// Reads values from a CDR body (the payload after the encapsulation header).
pub(crate) struct CdrDeserializer<'de> {
    body: &'de [u8],
    pos: usize,
    big_endian: bool,
}

impl<'de> CdrDeserializer<'de> {
    /// A deserializer over `body`, alignment counted from its first byte.
    pub(crate) fn new(body: &'de [u8], big_endian: bool) -> Self {
        Self {
            body,
            pos: 0,
            big_endian,
        }
    }

    /// Bytes not consumed yet.
    pub(crate) fn remaining(&self) -> usize {
        self.body.len().saturating_sub(self.pos)
    }

    /// Takes `n` bytes after padding to `align`.
    fn take(&mut self, align: usize, n: usize) -> Result<&'de [u8], MsgsError> {
        let pad = (align - self.pos % align) % align;
        let available = self.remaining();
        let needed = pad + n;
        if needed > available {
            return Err(MsgsError::Truncated {
                needed,
                offset: self.pos,
                available,
            });
        }
        let start = self.pos + pad;
        let bytes = self
            .body
            .get(start..start + n)
            .ok_or(MsgsError::Truncated {
                needed,
                offset: self.pos,
                available,
            })?;
        self.pos = start + n;
        Ok(bytes)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], MsgsError> {
        let offset = self.pos;
        let bytes = self.take(N, N)?;
        <[u8; N]>::try_from(bytes).map_err(|_| MsgsError::Truncated {
            needed: N,
            offset,
            available: 0,
        })
    }

    fn read_u32(&mut self) -> Result<u32, MsgsError> {
        let b = self.array::<4>()?;
        Ok(if self.big_endian {
            u32::from_be_bytes(b)
        } else {
            u32::from_le_bytes(b)
        })
    }

    /// Reads a u32 length prefix and checks that `len * min_size` bytes can still follow.
    /// Returns the prefix's offset too.
    fn read_len(&mut self, what: &'static str) -> Result<(usize, usize), MsgsError> {
        // Offset of the prefix itself, after its alignment padding.
        let offset = self.pos + (4 - self.pos % 4) % 4;
        let len = self.read_u32()?;
        let remaining = self.remaining();
        let n = usize::try_from(len).map_err(|_| MsgsError::LengthTooLarge {
            what,
            len,
            offset,
            remaining,
        })?;
        if n > remaining {
            return Err(MsgsError::LengthTooLarge {
                what,
                len,
                offset,
                remaining,
            });
        }
        Ok((n, offset))
    }

    fn read_str(&mut self) -> Result<&'de str, MsgsError> {
        let (len, offset) = self.read_len("string")?;
        if len == 0 {
            // Not what ROS 2 writes (it always writes the NUL), but unambiguous.
            return Ok("");
        }
        let bytes = self.take(1, len)?;
        let (last, text) = bytes.split_last().ok_or(MsgsError::MissingNul { offset })?;
        if *last != 0 {
            return Err(MsgsError::MissingNul { offset });
        }
        std::str::from_utf8(text).map_err(|_| MsgsError::InvalidUtf8 { offset })
    }
}

macro_rules! primitive {
    ($method:ident, $visit:ident, $ty:ty, $n:expr) => {
        fn $method<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, MsgsError> {
            let b = self.array::<$n>()?;
            let v = if self.big_endian {
                <$ty>::from_be_bytes(b)
            } else {
                <$ty>::from_le_bytes(b)
            };
            visitor.$visit(v)
        }
    };
}

impl<'de> de::Deserializer<'de> for &mut CdrDeserializer<'de> {
    type Error = MsgsError;

    fn deserialize_any<V: Visitor<'de>>(self, _visitor: V) -> Result<V::Value, MsgsError> {
        Err(MsgsError::Unsupported {
            what: "self-describing (deserialize_any)",
        })
    }

    fn deserialize_bool<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, MsgsError> {
        let offset = self.pos;
        match self.array::<1>()? {
            [0] => visitor.visit_bool(false),
            [1] => visitor.visit_bool(true),
            [value] => Err(MsgsError::InvalidBool { value, offset }),
        }
    }

    primitive!(deserialize_i8, visit_i8, i8, 1);
    primitive!(deserialize_i16, visit_i16, i16, 2);
    primitive!(deserialize_i32, visit_i32, i32, 4);
    primitive!(deserialize_i64, visit_i64, i64, 8);
    primitive!(deserialize_u8, visit_u8, u8, 1);
    primitive!(deserialize_u16, visit_u16, u16, 2);
    primitive!(deserialize_u32, visit_u32, u32, 4);
    primitive!(deserialize_u64, visit_u64, u64, 8);
    primitive!(deserialize_f32, visit_f32, f32, 4);
    primitive!(deserialize_f64, visit_f64, f64, 8);

    fn deserialize_char<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, MsgsError> {
        let offset = self.pos;
        let value = self.read_u32()?;
        let c = char::from_u32(value).ok_or(MsgsError::InvalidChar { value, offset })?;
        visitor.visit_char(c)
    }

    fn deserialize_str<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, MsgsError> {
        visitor.visit_borrowed_str(self.read_str()?)
    }

    fn deserialize_string<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, MsgsError> {
        self.deserialize_str(visitor)
    }

    fn deserialize_bytes<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, MsgsError> {
        let (len, _) = self.read_len("bytes")?;
        visitor.visit_borrowed_bytes(self.take(1, len)?)
    }

    fn deserialize_byte_buf<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, MsgsError> {
        self.deserialize_bytes(visitor)
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, MsgsError> {
        match self.read_u32()? {
            0 => visitor.visit_none(),
            1 => visitor.visit_some(self),
            n => Err(MsgsError::Custom(format!(
                "optional value with element count {n}"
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

    fn deserialize_seq<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, MsgsError> {
        // Every element of a ROS type takes at least one byte, so a count above the bytes
        // left is garbage; this also bounds what serde may pre-allocate.
        let (len, _) = self.read_len("sequence")?;
        visitor.visit_seq(Elements {
            de: self,
            left: len,
        })
    }

    fn deserialize_tuple<V: Visitor<'de>>(
        self,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, MsgsError> {
        visitor.visit_seq(Elements {
            de: self,
            left: len,
        })
    }

    fn deserialize_tuple_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, MsgsError> {
        visitor.visit_seq(Elements {
            de: self,
            left: len,
        })
    }

    fn deserialize_map<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, MsgsError> {
        let (len, _) = self.read_len("sequence")?;
        visitor.visit_map(Elements {
            de: self,
            left: len,
        })
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, MsgsError> {
        visitor.visit_seq(Elements {
            de: self,
            left: fields.len(),
        })
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, MsgsError> {
        visitor.visit_enum(self)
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

/// A known number of consecutive values: struct fields, tuple or sequence elements, map entries.
struct Elements<'a, 'de> {
    de: &'a mut CdrDeserializer<'de>,
    left: usize,
}

impl<'de> de::SeqAccess<'de> for Elements<'_, 'de> {
    type Error = MsgsError;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, MsgsError> {
        if self.left == 0 {
            return Ok(None);
        }
        self.left -= 1;
        seed.deserialize(&mut *self.de).map(Some)
    }

    fn size_hint(&self) -> Option<usize> {
        // Cap the hint so no visitor pre-allocates much on the strength of a length prefix.
        Some(self.left.min(4096))
    }
}

impl<'de> de::MapAccess<'de> for Elements<'_, 'de> {
    type Error = MsgsError;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, MsgsError> {
        if self.left == 0 {
            return Ok(None);
        }
        self.left -= 1;
        seed.deserialize(&mut *self.de).map(Some)
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, MsgsError> {
        seed.deserialize(&mut *self.de)
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.left.min(4096))
    }
}

impl<'de> de::EnumAccess<'de> for &mut CdrDeserializer<'de> {
    type Error = MsgsError;
    type Variant = Self;

    fn variant_seed<V: DeserializeSeed<'de>>(self, seed: V) -> Result<(V::Value, Self), MsgsError> {
        let index = self.read_u32()?;
        let value = seed.deserialize(IntoDeserializer::<MsgsError>::into_deserializer(index))?;
        Ok((value, self))
    }
}

impl<'de> de::VariantAccess<'de> for &mut CdrDeserializer<'de> {
    type Error = MsgsError;

    fn unit_variant(self) -> Result<(), MsgsError> {
        Ok(())
    }

    fn newtype_variant_seed<T: DeserializeSeed<'de>>(self, seed: T) -> Result<T::Value, MsgsError> {
        seed.deserialize(self)
    }

    fn tuple_variant<V: Visitor<'de>>(self, len: usize, visitor: V) -> Result<V::Value, MsgsError> {
        visitor.visit_seq(Elements {
            de: self,
            left: len,
        })
    }

    fn struct_variant<V: Visitor<'de>>(
        self,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, MsgsError> {
        visitor.visit_seq(Elements {
            de: self,
            left: fields.len(),
        })
    }
}
