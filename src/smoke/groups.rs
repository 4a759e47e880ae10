//! Which groups of the campaign files a smoke check generates: every group (one seed each),
//! or the covering set, one group for each distinct deposition (the cheapest that has it)
//! and one for each file that none of those is from.

use crate::campaign::Campaign;
use crate::run::Job;
use crate::scene::{DeviceGeometry, Geometry};
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;

/// Groups above this many grains stand in at this many.
pub const MAX_GRAINS: usize = 10_000;

/// The largest time step, as a fraction of `t_ref`, that the time-step confirmation runs
/// all settled at (docs/physics.md#time-step): the screens' larger steps are built to fail.
pub const LARGEST_SETTLING_DT_FRACTION: f64 = 0.5;

/// What a group's generation is built to do.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Expect {
    /// Reach a settled sample.
    Settles,
    /// Stop as unstable (a time-step screen's step beyond the stable range, with the energy
    /// check on) or, with the energy check off, end unstable or unsettled.
    FailsToSettle,
}

/// One group of a campaign file, with the job a smoke check runs for it.
#[derive(Clone, Debug, Serialize)]
pub struct SmokeGroup {
    pub campaign: String,
    /// The group's varied parameters as `path=value`, seed excepted.
    pub label: String,
    /// The group's job at its first seed, `n_part` at most [`MAX_GRAINS`].
    #[serde(skip)]
    pub job: Job,
    /// The group's own grain count, where it is above [`MAX_GRAINS`].
    pub capped_from: Option<usize>,
    /// The group's deposition, as canonical JSON: shape model, device, normal contact
    /// stiffness `kn` (or Hertz–Mindlin's `contact.model` and materials), density, and the deposition protocol: the generation's stop rules
    /// (damping and settling rule), the stability checks and the lengths set apart from the
    /// device's at the group's size (the cloud fraction among them; the moving wall's
    /// travel aside). What acts along the contact's tangent (`ks_over_kn`, `phi_gen`,
    /// `phi_gen_wall`, the run's friction) and the time step are not part of it: the overlaps
    /// and the integration's stability follow the normal spring and the mass, and the
    /// time-step screens' groups built to fail are each in a covering set of their own
    /// accord. `--all` runs every group.
    pub deposition: String,
    pub expect: Expect,
    /// The other groups (`campaign: label`) this one stands for in a covering set.
    pub stands_for: Vec<String>,
}

impl SmokeGroup {
    /// A rough cost, for choosing among groups and ordering their runs: grain-steps per
    /// simulated second, a potential particle's step counted as 30 of a clump's (what
    /// `plan`'s calibrations measure, 27 to 55).
    pub fn cost(&self) -> f64 {
        let (dt, _) = self.job.time_step();
        let per_grain = match self.job.model {
            crate::scene::Model::Clump => 1.0,
            crate::scene::Model::Potential => 30.0,
        };
        self.job.n_part() as f64 / dt * per_grain
    }
}

/// Every group of the campaigns, in file order, one seed each.
pub fn every_group(campaigns: &[Campaign]) -> Vec<SmokeGroup> {
    let mut out = Vec::new();
    for c in campaigns {
        for j in c.jobs.iter().filter(|j| j.replicate == 0) {
            out.push(group_of(&c.name, &j.params, &j.job));
        }
    }
    out
}

