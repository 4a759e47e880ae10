//! `aor-campaign chart KIND ... -o FILE`: the study's figures as PNG or SVG (by the
//! output's extension), from the database or from a saved state.

use super::db_args::DbArgs;
use crate::measure::{MeasureSettings, StateKind, read_state};
use crate::report::chart::{self, Figure, states::Csl, up_to_one};
use crate::report::check_metrics;
use crate::report::size_effect::size_series;
use crate::store::Store;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Subcommand)]
pub enum ChartCommand {
    /// A metric (mean ± std) against a varying parameter, one series per device and other
    /// parameters, with the wall time per run below.
    Param(ParamArgs),
    /// The AOR against n_part with the fit alpha(N) = a + b exp(c N), and against N_side.
    Size(CampaignArgs),
    /// The distribution of a metric per group (repeatability).
    Hist(HistArgs),
    /// Speed against accuracy: wall time per run (log) against the AOR, per parameter value.
    Tradeoff(TradeoffArgs),
    /// The AOR of a saved state against the window's x~_max / x~_box.
    Window(WindowArgs),
    /// The sub-volume void ratio of a saved state against C for several N_mc, and the
    /// tetrahedra value.
    Subvolume(SubvolumeArgs),
    /// Where a speed-up fails: per device, the runs that ended unstable (with their reasons)
    /// and the cost per run, then the AOR (both methods), lost grains, Z and e_final against
    /// the parameter, with the smallest value as the reference band.
    Stability(StabilityArgs),
    /// Final heaps in the (e, p) plane (with a critical-state line), and alpha against phi_mob.
    States(StatesArgs),
    /// The AOR (both methods) and e_final against each shape index of the grain: a grain's
    /// mean ± std per point, one series per device, the study's grain labelled, each
    /// device's R² of the regression on the indices in the footer.
    Shape(CampaignArgs),
    /// A calibration: each parameter's posterior per round, each target's response over
    /// each parameter with the surrogate and the measurement, the posterior map for two.
    Calibration(CalibrationArgs),
}

#[derive(Debug, clap::Args)]
pub struct CalibrationArgs {
    #[command(flatten)]
    pub db: DbArgs,
    /// The calibration's name (its file's "name").
    #[arg(long)]
    pub calibration: String,
    #[command(flatten)]
    pub out: Output,
}

#[derive(Debug, clap::Args)]
pub struct Output {
    /// The output file: .png or .svg.
    #[arg(short = 'o', long)]
    pub output: PathBuf,
    /// Width and height in pixels (default: 1000 wide, 700 or 1150 high).
    #[arg(long)]
    pub width: Option<u32>,
    #[arg(long)]
    pub height: Option<u32>,
}

#[derive(Debug, clap::Args)]
pub struct CampaignArgs {
    #[command(flatten)]
    pub db: DbArgs,
    #[arg(long)]
    pub campaign: String,
    #[command(flatten)]
    pub out: Output,
}

#[derive(Debug, clap::Args)]
pub struct ParamArgs {
    #[command(flatten)]
    pub c: CampaignArgs,
    /// The parameter on the x axis (a JSON path: rho, wall_speed_factor, n_part, phi_gen, ...).
    #[arg(long)]
    pub x: String,
    /// The result column on the y axis.
    #[arg(long, default_value = "aor_deg")]
    pub y: String,
}

#[derive(Debug, clap::Args)]
pub struct HistArgs {
    #[command(flatten)]
    pub c: CampaignArgs,
    #[arg(long, default_value = "aor_deg")]
    pub y: String,
    /// Group by these job parameters (default: device).
    #[arg(long, value_delimiter = ',', default_value = "device")]
    pub by: Vec<String>,
    /// Number of bins (default: Sturges' rule, at least 5).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub bins: Option<u64>,
}

#[derive(Debug, clap::Args)]
pub struct TradeoffArgs {
    #[command(flatten)]
    pub c: CampaignArgs,
    /// The speed-up parameter (wall_speed_factor, rho, dt_fraction, measure.n_mc, n_part, ...).
    #[arg(long)]
    pub x: String,
    /// Its most faithful value (default: the most expensive one of each series).
    #[arg(long)]
    pub faithful: Option<String>,
    /// Plot the deviation from the faithful setting's mean instead of the AOR.
    #[arg(long)]
    pub deviation: bool,
    /// The wall-time column on the x axis (wall_s_collapse leaves out the generation, which
    /// only the first run on each sample pays).
    #[arg(long, default_value = "wall_s_total")]
    pub time: String,
}

