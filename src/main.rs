//! The `celldesign` binary: parse arguments, run the command, map the outcome to an
//! exit code (0 success, 1 the command found a problem, 2 bad input or internal error).

use std::process::ExitCode;

fn main() -> ExitCode {
    celldesign::cli::main()
}
