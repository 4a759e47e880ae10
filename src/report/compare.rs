//! `report --compare A,B`: for two campaigns or groups of runs, per device and metric, the
//! difference of means with its standard error and Welch's t-test p-value.
//!
//! A selector is `CAMPAIGN` or `CAMPAIGN:PATH=VALUE[:PATH=VALUE...]`, e.g.
//! `quick:wall_speed_factor=1000`.

use super::format::plain;
use super::series::{LeftOut, device, left_out, settled_summary};
use super::stats::Summary;
use super::welch::{Welch, welch};
use crate::json_path;
use crate::store::JobRow;
use serde::Serialize;

#[derive(Clone, Debug, PartialEq)]
pub struct Selector {
    pub campaign: String,
    pub filters: Vec<(String, String)>,
}

impl std::str::FromStr for Selector {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let mut parts = s.split(':');
        let campaign = parts.next().unwrap_or_default().trim().to_string();
        if campaign.is_empty() {
            return Err(format!("\"{s}\": a selector starts with a campaign name"));
        }
        let filters = parts
            .map(|f| match f.split_once('=') {
                Some((p, v)) if !p.is_empty() => Ok((p.trim().to_string(), v.trim().to_string())),
                _ => Err(format!("\"{f}\" in \"{s}\": a filter is PATH=VALUE")),
            })
            .collect::<Result<_, _>>()?;
        Ok(Self { campaign, filters })
    }
}

impl std::fmt::Display for Selector {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.campaign)?;
        for (p, v) in &self.filters {
            write!(f, ":{p}={v}")?;
        }
        Ok(())
    }
}

impl Selector {
    pub fn matches(&self, row: &JobRow) -> bool {
        row.campaign == self.campaign
            && self.filters.iter().all(|(p, v)| {
                json_path::get(&row.job, p).is_some_and(|j| {
                    plain(j) == *v
                        || matches!((j.as_f64(), v.parse::<f64>()), (Some(a), Ok(b)) if a == b)
                })
            })
    }
}

/// One side of a comparison.
#[derive(Clone, Debug, Serialize)]
pub struct Side {
    pub stats: Option<Summary>,
    pub left_out: LeftOut,
}

#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    pub device: String,
    pub metric: String,
    pub a: Side,
    pub b: Side,
    /// `None` with fewer than two values on a side.
    pub welch: Option<Welch>,
}

/// `rows`: the runs of both campaigns. One comparison per device present in either side.
pub fn compare(rows: &[JobRow], a: &Selector, b: &Selector, metrics: &[String]) -> Vec<Comparison> {
    let pick = |s: &Selector| -> Vec<&JobRow> { rows.iter().filter(|r| s.matches(r)).collect() };
    let (ra, rb) = (pick(a), pick(b));
    let mut devices: Vec<String> = Vec::new();
    for r in ra.iter().chain(&rb) {
        let d = device(r);
        if !devices.contains(&d) {
            devices.push(d);
        }
    }
    let side = |runs: &[&JobRow], d: &str, m: &str| {
        let runs: Vec<&JobRow> = runs.iter().copied().filter(|r| device(r) == d).collect();
        Side {
            stats: settled_summary(&runs, m),
            left_out: left_out(&runs),
        }
    };
    let mut out = Vec::new();
    for d in &devices {
        for m in metrics {
            let (sa, sb) = (side(&ra, d, m), side(&rb, d, m));
            let welch = match (&sa.stats, &sb.stats) {
                (Some(x), Some(y)) => welch(x, y),
                _ => None,
            };
            out.push(Comparison {
                device: d.clone(),
                metric: m.clone(),
                a: sa,
                b: sb,
                welch,
            });
        }
    }
    out
}
