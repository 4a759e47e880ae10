//! Small scenes shared by the verification cases.

use crate::dem::packing_scene::Lattice;
use crate::dem::{
    ClumpTemplate, ContactModel, DampingRecipe, Params, Unstable, World, walls::open_box,
};
use nalgebra::{UnitQuaternion, Vector3};

/// Radius and density of the colliding spheres (the grain's circumscribed sphere at the
/// study's speed-up density).
pub const R: f64 = 5e-3;
pub const RHO: f64 = 10_000.0;
pub const KN: f64 = 58_250.0;

/// What a head-on collision of two equal spheres gave.
pub struct Collision {
    /// Ratio of the relative normal speeds after and before.
    pub restitution: f64,
    /// Time between the interpolated first touch and last separation, s.
    pub duration: f64,
    /// Kinetic energy after over before.
    pub energy_ratio: f64,
    /// `sqrt(m / K_n)` for one sphere.
    pub t_ref: f64,
    /// Reduced mass, kg.
    pub m_eff: f64,
}

/// Two equal spheres approaching at `speed` along x without gravity or friction; `phase` in
/// `[0, 1)` places the first touch within a time step.
pub fn head_on(
    e: f64,
    recipe: DampingRecipe,
    speed: f64,
    dt_fraction: f64,
    phase: f64,
) -> Collision {
    let mut model = ContactModel::fixed(KN, 0.37, 0.0, 0.0, e);
    model.damping = recipe;
    let sphere = ClumpTemplate::sphere(R).expect("valid radius");
    let mass = RHO * sphere.volume;
    let t_ref = (mass / KN).sqrt();
    let dt = dt_fraction * t_ref;
    let params = Params {
        dt,
        gravity: Vector3::zeros(),
        contact: model,
        ..Params::default()
    };
    let mut w = World::new(params, vec![sphere]);
    // The gap closes at `speed`: start it `2 + phase` steps of travel short of touching.
    let gap = speed * dt * (2.0 + phase);
    let id = UnitQuaternion::identity();
    let half = Vector3::new(0.5 * speed, 0.0, 0.0);
    w.add_body(0, RHO, Vector3::zeros(), id, half, Vector3::zeros());
    w.add_body(
        0,
        RHO,
        Vector3::new(2.0 * R + gap, 0.0, 0.0),
        id,
        -half,
        Vector3::zeros(),
    );
    let gap_now = |w: &World| w.bodies().position[1].x - w.bodies().position[0].x - 2.0 * R;
    let ke = |w: &World| {
        let b = w.bodies();
        0.5 * b.mass[0] * b.velocity[0].norm_squared()
            + 0.5 * b.mass[1] * b.velocity[1].norm_squared()
    };
    let ke0 = ke(&w);
    let (mut start, mut end) = (None, None);
    let mut prev = gap_now(&w);
    let max_steps = (50.0 / dt_fraction) as usize + 1000;
    for _ in 0..max_steps {
        w.step().expect("a binary collision is stable");
        let g = gap_now(&w);
        let t = w.time();
        if start.is_none() && g <= 0.0 && prev > 0.0 {
            start = Some(t - dt * g / (g - prev));
        }
        if start.is_some() && g > 0.0 && prev <= 0.0 {
            end = Some(t - dt * g / (g - prev));
        }
        prev = g;
        if end.is_some() && g > 2.0 * speed * dt {
            break;
        }
    }
    let b = w.bodies();
    let rel_after = b.velocity[1].x - b.velocity[0].x;
    Collision {
        restitution: rel_after / speed,
        duration: end.unwrap_or(f64::NAN) - start.unwrap_or(f64::NAN),
        energy_ratio: ke(&w) / ke0,
        t_ref,
        m_eff: 0.5 * mass,
    }
}

/// `n` study grains on a loose lattice in a box, random orientations and small random
/// velocities drawn from `seed`.
pub fn clumps_in_box(n: usize, seed: u64, params: Params) -> World {
    let mut w = World::new(params, vec![ClumpTemplate::jgs_tetra()]);
    let spacing = 2.2 * 5e-3;
    let per_side = 8usize;
    let l = spacing * per_side as f64;
    for wall in open_box(l) {
        w.add_wall(wall);
    }
    Lattice {
        per_side,
        spacing,
        z0: 0.005,
        jitter: 0.0,
        speed: 0.05,
    }
    .fill(&mut w, n, RHO, seed);
    w
}

/// Runs until the kinetic energy falls below `fraction` of its peak (checked every 100
/// steps) or `max_steps` pass.
pub fn settle(w: &mut World, fraction: f64, max_steps: u64) -> Result<u64, Unstable> {
    let mut peak: f64 = 0.0;
    let mut steps = 0;
    while steps < max_steps {
        w.run(100)?;
        steps += 100;
        let ke = w.energy().kinetic();
        peak = peak.max(ke);
        if steps > 2000 && ke < fraction * peak {
            break;
        }
    }
    Ok(steps)
}

/// `sqrt(m / K_n)` of a study grain at [`RHO`] with the study's `K_n`.
pub fn grain_t_ref() -> f64 {
    (RHO * ClumpTemplate::jgs_tetra().volume / ContactModel::study_default().kn).sqrt()
}

/// The study's contact set at `dt_fraction t_ref`, with local damping 0.2 for settling.
pub fn settling_params(dt_fraction: f64) -> Params {
    Params {
        dt: dt_fraction * grain_t_ref(),
        seed: 7,
        local_damping: 0.2,
        ..Params::default()
    }
}

/// 500 grains settled in a box at `dt_fraction t_ref` (see [`settle`]), and the steps it took.
pub fn settled_500(dt_fraction: f64) -> (World, u64) {
    let mut w = clumps_in_box(500, 3, settling_params(dt_fraction));
    let steps = settle(&mut w, 1e-4, (4500.0 / dt_fraction) as u64).expect("settling is stable");
    (w, steps)
}
