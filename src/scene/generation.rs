//! Sample generation (docs/physics.md#generation): a loose random cloud of non-overlapping
//! clumps with random orientations in a tall version of the container, settled under
//! gravity with local damping and the generation friction `phi_gen`; then the grains inside
//! the real container are kept.
//!
//! Settling rule (logged when it fires): checked every `check_interval_steps`, after at
//! least `generation_min_time_s`, the kinetic energy is below `generation_ke_ratio` of its
//! peak, or the unbalanced-force ratio is below `generation_unbalanced` with the kinetic
//! energy below `generation_ke_ratio_unbalanced` of its peak.

use super::device::DeviceGeometry;
use super::kinetic::kinetic_energy;
use super::observer::{Flow, Observer, Phase, PhaseState, Progress};
use super::sample::{Sample, SettleReport};
use super::sizes::GrainMix;
use super::stability::free_fall_overlap;
use super::stop::{StopRules, at_rest};
use super::walls::{Stage, device_walls};
use crate::dem::{ContactModel, Params, Unstable, World};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;

/// Everything that determines a generated sample.
#[derive(Clone, Debug)]
pub struct GenerationSpec {
    pub geometry: DeviceGeometry,
    pub n_part: usize,
    pub rho: f64,
    pub dt: f64,
    /// The run's contact model; generation replaces every friction angle by `phi_gen`.
    pub contact: ContactModel,
    pub phi_gen: f64,
    /// The grain–wall contacts' generation friction, degrees (`None`: `phi_gen`).
    pub phi_gen_wall: Option<f64>,
    pub seed: u64,
    pub stop: StopRules,
    pub stability: super::StabilityChecks,
    /// The size classes (one for a single grain); class `k` is the world's template `k`.
    pub mix: GrainMix,
    /// How potential particles' contacts are solved.
    pub potential_solver: crate::dem::potential::Solver,
}

#[derive(Debug, Clone, thiserror::Error)]
pub enum GenerationError {
    #[error(
        "cannot place {n} grains without overlap in the generation container \
         (placed {placed}); lower geometry.cloud_fraction"
    )]
    Crowded { n: usize, placed: usize },
    #[error(
        "the sample did not settle within {max_time_s} s: kinetic energy {ke_ratio:.3e} of its peak, unbalanced force {unbalanced:.3e}"
    )]
    NotSettled {
        max_time_s: f64,
        ke_ratio: f64,
        unbalanced: f64,
        steps: u64,
        /// The largest overlap and the energy-balance error at the limit, as in a
        /// [`SettleReport`].
        peak_overlap: f64,
        energy_error: f64,
    },
    #[error("generation: {0}")]
    Unstable(Unstable),
    /// Stopped by its observer at this step, its state kept in a checkpoint.
    #[error("generation interrupted at step {step}")]
    Interrupted { step: u64 },
}

/// Height of the generation container: the cloud of `n_part` grains' circumscribed
/// spheres (by class) at `cloud_fraction` over the base, at least the real container, and
/// the largest grain's diameter over it.
pub fn generation_height(geom: &DeviceGeometry, mix: &GrainMix, n_part: usize) -> f64 {
    let v_circ = |r: f64| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let radii = mix.circumscribed_radii();
    let solid: f64 = mix
        .counts(n_part)
        .iter()
        .zip(&radii)
        .map(|(&n, &r)| n as f64 * v_circ(r))
        .sum();
    let h = solid / (geom.cloud_fraction() * geom.base_area());
    h.max(geom.container_height()) + 2.0 * mix.largest_circumscribed_radius()
}

/// Each grain's class (its template), largest class first, as [`GrainMix::counts`] shares
/// `n_part` out.
fn class_of_each(mix: &GrainMix, n_part: usize) -> Vec<usize> {
    mix.counts(n_part)
        .iter()
        .enumerate()
        .flat_map(|(k, &n)| std::iter::repeat_n(k, n))
        .collect()
}

/// The generation's world: the run's parameters with the generation friction and damping,
/// the tall container, no grains yet.
pub fn generation_world(spec: &GenerationSpec) -> World {
    let height = generation_height(&spec.geometry, &spec.mix, spec.n_part);
    let mut contact = spec.contact.clone();
    contact.friction_override_deg = Some(spec.phi_gen);
    contact.wall_friction_override_deg = spec.phi_gen_wall;
    let mut params = Params {
        dt: spec.dt,
        seed: spec.seed,
        contact,
        local_damping: spec.stop.generation_damping,
        damp_in_flight: spec.stop.generation_damping_in_flight,
        potential_solver: spec.potential_solver,
        ..Params::default()
    };
    let free_fall = free_fall_overlap(
        &spec.mix,
        spec.rho,
        &spec.contact,
        &spec.geometry,
        spec.n_part,
    );
    spec.stability.apply(&mut params, free_fall);
    let mut world = spec.mix.world(params);
    for wall in device_walls(&spec.geometry, height, Stage::Generation) {
        world.add_wall(wall);
    }
    world
}

