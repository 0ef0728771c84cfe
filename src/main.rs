//! The `nimbus` command line: a thin clap front over the library.

#![warn(unreachable_pub)]

mod cli;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    // Ctrl-C only raises a flag: renders stop between chunks (exit 130) and the watch ends
    // (exit 0), both leaving no temporary file behind. Without a handler the default applies.
    let _ = ctrlc::set_handler(cli::interrupt);
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            cli::report(&err);
            ExitCode::from(cli::exit_code(&err))
        }
    }
}
