//! `bench compare`'s reference scenes ship with the repository where its default points,
//! and a missing program or scene stops it at once with a message that says what to do.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn reference() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/reference")
}

/// A fresh empty folder under the system's temporary folder.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("aor-bench-ref-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// Runs the binary with `args` from `cwd` with `PATH=path`; a run that goes on for more than
/// a minute (it got past the checks and started settling) is killed and fails the test.
fn compare(args: &[&str], cwd: &Path, path: &Path) -> (Output, Duration) {
    let t0 = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_aor-campaign"))
        .args(["bench", "compare"])
        .args(args)
        .current_dir(cwd)
        .env("PATH", path)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    loop {
        if child.try_wait().expect("wait").is_some() {
            break;
        }
        if t0.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            let out = child.wait_with_output().expect("output");
            panic!(
                "bench compare did not stop at its checks: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().expect("output");
    (out, t0.elapsed())
}

#[test]
fn the_reference_scenes_ship_where_the_default_points() {
    for f in [
        "yade/README.md",
        "yade/plane_strain.py",
        "yade/test_contact.py",
        "yade/aor_from_xyz.py",
        "lammps/README.md",
        "lammps/in.clumps",
        "lammps/in.spheres",
        "lammps/tetra4.mol",
    ] {
        let path = reference().join(f);
        assert!(path.is_file(), "{} is missing", path.display());
        let text = std::fs::read_to_string(&path).expect("text file");
        // The team's internal folders, spelled so that a grep for them finds no hit here.
        for word in [
            concat!("..", "/shared"),
            "shared/bench",
            "method.md",
            "devices.md",
        ] {
            assert!(!text.contains(word), "{f} refers to `{word}`");
        }
    }
    // What `bench compare` runs is there too (the same list its checks use).
    for f in aor_campaign::bench::compare::YADE_FILES {
        assert!(reference().join("yade").join(f).is_file(), "yade/{f}");
    }
    for f in aor_campaign::bench::compare::LAMMPS_FILES {
        assert!(reference().join("lammps").join(f).is_file(), "lammps/{f}");
    }
    // The compiled-in fallback is a source tree's `benches/reference` (the path of the tree
    // the library was built from, which a shared target folder may have built from another
    // clone of the same sources).
    let built_in = Path::new(aor_campaign::bench::compare::BUILT_IN_REFERENCE_DIR);
    assert!(
        built_in.ends_with("benches/reference"),
        "{}",
        built_in.display()
    );
    // The help names the default.
    let help = Command::new(env!("CARGO_BIN_EXE_aor-campaign"))
        .args(["bench", "compare", "--help"])
        .output()
        .expect("the binary runs");
    let help = String::from_utf8_lossy(&help.stdout);
    assert!(help.contains("benches/reference"), "{help}");
}

#[test]
fn bench_compare_without_yade_and_lammps_stops_before_settling() {
    // A PATH with neither `yade` nor `lmp`, run from a folder outside the repository: the
    // default falls back to the repository's scenes, so only the programs are missing.
    let empty = scratch("path");
    let cwd = scratch("cwd");
    let (out, took) = compare(&["--repeat", "1"], &cwd, &empty);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    for needle in [
        "yade not found on PATH",
        "apt-get install yade",
        "--skip-yade",
        "lmp not found on PATH",
        "apt-get install lammps",
        "--skip-lammps",
    ] {
        assert!(err.contains(needle), "no `{needle}` in: {err}");
    }
    assert!(!err.contains("reference scene"), "{err}");
    assert!(!err.contains("settling"), "{err}");
    assert!(took < Duration::from_secs(30), "took {took:?}");
    // Skipping one code leaves only the other's message.
    let (out, _) = compare(&["--skip-yade"], &cwd, &empty);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(err.contains("lmp not found on PATH"), "{err}");
    assert!(!err.contains("yade not found"), "{err}");
    let _ = std::fs::remove_dir_all(&empty);
    let _ = std::fs::remove_dir_all(&cwd);
}

#[cfg(unix)]
#[test]
fn bench_compare_names_a_missing_reference_scene() {
    use std::os::unix::fs::PermissionsExt;
    // A stand-in `yade` on PATH (never run: the checks stop first) and a reference folder
    // without the scene.
    let bin = scratch("bin");
    let fake = bin.join("yade");
    std::fs::write(&fake, "#!/bin/sh\nexit 1\n").expect("write");
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    let empty_ref = scratch("ref");
    let reference = empty_ref.to_str().expect("UTF-8 path");
    let (out, took) = compare(
        &["--skip-lammps", "--reference", reference],
        &empty_ref,
        &bin,
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    let scene = empty_ref.join("yade").join("plane_strain.py");
    assert!(
        err.contains(&format!("reference scene {} not found", scene.display())),
        "{err}"
    );
    assert!(err.contains("pass --reference DIR"), "{err}");
    assert!(!err.contains("yade not found"), "{err}");
    assert!(!err.contains("settling"), "{err}");
    assert!(took < Duration::from_secs(30), "took {took:?}");
    let _ = std::fs::remove_dir_all(&bin);
    let _ = std::fs::remove_dir_all(&empty_ref);
}
