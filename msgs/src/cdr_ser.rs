//! A serde `Serializer` writing OMG CDR (XCDR1, plain CDR as ROS 2 uses it), little endian.
//!
//! Mapping of the serde data model (the ROS 2 IDL mapping where one exists):
//! primitives at their natural alignment (8-byte values aligned to 8), `bool` as one byte,
//! strings as a u32 length including the NUL then the bytes and a NUL, sequences / `Vec` /
//! byte buffers / maps as a u32 count then the elements, tuples and fixed-size arrays with
//! no prefix, structs as their fields in order, `Option` as a sequence of 0 or 1 element,
//! enums as a u32 variant index then the variant's content, unit as nothing.

use serde::ser::{self, Serialize};

use crate::error::MsgsError;

/// Bytes of the encapsulation header in front of the CDR body.
pub(crate) const HEADER_LEN: usize = 4;

/// Writes CDR into a buffer that already holds the 4-byte encapsulation header.
pub(crate) struct CdrSerializer {
    buf: Vec<u8>,
}

impl CdrSerializer {
    /// A serializer whose buffer starts with the CDR_LE encapsulation header.
    pub(crate) fn new() -> Self {
        let mut buf = Vec::with_capacity(64);
        buf.extend_from_slice(&[0x00, 0x01, 0x00, 0x00]);
        Self { buf }
    }

    /// The encoded payload (header and body).
    pub(crate) fn into_bytes(self) -> Vec<u8> {
        self.buf
    }

    fn align(&mut self, n: usize) {
        let pos = self.buf.len() - HEADER_LEN;
        let pad = (n - pos % n) % n;
        self.buf.resize(self.buf.len() + pad, 0);
    }

    fn put<const N: usize>(&mut self, bytes: [u8; N]) {
        self.align(N);
        self.buf.extend_from_slice(&bytes);
    }

    fn put_len(&mut self, len: usize) -> Result<(), MsgsError> {
        let len = u32::try_from(len).map_err(|_| MsgsError::LengthOverflow { len })?;
        self.put(len.to_le_bytes());
        Ok(())
    }

    /// Starts a counted collection: writes the count now, or a placeholder patched in `end`.
    fn begin_counted(&mut self, len: Option<usize>) -> Result<Compound<'_>, MsgsError> {
        match len {
            Some(n) => {
                self.put_len(n)?;
                Ok(Compound {
                    ser: self,
                    patch: None,
                })
            }
            None => {
                self.align(4);
                let at = self.buf.len();
                self.buf.extend_from_slice(&[0; 4]);
                Ok(Compound {
                    ser: self,
                    patch: Some((at, 0)),
                })
            }
        }
    }
}

/// State of a struct, tuple, sequence or map being written.
pub(crate) struct Compound<'a> {
    ser: &'a mut CdrSerializer,
    /// Position of a count placeholder and the elements counted so far.
    patch: Option<(usize, usize)>,
}

impl Compound<'_> {
    fn element<T: ?Sized + Serialize>(&mut self, value: &T) -> Result<(), MsgsError> {
        if let Some((_, count)) = &mut self.patch {
            *count += 1;
        }
        value.serialize(&mut *self.ser)
    }

    fn finish(self) -> Result<(), MsgsError> {
        if let Some((at, count)) = self.patch {
            let n = u32::try_from(count).map_err(|_| MsgsError::LengthOverflow { len: count })?;
            self.ser.buf[at..at + 4].copy_from_slice(&n.to_le_bytes());
        }
        Ok(())
    }
}

impl<'a> ser::Serializer for &'a mut CdrSerializer {
    type Ok = ();
    type Error = MsgsError;
    type SerializeSeq = Compound<'a>;
    type SerializeTuple = Compound<'a>;
    type SerializeTupleStruct = Compound<'a>;
    type SerializeTupleVariant = Compound<'a>;
    type SerializeMap = Compound<'a>;
    type SerializeStruct = Compound<'a>;
    type SerializeStructVariant = Compound<'a>;

