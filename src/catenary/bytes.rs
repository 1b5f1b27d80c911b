//! The little-endian byte form a built model is cached in: counts and indices as u64, each array
//! preceded by its length. Reading never panics: truncated bytes and implausible counts are
//! errors.

/// Bytes being written.
#[derive(Default)]
pub struct Writer {
    pub buf: Vec<u8>,
}

impl Writer {
    pub fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64s(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        self.buf.reserve(8 * v.len());
        for x in v {
            self.buf.extend_from_slice(&x.to_le_bytes());
        }
    }
    pub fn usizes(&mut self, v: &[usize]) {
        self.u64(v.len() as u64);
        self.buf.reserve(8 * v.len());
        for &x in v {
            self.buf.extend_from_slice(&(x as u64).to_le_bytes());
        }
    }
}

/// Bytes being read back.
pub struct Reader<'a> {
    b: &'a [u8],
    pub pos: usize,
}

impl<'a> Reader<'a> {
    pub fn new(b: &'a [u8]) -> Self {
        Reader { b, pos: 0 }
    }
    /// Whether every byte has been read.
    pub fn finished(&self) -> bool {
        self.pos == self.b.len()
    }
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.b.len()).ok_or("model bytes are truncated")?;
        let s = &self.b[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    pub fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().expect("8 bytes")))
    }
    /// A count or index no larger than `max`.
    pub fn len(&mut self, max: usize) -> Result<usize, String> {
        let v = self.u64()?;
        usize::try_from(v).ok().filter(|&n| n <= max).ok_or_else(|| format!("implausible count {v} in the model bytes"))
    }
    pub fn f64s(&mut self) -> Result<Vec<f64>, String> {
        let n = self.len((self.b.len() - self.pos) / 8)?;
        let raw = self.take(8 * n)?;
        Ok(raw.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes"))).collect())
    }
    /// An array of indices, each below `bound`.
    pub fn usizes(&mut self, bound: usize) -> Result<Vec<usize>, String> {
        let n = self.len((self.b.len() - self.pos) / 8)?;
        (0..n)
            .map(|_| {
                let v = self.u64()?;
                usize::try_from(v).ok().filter(|&i| i < bound).ok_or_else(|| format!("index {v} in the model bytes, not below {bound}"))
            })
            .collect()
    }
}
