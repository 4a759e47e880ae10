//! `aor-campaign serve`: the live status page of a database (see `serve`).

use crate::serve::{ServeOptions, serve};
use std::net::IpAddr;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    /// The SQLite database to show; it must exist (`submit` or `calibrate` creates it).
    #[arg(long, default_value = "aor.sqlite")]
    pub db: PathBuf,
    #[arg(long, default_value_t = 9080)]
    pub port: u16,
    /// The address to listen on (default: this machine only).
    #[arg(long, default_value = "127.0.0.1")]
    pub bind: IpAddr,
    /// Needed with a --bind that is not loopback: the page (and its two controls) is then
    /// reachable by anyone on that network who has the token.
    #[arg(long)]
    pub expose: bool,
    /// The access token to require, at least 16 characters (default: a random one, printed
    /// with the URL, percent-encoded).
    #[arg(long)]
    pub token: Option<String>,
}

pub fn run(args: &ServeArgs) -> anyhow::Result<ExitCode> {
    if !args.bind.is_loopback() {
        if !args.expose {
            anyhow::bail!(
                "--bind {} is not loopback: the status page, with its controls (retry a failed job, cancel pending jobs), would be reachable from the network by anyone with the token; add --expose to mean it, or tunnel instead (ssh -L {}:127.0.0.1:{})",
                args.bind,
                args.port,
                args.port
            );
        }
        eprintln!(
            "warning: listening on {}: anyone on that network with the token can read every campaign of {} and use the controls",
            args.bind,
            args.db.display()
        );
    }
    if !args.db.exists() {
        anyhow::bail!(
            "no database at {}: submit a campaign first",
            args.db.display()
        );
    }
    if args.token.as_ref().is_some_and(|t| t.len() < 16) {
        anyhow::bail!("--token must have at least 16 characters");
    }
    serve(&ServeOptions {
        db: args.db.clone(),
        bind: args.bind,
        port: args.port,
        token: args.token.clone(),
    })?;
    Ok(ExitCode::SUCCESS)
}
