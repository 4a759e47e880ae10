//! Every shipped campaign file's jobs keep their keys: the SHA-256 of each file's job keys
//! and sample keys, in the jobs' order, is pinned in `tests/campaign_keys/pins.json`. A new
//! job field left out of the canonical JSON at its default passes; one that leaks into the
//! key fails here. A new campaign file is pinned with
//!
//!     AOR_UPDATE_KEYS=1 cargo test --release --test campaign_keys

use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::Path;

#[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
struct Pin {
    jobs: usize,
    sha256: String,
}

#[test]
fn every_shipped_campaign_keeps_its_job_keys() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let pins_path = root.join("tests/campaign_keys/pins.json");
    let mut pins: BTreeMap<String, Pin> =
        serde_json::from_str(&std::fs::read_to_string(&pins_path).unwrap()).unwrap();
    let update = std::env::var_os("AOR_UPDATE_KEYS").is_some_and(|v| v == "1");
    let mut unpinned = Vec::new();
    let mut files: Vec<_> = std::fs::read_dir(root.join("campaigns"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    for path in files {
        let c = aor_campaign::campaign::load(&path).unwrap();
        let mut h = Sha256::new();
        for j in &c.jobs {
            h.update(format!("{} {}\n", j.key, j.sample_key).as_bytes());
        }
        let got = Pin {
            jobs: c.jobs.len(),
            sha256: h.finalize().iter().map(|b| format!("{b:02x}")).collect(),
        };
        match pins.get(&c.name) {
            Some(pin) if !update => assert_eq!(&got, pin, "{}: the job keys moved", c.name),
            Some(_) => {}
            None if update => {}
            None => unpinned.push(c.name.clone()),
        }
        if update {
            pins.entry(c.name.clone()).or_insert(got);
        }
    }
    if update {
        std::fs::write(
            &pins_path,
            serde_json::to_string_pretty(&pins).unwrap() + "\n",
        )
        .unwrap();
    }
    assert!(
        unpinned.is_empty(),
        "campaign files without a key pin: {unpinned:?} (AOR_UPDATE_KEYS=1 adds them)"
    );
}
