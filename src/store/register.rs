//! Registering a campaign: idempotent. The same file twice adds nothing; an edited file
//! adds the jobs it changes and retires (keeps, but no longer runs or reports) the jobs it
//! no longer has.

use super::{Result, Store, now};
use rusqlite::{OptionalExtension, Transaction, params};
use serde_json::Value;
use std::collections::{BTreeMap, HashMap, HashSet};

/// Whose jobs a campaign holds: a campaign file's, or a calibration's runs (the campaign
/// named after the calibration). One name is one or the other, never both.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CampaignKind {
    Campaign,
    Calibration,
}

impl CampaignKind {
    /// As the `kind` column holds it.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Campaign => "campaign",
            Self::Calibration => "calibration",
        }
    }
}

/// A campaign as the store keeps it: its file and its expanded jobs, as plain rows.
#[derive(Clone, Debug)]
pub struct NewCampaign<'a> {
    pub name: &'a str,
    pub kind: CampaignKind,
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
        let sql = super::sql_error_on(&self.conn, &self.path);
        let tx = self.conn.transaction().map_err(&sql)?;
        // Before anything is written: the name must not be the other kind's.
        if let Some(message) = name_clash(&tx, campaign, file_path).map_err(&sql)? {
            return Err(super::StoreError::Refused {
                path: self.path.display().to_string(),
                message,
            });
        }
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
        "INSERT INTO campaigns (name, description, file_path, file_hash, content, varying, created_at, updated_at, kind)
         VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?7, ?8)"
    } else {
        "UPDATE campaigns SET description = ?2, file_path = ?3, file_hash = ?4, content = ?5, varying = ?6, updated_at = ?7
         WHERE name = ?1 AND kind = ?8"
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
            t,
            campaign.kind.as_str()
        ],
    )?;
    Ok(())
}

/// Why `campaign` may not be registered under its name, if it may not: the name holds
/// the other kind's jobs, or (stored before the kinds were kept apart) both kinds'.
fn name_clash(
    tx: &Transaction<'_>,
    campaign: &NewCampaign<'_>,
    file_path: &str,
) -> rusqlite::Result<Option<String>> {
    let known: Option<(String, String)> = tx
        .query_row(
            "SELECT kind, file_path FROM campaigns WHERE name = ?1",
            [campaign.name],
            |r| Ok((r.get(0)?, r.get(1)?)),
        )
        .optional()?;
    let Some((kind, theirs)) = known else {
        return Ok(None);
    };
    let name = campaign.name;
    let ours = match campaign.kind {
        CampaignKind::Campaign => format!("campaign file {file_path}"),
        CampaignKind::Calibration => format!("calibration file {file_path}"),
    };
    Ok(match kind.as_str() {
        k if k == campaign.kind.as_str() => None,
        "clash" => Some(format!(
            "the {ours} is named \"{name}\", and \"{name}\" here already holds the jobs of both a campaign file and a calibration (last registered from {theirs}), stored before the two were kept apart; neither is registered under it again: give the campaign file and the calibration new names (their \"name\"), or use another database (--db); what \"{name}\" holds stays readable with report, export and serve"
        )),
        "calibration" => Some(format!(
            "the {ours} is named \"{name}\", the name of the calibration {name} here (from {theirs}), whose runs are the campaign \"{name}\": give the campaign file another name (its \"name\")"
        )),
        _ => Some(format!(
            "the {ours} is named \"{name}\", the name of the campaign {name} here (from {theirs}); a calibration runs as a campaign named after itself: give the calibration another name (its \"name\")"
        )),
    })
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
