//! Videos through `ffmpeg` (the standard engine, found on PATH): the PNG frames of a render are
//! piped in order into one ffmpeg process, which writes H.264 MP4 or VP9 WebM in yuv420p (what
//! players and browsers decode), padded to even sides as yuv420p requires. The file is written
//! to a temporary name and renamed when ffmpeg succeeds, like every other output.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use nimbus_base::files::AtomicFile;
use nimbus_base::{Error, Result};

/// A video container nimbus writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VideoFormat {
    /// H.264 in MP4.
    Mp4,
    /// VP9 in WebM.
    Webm,
}

impl VideoFormat {
    /// The format of `path`, by extension.
    ///
    /// # Errors
    /// [`Error::Usage`] for any other extension.
    pub fn from_path(path: &Path) -> Result<VideoFormat> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("mp4") => Ok(VideoFormat::Mp4),
            Some("webm") => Ok(VideoFormat::Webm),
            _ => Err(Error::Usage(format!(
                "--video {}: the file name must end in .mp4 or .webm",
                path.display()
            ))),
        }
    }

    /// ffmpeg's muxer and encoder arguments.
    fn codec_args(self) -> &'static [&'static str] {
        match self {
            VideoFormat::Mp4 => &[
                "-c:v",
                "libx264",
                "-crf",
                "18",
                "-movflags",
                "+faststart",
                "-f",
                "mp4",
            ],
            VideoFormat::Webm => &[
                "-c:v",
                "libvpx-vp9",
                "-crf",
                "32",
                "-b:v",
                "0",
                "-row-mt",
                "1",
                "-f",
                "webm",
            ],
        }
    }
}

/// The program `render --video` runs.
const FFMPEG: &str = "ffmpeg";

/// Checks that ffmpeg can be started, before any frame is rendered.
///
/// # Errors
/// [`Error::Usage`] naming the missing program.
pub fn check_ffmpeg() -> Result<()> {
    match Command::new(FFMPEG)
        .arg("-version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
    {
        Ok(_) => Ok(()),
        Err(e) => Err(missing(&e)),
    }
}

fn missing(e: &std::io::Error) -> Error {
    Error::Usage(format!(
        "--video needs the program `{FFMPEG}` on PATH ({e}); install it (Debian: apt-get install ffmpeg) or render PNG frames and a GIF instead"
    ))
}

/// Encodes the PNG `frames` (in order) at `fps` into `out`.
///
/// # Errors
/// [`Error::Usage`] when ffmpeg is missing; [`Error::Read`] for a frame that cannot be read;
/// [`Error::Encode`] with ffmpeg's own message when it fails; [`Error::Write`] when the
/// output cannot be written. Nothing is left at `out` on failure.
pub fn encode_video(frames: &[PathBuf], fps: f64, out: &Path) -> Result<()> {
    let format = VideoFormat::from_path(out)?;
    let file = AtomicFile::create(out)?;
    let mut child = Command::new(FFMPEG)
        .args(["-hide_banner", "-loglevel", "error", "-nostdin", "-y"])
        .args(["-f", "image2pipe", "-c:v", "png", "-framerate"])
        .arg(format!("{fps}"))
        .args(["-i", "-", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
        .args(["-pix_fmt", "yuv420p"])
        .args(format.codec_args())
        .arg(file.temp_path())
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| missing(&e))?;
    let fed = feed(child.stdin.take(), frames);
    let output = child.wait_with_output().map_err(|e| Error::Encode {
        path: out.to_path_buf(),
        message: format!("waiting for ffmpeg: {e}"),
    })?;
    if !output.status.success() {
        let said = String::from_utf8_lossy(&output.stderr);
        return Err(Error::Encode {
            path: out.to_path_buf(),
            message: format!("ffmpeg failed ({}): {}", output.status, said.trim()),
        });
    }
    // ffmpeg succeeded, so a failed write on our side can only be a frame we could not read.
    fed?;
    file.commit()
}

/// Writes the frames' bytes into ffmpeg's stdin, then closes it.
fn feed(stdin: Option<std::process::ChildStdin>, frames: &[PathBuf]) -> Result<()> {
    let Some(mut stdin) = stdin else {
        return Ok(());
    };
    for f in frames {
        let bytes = std::fs::read(f).map_err(|source| Error::Read {
            path: f.clone(),
            source,
        })?;
        if stdin.write_all(&bytes).is_err() {
            // ffmpeg stopped reading: its exit status and message tell why.
            break;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_extension_picks_the_container() {
        assert_eq!(
            VideoFormat::from_path(Path::new("a.MP4")).unwrap(),
            VideoFormat::Mp4
        );
        assert_eq!(
            VideoFormat::from_path(Path::new("a.webm")).unwrap(),
            VideoFormat::Webm
        );
        assert!(VideoFormat::from_path(Path::new("a.avi")).is_err());
    }
}
