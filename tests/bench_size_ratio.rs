//! `bench kernel --size-ratio`: the polydisperse packings. At ratio 1 the packing is the
//! study's one-size packing bit for bit (its state, its saved file's key and name); at ratio
//! 2 the two classes hold equal masses and the small grain is half the large one's size; a
//! ratio below 1 or not finite is refused, naming the flag and the value.

use aor_campaign::bench::kernel_rounds::settled_packing_sized;
use aor_campaign::bench::packings::{key_json, load, path_for, store};
use aor_campaign::bench::{
    Settle, box_of_sized, class_counts, dense_packing, dense_packing_sized, fill_packing,
    mixed_packing_box, packing_box, size_ratio_error,
};
use aor_campaign::scene::grain::Model;
use sha2::{Digest, Sha256};
use std::process::Command;

/// A short settling: damped to 1e-2 of the peak or 0.4 s, then 0.1 s undamped at most.
const SHORT: Settle = Settle {
    ke_ratio: 1e-2,
    max_time_s: 0.4,
    rest_ratio: 1e-3,
    rest_max_time_s: 0.1,
};

fn sha256(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The saved state of 200 grains, seed 3, settled by [`SHORT`], as the one-size packing gave
/// it before there were size ratios (7,500 steps).
const ONE_SIZE_200: &str = "2447a4f08c80803fd3af811018f650427d3dc50eae50763027c789ebe98bafa5";

#[test]
fn ratio_1_is_the_one_size_packing_bit_for_bit() {
    let sized = dense_packing_sized(200, 3, 1.0, SHORT, |_, _, _| {}).unwrap();
    let plain = dense_packing(200, 3, SHORT, |_, _, _| {}).unwrap();
    assert_eq!(sized.step_count(), 7500);
    let state = sized.save_state().unwrap();
    assert_eq!(state, plain.save_state().unwrap());
    assert_eq!(sha256(&state), ONE_SIZE_200);
    // The same box: the same params, one template.
    let (a, b) = (mixed_packing_box(200, 3, 1.0), packing_box(200, 3));
    assert_eq!(a.params(), b.params());
    assert_eq!(a.templates().len(), 1);
    assert_eq!(a.walls().len(), b.walls().len());
}

/// The saved packing's key and file name at ratio 1 are those of the files saved before
/// (the one `bench kernel --sizes 2150 --packings DIR` saved with the default settling).
#[test]
fn ratio_1_keeps_the_saved_packings_key_and_name() {
    let settle = Settle::default();
    let key = key_json(Model::Clump, 2150, 1, 1.0, &settle);
    assert_eq!(
        key,
        r#"{"grains":2150,"seed":1,"settle":{"ke_ratio":0.0001,"max_time_s":3.0,"rest_max_time_s":2.5,"rest_ratio":1e-6}}"#
    );
    let name = path_for(
        std::path::Path::new("d"),
        Model::Clump,
        2150,
        1,
        1.0,
        &settle,
    );
    assert_eq!(
        name,
        std::path::Path::new("d/packing-2150-seed1-39f4b2a987623e7a.bin")
    );
    let two = key_json(Model::Clump, 2150, 1, 2.0, &settle);
    assert!(two.contains(r#""size_ratio":2.0"#), "{two}");
    let two_name = path_for(
        std::path::Path::new("d"),
        Model::Clump,
        2150,
        1,
        2.0,
        &settle,
    );
    let two_name = two_name.to_string_lossy();
    assert!(
        two_name.starts_with("d/packing-2150-ratio2-seed1-"),
        "{two_name}"
    );
}

/// Each class's mass is half the total within one large grain's mass, the small grain's
/// diameter half the large one's, `R^3` small grains to a large one.
#[test]
fn ratio_2_has_equal_mass_fractions_and_half_size_grains() {
    let n = 200;
    let mut w = box_of_sized(Model::Clump, n, 1, 2.0);
    fill_packing(&mut w, n, 1, 2.0);
    let t = w.templates();
    assert_eq!(t.len(), 2);
    assert_eq!(t[1].bounding_radius, 0.5 * t[0].bounding_radius);
    for (small, large) in t[1].members.iter().zip(&t[0].members) {
        assert_eq!(small.radius, 0.5 * large.radius);
        assert_eq!(small.offset, 0.5 * large.offset);
    }
    assert!((t[1].volume / t[0].volume - 0.125).abs() < 1e-12);
    let b = w.bodies();
    assert_eq!(b.mass.len(), n);
    let mass_of = |class: u32| -> f64 {
        (b.template.iter().zip(&b.mass))
            .filter(|(t, _)| **t == class)
            .map(|(_, m)| m)
            .sum()
    };
    let count_of = |class: u32| b.template.iter().filter(|t| **t == class).count();
    let (large, small) = (mass_of(0), mass_of(1));
    let total = large + small;
    let grain = b.mass[b.template.iter().position(|t| *t == 0).unwrap()];
    assert!((large - 0.5 * total).abs() <= grain, "{large} of {total}");
    assert!((small - 0.5 * total).abs() <= grain, "{small} of {total}");
    assert_eq!([count_of(0), count_of(1)], class_counts(n, 2.0));
    assert_eq!(class_counts(n, 2.0), [22, 178]);
    // The classes are mixed through the lattice, not in two layers.
    let first_half_small = b.template[..n / 2].iter().filter(|t| **t == 1).count();
    assert!((70..=108).contains(&first_half_small), "{first_half_small}");
    // Other ratios and sizes: each class within one large grain's mass of half.
    for (n, ratio) in [(200, 1.5), (200, 3.0), (2150, 4.0), (57, 2.5)] {
        let [l, s] = class_counts(n, ratio);
        assert_eq!(l + s, n);
        let (ml, ms) = (l as f64, s as f64 / ratio.powi(3));
        assert!(
            (ml - 0.5 * (ml + ms)).abs() <= 1.0,
            "{n} at {ratio}: {l}, {s}"
        );
    }
}

/// A packing at ratio 2 settles, saves and loads as it was (its own key and file).
#[test]
fn a_ratio_2_packing_settles_and_loads_as_saved() {
    let dir = std::env::temp_dir().join(format!("aor-size-ratio-{}", std::process::id()));
    let settle = Settle {
        max_time_s: 0.3,
        rest_max_time_s: 0.0,
        ..SHORT
    };
    let mut settled = dense_packing_sized(120, 2, 2.0, settle, |_, _, _| {}).unwrap();
    assert_eq!(settled.bodies().mass.len(), 120);
    store(&dir, Model::Clump, 120, 2, 2.0, &settle, &settled).unwrap();
    assert!(
        load(&dir, Model::Clump, 120, 2, 1.0, &settle)
            .unwrap()
            .is_none()
    );
    let mut loaded = load(&dir, Model::Clump, 120, 2, 2.0, &settle)
        .unwrap()
        .expect("saved");
    assert_eq!(loaded.params(), settled.params());
    settled.run(100).unwrap();
    loaded.run(100).unwrap();
    assert_eq!(loaded.bodies().position, settled.bodies().position);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_size_ratios_are_refused_naming_the_flag_and_value() {
    for bad in [0.5, 0.0, -2.0, f64::NAN, f64::INFINITY] {
        let why = size_ratio_error(bad).expect("refused");
        assert!(
            why.contains("--size-ratio") && why.contains(&bad.to_string()),
            "{why}"
        );
        let err = settled_packing_sized(Model::Clump, 50, bad, SHORT, None)
            .err()
            .expect("refused")
            .to_string();
        assert!(err.contains("--size-ratio"), "{err}");
    }
    for ok in [1.0, 1.5, 4.0] {
        assert_eq!(size_ratio_error(ok), None);
    }
    for bad in ["0.5", "nan", "inf", "-1", "two", "1,0.9"] {
        let out = Command::new(env!("CARGO_BIN_EXE_aor-campaign"))
            .args([
                "bench",
                "kernel",
                "--sizes",
                "50",
                &format!("--size-ratio={bad}"),
            ])
            .output()
            .expect("the binary runs");
        assert!(!out.status.success(), "{bad} accepted");
        let err = String::from_utf8_lossy(&out.stderr);
        let value = bad.rsplit(',').next().unwrap();
        assert!(
            err.contains("--size-ratio") && err.contains(value),
            "{bad}: {err}"
        );
    }
}
