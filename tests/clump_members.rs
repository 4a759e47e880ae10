//! Checks of member spheres given as data: the kernel's member limit, one connected
//! piece unless allowed otherwise, finite values.

use aor_campaign::dem::shape::{MAX_MEMBERS, ShapeError, check_members};
use nalgebra::Vector3;

fn chain(n: usize, gap: f64) -> Vec<(Vector3<f64>, f64)> {
    (0..n)
        .map(|i| (Vector3::new(i as f64 * (2.0 + gap), 0.0, 0.0), 1.0))
        .collect()
}

#[test]
fn a_touching_chain_is_one_piece() {
    // Centres exactly `r_i + r_j` apart: touching links.
    assert_eq!(check_members(&chain(MAX_MEMBERS, 0.0), false), Ok(()));
    // The study's grain.
    let a = 5e-3 - 3.101e-3;
    let tetra: Vec<_> = aor_campaign::dem::shape::jgs_tetra_directions()
        .iter()
        .map(|d| (d * a, 3.101e-3))
        .collect();
    assert_eq!(check_members(&tetra, false), Ok(()));
}

#[test]
fn more_members_than_the_sphere_key_holds_are_refused() {
    let err = check_members(&chain(MAX_MEMBERS + 1, 0.0), false).unwrap_err();
    assert_eq!(
        err,
        ShapeError::TooManyMembers {
            count: 257,
            limit: 256
        }
    );
    let msg = err.to_string();
    assert!(
        msg.contains("at most 256") && msg.contains("uid << 8 | member"),
        "{msg}"
    );
}

#[test]
fn a_separate_member_is_named_unless_allowed() {
    let mut spheres = chain(3, 0.0);
    // A fourth sphere 1e-6 beyond touching the last one.
    spheres.push((Vector3::new(6.0 + 2.0 + 1e-6, 0.0, 0.0), 1.0));
    let err = check_members(&spheres, false).unwrap_err();
    assert_eq!(
        err,
        ShapeError::Disconnected {
            member: 3,
            reached: 3,
            count: 4
        }
    );
    let msg = err.to_string();
    assert!(
        msg.contains("member sphere 3") && msg.contains("\"allow_disconnected\": true"),
        "{msg}"
    );
    assert_eq!(check_members(&spheres, true), Ok(()));
}

#[test]
fn bad_values_are_refused_by_member() {
    let mut spheres = chain(3, 0.0);
    spheres[1].1 = -1.0;
    let err = check_members(&spheres, true).unwrap_err();
    assert_eq!(
        err,
        ShapeError::BadRadius {
            index: 1,
            radius: -1.0
        }
    );
    assert!(
        err.to_string()
            .contains("member sphere 1: radius must be positive")
    );
    spheres[1].1 = 1.0;
    spheres[2].0.y = f64::NAN;
    let err = check_members(&spheres, true).unwrap_err();
    assert_eq!(err, ShapeError::BadOffset { index: 2 });
    assert!(
        err.to_string()
            .contains("member sphere 2: offset must be finite")
    );
    assert_eq!(check_members(&[], false), Err(ShapeError::Empty));
}
