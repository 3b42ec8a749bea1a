//! b-CAP wire format (DENSO's public protocol), all little-endian: a packet is SOH, its total
//! length (u32), serial (u16), reserved (u16), function id or HRESULT (i32), argument count (u16),
//! the VARIANT arguments, EOT. Decoding never panics: every length is checked against what is
//! left before anything is allocated or sliced.

/// VARTYPE codes used by the subset ffpick speaks.
pub const VT_EMPTY: u16 = 0;
pub const VT_I2: u16 = 2;
pub const VT_I4: u16 = 3;
pub const VT_R4: u16 = 4;
pub const VT_R8: u16 = 5;
pub const VT_BSTR: u16 = 8;
pub const VT_BOOL: u16 = 11;
pub const VT_VARIANT: u16 = 12;
pub const VT_ARRAY: u16 = 0x2000;

pub const SOH: u8 = 0x01;
pub const EOT: u8 = 0x04;
/// SOH + length + serial + reserved + id + argc + EOT.
pub const HEADER_LEN: usize = 1 + 4 + 2 + 2 + 4 + 2;
pub const MIN_PACKET_LEN: usize = HEADER_LEN + 1;
/// Refuse packets larger than this (a garbage length must not make us allocate gigabytes).
pub const MAX_PACKET_LEN: usize = 1 << 20;

/// A b-CAP VARIANT value.
#[derive(Debug, Clone, PartialEq)]
pub enum Variant {
    Empty,
    I2(i16),
    I4(i32),
    R4(f32),
    R8(f64),
    Bstr(String),
    Bool(bool),
    I2Array(Vec<i16>),
    I4Array(Vec<i32>),
    R4Array(Vec<f32>),
    R8Array(Vec<f64>),
    BstrArray(Vec<String>),
    BoolArray(Vec<bool>),
    VariantArray(Vec<Variant>),
}

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CodecError {
    #[error("truncated: needed {need} more byte(s) at offset {at}")]
    Truncated { at: usize, need: usize },
    #[error("bad start byte 0x{0:02X} (expected SOH 0x01)")]
    BadSoh(u8),
    #[error("bad end byte 0x{0:02X} (expected EOT 0x04)")]
    BadEot(u8),
    #[error("packet length {0} out of range ({MIN_PACKET_LEN}..={MAX_PACKET_LEN})")]
    BadLength(usize),
    #[error("packet says {declared} bytes but {actual} were given")]
    LengthMismatch { declared: usize, actual: usize },
    #[error("unsupported VARTYPE 0x{0:04X}")]
    UnknownVarType(u16),
    #[error("scalar VARTYPE 0x{vt:04X} with element count {count} (expected 1)")]
    BadScalarCount { vt: u16, count: u32 },
    #[error("argument {index} declares {declared} bytes but its value takes {used}")]
    ArgLength {
        index: usize,
        declared: usize,
        used: usize,
    },
    #[error("BSTR of odd byte length {0}")]
    OddBstr(u32),
    #[error("BSTR is not valid UTF-16")]
    BadUtf16,
    #[error("VARIANT nested deeper than {0}")]
    TooDeep(usize),
    #[error("{0} trailing byte(s) after the last argument")]
    Trailing(usize),
}

impl Variant {
    pub fn vartype(&self) -> u16 {
        match self {
            Variant::Empty => VT_EMPTY,
            Variant::I2(_) => VT_I2,
            Variant::I4(_) => VT_I4,
            Variant::R4(_) => VT_R4,
            Variant::R8(_) => VT_R8,
            Variant::Bstr(_) => VT_BSTR,
            Variant::Bool(_) => VT_BOOL,
            Variant::I2Array(_) => VT_ARRAY | VT_I2,
            Variant::I4Array(_) => VT_ARRAY | VT_I4,
            Variant::R4Array(_) => VT_ARRAY | VT_R4,
            Variant::R8Array(_) => VT_ARRAY | VT_R8,
            Variant::BstrArray(_) => VT_ARRAY | VT_BSTR,
            Variant::BoolArray(_) => VT_ARRAY | VT_BOOL,
            Variant::VariantArray(_) => VT_ARRAY | VT_VARIANT,
        }
    }