/// One group for each distinct deposition (the cheapest built to settle, the first in file
/// order among equals), every group built to fail, then, for each campaign none of
/// them is from, its group with the fewest grains. Each chosen group lists the groups of
/// its deposition that it stands for.
pub fn covering_set(campaigns: &[Campaign]) -> Vec<SmokeGroup> {
    let all = every_group(campaigns);
    // A deposition is shown to settle by a group built to settle.
    let mut by_deposition: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
    for (i, g) in all.iter().enumerate() {
        if g.expect == Expect::Settles {
            by_deposition.entry(&g.deposition).or_default().push(i);
        }
    }
    let cheapest = |members: &[usize]| -> usize {
        *members
            .iter()
            .min_by(|&&i, &&k| all[i].cost().total_cmp(&all[k].cost()).then(i.cmp(&k)))
            .expect("a non-empty list")
    };
    let mut chosen: Vec<usize> = by_deposition.values().map(|m| cheapest(m)).collect();
    chosen.extend((0..all.len()).filter(|&i| all[i].expect == Expect::FailsToSettle));
    // A file is covered by a chosen group of its own, or by one that runs the very job
    // of one of its groups (another file's seed of the same settings).
    for c in campaigns {
        let covered = chosen.iter().any(|&i| {
            all[i].campaign == c.name
                || all
                    .iter()
                    .any(|g| g.campaign == c.name && g.job == all[i].job)
        });
        if !covered {
            let own: Vec<usize> = (0..all.len())
                .filter(|&i| all[i].campaign == c.name)
                .collect();
            if !own.is_empty() {
                chosen.push(cheapest(&own));
            }
        }
    }
    chosen.sort_unstable();
    chosen.dedup();
    chosen
        .into_iter()
        .map(|i| {
            let mut g = all[i].clone();
            g.stands_for = by_deposition
                .get(g.deposition.as_str())
                .filter(|_| g.expect == Expect::Settles)
                .into_iter()
                .flatten()
                .filter(|&&k| k != i)
                .map(|&k| format!("{}: {}", all[k].campaign, all[k].label))
                .collect();
            g
        })
        .collect()
}

fn group_of(campaign: &str, params: &BTreeMap<String, Value>, job: &Job) -> SmokeGroup {
    let label = params
        .iter()
        .map(|(k, v)| match v {
            Value::Object(_) if k == "sizes" => {
                format!("{k}={}", crate::scene::SizeSpec::label_of(v))
            }
            _ => format!("{k}={v}"),
        })
        .collect::<Vec<_>>()
        .join(" ");
    let mut job = job.clone();
    let n = job.n_part();
    let capped_from = (n > MAX_GRAINS).then_some(n);
    if capped_from.is_some() {
        // The same container at the stand-in's size: the default lengths scaled to it, the
        // job's own lengths kept.
        let own = own_lengths(&job);
        job.n_part = Some(MAX_GRAINS);
        job.geometry = DeviceGeometry::resolve(job.device, MAX_GRAINS, &own).as_overrides();
    }
    let (dt, t_ref) = job.time_step();
    let expect = if dt / t_ref > LARGEST_SETTLING_DT_FRACTION * (1.0 + 1e-9) {
        Expect::FailsToSettle
    } else {
        Expect::Settles
    };
    SmokeGroup {
        campaign: campaign.to_string(),
        label,
        deposition: deposition_of(&job),
        job,
        capped_from,
        expect,
        stands_for: Vec::new(),
    }
}

/// The job's JSON reduced to what decides its deposition (see [`SmokeGroup::deposition`]).
fn deposition_of(job: &Job) -> String {
    let mut v = serde_json::to_value(job).expect("plain data");
    let o = v.as_object_mut().expect("a job is an object");
    for k in [
        "seed",
        "n_part",
        "wall_speed_factor",
        "measure",
        "sleep",
        "dt",
        "dt_fraction",
        "phi_gen",
        "phi_gen_wall",
    ] {
        o.remove(k);
    }
    if let Some(Value::Object(c)) = o.get_mut("contact") {
        // The normal spring: the linear law's stiffness, or Hertz–Mindlin's law and materials
        // (absent from a linear job, so its deposition is unchanged).
        let normal = ["kn", "model", "grain_material", "wall_material"];
        c.retain(|k, _| normal.contains(&k.as_str()));
    }
    let mut own = own_lengths(job);
    own.wall_travel = None;
    o.insert(
        "geometry".into(),
        serde_json::to_value(own).expect("plain data"),
    );
    if let Some(Value::Object(s)) = o.get_mut("stop") {
        s.retain(|k, _| k.starts_with("generation_") || k == "check_interval_steps");
    }
    crate::campaign::canonical::canonical_json(&v)
}

