//! The measurements' picture of a world: the one place that joins the kernel and `measure`.

use crate::dem::{Partner, World};
use crate::measure::snapshot::{Body, Contact, Device, Other, Snapshot, Sphere};
use nalgebra::Point3;

/// The grains (with their member spheres) and touching contacts of `world` in `device`.
pub fn snapshot_of(world: &mut World, device: Device) -> Snapshot {
    let grain_diameter = grain_diameter(world);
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

/// The grain diameter the measurements' grids and windows use (`d_clump`): the
/// circumscribed diameter of the one grain, or of a mix the mean over its grains weighted
/// by mass (the grains that make up most of the heap set its scale).
fn grain_diameter(world: &World) -> f64 {
    let radii = crate::scene::circumscribed_radii(world);
    if radii.len() == 1 {
        return 2.0 * radii[0];
    }
    let b = world.bodies();
    let (mut md, mut m) = (0.0, 0.0);
    for k in 0..b.len() {
        md += b.mass[k] * 2.0 * radii[b.template[k] as usize];
        m += b.mass[k];
    }
    if m > 0.0 { md / m } else { 2.0 * radii[0] }
}
