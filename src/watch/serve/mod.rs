//! `nimbus watch --serve`: a live preview page on this machine.
//!
//! A hand-rolled HTTP/1.1 server on `std::net` (the request head parsed by `httparse`): one
//! thread per connection, at most [`MAX_CONNECTIONS`] of them (more get 503), a deadline for the
//! whole request head (10 s, 2 s once the server is three-quarters full) and a write timeout, so
//! a silent, trickling or non-reading client only ever holds its own thread and not for long,
//! and one request per connection. No path from a request reaches the file system: the server answers
//! from what the watch handed it (the preview's bytes, the newest good scene) and from a table
//! of the job images nimbus wrote, looked up by name.

mod frames;
mod http;
mod live;
mod routes;

use std::io::Write;
use std::net::{IpAddr, Ipv4Addr, Ipv6Addr, SocketAddr, TcpListener, TcpStream, ToSocketAddrs};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

pub use live::Live;

use self::frames::FrameCache;
use self::http::respond_text;
use super::{Stage, WatchOptions, WatchReporter, run_watch};
use crate::render::FrameSettings;
use crate::scene::Scene;
use crate::{Error, Result};

/// Open connections beyond this get 503 Service Unavailable.
pub const MAX_CONNECTIONS: usize = 64;
/// Where `--serve` listens without an address: loopback, a free port.
pub const DEFAULT_ADDR: &str = "127.0.0.1:0";

/// What every connection thread shares.
#[derive(Default)]
struct Shared {
    live: Live,
    frames: Mutex<FrameCache>,
    /// `/scene.json` of one version.
    summary: Mutex<Option<(u64, routes::SummaryJson)>>,
}

/// A listening preview server.
pub struct Server {
    listener: TcpListener,
    addr: SocketAddr,
    shared: Arc<Shared>,
}

/// Parses `--serve`'s ADDR: `HOST:PORT`, `[IPv6]:PORT`, or a bare port on loopback.
///
/// # Errors
/// [`crate::Failure::Usage`] naming the address.
pub fn parse_addr(text: &str) -> Result<SocketAddr> {
    if let Ok(port) = text.parse::<u16>() {
        return Ok(SocketAddr::from((Ipv4Addr::LOCALHOST, port)));
    }
    let bad = |why: String| Error::Base(crate::Failure::Usage(format!("--serve {text}: {why}")));
    text.to_socket_addrs()
        .map_err(|e| bad(format!("not an address to listen on (HOST:PORT): {e}")))?
        .next()
        .ok_or_else(|| bad("the host name has no address".into()))
}

impl Server {
    /// Listens on `addr`.
    ///
    /// # Errors
    /// [`crate::Failure::Usage`] when the address cannot be bound (in use, not this machine's).
    pub fn bind(addr: SocketAddr) -> Result<Server> {
        let listener = TcpListener::bind(addr).map_err(|e| {
            Error::Base(crate::Failure::Usage(format!(
                "cannot listen on {addr}: {e}"
            )))
        })?;
        let addr = listener.local_addr().map_err(|e| {
            Error::Base(crate::Failure::Usage(format!(
                "cannot listen on {addr}: {e}"
            )))
        })?;
        Ok(Server {
            listener,
            addr,
            shared: Arc::default(),
        })
    }

    /// The address it listens on (the real port when 0 was asked for).
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }

    /// The page's address.
    pub fn url(&self) -> String {
        format!("http://{}/", self.addr)
    }

    /// A warning when the page is visible to other machines, `None` on loopback.
    pub fn exposure_warning(&self) -> Option<String> {
        exposure_warning(self.addr)
    }

    /// The state the page shows (for tests and benchmarks that drive the watch themselves).
    pub fn live(&self) -> &Live {
        &self.shared.live
    }

    /// Ends the event streams and the accept loop.
    fn stop(&self) {
        self.shared.live.shut_down();
        // Wake the blocking accept with a connection of our own.
        let ip = match self.addr.ip() {
            IpAddr::V4(ip) if ip.is_unspecified() => IpAddr::V4(Ipv4Addr::LOCALHOST),
            IpAddr::V6(ip) if ip.is_unspecified() => IpAddr::V6(Ipv6Addr::LOCALHOST),
            ip => ip,
        };
        let wake = SocketAddr::new(ip, self.addr.port());
        let _ = TcpStream::connect_timeout(&wake, Duration::from_secs(1));
    }
}

/// A warning when `addr` is not a loopback address.
fn exposure_warning(addr: SocketAddr) -> Option<String> {
    (!addr.ip().is_loopback()).then(|| {
        format!("the preview at http://{addr}/ is visible to the network, not only to this machine")
    })
}

