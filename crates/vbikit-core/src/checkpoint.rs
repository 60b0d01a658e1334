//! Run-state checkpoints: the whole mutable state of a run at a step, as bytes, so that a run
//! restored from them in a fresh model continues bit for bit as if never interrupted
//! (`stream.rs` writes and reads them; every mutable piece of a run implements [`RunState`]).
//!
//! Layout of a checkpoint (little-endian):
//!
//! ```text
//! magic "VBICKPT\0" | format u32 | layout u32 | fingerprint u64 | step u64 | n_steps u64
//! | payload length u64 | payload checksum u64 | payload
//! ```
//!
//! The fingerprint is a 64-bit FNV-1a hash ([`Fnv64`]) of the spec's JSON (serde_json of the
//! `SimulationSpec`), the sample and the state layout version (`stream::fingerprint`, above
//! this module's layer): a checkpoint of another model, sample or build is refused. The payload is the sequence each [`RunState::save_state`]
//! writes, sections tagged so a mismatch is named.
//!
//! Decisions:
//! - `f64` values are stored by their bits: restoring is exact, NaN payloads included.
//! - Every slice is stored with its length and restored **into** the freshly built run's
//!   buffer of the same length (a length that differs is a layout mismatch, refused): the
//!   restored run keeps the capacities and structure its constructor gave it.
//! - Nothing in the bytes is trusted: a bad magic, version, fingerprint, length, checksum or a
//!   truncated payload is a `ConfigError` on field `resume` naming the rule, never a panic.
//! - Work buffers that every step rewrites before reading are not saved unless cheap (a
//!   vehicle's predictors, the contact points); anything carried from step to step is.

use crate::error::{CoreError, Result};

/// The first bytes of every checkpoint.
pub const MAGIC: [u8; 8] = *b"VBICKPT\0";
/// Version of the header and of the encoding of values.
pub const FORMAT_VERSION: u32 = 1;
/// Version of what the run states write (bump whenever a [`RunState`] impl changes).
pub const STATE_LAYOUT: u32 = 2;
/// Header length [bytes].
pub const HEADER_LEN: usize = 8 + 4 + 4 + 8 * 5;

/// The `ConfigError` of an unusable checkpoint (field `resume`).
pub fn resume_error(value: impl std::fmt::Display, rule: impl Into<String>) -> CoreError {
    CoreError::config("resume", value, rule)
}

/// 64-bit FNV-1a (stable across builds and platforms, unlike `std`'s hasher).
#[derive(Debug, Clone, Copy)]
pub struct Fnv64(u64);

