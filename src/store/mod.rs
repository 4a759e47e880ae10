//! The SQLite store: schema from `migrations/*.sql`, campaigns and their jobs, job states
//! and leases, results. Every change that must not be seen half done is one transaction.

pub mod calibration;
pub mod columns;
pub mod ingest;
pub mod lease;
pub mod owner;
pub mod query;
pub mod register;
pub mod slurm;

pub use calibration::CalibrationRow;
pub use columns::numeric_columns;
pub use ingest::{FinishedJob, Ingested};
pub use lease::{Claim, ClaimedJob, Reclaimed};
pub use owner::Owner;
pub use query::{ActiveJob, CampaignRow, JobDetail, JobRow, StateCounts};
pub use register::{NewCampaign, NewJob, Registered};
pub use slurm::{ArrayRow, OutstandingJob};

use rusqlite::Connection;
use rusqlite_migration::{M, Migrations};
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    // The cause is in the message and deliberately not a `source`: printed as a chain it
    // would appear twice.
    #[error("database {path}: {cause}")]
    Sqlite {
        path: String,
        cause: rusqlite::Error,
    },
    #[error("database {path}: applying the schema migrations: {cause}")]
    Migration {
        path: String,
        cause: rusqlite_migration::Error,
    },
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
            std::fs::create_dir_all(dir).map_err(|e| StoreError::Sqlite {
                path: name.clone(),
                cause: rusqlite::Error::ToSqlConversionFailure(Box::new(e)),
            })?;
        }
        let mut conn = Connection::open(path).map_err(&sql)?;
        // Writers of other processes hold the lock for milliseconds: wait rather than fail.
        conn.busy_timeout(Duration::from_secs(30)).map_err(&sql)?;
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
                cause,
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
        sql_error(&self.path)(cause)
    }
}

/// Wraps an SQLite error with the database's path (a closure that owns the path, so it can
/// be used while a transaction borrows the store).
pub(crate) fn sql_error(path: &Path) -> impl Fn(rusqlite::Error) -> StoreError + use<> {
    let path = path.display().to_string();
    move |cause| StoreError::Sqlite {
        path: path.clone(),
        cause,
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
