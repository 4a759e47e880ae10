//! The command line: one file per subcommand, each parsing its flags and calling the library.

mod bench;
mod bench_compare;
mod bench_models;
mod calibrate;
mod chart;
mod collect;
mod db_args;
mod executor_args;
mod export;
pub mod measure;
mod plan;
mod report;
mod resume;
mod serve;
mod shape;
pub mod simulate;
mod smoke;
mod status;
mod submit;
mod verify;
mod worker;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "aor-campaign",
    version,
    about = "Angle-of-repose DEM campaigns"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the kernel's verification cases and print the table.
    Verify(verify::VerifyArgs),
    /// Print a clump template's mass properties and shape descriptors.
    Shape(shape::ShapeArgs),
    /// Re-measure a saved state (JSON snapshot) with chosen method settings; prints JSON.
    Measure(measure::MeasureArgs),
    /// What a campaign will cost: steps, core-hours and wall time per group, before it runs.
    Plan(plan::PlanArgs),
    /// Run one complete simulation (generation, collapse, repose, measurements).
    Simulate(simulate::SimulateArgs),
    /// Register a campaign file (idempotent) and run its jobs (here, or as a Slurm job array).
    Submit(submit::SubmitArgs),
    /// Run the pending jobs, and those of a stopped worker.
    Resume(resume::ResumeArgs),
    /// Bring the result files of Slurm workers into the database.
    Collect(collect::CollectArgs),
    /// Run one Slurm array task's jobs (the generated sbatch script calls it).
    Worker(worker::WorkerArgs),
    /// Jobs by state, throughput and time left, per campaign.
    Status(status::StatusArgs),
    /// A live status page of the database's campaigns (a local web server with a token).
    Serve(serve::ServeArgs),
    /// Find the parameters that reproduce measured targets, from seeded rounds of runs.
    Calibrate(calibrate::CalibrateArgs),
    /// Mean, standard deviation, min and max per group of runs.
    Report(report::ReportArgs),
    /// One row per run with its parameters and results (CSV or JSON).
    Export(export::ExportArgs),
    /// The study's figures as PNG or SVG (by the output's extension).
    #[command(subcommand)]
    Chart(chart::ChartCommand),
    /// Generate one seed of the campaign files' groups and check each ends as built.
    Smoke(smoke::SmokeArgs),
    /// Benchmarks (sphere-steps per second).
    #[command(subcommand)]
    Bench(bench::BenchCommand),
}

pub fn main() -> ExitCode {
    quiet_on_closed_pipe();
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn")),
        )
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Verify(a) => verify::run(a),
        Command::Shape(a) => shape::run(a),
        Command::Bench(c) => bench::run(c),
        Command::Measure(a) => measure::run(a).map(|()| ExitCode::SUCCESS),
        Command::Plan(a) => plan::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Submit(a) => submit::run(a),
        Command::Resume(a) => resume::run(a),
        Command::Status(a) => status::run(a),
        Command::Serve(a) => serve::run(a),
        Command::Collect(a) => collect::run(a),
        Command::Worker(a) => worker::run(a),
        Command::Calibrate(a) => calibrate::run(a),
        Command::Report(a) => report::run(a),
        Command::Export(a) => export::run(a),
        Command::Chart(c) => chart::run(c),
        Command::Smoke(a) => smoke::run(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// A reader that stops early (`aor-campaign ... | head`) ends the program as it ends
/// `grep`, by SIGPIPE, without a word: Rust ignores that signal, so that every print to a
/// closed pipe would panic instead. Sockets (`serve`) are written with MSG_NOSIGNAL and
/// never raise it.
fn quiet_on_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: called first in `main`, before any thread starts; SIG_DFL is a valid handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