    fn count(&self) -> u32 {
        let n = match self {
            Variant::I2Array(v) => v.len(),
            Variant::I4Array(v) => v.len(),
            Variant::R4Array(v) => v.len(),
            Variant::R8Array(v) => v.len(),
            Variant::BstrArray(v) => v.len(),
            Variant::BoolArray(v) => v.len(),
            Variant::VariantArray(v) => v.len(),
            _ => 1,
        };
        n as u32
    }

    pub fn bstr(s: &str) -> Variant {
        Variant::Bstr(s.to_string())
    }

    /// Numeric value of a scalar (any integer or real type), for lenient reply parsing.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Variant::I2(v) => Some(*v as f64),
            Variant::I4(v) => Some(*v as f64),
            Variant::R4(v) => Some(*v as f64),
            Variant::R8(v) => Some(*v),
            Variant::Bool(b) => Some(if *b { 1.0 } else { 0.0 }),
            _ => None,
        }
    }

    pub fn as_i32(&self) -> Option<i32> {
        match self {
            Variant::I2(v) => Some(*v as i32),
            Variant::I4(v) => Some(*v),
            _ => None,
        }
    }

    pub fn as_str(&self) -> Option<&str> {
        match self {
            Variant::Bstr(s) => Some(s),
            _ => None,
        }
    }

    /// The numbers of any numeric array (or of a VARIANT array of numeric scalars).
    pub fn as_f64_vec(&self) -> Option<Vec<f64>> {
        match self {
            Variant::I2Array(v) => Some(v.iter().map(|x| *x as f64).collect()),
            Variant::I4Array(v) => Some(v.iter().map(|x| *x as f64).collect()),
            Variant::R4Array(v) => Some(v.iter().map(|x| *x as f64).collect()),
            Variant::R8Array(v) => Some(v.clone()),
            Variant::VariantArray(v) => v.iter().map(Variant::as_f64).collect(),
            _ => None,
        }
    }

    /// Append VARTYPE, count and data (the form of a VARIANT-array element).
    fn encode_body(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.vartype().to_le_bytes());
        out.extend_from_slice(&self.count().to_le_bytes());
        self.encode_data(out);
    }

    fn encode_data(&self, out: &mut Vec<u8>) {
        fn bstr(out: &mut Vec<u8>, s: &str) {
            let units: Vec<u16> = s.encode_utf16().collect();
            out.extend_from_slice(&((units.len() * 2) as u32).to_le_bytes());
            for u in units {
                out.extend_from_slice(&u.to_le_bytes());
            }
        }
        let b = |v: bool| {
            if v {
                (-1i16).to_le_bytes()
            } else {
                0i16.to_le_bytes()
            }
        };
        match self {
            Variant::Empty => {}
            Variant::I2(v) => out.extend_from_slice(&v.to_le_bytes()),
            Variant::I4(v) => out.extend_from_slice(&v.to_le_bytes()),
            Variant::R4(v) => out.extend_from_slice(&v.to_le_bytes()),
            Variant::R8(v) => out.extend_from_slice(&v.to_le_bytes()),
            Variant::Bstr(s) => bstr(out, s),
            Variant::Bool(v) => out.extend_from_slice(&b(*v)),
            Variant::I2Array(v) => v
                .iter()
                .for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
            Variant::I4Array(v) => v
                .iter()
                .for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
            Variant::R4Array(v) => v
                .iter()
                .for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
            Variant::R8Array(v) => v
                .iter()
                .for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
            Variant::BstrArray(v) => v.iter().for_each(|s| bstr(out, s)),
            Variant::BoolArray(v) => v.iter().for_each(|x| out.extend_from_slice(&b(*x))),
            Variant::VariantArray(v) => v.iter().for_each(|x| x.encode_body(out)),
        }
    }

    /// Encode as a top-level argument: u32 length of what follows, then VARTYPE, count, data.
    pub fn encode_arg(&self, out: &mut Vec<u8>) {
        let mut body = Vec::new();
        self.encode_body(&mut body);
        out.extend_from_slice(&(body.len() as u32).to_le_bytes());
        out.extend_from_slice(&body);
    }
}

/// Bounds-checked little-endian reader.
struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

