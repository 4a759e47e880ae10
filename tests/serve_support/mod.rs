//! Shared by the status-page tests: a `serve` child on a free port (killed when dropped),
//! plain HTTP requests to it, and the page's run count.

#![allow(dead_code)]

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// A `serve` child; `port` is the one it bound (`--port 0`).
pub struct Server {
    child: Child,
    pub port: u16,
    /// Its stdout, kept open (a closed pipe would fail its later prints).
    _stdout: std::process::ChildStdout,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Starts `binary serve --db DB --port 0 --token TOKEN`; its stderr goes to `stderr_file`.
pub fn serve(mut binary: Command, db: &Path, token: &str, stderr_file: &Path) -> Server {
    let mut child = binary
        .args([
            "serve",
            "--db",
            db.to_str().unwrap(),
            "--port",
            "0",
            "--token",
            token,
        ])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(std::fs::File::create(stderr_file).unwrap())
        .spawn()
        .expect("the binary starts");
    let mut reader = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    reader.read_line(&mut line).unwrap();
    // http://127.0.0.1:PORT/?token=TOKEN
    let port = line
        .trim()
        .strip_prefix("http://127.0.0.1:")
        .and_then(|r| r.strip_suffix(&format!("/?token={token}")))
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| {
            panic!(
                "serve printed {line:?}: {}",
                std::fs::read_to_string(stderr_file).unwrap_or_default()
            )
        });
    Server {
        child,
        port,
        _stdout: reader.into_inner(),
    }
}

/// One HTTP/1.0 request (no chunked body to undo): the status code and the body.
pub fn request(port: u16, method: &str, path: &str) -> (u16, String) {
    let mut s = TcpStream::connect(("127.0.0.1", port)).expect("the server answers");
    s.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
    write!(
        s,
        "{method} {path} HTTP/1.0\r\nHost: 127.0.0.1:{port}\r\nContent-Length: 0\r\n\r\n"
    )
    .unwrap();
    let mut raw = Vec::new();
    s.read_to_end(&mut raw).unwrap();
    let text = String::from_utf8_lossy(&raw).to_string();
    let code = text
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or_else(|| panic!("not an HTTP answer: {text:?}"));
    let body = text.split_once("\r\n\r\n").map_or("", |(_, b)| b);
    (code, body.to_string())
}

/// The `data-runs` of the page's `#run-count` element: the campaign's runs done.
pub fn run_count(page: &str) -> u64 {
    let at = page
        .find("id=\"run-count\"")
        .unwrap_or_else(|| panic!("no #run-count in the page:\n{page}"));
    let start = page[..at].rfind('<').unwrap();
    let tag = &page[start..start + page[start..].find('>').unwrap()];
    let (_, rest) = tag
        .split_once("data-runs=\"")
        .unwrap_or_else(|| panic!("#run-count without data-runs: {tag}"));
    rest[..rest.find('"').unwrap()].parse().unwrap()
}
