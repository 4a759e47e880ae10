//! Exact little-endian encoding for the files the program keeps between runs (the sample
//! cache, saved worlds): floats as their bits, so that what is read back is the very state
//! that was written; and the write that readers never see half done.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Appends values to a byte buffer.
#[derive(Default)]
pub struct Writer {
    pub bytes: Vec<u8>,
}

impl Writer {
    pub fn u32(&mut self, v: u32) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u64(&mut self, v: u64) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    pub fn vec3(&mut self, v: &Vector3<f64>) {
        v.iter().for_each(|&c| self.f64(c));
    }
    /// As nalgebra's coordinates, `(i, j, k, w)`.
    pub fn quat(&mut self, q: &UnitQuaternion<f64>) {
        q.coords.iter().for_each(|&c| self.f64(c));
    }
    /// A file's header: its magic bytes and its format version.
    pub fn header(&mut self, magic: &[u8; 8], version: u32) {
        self.bytes.extend_from_slice(magic);
        self.u32(version);
    }
    /// A length-prefixed byte string.
    pub fn blob(&mut self, b: &[u8]) {
        self.u64(b.len() as u64);
        self.bytes.extend_from_slice(b);
    }
}

/// Reads values back in the order they were written; every read names truncation.
pub struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes, at: 0 }
    }
    pub fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or("the file is truncated")?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }
    pub fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().expect("4 bytes"),
        ))
    }
    pub fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    pub fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
    pub fn vec3(&mut self) -> Result<Vector3<f64>, String> {
        Ok(Vector3::new(self.f64()?, self.f64()?, self.f64()?))
    }
    /// The quaternion [`Writer::quat`] wrote, bit for bit (not normalised again).
    pub fn quat(&mut self) -> Result<UnitQuaternion<f64>, String> {
        let (i, j, k, w) = (self.f64()?, self.f64()?, self.f64()?, self.f64()?);
        Ok(UnitQuaternion::new_unchecked(Quaternion::new(w, i, j, k)))
    }
    /// Checks the header [`Writer::header`] wrote: `what` names the kind of file in the
    /// errors ("not a sample file").
    pub fn header(&mut self, magic: &[u8; 8], version: u32, what: &str) -> Result<(), String> {
        if self.take(8)? != magic {
            return Err(format!("not {what}"));
        }
        let found = self.u32()?;
        if found != version {
            return Err(format!(
                "{what} of format version {found}; this program reads {version}"
            ));
        }
        Ok(())
    }
    /// A length-prefixed byte string.
    pub fn blob(&mut self) -> Result<&'a [u8], String> {
        let n = self.u64()?;
        self.take(usize::try_from(n).map_err(|_| "the file is truncated")?)
    }
    /// A count of items of at least `item_bytes` each, checked against what is left, so that
    /// a corrupt count cannot ask for a huge allocation.
    pub fn count(&mut self, item_bytes: usize) -> Result<usize, String> {
        let n = self.u64()?;
        let left = (self.bytes.len() - self.at) / item_bytes.max(1);
        match usize::try_from(n) {
            Ok(n) if n <= left => Ok(n),
            _ => Err(format!("a count of {n} items is more than the file holds")),
        }
    }
    /// Everything not read yet.
    pub fn rest(&mut self) -> &'a [u8] {
        let s = &self.bytes[self.at..];
        self.at = self.bytes.len();
        s
    }
    /// Fails unless every byte was read.
    pub fn finish(&self, what: &str) -> Result<(), String> {
        if self.at == self.bytes.len() {
            Ok(())
        } else {
            Err(format!("trailing bytes after {what}"))
        }
    }
}

/// Moves `file` into `dir` (created if needed) under its own name, or with `.1`, `.2`, ...
/// appended when that is taken; returns the new path.
pub fn move_into(file: &Path, dir: &Path) -> std::io::Result<PathBuf> {
    std::fs::create_dir_all(dir)?;
    let name = file.file_name().unwrap_or_default().to_string_lossy();
    let mut target = dir.join(&*name);
    let mut n = 0;
    while target.exists() {
        n += 1;
        target = dir.join(format!("{name}.{n}"));
    }
    std::fs::rename(file, &target)?;
    Ok(target)
}

/// The `.why` file beside a file that [`move_into`] moved: its whole name and `.why`
/// (`KEY.ckpt.why`, `KEY.ckpt.1.why`), so that a name set aside twice keeps each reason.
pub fn why_path(moved: &Path) -> PathBuf {
    let mut name = moved.file_name().unwrap_or_default().to_os_string();
    name.push(".why");
    moved.with_file_name(name)
}

/// A float kept in JSON as its bits (`#[serde(with = "crate::codec::f64_bits")]`): exact,
/// and infinities and NaN survive, which JSON numbers cannot hold.
pub mod f64_bits {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u64(v.to_bits())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        u64::deserialize(d).map(f64::from_bits)
    }
}

/// Writes `bytes` to `path` through a temporary file and a rename, so that a reader (or a
/// crash) never sees half a file. The temporary name is unique per process and per write:
/// two workers of one pool may write the same file.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    static WRITES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = WRITES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = path.with_extension(format!("tmp{}-{n}", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_come_back_bit_for_bit_and_truncation_is_named() {
        let mut w = Writer::default();
        w.u32(7);
        w.f64(-0.0);
        w.vec3(&Vector3::new(1.0 / 3.0, f64::MIN_POSITIVE, -2e-300));
        w.blob(b"key");
        let mut r = Reader::new(&w.bytes);
        assert_eq!(r.u32().unwrap(), 7);
        assert_eq!(r.f64().unwrap().to_bits(), (-0.0f64).to_bits());
        assert_eq!(
            r.vec3().unwrap(),
            Vector3::new(1.0 / 3.0, f64::MIN_POSITIVE, -2e-300)
        );
        assert_eq!(r.blob().unwrap(), b"key");
        r.finish("the values").unwrap();
        let mut h = Writer::default();
        h.header(b"TESTFILE", 3);
        assert!(
            Reader::new(&h.bytes)
                .header(b"TESTFILE", 3, "a test file")
                .is_ok()
        );
        let why = Reader::new(&h.bytes).header(b"TESTFILE", 4, "a test file");
        assert!(why.unwrap_err().contains("format version 3"));
        let why = Reader::new(&h.bytes).header(b"OTHERFIL", 3, "a test file");
        assert_eq!(why.unwrap_err(), "not a test file");
        let mut short = Reader::new(&w.bytes[..6]);
        short.u32().unwrap();
        assert!(short.f64().unwrap_err().contains("truncated"));
        let mut huge = Reader::new(&[255u8; 8]);
        assert!(
            huge.count(1)
                .unwrap_err()
                .contains("more than the file holds")
        );
    }
}