/// Where a generation starts: a fresh cloud, or a world restored from a checkpoint (built
/// by [`generation_world`]) with the kinetic energy's peak so far.
pub enum GenerationStart {
    Fresh,
    Resumed { world: Box<World>, peak: f64 },
}

/// Generates and settles the sample.
pub fn generate(
    spec: &GenerationSpec,
    start: GenerationStart,
    observer: &mut dyn Observer,
) -> Result<Sample, GenerationError> {
    let radii = spec.mix.circumscribed_radii();
    let (mut world, peak) = match start {
        GenerationStart::Resumed { world, peak } => (*world, peak),
        GenerationStart::Fresh => {
            let mut world = generation_world(spec);
            let height = generation_height(&spec.geometry, &spec.mix, spec.n_part);
            let mut rng = ChaCha8Rng::seed_from_u64(spec.seed ^ 0x0c10_0d5e_ed00_0001);
            let classes = class_of_each(&spec.mix, spec.n_part);
            let r: Vec<f64> = classes.iter().map(|&k| radii[k]).collect();
            let centres = random_cloud(&spec.geometry, &r, height, &mut rng)?;
            for (c, &k) in centres.into_iter().zip(&classes) {
                let q = random_orientation(&mut rng);
                world.add_body(k, spec.rho, c, q, Vector3::zeros(), Vector3::zeros());
            }
            (world, 0.0)
        }
    };
    let report = settle(&mut world, spec, peak, observer)?;
    // Keep what lies inside the real container: the whole grain below its top.
    let top = spec.geometry.container_height();
    let b = world.bodies();
    let keep: Vec<bool> = (0..b.len())
        .map(|k| b.position[k].z + radii[b.template[k] as usize] <= top)
        .collect();
    Ok(Sample::from_world(&world, &keep, report))
}

fn settle(
    world: &mut World,
    spec: &GenerationSpec,
    mut peak: f64,
    observer: &mut dyn Observer,
) -> Result<SettleReport, GenerationError> {
    let stop = &spec.stop;
    let progress = |world: &World, ke: f64| Progress {
        phase: Phase::Generation,
        sim_time_s: world.time(),
        steps: world.step_count(),
        grains: world.bodies().len(),
        lost: 0,
        kinetic: ke,
        earliest_end_s: Some(stop.generation_min_time_s),
        latest_end_s: stop.generation_max_time_s,
    };
    observer.observe(world, &progress(world, kinetic_energy(world.bodies())));
    loop {
        for _ in 0..stop.check_interval_steps {
            world.step().map_err(GenerationError::Unstable)?;
            peak = peak.max(kinetic_energy(world.bodies()));
        }
        let ke = kinetic_energy(world.bodies());
        observer.observe(world, &progress(world, ke));
        let t = world.time();
        let ratio = if peak > 0.0 { ke / peak } else { 0.0 };
        if t >= stop.generation_min_time_s {
            let unbalanced = world.unbalanced_force();
            if at_rest(
                ke,
                peak,
                unbalanced,
                stop.generation_ke_ratio,
                stop.generation_unbalanced,
                stop.generation_ke_ratio_unbalanced,
            ) {
                tracing::info!(
                    "generation settled at t = {t:.3} s ({} steps): kinetic energy {ratio:.3e} of its peak, unbalanced force {unbalanced:.3e} (rule: ke < {:e} peak, or unbalanced < {} with ke < {:e} peak, after {} s)",
                    world.step_count(),
                    stop.generation_ke_ratio,
                    stop.generation_unbalanced,
                    stop.generation_ke_ratio_unbalanced,
                    stop.generation_min_time_s
                );
                tracing::info!(
                    "generation kernel stages, s: {:?}; {} list rebuilds",
                    world.stage_times().seconds(),
                    world.rebuild_count()
                );
                return Ok(SettleReport {
                    steps: world.step_count(),
                    sim_time_s: t,
                    ke_ratio: ratio,
                    unbalanced,
                    generated: spec.n_part,
                    peak_overlap: world.peak_overlap_fraction(),
                    energy_error: world.energy_error_fraction(),
                });
            }
            if t >= stop.generation_max_time_s {
                return Err(GenerationError::NotSettled {
                    max_time_s: stop.generation_max_time_s,
                    ke_ratio: ratio,
                    unbalanced,
                    steps: world.step_count(),
                    peak_overlap: world.peak_overlap_fraction(),
                    energy_error: world.energy_error_fraction(),
                });
            }
        }
        if observer.at_check(world, PhaseState::Generation { peak }) == Flow::Stop {
            return Err(GenerationError::Interrupted {
                step: world.step_count(),
            });
        }
    }
}

