//! `report --measured METRIC=MEAN,SD,N`: each group's settled runs against a measurement
//! (an experiment's mean, standard deviation and sample size), by Welch's test.

use super::Report;
use super::format::{Format, grid, plain, short};
use super::stats::Summary;
use super::welch::{Welch, welch};
use serde::Serialize;

/// A measured value of a metric: `aor_jgs_deg=35.3,0.9,50`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Measured {
    pub metric: String,
    pub mean: f64,
    pub sd: f64,
    pub n: usize,
}

impl std::str::FromStr for Measured {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let usage = || {
            format!("--measured takes METRIC=MEAN,SD,N (e.g. aor_jgs_deg=35.3,0.9,50), got {s:?}")
        };
        let (metric, numbers) = s.split_once('=').ok_or_else(usage)?;
        let parts: Vec<&str> = numbers.split(',').map(str::trim).collect();
        let [mean, sd, n] = parts[..] else {
            return Err(usage());
        };
        let number = |v: &str| v.parse::<f64>().ok().filter(|x| x.is_finite());
        let (Some(mean), Some(sd), Ok(n)) = (number(mean), number(sd), n.parse::<usize>()) else {
            return Err(usage());
        };
        if sd <= 0.0 || n < 2 {
            return Err(format!(
                "--measured {s}: the measurement needs SD > 0 and N >= 2"
            ));
        }
        Ok(Self {
            metric: metric.trim().to_string(),
            mean,
            sd,
            n,
        })
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct MeasuredRow {
    pub campaign: String,
    pub by: Vec<String>,
    pub values: Vec<serde_json::Value>,
    pub metric: String,
    pub simulated: Option<Summary>,
    pub measured: Measured,
    /// `simulated - measured`, its standard error and the two-sided p-value.
    pub welch: Option<Welch>,
}

/// One row per report group and measurement (the reports summarize the measured metrics).
pub fn against(reports: &[Report], measured: &[Measured]) -> Vec<MeasuredRow> {
    let mut rows = Vec::new();
    for r in reports {
        for g in &r.groups {
            for m in measured {
                let Some(i) = r.metrics.iter().position(|x| x == &m.metric) else {
                    continue;
                };
                let reference = Summary::measured(m.mean, m.sd, m.n);
                rows.push(MeasuredRow {
                    campaign: r.campaign.clone(),
                    by: r.by.clone(),
                    values: g.values.clone(),
                    metric: m.metric.clone(),
                    simulated: g.stats[i],
                    measured: m.clone(),
                    welch: g.stats[i].as_ref().and_then(|s| welch(s, &reference)),
                });
            }
        }
    }
    rows
}

pub fn render(rows: &[MeasuredRow], format: Format) -> String {
    if matches!(format, Format::Json | Format::Csv) {
        return serde_json::to_string_pretty(rows).expect("plain data") + "\n";
    }
    let header: Vec<String> = [
        "campaign", "group", "metric", "n", "mean", "std", "measured", "sd", "n", "diff", "se", "p",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let dash = || "-".to_string();
    let table: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            let group: Vec<String> =
                r.by.iter()
                    .zip(&r.values)
                    .map(|(b, v)| format!("{b}={}", plain(v)))
                    .collect();
            let s = r.simulated.as_ref();
            vec![
                r.campaign.clone(),
                group.join(" "),
                r.metric.clone(),
                s.map_or_else(dash, |s| s.n.to_string()),
                s.map_or_else(dash, |s| short(s.mean)),
                s.and_then(|s| s.std).map_or_else(dash, short),
                short(r.measured.mean),
                short(r.measured.sd),
                r.measured.n.to_string(),
                r.welch.map_or_else(dash, |w| short(w.diff)),
                r.welch.map_or_else(dash, |w| short(w.se)),
                r.welch.map_or_else(dash, |w| format!("{:.3}", w.p)),
            ]
        })
        .collect();
    grid(&header, &table, format == Format::Markdown)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_a_measurement_and_names_a_bad_one() {
        let m: Measured = "aor_jgs_deg=35.3,0.9,50".parse().unwrap();
        assert_eq!(
            (m.metric.as_str(), m.mean, m.sd, m.n),
            ("aor_jgs_deg", 35.3, 0.9, 50)
        );
        for bad in [
            "aor_deg",
            "aor_deg=1,2",
            "aor_deg=1,x,3",
            "aor_deg=1,0,5",
            "aor_deg=1,1,1",
        ] {
            let e = bad.parse::<Measured>().unwrap_err();
            assert!(e.contains("--measured"), "{bad}: {e}");
        }
    }
}
