//! Subcommands, one module each, and the mapping from errors to messages and exit codes.

mod analyse;
mod assemble;
mod check;
mod common;
mod eval;
mod merge;
mod parts;
mod render;
mod watch;

use std::sync::atomic::{AtomicBool, Ordering};

use clap::{CommandFactory, Parser, Subcommand};

mod info;
mod measure;
mod segment;
pub(crate) mod verbosity;
mod view;

/// `nimbus --version`: the package version and the git commit it was built from.
const VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (commit ",
    env!("NIMBUS_GIT_COMMIT"),
    ")"
);

/// nimbus: self-affine clouds from quadratic Bézier curves, and mesh segmentation.
#[derive(Debug, Parser)]
#[command(name = "nimbus", version = VERSION, about)]
pub(crate) struct Cli {
    /// Print errors only (and the results asked for: JSON, tables).
    #[arg(short, long, global = true, conflicts_with = "verbose")]
    quiet: bool,
    /// Also print timings and per-frame detail.
    #[arg(short, long, global = true)]
    verbose: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    Render(render::RenderArgs),
    Check(check::CheckArgs),
    Watch(watch::WatchArgs),
    Assemble(assemble::AssembleArgs),
    Merge(merge::MergeArgs),
    /// Print counts and properties of a mesh.
    Info(info::InfoArgs),
    /// Render a mesh, plain or coloured by a segmentation, to PNG (or a GIF turntable).
    View(view::ViewArgs),
    /// Segment a mesh with one of the paper's four algorithms; writes .seg, .ply, .png, .json.
    Segment(segment::SegmentArgs),
    /// Score a segmentation against references with the Princeton benchmark's metrics.
    Eval(eval::EvalArgs),
    /// Dental topography measures as molaR computes them (DNE, RFI, OPC, OPCR, slope, ARC).
    Measure(measure::MeasureArgs),
    /// Statistics of cloud pictures: spectral slope, outline dimension, fill, mirror score.
    Analyse(analyse::AnalyseArgs),
    /// Print a shell completion script on stdout (e.g. `nimbus completions bash > nimbus.bash`).
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
    /// Print the man page (roff) on stdout (e.g. `nimbus man > nimbus.1`).
    Man,
}

/// Whether the running command is a watch, which ends normally (exit 0) on Ctrl-C.
static WATCHING: AtomicBool = AtomicBool::new(false);

/// Runs the chosen subcommand.
pub(crate) fn run(cli: Cli) -> anyhow::Result<()> {
    verbosity::set(cli.quiet, cli.verbose);
    match cli.command {
        Command::Render(args) => render::run(args, nimbus::interrupt::flag()),
        Command::Check(args) => check::run(args),
        Command::Watch(args) => {
            WATCHING.store(true, Ordering::Relaxed);
            watch::run(args, nimbus::interrupt::flag())
        }
        Command::Assemble(args) => assemble::run(args),
        Command::Merge(args) => merge::run(args),
        Command::Info(args) => info::run(&args),
        Command::View(args) => view::run(&args),
        Command::Segment(args) => segment::run(&args),
        Command::Eval(args) => eval::run(&args),
        Command::Measure(args) => measure::run(&args),
        Command::Analyse(args) => analyse::run(&args),
        Command::Completions { shell } => {
            let mut text = Vec::new();
            clap_complete::generate(shell, &mut Cli::command(), "nimbus", &mut text);
            print_text(&text);
            Ok(())
        }
        Command::Man => {
            print_text(&man_page()?);
            Ok(())
        }
    }
}

/// The one man page, nimbus(1): the global options, then every subcommand with its synopsis,
/// description and options (clap_mangen alone writes a page naming nimbus-render(1) and the
/// rest, which nothing generates).
fn man_page() -> std::io::Result<Vec<u8>> {
    let mut cmd = Cli::command();
    // Sets each subcommand's binary name to `nimbus SUB` for its synopsis.
    cmd.build();
    let top = clap_mangen::Man::new(cmd.clone());
    let mut text = Vec::new();
    top.render_title(&mut text)?;
    top.render_name_section(&mut text)?;
    top.render_synopsis_section(&mut text)?;
    top.render_description_section(&mut text)?;
    top.render_options_section(&mut text)?;
    text.extend_from_slice(b".SH COMMANDS\n");
    for sub in cmd.get_subcommands().filter(|s| s.get_name() != "help") {
        let man = clap_mangen::Man::new(sub.clone());
        let mut part = Vec::new();
        man.render_synopsis_section(&mut part)?;
        man.render_description_section(&mut part)?;
        man.render_options_section(&mut part)?;
        // One subsection per subcommand: its synopsis heads it, its sections become paragraphs.
        let part = String::from_utf8_lossy(&part)
            .replacen(
                ".SH SYNOPSIS\n",
                &format!(".SS \"nimbus {}\"\n", sub.get_name()),
                1,
            )
            .replace(".SH DESCRIPTION\n", ".PP\n")
            .replace(".SH OPTIONS\n", ".PP\nOptions:\n");
        text.extend_from_slice(part.as_bytes());
    }
    top.render_version_section(&mut text)?;
    Ok(text)
}

