//! Size distributions (docs/physics.md#size-distributions): a one-class table runs as the
//! grain alone, bit for bit; the sample realises the table's fractions; the time step, the
//! free fall, the container and every measurement read the classes.

use aor_campaign::measure::{cross_check, read_state};
use aor_campaign::run::{Job, RunOptions, RunResult, WallSpeedFactor, generation_spec, run_job};
use aor_campaign::scene::sizes::SizeSpec;
use aor_campaign::scene::{
    DeviceGeometry, DeviceKind, GenerationStart, RunStatus, Silent, free_fall_overlap, generate,
    generation_height,
};
use serde_json::{Value, json};
use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aor-sizes-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn sizes(v: Value) -> Option<SizeSpec> {
    Some(SizeSpec::from_value(&v).unwrap())
}

/// Two classes of equal mass, the grain and its half: 8 small grains per large one.
fn bidisperse() -> Option<SizeSpec> {
    sizes(json!({"classes": [{"scale": 1, "fraction": 1}, {"scale": 0.5, "fraction": 1}]}))
}

fn small_job(n_part: usize, seed: u64) -> Job {
    let mut job = Job::new(DeviceKind::PlaneStrain);
    job.n_part = Some(n_part);
    job.seed = seed;
    job.rho = 10_000.0;
    job.wall_speed_factor = WallSpeedFactor::Factor(1e4);
    job
}

fn run(job: &Job, dir: &std::path::Path) -> RunResult {
    let (filled, _) = job.filled().unwrap();
    run_job(
        &filled,
        &RunOptions {
            save_sample: Some(dir.join("sample.json")),
            save_state: Some(dir.join("end.json")),
            ..RunOptions::default()
        },
    )
    .unwrap()
}

/// The fields of a result that the physics sets (no wall times, no job, no size table).
fn physics(r: &RunResult) -> Value {
    let mut v = serde_json::to_value(r).unwrap();
    let o = v.as_object_mut().unwrap();
    for k in aor_campaign::run::result::MACHINE_FIELDS {
        o.remove(k);
    }
    for k in ["job", "sizes", "size_ratio", "notes"] {
        o.remove(k);
    }
    v
}

