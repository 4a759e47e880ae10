//! Hertz–Mindlin against the benchmark tests of Chung & Ooi (2011, Granular Matter 13:643,
//! docs/physics.md#hertz-mindlin): elastic normal impacts of equal spheres and on a rigid
//! plane (peak overlap, peak force and duration against Hertz's theory), damped impacts
//! over a range of restitution, and oblique impacts on a plane in gross sliding at a
//! constant resultant speed and at a constant normal speed (rebound velocity and spin
//! against rigid-body impact theory). Each impact runs at `t_c / 500`, `t_c` Hertz's
//! contact time.

use super::CaseResult;
use crate::dem::DampingRecipe;
use crate::dem::contact::hertz::{
    Elastic, Hertz, Moduli, damping_for_restitution, restitution_of_damping,
};
use crate::dem::walls::{Wall, WallShape};
use crate::dem::{ClumpTemplate, ContactModel, Params, World};
use nalgebra::{UnitQuaternion, Vector3};

/// The materials of the tests (Young's modulus Pa, Poisson's ratio; density kg/m^3).
const GLASS: (Elastic, f64) = (elastic(4.8e10, 0.20), 2800.0);
const LIMESTONE: (Elastic, f64) = (elastic(2.0e10, 0.25), 2500.0);
const AL_ALLOY: (Elastic, f64) = (elastic(7.0e10, 0.30), 2699.0);
const MG_ALLOY: (Elastic, f64) = (elastic(4.0e10, 0.35), 1800.0);
const AL_OXIDE: (Elastic, f64) = (elastic(3.8e11, 0.23), 4000.0);
const CAST_IRON: (Elastic, f64) = (elastic(1.0e11, 0.25), 7000.0);
const STEEL: (Elastic, f64) = (elastic(2.08e11, 0.30), 7850.0);

/// A rigid plane: a modulus a million times the sphere's leaves `E*` within 1e-6 of
/// `E / (1 - nu^2)`.
const RIGID: f64 = 1e6;

/// Steps per Hertz contact time.
const STEPS_PER_CONTACT: f64 = 500.0;

const fn elastic(youngs_modulus: f64, poisson_ratio: f64) -> Elastic {
    Elastic {
        youngs_modulus,
        poisson_ratio,
    }
}

/// What the sphere meets.
#[derive(Clone, Copy)]
enum Target {
    /// An equal sphere coming the other way at the same speed.
    Sphere,
    /// A rigid plane at rest.
    Plane,
}

/// One impact: a sphere of `radius` (m) and `material` at `velocity` (the normal is `-z`
/// into the target), friction coefficient `mu` and restitution `e`.
struct Impact {
    material: (Elastic, f64),
    radius: f64,
    target: Target,
    velocity: Vector3<f64>,
    mu: f64,
    e: f64,
}

/// What an impact gave.
struct Outcome {
    peak_overlap: f64,
    peak_force: f64,
    duration: f64,
    /// The moving sphere's velocity and spin after the impact.
    velocity: Vector3<f64>,
    spin: Vector3<f64>,
}

/// Hertz's elastic impact of reduced mass `m` (kg) at approach speed `v` (m/s), effective
/// radius `r` (m) and modulus `e_star` (Pa): the peak overlap
/// `(15 m v^2 / (16 E* sqrt(R)))^{2/5}`, the peak force `4/3 E* sqrt(R) d^{3/2}` and the
/// duration `2.9433 d / v` (`2 int_0^1 dx / sqrt(1 - x^{5/2})` = 2.9433; Johnson 1985).
fn hertz_theory(m: f64, v: f64, r: f64, e_star: f64) -> (f64, f64, f64) {
    let d = (15.0 * m * v * v / (16.0 * e_star * r.sqrt())).powf(0.4);
    let f = 4.0 / 3.0 * e_star * r.sqrt() * d.powf(1.5);
    (d, f, 2.9433 * d / v)
}

impl Impact {
    fn mass(&self) -> f64 {
        self.material.1 * 4.0 / 3.0 * std::f64::consts::PI * self.radius.powi(3)
    }

    /// Reduced mass, effective radius, effective modulus and approach speed.
    fn reduced(&self) -> (f64, f64, f64, f64) {
        let (m, grain) = (self.mass(), &self.material.0);
        let vn = -self.velocity.z;
        match self.target {
            Target::Sphere => {
                let e_star = Moduli::of(grain, grain).e_star;
                (0.5 * m, 0.5 * self.radius, e_star, 2.0 * vn)
            }
            Target::Plane => {
                let e_star = Moduli::of(grain, &self.wall()).e_star;
                (m, self.radius, e_star, vn)
            }
        }
    }

