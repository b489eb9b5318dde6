//! `mbkf completions SHELL`: a shell completion script of every command
//! and flag, generated from the clap definitions.

use super::failure::{output_error, Res};
use super::Cli;
use clap::{Args, CommandFactory};
use std::io::{self, BufWriter, Write};

pub const EXAMPLES: &str = "Examples:
  mbkf completions bash > ~/.local/share/bash-completion/completions/mbkf
  mbkf completions zsh > ~/.zfunc/_mbkf
  mbkf completions fish > ~/.config/fish/completions/mbkf.fish";

#[derive(Args)]
pub struct CompletionsArgs {
    /// The shell.
    #[arg(value_enum)]
    shell: clap_complete::Shell,
}

pub fn execute(a: CompletionsArgs) -> Res<()> {
    let stdout = io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    clap_complete::generate(a.shell, &mut Cli::command(), "mbkf", &mut out);
    out.flush().map_err(output_error)
}
