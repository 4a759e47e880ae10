//! The shipped campaign files expand to the study's run counts
//! (docs/physics.md#series-of-the-study), the README's quick campaign stays small, and
//! expansion is deterministic.

use aor_campaign::campaign::{Campaign, load};
use aor_campaign::run::WallSpeedFactor;
use aor_campaign::scene::DeviceKind;
use std::collections::BTreeSet;
use std::path::Path;

fn shipped(name: &str) -> Campaign {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("campaigns")
        .join(name);
    load(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_study_series_have_their_run_counts() {
    for (file, runs) in [
        ("clp1.json", 60),
        ("clp2.json", 110),
        ("clp3.json", 120),
        ("clp4.json", 200),
        ("clp5.json", 140),
        ("jgs.json", 200),
    ] {
        let c = shipped(file);
        assert_eq!(c.jobs.len(), runs, "{file}");
        let keys: BTreeSet<_> = c.jobs.iter().map(|j| &j.key).collect();
        assert_eq!(keys.len(), runs, "{file}: every job has its own key");
        let devices: BTreeSet<_> = c.jobs.iter().map(|j| j.job.device.name()).collect();
        assert_eq!(devices.len(), 2, "{file}: both devices");
    }
}

#[test]
fn series_parameters_follow_the_study() {
    let clp2 = shipped("clp2.json");
    let ps = |c: &Campaign, d| c.jobs.iter().filter(|j| j.job.device == d).count();
    assert_eq!(ps(&clp2, DeviceKind::PlaneStrain), 70);
    assert_eq!(ps(&clp2, DeviceKind::Axisymmetric), 40);
    let clp5 = shipped("clp5.json");
    for j in &clp5.jobs {
        let expected = match j.job.device {
            DeviceKind::PlaneStrain => 1e4,
            DeviceKind::Axisymmetric => 10.0,
        };
        assert_eq!(j.job.wall_speed_factor, WallSpeedFactor::Factor(expected));
        assert_eq!(j.job.rho, 10_000.0);
    }
    let n50k = clp5
        .jobs
        .iter()
        .find(|j| j.job.n_part == Some(50_000))
        .unwrap();
    assert!(n50k.params.contains_key("n_part"));
    assert_eq!(clp5.varying, ["device", "n_part"]);
    // Seeds: replicate r of a count policy has seed 1 + r; JGS starts at 1001.
    let seeds: BTreeSet<u64> = shipped("jgs.json").jobs.iter().map(|j| j.seed).collect();
    assert_eq!(seeds.first(), Some(&1001));
    assert_eq!(seeds.last(), Some(&1100));
}

#[test]
fn the_quick_campaign_is_small_and_within_each_device_range() {
    let q = shipped("quick.json");
    assert!(q.jobs.len() <= 24, "{} jobs", q.jobs.len());
    let seeds: BTreeSet<u64> = q.jobs.iter().map(|j| j.seed).collect();
    assert_eq!(seeds.len(), 3);
    for device in [DeviceKind::PlaneStrain, DeviceKind::Axisymmetric] {
        let jobs: Vec<_> = q.jobs.iter().filter(|j| j.job.device == device).collect();
        let sizes: BTreeSet<usize> = jobs.iter().map(|j| j.job.n_part.unwrap()).collect();
        let speeds: BTreeSet<String> = jobs
            .iter()
            .map(|j| j.job.wall_speed_factor.to_string())
            .collect();
        assert_eq!(sizes.len(), 2, "{device:?}");
        assert!(sizes.iter().all(|&n| (100..1000).contains(&n)), "{sizes:?}");
        assert_eq!(speeds.len(), 2, "{device:?}");
        let limit = match device {
            DeviceKind::PlaneStrain => 1e4,
            DeviceKind::Axisymmetric => 10.0,
        };
        for j in jobs {
            let WallSpeedFactor::Factor(f) = j.job.wall_speed_factor else {
                panic!("a factor")
            };
            assert!(f <= limit, "{device:?} factor {f}");
        }
    }
    assert!(q.warnings.is_empty(), "{:?}", q.warnings);
}

#[test]
fn expansion_is_deterministic_and_an_edit_changes_only_its_jobs() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("campaigns/clp3.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let a = aor_campaign::campaign::expand("clp3.json", &text).unwrap();
    let b = aor_campaign::campaign::expand("clp3.json", &text).unwrap();
    let keys = |c: &Campaign| c.jobs.iter().map(|j| j.key.clone()).collect::<Vec<_>>();
    assert_eq!(keys(&a), keys(&b));
    // One wall speed changed: only its 10 jobs get new keys.
    let edited = text.replacen("[1, 10, 100, 1000, 10000]", "[1, 10, 100, 1000, 5000]", 1);
    assert_ne!(edited, text);
    let c = aor_campaign::campaign::expand("clp3.json", &edited).unwrap();
    let before: BTreeSet<String> = keys(&a).into_iter().collect();
    let after: BTreeSet<String> = keys(&c).into_iter().collect();
    assert_eq!(after.difference(&before).count(), 10);
    assert_eq!(before.intersection(&after).count(), 110);
    // The seed is in the job, and each job is a complete job JSON.
    for j in &a.jobs {
        assert_eq!(j.job.seed, j.seed);
        let again = aor_campaign::run::Job::from_json(&j.job_json).unwrap();
        assert_eq!(again, j.job);
    }
}

#[test]
fn every_shipped_campaign_file_loads() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("campaigns");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("campaigns/") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "json") {
            let c = load(&path).unwrap_or_else(|e| panic!("{e}"));
            assert!(!c.jobs.is_empty(), "{}", path.display());
            n += 1;
        }
    }
    assert!(n >= 11, "only {n} campaign files");
}

#[test]
fn the_yade_comparison_campaign_is_set_as_the_yade_script() {
    let c = shipped("yade-compare.json");
    assert_eq!(c.jobs.len(), 10);
    for j in &c.jobs {
        assert_eq!(j.job.n_part, Some(2150));
        assert_eq!(j.job.wall_speed_factor, WallSpeedFactor::Instant);
        assert_eq!(j.job.dt_fraction, Some(0.306));
        assert_eq!(
            j.job.contact.damping,
            aor_campaign::dem::DampingRecipe::Ratio
        );
    }
}

#[test]
fn the_potential_particle_series_have_their_run_counts() {
    // docs/physics.md#series-of-the-study: PP1 90 runs (sets A, B, C x 30 seeds), PP-CLP 60
    // (two models x 30); the potential JGS variant 20 seeds per device.
    for (file, runs) in [("pp1.json", 90), ("pp-clp.json", 60), ("jgs-pp.json", 40)] {
        let c = shipped(file);
        assert_eq!(c.jobs.len(), runs, "{file}");
        let keys: BTreeSet<_> = c.jobs.iter().map(|j| &j.key).collect();
        assert_eq!(keys.len(), runs, "{file}: every job has its own key");
    }
    let models: BTreeSet<_> = shipped("pp-clp.json")
        .jobs
        .iter()
        .map(|j| format!("{:?}", j.job.model))
        .collect();
    assert_eq!(models.len(), 2, "pp-clp compares both shape models");
}
