//! The `talus` binary.

fn main() -> std::process::ExitCode {
    match talus_cli::main() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::from(talus_cli::exit_code(&e))
        }
    }
}
