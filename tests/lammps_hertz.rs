//! Hertz–Mindlin against LAMMPS (`pair granular hertz/material ... tangential mindlin`,
//! Debian's `lammps`, which the test installs with apt-get when it is missing and the test
//! runs as root): the elastic oblique impacts of `benches/reference/lammps/in.oblique`, two
//! equal Al oxide spheres meeting at 3.9 m/s, 5 to 80 degrees from the line of their
//! centres, friction 0.092, through both codes. Agreement fixed before the comparison ran:
//! the normal rebound within 1e-3 of LAMMPS' (both elastic), the tangential velocity after
//! over before within 0.01 and the spin after within 2 % or 1 rad/s. (A sphere on LAMMPS'
//! `fix wall/gran granular` wall was left out: at 5 degrees Debian's LAMMPS gives 0.52 for
//! the tangential ratio and 162 rad/s, where its own sphere pair, ours and Chung & Ooi's
//! curves give about 0.95 and 16-19 rad/s.) Where LAMMPS cannot be had, the test says "LAMMPS TEST SKIPPED:
//! <why>" (and "LAMMPS TEST RAN: ..." when it ran), on the terminal and as a line of the
//! file `$AOR_LAMMPS_VERDICT` when set.

mod debian_support;

use aor_campaign::dem::contact::hertz::Elastic;
use aor_campaign::verify::sphere_on_sphere;
use nalgebra::Vector3;
use std::path::PathBuf;
use std::process::Command;

const ANGLES: [f64; 8] = [5.0, 10.0, 20.0, 30.0, 45.0, 60.0, 70.0, 80.0];

fn verdict(line: &str) {
    debian_support::verdict("AOR_LAMMPS_VERDICT", line);
}

/// `lmp`, installed when missing; the reason when it cannot be had.
fn lammps() -> Result<PathBuf, String> {
    if let Ok(path) = which::which("lmp") {
        return Ok(path);
    }
    debian_support::apt_install("lammps")?;
    which::which("lmp").map_err(|_| "lammps installed but there is no `lmp`".to_string())
}

/// LAMMPS' velocity and spin after the impact at `theta` degrees.
fn lammps_impact(lmp: &PathBuf, theta: f64) -> (Vector3<f64>, f64) {
    let scene =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("benches/reference/lammps/in.oblique");
    let out = Command::new(lmp)
        .args([
            "-in",
            scene.to_str().unwrap(),
            "-log",
            "none",
            "-var",
            "THETA",
        ])
        .arg(theta.to_string())
        .env("OMP_NUM_THREADS", "1")
        .output()
        .expect("lmp runs");
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text
        .lines()
        .find(|l| l.starts_with("RESULT"))
        .unwrap_or_else(|| panic!("no RESULT line from LAMMPS: {text}"));
    let v: Vec<f64> = line
        .split_whitespace()
        .skip(2)
        .map(|x| x.parse().unwrap())
        .collect();
    (Vector3::new(v[0], 0.0, v[1]), v[2])
}

#[test]
fn oblique_impacts_agree_with_lammps() {
    let lmp = match lammps() {
        Ok(p) => p,
        Err(why) => {
            verdict(&format!("LAMMPS TEST SKIPPED: {why}"));
            return;
        }
    };
    let al_oxide = Elastic {
        youngs_modulus: 3.8e11,
        poisson_ratio: 0.23,
    };
    let mut lines = Vec::new();
    for theta in ANGLES {
        let a = theta.to_radians();
        let v0 = Vector3::new(1.95 * a.sin(), 0.0, -1.95 * a.cos());
        let (lv, lspin) = lammps_impact(&lmp, theta);
        let (ov, ospin3) = sphere_on_sphere((al_oxide, 4000.0), 0.0025, v0, 0.092, 1.0);
        // Sliding forward along +x turns the sphere about +y.
        let ospin = ospin3.y;
        let (l_t, o_t) = (lv.x / v0.x, ov.x / v0.x);
        let (l_n, o_n) = (lv.z / -v0.z, ov.z / -v0.z);
        lines.push(format!(
            "{theta} deg: v_t'/v_t {o_t:.4} (LAMMPS {l_t:.4}), v_n'/v_n {o_n:.5} ({l_n:.5}), spin {ospin:.1} ({lspin:.1}) rad/s"
        ));
        assert!((o_n - l_n).abs() <= 1e-3, "{}", lines.join("\n"));
        assert!((o_t - l_t).abs() <= 0.01, "{}", lines.join("\n"));
        let spin_gap = (ospin - lspin).abs();
        assert!(
            spin_gap <= 0.02 * lspin.abs() || spin_gap <= 1.0,
            "{}",
            lines.join("\n")
        );
    }
    verdict(&format!("LAMMPS TEST RAN: {}", lines.join("; ")));
}
