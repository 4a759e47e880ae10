//! The sbatch script of a submission: plain and commented, so a user can read it, adapt
//! it and submit it again with `sbatch` by hand.

use super::SlurmOptions;
use std::fmt::Write;
use std::path::Path;

/// What the script is for.
pub struct ScriptFor<'a> {
    pub campaign: &'a str,
    pub submission: u32,
    pub jobs: usize,
    pub tasks: usize,
    pub per_task: usize,
    pub manifest: &'a Path,
    pub script: &'a Path,
    pub logs: &'a Path,
    pub results: &'a Path,
}

pub fn script(s: &ScriptFor<'_>, o: &SlurmOptions) -> String {
    let mut t = String::new();
    let _ = writeln!(t, "#!/bin/bash");
    let _ = writeln!(
        t,
        "# aor-campaign: campaign {:?}, submission {}: {} job(s) in {} array task(s), at most {} per task.",
        s.campaign, s.submission, s.jobs, s.tasks, s.per_task
    );
    let _ = writeln!(
        t,
        "# Written by `aor-campaign submit --executor slurm`. Task i runs the jobs listed\n\
         # under tasks[i] of the task list\n\
         #   {}\n\
         # one after the other, and leaves one result file per job in\n\
         #   {}\n\
         # `aor-campaign collect` (or status, report) brings them into the database.\n\
         # This script can be edited and submitted again by hand:\n\
         #   sbatch {}\n\
         # A job whose result file is there already is not run again.",
        s.manifest.display(),
        s.results.display(),
        s.script.display()
    );
    let _ = writeln!(t, "#SBATCH --job-name=aor-{}", s.campaign);
    let _ = writeln!(t, "#SBATCH --array=0-{}", s.tasks.saturating_sub(1));
    let _ = writeln!(t, "#SBATCH --output={}/%A_%a.out", s.logs.display());
    let _ = writeln!(t, "#SBATCH --ntasks=1");
    let _ = writeln!(
        t,
        "#SBATCH --cpus-per-task={}",
        o.cpus_per_task.unwrap_or(1)
    );
    if let Some(p) = &o.partition {
        let _ = writeln!(t, "#SBATCH --partition={p}");
    }
    if let Some(time) = &o.time {
        let _ = writeln!(t, "#SBATCH --time={time}");
    }
    // Before the time limit, SIGUSR1 to the batch shell, which is the worker (`exec`): it
    // checkpoints the running job and exits; `resume --executor slurm` goes on from there.
    let _ = writeln!(t, "#SBATCH --signal=B:USR1@{}", o.signal_before_s);
    for a in &o.sbatch_args {
        let _ = writeln!(t, "#SBATCH {a}");
    }
    let _ = writeln!(t);
    let _ = writeln!(t, "set -euo pipefail");
    let _ = writeln!(
        t,
        "exec {} worker --manifest {} --task \"$SLURM_ARRAY_TASK_ID\" --checkpoint-interval {}",
        quote(&o.binary.display().to_string()),
        quote(&s.manifest.display().to_string()),
        o.checkpoint_interval_s
    );
    t
}

/// Single-quotes a word for bash when it needs it.
fn quote(s: &str) -> String {
    if s.bytes()
        .all(|b| b.is_ascii_alphanumeric() || b"/._-+:=@".contains(&b))
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    #[test]
    fn the_script_asks_for_the_array_and_runs_the_worker() {
        let o = SlurmOptions {
            partition: Some("short".into()),
            time: Some("01:30:00".into()),
            cpus_per_task: Some(2),
            jobs_per_task: 1,
            sbatch_args: vec!["--account=abc".into()],
            binary: PathBuf::from("/opt/my bin/aor-campaign"),
            checkpoint_interval_s: 300.0,
            signal_before_s: 180,
        };
        let manifest = PathBuf::from("/d/c.work/submit-3.tasks.json");
        let text = script(
            &ScriptFor {
                campaign: "c",
                submission: 3,
                jobs: 10,
                tasks: 5,
                per_task: 2,
                manifest: &manifest,
                script: Path::new("/d/c.work/submit-3.sbatch"),
                logs: Path::new("/d/c.work/logs"),
                results: Path::new("/d/c.work/results"),
            },
            &o,
        );
        for line in [
            "#SBATCH --array=0-4",
            "#SBATCH --partition=short",
            "#SBATCH --time=01:30:00",
            "#SBATCH --cpus-per-task=2",
            "#SBATCH --account=abc",
            "#SBATCH --output=/d/c.work/logs/%A_%a.out",
            "#SBATCH --signal=B:USR1@180",
            "sbatch /d/c.work/submit-3.sbatch",
            "exec '/opt/my bin/aor-campaign' worker --manifest /d/c.work/submit-3.tasks.json --task \"$SLURM_ARRAY_TASK_ID\" --checkpoint-interval 300",
        ] {
            assert!(text.contains(line), "{line} in\n{text}");
        }
    }
}
