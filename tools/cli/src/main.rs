//! The `parakin` command line.

fn main() -> std::process::ExitCode {
    parakin::cli::run()
}
