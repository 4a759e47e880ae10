//! Sleeping grains (the `sleep` switch): a settled pile falls asleep, keeps its energy
//! balance, wakes where something moving touches it, and does so identically on any number
//! of threads.

mod common;

use aor_campaign::dem::packing_scene::Lattice;
use aor_campaign::dem::{ClumpTemplate, Params, SleepRule, World, walls::open_box};
use common::in_pool;
use nalgebra::{UnitQuaternion, Vector3};

const RHO: f64 = 10_000.0;
const N: usize = 150;

/// 150 study grains settled in a 8.8 cm box with local damping, then the damping off and
/// the sleep rule on.
fn settled_pile() -> World {
    let params = Params {
        local_damping: 0.3,
        ..Params::default()
    };
    let mut w = World::new(params, vec![ClumpTemplate::jgs_tetra()]);
    let spacing = 2.2 * 5e-3;
    for wall in open_box(spacing * 8.0) {
        w.add_wall(wall);
    }
    Lattice {
        per_side: 8,
        spacing,
        z0: 0.005,
        jitter: 0.0,
        speed: 0.05,
    }
    .fill(&mut w, N, RHO, 3);
    w.set_time_step(0.3 * w.t_ref());
    w.run(20000).expect("settling is stable");
    w.set_local_damping(0.0);
    w.set_sleep_rule(Some(SleepRule {
        speed: 3e-3,
        calm_steps: 200,
    }));
    w
}

#[test]
fn a_settled_pile_sleeps_keeps_its_balance_and_wakes_where_it_is_hit() {
    let mut w = in_pool(2, settled_pile);
    let before = w.energy();
    in_pool(2, || w.run(1500)).unwrap();
    let s = w.sleep_stats();
    assert!(s.asleep_now > N / 2, "most of a settled pile sleeps: {s:?}");
    // Sleeping removes only the (tiny) kinetic energy of the grains put to sleep, and books
    // it: over these steps the balance's error moves by under a tenth of that energy (were
    // it not booked, by all of it); what moves is the leapfrog's own error on the pile's
    // last small motions.
    let e = w.energy();
    assert!(e.slept > 0.0 && e.slept < 1e-6 * e.dissipated(), "{e:?}");
    assert!(
        (e.error - before.error).abs() < 0.1 * e.slept,
        "error moved {} against {} put to sleep: {e:?}",
        e.error - before.error,
        e.slept
    );

    // A sleeping grain does not move.
    let frozen: Vec<usize> = (0..w.bodies().len())
        .filter(|&k| w.bodies().asleep[k])
        .collect();
    let before: Vec<_> = frozen.iter().map(|&k| w.bodies().position[k]).collect();
    w.run(50).unwrap();
    for (&k, p) in frozen.iter().zip(&before) {
        if w.bodies().asleep[k] {
            assert_eq!(w.bodies().position[k], *p);
        }
    }

    // A grain thrown down onto the pile wakes what it hits, and those grains move.
    let top = w
        .bodies()
        .position
        .iter()
        .map(|p| p.z)
        .fold(f64::MIN, f64::max);
    let woken_before = w.sleep_stats().woken;
    let centre = Vector3::new(0.044, 0.044, top + 0.012);
    w.add_body(
        0,
        RHO,
        centre,
        UnitQuaternion::identity(),
        Vector3::new(0.0, 0.0, -0.3),
        Vector3::zeros(),
    );
    let snapshot: Vec<_> = w.bodies().position.clone();
    let error_before = w.energy().error;
    w.run(1500).unwrap();
    let s = w.sleep_stats();
    assert!(s.woken > woken_before, "the impact woke grains: {s:?}");
    let moved = frozen
        .iter()
        .filter(|&&k| (w.bodies().position[k] - snapshot[k]).norm() > 1e-7)
        .count();
    assert!(moved > 0, "grains asleep before the impact moved after it");
    // The impact closes its balance as collisions at 0.3 t_ref do: within 5 % of the
    // projectile's energy (kinetic, and potential above the pile); one contact's onset
    // alone costs up to 2 % at this step (verify's elastic-energy details), and the
    // projectile makes several.
    let e = w.energy();
    let m = w.bodies().mass[N];
    let budget = 0.5 * m * 0.3f64.powi(2) + m * 9.81 * 0.012;
    assert!(
        (e.error - error_before).abs() < 0.05 * budget,
        "{} against {budget}",
        e.error - error_before
    );

    // Any change to the walls wakes every grain.
    w.walls_mut();
    assert_eq!(w.sleep_stats().asleep_now, 0);
}

#[test]
fn sleeping_does_not_depend_on_the_thread_count() {
    let run = |threads| {
        in_pool(threads, || {
            let mut w = settled_pile();
            w.run(1200).unwrap();
            (w.bodies().position.clone(), w.sleep_stats())
        })
    };
    let (p1, s1) = run(1);
    let (p2, s2) = run(2);
    assert!(s1.fell_asleep > 0);
    assert_eq!(s1, s2);
    assert_eq!(p1, p2);
}