#[test]
fn a_one_class_table_runs_as_the_grain_alone_bit_for_bit() {
    let dir = temp_dir("one-class");
    let plain = small_job(120, 3);
    let mut table = plain.clone();
    table.sizes = sizes(json!({"basis": "number", "classes": [{"fraction": 0.4}]}));
    let (a, b) = (run(&plain, &dir), run(&table, &dir));
    assert_eq!(a.status, RunStatus::Settled);
    assert_eq!(physics(&a), physics(&b));
    // The table was normalised, and said so.
    assert!(
        b.notes.iter().any(|n| n.contains("sum to 0.4")),
        "{:?}",
        b.notes
    );
    assert_eq!(b.size_ratio, Some(1.0));
    assert!(a.sizes.is_none() && a.size_ratio.is_none());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The time step follows the lightest class, the free fall the class that overlaps most,
/// the reference count and the container the solid volume.
#[test]
fn the_step_the_fall_and_the_container_read_the_classes() {
    let mut job = Job::new(DeviceKind::PlaneStrain);
    job.rho = 10_000.0;
    job.sizes = bidisperse();
    let (filled, _) = job.filled().unwrap();
    let mix = filled.mix();
    let (large, small) = (&mix.classes()[0].grain, &mix.classes()[1].grain);
    assert!((small.volume() / large.volume() - 0.125).abs() < 1e-12);
    let (_, t_ref) = filled.time_step();
    assert_eq!(t_ref, (job.rho * small.volume() / filled.contact.kn).sqrt());
    // As many grains as hold the solid volume of the device's 2150 of the grain: 2150 v /
    // (v/9 + 8 v/72) = 2150 * 4.5 = 9675.
    assert_eq!(filled.n_part(), 9675);
    match filled.device_geometry() {
        DeviceGeometry::PlaneStrain { l_par, h_par, .. } => {
            assert!((l_par - 0.10).abs() < 1e-12 && (h_par - 0.19).abs() < 1e-12);
        }
        _ => unreachable!(),
    }
    // A fall through the mix's generation container, v sqrt(m / K_n) / r: the large grain
    // landing on a small one at rest presses its contact with its whole mass, so the mix's
    // is the large class's mass over the small class's radius, twice the large grain's own
    // on a wall (its radius is twice the small one's).
    let height = generation_height(&filled.device_geometry(), &mix, filled.n_part());
    let v = (2.0 * 9.81 * height).sqrt();
    let overlap = |g: &aor_campaign::scene::Grain| {
        v * (job.rho * g.volume() / filled.contact.kn).sqrt() / g.contact_radius()
    };
    let mixed = free_fall_overlap(
        &mix,
        job.rho,
        &filled.contact.model(),
        &filled.device_geometry(),
        filled.n_part(),
    );
    assert_eq!(mixed, filled.free_fall_overlap());
    assert!((overlap(small) / overlap(large) - 0.5f64.sqrt()).abs() < 1e-12);
    assert!((mixed / overlap(large) - 2.0).abs() < 1e-12, "{mixed}");
    // Twice the grains double the solid volume: the lengths grow by 2^(1/3).
    let mut twice = job.clone();
    twice.n_part = Some(2 * 9675);
    let (twice, _) = twice.filled().unwrap();
    match twice.device_geometry() {
        DeviceGeometry::PlaneStrain { l_par, .. } => {
            assert!((l_par - 0.10 * 2f64.cbrt()).abs() < 1e-12, "{l_par}");
        }
        _ => unreachable!(),
    }
}

/// The generation places the classes' counts (largest remainders of the number fractions)
/// and the settled sample keeps what lies in the container. Over 3 seeds of 600 grains the
/// kept sample's mass fraction of the large class lies within 3 standard errors of a
/// multinomial draw of the same size (the counts are not drawn, so the spread is smaller;
/// the trimmed top could only bias it).
#[test]
fn the_sample_realises_the_tables_fractions() {
    for seed in 1..=3 {
        let mut job = small_job(600, seed);
        job.sizes = bidisperse();
        let (filled, _) = job.filled().unwrap();
        let spec = generation_spec(&filled);
        let sample = generate(&spec, GenerationStart::Fresh, &mut Silent).unwrap();
        let counts = spec.mix.counts(600);
        assert_eq!(
            counts,
            vec![67, 533],
            "600/9 and 4800/9 by largest remainder"
        );
        let n = sample.bodies.len();
        let large = sample.bodies.iter().filter(|b| b.template == 0).count();
        let p_number = 1.0 / 9.0;
        let se = (p_number * (1.0 - p_number) / n as f64).sqrt();
        let got = large as f64 / n as f64;
        assert!(
            (got - p_number).abs() < 3.0 * se,
            "seed {seed}: {got} of {n}"
        );
        let mass_large = large as f64 * 8.0 / (large as f64 * 8.0 + (n - large) as f64);
        // d(mass fraction)/d(number fraction) at p = 1/9 is 8 / (1 + 7p)^2 = 2.53.
        assert!(
            (mass_large - 0.5).abs() < 3.0 * 2.53 * se,
            "seed {seed}: mass fraction {mass_large}"
        );
    }
}

/// A bidisperse run: the result's table, the measurements' grain diameter (the
/// mass-weighted mean), the surface points (sphere tops less the largest radius), the JGS
/// apex (the highest sphere top), `N_side` (the mean volume), and the void ratio checked
/// by a direct count as on a sample of one size.
#[test]
fn every_measurement_reads_the_mixed_sample() {
    let dir = temp_dir("bidisperse");
    let mut job = small_job(900, 2);
    job.sizes = bidisperse();
    let r = run(&job, &dir);
    assert_eq!(r.status, RunStatus::Settled, "{:?}", r.diagnostics);
    let table = r.sizes.as_ref().unwrap();
    assert_eq!(table.classes[0].placed + table.classes[1].placed, 900);
    assert_eq!(
        table.classes[0].in_sample + table.classes[1].in_sample,
        r.initial_particles
    );
    assert!((r.size_ratio.unwrap() - 2.0).abs() < 1e-12);
    let (filled, _) = job.filled().unwrap();
    let mix = filled.mix();
    let radii = mix.circumscribed_radii();

    let end = read_state(&dir.join("end.json")).unwrap();
    let (mut md, mut m) = (0.0, 0.0);
    for b in &end.bodies {
        let k = if b.volume == mix.classes()[0].grain.volume() {
            0
        } else {
            1
        };
        md += b.mass * 2.0 * radii[k];
        m += b.mass;
    }
    assert!(
        (end.grain_diameter - md / m).abs() < 1e-15,
        "{}",
        end.grain_diameter
    );
    let r_max = mix.classes()[0].grain.template().max_radius();
    for p in aor_campaign::measure::surface::outer_surface(&end) {
        let s = end.bodies[p.body]
            .spheres
            .iter()
            .find(|s| (s.center.x, s.center.y) == (p.position.x, p.position.y))
            .expect("the point is one of its grain's spheres");
        assert!((p.y_tilde - (s.center.z + s.radius - r_max)).abs() < 1e-15);
    }
    let apex = aor_campaign::measure::jgs::highest_point(&end).unwrap();
    let top = end
        .bodies
        .iter()
        .flat_map(|b| &b.spheres)
        .map(|s| s.center.z + s.radius)
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(apex.z, top);
    assert!(r.measurements.aor_deg.is_some() && r.measurements.aor_jgs_deg.is_some());

    let e0 = r
        .measurements
        .void_ratio_initial_reference
        .or(r.measurements.void_ratio_initial)
        .unwrap();
    let l_par = match filled.device_geometry() {
        DeviceGeometry::PlaneStrain { l_par, .. } => l_par,
        _ => unreachable!(),
    };
    assert_eq!(
        r.n_side.unwrap(),
        l_par / (mix.mean_volume() * (1.0 + e0)).cbrt()
    );
    let sample = read_state(&dir.join("sample.json")).unwrap();
    // Every pair of overlapping spheres of two grains, large or small, is a contact of the
    // sample (the broad phase's cells follow the largest sphere, its skin the smallest),
    // and Z counts them. The contacts are those of the step's forces, the positions those
    // after its move: a pair may have parted by that step's travel since (counted within
    // 1e-3 of the small sphere's radius).
    let spheres: Vec<(usize, &aor_campaign::measure::snapshot::Sphere)> = (sample.bodies.iter())
        .enumerate()
        .flat_map(|(b, body)| body.spheres.iter().map(move |s| (b, s)))
        .collect();
    let (mut touching, mut near) = (0, 0);
    let margin = 1e-3 * mix.classes()[1].grain.template().min_radius();
    for i in 0..spheres.len() {
        for k in i + 1..spheres.len() {
            let ((a, p), (b, q)) = (spheres[i], spheres[k]);
            let d = (p.center - q.center).norm();
            touching += usize::from(a != b && d < p.radius + q.radius);
            near += usize::from(a != b && d < p.radius + q.radius + margin);
        }
    }
    let grain_contacts = (sample.contacts.iter())
        .filter(|c| matches!(c.b, aor_campaign::measure::snapshot::Other::Body(_)))
        .count();
    assert!(
        touching <= grain_contacts && grain_contacts <= near,
        "{touching} overlapping, {grain_contacts} contacts, {near} within the margin"
    );
    let z = r.measurements.coordination_initial.unwrap();
    assert_eq!(z, 2.0 * grain_contacts as f64 / sample.bodies.len() as f64);
    let mixed = cross_check(&sample, &[], 200_000, 1);
    let e_sub = r.measurements.void_ratio_initial.unwrap();
    // One size, the same count on the same settings.
    let one = run(&small_job(900, 2), &dir);
    let one_sample = read_state(&dir.join("sample.json")).unwrap();
    let single = cross_check(&one_sample, &[], 200_000, 1);
    let e_one = one.measurements.void_ratio_initial.unwrap();
    // The central cube (0.4 of the smallest extent) against the sub-volume method: within
    // 0.02 on samples of the study's size (docs/physics.md#initial-void-ratio); these hold
    // a tenth of its grains and 3 binomial standard errors of the count are added.
    for (what, c, e) in [("mixed", &mixed, e_sub), ("one size", &single, e_one)] {
        let cube = &c.cubes[0];
        assert!(
            (cube.void_ratio - e).abs() < 0.04 + 3.0 * cube.void_ratio_se,
            "{what}: cube {} against sub-volume {e}",
            cube.void_ratio
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_size_class_names_a_grain_file_beside_the_job() {
    let dir = temp_dir("class-file");
    std::fs::write(dir.join("ball.json"), r#"{"spheres": [[0, 0, 0, 0.003]]}"#).unwrap();
    let text = r#"{"device": "plane-strain", "sizes": {"basis": "number", "classes": [
        {"fraction": 1}, {"grain": "ball.json", "fraction": 1}]}}"#;
    let job = Job::from_json_beside(text, &dir).unwrap();
    let (filled, _) = job.filled().unwrap();
    let mix = filled.mix();
    assert_eq!(mix.classes().len(), 2);
    assert!(mix.classes().iter().any(|c| c.grain.name() == "ball"));
    assert!(
        Job::from_json(text)
            .unwrap_err()
            .contains("is read when its campaign or job file is")
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn potential_particles_take_one_size() {
    let mut job = Job::new(DeviceKind::PlaneStrain);
    job.model = aor_campaign::scene::Model::Potential;
    job.contact.damping = aor_campaign::dem::DampingRecipe::Ratio;
    job.sizes = bidisperse();
    let e = job.filled().unwrap_err();
    assert!(
        e.contains("sizes: size distributions are built for clump grains"),
        "{e}"
    );
}

/// A mixed sample's run is the same on 1 and 2 threads, every loop split to single items
/// (a small scene's loops would not split in sized pieces, and the test could not fail).
#[test]
fn a_mixed_run_does_not_depend_on_the_thread_count() {
    let mut job = small_job(150, 5);
    job.sizes = bidisperse();
    let (filled, _) = job.filled().unwrap();
    let in_pool = |threads| {
        aor_campaign::dem::split::finest_on(threads, || {
            physics(&run_job(&filled, &RunOptions::default()).unwrap())
        })
        .unwrap()
    };
    assert_eq!(in_pool(1), in_pool(2));
}
