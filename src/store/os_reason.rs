//! What the operating system said when SQLite's I/O failed. SQLite's own message is only
//! "disk I/O error" or "unable to open database file"; the system call, the file and the
//! errno go to its error log, which is kept here per thread and added to the error.

use std::cell::RefCell;
use std::sync::Once;

thread_local! {
    static LAST: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Starts keeping SQLite's log (once per process, before the first connection; where
/// SQLite was already started by other code, the log is not kept and errors say less).
pub fn install() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // SAFETY: `record` makes no SQLite call and is thread-safe (a thread-local).
        let _ = unsafe { rusqlite::trace::config_log(Some(record)) };
    });
}

fn record(code: std::ffi::c_int, message: &str) {
    // Only failures of the operating system: their log line names the system call.
    let primary = code & 0xff;
    let os = [
        rusqlite::ffi::SQLITE_IOERR,
        rusqlite::ffi::SQLITE_CANTOPEN,
        rusqlite::ffi::SQLITE_FULL,
        rusqlite::ffi::SQLITE_READONLY,
        rusqlite::ffi::SQLITE_PERM,
    ];
    // SQLite logs the statement that failed after the failure itself: keep the latter.
    if os.contains(&primary)
        && let Some(reason) = explain(message)
    {
        LAST.with(|l| *l.borrow_mut() = Some(reason));
    }
}

/// The last OS failure logged on this thread, taken (so an older one is not shown twice),
/// when `cause` is an error of the operating system's: e.g. `write(/d/aor.sqlite-wal):
/// No space left on device (os error 28)`.
pub fn take_for(cause: &rusqlite::Error) -> Option<String> {
    if !of_the_system(cause) {
        return None;
    }
    LAST.with(|l| l.borrow_mut().take())
}

/// The errno SQLite kept for the last failed system call on `handle`, when `cause` is an
/// error of the operating system's (a failed write is not logged, only kept).
pub fn errno_for(cause: &rusqlite::Error, handle: *mut rusqlite::ffi::sqlite3) -> Option<String> {
    if !of_the_system(cause) || handle.is_null() {
        return None;
    }
    // SAFETY: `handle` is an open connection's (see `sql_error_on`).
    let errno = unsafe { rusqlite::ffi::sqlite3_system_errno(handle) };
    (errno != 0).then(|| std::io::Error::from_raw_os_error(errno).to_string())
}

fn of_the_system(cause: &rusqlite::Error) -> bool {
    use rusqlite::ErrorCode::*;
    matches!(
        cause,
        rusqlite::Error::SqliteFailure(e, _) if matches!(
            e.code,
            SystemIoFailure | CannotOpen | DiskFull | ReadOnly | PermissionDenied
        )
    )
}

/// `os_unix.c:43907: (28) write(/d/f) - ...` as `write(/d/f): <the errno's text> (os error
/// 28)` (SQLite's own text of the errno may be empty).
fn explain(line: &str) -> Option<String> {
    let (_, rest) = line.split_once(": (")?;
    let (errno, rest) = rest.split_once(") ")?;
    let errno: i32 = errno.parse().ok()?;
    let call = rest.split(" - ").next().unwrap_or(rest).trim();
    Some(format!(
        "{call}: {}",
        std::io::Error::from_raw_os_error(errno)
    ))
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_log_line_becomes_the_call_and_the_errno() {
        assert_eq!(
            super::explain("os_unix.c:43907: (28) write(/d/aor.sqlite-wal) - ").as_deref(),
            Some("write(/d/aor.sqlite-wal): No space left on device (os error 28)")
        );
        assert_eq!(super::explain("something else"), None);
    }
}