/// Uniformly random rotation (Shoemake 1992).
fn random_orientation(rng: &mut ChaCha8Rng) -> UnitQuaternion<f64> {
    let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
    let tau = std::f64::consts::TAU;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    UnitQuaternion::from_quaternion(Quaternion::new(
        b * (tau * u3).cos(),
        a * (tau * u2).sin(),
        a * (tau * u2).cos(),
        b * (tau * u3).sin(),
    ))
}

/// Random sequential placement of circumscribed spheres of radii `radii`, in their order,
/// none overlapping another and none through a wall, in the container of height `height`.
fn random_cloud(
    geom: &DeviceGeometry,
    radii: &[f64],
    height: f64,
    rng: &mut ChaCha8Rng,
) -> Result<Vec<Vector3<f64>>, GenerationError> {
    const TRIES_PER_GRAIN: usize = 20_000;
    let n = radii.len();
    // Cells a largest diameter wide: every overlap lies within a cell's neighbours.
    let cell = 2.0 * radii.iter().copied().fold(0.0, f64::max);
    let key = |p: &Vector3<f64>| {
        (
            (p.x / cell).floor() as i64,
            (p.y / cell).floor() as i64,
            (p.z / cell).floor() as i64,
        )
    };
    let mut grid: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
    let mut placed: Vec<Vector3<f64>> = Vec::with_capacity(n);
    let draw = |rng: &mut ChaCha8Rng, r: f64| -> Vector3<f64> {
        let z = rng.random_range(r..height - r);
        match *geom {
            DeviceGeometry::PlaneStrain { l_par, w_par, .. } => Vector3::new(
                rng.random_range(r..l_par - r),
                rng.random_range(r..w_par - r),
                z,
            ),
            DeviceGeometry::Axisymmetric { r_cyl, .. } => {
                // Uniform over the disc of radius R - r.
                let rho = (r_cyl - r) * rng.random::<f64>().sqrt();
                let theta = rng.random_range(0.0..std::f64::consts::TAU);
                Vector3::new(rho * theta.cos(), rho * theta.sin(), z)
            }
        }
    };
    for &r in radii {
        let mut ok = None;
        for _ in 0..TRIES_PER_GRAIN {
            let p = draw(rng, r);
            let (i, j, k) = key(&p);
            let free = (-1..=1).all(|di| {
                (-1..=1).all(|dj| {
                    (-1..=1).all(|dk| {
                        grid.get(&(i + di, j + dj, k + dk)).is_none_or(|v| {
                            v.iter().all(|&q| {
                                let gap = radii[q] + r;
                                (placed[q] - p).norm_squared() >= gap * gap
                            })
                        })
                    })
                })
            });
            if free {
                ok = Some(p);
                break;
            }
        }
        let p = ok.ok_or(GenerationError::Crowded {
            n,
            placed: placed.len(),
        })?;
        grid.entry(key(&p)).or_default().push(placed.len());
        placed.push(p);
    }
    Ok(placed)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Mixed radii, largest first: no two circumscribed spheres overlap and none crosses a
    /// wall of the box or its floor.
    #[test]
    fn the_cloud_keeps_mixed_sizes_apart() {
        let geom = DeviceGeometry::resolve(
            super::super::DeviceKind::PlaneStrain,
            2150,
            &Default::default(),
        );
        let DeviceGeometry::PlaneStrain { l_par, w_par, .. } = geom else {
            unreachable!()
        };
        let mut radii = vec![0.006; 50];
        radii.extend(vec![0.002; 400]);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let height = 0.3;
        let c = random_cloud(&geom, &radii, height, &mut rng).unwrap();
        for i in 0..c.len() {
            let (p, r) = (c[i], radii[i]);
            assert!(p.x >= r && p.x <= l_par - r && p.y >= r && p.y <= w_par - r);
            assert!(p.z >= r && p.z <= height - r);
            for k in 0..i {
                assert!((c[k] - p).norm() >= radii[k] + r, "{k} and {i} overlap");
            }
        }
    }
}
