//! Warnings repeated over frames, printed once each with the time range they cover.
//!
//! The pipeline reports a warning per frame ("t = 0.500 s: curve 'c': ..."); a curve whose
//! problem lasts 13 frames would otherwise print 13 lines. The log keys a warning by its text
//! without the time and keeps the first and last time and the number of frames.

use std::sync::Mutex;

/// One warning over the frames it was reported for.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Repeated {
    /// The text without the time.
    pub(crate) message: String,
    /// The curve it is about, when it names one.
    pub(crate) curve: Option<String>,
    /// First and last time (seconds) it was reported at, when the text had a time.
    pub(crate) from_time: Option<f64>,
    pub(crate) to_time: Option<f64>,
    /// How many reports (frames) it covers.
    pub(crate) frames: usize,
}

impl Repeated {
    /// A stable name for the kind of warning (for JSON). Read from the text until the
    /// pipeline's warnings carry their kind.
    pub(crate) fn kind(&self) -> &'static str {
        let m = &self.message;
        if m.contains("carries u out of") {
            "u_clamped"
        } else if m.contains("P0 and P2 coincide") {
            "coincident_endpoints"
        } else if m.contains("collinear") {
            "collinear_outside_chord"
        } else {
            "other"
        }
    }

    /// One line for a terminal: `warning: TEXT (t = A .. B s, N frames)`.
    pub(crate) fn line(&self) -> String {
        let range = match (self.from_time, self.to_time) {
            (Some(a), Some(b)) if self.frames > 1 => {
                format!(" (t = {a:.3} .. {b:.3} s, {} frames)", self.frames)
            }
            (Some(a), _) => format!(" (t = {a:.3} s)"),
            _ => String::new(),
        };
        format!("warning: {}{range}", self.message)
    }
}

/// The warnings of a run, in the order they first appeared.
#[derive(Debug, Default)]
pub(crate) struct WarningLog {
    seen: Mutex<Vec<Repeated>>,
}

impl WarningLog {
    /// Records one report of a warning.
    pub(crate) fn add(&self, text: &str) {
        let (message, time) = split_time(text);
        let mut seen = self.seen.lock().unwrap_or_else(|p| p.into_inner());
        match seen.iter_mut().find(|w| w.message == message) {
            Some(w) => {
                w.frames += 1;
                if let Some(t) = time {
                    w.from_time = Some(w.from_time.map_or(t, |a| a.min(t)));
                    w.to_time = Some(w.to_time.map_or(t, |b| b.max(t)));
                }
            }
            None => seen.push(Repeated {
                curve: curve_name(&message),
                message,
                from_time: time,
                to_time: time,
                frames: 1,
            }),
        }
    }

    /// The warnings so far.
    pub(crate) fn all(&self) -> Vec<Repeated> {
        self.seen.lock().unwrap_or_else(|p| p.into_inner()).clone()
    }
}

/// Splits `t = 0.500 s: rest` or `curve 'c' at t = 0.500 s: rest` into the text without the
/// time and the time.
fn split_time(text: &str) -> (String, Option<f64>) {
    let Some(at) = text.find("t = ") else {
        return (text.to_string(), None);
    };
    let after = &text[at + 4..];
    let Some(end) = after.find(" s") else {
        return (text.to_string(), None);
    };
    let Ok(t) = after[..end].parse::<f64>() else {
        return (text.to_string(), None);
    };
    let before = text[..at].trim_end_matches(" at ").trim_end();
    let rest = after[end + 2..].trim_start_matches(':').trim_start();
    let message = if before.is_empty() {
        rest.to_string()
    } else {
        format!("{before}: {rest}")
    };
    (message, Some(t))
}

/// The name in `curve 'NAME'` at the start of a message.
fn curve_name(message: &str) -> Option<String> {
    let rest = message.strip_prefix("curve '")?;
    rest.find('\'').map(|end| rest[..end].to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_warning_over_frames_is_one_entry_with_its_range() {
        let log = WarningLog::default();
        for t in ["0.000", "0.500", "1.000"] {
            log.add(&format!(
                "t = {t} s: curve 'c': control points are collinear"
            ));
        }
        log.add("curve 'd' at t = 0.250 s: the smooth spline carries u out of (0, 1)");
        let all = log.all();
        assert_eq!(all.len(), 2);
        assert_eq!(all[0].message, "curve 'c': control points are collinear");
        assert_eq!(all[0].curve.as_deref(), Some("c"));
        assert_eq!((all[0].from_time, all[0].to_time), (Some(0.0), Some(1.0)));
        assert_eq!(all[0].frames, 3);
        assert_eq!(
            all[0].line(),
            "warning: curve 'c': control points are collinear (t = 0.000 .. 1.000 s, 3 frames)"
        );
        assert_eq!(
            all[1].message,
            "curve 'd': the smooth spline carries u out of (0, 1)"
        );
        assert_eq!(all[1].line().matches("t = 0.250 s").count(), 1);
    }
}
