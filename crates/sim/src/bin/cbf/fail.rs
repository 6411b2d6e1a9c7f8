//! How a subcommand fails: an exit status and one line for stderr.

use std::fmt::Display;
use std::process::ExitCode;

/// A failed subcommand.
#[derive(Debug)]
pub struct Failure {
    status: u8,
    message: String,
}

impl Failure {
    /// Bad input (exit status 2): the message names the file, the field and what is wrong.
    pub fn input(message: impl Display) -> Self {
        Self {
            status: 2,
            message: message.to_string(),
        }
    }

    /// A failure while working on valid input (exit status 1), such as an unwritable output.
    pub fn runtime(message: impl Display) -> Self {
        Self {
            status: 1,
            message: message.to_string(),
        }
    }

    /// Prints the message on one line of stderr and gives the exit status.
    pub fn report(self) -> ExitCode {
        let line: String = self
            .message
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ");
        eprintln!("cbf: error: {line}");
        ExitCode::from(self.status)
    }
}
