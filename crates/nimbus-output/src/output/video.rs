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
    let mut video = VideoStream::start(fps, out)?;
    for f in frames {
        let bytes = std::fs::read(f).map_err(|source| Error::Read {
            path: f.clone(),
            source,
        })?;
        video.add_png(&bytes)?;
    }
    video.finish()
}

/// A video being encoded: one ffmpeg process that takes PNG frames on its stdin as they come
/// (so `render --video --no-png` needs no PNG files at all) and writes a temporary file beside
/// `out`, renamed over it by [`VideoStream::finish`]. Dropped unfinished (a failed or
/// interrupted render), it kills ffmpeg and removes the temporary file.
pub struct VideoStream {
    child: std::process::Child,
    stdin: Option<std::process::ChildStdin>,
    /// ffmpeg's messages, read on their own thread: a chatty ffmpeg blocked on a full stderr
    /// pipe would stop reading its stdin, and the render would wait on it forever.
    stderr: Option<std::thread::JoinHandle<Vec<u8>>>,
    frames: usize,
    /// Declared after the child: the process is reaped (in `drop`) before the file goes.
    file: Option<AtomicFile>,
}

impl VideoStream {
    /// Starts ffmpeg encoding PNG frames at `fps` into `out` (its format by extension).
    ///
    /// # Errors
    /// [`Error::Usage`] for an extension other than .mp4 or .webm, or when ffmpeg is missing;
    /// [`Error::Write`] when the temporary file cannot be created beside `out`.
    pub fn start(fps: f64, out: &Path) -> Result<VideoStream> {
        let format = VideoFormat::from_path(out)?;
        let file = AtomicFile::create(out)?;
        let mut command = Command::new(FFMPEG);
        command
            .args(["-hide_banner", "-loglevel", "error", "-nostdin", "-y"])
            .args(["-f", "image2pipe", "-c:v", "png", "-framerate"])
            .arg(format!("{fps}"))
            .args(["-i", "-", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
            .args(["-pix_fmt", "yuv420p"])
            .args(format.codec_args())
            .arg(file.temp_path())
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        // Its own process group: a Ctrl-C at the terminal reaches nimbus alone, which stops
        // ffmpeg itself (an ffmpeg stopped by the signal would look like an encoding failure).
        #[cfg(unix)]
        std::os::unix::process::CommandExt::process_group(&mut command, 0);
        let mut child = command.spawn().map_err(|e| missing(&e))?;
        let stdin = child.stdin.take();
        let stderr = child.stderr.take().map(|mut pipe| {
            std::thread::spawn(move || {
                let mut said = Vec::new();
                let _ = std::io::Read::read_to_end(&mut pipe, &mut said);
                said
            })
        });
        Ok(VideoStream {
            child,
            stdin,
            stderr,
            frames: 0,
            file: Some(file),
        })
    }

    /// Sends one frame, a whole PNG file's bytes.
    ///
    /// # Errors
    /// [`Error::Encode`] with ffmpeg's message when ffmpeg stopped reading (it failed).
    pub fn add_png(&mut self, png: &[u8]) -> Result<()> {
        let written = match self.stdin.as_mut() {
            Some(stdin) => stdin.write_all(png),
            None => Err(std::io::Error::from(std::io::ErrorKind::BrokenPipe)),
        };
        if written.is_err() {
            // ffmpeg stopped reading: its exit status and message tell why.
            self.stdin = None;
            return Err(self.wait_for_failure());
        }
        self.frames += 1;
        Ok(())
    }

    /// The number of frames sent so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Closes ffmpeg's input, waits for it and renames the video over `out`.
    ///
    /// # Errors
    /// [`Error::Encode`] with ffmpeg's message when it fails; [`Error::Write`] when the rename
    /// fails. Nothing is left at `out` on failure.
    pub fn finish(mut self) -> Result<()> {
        self.stdin = None;
        let (status, said) = self.wait()?;
        if !status.success() {
            return Err(self.failed(status, &said));
        }
        match self.file.take() {
            Some(file) => file.commit(),
            None => Ok(()),
        }
    }

    /// ffmpeg's exit status and its messages.
    fn wait(&mut self) -> Result<(std::process::ExitStatus, String)> {
        let status = self.child.wait().map_err(|e| Error::Encode {
            path: self.out(),
            message: format!("waiting for ffmpeg: {e}"),
        })?;
        let said = self
            .stderr
            .take()
            .and_then(|t| t.join().ok())
            .unwrap_or_default();
        Ok((status, String::from_utf8_lossy(&said).trim().to_string()))
    }

    fn wait_for_failure(&mut self) -> Error {
        match self.wait() {
            Ok((status, said)) => self.failed(status, &said),
            Err(e) => e,
        }
    }

    fn failed(&self, status: std::process::ExitStatus, said: &str) -> Error {
        Error::Encode {
            path: self.out(),
            message: format!("ffmpeg failed ({status}): {said}"),
        }
    }

    fn out(&self) -> PathBuf {
        self.file
            .as_ref()
            .map_or_else(PathBuf::new, |f| f.path().to_path_buf())
    }
}

impl Drop for VideoStream {
    fn drop(&mut self) {
        if self.file.is_some() {
            // Unfinished: stop ffmpeg before its temporary file is removed (the field's drop).
            self.stdin = None;
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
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
