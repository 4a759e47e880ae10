//! The sample cache: one versioned binary file per generation key, named by the SHA-256 of
//! the key's canonical JSON. The file repeats the key, so a stale or colliding file is
//! recognised and regenerated; floats are stored as their exact bits, so a hit rebuilds the
//! very state a fresh generation hands to the collapse.

use super::sample::{Sample, SampleBody, SettleReport};
use crate::codec::{Reader, Writer, write_atomically};
use sha2::{Digest, Sha256};
use std::io;
use std::path::{Path, PathBuf};

/// Bump when the layout below or anything that changes a generated sample changes.
/// 2: large worlds (8,192 bodies and more) renumber their bodies in slabs, not in Morton
/// order, which changes the bits of their generation. 3: the generation's largest overlap
/// and energy-balance error are kept.
pub const FORMAT_VERSION: u32 = 3;
const MAGIC: &[u8; 8] = b"AORSMPL\0";

/// Hex SHA-256 of the key (with the format version mixed in).
pub fn key_hash(key_json: &str) -> String {
    let mut h = Sha256::new();
    h.update(FORMAT_VERSION.to_le_bytes());
    h.update(key_json.as_bytes());
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// The file a key is stored in.
pub fn path_for(dir: &Path, key_json: &str) -> PathBuf {
    dir.join(format!("sample-{}.bin", &key_hash(key_json)[..32]))
}

/// The cached sample of `key_json`, or `None` when absent or stale (the reason is logged).
pub fn load(dir: &Path, key_json: &str) -> Option<Sample> {
    let path = path_for(dir, key_json);
    let bytes = std::fs::read(&path).ok()?;
    match decode(&bytes, key_json) {
        Ok(s) => Some(s),
        Err(why) => {
            tracing::warn!("ignoring the sample cache file {}: {why}", path.display());
            None
        }
    }
}

/// Writes the sample (temporary file, then rename: readers never see half a file).
pub fn store(dir: &Path, key_json: &str, sample: &Sample) -> io::Result<PathBuf> {
    let path = path_for(dir, key_json);
    write_atomically(&path, &encode(key_json, sample))?;
    Ok(path)
}

fn encode(key_json: &str, s: &Sample) -> Vec<u8> {
    let mut w = Writer {
        bytes: Vec::with_capacity(64 + key_json.len() + s.bodies.len() * (4 + 8 * 13)),
    };
    w.header(MAGIC, FORMAT_VERSION);
    w.blob(key_json.as_bytes());
    let r = &s.settle;
    w.u64(r.steps);
    for v in [
        r.sim_time_s,
        r.ke_ratio,
        r.unbalanced,
        r.peak_overlap,
        r.energy_error,
    ] {
        w.f64(v);
    }
    w.u64(r.generated as u64);
    w.u64(s.bodies.len() as u64);
    for body in &s.bodies {
        w.u32(body.template);
        w.vec3(&body.position);
        body.orientation.iter().for_each(|&c| w.f64(c));
        w.vec3(&body.velocity);
        w.vec3(&body.angular_velocity);
    }
    w.bytes
}

fn decode(bytes: &[u8], key_json: &str) -> Result<Sample, String> {
    let mut r = Reader::new(bytes);
    r.header(MAGIC, FORMAT_VERSION, "a sample file")?;
    if r.blob()? != key_json.as_bytes() {
        return Err("it holds another generation key".into());
    }
    let steps = r.u64()?;
    let (sim_time_s, ke_ratio, unbalanced) = (r.f64()?, r.f64()?, r.f64()?);
    let (peak_overlap, energy_error) = (r.f64()?, r.f64()?);
    let generated = r.u64()? as usize;
    let n = r.count(4 + 8 * 13)?;
    let mut bodies = Vec::with_capacity(n);
    for _ in 0..n {
        bodies.push(SampleBody {
            template: r.u32()?,
            position: r.vec3()?,
            orientation: [r.f64()?, r.f64()?, r.f64()?, r.f64()?],
            velocity: r.vec3()?,
            angular_velocity: r.vec3()?,
        });
    }
    r.finish("the last grain")?;
    Ok(Sample {
        bodies,
        settle: SettleReport {
            steps,
            sim_time_s,
            ke_ratio,
            unbalanced,
            generated,
            peak_overlap,
            energy_error,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn round_trip_keeps_exact_bits_and_rejects_another_key() {
        let sample = Sample {
            bodies: vec![SampleBody {
                template: 0,
                position: Vector3::new(0.1, 1.0 / 3.0, -2e-300),
                orientation: [0.5, -0.5, 0.5, 0.5],
                velocity: Vector3::new(f64::MIN_POSITIVE, 1e-17, -0.0),
                angular_velocity: Vector3::new(std::f64::consts::PI, 0.0, 7.0),
            }],
            settle: SettleReport {
                steps: 12_000,
                sim_time_s: 0.86,
                ke_ratio: 9.9e-7,
                unbalanced: 0.004,
                generated: 3,
                peak_overlap: 0.021,
                energy_error: -3e-4,
            },
        };
        let bytes = encode("{\"k\":1}", &sample);
        let back = decode(&bytes, "{\"k\":1}").unwrap();
        assert_eq!(back, sample);
        assert_eq!(back.bodies[0].velocity.z.to_bits(), (-0.0f64).to_bits());
        assert!(decode(&bytes, "{\"k\":2}").unwrap_err().contains("another"));
        assert!(decode(&bytes[..bytes.len() - 1], "{\"k\":1}").is_err());
    }
}