    fn serialize_bool(self, v: bool) -> Result<(), MsgsError> {
        self.put([u8::from(v)]);
        Ok(())
    }
    fn serialize_i8(self, v: i8) -> Result<(), MsgsError> {
        self.put(v.to_le_bytes());
        Ok(())
    }
    fn serialize_i16(self, v: i16) -> Result<(), MsgsError> {
        self.put(v.to_le_bytes());
        Ok(())
    }
    fn serialize_i32(self, v: i32) -> Result<(), MsgsError> {
        self.put(v.to_le_bytes());
        Ok(())
    }
    fn serialize_i64(self, v: i64) -> Result<(), MsgsError> {
        self.put(v.to_le_bytes());
        Ok(())
    }
    fn serialize_u8(self, v: u8) -> Result<(), MsgsError> {
        self.put(v.to_le_bytes());
        Ok(())
    }
    fn serialize_u16(self, v: u16) -> Result<(), MsgsError> {
        self.put(v.to_le_bytes());
        Ok(())
    }
    fn serialize_u32(self, v: u32) -> Result<(), MsgsError> {
        self.put(v.to_le_bytes());
        Ok(())
    }
    fn serialize_u64(self, v: u64) -> Result<(), MsgsError> {
        self.put(v.to_le_bytes());
        Ok(())
    }
    fn serialize_f32(self, v: f32) -> Result<(), MsgsError> {
        self.put(v.to_le_bytes());
        Ok(())
    }
    fn serialize_f64(self, v: f64) -> Result<(), MsgsError> {
        self.put(v.to_le_bytes());
        Ok(())
    }
    fn serialize_char(self, v: char) -> Result<(), MsgsError> {
        self.put(u32::from(v).to_le_bytes());
        Ok(())
    }
    fn serialize_str(self, v: &str) -> Result<(), MsgsError> {
        self.put_len(v.len() + 1)?;
        self.buf.extend_from_slice(v.as_bytes());
        self.buf.push(0);
        Ok(())
    }
    fn serialize_bytes(self, v: &[u8]) -> Result<(), MsgsError> {
        self.put_len(v.len())?;
        self.buf.extend_from_slice(v);
        Ok(())
    }
    fn serialize_none(self) -> Result<(), MsgsError> {
        self.put_len(0)
    }
    fn serialize_some<T: ?Sized + Serialize>(self, value: &T) -> Result<(), MsgsError> {
        self.put_len(1)?;
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), MsgsError> {
        Ok(())
    }
    fn serialize_unit_struct(self, _name: &'static str) -> Result<(), MsgsError> {
        Ok(())
    }
    fn serialize_unit_variant(
        self,
        _name: &'static str,
        variant_index: u32,
        _variant: &'static str,
    ) -> Result<(), MsgsError> {
        self.serialize_u32(variant_index)
    }
    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _name: &'static str,
        value: &T,
    ) -> Result<(), MsgsError> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _name: &'static str,
        variant_index: u32,
        _variant: &'static str,
        value: &T,
    ) -> Result<(), MsgsError> {
        self.put(variant_index.to_le_bytes());
        value.serialize(self)
    }
    fn serialize_seq(self, len: Option<usize>) -> Result<Compound<'a>, MsgsError> {
        self.begin_counted(len)
    }
    fn serialize_tuple(self, _len: usize) -> Result<Compound<'a>, MsgsError> {
        Ok(Compound {
            ser: self,
            patch: None,
        })
    }
    fn serialize_tuple_struct(
        self,
        _name: &'static str,
        _len: usize,
    ) -> Result<Compound<'a>, MsgsError> {
        Ok(Compound {
            ser: self,
            patch: None,
        })
    }
    fn serialize_tuple_variant(
        self,
        _name: &'static str,
        variant_index: u32,
        _variant: &'static str,
        _len: usize,
    ) -> Result<Compound<'a>, MsgsError> {
        self.put(variant_index.to_le_bytes());
        Ok(Compound {
            ser: self,
            patch: None,
        })
    }
    fn serialize_map(self, len: Option<usize>) -> Result<Compound<'a>, MsgsError> {
        self.begin_counted(len)
    }
    fn serialize_struct(self, _name: &'static str, _len: usize) -> Result<Compound<'a>, MsgsError> {
        Ok(Compound {
            ser: self,
            patch: None,
        })
    }
    fn serialize_struct_variant(
        self,
        _name: &'static str,
        variant_index: u32,
        _variant: &'static str,
        _len: usize,
    ) -> Result<Compound<'a>, MsgsError> {
        self.put(variant_index.to_le_bytes());
        Ok(Compound {
            ser: self,
            patch: None,
        })
    }
}

impl ser::SerializeSeq for Compound<'_> {
    type Ok = ();
    type Error = MsgsError;
    fn serialize_element<T: ?Sized + Serialize>(&mut self, value: &T) -> Result<(), MsgsError> {
        self.element(value)
    }
    fn end(self) -> Result<(), MsgsError> {
        self.finish()
    }
}

impl ser::SerializeTuple for Compound<'_> {
    type Ok = ();
    type Error = MsgsError;
    fn serialize_element<T: ?Sized + Serialize>(&mut self, value: &T) -> Result<(), MsgsError> {
        self.element(value)
    }
    fn end(self) -> Result<(), MsgsError> {
        self.finish()
    }
}

impl ser::SerializeTupleStruct for Compound<'_> {
    type Ok = ();
    type Error = MsgsError;
    fn serialize_field<T: ?Sized + Serialize>(&mut self, value: &T) -> Result<(), MsgsError> {
        self.element(value)
    }
    fn end(self) -> Result<(), MsgsError> {
        self.finish()
    }
}

impl ser::SerializeTupleVariant for Compound<'_> {
    type Ok = ();
    type Error = MsgsError;
    fn serialize_field<T: ?Sized + Serialize>(&mut self, value: &T) -> Result<(), MsgsError> {
        self.element(value)
    }
    fn end(self) -> Result<(), MsgsError> {
        self.finish()
    }
}

impl ser::SerializeMap for Compound<'_> {
    type Ok = ();
    type Error = MsgsError;
    fn serialize_key<T: ?Sized + Serialize>(&mut self, key: &T) -> Result<(), MsgsError> {
        // A map entry counts once: count the key, not the value.
        self.element(key)
    }
    fn serialize_value<T: ?Sized + Serialize>(&mut self, value: &T) -> Result<(), MsgsError> {
        value.serialize(&mut *self.ser)
    }
    fn end(self) -> Result<(), MsgsError> {
        self.finish()
    }
}

impl ser::SerializeStruct for Compound<'_> {
    type Ok = ();
    type Error = MsgsError;
    fn serialize_field<T: ?Sized + Serialize>(
        &mut self,
        _key: &'static str,
        value: &T,
    ) -> Result<(), MsgsError> {
        self.element(value)
    }
    fn end(self) -> Result<(), MsgsError> {
        self.finish()
    }
}

impl ser::SerializeStructVariant for Compound<'_> {
    type Ok = ();
    type Error = MsgsError;
    fn serialize_field<T: ?Sized + Serialize>(
        &mut self,
        _key: &'static str,
        value: &T,
    ) -> Result<(), MsgsError> {
        self.element(value)
    }
    fn end(self) -> Result<(), MsgsError> {
        self.finish()
    }
}