/// Accepts connections until the server stops; each gets its own thread.
fn accept_loop(listener: &TcpListener, shared: &Arc<Shared>) {
    for stream in listener.incoming() {
        if shared.live.is_shut_down() {
            break;
        }
        let Ok(stream) = stream else {
            // Out of file descriptors, most likely: give the open ones time to finish.
            std::thread::sleep(Duration::from_millis(20));
            continue;
        };
        let guard = ConnectionGuard::new(shared.clone());
        let open = guard.open;
        if open > 2 * MAX_CONNECTIONS {
            continue; // a flood: close without a word
        }
        let spawned = std::thread::Builder::new()
            .name("nimbus-serve".into())
            .spawn(move || {
                if open > MAX_CONNECTIONS {
                    refuse_busy(stream);
                } else {
                    routes::handle(&guard.shared, stream, head_deadline(open));
                }
                drop(guard);
            });
        if spawned.is_err() {
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

/// How long connection number `open` may take to send its request head: the whole of
/// [`http::HEAD_DEADLINE`] while most slots are free, [`http::BUSY_HEAD_DEADLINE`] once three
/// quarters are taken, so clients that trickle their heads cannot hold the server full.
fn head_deadline(open: usize) -> Duration {
    if open > MAX_CONNECTIONS * 3 / 4 {
        http::BUSY_HEAD_DEADLINE
    } else {
        http::HEAD_DEADLINE
    }
}

/// Counts a connection while it is open.
struct ConnectionGuard {
    shared: Arc<Shared>,
    open: usize,
}

impl ConnectionGuard {
    fn new(shared: Arc<Shared>) -> ConnectionGuard {
        let open = shared.live.connections.fetch_add(1, Ordering::SeqCst) + 1;
        ConnectionGuard { shared, open }
    }
}

impl Drop for ConnectionGuard {
    fn drop(&mut self) {
        self.shared.live.connections.fetch_sub(1, Ordering::SeqCst);
    }
}

/// 503 for a connection over the limit, after reading what it sent so the close is clean.
fn refuse_busy(mut stream: TcpStream) {
    let _ = stream.set_write_timeout(Some(Duration::from_secs(1)));
    if let Ok(req) = http::read_request(&mut stream, Duration::from_secs(1)) {
        respond_text(
            &mut stream,
            503,
            &format!("more than {MAX_CONNECTIONS} connections are open"),
            req.head_only,
        );
    }
}

/// Passes the watch's reports on to the terminal and to the page.
struct Tee<'a> {
    inner: &'a dyn WatchReporter,
    live: &'a Live,
}

impl WatchReporter for Tee<'_> {
    fn status(&self, line: &str) {
        self.inner.status(line);
    }
    fn error(&self, err: &Error) {
        self.inner.error(err);
        if !matches!(err, Error::Base(crate::Failure::Interrupted)) {
            self.live.error(err);
        }
    }
    fn warn(&self, message: &str) {
        self.inner.warn(message);
    }
    fn scene(&self, version: u64, scene: &Arc<Scene>, preview: &FrameSettings) {
        self.inner.scene(version, scene, preview);
        self.live.scene(version, scene.clone(), preview.clone());
    }
    fn preview(&self, stage: Stage, frame: usize, time: f64, version: u64, path: &Path) {
        self.inner.preview(stage, frame, time, version, path);
        // The bytes nimbus just wrote: the watch writes nothing else until this returns.
        if let Ok(png) = std::fs::read(path) {
            self.live.preview(stage, frame, time, version, png);
        }
    }
    fn jobs(&self, version: u64, images: &[PathBuf]) {
        self.inner.jobs(version, images);
        self.live.jobs(version, images);
    }
}

/// [`run_watch`] with the preview server answering until `stop` is set.
///
/// # Errors
/// As [`run_watch`].
pub fn run_watch_serving(
    opts: &WatchOptions,
    reporter: &dyn WatchReporter,
    stop: &AtomicBool,
    server: &Server,
) -> Result<()> {
    let tee = Tee {
        inner: reporter,
        live: &server.shared.live,
    };
    let listener = server.listener.try_clone().map_err(|e| {
        Error::Base(crate::Failure::Internal(format!(
            "cannot serve on {}: {e}",
            server.addr
        )))
    })?;
    let shared = server.shared.clone();
    // Not joined: a connection thread may still be writing to a slow client when the watch
    // stops, and nothing it does touches the disk.
    std::thread::Builder::new()
        .name("nimbus-accept".into())
        .spawn(move || accept_loop(&listener, &shared))
        .map_err(|e| {
            Error::Base(crate::Failure::Internal(format!(
                "cannot start the preview server: {e}"
            )))
        })?;
    let result = run_watch(opts, &tee, stop);
    server.stop();
    result
}

/// Opens `url` in the default browser, quietly doing nothing when there is none.
pub fn open_in_browser(url: &str) {
    let _ = open::that_detached(url);
    let _ = std::io::stdout().flush();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn addresses_default_to_loopback_and_others_are_warned_about() {
        let port_only = parse_addr("8080").unwrap();
        assert_eq!(port_only, SocketAddr::from((Ipv4Addr::LOCALHOST, 8080)));
        assert!(exposure_warning(port_only).is_none());
        assert!(exposure_warning(parse_addr(DEFAULT_ADDR).unwrap()).is_none());
        assert!(exposure_warning(parse_addr("[::1]:0").unwrap()).is_none());
        let all = exposure_warning(parse_addr("0.0.0.0:9000").unwrap()).unwrap();
        assert!(all.contains("visible to the network"), "{all}");
        assert!(exposure_warning(parse_addr("192.168.1.20:80").unwrap()).is_some());
        assert!(matches!(
            parse_addr("no port"),
            Err(Error::Base(crate::Failure::Usage(_)))
        ));
    }
}
