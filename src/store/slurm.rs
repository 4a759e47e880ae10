//! What the store keeps of Slurm: the arrays submitted for a campaign, and for each job
//! the array and task it was last handed to.

use super::{Result, Store};
use rusqlite::params;

/// A submitted array.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ArrayRow {
    pub array_id: String,
    pub campaign: String,
    pub script: String,
    pub manifest: String,
    pub tasks: usize,
    pub jobs: usize,
    pub submitted_at: f64,
}

/// A current job without an outcome (pending: not run, or out at Slurm; interrupted: to
/// go on from its checkpoint).
#[derive(Clone, Debug)]
pub struct OutstandingJob {
    pub key: String,
    pub sample_key: String,
    pub job_json: String,
    pub slurm_array_id: Option<String>,
    pub slurm_task: Option<u32>,
}

impl Store {
    /// Records a submitted array and, for each job key, the task it went to.
    pub fn record_array(&mut self, array: &ArrayRow, assigned: &[(String, u32)]) -> Result<()> {
        let sql = super::sql_error_on(&self.conn, &self.path);
        let tx = self.conn.transaction().map_err(&sql)?;
        tx.execute(
            "INSERT INTO slurm_arrays (array_id, campaign, script, manifest, tasks, jobs, submitted_at)
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)",
            params![
                array.array_id,
                array.campaign,
                array.script,
                array.manifest,
                array.tasks as i64,
                array.jobs as i64,
                array.submitted_at
            ],
        )
        .map_err(&sql)?;
        for (key, task) in assigned {
            tx.execute(
                "UPDATE jobs SET slurm_array_id = ?3, slurm_task = ?4 WHERE campaign = ?1 AND key = ?2",
                params![array.campaign, key, array.array_id, task],
            )
            .map_err(&sql)?;
        }
        tx.commit().map_err(&sql)
    }

    /// The arrays of `campaign`, oldest first.
    pub fn slurm_arrays(&self, campaign: &str) -> Result<Vec<ArrayRow>> {
        let mut stmt = self
            .conn
            .prepare(
                "SELECT array_id, campaign, script, manifest, tasks, jobs, submitted_at
                 FROM slurm_arrays WHERE campaign = ?1 ORDER BY submitted_at, rowid",
            )
            .map_err(|e| self.err(e))?;
        stmt.query_map([campaign], |r| {
            Ok(ArrayRow {
                array_id: r.get(0)?,
                campaign: r.get(1)?,
                script: r.get(2)?,
                manifest: r.get(3)?,
                tasks: r.get::<_, i64>(4)? as usize,
                jobs: r.get::<_, i64>(5)? as usize,
                submitted_at: r.get(6)?,
            })
        })
        .map_err(|e| self.err(e))?
        .collect::<rusqlite::Result<Vec<_>>>()
        .map_err(|e| self.err(e))
    }

    /// The current pending and interrupted jobs of `campaign`, in expansion order.
    pub fn outstanding(&self, campaign: &str) -> Result<Vec<OutstandingJob>> {
        let mut stmt = self
            .conn
            .prepare(
                "SELECT key, sample_key, job, slurm_array_id, slurm_task FROM jobs
                 WHERE campaign = ?1 AND current = 1 AND state IN ('pending', 'interrupted')
                 ORDER BY position",
            )
            .map_err(|e| self.err(e))?;
        stmt.query_map([campaign], |r| {
            Ok(OutstandingJob {
                key: r.get(0)?,
                sample_key: r.get(1)?,
                job_json: r.get(2)?,
                slurm_array_id: r.get(3)?,
                slurm_task: r.get::<_, Option<i64>>(4)?.map(|t| t as u32),
            })
        })
        .map_err(|e| self.err(e))?
        .collect::<rusqlite::Result<Vec<_>>>()
        .map_err(|e| self.err(e))
    }
}
