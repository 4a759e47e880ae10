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
    // http://127.0.0.1:PORT/?token=TOKEN (percent-encoded)
    let port = line
        .trim()
        .strip_prefix("http://127.0.0.1:")
        .and_then(|r| r.strip_suffix(&format!("/?token={}", query_value(token))))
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

/// A token as a URL's query carries it.
pub fn query_value(token: &str) -> String {
    form_urlencoded::byte_serialize(token.as_bytes()).collect()
}

/// One HTTP/1.0 request (no chunked body to undo): the status code and the body.
pub fn request(port: u16, method: &str, path: &str) -> (u16, String) {
    let a = request_with(port, method, path, &[]);
    (a.code, a.body)
}

/// An answer: its status, its headers (names in lower case) and its body.
pub struct Answer {
    pub code: u16,
    pub headers: Vec<(String, String)>,
    pub body: String,
}

impl Answer {
    /// The first header `name` (lower case).
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }
}

/// One HTTP/1.0 request with extra `headers` (a `Host` of 127.0.0.1:PORT unless given).
pub fn request_with(port: u16, method: &str, path: &str, headers: &[(&str, &str)]) -> Answer {
    let mut s = TcpStream::connect(("127.0.0.1", port)).expect("the server answers");
    s.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
    let mut head = format!("{method} {path} HTTP/1.0\r\n");
    if !headers.iter().any(|(n, _)| n.eq_ignore_ascii_case("host")) {
        head.push_str(&format!("Host: 127.0.0.1:{port}\r\n"));
    }
    for (n, v) in headers {
        head.push_str(&format!("{n}: {v}\r\n"));
    }
    head.push_str("Content-Length: 0\r\n\r\n");
    s.write_all(head.as_bytes()).unwrap();
    let mut raw = Vec::new();
    s.read_to_end(&mut raw).unwrap();
    let text = String::from_utf8_lossy(&raw).to_string();
    let code = text
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .unwrap_or_else(|| panic!("not an HTTP answer: {text:?}"));
    let (head, body) = text.split_once("\r\n\r\n").unwrap_or((&text, ""));
    let headers = head
        .lines()
        .skip(1)
        .filter_map(|l| l.split_once(':'))
        .map(|(n, v)| (n.trim().to_ascii_lowercase(), v.trim().to_string()))
        .collect();
    Answer {
        code,
        headers,
        body: body.to_string(),
    }
}

/// The cookie that a first visit with `?token=` sets (`name=value`), from its answer.
pub fn token_cookie(port: u16, token: &str) -> String {
    let a = request_with(port, "GET", &format!("/?token={}", query_value(token)), &[]);
    assert_eq!(a.code, 303, "the first visit is redirected: {}", a.body);
    let set = a.header("set-cookie").expect("a cookie is set");
    set.split(';').next().unwrap().to_string()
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
