//! Registering a campaign: idempotent. The same file twice adds nothing; an edited file
//! adds the jobs it changes and retires (keeps, but no longer runs or reports) the jobs it
//! no longer has.

use super::{Result, Store, now};
use rusqlite::{OptionalExtension, Transaction, params};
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
        upsert_campaign(&tx, campaign, file_path, t).map_err(&sql)?;
        let existing = jobs_and_currency(&tx, campaign.name).map_err(&sql)?;
        tx.execute(
            "UPDATE jobs SET current = 0 WHERE campaign = ?1",
            [campaign.name],
        )
        .map_err(&sql)?;
        let mut out = Registered::default();
        for job in &campaign.jobs {
            if existing.contains_key(job.key) {
                out.kept += 1;
                keep_job(&tx, campaign.name, job).map_err(&sql)?;
            } else {
                out.added += 1;
                insert_job(&tx, campaign.name, job, t).map_err(&sql)?;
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

/// The campaign's row: inserted the first time, its file and description updated after.
fn upsert_campaign(
    tx: &Transaction<'_>,
    campaign: &NewCampaign<'_>,
    file_path: &str,
    t: f64,
) -> rusqlite::Result<()> {
    let known: Option<String> = tx
        .query_row(
            "SELECT file_hash FROM campaigns WHERE name = ?1",
            [campaign.name],
            |r| r.get(0),
        )
        .optional()?;
    let varying = serde_json::to_string(&campaign.varying).expect("strings");
    let sql = if known.is_none() {
        "INSERT INTO campaigns (name, description, file_path, file_hash, content, varying, created_at, updated_at)
         VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?7)"
    } else {
        "UPDATE campaigns SET description = ?2, file_path = ?3, file_hash = ?4, content = ?5, varying = ?6, updated_at = ?7
         WHERE name = ?1"
    };
    tx.execute(
        sql,
        params![
            campaign.name,
            campaign.description,
            file_path,
            campaign.file_hash,
            campaign.content,
            varying,
            t
        ],
    )?;
    Ok(())
}

/// The campaign's job keys in the store, each with whether it is current.
fn jobs_and_currency(
    tx: &Transaction<'_>,
    campaign: &str,
) -> rusqlite::Result<HashMap<String, bool>> {
    let mut stmt = tx.prepare("SELECT key, current FROM jobs WHERE campaign = ?1")?;
    stmt.query_map([campaign], |r| Ok((r.get(0)?, r.get(1)?)))?
        .collect()
}

/// A job already in the store, current again at its new place with its parameters.
fn keep_job(tx: &Transaction<'_>, campaign: &str, job: &NewJob<'_>) -> rusqlite::Result<()> {
    let params_json = serde_json::to_string(&job.params).expect("plain data");
    tx.execute(
        "UPDATE jobs SET current = 1, position = ?3, params = ?4 WHERE campaign = ?1 AND key = ?2",
        params![campaign, job.key, job.position as i64, params_json],
    )?;
    Ok(())
}

fn insert_job(
    tx: &Transaction<'_>,
    campaign: &str,
    job: &NewJob<'_>,
    t: f64,
) -> rusqlite::Result<()> {
    let params_json = serde_json::to_string(&job.params).expect("plain data");
    tx.execute(
        "INSERT INTO jobs (campaign, key, position, replicate, seed, sample_key, params, job, created_at)
         VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)",
        params![
            campaign,
            job.key,
            job.position as i64,
            job.replicate as i64,
            job.seed as i64,
            job.sample_key,
            params_json,
            job.job_json,
            t
        ],
    )?;
    Ok(())
}
