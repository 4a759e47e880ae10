use super::*;
use crate::dem::packing_scene::Lattice;
use crate::dem::{ClumpTemplate, walls::open_box};

/// 120 grains thrown about a box of 4 cm: contacts open, slide and part, lists rebuild.
fn shaken_box() -> World {
    let mut w = World::new(
        crate::dem::packing_scene::packing_params(5),
        vec![ClumpTemplate::jgs_tetra()],
    );
    for wall in open_box(0.04) {
        w.add_wall(wall);
    }
    w
}

fn thrown() -> World {
    let mut w = shaken_box();
    let lattice = Lattice {
        per_side: 3,
        spacing: 0.0115,
        z0: 0.001,
        jitter: 1e-3,
        speed: 0.3,
    };
    lattice.fill(&mut w, 120, crate::dem::packing_scene::RHO, 9);
    w
}

/// The same bodies in the same order with the same bits, the same rebuild count and
/// the same energy balance.
fn same_bits(a: &World, b: &World) {
    assert_eq!(a.rebuild_count(), b.rebuild_count());
    let (ba, bb) = (a.bodies(), b.bodies());
    assert_eq!(ba.uid, bb.uid);
    assert_eq!(ba.position, bb.position);
    assert_eq!(ba.orientation, bb.orientation);
    assert_eq!(ba.velocity, bb.velocity);
    assert_eq!(ba.angular_momentum, bb.angular_momentum);
    let (ea, eb) = (a.energy(), b.energy());
    assert_eq!(
        ea.total.to_bits(),
        eb.total.to_bits(),
        "{} {}",
        ea.total,
        eb.total
    );
    assert_eq!(ea.error.to_bits(), eb.error.to_bits());
}

/// The restored world goes on bit for bit as the saved one: every body's pose and
/// velocities after 1,500 more steps (through rebuilds, contacts opening and parting, at
/// the walls too), with its lists rebuilt at the same steps.
#[test]
fn a_restored_world_goes_on_bit_for_bit() {
    let mut a = thrown();
    a.run(4000).unwrap();
    let on_walls =
        |c: &super::super::ContactView| matches!(c.other, super::super::Partner::Wall(_));
    let pair_contacts = a.contacts().filter(|c| !on_walls(c)).count();
    let wall_contacts = a.contacts().count() - pair_contacts;
    assert!(
        pair_contacts > 50 && wall_contacts > 20,
        "{pair_contacts} {wall_contacts}"
    );
    let bytes = a.save_state().unwrap();
    let mut b = shaken_box();
    b.restore_state(&bytes).unwrap();
    assert_eq!(b.step_count(), a.step_count());
    let rebuilds = a.rebuild_count();
    a.run(1500).unwrap();
    b.run(1500).unwrap();
    assert!(
        a.rebuild_count() > rebuilds,
        "no rebuild in the steps compared"
    );
    same_bits(&a, &b);
    assert_eq!(a.contacts().count(), b.contacts().count());
}

/// A world large enough to be renumbered every 50 rebuilds, saved between two
/// renumberings, renumbers at the same rebuild after its restore and goes on bit for
/// bit (8,200 grains thrown into a box, a few hundred steps).
#[test]
fn a_restored_large_world_renumbers_on_schedule() {
    use super::super::order::{REORDER_INTERVAL, REORDER_MIN_BODIES};
    let n = REORDER_MIN_BODIES + 8;
    let lattice = Lattice {
        per_side: (crate::dem::packing_scene::box_side(n) / 0.0115) as usize,
        spacing: 0.0115,
        z0: 0.001,
        jitter: 1e-3,
        speed: 0.3,
    };
    let mut a = crate::dem::packing_scene::packing_box(n, 3);
    lattice.fill(&mut a, n, crate::dem::packing_scene::RHO, 4);
    while a.rebuild_count() < REORDER_INTERVAL
        || a.rebuild_count() % REORDER_INTERVAL != REORDER_INTERVAL / 2
    {
        a.step().unwrap();
    }
    let mut b = crate::dem::packing_scene::packing_box(n, 3);
    b.restore_state(&a.save_state().unwrap()).unwrap();
    let order = a.bodies().uid.clone();
    let next = (a.rebuild_count() / REORDER_INTERVAL + 1) * REORDER_INTERVAL + 3;
    while a.rebuild_count() < next {
        a.step().unwrap();
        b.step().unwrap();
    }
    assert_ne!(a.bodies().uid, order, "a renumbering in the steps compared");
    same_bits(&a, &b);
}

