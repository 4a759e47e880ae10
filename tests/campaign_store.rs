//! The store: submitting twice adds no job; leases of a dead or silent worker are
//! reclaimed; only the lease holder records a result, and a result comes with `done`.

mod campaign_support;

use aor_campaign::campaign::expand;
use aor_campaign::store::{Claim, ClaimedJob, Owner, Store};
use campaign_support::{TINY, temp_dir};

fn claimed(store: &mut Store, owner: &Owner) -> ClaimedJob {
    match store.claim(owner, Some("tiny"), &[]).unwrap() {
        Claim::Job(j) => *j,
        other => panic!("expected a job, got {other:?}"),
    }
}

/// An owner on this host whose process has exited.
fn dead_owner() -> Owner {
    let mut child = std::process::Command::new("true").spawn().unwrap();
    let pid = child.id();
    child.wait().unwrap();
    Owner {
        pid,
        ..Owner::this_process()
    }
}

#[test]
fn submitting_twice_adds_no_job_and_an_edit_adds_only_its_jobs() {
    let dir = temp_dir("store-twice");
    let mut store = Store::open(&dir.join("aor.sqlite")).unwrap();
    let campaign = expand("tiny.json", TINY).unwrap();
    let first = store
        .register(&campaign.registration(), "tiny.json")
        .unwrap();
    assert_eq!((first.added, first.kept), (8, 0));
    let second = store
        .register(&campaign.registration(), "tiny.json")
        .unwrap();
    assert_eq!((second.added, second.kept, second.retired), (0, 8, 0));
    assert_eq!(store.consistency().unwrap().0, 8);
    // One n_part value changed: its 4 jobs are added, the old 4 retired (kept, not run).
    let edited = expand("tiny.json", &TINY.replace("[30, 40]", "[30, 45]")).unwrap();
    let third = store.register(&edited.registration(), "tiny.json").unwrap();
    assert_eq!((third.added, third.kept, third.retired), (4, 4, 4));
    let c = store.counts("tiny").unwrap();
    assert_eq!(c.pending, 8, "only the current jobs count");
    assert_eq!(store.consistency().unwrap().0, 12);
}

/// Jobs are claimed seed by seed: every group's first seed before any group's second, in
/// expansion order within a seed, so that a campaign stopped part way has as many seeds in
/// every group.
#[test]
fn every_groups_first_seed_is_claimed_before_any_second() {
    let dir = temp_dir("store-order");
    let mut store = Store::open(&dir.join("aor.sqlite")).unwrap();
    let campaign = expand("tiny.json", TINY).unwrap();
    store
        .register(&campaign.registration(), "tiny.json")
        .unwrap();
    let me = Owner::this_process();
    let order: Vec<(usize, usize)> = (0..campaign.jobs.len())
        .map(|_| {
            let key = claimed(&mut store, &me).key;
            let j = campaign.jobs.iter().find(|j| j.key == key).unwrap();
            (j.replicate, j.position)
        })
        .collect();
    let mut expected: Vec<(usize, usize)> = (campaign.jobs.iter())
        .map(|j| (j.replicate, j.position))
        .collect();
    expected.sort();
    assert_eq!(order, expected);
    assert!(
        order.windows(2).any(|w| w[1].1 < w[0].1),
        "the order differs from expansion order: {order:?}"
    );
}

