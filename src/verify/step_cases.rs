//! The time step beyond the binary collision: an off-centre collision of two study grains
//! (rotation, friction, several sphere contacts) at the default step against the same
//! collision at `t_ref / 100`, and a dense packing at rest left to itself at the default
//! step, whose energy must neither drift nor heat the grains.

use super::CaseResult;
use super::fixtures::{RHO, grain_t_ref, settled_500};
use crate::dem::{ClumpTemplate, Params, World};
use crate::run::job::DEFAULT_DT_FRACTION;
use nalgebra::{UnitQuaternion, Vector3};

const FINE: f64 = 0.01;
/// Contact-onset positions within a step, averaged over at the coarse step.
const PHASES: [f64; 5] = [0.0, 0.2, 0.4, 0.6, 0.8];

/// What the collision left: both bodies' velocities and spins, and the kinetic energy
/// (translation and rotation) after over before.
struct Outcome {
    state: [Vector3<f64>; 4],
    energy_ratio: f64,
}

/// Two grains at 0.2 m/s each, the second offset sideways by a third of the grain's
/// radius and spinning, so the impact is oblique and sets both rotating; no gravity.
fn oblique(dt_fraction: f64, phase: f64) -> Outcome {
    let template = ClumpTemplate::jgs_tetra();
    let r = template.bounding_radius;
    let t_ref = grain_t_ref();
    let dt = dt_fraction * t_ref;
    let params = Params {
        dt,
        gravity: Vector3::zeros(),
        seed: 3,
        ..Params::default()
    };
    let mut w = World::new(params, vec![template]);
    let v = 0.2;
    // Bounding spheres `phase` steps of approach apart (the shapes touch a little later).
    let gap = 2.0 * v * dt * phase;
    let qa = UnitQuaternion::from_euler_angles(0.4, -0.3, 0.2);
    let qb = UnitQuaternion::from_euler_angles(-1.1, 0.7, 2.0);
    w.add_body(
        0,
        RHO,
        Vector3::zeros(),
        qa,
        Vector3::new(v, 0.0, 0.0),
        Vector3::zeros(),
    );
    w.add_body(
        0,
        RHO,
        Vector3::new(2.0 * r + gap, r / 3.0, 0.1 * r),
        qb,
        Vector3::new(-v, 0.0, 0.0),
        Vector3::new(0.0, 0.0, 20.0),
    );
    let ke = |w: &World| {
        let e = w.energy();
        e.kinetic_translational + e.kinetic_rotational
    };
    let before = ke(&w);
    // Long enough to meet, collide (a few t_ref) and part.
    let duration = 2.0 * r / v * 0.5 + 40.0 * t_ref;
    w.run((duration / dt).ceil() as u64)
        .expect("a collision of two grains is stable");
    assert_eq!(w.contacts().count(), 0, "the grains have parted");
    let b = w.bodies();
    Outcome {
        state: [
            b.velocity[0],
            b.angular_velocity[0],
            b.velocity[1],
            b.angular_velocity[1],
        ],
        energy_ratio: ke(&w) / before,
    }
}

/// The coarse step's outcome against the fine one's: the largest velocity difference (spins
/// times the bounding radius) over the approach speed, and the energy ratio's difference,
/// each averaged over the contact-onset positions.
pub fn oblique_errors(dt_fraction: f64) -> (f64, f64, f64) {
    let r = ClumpTemplate::jgs_tetra().bounding_radius;
    let (mut dv, mut de) = (0.0, 0.0);
    let mut fine_ratio = 0.0;
    for &ph in &PHASES {
        let fine = oblique(FINE, ph);
        let coarse = oblique(dt_fraction, ph);
        let scale = [1.0, r, 1.0, r];
        let worst = (0..4)
            .map(|i| (coarse.state[i] - fine.state[i]).norm() * scale[i])
            .fold(0.0, f64::max);
        dv += worst / 0.4;
        de += (coarse.energy_ratio - fine.energy_ratio).abs() / fine.energy_ratio;
        fine_ratio += fine.energy_ratio;
    }
    let n = PHASES.len() as f64;
    (dv / n, de / n, fine_ratio / n)
}