/// 27 potential particles dropped into a 3 cm box (the verification scene).
fn potential_box() -> World {
    use crate::dem::potential::PotentialGrain;
    let grain = PotentialGrain::jgs_tetra_pp();
    let t_ref = (crate::dem::packing_scene::RHO * grain.mass.volume / 58_250.0).sqrt();
    let params = crate::dem::Params {
        dt: 0.3 * t_ref,
        seed: 5,
        ..crate::dem::Params::default()
    };
    let mut w = World::potential(params, vec![grain]);
    for wall in open_box(0.03) {
        w.add_wall(wall);
    }
    w
}

#[test]
fn a_restored_potential_world_goes_on_bit_for_bit() {
    let mut a = potential_box();
    for k in 0..27 {
        let (i, j, l) = (k % 3, (k / 3) % 3, k / 9);
        let x = nalgebra::Vector3::new(
            0.006 + 0.009 * i as f64,
            0.006 + 0.009 * j as f64,
            0.006 + 0.0105 * l as f64,
        );
        let q = nalgebra::UnitQuaternion::from_scaled_axis(nalgebra::Vector3::new(
            0.3 * k as f64,
            1.1,
            -0.7 * k as f64,
        ));
        let v = nalgebra::Vector3::new(0.1, -0.05, 0.0);
        a.add_body(
            0,
            crate::dem::packing_scene::RHO,
            x,
            q,
            v,
            nalgebra::Vector3::zeros(),
        );
    }
    a.run(1500).unwrap();
    assert!(a.contacts().count() > 20, "contacts when saved");
    let bytes = a.save_state().unwrap();
    let mut b = potential_box();
    b.restore_state(&bytes).unwrap();
    let rebuilds = a.rebuild_count();
    a.run(1500).unwrap();
    b.run(1500).unwrap();
    assert!(
        a.rebuild_count() > rebuilds,
        "no rebuild in the steps compared"
    );
    same_bits(&a, &b);
    assert_eq!(a.potential_stats(), b.potential_stats());
    // A potential state goes into a potential world only.
    let why = shaken_box().restore_state(&bytes).unwrap_err();
    assert!(why.contains("potential-particle world"), "{why}");
}

#[test]
fn a_state_goes_only_into_an_empty_world_built_the_same_way() {
    let mut a = thrown();
    a.run(50).unwrap();
    let bytes = a.save_state().unwrap();
    assert!(a.restore_state(&bytes).unwrap_err().contains("empty"));
    let mut bare = World::new(
        crate::dem::packing_scene::packing_params(5),
        vec![ClumpTemplate::jgs_tetra()],
    );
    assert!(bare.restore_state(&bytes).unwrap_err().contains("5 walls"));
    let cut = &bytes[..bytes.len() - 3];
    let why = shaken_box().restore_state(cut).unwrap_err();
    assert!(why.contains("the file"), "{why}");
    assert!(
        shaken_box()
            .restore_state(b"AORSMPL\0")
            .unwrap_err()
            .contains("not a saved")
    );
    let mut unstepped = thrown();
    assert!(
        unstepped
            .save_state()
            .unwrap_err()
            .contains("step it first")
    );
    unstepped.run(1).unwrap();
    assert!(unstepped.save_state().is_ok());
}