const MAX_DEPTH: usize = 8;

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], CodecError> {
        let left = self.buf.len() - self.pos;
        if n > left {
            return Err(CodecError::Truncated {
                at: self.pos,
                need: n - left,
            });
        }
        let s = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    fn u16(&mut self) -> Result<u16, CodecError> {
        Ok(u16::from_le_bytes(
            self.take(2)?.try_into().unwrap_or([0; 2]),
        ))
    }
    fn u32(&mut self) -> Result<u32, CodecError> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().unwrap_or([0; 4]),
        ))
    }
    fn i32(&mut self) -> Result<i32, CodecError> {
        Ok(self.u32()? as i32)
    }
    fn f32(&mut self) -> Result<f32, CodecError> {
        Ok(f32::from_bits(self.u32()?))
    }
    fn f64(&mut self) -> Result<f64, CodecError> {
        Ok(f64::from_le_bytes(
            self.take(8)?.try_into().unwrap_or([0; 8]),
        ))
    }
    fn i16(&mut self) -> Result<i16, CodecError> {
        Ok(self.u16()? as i16)
    }
    fn bool(&mut self) -> Result<bool, CodecError> {
        Ok(self.i16()? != 0)
    }
    fn bstr(&mut self) -> Result<String, CodecError> {
        let n = self.u32()?;
        if n % 2 != 0 {
            return Err(CodecError::OddBstr(n));
        }
        let bytes = self.take(n as usize)?;
        let units: Vec<u16> = bytes
            .chunks_exact(2)
            .map(|c| u16::from_le_bytes([c[0], c[1]]))
            .collect();
        String::from_utf16(&units).map_err(|_| CodecError::BadUtf16)
    }

    /// Check that `count` elements of at least `min_size` bytes can fit before allocating.
    fn fits(&self, count: u32, min_size: usize) -> Result<usize, CodecError> {
        let count = count as usize;
        let left = self.buf.len() - self.pos;
        let need = count.saturating_mul(min_size.max(1));
        if need > left {
            return Err(CodecError::Truncated {
                at: self.pos,
                need: need - left,
            });
        }
        Ok(count)
    }

    fn array<T>(
        &mut self,
        count: u32,
        size: usize,
        mut f: impl FnMut(&mut Self) -> Result<T, CodecError>,
    ) -> Result<Vec<T>, CodecError> {
        let n = self.fits(count, size)?;
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            v.push(f(self)?);
        }
        Ok(v)
    }

    /// VARTYPE, count, data.
    fn body(&mut self, depth: usize) -> Result<Variant, CodecError> {
        if depth > MAX_DEPTH {
            return Err(CodecError::TooDeep(MAX_DEPTH));
        }
        let vt = self.u16()?;
        let count = self.u32()?;
        let scalar = |count: u32| {
            if count == 1 {
                Ok(())
            } else {
                Err(CodecError::BadScalarCount { vt, count })
            }
        };
        Ok(match vt {
            VT_EMPTY => Variant::Empty,
            VT_I2 => {
                scalar(count)?;
                Variant::I2(self.i16()?)
            }
            VT_I4 => {
                scalar(count)?;
                Variant::I4(self.i32()?)
            }
            VT_R4 => {
                scalar(count)?;
                Variant::R4(self.f32()?)
            }
            VT_R8 => {
                scalar(count)?;
                Variant::R8(self.f64()?)
            }
            VT_BSTR => {
                scalar(count)?;
                Variant::Bstr(self.bstr()?)
            }
            VT_BOOL => {
                scalar(count)?;
                Variant::Bool(self.bool()?)
            }
            x if x == VT_ARRAY | VT_I2 => Variant::I2Array(self.array(count, 2, Self::i16)?),
            x if x == VT_ARRAY | VT_I4 => Variant::I4Array(self.array(count, 4, Self::i32)?),
            x if x == VT_ARRAY | VT_R4 => Variant::R4Array(self.array(count, 4, Self::f32)?),
            x if x == VT_ARRAY | VT_R8 => Variant::R8Array(self.array(count, 8, Self::f64)?),
            x if x == VT_ARRAY | VT_BSTR => Variant::BstrArray(self.array(count, 4, Self::bstr)?),
            x if x == VT_ARRAY | VT_BOOL => Variant::BoolArray(self.array(count, 2, Self::bool)?),
            x if x == VT_ARRAY | VT_VARIANT => {
                Variant::VariantArray(self.array(count, 6, |r| r.body(depth + 1))?)
            }
            other => return Err(CodecError::UnknownVarType(other)),
        })
    }
}

