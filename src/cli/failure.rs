//! Why the tool stops, as a value, and the exit code of each reason:
//! 0 success, 2 bad input (the message names the field or the flag), 1 a
//! numerical failure (the message names the method and the time).

use std::io;
use std::process::ExitCode;

/// Why the tool stops: bad input (exit 2) or a failure (exit 1).
pub enum Failure {
    Input(String),
    Numerical(String),
    /// stdout was closed (e.g. `| head`): stop quietly.
    Closed,
}

/// The result of a command.
pub type Res<T> = std::result::Result<T, Failure>;

impl From<mbkf::Error> for Failure {
    fn from(e: mbkf::Error) -> Self {
        match e {
            mbkf::Error::Invalid(_) | mbkf::Error::Parse(_) => Failure::Input(e.to_string()),
            mbkf::Error::Numerical { .. } | mbkf::Error::Cancelled => {
                Failure::Numerical(e.to_string())
            }
        }
    }
}

/// The failure of writing the output: none when the reader has gone.
pub fn output_error(e: io::Error) -> Failure {
    if e.kind() == io::ErrorKind::BrokenPipe {
        Failure::Closed
    } else {
        Failure::Numerical(format!("writing the output: {e}"))
    }
}

/// Prints the message of a failure on stderr and gives the exit code.
pub fn exit_code(result: Res<()>) -> ExitCode {
    match result {
        Ok(()) | Err(Failure::Closed) => ExitCode::SUCCESS,
        Err(Failure::Input(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(2)
        }
        Err(Failure::Numerical(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(1)
        }
    }
}
