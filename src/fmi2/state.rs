//! The FMU state (FMI 2.0 §2.1.8): a copy for `fmi2GetFMUstate`/`fmi2SetFMUstate` and its
//! serialized form for `fmi2SerializeFMUstate`/`fmi2DeSerializeFMUstate`.
//!
//! Serialized layout (all little-endian):
//! ```text
//! offset  size  field
//! 0       8     magic  b"CLFMI2ST"
//! 8       4     format version (u32) = FORMAT_VERSION
//! 12      8     FNV-1a 64 of the FMU's GUID (a blob from another FMU or table is refused)
//! 20      8     payload length n (u64)
//! 28      n     payload: layer mode, time, start/stop time, first step size, every variable
//!               value (tagged, bit-exact), then the model's own bytes (u64 length + bytes)
//! 28+n    8     FNV-1a 64 checksum of bytes [0, 28+n)
//! ```
//! A wrong magic, version, GUID, length or checksum, a truncated blob, or a payload that does not
//! match the variable table is refused with a message.

use super::variables::{Table, Value};

pub const MAGIC: &[u8; 8] = b"CLFMI2ST";
pub const FORMAT_VERSION: u32 = 1;
const HEADER: usize = 28;

/// FNV-1a, 64 bit (http://www.isthe.com/chongo/tech/comp/fnv/).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The layer's modes (FMI 2.0 §4.2.4, Fig. 10). `StepInProgress`/`StepCanceled` never occur
/// (no asynchronous stepping); `Fatal` is not used either.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Mode {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}

impl Mode {
    fn code(self) -> u8 {
        match self {
            Mode::Instantiated => 0,
            Mode::InitializationMode => 1,
            Mode::StepComplete => 2,
            Mode::StepFailed => 3,
            Mode::Terminated => 4,
            Mode::Error => 5,
        }
    }
    fn from_code(c: u8) -> Option<Mode> {
        Some(match c {
            0 => Mode::Instantiated,
            1 => Mode::InitializationMode,
            2 => Mode::StepComplete,
            3 => Mode::StepFailed,
            4 => Mode::Terminated,
            5 => Mode::Error,
            _ => return None,
        })
    }
}

/// Everything an FMU state holds.
#[derive(Clone, Debug, PartialEq)]
pub struct Saved {
    pub mode: Mode,
    pub needs_init: bool,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub first_step: Option<f64>,
    pub values: Vec<Value>,
    pub model: Vec<u8>,
}

struct W(Vec<u8>);
impl W {
    fn u8(&mut self, x: u8) {
        self.0.push(x)
    }
    fn u32(&mut self, x: u32) {
        self.0.extend_from_slice(&x.to_le_bytes())
    }
    fn u64(&mut self, x: u64) {
        self.0.extend_from_slice(&x.to_le_bytes())
    }
    fn f64(&mut self, x: f64) {
        self.u64(x.to_bits())
    }
    fn opt_f64(&mut self, x: Option<f64>) {
        self.u8(x.is_some() as u8);
        self.f64(x.unwrap_or(0.0));
    }
    fn bytes(&mut self, b: &[u8]) {
        self.u64(b.len() as u64);
        self.0.extend_from_slice(b);
    }
}

struct R<'a>(&'a [u8]);
impl<'a> R<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.0.len() < n {
            return Err("payload truncated".into());
        }
        let (a, b) = self.0.split_at(n);
        self.0 = b;
        Ok(a)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
    fn opt_f64(&mut self) -> Result<Option<f64>, String> {
        let some = self.u8()? != 0;
        let x = self.f64()?;
        Ok(some.then_some(x))
    }
    fn bytes(&mut self) -> Result<&'a [u8], String> {
        let n = self.u64()?;
        let n = usize::try_from(n).map_err(|_| "length overflow".to_string())?;
        self.take(n)
    }
}

