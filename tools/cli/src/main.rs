//! The `parakin` command line.
// No panics on user input: no unwrap, expect or unchecked index outside tests.
#![cfg_attr(
    not(test),
    warn(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)
)]

fn main() -> std::process::ExitCode {
    parakin::cli::run()
}