#[derive(Debug, clap::Args)]
pub struct StabilityArgs {
    #[command(flatten)]
    pub c: CampaignArgs,
    /// The parameter on the x axis.
    #[arg(long, default_value = "dt_fraction")]
    pub x: String,
    /// A campaign of the same series with a stability check relaxed (e.g. dt-map-relaxed):
    /// its runs' endings are drawn dashed beside the campaign's.
    #[arg(long)]
    pub relaxed: Option<String>,
    /// The cost on the right-hand axis: a result column (steps_collapse where the runs
    /// shared the machine with other work and their wall times mean little).
    #[arg(long, default_value = "wall_s_total")]
    pub cost: String,
}

#[derive(Debug, clap::Args)]
pub struct WindowArgs {
    /// A state file (`simulate --save-state FILE`).
    #[arg(long)]
    pub state: PathBuf,
    /// Smallest x~_max / x~_box of the scan (to 1).
    #[arg(long, default_value_t = 0.1)]
    pub from: f64,
    /// Steps of the scan.
    #[arg(long, default_value_t = 36)]
    pub steps: usize,
    #[command(flatten)]
    pub out: Output,
}

#[derive(Debug, clap::Args)]
pub struct SubvolumeArgs {
    #[arg(long)]
    pub state: PathBuf,
    /// Which state it is (decides the sub-volume's shape).
    #[arg(long, value_enum, default_value_t = StateKind::Final)]
    pub kind: StateKind,
    /// Smallest C (to 1).
    #[arg(long, default_value_t = 0.55)]
    pub from: f64,
    #[arg(long, default_value_t = 18)]
    pub steps: usize,
    /// The N_mc values, one series each.
    #[arg(long, value_delimiter = ',', default_value = "10,100,1000")]
    pub n_mc: Vec<usize>,
    #[command(flatten)]
    pub out: Output,
}

#[derive(Debug, clap::Args)]
pub struct StatesArgs {
    #[command(flatten)]
    pub c: CampaignArgs,
    /// Critical-state line E_REF,LAMBDA,XI: e = E_REF - LAMBDA (p / 100 kPa)^XI.
    #[arg(long, value_name = "E_REF,LAMBDA,XI", value_parser = parse_csl)]
    pub csl: Option<Csl>,
    /// One series per value of these job parameters.
    #[arg(long, value_delimiter = ',', default_value = "device")]
    pub by: Vec<String>,
}

fn parse_csl(s: &str) -> Result<Csl, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("--csl E_REF,LAMBDA,XI: {e}"))?;
    match v[..] {
        [e_ref, lambda, xi] => Ok(Csl { e_ref, lambda, xi }),
        _ => Err(format!(
            "--csl takes three numbers E_REF,LAMBDA,XI, got {}",
            v.len()
        )),
    }
}

fn file_name(p: &std::path::Path) -> String {
    p.file_name().map_or_else(
        || p.display().to_string(),
        |n| n.to_string_lossy().to_string(),
    )
}

fn open(db: &DbArgs) -> anyhow::Result<Store> {
    if !db.db.exists() {
        anyhow::bail!(
            "no database at {}: submit a campaign first",
            db.db.display()
        );
    }
    Ok(Store::open(&db.db)?)
}

fn write(mut fig: Figure, out: &Output) -> anyhow::Result<ExitCode> {
    fig.size = (
        out.width.unwrap_or(fig.size.0),
        out.height.unwrap_or(fig.size.1),
    );
    chart::save(&fig, &out.output)?;
    eprintln!("wrote {}", out.output.display());
    Ok(ExitCode::SUCCESS)
}

