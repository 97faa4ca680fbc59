use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = mobman::cli::Cli::parse();
    match mobman::cli::run(&cli) {
        Ok(output) => {
            println!("{output}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
