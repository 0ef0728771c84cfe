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
