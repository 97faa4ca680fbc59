use clap::Parser;
use mobman::cli::CliError;
use std::io::Write;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = mobman::cli::Cli::parse();
    // A closed pipe (`mobman … | head`) is not an error of ours: write errors are ignored.
    match mobman::cli::run(&cli) {
        Ok(output) => {
            let _ = writeln!(std::io::stdout().lock(), "{output}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            // A run that stopped early still has a summary: it goes where summaries go.
            if let CliError::RunFailed { summary, .. } = &e {
                let _ = writeln!(std::io::stdout().lock(), "{summary}");
            }
            if let CliError::RerunDiffers { report } = &e {
                let _ = write!(std::io::stdout().lock(), "{report}");
            }
            let _ = writeln!(std::io::stderr().lock(), "error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
