//! Reading the store: campaigns, job counts by state, and one row per job with its result
//! columns (what `status`, `report` and `export` show).

use super::{Result, Store};
use rusqlite::types::ValueRef;
use serde::Serialize;
use serde_json::{Map, Value};

#[derive(Clone, Debug, Serialize)]
pub struct CampaignRow {
    pub name: String,
    pub description: String,
    pub file_path: String,
    pub varying: Vec<String>,
}

/// Jobs of a campaign by state (current jobs only), and timing for throughput.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct StateCounts {
    pub pending: usize,
    pub running: usize,
    /// Stopped with a checkpoint; they go on from it when run again.
    pub interrupted: usize,
    pub done: usize,
    pub failed: usize,
    /// Cancelled before they ran (the status page's control); not run.
    pub cancelled: usize,
    /// Earliest start and latest finish among finished jobs, unix s.
    pub first_started_at: Option<f64>,
    pub last_finished_at: Option<f64>,
    /// Mean wall time of a finished job, s.
    pub mean_job_s: Option<f64>,
}

/// One job with its result's columns (empty without a result).
#[derive(Clone, Debug, Serialize)]
pub struct JobRow {
    pub id: i64,
    pub campaign: String,
    pub key: String,
    pub state: String,
    pub attempts: i64,
    pub seed: u64,
    pub replicate: i64,
    pub params: Map<String, Value>,
    pub job: Value,
    pub error: Option<String>,
    pub result: Map<String, Value>,
}

impl JobRow {
    /// Whether the run counts in statistics: done, and its result settled.
    pub fn settled(&self) -> bool {
        self.state == "done" && self.result.get("status").and_then(Value::as_str) == Some("settled")
    }
}

/// A job that is running, interrupted, or out at Slurm, with its progress record as the
/// local pool stored it (cluster jobs keep theirs in a file).
#[derive(Clone, Debug)]
pub struct ActiveJob {
    pub key: String,
    pub state: String,
    pub progress: Option<String>,
}

/// Everything the store has of one job, for the status page's run page.
#[derive(Clone, Debug, Serialize)]
pub struct JobDetail {
    pub id: i64,
    pub campaign: String,
    pub key: String,
    pub state: String,
    pub attempts: i64,
    pub seed: u64,
    pub params: Value,
    pub job: Value,
    pub error: Option<String>,
    pub lease_owner: Option<String>,
    pub lease_expires_at: Option<f64>,
    pub started_at: Option<f64>,
    pub finished_at: Option<f64>,
    /// The progress record (JSON) the pool kept with the heartbeat.
    pub progress: Option<String>,
    /// The whole result, as `simulate --json` prints it.
    pub result: Option<Value>,
}

impl StateCounts {
    /// Jobs not finished: pending, running or interrupted.
    pub fn left(&self) -> usize {
        self.pending + self.running + self.interrupted
    }

    /// Finished jobs per hour since the first one started, up to `now` while jobs run
    /// (else up to the last finish), and at that pace the time left, s.
    pub fn pace(&self, now: f64) -> (Option<f64>, Option<f64>) {
        let finished = self.done + self.failed;
        let end = if self.running > 0 {
            Some(now)
        } else {
            self.last_finished_at
        };
        let per_hour = match (self.first_started_at, end) {
            (Some(a), Some(b)) if b > a && finished > 0 => Some(finished as f64 * 3600.0 / (b - a)),
            _ => None,
        };
        (per_hour, per_hour.map(|r| self.left() as f64 * 3600.0 / r))
    }
}

impl Store {
    /// One job with its lease, progress record and result; `None` when there is no such id.
    pub fn job_detail(&self, id: i64) -> Result<Option<JobDetail>> {
        use rusqlite::OptionalExtension;
        let parse = |t: Option<String>| t.and_then(|t| serde_json::from_str(&t).ok());
        self.conn
            .query_row(
                "SELECT j.id, j.campaign, j.key, j.state, j.attempts, j.seed, j.params, j.job,
                        j.error, j.lease_owner, j.lease_expires_at, j.started_at, j.finished_at,
                        j.progress, r.result_json
                 FROM jobs j LEFT JOIN results r ON r.job_id = j.id WHERE j.id = ?1",
                [id],
                |r| {
                    Ok(JobDetail {
                        id: r.get(0)?,
                        campaign: r.get(1)?,
                        key: r.get(2)?,
                        state: r.get(3)?,
                        attempts: r.get(4)?,
                        seed: r.get::<_, i64>(5)? as u64,
                        params: parse(r.get(6)?).unwrap_or_default(),
                        job: parse(r.get(7)?).unwrap_or_default(),
                        error: r.get(8)?,
                        lease_owner: r.get(9)?,
                        lease_expires_at: r.get(10)?,
                        started_at: r.get(11)?,
                        finished_at: r.get(12)?,
                        progress: r.get(13)?,
                        result: parse(r.get(14)?),
                    })
                },
            )
            .optional()
            .map_err(|e| self.err(e))
    }

    /// The current jobs of `campaign` that are running or interrupted, or pending with a
    /// Slurm array (out at the cluster), in expansion order.
    pub fn active_jobs(&self, campaign: &str) -> Result<Vec<ActiveJob>> {
        let mut stmt = self
            .conn
            .prepare(
                "SELECT key, state, progress FROM jobs WHERE campaign = ?1 AND current = 1
                   AND (state IN ('running', 'interrupted')
                        OR (state = 'pending' AND slurm_array_id IS NOT NULL))
                 ORDER BY position",
            )
            .map_err(|e| self.err(e))?;
        stmt.query_map([campaign], |r| {
            Ok(ActiveJob {
                key: r.get(0)?,
                state: r.get(1)?,
                progress: r.get(2)?,
            })
        })
        .map_err(|e| self.err(e))?
        .collect::<rusqlite::Result<Vec<_>>>()
        .map_err(|e| self.err(e))
    }

