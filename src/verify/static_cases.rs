//! Static and quasi-static contact with the floor: the rest overlap and Coulomb friction on
//! an incline.

use super::CaseResult;
use super::fixtures::{KN, R, RHO};
use crate::dem::{ClumpTemplate, ContactModel, Params, Partner, Wall, WallShape, World};
use nalgebra::{UnitQuaternion, Vector3};

const G: f64 = 9.81;

pub fn rest_overlap() -> CaseResult {
    let sphere = ClumpTemplate::sphere(R).expect("valid radius");
    let mass = RHO * sphere.volume;
    let params = Params {
        dt: 0.1 * (mass / KN).sqrt(),
        contact: ContactModel::fixed(KN, 0.37, 30.0, 30.0, 0.3),
        ..Params::default()
    };
    let mut w = World::new(params, vec![sphere]);
    w.add_wall(Wall::new(
        "floor",
        WallShape::Plane {
            normal: Vector3::z(),
        },
        Vector3::zeros(),
    ));
    let id = UnitQuaternion::identity();
    w.add_body(
        0,
        RHO,
        Vector3::new(0.0, 0.0, R),
        id,
        Vector3::zeros(),
        Vector3::zeros(),
    );
    w.run(5000).expect("a sphere on the floor is stable");
    let overlap = w
        .contacts()
        .find(|c| matches!(c.other, Partner::Wall(_)))
        .map_or(0.0, |c| c.overlap);
    CaseResult::relative(
        "rest-overlap",
        mass * G / KN,
        overlap,
        1e-2,
        "overlap of a sphere at rest on the floor, m (expected m g / K_n)".into(),
    )
}

/// Where a flat three-sphere clump ends up on a floor tilted to `angle_deg` (gravity is
/// tilted, ramped up from level so that the tangential springs load quasi-statically).
struct InclineRun {
    /// Displacement down the slope while held at the final angle, m.
    hold_displacement: f64,
    /// Down-slope acceleration measured while held at the final angle, m/s^2.
    acceleration: f64,
}

fn incline(angle_deg: f64, mu_deg: f64) -> InclineRun {
    let r = 3.101e-3;
    let h = r / 3f64.sqrt() * 2.0;
    let spheres: Vec<(Vector3<f64>, f64)> = (0..3)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / 3.0;
            (Vector3::new(h * a.cos(), h * a.sin(), 0.0), r)
        })
        .collect();
    let clump = ClumpTemplate::from_spheres("flat-triangle", &spheres).expect("valid clump");
    let mass = RHO * clump.volume;
    let dt = 0.1 * (mass / KN).sqrt();
    let mut params = Params {
        dt,
        gravity: Vector3::new(0.0, 0.0, -G),
        contact: ContactModel::fixed(KN, 0.37, mu_deg, mu_deg, 0.5),
        ..Params::default()
    };
    params.contact.friction_override_deg = None;
    let mut w = World::new(params, vec![clump]);
    w.add_wall(Wall::new(
        "floor",
        WallShape::Plane {
            normal: Vector3::z(),
        },
        Vector3::zeros(),
    ));
    // The template's principal frame may differ from the input frame: put the members' plane
    // flat on the floor whatever it is.
    let q = w.templates()[0].principal_axes;
    w.add_body(
        0,
        RHO,
        Vector3::new(0.0, 0.0, r),
        q,
        Vector3::zeros(),
        Vector3::zeros(),
    );
    let steps = |t: f64| (t / dt).round() as u64;
    w.run(steps(0.05)).expect("stable");
    let ramp = steps(0.3);
    for k in 0..ramp {
        let theta = (angle_deg * (k + 1) as f64 / ramp as f64).to_radians();
        w.set_gravity(G * Vector3::new(theta.sin(), 0.0, -theta.cos()));
        w.step().expect("stable");
    }
    let x0 = w.bodies().position[0].x;
    w.run(steps(0.02)).expect("stable");
    let (t1, v1) = (w.time(), w.bodies().velocity[0].x);
    w.run(steps(0.1)).expect("stable");
    let (t2, v2) = (w.time(), w.bodies().velocity[0].x);
    InclineRun {
        hold_displacement: w.bodies().position[0].x - x0,
        acceleration: (v2 - v1) / (t2 - t1),
    }
}

pub fn incline_stick_slip() -> CaseResult {
    let mu_deg = 20.0f64;
    let stick = incline(18.0, mu_deg);
    let slide = incline(22.0, mu_deg);
    let theta = 22f64.to_radians();
    let expected = G * (theta.sin() - mu_deg.to_radians().tan() * theta.cos());
    let mut r = CaseResult::relative(
        "incline-stick-slip",
        expected,
        slide.acceleration,
        2e-2,
        format!(
            "flat 3-sphere clump, mu = tan 20 deg: down-slope acceleration at 22 deg, m/s^2 \
             (g (sin - mu cos)); at 18 deg it moved {:.2e} m in 0.12 s (sticks: below 1e-3 r)",
            stick.hold_displacement
        ),
    );
    r.pass &= stick.hold_displacement.abs() < 1e-3 * 3.101e-3;
    r
}