    fn wall(&self) -> Elastic {
        let grain = &self.material.0;
        elastic(grain.youngs_modulus * RIGID, grain.poisson_ratio)
    }

    fn theory(&self) -> (f64, f64, f64) {
        let (m, r, e_star, v) = self.reduced();
        hertz_theory(m, v, r, e_star)
    }

    fn run(&self) -> Outcome {
        let phi = self.mu.atan().to_degrees();
        let mut contact = ContactModel::fixed(1.0, 0.37, phi, phi, self.e);
        contact.hertz = Some(Hertz::new(&self.material.0, &self.wall()));
        let t_c = self.theory().2;
        let dt = t_c / STEPS_PER_CONTACT;
        let params = Params {
            dt,
            gravity: Vector3::zeros(),
            contact,
            ..Params::default()
        };
        let (r, rho) = (self.radius, self.material.1);
        let sphere = ClumpTemplate::sphere(r).expect("a positive radius");
        let mut w = World::new(params, vec![sphere]);
        let id = UnitQuaternion::identity();
        let vn = -self.velocity.z;
        // Touching after 2.5 steps of travel.
        let lead = self.reduced().3 * dt * 2.5;
        let none = Vector3::zeros();
        match self.target {
            Target::Sphere => {
                w.add_body(0, rho, Vector3::zeros(), id, -self.velocity, none);
                let above = Vector3::new(0.0, 0.0, 2.0 * r + lead);
                w.add_body(0, rho, above, id, self.velocity, none);
            }
            Target::Plane => {
                let plane = WallShape::Plane {
                    normal: Vector3::z(),
                };
                w.add_wall(Wall::new("plane", plane, Vector3::zeros()));
                let above = Vector3::new(0.0, 0.0, r + lead);
                w.add_body(0, rho, above, id, self.velocity, none);
            }
        }
        let mover = w.bodies().len() - 1;
        let gap = |w: &World| {
            let b = w.bodies();
            match self.target {
                Target::Sphere => b.position[1].z - b.position[0].z - 2.0 * r,
                Target::Plane => b.position[0].z - r,
            }
        };
        let (mut start, mut end, mut prev) = (None, None, gap(&w));
        let (mut peak_overlap, mut peak_force) = (0.0f64, 0.0f64);
        for _ in 0..(20.0 * STEPS_PER_CONTACT) as usize {
            w.step().expect("a binary impact is stable");
            for c in w.contacts() {
                peak_overlap = peak_overlap.max(c.overlap);
                peak_force = peak_force.max(c.normal_force);
            }
            let (g, t) = (gap(&w), w.time());
            if start.is_none() && g <= 0.0 && prev > 0.0 {
                start = Some(t - dt * g / (g - prev));
            }
            if start.is_some() && g > 0.0 && prev <= 0.0 {
                end = Some(t - dt * g / (g - prev));
            }
            prev = g;
            if end.is_some() && g > 2.0 * vn * dt {
                break;
            }
        }
        let b = w.bodies();
        Outcome {
            peak_overlap,
            peak_force,
            duration: end.unwrap_or(f64::NAN) - start.unwrap_or(f64::NAN),
            velocity: b.velocity[mover],
            spin: b.angular_velocity[mover],
        }
    }
}

/// Two equal spheres of `material` and `radius` meeting at `velocity` and `-velocity`, the
/// first above the second (their normal along `z`): the first's velocity and spin after
/// (for the comparison with LAMMPS, tests/lammps_hertz.rs).
pub fn sphere_on_sphere(
    material: (Elastic, f64),
    radius: f64,
    velocity: Vector3<f64>,
    mu: f64,
    e: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    let o = Impact {
        material,
        radius,
        target: Target::Sphere,
        velocity,
        mu,
        e,
    }
    .run();
    (o.velocity, o.spin)
}

/// The largest error of a case's comparisons, with its figures.
#[derive(Default)]
struct Worst {
    error: f64,
    expected: f64,
    measured: f64,
}

impl Worst {
    /// Keeps this comparison if its error is the largest yet (a NaN always: it fails).
    fn note(&mut self, error: f64, expected: f64, measured: f64) {
        if error.is_nan() || error >= self.error {
            *self = Self {
                error,
                expected,
                measured,
            };
        }
    }
}

