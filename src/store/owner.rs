//! Who holds a lease: host, process id and the process's start time (so a reused pid is
//! not mistaken for the owner). On the owner's host, a lease whose process is gone can be
//! reclaimed at once instead of waiting for it to expire.

use std::fmt;

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Owner {
    pub host: String,
    pub pid: u32,
    /// Field 22 of /proc/PID/stat (clock ticks since boot); 0 where unknown.
    pub start: u64,
}

impl Owner {
    /// This process.
    pub fn this_process() -> Self {
        let pid = std::process::id();
        Self {
            host: hostname(),
            pid,
            start: process_start(pid).unwrap_or(0),
        }
    }

    /// Parses `host:pid:start`.
    pub fn parse(text: &str) -> Option<Self> {
        let mut parts = text.rsplitn(3, ':');
        let start = parts.next()?.parse().ok()?;
        let pid = parts.next()?.parse().ok()?;
        let host = parts.next()?.to_string();
        Some(Self { host, pid, start })
    }

    /// Whether the owner is known to be gone: on this host, and no process with its pid and
    /// start time. `false` when it may be alive or lives on another host.
    pub fn is_gone(&self) -> bool {
        if self.host != hostname() {
            return false;
        }
        match process_start(self.pid) {
            None => true,
            Some(start) => self.start != 0 && start != self.start,
        }
    }
}

impl fmt::Display for Owner {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.host, self.pid, self.start)
    }
}

fn hostname() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .ok()
        .filter(|h| !h.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "localhost".into())
}

/// The start time of a live process, `None` if there is none with that pid (a zombie
/// counts as gone: it runs nothing).
fn process_start(pid: u32) -> Option<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) may hold spaces: fields are counted after its ')'.
    let after = &stat[stat.rfind(')')? + 1..];
    let fields: Vec<&str> = after.split_whitespace().collect();
    if fields.first() == Some(&"Z") {
        return None;
    }
    fields.get(19)?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn this_process_is_alive_and_round_trips() {
        let me = Owner::this_process();
        assert!(!me.is_gone());
        assert_eq!(Owner::parse(&me.to_string()), Some(me.clone()));
        let other_start = Owner {
            start: me.start + 1,
            ..me.clone()
        };
        assert!(other_start.is_gone(), "a reused pid is not the owner");
        let elsewhere = Owner {
            host: "another-host".into(),
            pid: u32::MAX,
            start: 1,
        };
        assert!(
            !elsewhere.is_gone(),
            "another host's process cannot be checked"
        );
    }
}