    pub fn campaigns(&self) -> Result<Vec<CampaignRow>> {
        let mut stmt = self
            .conn
            .prepare("SELECT name, description, file_path, varying FROM campaigns ORDER BY created_at, name")
            .map_err(|e| self.err(e))?;
        let rows = stmt
            .query_map([], |r| {
                Ok(CampaignRow {
                    name: r.get(0)?,
                    description: r.get(1)?,
                    file_path: r.get(2)?,
                    varying: serde_json::from_str(&r.get::<_, String>(3)?).unwrap_or_default(),
                })
            })
            .map_err(|e| self.err(e))?
            .collect::<rusqlite::Result<Vec<_>>>()
            .map_err(|e| self.err(e))?;
        Ok(rows)
    }

    pub fn counts(&self, campaign: &str) -> Result<StateCounts> {
        let mut out = StateCounts::default();
        let mut stmt = self
            .conn
            .prepare("SELECT state, count(*) FROM jobs WHERE campaign = ?1 AND current = 1 GROUP BY state")
            .map_err(|e| self.err(e))?;
        let states = stmt
            .query_map([campaign], |r| {
                Ok((r.get::<_, String>(0)?, r.get::<_, i64>(1)?))
            })
            .map_err(|e| self.err(e))?
            .collect::<rusqlite::Result<Vec<_>>>()
            .map_err(|e| self.err(e))?;
        for (state, n) in states {
            let n = n as usize;
            match state.as_str() {
                "pending" => out.pending = n,
                "running" => out.running = n,
                "interrupted" => out.interrupted = n,
                "cancelled" => out.cancelled = n,
                "done" => out.done = n,
                _ => out.failed = n,
            }
        }
        (out.first_started_at, out.last_finished_at, out.mean_job_s) = self
            .conn
            .query_row(
                "SELECT min(started_at), max(finished_at), avg(finished_at - started_at) FROM jobs
                 WHERE campaign = ?1 AND current = 1 AND state IN ('done', 'failed')",
                [campaign],
                |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)),
            )
            .map_err(|e| self.err(e))?;
        Ok(out)
    }

    /// Every current job of `campaign` (or of all campaigns), in expansion order.
    pub fn job_rows(&self, campaign: Option<&str>) -> Result<Vec<JobRow>> {
        let mut stmt = self
            .conn
            .prepare(
                "SELECT j.id, j.campaign, j.key, j.state, j.attempts, j.seed, j.replicate, j.params, j.job, j.error, r.*
                 FROM jobs j LEFT JOIN results r ON r.job_id = j.id
                 WHERE j.current = 1 AND (?1 IS NULL OR j.campaign = ?1)
                 ORDER BY j.campaign, j.position",
            )
            .map_err(|e| self.err(e))?;
        let names: Vec<String> = stmt.column_names().map(|s| s.to_string()).collect();
        let rows = stmt
            .query_map([campaign], |r| {
                let mut result = Map::new();
                let has_result = !matches!(r.get_ref(10)?, ValueRef::Null);
                if has_result {
                    for (i, name) in names.iter().enumerate().skip(11) {
                        if name == "result_json" {
                            continue;
                        }
                        result.insert(name.clone(), json_of(r.get_ref(i)?));
                    }
                }
                let text = |i: usize| -> rusqlite::Result<Value> {
                    Ok(serde_json::from_str(&r.get::<_, String>(i)?).unwrap_or_default())
                };
                Ok(JobRow {
                    id: r.get(0)?,
                    campaign: r.get(1)?,
                    key: r.get(2)?,
                    state: r.get(3)?,
                    attempts: r.get(4)?,
                    seed: r.get::<_, i64>(5)? as u64,
                    replicate: r.get(6)?,
                    params: match text(7)? {
                        Value::Object(m) => m,
                        _ => Map::new(),
                    },
                    job: text(8)?,
                    error: r.get(9)?,
                    result,
                })
            })
            .map_err(|e| self.err(e))?
            .collect::<rusqlite::Result<Vec<_>>>()
            .map_err(|e| self.err(e))?;
        Ok(rows)
    }

    /// Jobs and results rows, for checks: (jobs, results, results whose job is not done).
    pub fn consistency(&self) -> Result<(i64, i64, i64)> {
        self.conn
            .query_row(
                "SELECT (SELECT count(*) FROM jobs), (SELECT count(*) FROM results),
                        (SELECT count(*) FROM results r JOIN jobs j ON j.id = r.job_id WHERE j.state != 'done')",
                [],
                |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)),
            )
            .map_err(|e| self.err(e))
    }
}

fn json_of(v: ValueRef<'_>) -> Value {
    match v {
        ValueRef::Null => Value::Null,
        ValueRef::Integer(i) => Value::from(i),
        ValueRef::Real(f) => serde_json::Number::from_f64(f).map_or(Value::Null, Value::Number),
        ValueRef::Text(t) => {
            let s = String::from_utf8_lossy(t).to_string();
            // The structured columns hold JSON: give it back as JSON.
            match s.chars().next() {
                _ if s == "null" => Value::Null,
                Some('{' | '[') => serde_json::from_str(&s).unwrap_or(Value::String(s)),
                _ => Value::String(s),
            }
        }
        ValueRef::Blob(_) => Value::Null,
    }
}