/// The largest relative error of peak overlap, peak force and duration over `impacts`
/// against Hertz's theory, with a line per impact.
fn elastic_impacts(case: &str, impacts: &[(&str, Impact)], tolerance: f64) -> CaseResult {
    let mut worst = Worst::default();
    let mut lines = Vec::new();
    for (name, impact) in impacts {
        let (d, f, t) = impact.theory();
        let o = impact.run();
        for (what, expected, measured) in [
            ("overlap", d, o.peak_overlap),
            ("force", f, o.peak_force),
            ("duration", t, o.duration),
        ] {
            worst.note((measured / expected - 1.0).abs(), expected, measured);
            lines.push(format!(
                "{name} {what} {measured:.4e} (Hertz {expected:.4e})"
            ));
        }
    }
    CaseResult::relative(
        case,
        worst.expected,
        worst.measured,
        tolerance,
        format!(
            "worst of peak overlap (m), peak force (N) and contact duration (s) against Hertz's \
             theory at dt = t_c/{STEPS_PER_CONTACT}: {}",
            lines.join("; ")
        ),
    )
}

/// The elastic impacts' tolerance, relative: at `t_c / 500` the peaks are sampled within
/// `(pi / 500)^2 / 2` ~ 2e-5 of their value and the duration is interpolated between steps;
/// the runs give 2e-5.
const ELASTIC_TOLERANCE: f64 = 1e-3;

/// Chung & Ooi's test 1: equal spheres (10 mm) head on at 10 m/s each, elastic.
pub fn hertz_impact_spheres() -> CaseResult {
    let impact = |material| Impact {
        material,
        radius: 0.010,
        target: Target::Sphere,
        velocity: Vector3::new(0.0, 0.0, -10.0),
        mu: 0.35,
        e: 1.0,
    };
    elastic_impacts(
        "hertz-impact-spheres",
        &[("glass", impact(GLASS)), ("limestone", impact(LIMESTONE))],
        ELASTIC_TOLERANCE,
    )
}

/// Chung & Ooi's test 2: a 0.1 m sphere on a rigid plane at 0.2 m/s, elastic.
pub fn hertz_impact_plane() -> CaseResult {
    let impact = |material| Impact {
        material,
        radius: 0.10,
        target: Target::Plane,
        velocity: Vector3::new(0.0, 0.0, -0.2),
        mu: 0.0,
        e: 1.0,
    };
    elastic_impacts(
        "hertz-impact-plane",
        &[
            ("Al alloy", impact(AL_ALLOY)),
            ("Mg alloy", impact(MG_ALLOY)),
        ],
        ELASTIC_TOLERANCE,
    )
}

/// Chung & Ooi's test 3: a 2.5 mm sphere on a rigid plane at 3.9 m/s with restitution
/// 0.2-1.0: the rebound over the approach speed against the restitution asked for.
pub fn hertz_restitution() -> CaseResult {
    let mut worst = Worst::default();
    let mut lines = Vec::new();
    for (name, material) in [("Al oxide", AL_OXIDE), ("cast iron", CAST_IRON)] {
        for e in [0.2, 0.4, 0.6, 0.8, 1.0] {
            let o = Impact {
                material,
                radius: 0.0025,
                target: Target::Plane,
                velocity: Vector3::new(0.0, 0.0, -3.9),
                mu: 0.0,
                e,
            }
            .run();
            let measured = o.velocity.z / 3.9;
            worst.note((measured - e).abs(), e, measured);
            lines.push(format!("{name} e {e}: {measured:.4}"));
        }
    }
    let ratio: Vec<String> = [0.2, 0.4, 0.6, 0.8]
        .iter()
        .map(|&e| {
            let eta = damping_for_restitution(e, DampingRecipe::Ratio);
            format!("{e}: {:.3}", restitution_of_damping(eta))
        })
        .collect();
    CaseResult {
        case: "hertz-restitution".into(),
        expected: worst.expected,
        measured: worst.measured,
        tolerance: RESTITUTION_TOLERANCE,
        pass: worst.error <= RESTITUTION_TOLERANCE,
        detail: format!(
            "rebound over approach speed (absolute error) of a 2.5 mm sphere on a rigid plane at \
             3.9 m/s with the exact damping recipe, the worst of: {}; reported, not tested: \
             LIGGGHTS' coefficient (damping \"ratio\"), the force cut at zero, rebounds at {}",
            lines.join("; "),
            ratio.join(", ")
        ),
    }
}

