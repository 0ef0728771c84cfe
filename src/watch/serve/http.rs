//! The little HTTP/1.1 the preview needs: one GET per connection (`Connection: close`), the
//! request head parsed by `httparse`, responses written whole, and an event stream kept open.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

/// Largest request head accepted; browsers send well under 2 KiB to a local page.
const MAX_HEAD: usize = 16 * 1024;
/// A client whose request head has not all arrived this long after it connected is dropped.
pub(super) const HEAD_DEADLINE: Duration = Duration::from_secs(10);
/// The head's deadline while most connection slots are taken: slow clients then hold a slot
/// for at most this long, so they cannot keep the server full (and at 503) for long.
pub(super) const BUSY_HEAD_DEADLINE: Duration = Duration::from_secs(2);
/// A client that reads nothing for this long is dropped.
pub(super) const WRITE_TIMEOUT: Duration = Duration::from_secs(10);

/// A parsed request line.
#[derive(Debug, PartialEq)]
pub(super) struct Request {
    /// `GET` or `HEAD`.
    pub(super) head_only: bool,
    /// The path, without the query.
    pub(super) path: String,
    /// The query's `key=value` pairs, undecoded (no value the server takes needs decoding).
    pub(super) query: Vec<(String, String)>,
}

impl Request {
    /// The value of query parameter `key`.
    pub(super) fn param(&self, key: &str) -> Option<&str> {
        self.query
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

/// Why a request gets no normal answer.
#[derive(Debug, PartialEq)]
pub(super) enum Refused {
    /// The client went away or sent nothing in time: close without a word.
    Gone,
    /// A response with this status and message.
    Status(u16, String),
}

/// Reads and parses one request head, which must arrive whole within `deadline`: a timeout per
/// read alone lets a client trickle one byte just inside it and hold its connection for ever.
pub(super) fn read_request(stream: &mut TcpStream, deadline: Duration) -> Result<Request, Refused> {
    let end = Instant::now() + deadline;
    let mut buf = Vec::with_capacity(1024);
    let mut chunk = [0u8; 2048];
    loop {
        let left = end.saturating_duration_since(Instant::now());
        if left.is_zero() || stream.set_read_timeout(Some(left)).is_err() {
            return Err(Refused::Gone);
        }
        let n = match stream.read(&mut chunk) {
            Ok(0) | Err(_) => return Err(Refused::Gone),
            Ok(n) => n,
        };
        buf.extend_from_slice(&chunk[..n]);
        let mut headers = [httparse::EMPTY_HEADER; 64];
        let mut req = httparse::Request::new(&mut headers);
        match req.parse(&buf) {
            Ok(httparse::Status::Complete(_)) => return parse_line(req.method, req.path),
            Ok(httparse::Status::Partial) if buf.len() < MAX_HEAD => {}
            Ok(httparse::Status::Partial) => {
                return Err(Refused::Status(431, "request head too large".into()));
            }
            Err(e) => return Err(Refused::Status(400, format!("malformed request: {e}"))),
        }
    }
}

fn parse_line(method: Option<&str>, target: Option<&str>) -> Result<Request, Refused> {
    let head_only = match method {
        Some("GET") => false,
        Some("HEAD") => true,
        _ => return Err(Refused::Status(405, "only GET and HEAD are served".into())),
    };
    let target = target.unwrap_or_default();
    if !target.starts_with('/') {
        return Err(Refused::Status(
            400,
            "the request target must be a path".into(),
        ));
    }
    let (path, query) = target.split_once('?').unwrap_or((target, ""));
    let query = query
        .split('&')
        .filter(|p| !p.is_empty())
        .map(|p| {
            let (k, v) = p.split_once('=').unwrap_or((p, ""));
            (k.to_string(), v.to_string())
        })
        .collect();
    Ok(Request {
        head_only,
        path: path.to_string(),
        query,
    })
}

fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        400 => "Bad Request",
        404 => "Not Found",
        405 => "Method Not Allowed",
        409 => "Conflict",
        431 => "Request Header Fields Too Large",
        503 => "Service Unavailable",
        _ => "Internal Server Error",
    }
}

/// Writes a whole response and closes the exchange. Write errors mean the client left.
pub(super) fn respond(
    stream: &mut TcpStream,
    status: u16,
    content_type: &str,
    body: &[u8],
    head_only: bool,
) {
    let head = format!(
        "HTTP/1.1 {status} {}\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\n\
         Cache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n",
        reason(status),
        body.len()
    );
    let _ = stream.write_all(head.as_bytes());
    if !head_only {
        let _ = stream.write_all(body);
    }
    let _ = stream.flush();
}

/// A plain-text error response.
pub(super) fn respond_text(stream: &mut TcpStream, status: u16, message: &str) {
    let body = format!("{status} {}: {message}\n", reason(status));
    respond(
        stream,
        status,
        "text/plain; charset=utf-8",
        body.as_bytes(),
        false,
    );
}

/// The head of an event stream; events follow with [`write_event`].
pub(super) fn start_event_stream(stream: &mut TcpStream) -> std::io::Result<()> {
    stream.write_all(
        b"HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\n\
          Connection: close\r\n\r\nretry: 1000\n\n",
    )?;
    stream.flush()
}

/// One event: a `data:` line of JSON (the JSON never holds a raw newline).
pub(super) fn write_event(stream: &mut TcpStream, json: &str) -> std::io::Result<()> {
    stream.write_all(format!("data: {json}\n\n").as_bytes())?;
    stream.flush()
}

/// A comment line that keeps proxies quiet and finds closed tabs.
pub(super) fn write_keep_alive(stream: &mut TcpStream) -> std::io::Result<()> {
    stream.write_all(b": keep-alive\n\n")?;
    stream.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_request_line_splits_into_path_and_query() {
        let r = parse_line(Some("GET"), Some("/frame.png?t=1.5&v=3&flag")).unwrap();
        assert_eq!(r.path, "/frame.png");
        assert_eq!(r.param("t"), Some("1.5"));
        assert_eq!(r.param("v"), Some("3"));
        assert_eq!(r.param("flag"), Some(""));
        assert_eq!(r.param("frame"), None);
        assert!(!r.head_only);
        assert!(parse_line(Some("HEAD"), Some("/")).unwrap().head_only);
    }

    #[test]
    fn other_methods_and_targets_are_refused() {
        assert!(matches!(
            parse_line(Some("POST"), Some("/")),
            Err(Refused::Status(405, _))
        ));
        assert!(matches!(
            parse_line(Some("GET"), Some("http://example/")),
            Err(Refused::Status(400, _))
        ));
    }
}
