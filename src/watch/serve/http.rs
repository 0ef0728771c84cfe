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
    // Browsers percent-encode what is not plain ASCII in a path (a job's mesh named `my tooth`
    // is asked for as `my%20tooth`): the routes see the name as nimbus wrote it.
    let path = percent_decode(path).ok_or_else(|| {
        Refused::Status(400, "the path is not valid percent-encoded UTF-8".into())
    })?;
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
        path,
        query,
    })
}

/// `text` with every `%XX` replaced by its byte; `None` for a bad escape or bytes that are not
/// UTF-8.
fn percent_decode(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// `name` as one path segment of a URL: every byte but the unreserved ones percent-encoded.
pub(super) fn percent_encode(name: &str) -> String {
    name.bytes()
        .map(|b| match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'.' | b'_' | b'~' => {
                (b as char).to_string()
            }
            _ => format!("%{b:02X}"),
        })
        .collect()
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

/// A plain-text error response (its head alone for a HEAD request).
pub(super) fn respond_text(stream: &mut TcpStream, status: u16, message: &str, head_only: bool) {
    let body = format!("{status} {}: {message}\n", reason(status));
    respond(
        stream,
        status,
        "text/plain; charset=utf-8",
        body.as_bytes(),
        head_only,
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
    fn paths_are_percent_decoded_and_names_encoded_both_ways() {
        let name = "my tooth ü#1?.png";
        let encoded = percent_encode(name);
        assert_eq!(encoded, "my%20tooth%20%C3%BC%231%3F.png");
        let r = parse_line(Some("GET"), Some(&format!("/jobs/{encoded}?v=2"))).unwrap();
        assert_eq!(r.path, format!("/jobs/{name}"));
        assert_eq!(r.param("v"), Some("2"));
        for bad in ["/a%2", "/a%zz", "/%ff"] {
            assert!(
                matches!(
                    parse_line(Some("GET"), Some(bad)),
                    Err(Refused::Status(400, _))
                ),
                "{bad}"
            );
        }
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
