//! The endpoints: one request read and answered per connection, from the state the watch handed
//! over; only the job images come from files, by a name nimbus recorded when it wrote them.

use std::net::TcpStream;
use std::sync::Arc;
use std::time::Duration;

use super::http::{self, Refused, Request, respond, respond_text};
use super::live::{self, Live};
use super::{Shared, frames};
use crate::Error;

/// An idle event stream sends a comment this often (and so finds tabs that were closed).
const KEEP_ALIVE: Duration = Duration::from_secs(15);
/// The page, with its script and style; the current state is put in for `__NIMBUS_STATE__`.
const PAGE: &str = include_str!("page.html");

/// `check --json`'s text for a scene, or why it could not be made.
pub(super) type SummaryJson = std::result::Result<Arc<String>, String>;

/// Serves one request.
pub(super) fn handle(shared: &Shared, mut stream: TcpStream, head_deadline: Duration) {
    let _ = stream.set_write_timeout(Some(http::WRITE_TIMEOUT));
    let _ = stream.set_nodelay(true);
    let req = match http::read_request(&mut stream, head_deadline) {
        Ok(req) => req,
        Err(Refused::Gone) => return,
        Err(Refused::Status(status, message)) => {
            // The method is unknown when the head does not parse: a body, as for GET.
            return respond_text(&mut stream, status, &message, false);
        }
    };
    let s = &mut stream;
    match req.path.as_str() {
        "/" | "/index.html" => respond(
            s,
            200,
            "text/html; charset=utf-8",
            page(shared).as_bytes(),
            req.head_only,
        ),
        "/events" => event_stream(&shared.live, s, req.head_only),
        "/preview.png" => match shared.live.preview_png() {
            Some(png) => respond(s, 200, "image/png", &png, req.head_only),
            None => respond_text(s, 404, "no preview has been written yet", req.head_only),
        },
        "/frame.png" => frame(shared, s, &req),
        "/scene.json" => scene_json(shared, s, req.head_only),
        path => match path
            .strip_prefix("/jobs/")
            .and_then(|name| shared.live.job_file(name))
        {
            Some(file) => match std::fs::read(&file) {
                Ok(png) => respond(s, 200, "image/png", &png, req.head_only),
                Err(_) => respond_text(s, 404, "that job image is gone", req.head_only),
            },
            None => respond_text(s, 404, "no such page", req.head_only),
        },
    }
}

/// The page with the current state and scene summary in it, so the first paint needs no round
/// trip.
fn page(shared: &Shared) -> String {
    let (events, _) = shared.live.snapshot();
    let scene = match summary(shared) {
        Some(Ok(json)) => json.to_string(),
        _ => "null".into(),
    };
    // `</` cannot end the script element early when written `<\/`.
    let script = |json: String| json.replace("</", "<\\/");
    PAGE.replace(
        "\"__NIMBUS_STATE__\"",
        &script(format!("[{}]", events.join(","))),
    )
    .replace("\"__NIMBUS_SCENE__\"", &script(scene))
}

/// `/events`: the state first, then every event as it happens.
fn event_stream(live: &Live, stream: &mut TcpStream, head_only: bool) {
    if http::start_event_stream(stream).is_err() || head_only {
        return;
    }
    let (events, mut seen) = live.snapshot();
    for e in &events {
        if http::write_event(stream, e).is_err() {
            return;
        }
    }
    loop {
        let sent = match live.next(&mut seen, KEEP_ALIVE) {
            live::Next::Events(events) => {
                events.iter().try_for_each(|e| http::write_event(stream, e))
            }
            live::Next::Idle => http::write_keep_alive(stream),
            live::Next::Shutdown => return,
        };
        if sent.is_err() {
            return; // the tab was closed or stopped reading
        }
    }
}

/// `/frame.png?t=SECONDS` or `?frame=N`.
fn frame(shared: &Shared, stream: &mut TcpStream, req: &Request) {
    // A save during the render cancels it; the frame is then rendered from the newer scene.
    for _ in 0..3 {
        let Some(current) = shared.live.current_scene() else {
            return respond_text(stream, 404, "the scene has not rendered yet", req.head_only);
        };
        let index = match frames::frame_index(&current.scene, req.param("t"), req.param("frame")) {
            Ok(i) => i,
            Err(message) => return respond_text(stream, 400, &message, req.head_only),
        };
        match frames::frame_png(&shared.live, &shared.frames, &current, index) {
            Ok(png) => return respond(stream, 200, "image/png", &png, req.head_only),
            Err(Error::Base(crate::Failure::Interrupted)) if !shared.live.is_shut_down() => {
                continue;
            }
            // A bug (a render that panicked) is the server's fault; anything else the scene's.
            Err(e @ Error::Base(crate::Failure::Internal(_))) => {
                return respond_text(stream, 500, &e.to_string(), req.head_only);
            }
            Err(e) => return respond_text(stream, 409, &e.to_string(), req.head_only),
        }
    }
    respond_text(
        stream,
        503,
        "the scene keeps changing; ask again",
        req.head_only,
    )
}

/// `/scene.json`: what `nimbus check --json` prints for the newest good scene.
fn scene_json(shared: &Shared, stream: &mut TcpStream, head_only: bool) {
    match summary(shared) {
        Some(Ok(json)) => respond(stream, 200, "application/json", json.as_bytes(), head_only),
        Some(Err(message)) => respond_text(stream, 409, &message, head_only),
        None => respond_text(stream, 404, "the scene has not parsed yet", head_only),
    }
}

/// The newest good scene's summary, made once per version.
fn summary(shared: &Shared) -> Option<SummaryJson> {
    let current = shared.live.current_scene()?;
    let mut cached = shared
        .summary
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if cached.as_ref().is_none_or(|c| c.0 != current.version) {
        let summary = crate::pipeline::summarize(&current.scene)
            .map_err(|e| e.to_string())
            .and_then(|s| {
                serde_json::to_string_pretty(&s.to_check_json()).map_err(|e| e.to_string())
            });
        *cached = Some((current.version, summary.map(Arc::new)));
    }
    cached.as_ref().map(|c| c.1.clone())
}
