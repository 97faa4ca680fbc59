use clap::Parser;
use std::io::Write;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = mobman::cli::Cli::parse();
    match mobman::cli::run(&cli) {
        Ok(output) => {
            // A closed pipe (`mobman … | head`) is not an error of ours: stop quietly.
            let mut stdout = std::io::stdout().lock();
            let _ = writeln!(stdout, "{output}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            let _ = writeln!(std::io::stderr().lock(), "error: {e}");
            ExitCode::FAILURE
        }
    }
}
