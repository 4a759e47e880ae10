//! Recording a job finished elsewhere (a result file of a cluster worker): done with its
//! result, or failed with its error, in one transaction; idempotent, so the same file
//! collected twice, or a second run of the same job, records nothing more.

use super::{Result, Store, now};
use rusqlite::{OptionalExtension, TransactionBehavior, params};
use serde_json::Value;

/// A finished job as a result file reports it.
#[derive(Clone, Copy, Debug)]
pub struct FinishedJob<'a> {
    pub campaign: &'a str,
    pub key: &'a str,
    /// The result's JSON (as `simulate --json` prints it), or why there is none.
    pub outcome: std::result::Result<&'a Value, &'a str>,
    /// Stopped with a checkpoint (`outcome` is then the reason): the job becomes
    /// `interrupted`, to go on from it.
    pub interrupted: bool,
    /// Unix s.
    pub started_at: f64,
    pub finished_at: f64,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Ingested {
    /// Recorded now: the job was pending, running or interrupted.
    Recorded,
    /// No such job in the campaign.
    Unknown,
    /// The job already has its outcome (this state).
    AlreadyRecorded(String),
}

impl Store {
    pub fn ingest(&mut self, job: &FinishedJob<'_>) -> Result<Ingested> {
        let sql = super::sql_error_on(&self.conn, &self.path);
        let tx = self
            .conn
            .transaction_with_behavior(TransactionBehavior::Immediate)
            .map_err(&sql)?;
        let found: Option<(i64, String)> = tx
            .query_row(
                "SELECT id, state FROM jobs WHERE campaign = ?1 AND key = ?2",
                params![job.campaign, job.key],
                |r| Ok((r.get(0)?, r.get(1)?)),
            )
            .optional()
            .map_err(&sql)?;
        let Some((id, state)) = found else {
            return Ok(Ingested::Unknown);
        };
        if state == "done" || state == "failed" {
            return Ok(Ingested::AlreadyRecorded(state));
        }
        let (new_state, error) = match job.outcome {
            Err(e) if job.interrupted => ("interrupted", Some(e)),
            Ok(_) => ("done", None),
            Err(e) => ("failed", Some(e)),
        };
        tx.execute(
            "UPDATE jobs SET state = ?2, attempts = attempts + 1, started_at = ?3, finished_at = ?4,
                 lease_owner = NULL, lease_expires_at = NULL, error = ?5
             WHERE id = ?1",
            params![id, new_state, job.started_at, job.finished_at, error],
        )
        .map_err(&sql)?;
        if let Ok(result) = job.outcome {
            super::columns::insert_result_json(&tx, id, result, now()).map_err(&sql)?;
        }
        tx.commit().map_err(&sql)?;
        Ok(Ingested::Recorded)
    }
}
