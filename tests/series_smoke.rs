//! Every shipped series generates as built (docs/physics.md#every-series-settles): one seed
//! of the covering set of `campaigns/*.json` (every file, and every distinct deposition of
//! them, at least once) generated at full size (at most 10,000 grains), two at a time.
//! Each must reach a settled sample, except the time-step screens' steps beyond the stable
//! range, which must fail to: with the energy check on they must end unstable. The whole
//! list of groups: `aor-campaign smoke --all`.

use aor_campaign::campaign::load;
use aor_campaign::smoke::{Ending, Expect, campaign_files, covering_set, run_groups};
use std::collections::BTreeSet;
use std::path::Path;

#[test]
fn every_shipped_series_generates_as_built() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("campaigns");
    let campaigns: Vec<_> = campaign_files(&dir)
        .unwrap()
        .iter()
        .map(|f| load(f).unwrap_or_else(|e| panic!("{e}")))
        .collect();
    let set = covering_set(&campaigns);
    for c in &campaigns {
        let own = format!("{}: ", c.name);
        assert!(
            set.iter()
                .any(|g| g.campaign == c.name || g.stands_for.iter().any(|s| s.starts_with(&own))),
            "{} is covered",
            c.name
        );
    }
    let outcomes = run_groups(&set, 2, &|o| {
        eprintln!(
            "{}: {} [{} grains]: {:?} after {} steps in {:.1} s, peak overlap {:.3} (limit {:.3}){}",
            o.group.campaign,
            o.group.label,
            o.group.job.n_part(),
            o.ending,
            o.steps,
            o.wall_s,
            o.peak_overlap,
            o.overlap_limit,
            o.reason.as_ref().map_or(String::new(), |r| format!(": {r}"))
        )
    })
    .unwrap();
    let wrong: Vec<String> = outcomes
        .iter()
        .filter(|o| !o.as_built)
        .map(|o| {
            format!(
                "{}: {} built to {:?}, ended {:?}: {}",
                o.group.campaign,
                o.group.label,
                o.group.expect,
                o.ending,
                o.reason.as_deref().unwrap_or("")
            )
        })
        .collect();
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    // Both ways: the screen's failing steps are in the set, and the soft series settle.
    let screen_unstable = outcomes
        .iter()
        .filter(|o| o.group.campaign == "dt-map" && o.group.expect == Expect::FailsToSettle)
        .inspect(|o| assert_eq!(o.ending, Ending::Unstable, "{}", o.group.label))
        .count();
    assert_eq!(screen_unstable, 6, "0.6, 0.8 and 1.0 t_ref on both devices");
    let soft: BTreeSet<String> = outcomes
        .iter()
        .filter(|o| o.group.job.contact.kn < 2000.0 && o.ending == Ending::Settled)
        .map(|o| format!("{:?} {}", o.group.job.model, o.group.job.device.name()))
        .collect();
    assert_eq!(
        soft.len(),
        3,
        "soft clumps and potential particles settle: {soft:?}"
    );
    let wall: f64 = outcomes.iter().map(|o| o.wall_s).sum();
    eprintln!("{} groups, {wall:.0} s of generation", outcomes.len());
}