impl Default for Fnv64 {
    fn default() -> Self {
        Fnv64(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv64 {
    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
    pub fn finish(&self) -> u64 {
        self.0
    }
}

/// Appends values to a checkpoint payload.
#[derive(Debug, Default)]
pub struct StateWriter {
    buf: Vec<u8>,
}

impl StateWriter {
    pub fn new() -> Self {
        StateWriter::default()
    }
    pub fn tag(&mut self, t: &[u8; 4]) {
        self.buf.extend_from_slice(t);
    }
    pub fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn usize(&mut self, v: usize) {
        self.u64(v as u64);
    }
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    pub fn bool(&mut self, v: bool) {
        self.buf.push(v as u8);
    }
    pub fn f64s(&mut self, v: &[f64]) {
        self.usize(v.len());
        self.buf.reserve(8 * v.len());
        for &x in v {
            self.f64(x);
        }
    }
    pub fn bools(&mut self, v: &[bool]) {
        self.usize(v.len());
        self.buf.extend(v.iter().map(|&b| b as u8));
    }
    pub fn usizes(&mut self, v: &[usize]) {
        self.usize(v.len());
        for &x in v {
            self.usize(x);
        }
    }
    pub fn len(&self) -> usize {
        self.buf.len()
    }
    pub fn is_empty(&self) -> bool {
        self.buf.is_empty()
    }
    pub fn into_bytes(self) -> Vec<u8> {
        self.buf
    }
}

/// Reads a checkpoint payload back; every read is checked (see the module doc).
#[derive(Debug)]
pub struct StateReader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> StateReader<'a> {
    pub fn new(buf: &'a [u8]) -> Self {
        StateReader { buf, pos: 0 }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8]> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.buf.len());
        match end {
            Some(e) => {
                let s = &self.buf[self.pos..e];
                self.pos = e;
                Ok(s)
            }
            None => {
                Err(resume_error(format!("{} payload bytes", self.buf.len()), format!("truncated checkpoint: {n} more bytes needed at offset {}", self.pos)))
            }
        }
    }
    pub fn tag(&mut self, t: &[u8; 4]) -> Result<()> {
        let got = self.take(4)?;
        if got != t {
            return Err(resume_error(
                String::from_utf8_lossy(got),
                format!("checkpoint layout mismatch: section {:?} expected at offset {}", String::from_utf8_lossy(t), self.pos - 4),
            ));
        }
        Ok(())
    }
    pub fn u64(&mut self) -> Result<u64> {
        let b = self.take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }
    pub fn usize(&mut self) -> Result<usize> {
        let v = self.u64()?;
        usize::try_from(v).map_err(|_| resume_error(v, "checkpoint count does not fit this machine"))
    }
    pub fn f64(&mut self) -> Result<f64> {
        Ok(f64::from_bits(self.u64()?))
    }
    pub fn bool(&mut self) -> Result<bool> {
        match self.take(1)?[0] {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(resume_error(b, "corrupt checkpoint: a flag must be 0 or 1")),
        }
    }
    /// A stored length that must equal `expected` (the fresh run's buffer).
    pub fn len_of(&mut self, what: &str, expected: usize) -> Result<()> {
        let n = self.usize()?;
        if n != expected {
            return Err(resume_error(format!("{n} values of {what}"), format!("checkpoint layout mismatch: this model has {expected}")));
        }
        Ok(())
    }
    /// A stored length of a variable-length buffer (checked against the bytes left).
    pub fn len_bounded(&mut self, bytes_each: usize) -> Result<usize> {
        let n = self.usize()?;
        if n.saturating_mul(bytes_each) > self.buf.len() - self.pos {
            return Err(resume_error(format!("{n} values"), "truncated checkpoint: fewer bytes left than the stored length"));
        }
        Ok(n)
    }
    pub fn f64s_into(&mut self, what: &str, out: &mut [f64]) -> Result<()> {
        self.len_of(what, out.len())?;
        let b = self.take(8 * out.len())?;
        for (o, c) in out.iter_mut().zip(b.chunks_exact(8)) {
            let mut a = [0u8; 8];
            a.copy_from_slice(c);
            *o = f64::from_bits(u64::from_le_bytes(a));
        }
        Ok(())
    }
    /// A variable-length `f64` buffer, appended to `out` (which keeps its capacity).
    pub fn f64s_extend(&mut self, out: &mut Vec<f64>) -> Result<()> {
        let n = self.len_bounded(8)?;
        let b = self.take(8 * n)?;
        out.extend(b.chunks_exact(8).map(|c| {
            let mut a = [0u8; 8];
            a.copy_from_slice(c);
            f64::from_bits(u64::from_le_bytes(a))
        }));
        Ok(())
    }
    pub fn bools_into(&mut self, what: &str, out: &mut [bool]) -> Result<()> {
        self.len_of(what, out.len())?;
        for o in out.iter_mut() {
            *o = self.bool()?;
        }
        Ok(())
    }
    pub fn usizes_into(&mut self, what: &str, out: &mut [usize]) -> Result<()> {
        self.len_of(what, out.len())?;
        for o in out.iter_mut() {
            *o = self.usize()?;
        }
        Ok(())
    }
    /// Every byte must have been read.
    pub fn finish(&self) -> Result<()> {
        if self.pos != self.buf.len() {
            return Err(resume_error(format!("{} bytes left", self.buf.len() - self.pos), "checkpoint layout mismatch: trailing bytes"));
        }
        Ok(())
    }
}

/// A piece of mutable run state that can be saved and restored exactly.
pub trait RunState {
    fn save_state(&self, w: &mut StateWriter);
    /// Restore into `self`, freshly built for the same model and sample.
    fn restore_state(&mut self, r: &mut StateReader<'_>) -> Result<()>;
}

/// A whole checkpoint: the header (module doc) followed by `payload`.
pub fn encode(fingerprint: u64, step: usize, n_steps: usize, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&STATE_LAYOUT.to_le_bytes());
    for v in [fingerprint, step as u64, n_steps as u64, payload.len() as u64] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    let mut h = Fnv64::default();
    h.write(payload);
    out.extend_from_slice(&h.finish().to_le_bytes());
    out.extend_from_slice(payload);
    out
}

