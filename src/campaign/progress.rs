//! The campaign's progress on stderr: one bar (jobs done / total, failures, time left) and
//! one line per finished job.

use super::run_one::JobOutcome;
use super::worker::Finished;
use indicatif::{ProgressBar, ProgressStyle};

pub struct Progress {
    bar: ProgressBar,
    failed: usize,
}

impl Progress {
    pub fn new(total: usize, finished: usize, failed: usize) -> Self {
        let bar = ProgressBar::new(total as u64);
        bar.set_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} jobs  {msg}  elapsed {elapsed}, about {eta} left",
            )
            .expect("a valid template"),
        );
        bar.set_position(finished as u64);
        bar.reset_eta();
        let p = Self { bar, failed };
        p.update_message();
        p
    }

    pub fn finished(&mut self, f: &Finished, stored: bool) {
        let params: Vec<String> = f
            .job
            .params
            .as_object()
            .map(|m| m.iter().map(|(k, v)| format!("{k}={}", plain(v))).collect())
            .unwrap_or_default();
        let what = match &f.outcome {
            JobOutcome::Interrupted(why) => format!("{why}: `resume` goes on from there"),
            JobOutcome::Done(r) => {
                let aor = r
                    .measurements
                    .aor_deg
                    .map_or("no AOR".to_string(), |a| format!("AOR {a:.1} deg"));
                format!(
                    "{}, {aor}",
                    serde_json::to_value(r.status)
                        .expect("enum")
                        .as_str()
                        .unwrap_or("?")
                )
            }
            JobOutcome::Failed(e) => {
                self.failed += 1;
                format!("FAILED: {e}")
            }
        };
        let note = if stored {
            ""
        } else {
            " (lease lost: not recorded)"
        };
        if !matches!(f.outcome, JobOutcome::Interrupted(_)) {
            self.bar.inc(1);
        }
        self.update_message();
        let line = format!(
            "{} {} seed={}: {what} in {:.1} s{note}",
            f.job.campaign,
            params.join(" "),
            f.job.seed,
            f.wall.as_secs_f64()
        );
        // Printed above the bar on a terminal, as a plain line otherwise.
        if self.bar.is_hidden() {
            eprintln!("{line}");
        } else {
            self.bar.println(line);
        }
    }

    pub fn say(&self, line: &str) {
        if self.bar.is_hidden() {
            eprintln!("{line}");
        } else {
            self.bar.println(line);
        }
    }

    pub fn finish(&self) {
        self.bar.abandon();
    }

    fn update_message(&self) {
        self.bar.set_message(format!("{} failed", self.failed));
    }
}

fn plain(v: &serde_json::Value) -> String {
    v.as_str().map_or_else(|| v.to_string(), str::to_string)
}
