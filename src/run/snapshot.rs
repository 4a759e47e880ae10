//! The measurements' picture of a world: the one place that joins the kernel and `measure`.

use crate::dem::{Partner, World};
use crate::measure::snapshot::{Body, Contact, Device, Other, Snapshot, Sphere};
use nalgebra::Point3;

/// The grains (with their member spheres) and touching contacts of `world` in `device`.
pub fn snapshot_of(world: &mut World, device: Device) -> Snapshot {
    let grain_diameter = 2.0 * crate::scene::circumscribed_radius(&world.templates()[0]);
    let spheres = world.spheres().clone();
    let b = world.bodies();
    let mut bodies: Vec<Body> = (0..b.len())
        .map(|k| Body {
            id: b.uid[k],
            center: Point3::from(b.position[k]),
            mass: b.mass[k],
            volume: world.templates()[b.template[k] as usize].volume,
            spheres: Vec::new(),
        })
        .collect();
    for i in 0..spheres.len() {
        bodies[spheres.body[i] as usize].spheres.push(Sphere {
            center: Point3::from(spheres.position[i]),
            radius: spheres.radius[i],
        });
    }
    let contacts = world
        .contacts()
        .map(|c| Contact {
            a: c.body_a,
            b: match c.other {
                Partner::Body { index, .. } => Other::Body(index),
                Partner::Wall(w) => Other::Wall(w as u32),
            },
            point: Point3::from(c.point),
            force_on_a: c.force_on_a,
        })
        .collect();
    Snapshot {
        device,
        gravity: world.params().gravity,
        grain_diameter,
        bodies,
        contacts,
    }
}
