//! Job states and leases. A job is claimed with a lease in one transaction; its owner renews
//! the lease (heartbeat); a result and `done` are written together, and only by the
//! lease's holder, so a job is done exactly once even when a lease was reclaimed.

use super::{Owner, Result, Store, now};
use rusqlite::{OptionalExtension, TransactionBehavior, params};

/// A lease lasts this long without a heartbeat.
pub const LEASE_S: f64 = 30.0;

#[derive(Clone, Debug)]
pub struct ClaimedJob {
    pub id: i64,
    pub campaign: String,
    pub key: String,
    pub sample_key: String,
    pub seed: u64,
    /// The varied parameters (JSON object).
    pub params: serde_json::Value,
    pub job_json: String,
}

#[derive(Debug)]
pub enum Claim {
    Job(Box<ClaimedJob>),
    /// Pending jobs exist, but each shares its sample with a job this process runs.
    Blocked,
    /// Nothing pending.
    Empty,
}

/// Leases given back to `pending`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Reclaimed {
    pub expired: usize,
    /// Owners on this host whose process is gone.
    pub dead_owner: usize,
}

impl Store {
    /// Claims the first pending job of `campaign` (or of any campaign) whose sample key is
    /// not in `busy_samples`: every group's first seed before any group's second, and so
    /// on (expansion order within a replicate), so that a campaign stopped part way has
    /// as many seeds in every group.
    pub fn claim(
        &mut self,
        owner: &Owner,
        campaign: Option<&str>,
        busy_samples: &[String],
    ) -> Result<Claim> {
        let t = now();
        let sql = super::sql_error_on(&self.conn, &self.path);
        let tx = self
            .conn
            .transaction_with_behavior(TransactionBehavior::Immediate)
            .map_err(&sql)?;
        let busy = serde_json::to_string(busy_samples).expect("strings");
        let row = tx
            .query_row(
                "SELECT id, campaign, key, sample_key, seed, params, job FROM jobs
                 WHERE state IN ('pending', 'interrupted') AND current = 1
                   AND (?1 IS NULL OR campaign = ?1)
                   AND sample_key NOT IN (SELECT value FROM json_each(?2))
                 ORDER BY campaign, replicate, position LIMIT 1",
                params![campaign, busy],
                |r| {
                    Ok(ClaimedJob {
                        id: r.get(0)?,
                        campaign: r.get(1)?,
                        key: r.get(2)?,
                        sample_key: r.get(3)?,
                        seed: r.get::<_, i64>(4)? as u64,
                        params: serde_json::from_str(&r.get::<_, String>(5)?).unwrap_or_default(),
                        job_json: r.get(6)?,
                    })
                },
            )
            .optional()
            .map_err(&sql)?;
        let Some(job) = row else {
            let pending: i64 = tx
                .query_row(
                    "SELECT count(*) FROM jobs WHERE state IN ('pending', 'interrupted') AND current = 1 AND (?1 IS NULL OR campaign = ?1)",
                    params![campaign],
                    |r| r.get(0),
                )
                .map_err(&sql)?;
            return Ok(if pending > 0 {
                Claim::Blocked
            } else {
                Claim::Empty
            });
        };
        tx.execute(
            "UPDATE jobs SET state = 'running', attempts = attempts + 1, lease_owner = ?2,
                 lease_expires_at = ?3, started_at = ?4, error = NULL, progress = NULL
             WHERE id = ?1",
            params![job.id, owner.to_string(), t + LEASE_S, t],
        )
        .map_err(&sql)?;
        tx.commit().map_err(&sql)?;
        Ok(Claim::Job(Box::new(job)))
    }

    /// Renews every lease `owner` holds, and writes the given jobs' progress records (JSON),
    /// in one transaction; returns how many leases.
    pub fn heartbeat(&mut self, owner: &Owner, progress: &[(i64, String)]) -> Result<usize> {
        let sql = super::sql_error_on(&self.conn, &self.path);
        let tx = self.conn.transaction().map_err(&sql)?;
        let n = tx
            .execute(
                "UPDATE jobs SET lease_expires_at = ?2 WHERE state = 'running' AND lease_owner = ?1",
                params![owner.to_string(), now() + LEASE_S],
            )
            .map_err(&sql)?;
        for (id, record) in progress {
            tx.execute(
                "UPDATE jobs SET progress = ?3 WHERE id = ?1 AND state = 'running' AND lease_owner = ?2",
                params![id, owner.to_string(), record],
            )
            .map_err(&sql)?;
        }
        tx.commit().map_err(&sql)?;
        Ok(n)
    }

    /// Marks the job interrupted (stopped with a checkpoint to go on from), with the reason
    /// and its last progress record.
    pub fn interrupt(
        &mut self,
        job_id: i64,
        owner: &Owner,
        why: &str,
        progress: Option<&str>,
    ) -> Result<bool> {
        let changed = self
            .conn
            .execute(
                "UPDATE jobs SET state = 'interrupted', lease_owner = NULL, lease_expires_at = NULL,
                     error = ?3, progress = coalesce(?4, progress)
                 WHERE id = ?1 AND state = 'running' AND lease_owner = ?2",
                params![job_id, owner.to_string(), why, progress],
            )
            .map_err(|e| self.err(e))?;
        Ok(changed == 1)
    }

