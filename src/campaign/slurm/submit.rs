//! Handing a campaign's outstanding jobs to Slurm: collect what came back, leave out the
//! jobs whose task is still queued or running, write the job files, the task list and
//! the sbatch script of the rest, submit one array, record it.

use super::SlurmOptions;
use super::manifest::{self, Manifest, pack};
use super::queue::Queue;
use super::script::{ScriptFor, script};
use crate::campaign::cache_dir_for;
use crate::campaign::collect::{Collected, collect};
use crate::campaign::work_dir::WorkDir;
use crate::store::{ArrayRow, Store, now};
use anyhow::Context;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Slurm's default `MaxArraySize` (an array's indexes are 0 ..= MaxArraySize - 1).
const DEFAULT_MAX_ARRAY_SIZE: usize = 1001;

#[derive(Clone, Debug)]
pub struct Submitted {
    pub array_id: String,
    pub jobs: usize,
    pub tasks: usize,
    pub per_task: usize,
    pub script: PathBuf,
}

/// What a dispatch of one campaign did.
#[derive(Clone, Debug)]
pub struct Dispatch {
    pub campaign: String,
    pub collected: Collected,
    /// Jobs without a result whose task Slurm still has (not submitted again).
    pub in_queue: usize,
    pub submitted: Option<Submitted>,
}

/// Submits the jobs of `campaign` that have no result and whose task is not in the queue.
pub fn dispatch(
    store: &mut Store,
    db: &Path,
    campaign: &str,
    options: &SlurmOptions,
) -> anyhow::Result<Dispatch> {
    // The queue first: a task gone from it had written its files before the collect.
    let queue = Queue::ask().map_err(|e| anyhow::anyhow!("asking Slurm what is queued: {e}"))?;
    let collected = collect(store, db, Some(campaign))?;
    let outstanding = store.outstanding(campaign)?;
    let (in_queue, to_run): (Vec<_>, Vec<_>) = outstanding.into_iter().partition(|j| {
        matches!((&j.slurm_array_id, j.slurm_task), (Some(a), Some(t)) if queue.get(a, t).is_some())
    });
    let submitted = if to_run.is_empty() {
        None
    } else {
        let work = WorkDir::for_campaign(db, campaign);
        let jobs: Vec<(String, String)> = to_run.into_iter().map(|j| (j.key, j.job_json)).collect();
        Some(submit(store, db, &work, campaign, &jobs, options)?)
    };
    Ok(Dispatch {
        campaign: campaign.to_string(),
        collected,
        in_queue: in_queue.len(),
        submitted,
    })
}

/// Writes the files of one submission of `jobs` (key, job JSON) and submits the array.
fn submit(
    store: &mut Store,
    db: &Path,
    work: &WorkDir,
    campaign: &str,
    jobs: &[(String, String)],
    options: &SlurmOptions,
) -> anyhow::Result<Submitted> {
    work.create()
        .with_context(|| format!("creating the work folder {}", work.root.display()))?;
    for (key, json) in jobs {
        let path = work.job_file(key);
        if !path.exists() {
            std::fs::write(&path, json).with_context(|| format!("writing {}", path.display()))?;
        }
    }
    let keys: Vec<String> = jobs.iter().map(|(k, _)| k.clone()).collect();
    let (tasks, per_task) = pack(&keys, options.jobs_per_task, max_array_size());
    let n = work.next_submission();
    let manifest_path = work.manifest(n);
    let cache = cache_dir_for(db);
    Manifest {
        format: manifest::FORMAT.into(),
        campaign: campaign.into(),
        submission: n,
        jobs_dir: work.jobs(),
        results_dir: work.results(),
        collected_dir: work.collected(),
        cache_dir: std::path::absolute(&cache).unwrap_or(cache),
        tasks: tasks.clone(),
    }
    .write(&manifest_path)
    .with_context(|| format!("writing {}", manifest_path.display()))?;
    let script_path = work.script(n);
    let text = script(
        &ScriptFor {
            campaign,
            submission: n,
            jobs: jobs.len(),
            tasks: tasks.len(),
            per_task,
            manifest: &manifest_path,
            script: &script_path,
            logs: &work.logs(),
            results: &work.results(),
        },
        options,
    );
    std::fs::write(&script_path, text)
        .with_context(|| format!("writing {}", script_path.display()))?;
    let array_id = sbatch(&script_path, &work.root)?;
    let assigned: Vec<(String, u32)> = tasks
        .iter()
        .enumerate()
        .flat_map(|(i, keys)| keys.iter().map(move |k| (k.clone(), i as u32)))
        .collect();
    store.record_array(
        &ArrayRow {
            array_id: array_id.clone(),
            campaign: campaign.into(),
            script: script_path.display().to_string(),
            manifest: manifest_path.display().to_string(),
            tasks: tasks.len(),
            jobs: jobs.len(),
            submitted_at: now(),
        },
        &assigned,
    )?;
    Ok(Submitted {
        array_id,
        jobs: jobs.len(),
        tasks: tasks.len(),
        per_task,
        script: script_path,
    })
}

/// `sbatch --parsable SCRIPT`, run in `dir`; the array's job id.
fn sbatch(script: &Path, dir: &Path) -> anyhow::Result<String> {
    let out = Command::new("sbatch")
        .arg("--parsable")
        .arg(script)
        .current_dir(dir)
        .output()
        .context("cannot run sbatch (is Slurm's client installed?)")?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        anyhow::bail!(
            "sbatch {} failed: {}{}",
            script.display(),
            String::from_utf8_lossy(&out.stderr).trim(),
            stdout.trim()
        );
    }
    // `--parsable` prints "ID" or "ID;CLUSTER".
    let id = stdout
        .trim()
        .split(';')
        .next()
        .unwrap_or_default()
        .to_string();
    if id.is_empty() || !id.bytes().all(|b| b.is_ascii_digit()) {
        anyhow::bail!("sbatch printed {:?}, not a job id", stdout.trim());
    }
    Ok(id)
}

/// `MaxArraySize` from `scontrol show config`, or Slurm's default.
fn max_array_size() -> usize {
    Command::new("scontrol")
        .args(["show", "config"])
        .output()
        .ok()
        .and_then(|o| {
            String::from_utf8_lossy(&o.stdout).lines().find_map(|l| {
                let (name, value) = l.split_once('=')?;
                (name.trim() == "MaxArraySize").then(|| value.trim().parse().ok())?
            })
        })
        .unwrap_or(DEFAULT_MAX_ARRAY_SIZE)
}
