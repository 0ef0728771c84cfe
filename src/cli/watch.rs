//! `nimbus watch`: re-render a preview on every save.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use clap::Args;

use super::verbosity::{result, status};

use super::common::{CommonArgs, check_time};
use nimbus::watch::serve::{self, Server};
use nimbus::watch::{DEFAULT_DEBOUNCE, WatchOptions, WatchReporter, preview_path, run_watch};

/// Watch a scene and re-render `DIR/preview.png` whenever it changes (Ctrl-C stops).
#[derive(Debug, Args)]
pub(crate) struct WatchArgs {
    /// The scene file (.ron or .toml).
    scene: PathBuf,
    /// Output directory (created if missing).
    #[arg(short, long)]
    output: PathBuf,
    #[command(flatten)]
    common: CommonArgs,
    /// Preview the frame nearest to time T (default: the last frame).
    #[arg(long)]
    time: Option<f64>,
    /// After each refined preview, re-render the whole animation into DIR.
    #[arg(long)]
    all: bool,
    /// Poll the file system instead of native events (network file systems).
    #[arg(long)]
    poll: bool,
    /// Debounce in milliseconds, at most 10000 (a longer wait would look like a watch that
    /// never renders).
    #[arg(long, default_value_t = DEFAULT_DEBOUNCE.as_millis() as u64,
          value_parser = clap::value_parser!(u64).range(0..=MAX_DEBOUNCE_MS))]
    debounce_ms: u64,
    /// Also serve a live preview page at ADDR (default: this machine only, a free port).
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = serve::DEFAULT_ADDR)]
    serve: Option<String>,
    /// With --serve, open the page in the default browser.
    #[arg(long, requires = "serve")]
    open: bool,
}

/// The longest debounce `--debounce-ms` takes.
const MAX_DEBOUNCE_MS: u64 = 10_000;

/// Status lines on stderr, stamped with the wall-clock time; scene errors as snippets.
struct Terminal;

impl WatchReporter for Terminal {
    fn status(&self, line: &str) {
        status!("[{}] {line}", clock());
    }
    fn error(&self, err: &nimbus::Error) {
        super::report(&anyhow::Error::new(clone_error(err)));
    }
    fn warn(&self, message: &str) {
        status!("warning: {message}");
    }
}

/// A printable copy of the error (scene diagnostics keep their snippet).
fn clone_error(err: &nimbus::Error) -> nimbus::Error {
    match err {
        nimbus::Error::Scene(s) => nimbus::Error::Scene(s.clone()),
        other => nimbus::Error::Base(nimbus::Failure::Usage(super::message(other))),
    }
}

/// HH:MM:SS (UTC).
fn clock() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    format!(
        "{:02}:{:02}:{:02}",
        secs / 3600 % 24,
        secs / 60 % 60,
        secs % 60
    )
}

pub(crate) fn run(args: WatchArgs, stop: &'static AtomicBool) -> anyhow::Result<()> {
    if let Some(t) = args.time {
        check_time(t)?;
    }
    let opts = WatchOptions {
        scene: args.scene.clone(),
        out_dir: args.output.clone(),
        overrides: args.common.overrides(),
        time: args.time,
        all: args.all,
        poll: args.poll,
        debounce: Duration::from_millis(args.debounce_ms.max(1)),
    };
    status!(
        "watching {} -> {} (Ctrl-C stops)",
        args.scene.display(),
        preview_path(&args.output).display()
    );
    match &args.serve {
        None => run_watch(&opts, &Terminal, stop)?,
        Some(addr) => {
            let server = Server::bind(serve::parse_addr(addr)?)?;
            if let Some(warning) = server.exposure_warning() {
                // A page open to the network is worth saying even with --quiet.
                eprintln!("warning: {warning}");
            }
            // The address is the result a script waits for: stdout, even with --quiet.
            result!("serving {}", server.url());
            std::io::Write::flush(&mut std::io::stdout())?;
            if args.open {
                serve::open_in_browser(&server.url());
            }
            serve::run_watch_serving(&opts, &Terminal, stop, &server)?;
        }
    }
    status!("stopped");
    Ok(())
}
