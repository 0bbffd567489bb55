//! The `stewart` command-line tool: parses the command line, runs the
//! command through the library and maps errors to exit statuses (see
//! `stewart --help` and [`stewart::Error::exit_code`]).

mod cli;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = match cli::Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            if let Some(ours) = cli::whole_too_large(&e) {
                eprintln!("error: {ours}");
                return ExitCode::from(ours.exit_code());
            }
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    match cli::dispatch(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