/// Decode one top-level argument from `buf`; returns the value and the bytes consumed.
pub fn decode_arg(buf: &[u8]) -> Result<(Variant, usize), CodecError> {
    let mut r = Reader { buf, pos: 0 };
    let v = read_arg(&mut r, 0)?;
    Ok((v, r.pos))
}

fn read_arg(r: &mut Reader<'_>, index: usize) -> Result<Variant, CodecError> {
    let declared = r.u32()? as usize;
    let start = r.pos;
    // Decode inside the declared window so a lying length cannot run into the next argument.
    let window = r.take(declared)?;
    let mut inner = Reader {
        buf: window,
        pos: 0,
    };
    let v = inner.body(0)?;
    if inner.pos != declared {
        return Err(CodecError::ArgLength {
            index,
            declared,
            used: inner.pos,
        });
    }
    debug_assert_eq!(r.pos, start + declared);
    Ok(v)
}

/// One b-CAP packet. `id` is the function id in a request and the HRESULT in a reply.
#[derive(Debug, Clone, PartialEq)]
pub struct Packet {
    pub serial: u16,
    pub reserved: u16,
    pub id: i32,
    pub args: Vec<Variant>,
}

impl Packet {
    pub fn new(serial: u16, id: i32, args: Vec<Variant>) -> Packet {
        Packet {
            serial,
            reserved: 0,
            id,
            args,
        }
    }

    pub fn encode(&self) -> Vec<u8> {
        let mut out = vec![SOH, 0, 0, 0, 0];
        out.extend_from_slice(&self.serial.to_le_bytes());
        out.extend_from_slice(&self.reserved.to_le_bytes());
        out.extend_from_slice(&self.id.to_le_bytes());
        out.extend_from_slice(&(self.args.len() as u16).to_le_bytes());
        for a in &self.args {
            a.encode_arg(&mut out);
        }
        out.push(EOT);
        let len = out.len() as u32;
        out[1..5].copy_from_slice(&len.to_le_bytes());
        out
    }

    /// Decode exactly one whole packet.
    pub fn decode(buf: &[u8]) -> Result<Packet, CodecError> {
        let declared = packet_len(buf)?;
        if declared != buf.len() {
            return Err(CodecError::LengthMismatch {
                declared,
                actual: buf.len(),
            });
        }
        let last = buf[buf.len() - 1];
        if last != EOT {
            return Err(CodecError::BadEot(last));
        }
        let body = &buf[..buf.len() - 1];
        let mut r = Reader { buf: body, pos: 5 };
        let serial = r.u16()?;
        let reserved = r.u16()?;
        let id = r.i32()?;
        let argc = r.u16()?;
        // Each argument takes at least 10 bytes (length + VARTYPE + count).
        let n = r.fits(argc as u32, 10)?;
        let mut args = Vec::with_capacity(n);
        for i in 0..n {
            args.push(read_arg(&mut r, i)?);
        }
        if r.pos != body.len() {
            return Err(CodecError::Trailing(body.len() - r.pos));
        }
        Ok(Packet {
            serial,
            reserved,
            id,
            args,
        })
    }
}

/// The total length a packet header declares, checking SOH and the length bounds. Needs the first
/// five bytes.
pub fn packet_len(buf: &[u8]) -> Result<usize, CodecError> {
    if buf.len() < 5 {
        return Err(CodecError::Truncated {
            at: buf.len(),
            need: 5 - buf.len(),
        });
    }
    if buf[0] != SOH {
        return Err(CodecError::BadSoh(buf[0]));
    }
    let len = u32::from_le_bytes([buf[1], buf[2], buf[3], buf[4]]) as usize;
    if !(MIN_PACKET_LEN..=MAX_PACKET_LEN).contains(&len) {
        return Err(CodecError::BadLength(len));
    }
    Ok(len)
}