#[test]
fn a_dead_workers_lease_is_reclaimed_at_once_and_a_silent_ones_when_it_expires() {
    let dir = temp_dir("store-lease");
    let db = dir.join("aor.sqlite");
    let mut store = Store::open(&db).unwrap();
    store
        .register(
            &expand("tiny.json", TINY).unwrap().registration(),
            "tiny.json",
        )
        .unwrap();
    let dead = dead_owner();
    let me = Owner::this_process();
    let elsewhere = Owner {
        host: "another-host".into(),
        pid: 1,
        start: 1,
    };
    let a = claimed(&mut store, &dead);
    let b = claimed(&mut store, &me);
    let c = claimed(&mut store, &elsewhere);
    assert_ne!(a.id, b.id);
    assert_eq!(store.counts("tiny").unwrap().running, 3);
    // The dead process's job comes back at once; the live one's and the other host's stay.
    let r = store.reclaim(None).unwrap();
    assert_eq!((r.expired, r.dead_owner), (0, 1));
    assert_eq!(store.counts("tiny").unwrap().running, 2);
    // The other host's worker went silent: once its lease expires, it is reclaimed too.
    let raw = rusqlite::Connection::open(&db).unwrap();
    raw.execute("UPDATE jobs SET lease_expires_at = 0 WHERE id = ?1", [c.id])
        .unwrap();
    let r = store.reclaim(None).unwrap();
    assert_eq!((r.expired, r.dead_owner), (1, 0));
    assert_eq!(store.counts("tiny").unwrap().running, 1);
    // A heartbeat renews only the holder's lease.
    assert_eq!(store.heartbeat(&me, &[]).unwrap(), 1);
    assert_eq!(store.heartbeat(&dead, &[]).unwrap(), 0);
    // The reclaimed job is claimed again, with a second attempt.
    let again = claimed(&mut store, &me);
    assert_eq!(again.id, a.id, "the first pending job in campaign order");
    let attempts: i64 = raw
        .query_row("SELECT attempts FROM jobs WHERE id = ?1", [a.id], |r| {
            r.get(0)
        })
        .unwrap();
    assert_eq!(attempts, 2);
}

