//! The failures every layer can meet (a budget, a bad option, a file that cannot be read or
//! written, an encoder, an interrupt, a bug), and the exit code each maps to. Each stage with
//! failures of its own has its own error type beside this one (`GeomError`, `MeshError`,
//! `SegmentError`, `SceneError`, ...); the `nimbus` crate's `Error` gathers them all.

use std::path::PathBuf;

/// A result whose error is [`Error`] unless said otherwise.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// A failure shared by every layer.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Estimated resource use over a budget.
    #[error("{what} needs about {estimate}, over the {budget} budget of {limit}")]
    Budget {
        /// What would use the resource.
        what: String,
        /// The estimate, human-readable.
        estimate: String,
        /// The budget, human-readable.
        limit: String,
        /// Which budget.
        budget: Budget,
    },
    /// A setting that the command line or the scene got wrong; the CLI names its flag.
    #[error("{option} {message}")]
    Option {
        /// Which setting.
        option: Setting,
        /// What is wrong with it.
        message: String,
    },
    /// Anything else the user got wrong.
    #[error("{0}")]
    Usage(String),
    /// A bug or an environment failure that is not the user's to fix.
    #[error("internal error: {0}")]
    Internal(String),
    /// An input file that cannot be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// An output file that cannot be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
        /// Whether the user can fix it (a missing directory, no permission, a full disk) rather
        /// than an internal failure.
        user_fixable: bool,
    },
    /// An encoder (PNG, GIF, video) failed.
    #[error("encoding {} failed: {message}", path.display())]
    Encode {
        /// The output.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// Stopped by a signal or a cancellation.
    #[error("interrupted")]
    Interrupted,
}

impl Error {
    /// The process exit code: 2 for what the user can fix, 1 for internal failures, 130 or 143
    /// after an interrupt.
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Budget { .. } | Error::Option { .. } | Error::Usage(_) | Error::Read { .. } => 2,
            Error::Internal(_) | Error::Encode { .. } => 1,
            Error::Write { user_fixable, .. } => {
                if *user_fixable {
                    2
                } else {
                    1
                }
            }
            Error::Interrupted => crate::interrupt::exit_code(),
        }
    }
}

/// A resource budget a run is held to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Budget {
    /// Histogram memory.
    Memory,
    /// Disk space of the outputs.
    Disk,
}

impl std::fmt::Display for Budget {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Budget::Memory => "memory",
            Budget::Disk => "disk",
        })
    }
}

/// A run option that can be given a bad value (see [`Error::Option`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setting {
    /// The frames to render.
    Frames,
    /// The output size.
    Size,
    /// The block of frames of a render farm.
    Shard,
    /// Skipping frames already rendered.
    Resume,
    /// The rows of a storyboard.
    Storyboard,
    /// The frame rate of an assembled GIF.
    Fps,
    /// Which scene's frames to assemble.
    Stem,
    /// The share of one frame's points a part draws.
    PointsShard,
}

impl Setting {
    /// The option's name, as it appears in messages.
    pub fn name(self) -> &'static str {
        match self {
            Setting::Frames => "frames",
            Setting::Size => "size",
            Setting::Shard => "shard",
            Setting::Resume => "resume",
            Setting::Storyboard => "storyboard",
            Setting::Fps => "fps",
            Setting::Stem => "stem",
            Setting::PointsShard => "points-shard",
        }
    }
}

impl std::fmt::Display for Setting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The longest plain number a message keeps as written: `f64`'s `Display` prints 1e308 as 309
/// digits and 1e-300 as 301, which bury the message.
const LONGEST_PLAIN_NUMBER: usize = 17;

/// `message` with every number longer than [`LONGEST_PLAIN_NUMBER`] characters written in
/// exponent form (`1e308`, `1.5e-300`); numbers inside words (`a123...`) are left alone.
pub fn compact_numbers(message: &str) -> String {
    let bytes = message.as_bytes();
    let mut out = String::with_capacity(message.len());
    let mut i = 0;
    while i < bytes.len() {
        // Inside a word or a quoted name (`curve '12345678901234567890'`) it is text, not a
        // number nimbus printed.
        let in_word =
            i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || b"_'\"`".contains(&bytes[i - 1]));
        if !bytes[i].is_ascii_digit() || in_word {
            let c = message[i..].chars().next().expect("in bounds");
            out.push(c);
            i += c.len_utf8();
            continue;
        }
        let start = i;
        while i < bytes.len() && (bytes[i].is_ascii_digit() || bytes[i] == b'.') {
            i += 1;
        }
        // A sentence's full stop is not part of the number.
        let end = if bytes[i - 1] == b'.' { i - 1 } else { i };
        let token = &message[start..end];
        match token.parse::<f64>() {
            Ok(x) if token.len() > LONGEST_PLAIN_NUMBER && x.is_finite() => {
                out.push_str(&format!("{x:e}"));
            }
            _ => out.push_str(token),
        }
        out.push_str(&message[end..i]);
    }
    out
}

#[cfg(test)]
mod compact_tests {
    use super::compact_numbers;

    #[test]
    fn long_numbers_are_written_in_exponent_form() {
        let huge = format!("got {}, and {}.", 1e308, 1.5e-300);
        assert_eq!(compact_numbers(&huge), "got 1e308, and 1.5e-300.");
        let plain = "frame 97 of 1200x330 at 0.05 s, 12345678901234567 points";
        assert_eq!(compact_numbers(plain), plain);
        assert_eq!(
            compact_numbers("curve c123456789012345678901"),
            "curve c123456789012345678901"
        );
        assert_eq!(compact_numbers("ü 1000000000000000000000"), "ü 1e21");
        let quoted = "curve '123456789012345678901' and `123456789012345678901`";
        assert_eq!(compact_numbers(quoted), quoted);
        assert_eq!(compact_numbers(&format!("got {}", -1e300)), "got -1e300");
    }
}
