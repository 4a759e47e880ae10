//! Settled packings kept on disk (`bench kernel --packings DIR`): a packing of the same size,
//! seed and settling saved by an earlier run is restored instead of settled again (12–19
//! minutes for 50,000 grains), so that two builds of the program can time the very same
//! packing, one after the other. The file holds its key (checked on loading: a stale or
//! colliding file is settled again) and the world's state (`dem::world::saved`). A packing
//! of potential particles (`bench models`) has the model in its key and its name, and a
//! polydisperse packing (`bench kernel --size-ratio`) its size ratio.

use super::{Settle, box_of_sized};
use crate::codec::{Reader, Writer, write_atomically};
use crate::dem::World;
use crate::scene::grain::Model;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"AORPACK\0";

/// The packing's identity: what [`super::dense_packing_sized`] builds it from (a clump
/// packing's key has no model, and one of a single size no size ratio: the files saved
/// before there were two stay valid).
pub fn key_json(model: Model, n: usize, seed: u64, ratio: f64, settle: &Settle) -> String {
    let mut key = serde_json::json!({
        "grains": n,
        "seed": seed,
        "settle": {
            "ke_ratio": settle.ke_ratio,
            "max_time_s": settle.max_time_s,
            "rest_ratio": settle.rest_ratio,
            "rest_max_time_s": settle.rest_max_time_s,
        },
    });
    if model != Model::Clump {
        key["model"] = model.name().into();
    }
    if ratio != 1.0 {
        key["size_ratio"] = ratio.into();
    }
    key.to_string()
}

/// The file a packing is kept in.
pub fn path_for(
    dir: &Path,
    model: Model,
    n: usize,
    seed: u64,
    ratio: f64,
    settle: &Settle,
) -> PathBuf {
    let hash = Sha256::digest(key_json(model, n, seed, ratio, settle).as_bytes());
    let short: String = hash[..8].iter().map(|b| format!("{b:02x}")).collect();
    let kind = match model {
        Model::Clump => String::new(),
        other => format!("{}-", other.name()),
    };
    let sizes = if ratio == 1.0 {
        String::new()
    } else {
        format!("ratio{ratio}-")
    };
    dir.join(format!("packing-{kind}{n}-{sizes}seed{seed}-{short}.bin"))
}

/// The saved packing, or `None` when there is none; a file that holds another key or
/// cannot be read is the error (its path and why), for the caller to settle again.
pub fn load(
    dir: &Path,
    model: Model,
    n: usize,
    seed: u64,
    ratio: f64,
    settle: &Settle,
) -> Result<Option<World>, String> {
    let path = path_for(dir, model, n, seed, ratio, settle);
    let Ok(bytes) = std::fs::read(&path) else {
        return Ok(None);
    };
    let in_file = |why: String| format!("{}: {why}", path.display());
    let mut r = Reader::new(&bytes);
    if r.take(8).map_err(in_file)? != MAGIC {
        return Err(in_file("not a saved packing".into()));
    }
    if r.blob().map_err(in_file)? != key_json(model, n, seed, ratio, settle).as_bytes() {
        return Err(in_file("it holds another packing".into()));
    }
    let mut w = box_of_sized(model, n, seed, ratio);
    // Saved after the settling, which ends without local damping.
    w.set_local_damping(0.0);
    w.restore_state(r.rest()).map_err(in_file)?;
    Ok(Some(w))
}

/// Saves a settled packing; returns its file.
pub fn store(
    dir: &Path,
    model: Model,
    n: usize,
    seed: u64,
    ratio: f64,
    settle: &Settle,
    w: &World,
) -> anyhow::Result<PathBuf> {
    let path = path_for(dir, model, n, seed, ratio, settle);
    let mut out = Writer::default();
    out.bytes.extend_from_slice(MAGIC);
    out.blob(key_json(model, n, seed, ratio, settle).as_bytes());
    out.bytes
        .extend_from_slice(&w.save_state().map_err(anyhow::Error::msg)?);
    write_atomically(&path, &out.bytes)?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    const CLUMP: Model = Model::Clump;

    /// A short settling of 150 grains, saved and loaded: the same bodies, the same contacts,
    /// and the next 200 steps bit for bit; another settling is another file.
    #[test]
    fn a_saved_packing_loads_as_it_was_settled() {
        let dir = std::env::temp_dir().join(format!("aor-packings-{}", std::process::id()));
        let settle = Settle {
            ke_ratio: 1e-2,
            max_time_s: 0.4,
            rest_ratio: 1e-3,
            rest_max_time_s: 0.0,
        };
        assert!(load(&dir, CLUMP, 150, 2, 1.0, &settle).unwrap().is_none());
        let mut settled = super::super::dense_packing(150, 2, settle, |_, _, _| {}).unwrap();
        store(&dir, CLUMP, 150, 2, 1.0, &settle, &settled).unwrap();
        let mut loaded = load(&dir, CLUMP, 150, 2, 1.0, &settle)
            .unwrap()
            .expect("saved");
        assert_eq!(loaded.params(), settled.params());
        assert_eq!(loaded.contacts().count(), settled.contacts().count());
        settled.run(200).unwrap();
        loaded.run(200).unwrap();
        assert_eq!(loaded.bodies().position, settled.bodies().position);
        assert_eq!(loaded.bodies().velocity, settled.bodies().velocity);
        let other = Settle {
            max_time_s: 0.5,
            ..settle
        };
        assert!(load(&dir, CLUMP, 150, 2, 1.0, &other).unwrap().is_none());
        // A file under the right name holding another key is named, not trusted.
        std::fs::copy(
            path_for(&dir, CLUMP, 150, 2, 1.0, &settle),
            path_for(&dir, CLUMP, 150, 2, 1.0, &other),
        )
        .unwrap();
        let why = load(&dir, CLUMP, 150, 2, 1.0, &other)
            .err()
            .expect("a stale file refused");
        assert!(why.contains("another packing"), "{why}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