/// Check a checkpoint against the run it should resume (`fingerprint`, `n_steps`); returns its
/// step and its payload.
pub fn decode(bytes: &[u8], fingerprint: u64, n_steps: usize) -> Result<(usize, &[u8])> {
    let n = bytes.len();
    if n < HEADER_LEN {
        return Err(resume_error(format!("{n} bytes"), format!("not a vbikit checkpoint: shorter than its {HEADER_LEN}-byte header")));
    }
    if bytes[..8] != MAGIC {
        return Err(resume_error(format!("{n} bytes"), "not a vbikit checkpoint (wrong magic bytes)"));
    }
    let mut r = StateReader::new(&bytes[8..HEADER_LEN]);
    let u32_at = |b: &[u8]| u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
    let (format, layout) = (u32_at(&bytes[8..12]), u32_at(&bytes[12..16]));
    r.take(8)?;
    if format != FORMAT_VERSION || layout != STATE_LAYOUT {
        return Err(resume_error(
            format!("format {format}, layout {layout}"),
            format!("checkpoint written by another version: this build reads format {FORMAT_VERSION}, layout {STATE_LAYOUT}"),
        ));
    }
    let (fp, step, total, len, sum) = (r.u64()?, r.u64()?, r.u64()?, r.u64()?, r.u64()?);
    if fp != fingerprint {
        return Err(resume_error(
            format!("fingerprint {fp:016x}"),
            format!("checkpoint of another model or sample (this run's fingerprint is {fingerprint:016x}: the spec and the sample must be the same)"),
        ));
    }
    if total != n_steps as u64 || step >= total {
        return Err(resume_error(format!("step {step} of {total}"), format!("checkpoint step must be below this run's {n_steps} steps")));
    }
    let payload = &bytes[HEADER_LEN..];
    if payload.len() as u64 != len {
        return Err(resume_error(format!("{} payload bytes", payload.len()), format!("truncated or padded checkpoint: its header says {len}")));
    }
    let mut h = Fnv64::default();
    h.write(payload);
    if h.finish() != sum {
        return Err(resume_error("payload", "corrupt checkpoint: checksum mismatch"));
    }
    Ok((step as usize, payload))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_round_trip_exactly_and_truncation_is_refused() {
        let mut w = StateWriter::new();
        w.tag(b"TEST");
        w.f64s(&[1.0 / 3.0, -0.0, f64::NAN, f64::MIN_POSITIVE / 4.0]);
        w.bools(&[true, false]);
        w.usize(42);
        let bytes = w.into_bytes();
        let mut r = StateReader::new(&bytes);
        r.tag(b"TEST").unwrap();
        let mut v = [0.0; 4];
        r.f64s_into("v", &mut v).unwrap();
        assert_eq!(v.map(f64::to_bits), [1.0 / 3.0, -0.0, f64::NAN, f64::MIN_POSITIVE / 4.0].map(f64::to_bits));
        let mut b = [false; 2];
        r.bools_into("b", &mut b).unwrap();
        assert_eq!(b, [true, false]);
        assert_eq!(r.usize().unwrap(), 42);
        r.finish().unwrap();
        for cut in 0..bytes.len() {
            let mut r = StateReader::new(&bytes[..cut]);
            let res = r.tag(b"TEST").and_then(|_| r.f64s_into("v", &mut v)).and_then(|_| r.bools_into("b", &mut b)).and_then(|_| r.usize().map(|_| ()));
            assert!(matches!(res, Err(CoreError::Config { ref field, .. }) if field == "resume"), "cut at {cut}");
        }
    }

    #[test]
    fn header_checks() {
        let c = encode(7, 3, 10, b"abc");
        assert_eq!(decode(&c, 7, 10).unwrap(), (3, &b"abc"[..]));
        for bad in [decode(&c, 8, 10), decode(&c, 7, 11), decode(&c[..c.len() - 1], 7, 10), decode(b"garbage", 7, 10)] {
            assert!(matches!(bad, Err(CoreError::Config { ref field, .. }) if field == "resume"));
        }
        let mut flipped = c.clone();
        *flipped.last_mut().unwrap() ^= 1;
        assert!(decode(&flipped, 7, 10).is_err());
    }
}