/// Prints generated text through the binary's `println!`, so `nimbus man | head` ends quietly.
fn print_text(text: &[u8]) {
    let text = String::from_utf8_lossy(text);
    println!("{}", text.strip_suffix('\n').unwrap_or(&text));
}

/// The exit code of a command a signal ended: 0 for a watch stopped with Ctrl-C, 128 + the
/// signal otherwise.
pub(crate) fn interrupted_exit_code() -> u8 {
    if WATCHING.load(Ordering::Relaxed)
        && nimbus::interrupt::signal() == Some(nimbus::interrupt::SIGINT)
    {
        0
    } else {
        nimbus::interrupt::exit_code()
    }
}

/// An error the command already reported as its result (`check --json`'s diagnostics on
/// stdout): [`report`] prints nothing more, and the exit code is the error's.
#[derive(Debug)]
pub(crate) struct Reported {
    code: u8,
    message: String,
}

impl Reported {
    pub(crate) fn new(err: &nimbus::Error) -> Reported {
        Reported {
            code: err.exit_code(),
            message: err.to_string(),
        }
    }
}

impl std::fmt::Display for Reported {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Reported {}

/// The exit code for an error: the library's own classification when it is a nimbus error,
/// 1 (internal) otherwise.
pub(crate) fn exit_code(err: &anyhow::Error) -> u8 {
    if let Some(r) = err.downcast_ref::<Reported>() {
        return r.code;
    }
    // A lower layer's failure that reached here without becoming a `nimbus::Error` is
    // classified the same way.
    err.chain()
        .find_map(|e| {
            e.downcast_ref::<nimbus::Error>()
                .map(nimbus::Error::exit_code)
                .or_else(|| {
                    e.downcast_ref::<nimbus::Failure>()
                        .map(nimbus::Failure::exit_code)
                })
        })
        .unwrap_or(1)
}

/// Prints an error to stderr: a scene diagnostic as a snippet of the file, anything else with
/// its chain of causes.
pub(crate) fn report(err: &anyhow::Error) {
    if err.downcast_ref::<Reported>().is_some() {
        return;
    }
    if let Some(nimbus::Error::Scene(scene)) =
        err.chain().find_map(|e| e.downcast_ref::<nimbus::Error>())
    {
        let colour = std::io::IsTerminal::is_terminal(&std::io::stderr())
            && std::env::var_os("NO_COLOR").is_none();
        eprint!("{}", scene.render(colour));
        return;
    }
    // The chain of causes, leaving out a cause whose text its parent already quotes (an OS
    // error named in the message and also kept as its source).
    let mut text = String::new();
    for cause in err.chain() {
        let c = match (
            cause.downcast_ref::<nimbus::Error>(),
            cause.downcast_ref::<nimbus::Failure>(),
        ) {
            (Some(e), _) => message(e),
            (None, Some(f)) => failure_message(f),
            (None, None) => cause.to_string(),
        };
        if text.is_empty() {
            text = c;
        } else if !text.contains(&c) {
            text = format!("{text}: {c}");
        }
    }
    eprintln!("error: {}", nimbus::error::compact_numbers(&text));
}

/// A library error in the command line's words: options and budgets are named by their flags.
pub(crate) fn message(err: &nimbus::Error) -> String {
    match err {
        nimbus::Error::Base(failure) => failure_message(failure),
        other => other.to_string(),
    }
}

/// A shared failure in the command line's words (see [`message`]).
fn failure_message(failure: &nimbus::Failure) -> String {
    match failure {
        nimbus::Failure::Option { option, message } => format!("{} {message}", flag(*option)),
        nimbus::Failure::Budget {
            what,
            estimate,
            limit,
            budget,
        } => {
            let flag = match budget {
                nimbus::Budget::Memory => "--max-memory",
                nimbus::Budget::Disk => "--max-disk",
            };
            format!(
                "{what} needs about {estimate}, over the limit of {limit}; raise it with {flag}"
            )
        }
        other => other.to_string(),
    }
}

/// The flag that sets `option`.
fn flag(option: nimbus::Setting) -> &'static str {
    match option {
        nimbus::Setting::Frames => "--frames",
        nimbus::Setting::Size => "--size",
        nimbus::Setting::Shard => "--shard",
        nimbus::Setting::Resume => "--resume",
        nimbus::Setting::Storyboard => "--storyboard",
        nimbus::Setting::Fps => "--fps",
        nimbus::Setting::Stem => "--stem",
        nimbus::Setting::PointsShard => "--points-shard",
    }
}
