//! Synthetic end-to-end checks of the calibration loop.

use aor_campaign::calibrate::design::{min_distance, space_filling};
use aor_campaign::calibrate::gp::Gp;
use aor_campaign::calibrate::{
    Outcome, Parameter, PointResult, Round, RoundKind, Settings, Step, StopReason, Target, Warning,
    next_step, summarize,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// A synthetic simulation: mean responses per metric and run noise sd.
struct Sim {
    f: fn(&[f64]) -> Vec<f64>,
    noise: Vec<f64>,
}

fn param(name: &str, lo: f64, hi: f64, tolerance: f64) -> Parameter {
    Parameter {
        name: name.into(),
        lo,
        hi,
        tolerance,
    }
}

fn target(metric: &str, mean: f64, sd: f64, n: u32) -> Target {
    Target {
        metric: metric.into(),
        mean,
        sd,
        n,
        weight: 1.0,
    }
}

fn run_round(sim: &Sim, req: &aor_campaign::calibrate::Request, rng: &mut ChaCha8Rng) -> Round {
    let results = req
        .points
        .iter()
        .map(|x| {
            let mean = (sim.f)(x);
            let values = mean
                .iter()
                .zip(&sim.noise)
                .map(|(m, sd)| {
                    let n = Normal::new(*m, *sd).unwrap();
                    (0..req.seeds_per_point).map(|_| n.sample(rng)).collect()
                })
                .collect();
            PointResult {
                x: x.clone(),
                values,
            }
        })
        .collect();
    Round {
        request: req.clone(),
        results,
    }
}

/// The caller's loop: run what is asked until done.
fn drive(s: &Settings, sim: &Sim, noise_seed: u64) -> (Outcome, Vec<Round>) {
    let mut rng = ChaCha8Rng::seed_from_u64(noise_seed);
    let mut history = Vec::new();
    for _ in 0..200 {
        match next_step(s, &history) {
            Step::Run(req) => {
                assert_eq!(req.round as usize, history.len());
                history.push(run_round(sim, &req, &mut rng));
            }
            Step::Done(o) => return (o, history),
        }
    }
    panic!("calibration did not finish");
}

fn settings(parameters: Vec<Parameter>, targets: Vec<Target>, budget: u32, seed: u64) -> Settings {
    Settings {
        initial_points: 4 + 2 * parameters.len() as u32,
        parameters,
        targets,
        seeds_per_point: 3,
        points_per_round: 2,
        confirm_seeds: 6,
        budget_runs: budget,
        seed,
    }
}

/// Runs `reps` seeded repetitions on two threads; returns (truth, outcome).
fn repeat(
    reps: u64,
    make: &(dyn Fn(u64) -> (Vec<f64>, Settings, Sim) + Sync),
) -> Vec<(Vec<f64>, Outcome)> {
    // CALIB_SEED_OFFSET shifts every seed, to check robustness by hand.
    let offset: u64 = std::env::var("CALIB_SEED_OFFSET")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0);
    let half = reps / 2;
    let work = |range: std::ops::Range<u64>| {
        range
            .map(|r| r + offset)
            .map(|r| {
                let (truth, s, sim) = make(r);
                let (o, history) = drive(&s, &sim, 1000 + r);
                let used: u32 = history
                    .iter()
                    .map(|h| h.request.points.len() as u32 * h.request.seeds_per_point)
                    .sum();
                assert!(used <= s.budget_runs, "budget exceeded");
                (truth, o)
            })
            .collect::<Vec<_>>()
    };
    std::thread::scope(|sc| {
        let a = sc.spawn(|| work(0..half));
        let mut out = work(half..reps);
        let mut first = a.join().unwrap();
        first.append(&mut out);
        first
    })
}

