//! Signals that stop a run with a checkpoint: a thread waits for SIGUSR1 (what Slurm sends
//! before a time limit with `--signal=B:USR1@<s>`), SIGTERM and SIGINT, and raises the
//! run's stop flag; the run writes its checkpoint at its next check and ends interrupted.

use crate::run::checkpoint::StopFlag;
use tokio::signal::unix::{SignalKind, signal};

/// Starts the waiting thread; `Err` when the handlers cannot be installed.
pub fn stop_on_signals(flag: StopFlag) -> std::io::Result<()> {
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_io()
        .build()?;
    // Installed here, before the thread starts: a signal sent from now on is caught.
    let (mut usr1, mut term, mut int) = runtime.block_on(async {
        Ok::<_, std::io::Error>((
            signal(SignalKind::user_defined1())?,
            signal(SignalKind::terminate())?,
            signal(SignalKind::interrupt())?,
        ))
    })?;
    std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            runtime.block_on(async {
                let name = tokio::select! {
                    _ = usr1.recv() => "SIGUSR1",
                    _ = term.recv() => "SIGTERM",
                    _ = int.recv() => "SIGINT",
                };
                eprintln!("{name}: writing a checkpoint at the next check, then stopping");
                flag.raise();
            })
        })?;
    Ok(())
}