/// The restitution's tolerance, absolute: the exact recipe's table interpolates within 2e-4
/// and the run at `t_c / 500` adds its step's error (5e-4 seen at e = 0.2).
const RESTITUTION_TOLERANCE: f64 = 2e-3;

/// Rigid-body impact of a solid sphere sliding throughout its contact with a plane: the
/// tangential velocity over its value before, `1 - mu (1 + e) v_n / v_t`, and the spin
/// after, `2.5 mu (1 + e) v_n / R` (Chung & Ooi's reference lines for tests 4 and 5; valid
/// for `v_t / v_n >= 3.5 mu (1 + e)`).
fn sliding_rebound(mu: f64, e: f64, vn: f64, vt: f64, r: f64) -> (f64, f64) {
    (
        1.0 - mu * (1.0 + e) * vn / vt,
        2.5 * mu * (1.0 + e) * vn / r,
    )
}

/// The worst relative error of the tangential velocity and spin after oblique impacts on a
/// plane in gross sliding, against [`sliding_rebound`].
fn oblique(case: &str, impacts: &[Impact], label: impl Fn(&Impact) -> String) -> CaseResult {
    let mut worst = Worst::default();
    let mut lines = Vec::new();
    for i in impacts {
        let (vt, vn) = (i.velocity.x, -i.velocity.z);
        let (ratio, spin) = sliding_rebound(i.mu, i.e, vn, vt, i.radius);
        let o = i.run();
        // Sliding forward along +x turns the sphere about +y.
        for (what, expected, measured) in [
            ("v_t'/v_t", ratio, o.velocity.x / vt),
            ("spin", spin, o.spin.y),
        ] {
            worst.note((measured / expected - 1.0).abs(), expected, measured);
            lines.push(format!("{} {what} {measured:.4} ({expected:.4})", label(i)));
        }
    }
    CaseResult::relative(
        case,
        worst.expected,
        worst.measured,
        OBLIQUE_TOLERANCE,
        format!(
            "tangential velocity after over before and spin after (rad/s) of a solid sphere \
             sliding on a rigid plane, against rigid-body impact theory: {}",
            lines.join("; ")
        ),
    )
}

/// Gross sliding makes the tangential impulse `mu` times the normal one at every instant, so
/// the run departs from the rigid-body figures by the lever arm (the contact point at the
/// middle of the overlap, `R - u/2`, not `R`: up to 0.3 % of the spin seen) and the
/// restitution's own error (the rebound enters through `1 + e`).
const OBLIQUE_TOLERANCE: f64 = 0.01;

/// Chung & Ooi's test 4: a 2.5 mm Al oxide sphere at 3.9 m/s on a rigid plane, e 0.98,
/// mu 0.092, at incidence angles of 40-80 degrees from the normal (gross sliding from
/// 32.5 degrees).
pub fn hertz_oblique_resultant() -> CaseResult {
    let impacts: Vec<Impact> = [40.0f64, 50.0, 60.0, 70.0, 80.0]
        .iter()
        .map(|deg| {
            let a = deg.to_radians();
            Impact {
                material: AL_OXIDE,
                radius: 0.0025,
                target: Target::Plane,
                velocity: Vector3::new(3.9 * a.sin(), 0.0, -3.9 * a.cos()),
                mu: 0.092,
                e: 0.98,
            }
        })
        .collect();
    oblique("hertz-oblique-resultant", &impacts, |i| {
        format!("{:.0} deg", i.velocity.x.atan2(-i.velocity.z).to_degrees())
    })
}

/// Chung & Ooi's test 5: a 10 um steel sphere on a rigid plane at a normal speed of 5 m/s,
/// elastic, mu 0.3, at tangential speeds 8-20 times `mu v_n` (gross sliding from 7).
pub fn hertz_oblique_normal() -> CaseResult {
    let (mu, vn) = (0.3, 5.0);
    let impacts: Vec<Impact> = [8.0, 10.0, 14.0, 20.0]
        .iter()
        .map(|psi| Impact {
            material: STEEL,
            radius: 10e-6,
            target: Target::Plane,
            velocity: Vector3::new(psi * mu * vn, 0.0, -vn),
            mu,
            e: 1.0,
        })
        .collect();
    oblique("hertz-oblique-normal", &impacts, |i| {
        format!("psi {:.0}", i.velocity.x / (i.mu * -i.velocity.z))
    })
}
