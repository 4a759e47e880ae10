//! A campaign's page: its counts and the cancel control, the running jobs' progress, the
//! report table, the charts and the runs.

use super::{layout, num, plain, run_counts, state_cell, url_part};
use crate::serve::view::CampaignView;
use crate::store::JobRow;
use maud::{Markup, PreEscaped, html};
use serde_json::Value;

pub fn campaign(c: &CampaignView) -> String {
    let body = html! {
        (heading(c))
        (progress(c))
        (report(c))
        h2 { "Charts" }
        div.charts {
            @for (title, svg) in &c.charts {
                figure { (PreEscaped(svg)) figcaption { (title) } }
            }
        }
        (runs(c))
    };
    layout(&c.line.row.name, body)
}

/// The title, the job counts with the throughput and time left, and the control that
/// cancels the pending jobs.
fn heading(c: &CampaignView) -> Markup {
    let name = &c.line.row.name;
    let n = &c.line.counts;
    let finished = c.rows.iter().filter(|r| r.state == "done").count();
    html! {
        h1 { "Campaign " (name) }
        p.muted { (c.line.row.description) }
        p #counts {
            span #run-count data-runs=(finished) { (finished) " runs done" } " of " (c.line.total) ": "
            (n.pending) " pending, " (n.running) " running, " (n.interrupted) " interrupted, "
            (n.failed) " failed, " (n.cancelled) " cancelled; "
            (c.line.per_hour.map_or("no job finished yet".into(), |r| format!("{r:.1} jobs/h")))
            @if n.left() == 0 { ", complete" }
            @else if let Some(t) = c.line.left_s { ", about " (crate::plan::human(t)) " left" }
        }
        @if n.pending > 0 {
            form method="post" action={ "/campaign/" (url_part(name)) "/cancel" }
                onsubmit={ "return confirm('Cancel the " (n.pending) " pending job(s) of " (name) "? They will not run (resume --retry-cancelled brings them back).');" } {
                button type="submit" { "Cancel the pending jobs" }
            }
        }
    }
}

/// The running and interrupted jobs with their progress records (nothing when none).
fn progress(c: &CampaignView) -> Markup {
    let id_of = |key: &str| c.rows.iter().find(|r| r.key == key).map(|r| r.id);
    html! {
        @if !c.progress.is_empty() {
            h2 { "Running and interrupted jobs" }
            table #progress {
                thead { tr { th.l { "job" } th.l { "state" } th.l { "phase" } th { "run step" }
                    th { "simulated, s" } th { "expected end, s" } th { "done" } th { "checkpoint age, s" } th { "resumes" } } }
                tbody {
                    @for p in &c.progress {
                        tr {
                            td.l {
                                @match id_of(&p.key) {
                                    Some(id) => a href={ "/run/" (id) } { (&p.key[..12]) },
                                    None => (&p.key[..12]),
                                }
                            }
                            (state_cell(&p.state))
                            @match &p.record {
                                Some(r) => {
                                    td.l { (r.phase) } td { (r.run_steps) } td { (format!("{:.3}", r.sim_time_s)) }
                                    td { (r.expected_end_s.map_or("–".into(), |e| format!("{e:.3}"))) }
                                    td { (r.percent().map_or("–".into(), |p| format!("{p:.0} %"))) }
                                    td { (r.checkpoint_age_s(crate::store::now()).map_or("none yet".into(), |a| format!("{a:.0}"))) }
                                    td { (r.resumed_from_steps.len()) }
                                }
                                None => { td.l colspan="7" { "no progress record yet" } }
                            }
                        }
                    }
                }
            }
        }
    }
}

/// The report of the settled runs: per group, each metric's mean ± std, its 95 %
/// interval and n.
fn report(c: &CampaignView) -> Markup {
    html! {
        h2 { "Report" }
        @match &c.report {
            None => p.muted { "No runs yet." },
            Some(rep) => {
                p.muted { "Settled runs only: mean ± standard deviation, [95 % confidence interval of the mean]; n per group and metric." }
                div.wide { table.sortable #report {
                    thead { tr {
                        @for b in &rep.by { th.l { (crate::report::chart::labels::name(b)) } }
                        th.l { "runs" }
                        @for m in &rep.metrics { th { (crate::report::chart::labels::label(m)) } }
                    } }
                    tbody {
                        @for (g, ci) in rep.groups.iter().zip(&c.intervals) {
                            tr {
                                @for v in &g.values { td.l.stat { (plain(v)) } }
                                td.l { (run_counts(g)) }
                                @for (s, i) in g.stats.iter().zip(ci) {
                                    @match s {
                                        None => td { "–" },
                                        Some(s) => td.stat data-v=(s.mean) {
                                            (format!("{:.3}", s.mean))
                                            @if let Some(sd) = s.std { " ± " (format!("{sd:.3}")) }
                                            @if let Some((lo, hi)) = i { br; span.muted { "[" (format!("{lo:.3}, {hi:.3}")) "]" } }
                                            " " span.muted { "n " (s.n) }
                                        },
                                    }
                                }
                            }
                        }
                    }
                } }
            }
        }
    }
}

/// Every run with its varying parameters and main results, the filter box and the
/// export links.
fn runs(c: &CampaignView) -> Markup {
    let name = &c.line.row.name;
    let params: Vec<&String> = c.line.row.varying.iter().collect();
    html! {
        h2 { "Runs" }
        p {
            input #filter type="search" placeholder="filter runs";
            " export: "
            a href={ "/campaign/" (url_part(name)) "/runs.csv" } { "CSV" } " · "
            a href={ "/campaign/" (url_part(name)) "/runs.json" } { "JSON" }
        }
        div.wide { table.sortable #runs {
            thead { tr {
                th { "id" }
                @for p in &params { th.l { (p) } }
                th { "seed" } th.l { "status" } th { "wall time, s" } th { "AOR, °" } th { "AOR (JGS), °" }
                th { "e final" } th { "Z final" }
            } }
            tbody {
                @for r in &c.rows {
                    tr {
                        td { a href={ "/run/" (r.id) } { (r.id) } }
                        @for p in &params { td.l { (r.params.get(*p).map_or("–".into(), plain)) } }
                        td { (r.seed) }
                        (state_cell(&run_status(r)))
                        td { (num(r.result.get("wall_s_total"), 1)) }
                        td { (num(r.result.get("aor_deg"), 2)) }
                        td { (num(r.result.get("aor_jgs_deg"), 2)) }
                        td { (num(r.result.get("void_ratio_final"), 3)) }
                        td { (num(r.result.get("coordination_final"), 2)) }
                    }
                }
            }
        } }
    }
}

/// A run's status cell text: the job state, or its result's status when done.
fn run_status(r: &JobRow) -> String {
    match r.result.get("status").and_then(Value::as_str) {
        Some(s) if r.state == "done" => s.to_string(),
        _ => r.state.clone(),
    }
}
