//! A spec's bytes through everything the command line does with a spec before it evaluates
//! anything: parse, resolve and validate (`parse_bytes`), the rendering of the diagnostics,
//! the derivation, the checks at home and the emitted Rust source (a string; not compiled).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mechanism = match parakin_model::parse_bytes(data, "fuzz.toml") {
        Ok(m) => m,
        Err(e) => {
            render(&e);
            return;
        }
    };
    let Ok(text) = std::str::from_utf8(data) else {
        panic!("parse_bytes accepted bytes that are not UTF-8");
    };
    let set = parakin_codegen::derive::kernel_set(&mechanism);
    if let Err(e) = parakin_codegen::check::kinematics_at_home(&mechanism, &set) {
        render(&e);
    }
    if let Err(e) = parakin_codegen::check::mass_matrix_at_home(&mechanism, &set) {
        render(&e);
    }
    // A valid spec always emits: an error here is a bug.
    if let Err(e) = parakin_codegen::emit::generate_from(&mechanism, &set, text, "fuzz.toml") {
        panic!("a valid spec failed to emit: {e}");
    }
});

/// Renders an error the two ways the command line does: one line per diagnostic, and
/// through `miette` with the source snippet.
fn render(e: &parakin_model::SpecError) {
    let lines = e.to_string();
    assert_eq!(lines.lines().count(), e.diagnostics().len(), "{lines}");
    let mut out = String::new();
    let handler =
        miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor())
            .with_wrap_lines(false);
    // A formatting error is fine; a panic is not.
    let _ = handler.render_report(&mut out, e);
}
