//! The status page's HTML (maud): a small stylesheet, a few lines of script for the
//! auto-refresh, sorting and filtering of tables, and the confirmations of the controls.

mod campaign;

use super::view::{CampaignLine, RunView};
use maud::{DOCTYPE, Markup, PreEscaped, html};
use serde_json::Value;

pub use campaign::campaign;

const STYLE: &str = "
body { font-family: 'DejaVu Sans', Arial, sans-serif; margin: 1.5em; color: #222; }
h1, h2 { font-weight: 600; } h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 1.6em; }
table { border-collapse: collapse; font-size: 0.9em; margin: 0.5em 0; }
th, td { border-bottom: 1px solid #ddd; padding: 0.25em 0.6em; text-align: right; }
th { background: #f3f3f3; cursor: pointer; } td.l, th.l { text-align: left; }
.state-pending { color: #777; } .state-running { color: #0a58ca; font-weight: 600; }
.state-interrupted { color: #b26a00; } .state-done { color: #137333; }
.state-failed { color: #b3261e; font-weight: 600; } .state-cancelled { color: #999; }
.wide { overflow-x: auto; } td.stat { white-space: nowrap; }
.charts { column-width: 560px; column-gap: 1.5em; }
figure { margin: 0 0 1.2em 0; break-inside: avoid; }
figure svg { width: 100%; height: auto; border: 1px solid #eee; }
figcaption { font-size: 0.9em; color: #555; }
pre { background: #f7f7f7; padding: 0.8em; overflow: auto; max-height: 30em; font-size: 0.85em; }
.muted { color: #777; } nav { margin-bottom: 1em; }
button { padding: 0.2em 0.8em; }
";

/// Sorting on a header click, the filter box, and the auto-refresh (kept off while the
/// filter box has text, so what the user typed stays).
const SCRIPT: &str = "
document.querySelectorAll('table.sortable').forEach(t => {
  t.querySelectorAll('th').forEach((th, i) => th.addEventListener('click', () => {
    const body = t.tBodies[0], rows = Array.from(body.rows);
    const dir = th.dataset.dir === 'asc' ? -1 : 1; th.dataset.dir = dir === 1 ? 'asc' : 'desc';
    const key = r => { const v = r.cells[i].dataset.v ?? r.cells[i].textContent.trim();
                       const n = parseFloat(v); return isNaN(n) ? v : n; };
    rows.sort((a, b) => { const x = key(a), y = key(b);
      return (typeof x === 'number' && typeof y === 'number' ? x - y : String(x).localeCompare(String(y))) * dir; });
    rows.forEach(r => body.appendChild(r));
  }));
});
const filter = document.getElementById('filter');
if (filter) filter.addEventListener('input', () => {
  const q = filter.value.toLowerCase();
  document.querySelectorAll('#runs tbody tr').forEach(r =>
    r.style.display = r.textContent.toLowerCase().includes(q) ? '' : 'none');
});
const auto = document.getElementById('auto');
setTimeout(() => { if (auto && auto.checked && !(filter && filter.value)) location.reload(); }, 10000);
";

/// A path segment, percent-encoded (campaign names are plain, but never trusted).
pub fn url_part(s: &str) -> String {
    s.bytes()
        .map(|b| {
            if b.is_ascii_alphanumeric() || b"-_.~".contains(&b) {
                (b as char).to_string()
            } else {
                format!("%{b:02X}")
            }
        })
        .collect()
}

fn layout(title: &str, body: Markup) -> String {
    html! {
        (DOCTYPE)
        html lang="en" {
            head {
                meta charset="utf-8";
                title { (title) " · aor-campaign" }
                style { (PreEscaped(STYLE)) }
            }
            body {
                nav {
                    a href={ "/" } { "campaigns" }
                    " · "
                    label { input #auto type="checkbox" checked; " refresh every 10 s" }
                }
                (body)
                script { (PreEscaped(SCRIPT)) }
            }
        }
    }
    .into_string()
}

/// Unix seconds as `YYYY-MM-DD HH:MM:SS` UTC.
pub fn utc(t: f64) -> String {
    let secs = t.floor() as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Days since 1970-01-01 to a civil date (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

fn opt_time(t: Option<f64>) -> String {
    t.map_or("–".into(), utc)
}

fn num(v: Option<&Value>, digits: usize) -> String {
    match v {
        Some(Value::Number(n)) => n.as_f64().map_or("–".into(), |f| format!("{f:.digits$}")),
        Some(Value::String(s)) => s.clone(),
        Some(Value::Bool(b)) => b.to_string(),
        _ => "–".into(),
    }
}

/// A parameter's value as it was written: strings bare, whole numbers without `.0`.
fn plain(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Number(n) => match n.as_f64() {
            Some(f) if f.fract() == 0.0 && f.abs() < 1e15 => format!("{}", f as i64),
            _ => n.to_string(),
        },
        other => other.to_string(),
    }
}

/// The groups' run counts in one cell: settled, and the others only where there are any.
fn run_counts(g: &crate::report::Group) -> String {
    let mut s = format!("{} settled", g.settled);
    for (n, what) in [
        (g.not_settled, "not settled"),
        (g.unstable, "unstable"),
        (g.failed, "failed"),
        (g.unfinished, "unfinished"),
    ] {
        if n > 0 {
            s += &format!(", {n} {what}");
        }
    }
    s
}

fn state_cell(state: &str) -> Markup {
    html! { td.l class={ "state-" (state) } { (state) } }
}

pub fn campaigns(list: &[CampaignLine]) -> String {
    let body = html! {
        h1 { "Campaigns" }
        @if list.is_empty() {
            p.muted { "No campaign in this database yet: `aor-campaign submit campaigns/quick.json`." }
        } @else {
            table.sortable {
                thead { tr {
                    th.l { "campaign" } th { "jobs" } th { "pending" } th { "running" }
                    th { "interrupted" } th { "done" } th { "failed" } th { "cancelled" }
                    th { "jobs/h" } th { "time left" } th.l { "first start (UTC)" }
                    th.l { "last finish (UTC)" } th.l { "Slurm" }
                } }
                tbody {
                    @for c in list {
                        @let n = &c.counts;
                        tr {
                            td.l { a href={ "/campaign/" (url_part(&c.row.name)) } { (c.row.name) }
                                   br; span.muted { (c.row.description) } }
                            td { (c.total) } td { (n.pending) } td { (n.running) } td { (n.interrupted) }
                            td { (n.done) } td { (n.failed) } td { (n.cancelled) }
                            td { (c.per_hour.map_or("–".into(), |r| format!("{r:.1}"))) }
                            td data-v=(c.left_s.unwrap_or(0.0)) {
                                @if n.left() == 0 { "complete" }
                                @else { (c.left_s.map_or("–".into(), crate::plan::human)) }
                            }
                            td.l { (opt_time(n.first_started_at)) }
                            td.l { (opt_time(n.last_finished_at)) }
                            td.l {
                                @match &c.slurm {
                                    None => "–",
                                    Some(s) => @match &s.queue_error {
                                        Some(e) => { (s.arrays.join(", ")) ": queue unknown (" (e) ")" }
                                        None => { (s.arrays.join(", ")) ": " (s.queued) " queued, " (s.running) " running, " (s.not_in_queue) " neither" }
                                    },
                                }
                            }
                        }
                    }
                }
            }
        }
    };
    layout("campaigns", body)
}

pub fn run(r: &RunView) -> String {
    let d = &r.detail;
    let pretty = |v: &Value| serde_json::to_string_pretty(v).unwrap_or_default();
    let result = d.result.as_ref();
    let status = result.and_then(|v| v.get("status")).and_then(Value::as_str);
    let unstable = result
        .and_then(|v| v.pointer("/diagnostics/unstable_reason"))
        .and_then(Value::as_str);
    let errors = result
        .and_then(|v| v.get("errors"))
        .and_then(Value::as_object)
        .filter(|e| !e.is_empty());
    let body = html! {
        h1 { "Run " (d.id) }
        p {
            "campaign " a href={ "/campaign/" (url_part(&d.campaign)) } { (d.campaign) }
            "; job " code { (d.key) } "; seed " (d.seed) "; attempts " (d.attempts)
            @if let Some(p) = d.params.as_object() {
                @for (k, v) in p { "; " (k) " " (plain(v)) }
            }
        }
        p { "state " span class={ "state-" (d.state) } { (d.state) }
            @if let Some(s) = status { "; result " strong { (s) } } }
        @if let Some(why) = unstable { p { "unstable: " (why) } }
        @if let Some(e) = &d.error { p { "error: " (e) } }
        @if d.state == "running" {
            p { "lease owner " code { (d.lease_owner.clone().unwrap_or_default()) }
                "; last heartbeat " (opt_time(d.lease_expires_at.map(|t| t - crate::store::lease::LEASE_S))) " UTC" }
        }
        @if let Some(rec) = &r.record { p #record { (rec.line(crate::store::now())) } }
        p.muted { "started " (opt_time(d.started_at)) ", finished " (opt_time(d.finished_at)) " (UTC)" }
        @if d.state == "failed" {
            form method="post" action={ "/run/" (d.id) "/retry" }
                onsubmit="return confirm('Run this failed job again?');" {
                button type="submit" { "Retry" }
            }
        }
        @if let Some(errors) = errors {
            h2 { "Measurement errors" }
            ul { @for (k, v) in errors { li { code { (k) } ": " (plain(v)) } } }
        }
        @if let Some(svg) = &r.profile_svg {
            h2 { "Heap profile" }
            figure { (PreEscaped(svg)) }
        }
        h2 { "Job (filled)" }
        pre { (pretty(&d.job)) }
        @if let Some(v) = result {
            h2 { "Result" }
            pre { (pretty(v)) }
        }
    };
    layout(&format!("run {}", d.id), body)
}

#[cfg(test)]
mod tests {
    #[test]
    fn unix_times_read_as_utc_dates() {
        assert_eq!(super::utc(0.0), "1970-01-01 00:00:00");
        assert_eq!(super::utc(1_798_070_400.0), "2026-12-24 00:00:00");
        assert_eq!(super::utc(951_782_400.5), "2000-02-29 00:00:00");
    }

    #[test]
    fn path_parts_are_percent_encoded() {
        assert_eq!(super::url_part("dt-map"), "dt-map");
        assert_eq!(super::url_part("a b/c"), "a%20b%2Fc");
    }
}
