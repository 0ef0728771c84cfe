//! Warnings about frames that still render, typed, and merged over the frames they cover: a
//! long render reports each (kind, curve) once, with its time range, not once per frame.

use std::collections::BTreeMap;
use std::fmt;

use crate::geom::LeastSquaresFit;
use crate::geom::space::SpaceFit;

/// What is wrong with a curve at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WarningKind {
    /// The smooth spline carries u out of (0, 1); it was clamped to `u`.
    UClamped {
        /// The clamped value.
        u: f64,
    },
    /// The curve's maps are a least-squares fit whose attractor is not the curve.
    LeastSquares(LeastSquaresFit),
    /// A space cubic's four control points are coplanar but it is not a raised quadratic: a
    /// least-squares fit.
    CoplanarCubic,
    /// A space cubic's control frame is nearly flat.
    NearlyFlat {
        /// The frame's condition number.
        condition: f64,
    },
}

impl WarningKind {
    /// The kind's name in JSON.
    pub fn name(&self) -> &'static str {
        match self {
            WarningKind::UClamped { .. } => "u_clamped",
            WarningKind::LeastSquares(LeastSquaresFit::CoincidentEnds) => "coincident_ends",
            WarningKind::LeastSquares(LeastSquaresFit::CollinearOutside { .. }) => {
                "collinear_outside_chord"
            }
            WarningKind::CoplanarCubic => "coplanar_cubic",
            WarningKind::NearlyFlat { .. } => "nearly_flat",
        }
    }

    /// Kinds that merge: the same tag.
    fn tag(&self) -> u8 {
        match self {
            WarningKind::UClamped { .. } => 0,
            WarningKind::LeastSquares(LeastSquaresFit::CoincidentEnds) => 1,
            WarningKind::LeastSquares(LeastSquaresFit::CollinearOutside { .. }) => 2,
            WarningKind::CoplanarCubic => 3,
            WarningKind::NearlyFlat { .. } => 4,
        }
    }
}

/// A warning about one curve at one frame time.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// The curve's name.
    pub(crate) curve: String,
    /// The frame's time in seconds.
    pub(crate) time: f64,
    /// What is wrong.
    pub(crate) kind: WarningKind,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "curve '{}' at t = {:.3} s: ", self.curve, self.time)?;
        match self.kind {
            WarningKind::UClamped { u } => write!(
                f,
                "the smooth spline carries u out of (0, 1); clamped to {u:.3}"
            ),
            WarningKind::LeastSquares(fit) => write!(f, "{fit}"),
            WarningKind::CoplanarCubic => write!(f, "{}", SpaceFit::CoplanarCubic),
            WarningKind::NearlyFlat { condition } => {
                write!(f, "{}", SpaceFit::NearlyFlat { condition })
            }
        }
    }
}

/// A merged warning as data (`check --json`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WarningEntry {
    /// `u_clamped`, `coincident_ends` or `collinear_outside_chord`.
    pub kind: &'static str,
    /// The curve's name.
    pub curve: String,
    /// The first frame time it applies to, in seconds.
    pub from_time: f64,
    /// The last.
    pub to_time: f64,
    /// How many frames.
    pub frames: usize,
    /// The line `check` prints (after `warning: `).
    pub message: String,
}

/// Warnings merged by (kind, curve): the first and last time, the number of frames and, for
/// clamped u, the range of the clamped values.
#[derive(Debug, Clone, Default)]
pub struct WarningLog {
    merged: BTreeMap<(u8, String), Merged>,
}

#[derive(Debug, Clone)]
struct Merged {
    first: Warning,
    last_time: f64,
    frames: usize,
    u_range: (f64, f64),
}

impl WarningLog {
    /// Records `w`; returns true when it is the first of its (kind, curve).
    pub fn add(&mut self, w: &Warning) -> bool {
        let u = match w.kind {
            WarningKind::UClamped { u } => u,
            _ => f64::NAN,
        };
        let key = (w.kind.tag(), w.curve.clone());
        match self.merged.get_mut(&key) {
            Some(m) => {
                m.first.time = m.first.time.min(w.time);
                m.last_time = m.last_time.max(w.time);
                m.frames += 1;
                m.u_range = (m.u_range.0.min(u), m.u_range.1.max(u));
                false
            }
            None => {
                self.merged.insert(
                    key,
                    Merged {
                        first: w.clone(),
                        last_time: w.time,
                        frames: 1,
                        u_range: (u, u),
                    },
                );
                true
            }
        }
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.merged.is_empty()
    }

    /// One entry per (kind, curve), in the order of [`WarningLog::lines`].
    pub fn entries(&self) -> Vec<WarningEntry> {
        self.merged
            .values()
            .map(|m| WarningEntry {
                kind: m.first.kind.name(),
                curve: m.first.curve.clone(),
                from_time: m.first.time,
                to_time: m.last_time,
                frames: m.frames,
                message: m.line(),
            })
            .collect()
    }

    /// One line per (kind, curve), in order of kind then curve name.
    pub fn lines(&self) -> Vec<String> {
        self.merged.values().map(Merged::line).collect()
    }
}

impl Merged {
    fn line(&self) -> String {
        let w = &self.first;
        if self.frames == 1 {
            return w.to_string();
        }
        let what = match w.kind {
            WarningKind::UClamped { .. } => {
                let (lo, hi) = self.u_range;
                format!(
                    "the smooth spline carries u out of (0, 1); clamped to {}",
                    if lo == hi {
                        format!("{lo:.3}")
                    } else {
                        format!("{lo:.3}..{hi:.3}")
                    }
                )
            }
            WarningKind::LeastSquares(fit) => fit.to_string(),
            WarningKind::CoplanarCubic => SpaceFit::CoplanarCubic.to_string(),
            WarningKind::NearlyFlat { condition } => SpaceFit::NearlyFlat { condition }.to_string(),
        };
        format!(
            "curve '{}' from t = {:.3} s to {:.3} s ({} frames): {what}",
            w.curve, w.time, self.last_time, self.frames
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn clamp(curve: &str, time: f64, u: f64) -> Warning {
        Warning {
            curve: curve.into(),
            time,
            kind: WarningKind::UClamped { u },
        }
    }

    #[test]
    fn one_line_per_kind_and_curve_with_its_time_range() {
        let mut log = WarningLog::default();
        assert!(log.add(&clamp("a", 0.5, 0.999)));
        assert!(!log.add(&clamp("a", 1.0, 0.999)));
        assert!(!log.add(&clamp("a", 0.25, 0.999)));
        assert!(log.add(&clamp("b", 2.0, 0.001)));
        let fit = Warning {
            curve: "a".into(),
            time: 1.0,
            kind: WarningKind::LeastSquares(LeastSquaresFit::CoincidentEnds),
        };
        assert!(log.add(&fit));
        assert_eq!(
            log.lines(),
            vec![
                "curve 'a' from t = 0.250 s to 1.000 s (3 frames): the smooth spline carries u \
                 out of (0, 1); clamped to 0.999"
                    .to_string(),
                "curve 'b' at t = 2.000 s: the smooth spline carries u out of (0, 1); clamped \
                 to 0.001"
                    .to_string(),
                format!(
                    "curve 'a' at t = 1.000 s: {}",
                    LeastSquaresFit::CoincidentEnds
                ),
            ]
        );
    }
}
