//! The SQLite store: schema from `migrations/*.sql`, campaigns and their jobs, job states
//! and leases, results. Every change that must not be seen half done is one transaction.

pub mod calibration;
pub mod columns;
mod identity;
pub mod ingest;
pub mod lease;
mod os_reason;
pub mod owner;
pub mod query;
pub mod register;
pub mod slurm;
mod writable;

pub use calibration::CalibrationRow;
pub use columns::numeric_columns;
pub use ingest::{FinishedJob, Ingested};
pub use lease::{Claim, ClaimedJob, Reclaimed};
pub use owner::Owner;
pub use query::{ActiveJob, CampaignRow, JobDetail, JobRow, StateCounts};
pub use register::{CampaignKind, NewCampaign, NewJob, Registered};
pub use slurm::{ArrayRow, OutstandingJob};

use rusqlite::Connection;
use rusqlite_migration::{M, Migrations};
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    // The cause is in the message and deliberately not a `source`: printed as a chain it
    // would appear twice.
    // `os`: what the operating system said, where SQLite's I/O failed (" (...)"), or "".
    #[error("database {path}: {cause}{os}")]
    Sqlite {
        path: String,
        cause: rusqlite::Error,
        os: String,
    },
    #[error("database {path}: cannot create its folder {dir}: {cause}")]
    Folder {
        path: String,
        dir: String,
        cause: std::io::Error,
    },
    // The cause without the migration's SQL, which says nothing to a user.
    #[error("database {path}: applying the schema migrations: {cause}")]
    Migration { path: String, cause: String },
    /// A request the database's contents forbid (the message says why and what to do).
    #[error("database {path}: {message}")]
    Refused { path: String, message: String },
    #[error(
        "database {path}: schema version {found}, this program's is {expected}: open it once with a command that migrates (e.g. status)"
    )]
    Schema {
        path: String,
        found: usize,
        expected: usize,
    },
}

pub type Result<T> = std::result::Result<T, StoreError>;

const MIGRATIONS: &[M<'static>] = &[
    M::up(include_str!("../../migrations/0001_init.sql")),
    M::up(include_str!("../../migrations/0002_slurm.sql")),
    M::up(include_str!("../../migrations/0003_kernel_counters.sql")),
    M::up(include_str!("../../migrations/0004_checkpoints.sql")).foreign_key_check(),
    M::up(include_str!("../../migrations/0005_calibrations.sql")),
    M::up(include_str!("../../migrations/0006_n_side.sql")),
    M::up(include_str!("../../migrations/0007_campaign_kind.sql")),
    M::up(include_str!("../../migrations/0008_grain.sql")),
    M::up(include_str!("../../migrations/0009_sizes.sql")),
    M::up(include_str!("../../migrations/0010_rayleigh.sql")),
];

/// A connection to the database file. One per thread or process; SQLite's WAL lets
/// readers (`status`, `report`) work while a campaign writes.
pub struct Store {
    conn: Connection,
    path: PathBuf,
}

impl Store {
    /// Opens (creating if needed) the database and brings its schema up to date.
    pub fn open(path: &Path) -> Result<Self> {
        let name = path.display().to_string();
        let sql = sql_error(path);
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|cause| StoreError::Folder {
                path: name.clone(),
                dir: dir.display().to_string(),
                cause,
            })?;
        }
        writable::check(path)?;
        os_reason::install();
        let mut conn = Connection::open(path).map_err(&sql)?;
        let sql = sql_error_on(&conn, path);
        // Writers of other processes hold the lock for milliseconds: wait rather than fail.
        conn.busy_timeout(Duration::from_secs(30)).map_err(&sql)?;
        // Before anything changes the file: another program's database stays as it is.
        identity::check(&conn, path, MIGRATIONS.len())?;
        conn.pragma_update(None, "journal_mode", "WAL")
            .map_err(&sql)?;
        conn.pragma_update(None, "synchronous", "NORMAL")
            .map_err(&sql)?;
        // Off while migrating (a migration may rebuild a table others refer to; those that
        // do check the keys after), on for everything else.
        conn.pragma_update(None, "foreign_keys", "OFF")
            .map_err(&sql)?;
        Migrations::from_slice(MIGRATIONS)
            .to_latest(&mut conn)
            .map_err(|cause| StoreError::Migration {
                path: name.clone(),
                cause: match cause {
                    rusqlite_migration::Error::RusqliteError { err, .. } => err.to_string(),
                    other => other.to_string(),
                },
            })?;
        conn.pragma_update(None, "foreign_keys", "ON")
            .map_err(&sql)?;
        Ok(Self {
            conn,
            path: path.to_path_buf(),
        })
    }

    /// A read-only connection to a database already at the latest schema (the status
    /// page's reads: they never take a write lock, so they never hold up the workers).
    pub fn open_read_only(path: &Path) -> Result<Self> {
        use rusqlite::OpenFlags;
        os_reason::install();
        let sql = sql_error(path);
        let conn = Connection::open_with_flags(
            path,
            OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_NO_MUTEX,
        )
        .map_err(&sql)?;
        conn.busy_timeout(Duration::from_secs(30)).map_err(&sql)?;
        let version = conn
            .pragma_query_value(None, "user_version", |r| r.get::<_, i64>(0))
            .map_err(&sql)? as usize;
        if version != MIGRATIONS.len() {
            return Err(StoreError::Schema {
                path: path.display().to_string(),
                found: version,
                expected: MIGRATIONS.len(),
            });
        }
        Ok(Self {
            conn,
            path: path.to_path_buf(),
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    fn err(&self, cause: rusqlite::Error) -> StoreError {
        sql_error_on(&self.conn, &self.path)(cause)
    }
}

/// Wraps an SQLite error with the database's path (a closure that owns the path, so it can
/// be used while a transaction borrows the store).
pub(crate) fn sql_error(path: &Path) -> impl Fn(rusqlite::Error) -> StoreError + use<> {
    let path = path.display().to_string();
    move |cause| StoreError::Sqlite {
        path: path.clone(),
        os: os_reason::take_for(&cause).map_or(String::new(), |os| format!(" ({os})")),
        cause,
    }
}

/// As [`sql_error`], for errors of statements on `conn`: an I/O failure then also says the
/// errno SQLite kept (a failed write is not logged). Only for use while `conn` is open.
pub(crate) fn sql_error_on(
    conn: &Connection,
    path: &Path,
) -> impl Fn(rusqlite::Error) -> StoreError + use<> {
    let path = path.display().to_string();
    // SAFETY: the handle is only read, by `sqlite3_system_errno`, while the connection
    // that owns it is open (the closures live inside the store's methods).
    let handle = unsafe { conn.handle() };
    move |cause| {
        let os = os_reason::take_for(&cause)
            .or_else(|| os_reason::errno_for(&cause, handle))
            .map_or(String::new(), |os| format!(" ({os})"));
        StoreError::Sqlite {
            path: path.clone(),
            cause,
            os,
        }
    }
}

/// Unix time, s.
pub fn now() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

#[cfg(test)]
mod tests {
    #[test]
    fn migrations_are_valid() {
        rusqlite_migration::Migrations::from_slice(super::MIGRATIONS)
            .validate()
            .unwrap();
    }
}