/// Serializes `s` for the FMU with `guid`.
pub fn serialize(s: &Saved, guid: &str) -> Vec<u8> {
    let mut p = W(Vec::new());
    p.u8(s.mode.code());
    p.u8(s.needs_init as u8);
    p.f64(s.time);
    p.f64(s.start_time);
    p.opt_f64(s.stop_time);
    p.opt_f64(s.first_step);
    p.u32(s.values.len() as u32);
    for v in &s.values {
        match v {
            Value::Real(x) => {
                p.u8(0);
                p.f64(*x)
            }
            Value::Integer(x) => {
                p.u8(1);
                p.u32(*x as u32)
            }
            Value::Boolean(x) => {
                p.u8(2);
                p.u8(*x as u8)
            }
            Value::String(x) => {
                p.u8(3);
                p.bytes(x.as_bytes())
            }
        }
    }
    p.bytes(&s.model);
    let payload = p.0;
    let mut out = W(Vec::with_capacity(HEADER + payload.len() + 8));
    out.0.extend_from_slice(MAGIC);
    out.u32(FORMAT_VERSION);
    out.u64(fnv1a64(guid.as_bytes()));
    out.u64(payload.len() as u64);
    out.0.extend_from_slice(&payload);
    let sum = fnv1a64(&out.0);
    out.u64(sum);
    out.0
}

/// Parses and verifies a blob written by [`serialize`] for the FMU with `guid` and `table`.
pub fn deserialize(blob: &[u8], guid: &str, table: &Table) -> Result<Saved, String> {
    if blob.len() < HEADER + 8 {
        return Err(format!("state blob of {} bytes is shorter than the {}-byte header and checksum", blob.len(), HEADER + 8));
    }
    if &blob[..8] != MAGIC {
        return Err("not a contactline FMU state (wrong magic)".into());
    }
    let version = u32::from_le_bytes(blob[8..12].try_into().unwrap());
    if version != FORMAT_VERSION {
        return Err(format!("state format version {version}, this FMU reads {FORMAT_VERSION}"));
    }
    let guid_hash = u64::from_le_bytes(blob[12..20].try_into().unwrap());
    if guid_hash != fnv1a64(guid.as_bytes()) {
        return Err("state was saved by an FMU with another GUID".into());
    }
    let n = u64::from_le_bytes(blob[20..28].try_into().unwrap());
    if (blob.len() - HEADER - 8) as u64 != n {
        return Err(format!("state payload length {n} but blob carries {} bytes (truncated or padded)", blob.len() - HEADER - 8));
    }
    let end = blob.len() - 8;
    let sum = u64::from_le_bytes(blob[end..].try_into().unwrap());
    if sum != fnv1a64(&blob[..end]) {
        return Err("state checksum mismatch (corrupted blob)".into());
    }
    let mut r = R(&blob[HEADER..end]);
    let mode = Mode::from_code(r.u8()?).ok_or("unknown mode code")?;
    let needs_init = r.u8()? != 0;
    let time = r.f64()?;
    let start_time = r.f64()?;
    let stop_time = r.opt_f64()?;
    let first_step = r.opt_f64()?;
    let count = r.u32()? as usize;
    if count != table.variables.len() {
        return Err(format!("state has {count} variables, the FMU {}", table.variables.len()));
    }
    let mut values = Vec::with_capacity(count);
    for var in &table.variables {
        let v = match r.u8()? {
            0 => Value::Real(r.f64()?),
            1 => Value::Integer(r.u32()? as i32),
            2 => Value::Boolean(r.u8()? != 0),
            3 => Value::String(String::from_utf8(r.bytes()?.to_vec()).map_err(|_| "string not UTF-8")?),
            t => return Err(format!("unknown value tag {t}")),
        };
        if v.ty() != var.ty() {
            return Err(format!("state value for '{}' is {}, expected {}", var.name, v.ty().name(), var.ty().name()));
        }
        values.push(v);
    }
    let model = r.bytes()?.to_vec();
    if !r.0.is_empty() {
        return Err(format!("{} trailing bytes in state payload", r.0.len()));
    }
    Ok(Saved { mode, needs_init, time, start_time, stop_time, first_step, values, model })
}