/// The lengths a filled job sets apart from its device's at its size (the defaults scale
/// with `n_part`).
fn own_lengths(job: &Job) -> Geometry {
    let defaults = DeviceGeometry::resolve(job.device, job.n_part(), &Geometry::default());
    let defaults = serde_json::to_value(defaults.as_overrides()).expect("plain data");
    let mut own = serde_json::to_value(&job.geometry).expect("plain data");
    if let Value::Object(g) = &mut own {
        g.retain(|k, v| defaults.get(k) != Some(v));
    }
    serde_json::from_value(own).expect("a subset of a geometry")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::expand;

    fn campaign(name: &str, base: &str, vary: &str) -> Campaign {
        let text = format!(r#"{{"name": "{name}", "base": {base}, "vary": {vary}, "seeds": 3}}"#);
        expand::expand(&format!("{name}.json"), &text).unwrap()
    }

    /// Hertz–Mindlin's springs are its materials: a Hertz group is a deposition of its own,
    /// apart from the same job under the linear law (which keeps its deposition).
    #[test]
    fn the_contact_law_is_part_of_a_deposition() {
        let laws = campaign(
            "laws",
            r#"{"device": "plane-strain", "rho": 10000, "grain": "sphere"}"#,
            r#"[{"params": ["contact.model", "contact.grain_material"], "values": [
                ["linear", null],
                ["hertz-mindlin", {"youngs_modulus": 5e7, "poisson_ratio": 0.35}]]}]"#,
        );
        let groups = every_group(std::slice::from_ref(&laws));
        assert_eq!(groups.len(), 2);
        assert_ne!(groups[0].deposition, groups[1].deposition);
        assert!(!groups[0].deposition.contains("model\":\"linear"));
        assert!(groups[1].deposition.contains("hertz-mindlin"));
        assert_eq!(covering_set(&[laws]).len(), 2);
    }

    #[test]
    fn each_deposition_once_at_its_cheapest_and_each_file_once() {
        // Wall speed does not change a deposition: `speeds` has one, at the fewest grains;
        // `dense` has two (its damping); `same` repeats one of `speeds`.
        let speeds = campaign(
            "speeds",
            r#"{"device": "plane-strain", "rho": 10000}"#,
            r#"[{"param": "n_part", "values": [400, 200]},
                {"param": "wall_speed_factor", "values": [10, 100]}]"#,
        );
        let dense = campaign(
            "dense",
            r#"{"device": "plane-strain", "rho": 10000, "n_part": 300}"#,
            r#"[{"param": "stop.generation_damping", "values": [0.3, 0.02]}]"#,
        );
        let same = campaign(
            "same",
            r#"{"device": "plane-strain", "rho": 10000, "n_part": 20000}"#,
            r#"[{"param": "wall_speed_factor", "values": [1]}]"#,
        );
        let all = [speeds, dense, same];
        assert_eq!(every_group(&all).len(), 7);
        let set = covering_set(&all);
        let picked: Vec<(&str, usize)> = set
            .iter()
            .map(|g| (g.campaign.as_str(), g.job.n_part()))
            .collect();
        // speeds' 200 grains stand for the rest of speeds, dense at the default damping and
        // `same`; dense at 0.3 is its own; `same` is there for its file, capped at 10,000.
        assert_eq!(
            picked,
            [("speeds", 200), ("dense", 300), ("same", MAX_GRAINS)]
        );
        assert_eq!(set[0].stands_for.len(), 5, "{:?}", set[0].stands_for);
        assert_eq!(set[2].capped_from, Some(20_000));
        assert!(set.iter().all(|g| g.expect == Expect::Settles));
    }

    #[test]
    fn a_step_beyond_the_stable_range_is_built_to_fail() {
        let screen = campaign(
            "screen",
            r#"{"device": "plane-strain", "rho": 10000, "n_part": 200}"#,
            r#"[{"param": "dt_fraction", "values": [0.5, 0.6]}]"#,
        );
        let set = covering_set(&[screen]);
        let expect: Vec<Expect> = set.iter().map(|g| g.expect).collect();
        assert_eq!(expect, [Expect::Settles, Expect::FailsToSettle]);
    }

    #[test]
    fn a_file_whose_job_another_file_runs_is_covered_by_it() {
        let base = r#"{"device": "plane-strain", "rho": 10000, "n_part": 200}"#;
        let first = campaign("first", base, r#"[{"param": "phi_gen", "values": [35.5]}]"#);
        let twin = campaign("twin", base, r#"[{"param": "phi_gen", "values": [35.5]}]"#);
        let set = covering_set(&[first, twin]);
        assert_eq!(set.len(), 1);
        assert_eq!(set[0].campaign, "first");
        assert!(set[0].stands_for.iter().any(|s| s.starts_with("twin: ")));
    }
}
