//! Invariants: angular momentum and energy of a free body, the energy balance of a settling
//! packing, bitwise determinism across thread counts, and detection of a too large step.

use super::CaseResult;
use super::fixtures::{RHO, clumps_in_box, settled_500, settling_params};
use crate::dem::{ClumpTemplate, Params, World};
use nalgebra::{UnitQuaternion, Vector3};

pub fn free_rotation() -> CaseResult {
    let clump = ClumpTemplate::from_spheres(
        "asymmetric",
        &[
            (Vector3::zeros(), 3e-3),
            (Vector3::new(4e-3, 0.0, 0.0), 2e-3),
            (Vector3::new(0.0, 3e-3, 1e-3), 1.5e-3),
        ],
    )
    .expect("valid clump");
    let i = clump.principal_inertia_per_density;
    let params = Params {
        dt: 1e-5,
        gravity: Vector3::zeros(),
        ..Params::default()
    };
    let mut w = World::new(params, vec![clump]);
    let q = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.1);
    // Mostly about the intermediate axis: the tumbling (tennis-racket) motion.
    w.add_body(
        0,
        RHO,
        Vector3::zeros(),
        q,
        Vector3::zeros(),
        q * Vector3::new(0.1, 6.0, 0.2),
    );
    let state = |w: &World| {
        let b = w.bodies();
        (
            b.angular_momentum[0],
            0.5 * b.angular_velocity[0].dot(&b.angular_momentum[0]),
        )
    };
    let (l0, e0) = state(&w);
    let (mut dl, mut de): (f64, f64) = (0.0, 0.0);
    for _ in 0..100 {
        w.run(1000).expect("a free body is stable");
        let (l, e) = state(&w);
        dl = dl.max((l - l0).norm() / l0.norm());
        de = de.max((e - e0).abs() / e0);
    }
    let mut r = CaseResult {
        case: "free-rotation".into(),
        expected: 0.0,
        measured: de,
        tolerance: 1e-6,
        pass: de <= 1e-6,
        detail: format!(
            "largest relative kinetic-energy change over 1e5 steps (dt 1e-5 s) of a torque-free \
             clump with principal moments {:.3e} {:.3e} {:.3e} m^5, spun near its intermediate \
             axis; angular momentum changed by {dl:.1e} (relative, limit 1e-9)",
            i.x, i.y, i.z
        ),
    };
    r.pass &= dl <= 1e-9;
    r
}

/// Settles 500 clumps at `dt_fraction t_ref`; returns the report, steps and relative error.
fn settle_500(dt_fraction: f64) -> (crate::dem::EnergyReport, u64, f64) {
    let (w, steps) = settled_500(dt_fraction);
    let e = w.energy();
    (e, steps, e.error.abs() / e.dissipated())
}

pub fn energy_balance() -> CaseResult {
    // The leapfrog's error at contact onsets is O(dt^2): tested at 0.15 t_ref, reported at
    // the default 0.3 t_ref.
    let (e, steps, measured) = settle_500(0.15);
    let (_, _, at_default) = settle_500(0.3);
    CaseResult {
        case: "energy-balance".into(),
        expected: 0.0,
        measured,
        tolerance: 1e-2,
        pass: measured <= 1e-2,
        detail: format!(
            "|balance error| / dissipated energy after {steps} steps of 500 clumps settling in a box \
             (dt 0.15 t_ref, drawn contact properties, local damping 0.2): dissipated {:.3e} J \
             (dashpots {:.3e}, friction {:.3e}, local damping {:.3e}), error {:.2e} J; \
             reported, not tested: {:.2}% at the default dt = 0.3 t_ref",
            e.dissipated(),
            e.dissipated_normal,
            e.dissipated_friction,
            e.dissipated_damping,
            e.error,
            100.0 * at_default
        ),
    }
}

/// Final body state, as bits, of a short settling run on `threads` threads.
fn final_bits(threads: usize) -> Vec<u64> {
    // Every loop split, so that a difference between 1 and 2 threads could show.
    crate::dem::split::finest_on(threads, || {
        let mut w = clumps_in_box(500, 11, settling_params(0.3));
        w.run(1500).expect("stable");
        let b = w.bodies();
        let mut bits = Vec::new();
        for k in 0..b.len() {
            let q = b.orientation[k].coords;
            for v in b.position[k]
                .iter()
                .chain(b.velocity[k].iter())
                .chain(q.iter())
            {
                bits.push(v.to_bits());
            }
            bits.extend(b.angular_momentum[k].iter().map(|v| v.to_bits()));
        }
        bits
    })
    .expect("thread pool")
}

pub fn determinism() -> CaseResult {
    let (one, two) = (final_bits(1), final_bits(2));
    let differing =
        one.iter().zip(&two).filter(|(a, b)| a != b).count() + one.len().abs_diff(two.len());
    CaseResult {
        case: "determinism".into(),
        expected: 0.0,
        measured: differing as f64,
        tolerance: 0.0,
        pass: differing == 0 && !one.is_empty(),
        detail: format!(
            "number of differing f64 values (of {}) in the final state of 500 clumps after 1500 \
             steps, 1 thread against 2 (same seed)",
            one.len()
        ),
    }
}

pub fn unstable_step() -> CaseResult {
    let mut big = clumps_in_box(100, 5, settling_params(3.0));
    let failure = big.run(5000).err();
    let mut ok = clumps_in_box(100, 5, settling_params(0.3));
    let clean = ok.run(5000);
    let pass = failure.is_some() && clean.is_ok();
    CaseResult {
        case: "unstable-step".into(),
        expected: 1.0,
        measured: if pass { 1.0 } else { 0.0 },
        tolerance: 0.0,
        pass,
        detail: format!(
            "dt = 3 t_ref: {}; dt = 0.3 t_ref over 5000 steps: {}",
            failure.map_or("ran without error (wrong)".to_string(), |e| e.to_string()),
            match clean {
                Ok(()) => "clean".to_string(),
                Err(e) => e.to_string(),
            }
        ),
    }
}