#[test]
fn an_interrupted_job_keeps_its_progress_and_is_claimed_again() {
    let dir = temp_dir("store-interrupt");
    let db = dir.join("aor.sqlite");
    let mut store = Store::open(&db).unwrap();
    store
        .register(
            &expand("tiny.json", TINY).unwrap().registration(),
            "tiny.json",
        )
        .unwrap();
    let me = Owner::this_process();
    let job = claimed(&mut store, &me);
    // The heartbeat writes the running job's record; only the holder interrupts it.
    store
        .heartbeat(&me, &[(job.id, r#"{"phase":"collapse"}"#.into())])
        .unwrap();
    let raw = rusqlite::Connection::open(&db).unwrap();
    let progress = |raw: &rusqlite::Connection| -> Option<String> {
        raw.query_row("SELECT progress FROM jobs WHERE id = ?1", [job.id], |r| {
            r.get(0)
        })
        .unwrap()
    };
    assert_eq!(progress(&raw).as_deref(), Some(r#"{"phase":"collapse"}"#));
    assert!(
        !store
            .interrupt(job.id, &dead_owner(), "stop", None)
            .unwrap()
    );
    assert!(
        store
            .interrupt(job.id, &me, "stopped at step 9", None)
            .unwrap()
    );
    let c = store.counts("tiny").unwrap();
    assert_eq!((c.interrupted, c.running, c.pending), (1, 0, 7));
    assert_eq!(progress(&raw).as_deref(), Some(r#"{"phase":"collapse"}"#));
    let active = store.active_jobs("tiny").unwrap();
    assert_eq!(active.len(), 1);
    assert_eq!(active[0].state, "interrupted");
    // It is claimed like a pending one, in campaign order: first.
    let again = claimed(&mut store, &me);
    assert_eq!(again.id, job.id);
    assert_eq!(progress(&raw), None, "a new run starts a new record");
}

#[test]
fn a_database_of_the_earlier_schema_migrates_with_its_rows() {
    let dir = temp_dir("store-migrate");
    let db = dir.join("aor.sqlite");
    {
        // The schema before checkpoints, with a campaign, a job and its result.
        let mut conn = rusqlite::Connection::open(&db).unwrap();
        let earlier = [
            include_str!("../migrations/0001_init.sql"),
            include_str!("../migrations/0002_slurm.sql"),
            include_str!("../migrations/0003_kernel_counters.sql"),
        ];
        migrate(&mut conn, &earlier);
        conn.execute_batch(
            "INSERT INTO campaigns VALUES ('c', '', 'c.json', 'h', '{}', '[]', 0, 0);
             INSERT INTO jobs (id, campaign, key, position, replicate, seed, sample_key, params,
                               job, state, created_at)
                 VALUES (7, 'c', 'k', 0, 0, 1, 's', '{}', '{}', 'done', 0);",
        )
        .unwrap();
    }
    let store = Store::open(&db).unwrap();
    assert_eq!(store.counts("c").unwrap().done, 1);
    let raw = rusqlite::Connection::open(&db).unwrap();
    raw.execute("UPDATE jobs SET state = 'interrupted' WHERE id = 7", [])
        .unwrap();
    assert!(
        raw.execute("UPDATE jobs SET state = 'lost' WHERE id = 7", [])
            .is_err(),
        "the state CHECK holds after the rebuild"
    );
}

#[test]
fn only_the_lease_holder_records_and_the_result_comes_with_done() {
    let dir = temp_dir("store-complete");
    let mut store = Store::open(&dir.join("aor.sqlite")).unwrap();
    store
        .register(
            &expand("tiny.json", TINY).unwrap().registration(),
            "tiny.json",
        )
        .unwrap();
    let me = Owner::this_process();
    let job = claimed(&mut store, &me);
    let parsed = aor_campaign::run::Job::from_json(&job.job_json).unwrap();
    let result = aor_campaign::run::run_job(&parsed, &Default::default()).unwrap();
    let json = serde_json::to_value(&result).unwrap();
    let other = dead_owner();
    assert!(
        !store.complete(job.id, &other, &json).unwrap(),
        "not its lease"
    );
    assert_eq!(store.consistency().unwrap(), (8, 0, 0));
    assert!(store.complete(job.id, &me, &json).unwrap());
    assert!(!store.complete(job.id, &me, &json).unwrap(), "done once");
    assert_eq!(store.consistency().unwrap(), (8, 1, 0));
    let rows = store.job_rows(Some("tiny")).unwrap();
    let row = rows.iter().find(|r| r.id == job.id).unwrap();
    assert_eq!(row.state, "done");
    // Every scalar field of the result has its column, with the result's value.
    for c in aor_campaign::store::columns::scalar_columns() {
        let expected = &json[c];
        let got = &row.result[c];
        let same = match (expected, got) {
            (serde_json::Value::Bool(b), g) => g.as_i64() == Some(i64::from(*b)),
            (e, g) if e.is_number() => e.as_f64() == g.as_f64(),
            (e, g) => e == g,
        };
        assert!(same, "{c}: {expected} vs {got}");
    }
    // Every field of a run result has its column (the job is in the jobs table).
    let columns = aor_campaign::store::columns::result_columns();
    for k in json.as_object().unwrap().keys().filter(|k| *k != "job") {
        assert!(columns.iter().any(|c| c.name == *k), "no column for {k}");
    }
    assert_eq!(row.result["diagnostics"], json["diagnostics"]);
    // A job that could not run is failed with its error, and retried on demand.
    let second = claimed(&mut store, &me);
    assert!(store.fail(second.id, &me, "disk full").unwrap());
    assert_eq!(store.counts("tiny").unwrap().failed, 1);
    assert_eq!(store.retry_failed(Some("tiny")).unwrap(), 1);
    assert_eq!(store.counts("tiny").unwrap().failed, 0);
}

/// The result's declaration, the store's column list and the migrated table agree both
/// ways: every property of the result's JSON Schema is a column of the table, and the table
/// has no other column; the store's list (`src/store/result_columns.json`) is the schema's
/// columns in the table's order, rewritten under `AOR_UPDATE_COLUMNS=1`; and every column is
/// a field of a real result's JSON (those left out while empty are named).
#[test]
fn the_results_table_holds_exactly_the_result_fields() {
    use aor_campaign::store::columns::{Column, columns_from_schema, result_columns};
    let dir = temp_dir("store-columns");
    let db = dir.join("aor.sqlite");
    drop(Store::open(&db).unwrap());
    let conn = rusqlite::Connection::open(&db).unwrap();
    let mut stmt = conn.prepare("PRAGMA table_xinfo(results)").unwrap();
    let bookkeeping = ["job_id", "result_json", "recorded_at", "wall_s_total"];
    let table: Vec<String> = stmt
        .query_map([], |r| r.get::<_, String>(1))
        .unwrap()
        .map(Result::unwrap)
        .filter(|c| !bookkeeping.contains(&c.as_str()))
        .collect();
    let schema = serde_json::to_value(schemars::schema_for!(aor_campaign::run::RunResult)).unwrap();
    let mut derived = columns_from_schema(&schema).unwrap();
    for c in &derived {
        assert!(
            table.contains(&c.name),
            "the result field {} has no column in migrations/",
            c.name
        );
    }
    for t in &table {
        assert!(
            derived.iter().any(|c| c.name == *t),
            "the column {t} of the results table is no field of a run result"
        );
    }
    derived.sort_by_key(|c| table.iter().position(|t| *t == c.name));
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/store/result_columns.json");
    if std::env::var_os("AOR_UPDATE_COLUMNS").is_some_and(|v| v == "1") {
        let lines: Vec<String> = derived
            .iter()
            .map(|c| serde_json::to_string(c).unwrap())
            .collect();
        std::fs::write(&path, format!("[\n{}\n]\n", lines.join(",\n"))).unwrap();
    }
    let kept: Vec<Column> = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(
        kept,
        derived,
        "{} is stale: rewrite it with AOR_UPDATE_COLUMNS=1 cargo test --test campaign_store",
        path.display()
    );
    assert_eq!(
        result_columns(),
        kept.as_slice(),
        "the store's list is the file's"
    );
    // A result of the tiny campaign's first job, with the fields that are skipped while
    // empty filled in.
    let campaign = expand("tiny.json", TINY).unwrap();
    let job = aor_campaign::run::Job::from_json(&campaign.jobs[0].job_json).unwrap();
    let mut result = aor_campaign::run::run_job(&job, &Default::default()).unwrap();
    result.checkpoints_set_aside = vec!["a reason".into()];
    let json = serde_json::to_value(&result).unwrap();
    // Left out while empty: the sleep report, the profile, the size table of a run of one
    // size, and the Rayleigh time of a linear-law run.
    let skipped_while_empty = [
        "sleep",
        "aor_profile",
        "size_ratio",
        "sizes",
        "t_rayleigh_s",
    ];
    for c in result_columns() {
        assert!(
            json.get(&c.name).is_some() || skipped_while_empty.contains(&c.name.as_str()),
            "column {} is no field of a run result",
            c.name
        );
    }
}

/// The tiny calibration under another name.
fn calibration_named(name: &str) -> String {
    campaign_support::TINY_CALIBRATION.replace("\"tiny-cal\"", &format!("{name:?}"))
}

#[test]
fn a_calibration_and_a_campaign_cannot_share_a_name_either_way() {
    use campaign_support::{run, stderr, write_campaign};
    let dir = temp_dir("store-clash");
    let db = dir.join("aor.sqlite");
    let db_s = db.to_str().unwrap();
    let file = write_campaign(&dir, "tiny.json", TINY);
    let out = run(&["submit", file.to_str().unwrap(), "--db", db_s, "--no-run"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let cal = write_campaign(&dir, "cal.json", &calibration_named("tiny"));
    let out = run(&[
        "calibrate",
        cal.to_str().unwrap(),
        "--db",
        db_s,
        "--workers",
        "1",
    ]);
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(
        err.contains(&format!(
            "calibration file {} is named \"tiny\"",
            cal.display()
        )) && err.contains(&format!("the campaign tiny here (from {})", file.display())),
        "{err}"
    );
    let store = Store::open(&db).unwrap();
    assert_eq!(store.consistency().unwrap(), (8, 0, 0), "nothing written");
    let row = &store.campaigns().unwrap()[0];
    assert_eq!(row.file_path, file.display().to_string());
    assert_eq!(store.calibrations().unwrap(), Vec::<String>::new());
    drop(store);

    // The other way: the calibration first, then a campaign file of its name.
    let db2 = dir.join("cal.sqlite");
    let mut store = Store::open(&db2).unwrap();
    let mut runs = expand("cal.json", TINY).unwrap();
    runs.kind = aor_campaign::store::CampaignKind::Calibration;
    store.register(&runs.registration(), "cal.json").unwrap();
    drop(store);
    let out = run(&[
        "submit",
        file.to_str().unwrap(),
        "--db",
        db2.to_str().unwrap(),
        "--no-run",
    ]);
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(
        err.contains(&format!(
            "campaign file {} is named \"tiny\"",
            file.display()
        )) && err.contains("the name of the calibration tiny here (from cal.json)"),
        "{err}"
    );
}

#[test]
fn a_database_that_already_holds_a_clash_is_refused_with_the_way_out() {
    use campaign_support::{run, stderr, write_campaign};
    let dir = temp_dir("store-old-clash");
    for (last, expected_kind) in [("campaign", "clash"), ("calibration", "calibration")] {
        let db = dir.join(format!("{last}.sqlite"));
        let cal_text = calibration_named("tiny");
        {
            // The schema before the kinds were kept apart: a campaign file and a
            // calibration both registered as "tiny", `last` the latest.
            let mut conn = rusqlite::Connection::open(&db).unwrap();
            let earlier = [
                include_str!("../migrations/0001_init.sql"),
                include_str!("../migrations/0002_slurm.sql"),
                include_str!("../migrations/0003_kernel_counters.sql"),
                include_str!("../migrations/0004_checkpoints.sql"),
                include_str!("../migrations/0005_calibrations.sql"),
                include_str!("../migrations/0006_n_side.sql"),
            ];
            migrate(&mut conn, &earlier);
            let content = if last == "campaign" {
                TINY
            } else {
                cal_text.as_str()
            };
            conn.execute(
                "INSERT INTO campaigns VALUES ('tiny', '', 'x.json', 'h', ?1, '[]', 0, 0)",
                [content],
            )
            .unwrap();
            conn.execute(
                "INSERT INTO calibrations VALUES ('tiny', 'cal.json', ?1, 'running', '{}', 0)",
                [&cal_text],
            )
            .unwrap();
        }
        drop(Store::open(&db).unwrap());
        let raw = rusqlite::Connection::open(&db).unwrap();
        let kind: String = raw
            .query_row("SELECT kind FROM campaigns WHERE name = 'tiny'", [], |r| {
                r.get(0)
            })
            .unwrap();
        assert_eq!(kind, expected_kind, "registered last by the {last}");
        let file = write_campaign(&dir, "tiny.json", TINY);
        let out = run(&[
            "submit",
            file.to_str().unwrap(),
            "--db",
            db.to_str().unwrap(),
            "--no-run",
        ]);
        assert!(!out.status.success(), "{last}");
        if last == "campaign" {
            let err = stderr(&out);
            assert!(
                err.contains("already holds the jobs of both a campaign file and a calibration")
                    && err.contains("give the campaign file and the calibration new names")
                    && err.contains("another database (--db)"),
                "{err}"
            );
            let cal = write_campaign(&dir, "cal.json", &cal_text);
            let out = run(&[
                "calibrate",
                cal.to_str().unwrap(),
                "--db",
                db.to_str().unwrap(),
            ]);
            assert!(!out.status.success());
            assert!(
                stderr(&out).contains("already holds the jobs of both"),
                "{}",
                stderr(&out)
            );
        }
        let jobs: i64 = raw
            .query_row("SELECT count(*) FROM jobs", [], |r| r.get(0))
            .unwrap();
        assert_eq!(jobs, 0, "nothing written");
    }
}

#[test]
fn another_programs_sqlite_file_is_refused_as_it_is() {
    use campaign_support::{run, stderr};
    let dir = temp_dir("store-foreign");
    let db = dir.join("other.db");
    {
        let conn = rusqlite::Connection::open(&db).unwrap();
        conn.execute_batch(
            "CREATE TABLE users (id INTEGER PRIMARY KEY, name TEXT);
             INSERT INTO users VALUES (1, 'ann');",
        )
        .unwrap();
    }
    let before = std::fs::read(&db).unwrap();
    for command in ["status", "report", "collect"] {
        let out = run(&[command, "--db", db.to_str().unwrap()]);
        assert!(!out.status.success(), "{command}");
        let err = stderr(&out);
        assert!(
            err.contains("not an aor-campaign database")
                && err.contains("found the table(s) users")
                && err.contains("no table campaigns, jobs, results"),
            "{command}: {err}"
        );
        assert!(err.len() < 600, "{command}: no SQL dumped: {err}");
        assert!(!err.contains("CREATE TABLE"), "{err}");
    }
    assert_eq!(
        std::fs::read(&db).unwrap(),
        before,
        "the file is left as it was"
    );
    let conn = rusqlite::Connection::open(&db).unwrap();
    let mode: String = conn
        .query_row("PRAGMA journal_mode", [], |r| r.get(0))
        .unwrap();
    assert_eq!(mode, "delete", "not switched to WAL");
    // A file that is no SQLite database at all, and a folder.
    let text = dir.join("notes.txt");
    std::fs::write(&text, "x".repeat(4096)).unwrap();
    let err = Store::open(&text).err().unwrap().to_string();
    assert!(err.contains("file is not a database"), "{err}");
    let err = Store::open(&dir).err().unwrap().to_string();
    assert!(err.contains("Is a directory (os error 21)"), "{err}");
}

#[test]
fn a_failed_write_says_what_the_system_said() {
    use campaign_support::{binary, stderr, write_campaign};
    use std::os::unix::process::CommandExt;
    let dir = temp_dir("store-full");
    let db = dir.join("aor.sqlite");
    drop(Store::open(&db).unwrap());
    let file = write_campaign(&dir, "tiny.json", TINY);
    // Files may grow to 40 KB at most (as a full disk would stop them); the write that
    // passes it fails with EFBIG instead of a signal.
    let mut cmd = binary();
    cmd.args([
        "submit",
        file.to_str().unwrap(),
        "--db",
        db.to_str().unwrap(),
        "--no-run",
    ]);
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            let limit = libc::rlimit {
                rlim_cur: 40 * 1024,
                rlim_max: 40 * 1024,
            };
            libc::setrlimit(libc::RLIMIT_FSIZE, &limit);
            Ok(())
        });
    }
    let out = cmd.output().unwrap();
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(
        err.contains("disk I/O error") && err.contains("File too large (os error 27)"),
        "{err}"
    );
}

#[test]
fn an_unwritable_folder_gives_its_reason() {
    use campaign_support::{stderr, write_campaign};
    use std::os::unix::fs::PermissionsExt;
    let dir = temp_dir("store-unwritable");
    std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o755)).unwrap();
    let locked = dir.join("locked");
    std::fs::create_dir(&locked).unwrap();
    let file = write_campaign(&dir, "tiny.json", TINY);
    std::fs::set_permissions(&file, std::fs::Permissions::from_mode(0o644)).unwrap();
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o555)).unwrap();
    // As root every folder is writable: the program then runs as nobody, from a copy
    // that nobody may run.
    let root = std::process::Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0");
    let exe = dir.join("aor-campaign");
    std::fs::copy(env!("CARGO_BIN_EXE_aor-campaign"), &exe).unwrap();
    let mut cmd = if root {
        let mut c = std::process::Command::new("setpriv");
        c.args(["--reuid=65534", "--regid=65534", "--clear-groups"])
            .arg(&exe);
        c
    } else {
        std::process::Command::new(&exe)
    };
    let db = locked.join("aor.sqlite");
    let out = cmd
        .args([
            "submit",
            file.to_str().unwrap(),
            "--db",
            db.to_str().unwrap(),
            "--no-run",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(
        err.contains(&format!(
            "its folder {} cannot be written: Permission denied (os error 13)",
            locked.display()
        )),
        "{err}"
    );
    // A folder that cannot be made (a file is in its place).
    let err = Store::open(&file.join("aor.sqlite"))
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("cannot create its folder") && err.contains("os error"),
        "{err}"
    );
}

/// Brings a database to the schema of the given migrations only (an older version's).
fn migrate(conn: &mut rusqlite::Connection, migrations: &[&'static str]) {
    rusqlite_migration::Migrations::new(
        migrations
            .iter()
            .map(|m| rusqlite_migration::M::up(m))
            .collect(),
    )
    .to_latest(conn)
    .unwrap();
}
