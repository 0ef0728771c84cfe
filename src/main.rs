//! The `nimbus` command line: a thin clap front over the library.

#![warn(unreachable_pub)]

/// Every line the commands print goes through this `println!`, which shadows the standard one in
/// the whole binary: the standard macro panics when stdout is closed (`| head`) or full
/// (`> /dev/full`); this one ends the process as [`stdout_failed`] says.
macro_rules! println {
    () => {
        $crate::stdout_line(format_args!(""))
    };
    ($($arg:tt)*) => {
        $crate::stdout_line(format_args!($($arg)*))
    };
}

mod cli;

use std::io::Write;
use std::process::ExitCode;
use std::time::Duration;

use clap::Parser;

/// How long a signalled command may take to reach its next poll of the interrupt flag before
/// the backstop removes its temporary files and ends it.
const INTERRUPT_GRACE: Duration = Duration::from_millis(600);

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    // SIGINT, SIGTERM and SIGHUP only raise a flag: commands stop at their next poll (exit
    // 128 + signal; the watch ends with 0), leaving no temporary file behind.
    let _ = nimbus::interrupt::install(INTERRUPT_GRACE, backstop);
    let code = match cli::run(args) {
        // A command that finished between a signal and its next poll still says it was
        // interrupted: the caller asked it to stop (its committed outputs are complete).
        Ok(()) if nimbus::interrupt::requested() => ExitCode::from(cli::interrupted_exit_code()),
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            cli::report(&err);
            ExitCode::from(cli::exit_code(&err))
        }
    };
    if let Err(e) = std::io::stdout().flush() {
        stdout_failed(&e);
    }
    code
}

/// The interrupt's last resort: no poll came in time (or a second signal arrived).
fn backstop() {
    nimbus::files::remove_live_temp_files();
    std::process::exit(i32::from(cli::interrupted_exit_code()));
}

/// Writes one line to stdout (see the `println!` above).
fn stdout_line(args: std::fmt::Arguments<'_>) {
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args).and_then(|()| out.write_all(b"\n")) {
        drop(out);
        stdout_failed(&e);
    }
}

/// Stdout cannot be written: a closed pipe (`nimbus check s.ron | head -1`) ends the process
/// quietly with 0, as the reader asked for no more; anything else (a full disk) is exit 1 with
/// a message. Outputs already committed stay; temporary files are removed.
fn stdout_failed(e: &std::io::Error) -> ! {
    nimbus::files::remove_live_temp_files();
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        std::process::exit(0);
    }
    eprintln!("error: cannot write to standard output: {e}");
    std::process::exit(1);
}
