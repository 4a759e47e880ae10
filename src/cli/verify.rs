//! `aor-campaign verify`: the verification table.

use crate::verify::{CASES, run_all};
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct VerifyArgs {
    /// Print the results as a JSON array.
    #[arg(long)]
    json: bool,
    /// Run only the cases whose name contains this text.
    #[arg(long, default_value = "")]
    only: String,
}

pub fn run(args: &VerifyArgs) -> anyhow::Result<ExitCode> {
    if !CASES.iter().any(|(n, _)| n.contains(&args.only)) {
        let names: Vec<_> = CASES.iter().map(|(n, _)| *n).collect();
        anyhow::bail!(
            "no verification case matches `{}` (cases: {})",
            args.only,
            names.join(", ")
        );
    }
    let results = run_all(&args.only);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&results)?);
    } else {
        println!(
            "{:<20} {:>12} {:>12} {:>10}  {:<4}  detail",
            "case", "expected", "measured", "tolerance", "pass"
        );
        for r in &results {
            println!(
                "{:<20} {:>12.5e} {:>12.5e} {:>10.1e}  {:<4}  {}",
                r.case,
                r.expected,
                r.measured,
                r.tolerance,
                if r.pass { "yes" } else { "NO" },
                r.detail
            );
        }
    }
    let failed = results.iter().filter(|r| !r.pass).count();
    if failed > 0 {
        eprintln!("{failed} of {} verification cases failed", results.len());
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}
