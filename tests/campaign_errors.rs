//! A bad campaign file gives an error naming the file, the JSON path and what was expected,
//! and nothing is written to the database.

mod campaign_support;

use aor_campaign::campaign::expand;
use aor_campaign::store::Store;
use campaign_support::{TINY, run, stderr, temp_dir, write_campaign};

fn error_of(text: &str) -> String {
    expand("campaigns/x.json", text).unwrap_err().to_string()
}

#[test]
fn a_negative_grain_count_names_its_place_and_nothing_is_written() {
    let dir = temp_dir("bad-file");
    let bad = TINY.replace("[30, 40]", "[30, -10]");
    let file = write_campaign(&dir, "bad.json", &bad);
    let db = dir.join("aor.sqlite");
    let out = run(&[
        "submit",
        file.to_str().unwrap(),
        "--db",
        db.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains(&format!(
            "{}: vary[0].values[1]: n_part must be a positive integer, got -10",
            file.display()
        )),
        "{}",
        stderr(&out)
    );
    assert!(!db.exists(), "a bad file creates no database");
    // With a database already there, nothing is added to it either.
    let good = write_campaign(&dir, "good.json", TINY);
    let ok = run(&[
        "submit",
        good.to_str().unwrap(),
        "--db",
        db.to_str().unwrap(),
        "--no-run",
    ]);
    assert!(ok.status.success(), "{}", stderr(&ok));
    let renamed = bad.replace("\"tiny\"", "\"tiny-bad\"");
    let file = write_campaign(&dir, "bad2.json", &renamed);
    let out = run(&[
        "submit",
        file.to_str().unwrap(),
        "--db",
        db.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let store = Store::open(&db).unwrap();
    assert_eq!(store.campaigns().unwrap().len(), 1);
    assert_eq!(store.consistency().unwrap(), (8, 0, 0));
}

#[test]
fn each_kind_of_mistake_is_named_where_it_is() {
    let cases = [
        (
            TINY.replace("\"seeds\": 2", "\"seeds\": 2, \"color\": 1"),
            "unknown field `color`",
        ),
        (
            TINY.replace("\"rho\": 10000", "\"rho\": 10000, \"n_prt\": 5"),
            "base: unknown field `n_prt`",
        ),
        (
            TINY.replace("[\"instant\", 10000]", "[\"instant\", \"fast\"]"),
            "vary[1].values[1]: wall_speed_factor must be a number or \"instant\", got \"fast\"",
        ),
        (
            TINY.replace("[30, 40]", "[-1, 40]")
                .replace("\"n_part\"", "\"contact.kn\""),
            "vary[0].values[0]: contact.kn must lie in [1e-3, 1e12] N/m, got -1.0",
        ),
        (
            TINY.replace("\"seeds\": 2", "\"seeds\": [1, 1]"),
            "seeds: seeds: a seed is listed twice",
        ),
        (
            TINY.replace("\"seeds\": 2", "\"seeds\": 100000000000"),
            "seeds: seeds: a count of 100000000000 is above the 100000 seeds a campaign may have",
        ),
        (
            TINY.replace(
                "\"seeds\": 2",
                "\"seeds\": {\"count\": 2, \"first\": 18446744073709551615}",
            ),
            "seeds: seeds: 2 seeds from 18446744073709551615 pass the largest seed",
        ),
        (
            TINY.replace(
                "{ \"param\": \"n_part\", \"values\": [30, 40] }",
                "{ \"params\": [\"n_part\", \"rho\"], \"values\": [[30, 1000], [40]] }",
            ),
            "vary[0].values[1]: expected a list of 2 values (n_part, rho), got [40]",
        ),
        (
            TINY.replace(
                "{ \"param\": \"n_part\", \"values\": [30, 40] }",
                "{ \"param\": \"n_part\", \"per_device\": { \"axisymmetric\": [30] } }",
            ),
            "vary[0].per_device: no values for the plane-strain device",
        ),
        (
            TINY.replace("\"rho\": 10000", "\"rho\": 10000, \"seed\": 4"),
            "base.seed: seeds come from the campaign's \"seeds\"",
        ),
        (
            TINY.replace(
                "\"seeds\": 2",
                "\"seeds\": 2, \"device_overrides\": { \"plane-strain\": { \"n_part\": 50 } }",
            ),
            "device_overrides.plane-strain.n_part: n_part also varies in vary[0]",
        ),
    ];
    for (text, expected) in cases {
        let e = error_of(&text);
        assert!(e.starts_with("campaigns/x.json: "), "{e}");
        assert!(e.contains(expected), "expected {expected:?} in {e:?}");
    }
}
