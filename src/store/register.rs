//! Registering a campaign: idempotent. The same file twice adds nothing; an edited file
//! adds the jobs it changes and retires (keeps, but no longer runs or reports) the jobs it
//! no longer has.

use super::{Result, Store, now};
use rusqlite::{OptionalExtension, params};
use serde_json::Value;
use std::collections::{BTreeMap, HashMap, HashSet};

/// A campaign as the store keeps it: its file and its expanded jobs, as plain rows.
#[derive(Clone, Debug)]
pub struct NewCampaign<'a> {
    pub name: &'a str,
    pub description: &'a str,
    /// SHA-256 of the file's text, and the text.
    pub file_hash: &'a str,
    pub content: &'a str,
    pub varying: &'a [String],
    pub jobs: Vec<NewJob<'a>>,
}

/// One expanded job: its key, place, seed, sample key, varied parameters and canonical JSON.
#[derive(Clone, Debug)]
pub struct NewJob<'a> {
    pub key: &'a str,
    pub sample_key: &'a str,
    pub position: usize,
    pub replicate: usize,
    pub seed: u64,
    pub params: &'a BTreeMap<String, Value>,
    pub job_json: &'a str,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Registered {
    pub added: usize,
    /// Already there (from an earlier submit).
    pub kept: usize,
    /// In the store but no longer in the file.
    pub retired: usize,
}

impl Store {
    pub fn register(&mut self, campaign: &NewCampaign<'_>, file_path: &str) -> Result<Registered> {
        let t = now();
        let sql = super::sql_error(&self.path);
        let tx = self.conn.transaction().map_err(&sql)?;
        let known: Option<String> = tx
            .query_row(
                "SELECT file_hash FROM campaigns WHERE name = ?1",
                [campaign.name],
                |r| r.get(0),
            )
            .optional()
            .map_err(&sql)?;
        let varying = serde_json::to_string(&campaign.varying).expect("strings");
        if known.is_none() {
            tx.execute(
                "INSERT INTO campaigns (name, description, file_path, file_hash, content, varying, created_at, updated_at)
                 VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?7)",
                params![campaign.name, campaign.description, file_path, campaign.file_hash, campaign.content, varying, t],
            )
            .map_err(&sql)?;
        } else {
            tx.execute(
                "UPDATE campaigns SET description = ?2, file_path = ?3, file_hash = ?4, content = ?5, varying = ?6, updated_at = ?7
                 WHERE name = ?1",
                params![campaign.name, campaign.description, file_path, campaign.file_hash, campaign.content, varying, t],
            )
            .map_err(&sql)?;
        }
        let existing: HashMap<String, bool> = {
            let mut stmt = tx
                .prepare("SELECT key, current FROM jobs WHERE campaign = ?1")
                .map_err(&sql)?;
            stmt.query_map([campaign.name], |r| Ok((r.get(0)?, r.get(1)?)))
                .map_err(&sql)?
                .collect::<rusqlite::Result<_>>()
                .map_err(&sql)?
        };
        let mut out = Registered::default();
        tx.execute(
            "UPDATE jobs SET current = 0 WHERE campaign = ?1",
            [campaign.name],
        )
        .map_err(&sql)?;
        for job in &campaign.jobs {
            let params_json = serde_json::to_string(&job.params).expect("plain data");
            if existing.contains_key(job.key) {
                out.kept += 1;
                tx.execute(
                    "UPDATE jobs SET current = 1, position = ?3, params = ?4 WHERE campaign = ?1 AND key = ?2",
                    params![campaign.name, job.key, job.position as i64, params_json],
                )
                .map_err(&sql)?;
            } else {
                out.added += 1;
                tx.execute(
                    "INSERT INTO jobs (campaign, key, position, replicate, seed, sample_key, params, job, created_at)
                     VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)",
                    params![
                        campaign.name,
                        job.key,
                        job.position as i64,
                        job.replicate as i64,
                        job.seed as i64,
                        job.sample_key,
                        params_json,
                        job.job_json,
                        t
                    ],
                )
                .map_err(&sql)?;
            }
        }
        let now_keys: HashSet<&str> = campaign.jobs.iter().map(|j| j.key).collect();
        out.retired = existing
            .iter()
            .filter(|(k, current)| **current && !now_keys.contains(k.as_str()))
            .count();
        tx.commit().map_err(&sql)?;
        Ok(out)
    }
}
