//! The command-line interface: clap arguments and one file per subcommand.
//!
//! Every subcommand is `run(&Args) -> anyhow::Result<Status>`; `main` maps
//! [`Status::Ok`] to exit 0, [`Status::Problems`] to exit 1 and any error to exit 2.

/// What a command that ran to completion found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Everything asked for was done and nothing is wrong: exit 0.
    Ok,
    /// The command ran and found a problem (no IK solution, a failed check): exit 1.
    Problems,
}