    /// Gives back to `pending` the running jobs whose lease expired, and those whose owner
    /// process on this host is gone.
    pub fn reclaim(&mut self, campaign: Option<&str>) -> Result<Reclaimed> {
        let sql = super::sql_error_on(&self.conn, &self.path);
        let tx = self
            .conn
            .transaction_with_behavior(TransactionBehavior::Immediate)
            .map_err(&sql)?;
        let running: Vec<(i64, Option<String>, Option<f64>)> = {
            let mut stmt = tx
                .prepare(
                    "SELECT id, lease_owner, lease_expires_at FROM jobs
                     WHERE state = 'running' AND (?1 IS NULL OR campaign = ?1)",
                )
                .map_err(&sql)?;
            stmt.query_map(params![campaign], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)))
                .map_err(&sql)?
                .collect::<rusqlite::Result<_>>()
                .map_err(&sql)?
        };
        let t = now();
        let mut out = Reclaimed::default();
        for (id, owner, expires) in running {
            if expires.is_none_or(|e| e < t) {
                out.expired += 1;
            } else if owner
                .as_deref()
                .and_then(Owner::parse)
                .is_none_or(|o| o.is_gone())
            {
                out.dead_owner += 1;
            } else {
                continue;
            }
            tx.execute(
                "UPDATE jobs SET state = 'pending', lease_owner = NULL, lease_expires_at = NULL WHERE id = ?1",
                [id],
            )
            .map_err(&sql)?;
        }
        tx.commit().map_err(&sql)?;
        Ok(out)
    }

    /// Gives back the leases `owner` holds (a run abandoned on a second Ctrl-C).
    pub fn release(&mut self, owner: &Owner) -> Result<usize> {
        self.conn
            .execute(
                "UPDATE jobs SET state = 'pending', lease_owner = NULL, lease_expires_at = NULL
                 WHERE state = 'running' AND lease_owner = ?1",
                [owner.to_string()],
            )
            .map_err(|e| self.err(e))
    }

    /// Makes one failed job pending again (the status page's control); `false` when it is
    /// not failed.
    pub fn retry_job(&mut self, job_id: i64) -> Result<bool> {
        let changed = self
            .conn
            .execute(
                "UPDATE jobs SET state = 'pending' WHERE id = ?1 AND state = 'failed'",
                [job_id],
            )
            .map_err(|e| self.err(e))?;
        Ok(changed == 1)
    }

    /// Cancels the pending jobs of `campaign` (they are not run); returns how many.
    pub fn cancel_pending(&mut self, campaign: &str) -> Result<usize> {
        self.conn
            .execute(
                "UPDATE jobs SET state = 'cancelled', finished_at = ?2
                 WHERE campaign = ?1 AND current = 1 AND state = 'pending'",
                params![campaign, now()],
            )
            .map_err(|e| self.err(e))
    }

    /// Makes cancelled jobs pending again (`--retry-cancelled`).
    pub fn retry_cancelled(&mut self, campaign: Option<&str>) -> Result<usize> {
        self.conn
            .execute(
                "UPDATE jobs SET state = 'pending', finished_at = NULL
                 WHERE state = 'cancelled' AND (?1 IS NULL OR campaign = ?1)",
                params![campaign],
            )
            .map_err(|e| self.err(e))
    }

    /// Makes failed jobs pending again (`--retry-failed`).
    pub fn retry_failed(&mut self, campaign: Option<&str>) -> Result<usize> {
        self.conn
            .execute(
                "UPDATE jobs SET state = 'pending' WHERE state = 'failed' AND (?1 IS NULL OR campaign = ?1)",
                params![campaign],
            )
            .map_err(|e| self.err(e))
    }

    /// Records the result (its JSON, as `simulate --json` prints it) and marks the job done,
    /// in one transaction. `false` (and nothing written) when `owner` no longer holds the
    /// job's lease.
    pub fn complete(
        &mut self,
        job_id: i64,
        owner: &Owner,
        result: &serde_json::Value,
    ) -> Result<bool> {
        let sql = super::sql_error_on(&self.conn, &self.path);
        let tx = self
            .conn
            .transaction_with_behavior(TransactionBehavior::Immediate)
            .map_err(&sql)?;
        let t = now();
        let changed = tx
            .execute(
                "UPDATE jobs SET state = 'done', finished_at = ?3, lease_owner = NULL,
                     lease_expires_at = NULL, error = NULL
                 WHERE id = ?1 AND state = 'running' AND lease_owner = ?2",
                params![job_id, owner.to_string(), t],
            )
            .map_err(&sql)?;
        if changed == 0 {
            return Ok(false);
        }
        super::columns::insert_result_json(&tx, job_id, result, t).map_err(&sql)?;
        tx.commit().map_err(&sql)?;
        Ok(true)
    }

    /// Marks the job failed (no result could be produced), with its error.
    pub fn fail(&mut self, job_id: i64, owner: &Owner, error: &str) -> Result<bool> {
        let changed = self
            .conn
            .execute(
                "UPDATE jobs SET state = 'failed', finished_at = ?3, lease_owner = NULL,
                     lease_expires_at = NULL, error = ?4
                 WHERE id = ?1 AND state = 'running' AND lease_owner = ?2",
                params![job_id, owner.to_string(), now(), error],
            )
            .map_err(|e| self.err(e))?;
        Ok(changed == 1)
    }
}