pub fn clump_collision_rotation() -> CaseResult {
    let (dv, de, ratio) = oblique_errors(DEFAULT_DT_FRACTION);
    // A quarter of the spread the drawn restitution itself gives the energy ratio
    // (e_n 0.8 ± 0.05: e_n^2 varies by ± 12 %).
    let tolerance = 0.03;
    CaseResult {
        case: "clump-collision-rotation".into(),
        expected: 0.0,
        measured: de,
        tolerance,
        pass: de <= tolerance && dv <= tolerance,
        detail: format!(
            "oblique, spinning collision of two study grains at 0.2 m/s each (drawn contact \
             properties), dt = {DEFAULT_DT_FRACTION} t_ref against t_ref/100, averaged over {} \
             contact-onset positions: kinetic energy after/before {ratio:.4} at t_ref/100, \
             relative difference {de:.2e} (limit {tolerance}); largest velocity or spin x \
             radius difference {dv:.2e} of the approach speed (limit {tolerance})",
            PHASES.len()
        ),
    }
}

/// A packing of 500 grains settled with local damping, released (no local damping) until
/// it comes to rest again (the damping held some grains that now slip), then left to
/// itself for `steps`: the change of the energy-balance error over the interval and the
/// largest kinetic energy, both over the elastic energy the contacts hold; and that energy.
pub fn rest_drift(dt_fraction: f64, steps: u64) -> (f64, f64, f64) {
    let (mut w, _) = settled_500(dt_fraction);
    w.set_local_damping(0.0);
    let at_rest = |w: &World| {
        let e = w.energy();
        e.kinetic() < 1e-3 * e.elastic
    };
    let mut calm = 0;
    for _ in 0..(12_000.0 / dt_fraction) as u64 / 500 {
        w.run(500).expect("a packing coming to rest is stable");
        calm = if at_rest(&w) { calm + 1 } else { 0 };
        if calm == 4 {
            break;
        }
    }
    let start = w.energy();
    let mut peak_ke: f64 = 0.0;
    for _ in 0..steps / 100 {
        w.run(100).expect("a packing at rest is stable");
        peak_ke = peak_ke.max(w.energy().kinetic());
    }
    let end = w.energy();
    let elastic = start.elastic;
    (
        (end.error - start.error).abs() / elastic,
        peak_ke / elastic,
        elastic,
    )
}

pub fn dense_packing_drift() -> CaseResult {
    let steps = 20_000;
    let (drift, heat, elastic) = rest_drift(DEFAULT_DT_FRACTION, steps);
    // The contacts' elastic energy is the smallest energy a packing at rest holds: an
    // integrator that heats the packing, or a balance that drifts, shows against it first.
    let tolerance = 0.01;
    CaseResult {
        case: "dense-packing-drift".into(),
        expected: 0.0,
        measured: drift,
        tolerance,
        pass: drift <= tolerance && heat <= tolerance,
        detail: format!(
            "500 grains settled in a box (local damping 0.2) and at rest again without it, then \
             {steps} steps at dt = {DEFAULT_DT_FRACTION} t_ref: change of the energy-balance \
             error over the elastic energy held ({elastic:.3e} J) {drift:.2e} (limit \
             {tolerance}); largest kinetic energy over it {heat:.2e} (limit {tolerance})"
        ),
    }
}

#[cfg(test)]
mod tests {
    /// Both cases' figures against the step (about a minute and a half):
    ///
    ///     cargo test --release --lib step_errors -- --ignored --nocapture
    #[test]
    #[ignore]
    fn step_errors_grow_with_the_step() {
        let mut dv = Vec::new();
        for f in [0.1, 0.3, 0.4, 0.45, 0.5] {
            let (v, e, ratio) = super::oblique_errors(f);
            let (drift, heat, elastic) = super::rest_drift(f, 20_000);
            eprintln!(
                "dt {f} t_ref: collision velocity error {v:.2e}, energy-ratio error {e:.2e} \
                 (fine ratio {ratio:.4}); packing at rest: drift {drift:.2e}, peak kinetic \
                 {heat:.2e} of the elastic energy {elastic:.3e} J"
            );
            dv.push(v);
        }
        // Against t_ref / 100 the collision's error must shrink with the step.
        assert!(dv[0] < dv[1] && dv[1] < dv[4], "{dv:?}");
    }
}
