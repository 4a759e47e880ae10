//! `report --equivalence FILE`: is a cheaper setting *equivalent* to the reference, not
//! merely "not significantly different"? Per device, step and metric, two one-sided Welch
//! tests (TOST) of the difference of means against a margin written in a file before the
//! runs. A step is free when every metric is equivalent, none of its runs was left out,
//! and the same holds for every smaller step tested.

use super::series::{LeftOut, device, left_out, settled_summary};
use super::stats::Summary;
use super::welch::welch;
use crate::store::JobRow;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, StudentsT};
use std::collections::BTreeMap;

/// The file: which campaign, which parameter, the reference value and the margins per
/// device and metric (in the metric's units).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EquivalenceSpec {
    pub campaign: String,
    /// Where the margins come from, for the reader.
    #[serde(default)]
    pub description: String,
    /// The job parameter that varies (a JSON path, e.g. `dt_fraction`).
    pub x: String,
    /// The reference value: a number, or a name (`"interior-point"`).
    pub reference: Level,
    /// Each one-sided test's level.
    #[serde(default = "default_alpha")]
    pub alpha: f64,
    pub margins: BTreeMap<String, BTreeMap<String, f64>>,
}

fn default_alpha() -> f64 {
    0.05
}

/// A value of the varied parameter: a number (the steps tested in ascending order) or a
/// name (the steps in the campaign's order).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(untagged)]
pub enum Level {
    Number(f64),
    Name(String),
}

impl Level {
    fn of(v: &serde_json::Value) -> Option<Self> {
        match v {
            serde_json::Value::String(s) => Some(Self::Name(s.clone())),
            v => v.as_f64().map(Self::Number),
        }
    }

    fn same(&self, o: &Self) -> bool {
        match (self, o) {
            (Self::Number(a), Self::Number(b)) => {
                (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-300)
            }
            (a, b) => a == b,
        }
    }
}

impl std::fmt::Display for Level {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Number(x) => write!(f, "{x}"),
            Self::Name(s) => write!(f, "{s}"),
        }
    }
}

/// The runs grouped by their value of `x` (a job's JSON path): numbers ascending, names in
/// the order they first appear; runs without a value are left out.
fn by_level<'a>(runs: &[&'a JobRow], x: &str) -> Vec<(Level, Vec<&'a JobRow>)> {
    let mut out: Vec<(Level, Vec<&JobRow>)> = Vec::new();
    for r in runs {
        let Some(v) = crate::json_path::get(&r.job, x).and_then(Level::of) else {
            continue;
        };
        match out.iter_mut().find(|s| s.0 == v) {
            Some(s) => s.1.push(r),
            None => out.push((v, vec![r])),
        }
    }
    if out.iter().all(|(v, _)| matches!(v, Level::Number(_))) {
        out.sort_by(|a, b| match (&a.0, &b.0) {
            (Level::Number(x), Level::Number(y)) => x.total_cmp(y),
            _ => std::cmp::Ordering::Equal,
        });
    }
    out
}

impl EquivalenceSpec {
    /// Reads and checks the file; errors name the file and the bad field.
    pub fn load(path: &std::path::Path) -> Result<Self, String> {
        let file = path.display();
        let text = std::fs::read_to_string(path).map_err(|e| format!("{file}: {e}"))?;
        if let Some(at) = crate::json_keys::first_duplicate(&text) {
            return Err(format!(
                "{file}: {at}: {}",
                crate::json_keys::duplicate_message(&at)
            ));
        }
        let spec: Self = serde_json::from_str(&text).map_err(|e| format!("{file}: {e}"))?;
        spec.check().map_err(|e| format!("{file}: {e}"))?;
        Ok(spec)
    }

