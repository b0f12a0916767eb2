//! A trajectory file's bytes parsed against the reference robot, every diagnostic rendered,
//! and a valid trajectory sampled across (and beyond) its duration: samples are finite.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;

fn mechanism() -> &'static parakin_model::Mechanism {
    static MECHANISM: OnceLock<parakin_model::Mechanism> = OnceLock::new();
    MECHANISM.get_or_init(parakin_model::reference)
}

fuzz_target!(|data: &[u8]| {
    let m = mechanism();
    let text = match parakin_model::spec_text(data, "fuzz.toml") {
        Ok(text) => text,
        Err(e) => {
            let _ = e.to_string();
            return;
        }
    };
    let trajectory = match parakin_model::trajectory::parse(text, "fuzz.toml", m) {
        Ok(t) => t,
        Err(e) => {
            let lines = e.to_string();
            assert_eq!(lines.lines().count(), e.diagnostics().len(), "{lines}");
            let mut out = String::new();
            let handler = miette::GraphicalReportHandler::new_themed(
                miette::GraphicalTheme::unicode_nocolor(),
            )
            .with_wrap_lines(false);
            let _ = handler.render_report(&mut out, &e);
            return;
        }
    };
    let duration = trajectory.duration();
    assert!(
        duration.is_finite() && duration > 0.0,
        "duration {duration}"
    );
    for k in 0..=20 {
        let t = duration * (f64::from(k) / 16.0 - 0.1);
        let s = trajectory.sample(t);
        assert_eq!(s.q.len(), m.dof());
        for x in s.q.iter().chain(&s.qd).chain(&s.qdd) {
            assert!(x.is_finite(), "sample at t = {t}: {s:?}");
        }
    }
    let _ = trajectory.range_violations(m);
});