/// Coverage (share within ±2 reported sd) and mean reported sd / spread
/// of the answers, per parameter, for the posterior mean (asserted) and the
/// accepted point (printed).
fn check_coverage(label: &str, runs: &[(Vec<f64>, Outcome)], names: &[&str]) {
    let n = runs.len() as f64;
    let warned: Vec<&Warning> = runs.iter().flat_map(|(_, o)| &o.warnings).collect();
    eprintln!(
        "{label}: {} warnings in {} outcomes: {warned:?}",
        warned.len(),
        runs.len()
    );
    for (j, name) in names.iter().enumerate() {
        for (what, pick) in [("posterior mean", 0), ("accepted", 1)] {
            let ans: Vec<f64> = runs
                .iter()
                .map(|(_, o)| {
                    if pick == 0 {
                        o.posterior.mean[j]
                    } else {
                        o.accepted[j]
                    }
                })
                .collect();
            let inside = runs
                .iter()
                .zip(&ans)
                .filter(|((t, o), a)| (*a - t[j]).abs() <= 2.0 * o.posterior.sd[j])
                .count();
            let m = ans.iter().sum::<f64>() / n;
            let spread = (ans.iter().map(|a| (a - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
            let mean_sd = runs.iter().map(|(_, o)| o.posterior.sd[j]).sum::<f64>() / n;
            let ratio = mean_sd / spread;
            let converged = runs
                .iter()
                .filter(|(_, o)| o.stop == StopReason::Converged)
                .count();
            let runs_used = runs.iter().map(|(_, o)| o.runs_used as f64).sum::<f64>() / n;
            eprintln!(
                "{label} {name} ({what}): coverage {inside}/{} within 2 sd, mean sd {mean_sd:.4}, \
                 sd of answers {spread:.4}, ratio {ratio:.3}, converged {converged}, mean runs {runs_used:.1}",
                runs.len()
            );
            // The reported sd belongs to the posterior after the confirmation
            // round, so it is checked against the posterior mean; the accepted
            // (confirmed) point is the mean before that round and is printed only.
            if pick == 0 {
                assert!(inside >= 90, "{label} {name} ({what}): coverage {inside}");
                assert!(
                    (0.67..=1.5).contains(&ratio),
                    "{label} {name} ({what}): sd ratio {ratio}"
                );
            }
        }
    }
}

fn draw_target(mean: f64, sd: f64, n: u32, rng: &mut ChaCha8Rng) -> f64 {
    mean + Normal::new(0.0, sd / f64::from(n).sqrt())
        .unwrap()
        .sample(rng)
}

fn linear_angle(x: &[f64]) -> Vec<f64> {
    vec![26.0 + 0.45 * x[0]]
}

fn one_parameter(rep: u64, truth: f64) -> (Vec<f64>, Settings, Sim) {
    let mut rng = ChaCha8Rng::seed_from_u64(50_000 + rep);
    let t = draw_target(linear_angle(&[truth])[0], 1.28, 400, &mut rng);
    let s = settings(
        vec![param("friction", 20.0, 50.0, 1.0)],
        vec![target("angle", t, 1.28, 400)],
        60,
        rep,
    );
    (
        vec![truth],
        s,
        Sim {
            f: linear_angle,
            noise: vec![1.5],
        },
    )
}

#[test]
fn calibration_one_parameter_coverage() {
    let runs = repeat(100, &|r| one_parameter(r, 33.0));
    check_coverage("1-parameter", &runs, &["friction"]);
}

fn two_metrics(x: &[f64]) -> Vec<f64> {
    vec![
        26.0 + 0.45 * x[0] + 8.0 * x[1],
        0.40 + 0.002 * x[0] + 0.2 * x[1],
    ]
}

fn two_parameters(rep: u64) -> (Vec<f64>, Settings, Sim) {
    let truth = vec![33.0, 0.2];
    let mut rng = ChaCha8Rng::seed_from_u64(70_000 + rep);
    let f = two_metrics(&truth);
    let targets = vec![
        target("angle", draw_target(f[0], 1.28, 400, &mut rng), 1.28, 400),
        target(
            "void_ratio",
            draw_target(f[1], 0.01, 100, &mut rng),
            0.01,
            100,
        ),
    ];
    let params = vec![
        param("friction", 20.0, 50.0, 1.0),
        param("rolling", 0.0, 0.5, 0.025),
    ];
    let mut s = settings(params, targets, 120, rep);
    s.points_per_round = 3;
    (
        truth,
        s,
        Sim {
            f: two_metrics,
            noise: vec![1.5, 0.01],
        },
    )
}

#[test]
fn calibration_two_parameter_coverage() {
    let runs = repeat(100, &|r| two_parameters(r));
    check_coverage("2-parameter", &runs, &["friction", "rolling"]);
}

fn bimodal(x: &[f64]) -> Vec<f64> {
    vec![45.0 - 0.04 * (x[0] - 35.0).powi(2)]
}

#[test]
fn calibration_bimodal_warns_several_modes() {
    let s = settings(
        vec![param("friction", 20.0, 50.0, 1.0)],
        vec![target("angle", 41.0, 1.28, 400)],
        60,
        7,
    );
    let (o, _) = drive(
        &s,
        &Sim {
            f: bimodal,
            noise: vec![1.5],
        },
        3,
    );
    eprintln!("bimodal outcome: {o:?}");
    let modes = o.warnings.iter().find_map(|w| match w {
        Warning::SeveralModes { modes, .. } => Some(modes.clone()),
        _ => None,
    });
    let modes = modes.expect("SeveralModes warning");
    assert!(
        modes.iter().any(|m| (m - 25.0).abs() < 2.0)
            && modes.iter().any(|m| (m - 45.0).abs() < 2.0)
    );
}

#[test]
fn calibration_target_outside_responses_warns() {
    let s = settings(
        vec![param("friction", 20.0, 50.0, 1.0)],
        vec![target("angle", 60.0, 1.28, 400)],
        60,
        11,
    );
    let (o, _) = drive(
        &s,
        &Sim {
            f: linear_angle,
            noise: vec![1.5],
        },
        5,
    );
    eprintln!("outside outcome: {o:?}");
    let w = o
        .warnings
        .iter()
        .find(|w| matches!(w, Warning::TargetOutsideResponses { .. }));
    let Some(Warning::TargetOutsideResponses { seen_max, .. }) = w else {
        panic!("no warning: {o:?}")
    };
    assert!(*seen_max < 60.0);
    if o.stop == StopReason::Converged {
        let disagrees = o
            .warnings
            .iter()
            .any(|w| matches!(w, Warning::ConfirmationDisagrees { .. }));
        assert!(
            disagrees,
            "confirmation far from an unreachable target: {o:?}"
        );
    }
}

#[test]
fn calibration_is_deterministic_and_within_budget() {
    for rep in 0..3 {
        let (_, s, sim) = if rep < 2 {
            one_parameter(rep, 28.0)
        } else {
            two_parameters(rep)
        };
        let (o, history) = drive(&s, &sim, 99 + rep);
        // Replaying every prefix reaches the same requests and outcome.
        for r in 0..history.len() {
            let a = next_step(&s, &history[..r]);
            assert_eq!(a, next_step(&s, &history[..r]));
            assert_eq!(a, Step::Run(history[r].request.clone()));
        }
        let json = serde_json::to_string(&history).unwrap();
        let replayed: Vec<Round> = serde_json::from_str(&json).unwrap();
        assert_eq!(next_step(&s, &replayed), Step::Done(o.clone()));
        let used: u32 = history
            .iter()
            .map(|h| h.request.points.len() as u32 * h.request.seeds_per_point)
            .sum();
        assert!(used <= s.budget_runs && o.runs_used == used);
        assert_eq!(history[0].request.kind, RoundKind::Design);
        if o.stop == StopReason::Converged {
            let last = &history.last().unwrap().request;
            assert_eq!(last.kind, RoundKind::Confirm);
            assert_eq!(o.accepted, last.points[0]);
        }
        for h in &history {
            for (i, p) in h.request.points.iter().enumerate() {
                assert!(
                    !h.request.points[..i].contains(p),
                    "duplicate point in a round"
                );
            }
        }
    }
}

#[test]
fn calibration_summary_serialises() {
    let (_, s, sim) = two_parameters(5);
    let (o, history) = drive(&s, &sim, 17);
    let sum = summarize(&s, &history);
    assert_eq!(sum.rounds.len(), history.len());
    assert_eq!(sum.curves.len(), 4);
    assert!(
        sum.curves
            .iter()
            .all(|c| c.x.len() == 101 && c.mean.len() == 101)
    );
    let grid = sum.grid.as_ref().expect("d = 2 grid");
    assert_eq!(grid.density.len(), 81);
    let total: f64 = grid.density.iter().flatten().sum();
    assert!((total - 1.0).abs() < 1e-9);
    assert_eq!(sum.outcome.as_ref(), Some(&o));
    let json = serde_json::to_string(&sum).unwrap();
    assert_eq!(
        serde_json::from_str::<aor_campaign::calibrate::Summary>(&json).unwrap(),
        sum
    );
}

fn three_metrics(x: &[f64]) -> Vec<f64> {
    vec![
        20.0 + 10.0 * x[0] + 3.0 * x[1] + 1.0 * x[2],
        5.0 * x[1] - 2.0 * x[2],
    ]
}

#[test]
fn calibration_three_parameters_runs() {
    let params = vec![
        param("a", 0.0, 1.0, 0.05),
        param("b", 0.0, 1.0, 0.05),
        param("c", 0.0, 1.0, 0.05),
    ];
    let targets = vec![target("m0", 26.0, 0.5, 100), target("m1", 1.0, 0.5, 100)];
    let s = settings(params, targets, 60, 3);
    let (o, history) = drive(
        &s,
        &Sim {
            f: three_metrics,
            noise: vec![0.5, 0.5],
        },
        8,
    );
    eprintln!("3-parameter outcome: {o:?}, rounds {}", history.len());
    assert!(o.runs_used <= 60 && history.len() > 1);
    assert!(o.posterior.sd.iter().all(|v| v.is_finite() && *v > 0.0));
    // Two targets for three parameters: a ridge, not separated modes.
    assert!(o.warnings.is_empty(), "{:?}", o.warnings);
}

fn three_bimodal(x: &[f64]) -> Vec<f64> {
    vec![45.0 - 40.0 * (x[0] - 0.5).powi(2), 10.0 * x[1], 10.0 * x[2]]
}

#[test]
fn calibration_three_parameters_bimodal_warns() {
    let params = vec![
        param("a", 0.0, 1.0, 0.05),
        param("b", 0.0, 1.0, 0.05),
        param("c", 0.0, 1.0, 0.05),
    ];
    let targets = vec![
        target("m0", 41.4, 0.5, 100),
        target("m1", 4.0, 0.5, 100),
        target("m2", 6.0, 0.5, 100),
    ];
    let s = settings(params, targets, 90, 4);
    let (o, _) = drive(
        &s,
        &Sim {
            f: three_bimodal,
            noise: vec![0.5, 0.3, 0.3],
        },
        9,
    );
    eprintln!("3-parameter bimodal outcome: {o:?}");
    let modes = o.warnings.iter().find_map(|w| match w {
        Warning::SeveralModes {
            parameter, modes, ..
        } if parameter == "a" => Some(modes.clone()),
        _ => None,
    });
    let modes = modes.expect("SeveralModes for a");
    assert!(
        modes.iter().any(|m| (m - 0.2).abs() < 0.1) && modes.iter().any(|m| (m - 0.8).abs() < 0.1)
    );
    assert!(
        o.warnings
            .iter()
            .all(|w| !matches!(w, Warning::SeveralModes { parameter, .. } if parameter != "a"))
    );
}

#[test]
fn calibration_gp_interpolates_and_shrinks() {
    let x: Vec<Vec<f64>> = (0..6).map(|i| vec![i as f64 / 5.0]).collect();
    let y: Vec<f64> = x.iter().map(|v| (3.0 * v[0]).sin()).collect();
    let gp = Gp::fit(&x, &y, &[0.0; 6]).unwrap();
    let (m, v) = gp.predict(&x);
    for i in 0..6 {
        assert!((m[i] - y[i]).abs() < 1e-3, "{} vs {}", m[i], y[i]);
        assert!(v[i] < 1e-4);
    }
    // Latent variance grows away from the data (here all in [0, 0.6]).
    let xs: Vec<Vec<f64>> = (0..7).map(|i| vec![i as f64 / 10.0]).collect();
    let ys: Vec<f64> = xs.iter().map(|v| (3.0 * v[0]).sin()).collect();
    let noisy = Gp::fit(&xs, &ys, &[0.01; 7]).unwrap();
    let (_, v) = noisy.predict(&[vec![0.3], vec![0.8], vec![1.0]]);
    assert!(v[0] < v[1] && v[1] < v[2], "{v:?}");
    let (_, mid) = noisy.predict(&[vec![0.35]]);
    // More replicates (smaller noise of the mean) at a point shrink it there.
    let more = noisy.with_point(&[0.35], (1.05f64).sin(), 0.001).unwrap();
    let (_, after) = more.predict(&[vec![0.35]]);
    assert!(after[0] < mid[0]);
    let mut noise = vec![0.01; 6];
    noise[2] = 0.001;
    let (_, a) = Gp::fit(&x, &y, &[0.01; 6])
        .unwrap()
        .predict(&[x[2].clone()]);
    let (_, b) = Gp::fit(&x, &y, &noise).unwrap().predict(&[x[2].clone()]);
    assert!(b[0] < a[0]);
}

#[test]
fn calibration_design_inside_and_spread() {
    let bounds = [(20.0, 50.0), (0.0, 0.5)];
    for seed in 0..5 {
        let pts = space_filling(&bounds, 10, seed);
        assert_eq!(pts.len(), 10);
        assert!(pts.iter().all(|p| {
            p.iter()
                .zip(&bounds)
                .all(|(v, (lo, hi))| v >= lo && v <= hi)
        }));
        let unit: Vec<Vec<f64>> = pts
            .iter()
            .map(|p| {
                p.iter()
                    .zip(&bounds)
                    .map(|(v, (lo, hi))| (v - lo) / (hi - lo))
                    .collect()
            })
            .collect();
        let d = min_distance(&unit);
        eprintln!("design seed {seed}: min distance {d:.3}");
        assert!(d > 0.15, "poorly spread design: {d}");
        // Both halves of each axis are covered.
        for j in 0..2 {
            assert!(unit.iter().filter(|u| u[j] < 0.5).count() >= 3);
            assert!(unit.iter().filter(|u| u[j] >= 0.5).count() >= 3);
        }
    }
    assert_ne!(space_filling(&bounds, 10, 1), space_filling(&bounds, 10, 2));
    assert_eq!(space_filling(&bounds, 10, 1), space_filling(&bounds, 10, 1));
}

#[test]
fn calibration_small_budget_and_failed_runs() {
    // A budget below the design: only what fits is asked, then it stops.
    let (_, mut s, sim) = one_parameter(1, 33.0);
    s.budget_runs = 10;
    let Step::Run(req) = next_step(&s, &[]) else {
        panic!("no design")
    };
    assert_eq!((req.points.len(), req.seeds_per_point), (3, 3));
    let (o, history) = drive(&s, &sim, 2);
    assert_eq!(
        (o.stop, o.runs_used, history.len()),
        (StopReason::Budget, 9, 1)
    );
    // Failed runs: drop some values and all values of some points.
    let (_, s, sim) = one_parameter(2, 33.0);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut history: Vec<Round> = Vec::new();
    let outcome = loop {
        match next_step(&s, &history) {
            Step::Run(req) => {
                let mut round = run_round(&sim, &req, &mut rng);
                for (i, p) in round.results.iter_mut().enumerate() {
                    match (history.len() + i) % 4 {
                        0 => p.values[0].truncate(1),
                        1 => p.values[0].clear(),
                        _ => {}
                    }
                }
                history.push(round);
            }
            Step::Done(o) => break o,
        }
    };
    assert!(outcome.runs_used <= s.budget_runs);
    assert!(outcome.posterior.sd[0].is_finite() && outcome.posterior.mean[0].is_finite());
    // Nothing to calibrate: done at once.
    let mut empty = s.clone();
    empty.parameters.clear();
    assert!(matches!(next_step(&empty, &[]), Step::Done(_)));
    assert!(summarize(&empty, &[]).outcome.is_some());
}