pub fn run(cmd: &ChartCommand) -> anyhow::Result<ExitCode> {
    let (fig, out) = match cmd {
        ChartCommand::Param(a) => (param(a)?, &a.c.out),
        ChartCommand::Size(a) => (size(a)?, &a.out),
        ChartCommand::Hist(a) => (hist(a)?, &a.c.out),
        ChartCommand::Tradeoff(a) => (tradeoff(a)?, &a.c.out),
        ChartCommand::Stability(a) => (stability(a)?, &a.c.out),
        ChartCommand::Window(a) => (window(a)?, &a.out),
        ChartCommand::Subvolume(a) => (subvolume(a)?, &a.out),
        ChartCommand::Calibration(a) => (calibration(a)?, &a.out),
        ChartCommand::States(a) => (states(a)?, &a.c.out),
        ChartCommand::Shape(a) => (shape(a)?, &a.out),
    };
    write(fig, out)
}

fn param(a: &ParamArgs) -> anyhow::Result<Figure> {
    check_metrics(std::slice::from_ref(&a.y)).map_err(anyhow::Error::msg)?;
    let (c, rows) = crate::report::campaign_rows(&open(&a.c.db)?, &a.c.campaign)?;
    Ok(chart::param::figure(&c, &rows, &a.x, &a.y))
}

fn size(a: &CampaignArgs) -> anyhow::Result<Figure> {
    let (c, rows) = crate::report::campaign_rows(&open(&a.db)?, &a.campaign)?;
    Ok(chart::size::figure(&c.name, &size_series(&c, &rows)))
}

fn shape(a: &CampaignArgs) -> anyhow::Result<Figure> {
    let (c, rows) = crate::report::campaign_rows(&open(&a.db)?, &a.campaign)?;
    Ok(chart::shape::figure(&c, &rows))
}

fn hist(a: &HistArgs) -> anyhow::Result<Figure> {
    check_metrics(std::slice::from_ref(&a.y)).map_err(anyhow::Error::msg)?;
    let (c, rows) = crate::report::campaign_rows(&open(&a.c.db)?, &a.c.campaign)?;
    Ok(chart::hist::figure(
        &c.name,
        &rows,
        &a.by,
        &a.y,
        a.bins.map(|b| b as usize),
    ))
}

fn tradeoff(a: &TradeoffArgs) -> anyhow::Result<Figure> {
    let (c, rows) = crate::report::campaign_rows(&open(&a.c.db)?, &a.c.campaign)?;
    check_metrics(std::slice::from_ref(&a.time)).map_err(anyhow::Error::msg)?;
    Ok(chart::tradeoff::figure(
        &c,
        &rows,
        &a.x,
        a.faithful.as_deref(),
        a.deviation,
        &a.time,
    ))
}

fn stability(a: &StabilityArgs) -> anyhow::Result<Figure> {
    check_metrics(std::slice::from_ref(&a.cost)).map_err(anyhow::Error::msg)?;
    let store = open(&a.c.db)?;
    let (c, rows) = crate::report::campaign_rows(&store, &a.c.campaign)?;
    let relaxed = match &a.relaxed {
        Some(name) => Some(crate::report::campaign_rows(&store, name)?.1),
        None => None,
    };
    Ok(chart::stability::figure(
        &c,
        &rows,
        &a.x,
        relaxed.as_deref(),
        &a.cost,
    ))
}

fn window(a: &WindowArgs) -> anyhow::Result<Figure> {
    let s = read_state(&a.state)?;
    Ok(chart::window::figure(
        &file_name(&a.state),
        &s,
        &MeasureSettings::default(),
        &up_to_one(a.from, a.steps),
    ))
}

fn subvolume(a: &SubvolumeArgs) -> anyhow::Result<Figure> {
    let s = read_state(&a.state)?;
    Ok(chart::subvolume::figure(
        &file_name(&a.state),
        &s,
        a.kind,
        &MeasureSettings::default(),
        &up_to_one(a.from, a.steps),
        &a.n_mc,
    ))
}

fn calibration(a: &CalibrationArgs) -> anyhow::Result<Figure> {
    let store = open(&a.db)?;
    let record = super::calibrate::stored_record(&store, &a.calibration, &a.db.db)?;
    Ok(chart::calibration::figure(&record))
}

fn states(a: &StatesArgs) -> anyhow::Result<Figure> {
    let (c, rows) = crate::report::campaign_rows(&open(&a.c.db)?, &a.c.campaign)?;
    Ok(chart::states::figure(&c, &rows, &a.by, a.csl))
}
