//! Collecting: the result files of a campaign's work folder into the store, idempotently.
//! A recorded file moves to `collected/`; one for a job the store does not know, or whose
//! outcome is already recorded, is reported and moved to `skipped/`; one that cannot be
//! read whole is moved to `quarantine/` with the reason in a `.why` file beside it.

use super::result_file::{self, FileStatus, ResultFile};
use super::work_dir::{WorkDir, move_into};
use crate::store::{FinishedJob, Ingested, Store};
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, Default)]
pub struct Collected {
    pub done: usize,
    pub failed: usize,
    /// Interrupted with a checkpoint (moved to `collected/interrupted/`).
    pub interrupted: usize,
    /// (file as it is now, why it was skipped).
    pub skipped: Vec<(PathBuf, String)>,
    /// (file as it is now, what is wrong with it).
    pub quarantined: Vec<(PathBuf, String)>,
}

impl Collected {
    /// One line per skipped or quarantined file, then a summary; nothing when nothing
    /// happened.
    pub fn messages(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (p, why) in &self.skipped {
            out.push(format!("skipped {}: {why}", p.display()));
        }
        for (p, why) in &self.quarantined {
            out.push(format!("quarantined {}: {why}", p.display()));
        }
        if self.done + self.failed + self.interrupted + self.skipped.len() + self.quarantined.len()
            > 0
        {
            let interrupted = if self.interrupted > 0 {
                format!(", {} interrupted", self.interrupted)
            } else {
                String::new()
            };
            out.push(format!(
                "collected {} result file(s): {} done, {} failed{interrupted}; {} skipped, {} quarantined",
                self.done + self.failed + self.interrupted,
                self.done,
                self.failed,
                self.skipped.len(),
                self.quarantined.len()
            ));
        }
        out
    }
}

/// Collects the result files of `campaign` (or of every campaign) of the store at `db`.
pub fn collect(store: &mut Store, db: &Path, campaign: Option<&str>) -> anyhow::Result<Collected> {
    let mut out = Collected::default();
    for c in store.campaigns()? {
        if campaign.is_some_and(|n| n != c.name) {
            continue;
        }
        collect_campaign(
            store,
            &WorkDir::for_campaign(db, &c.name),
            &c.name,
            &mut out,
        )?;
    }
    Ok(out)
}

fn collect_campaign(
    store: &mut Store,
    work: &WorkDir,
    campaign: &str,
    out: &mut Collected,
) -> anyhow::Result<()> {
    let Ok(entries) = std::fs::read_dir(work.results()) else {
        return Ok(());
    };
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok())
        .filter(|e| result_file::is_result_name(&e.file_name().to_string_lossy()))
        .map(|e| e.path())
        .collect();
    files.sort();
    for path in files {
        let file = match result_file::read(&path) {
            Ok(f) => f,
            Err(why) => {
                let moved = move_into(&path, &work.quarantine())?;
                std::fs::write(crate::codec::why_path(&moved), format!("{why}\n"))?;
                out.quarantined.push((moved, why));
                continue;
            }
        };
        match ingest(store, campaign, &file)? {
            Ingested::Recorded if file.status == FileStatus::Interrupted => {
                // Beside the collected ones: the job's final file will take its name.
                move_into(&path, &work.collected().join("interrupted"))?;
                out.interrupted += 1;
            }
            Ingested::Recorded => {
                move_into(&path, &work.collected())?;
                match file.outcome() {
                    Ok(_) => out.done += 1,
                    Err(_) => out.failed += 1,
                }
            }
            other => {
                let why = match other {
                    Ingested::AlreadyRecorded(state) => {
                        format!("job {} is already recorded ({state})", short(&file.key))
                    }
                    _ => format!(
                        "no job {} in campaign {:?} (the file names campaign {:?})",
                        short(&file.key),
                        campaign,
                        file.campaign
                    ),
                };
                out.skipped.push((move_into(&path, &work.skipped())?, why));
            }
        }
    }
    Ok(())
}

fn ingest(store: &mut Store, campaign: &str, file: &ResultFile) -> anyhow::Result<Ingested> {
    if file.campaign != campaign {
        return Ok(Ingested::Unknown);
    }
    Ok(store.ingest(&FinishedJob {
        campaign,
        key: &file.key,
        outcome: file.outcome(),
        interrupted: file.status == FileStatus::Interrupted,
        started_at: file.started_at,
        finished_at: file.finished_at,
    })?)
}

fn short(key: &str) -> &str {
    &key[..key.len().min(12)]
}