    pub fn check(&self) -> Result<(), String> {
        if !(self.alpha > 0.0 && self.alpha < 0.5) {
            return Err(format!("alpha: must lie in (0, 0.5), got {}", self.alpha));
        }
        if let Level::Number(x) = self.reference
            && !x.is_finite()
        {
            return Err("reference: must be a finite number or a name".into());
        }
        if self.margins.is_empty() {
            return Err("margins: give at least one device".into());
        }
        for (device, metrics) in &self.margins {
            if metrics.is_empty() {
                return Err(format!("margins.{device}: give at least one metric"));
            }
            for (m, v) in metrics {
                super::check_metrics(std::slice::from_ref(m))
                    .map_err(|e| format!("margins.{device}.{m}: {e}"))?;
                if !(v.is_finite() && *v > 0.0) {
                    return Err(format!(
                        "margins.{device}.{m}: a margin must be a positive number, got {v}"
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Two one-sided tests of `H0: |mean_a - mean_ref| >= margin`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Tost {
    /// `mean_a - mean_ref`.
    pub diff: f64,
    pub se: f64,
    /// Welch–Satterthwaite.
    pub dof: f64,
    /// The `1 - 2 alpha` confidence interval of `diff`.
    pub lo: f64,
    pub hi: f64,
    pub margin: f64,
    /// The larger of the two one-sided p-values.
    pub p: f64,
    pub equivalent: bool,
}

/// `None` with fewer than two runs on a side or no spread at all.
pub fn tost(a: &Summary, reference: &Summary, margin: f64, alpha: f64) -> Option<Tost> {
    let w = welch(a, reference)?;
    let t = StudentsT::new(0.0, 1.0, w.dof).ok()?;
    let p_low = 1.0 - t.cdf((w.diff + margin) / w.se);
    let p_high = t.cdf((w.diff - margin) / w.se);
    let p = p_low.max(p_high);
    let half = t.inverse_cdf(1.0 - alpha) * w.se;
    Some(Tost {
        diff: w.diff,
        se: w.se,
        dof: w.dof,
        lo: w.diff - half,
        hi: w.diff + half,
        margin,
        p,
        equivalent: p < alpha,
    })
}

#[derive(Clone, Debug, Serialize)]
pub struct MetricTest {
    pub metric: String,
    pub step: Option<Summary>,
    pub reference: Option<Summary>,
    pub tost: Option<Tost>,
}

#[derive(Clone, Debug, Serialize)]
pub struct StepTest {
    pub x: Level,
    pub runs: usize,
    pub left_out: LeftOut,
    pub tests: Vec<MetricTest>,
    /// Every metric equivalent and no run left out.
    pub equivalent: bool,
    /// Equivalent, and so is every smaller step tested.
    pub free: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct DeviceEquivalence {
    pub device: String,
    pub reference: Level,
    pub reference_runs: usize,
    pub reference_left_out: LeftOut,
    /// Ascending `x` (or the campaign's order of names), the reference left out.
    pub steps: Vec<StepTest>,
    pub largest_free: Option<Level>,
}

/// The campaign's runs (`rows`), tested per device named in the spec's margins.
pub fn equivalence(
    rows: &[JobRow],
    spec: &EquivalenceSpec,
) -> Result<Vec<DeviceEquivalence>, String> {
    let mut out = Vec::new();
    for (dev, margins) in &spec.margins {
        let runs: Vec<&JobRow> = rows.iter().filter(|r| device(r) == *dev).collect();
        if runs.is_empty() {
            return Err(format!(
                "margins.{dev}: campaign \"{}\" has no runs of that device",
                spec.campaign
            ));
        }
        let (refs, others): (Vec<_>, Vec<_>) = by_level(&runs, &spec.x)
            .into_iter()
            .partition(|(x, _)| x.same(&spec.reference));
        let Some((_, refs)) = refs.into_iter().next() else {
            return Err(format!(
                "reference: no {dev} run of campaign \"{}\" has {} = {}",
                spec.campaign, spec.x, spec.reference
            ));
        };
        let mut steps = Vec::new();
        let mut all_so_far = true;
        for (x, set) in others {
            let tests: Vec<MetricTest> = margins
                .iter()
                .map(|(m, &margin)| {
                    let (s, r) = (settled_summary(&set, m), settled_summary(&refs, m));
                    let tost = match (&s, &r) {
                        (Some(s), Some(r)) => tost(s, r, margin, spec.alpha),
                        _ => None,
                    };
                    MetricTest {
                        metric: m.clone(),
                        step: s,
                        reference: r,
                        tost,
                    }
                })
                .collect();
            let lo = left_out(&set);
            let equivalent =
                lo.total() == 0 && tests.iter().all(|t| t.tost.is_some_and(|t| t.equivalent));
            all_so_far &= equivalent;
            steps.push(StepTest {
                x,
                runs: set.len(),
                left_out: lo,
                tests,
                equivalent,
                free: all_so_far,
            });
        }
        out.push(DeviceEquivalence {
            device: dev.clone(),
            reference: spec.reference.clone(),
            reference_runs: refs.len(),
            reference_left_out: left_out(&refs),
            largest_free: steps.iter().rev().find(|s| s.free).map(|s| s.x.clone()),
            steps,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::stats::summarize;

    #[test]
    fn tost_matches_a_hand_computation() {
        // a: mean 20, s^2 2.5, n 5; b: mean 22, s^2 1, n 3 (as in the Welch test): diff -2,
        // se sqrt(5/6) = 0.912871, dof 100/17.
        let a = summarize(&[18.0, 19.0, 20.0, 21.0, 22.0]).unwrap();
        let b = summarize(&[21.0, 22.0, 23.0]).unwrap();
        let t = StudentsT::new(0.0, 1.0, 100.0 / 17.0).unwrap();
        let se = (5.0f64 / 6.0).sqrt();
        // Margin 4: the binding side is diff > -4, t = 2 / se; p = 1 - T(2.19089).
        let r = tost(&a, &b, 4.0, 0.05).unwrap();
        assert!((r.p - (1.0 - t.cdf(2.0 / se))).abs() < 1e-12, "{r:?}");
        assert!(r.p < 0.05 && r.equivalent);
        // The 90 % interval lies inside (-4, 4) exactly when equivalent.
        assert!(r.lo > -4.0 && r.hi < 4.0);
        // Margin 2: the difference sits on the margin, p = 1/2.
        let r = tost(&a, &b, 2.0, 0.05).unwrap();
        assert!((r.p - 0.5).abs() < 1e-12 && !r.equivalent, "{r:?}");
        assert!(r.lo < -2.0);
    }

    #[test]
    fn more_runs_make_a_small_difference_equivalent() {
        // Same means and spread, n 3 against n 30 per side: the interval narrows.
        let few = |m: f64| summarize(&[m - 1.0, m, m + 1.0]).unwrap();
        let many = |m: f64| {
            let v: Vec<f64> = (0..30).map(|i| m + [-1.0, 0.0, 1.0][i % 3]).collect();
            summarize(&v).unwrap()
        };
        assert!(!tost(&few(10.2), &few(10.0), 1.0, 0.05).unwrap().equivalent);
        assert!(
            tost(&many(10.2), &many(10.0), 1.0, 0.05)
                .unwrap()
                .equivalent
        );
    }

    /// Campaign `c`, `dt_fraction` against 0.1, one plane-strain margin.
    pub(super) fn plane_strain_spec(metric: &str, margin: f64) -> EquivalenceSpec {
        EquivalenceSpec {
            campaign: "c".into(),
            description: String::new(),
            x: "dt_fraction".into(),
            reference: Level::Number(0.1),
            alpha: 0.05,
            margins: BTreeMap::from([(
                "plane-strain".to_string(),
                BTreeMap::from([(metric.to_string(), margin)]),
            )]),
        }
    }

    #[test]
    fn a_bad_margin_is_named() {
        let mut spec = plane_strain_spec("aor_deg", -1.0);
        let e = spec.check().unwrap_err();
        assert!(
            e.contains("margins.plane-strain.aor_deg") && e.contains("-1"),
            "{e}"
        );
        spec.margins.get_mut("plane-strain").unwrap().clear();
        spec.margins
            .get_mut("plane-strain")
            .unwrap()
            .insert("aor".into(), 1.0);
        let e = spec.check().unwrap_err();
        assert!(e.contains("margins.plane-strain.aor") && e.contains("unknown metric"));
        spec.alpha = 0.7;
        assert!(spec.check().unwrap_err().starts_with("alpha"));
    }
}

#[cfg(test)]
mod campaign_tests {
    use super::*;
    use serde_json::json;

    fn run(id: i64, dev: &str, dt: f64, status: &str, aor: f64) -> JobRow {
        crate::report::series::test_row(
            id,
            json!({ "device": dev, "dt_fraction": dt }),
            json!({ "status": status, "aor_deg": aor }),
        )
    }

    #[test]
    fn a_step_is_free_only_when_every_smaller_step_is_equivalent() {
        let spread = [-1.0, -0.5, 0.0, 0.5, 1.0];
        let mut rows = Vec::new();
        let mut id = 0;
        // 0.2 is off by 3 (outside the margin 1), 0.3 equal, 0.4 equal but one run unstable.
        for (dt, shift) in [(0.1, 0.0), (0.2, 3.0), (0.3, 0.0), (0.4, 0.0)] {
            for k in 0..40 {
                id += 1;
                let status = if dt == 0.4 && k == 0 {
                    "unstable"
                } else {
                    "settled"
                };
                rows.push(run(
                    id,
                    "plane-strain",
                    dt,
                    status,
                    36.0 + shift + spread[k % 5],
                ));
            }
        }
        let spec = super::tests::plane_strain_spec("aor_deg", 1.0);
        let d = &equivalence(&rows, &spec).unwrap()[0];
        let verdicts: Vec<(Level, bool, bool)> = d
            .steps
            .iter()
            .map(|s| (s.x.clone(), s.equivalent, s.free))
            .collect();
        let n = Level::Number;
        assert_eq!(
            verdicts,
            [
                (n(0.2), false, false),
                (n(0.3), true, false),
                (n(0.4), false, false)
            ]
        );
        assert_eq!(d.steps[2].left_out.unstable, 1);
        assert_eq!(d.largest_free, None);
        // Without the 0.2 runs, 0.3 is free; 0.4 still is not (a run was unstable).
        rows.retain(|r| r.job["dt_fraction"] != json!(0.2));
        let d = &equivalence(&rows, &spec).unwrap()[0];
        assert_eq!(d.largest_free, Some(Level::Number(0.3)));
        let mut wrong = spec.clone();
        wrong.margins.insert(
            "axisymmetric".into(),
            BTreeMap::from([("aor_deg".to_string(), 1.0)]),
        );
        assert!(
            equivalence(&rows, &wrong)
                .unwrap_err()
                .contains("margins.axisymmetric")
        );
    }

    /// A parameter of names: the reference by name, the other names in campaign order; a
    /// file's string reference is read as a name.
    #[test]
    fn a_named_reference_tests_the_other_names() {
        let spread = [-1.0, -0.5, 0.0, 0.5, 1.0];
        let mut rows = Vec::new();
        for (k, (solver, shift)) in [("interior-point", 0.0), ("newton", 0.1), ("other", 2.5)]
            .iter()
            .flat_map(|s| std::iter::repeat_n(*s, 30))
            .enumerate()
        {
            rows.push(crate::report::series::test_row(
                k as i64,
                json!({ "device": "plane-strain", "potential_solver": solver }),
                json!({ "status": "settled", "aor_deg": 36.0 + shift + spread[k % 5] }),
            ));
        }
        let spec: EquivalenceSpec = serde_json::from_value(json!({
            "campaign": "c", "x": "potential_solver", "reference": "interior-point",
            "margins": { "plane-strain": { "aor_deg": 1.0 } }
        }))
        .unwrap();
        spec.check().unwrap();
        let d = &equivalence(&rows, &spec).unwrap()[0];
        assert_eq!(d.reference_runs, 30);
        let verdicts: Vec<(Level, bool)> = (d.steps.iter())
            .map(|s| (s.x.clone(), s.equivalent))
            .collect();
        let name = |s: &str| Level::Name(s.into());
        assert_eq!(verdicts, [(name("newton"), true), (name("other"), false)]);
        assert_eq!(d.largest_free, Some(name("newton")));
    }
}
