//! The synthesised gains of every mechanism in `model/specs/` meet the stability margins
//! the tune command promises (≥ 45° and ≥ 6 dB on every loop of every drive, linearised at
//! home, the sampling included), with the command applied at the sample and with one
//! period of computation delay; and the paper's rule, tuned on the reference robot, does
//! not on the geared machines (what the synthesis is for).

use parakin_kernel::{Mechanism, MechanismVisitor, Role};
use parakin_runtime::tuning::{self, response::Sampling};
use parakin_runtime::{ControlConfig, DriveSet};

const PERIOD: f64 = 1e-3;

/// For each actuator: (role, the smallest phase margin, the smallest gain margin) of the
/// synthesised gains and of the paper's.
struct Margins {
    delay: f64,
}

type Report = Vec<(Role, f64, f64, f64, f64)>;

impl MechanismVisitor for Margins {
    type Output = Report;
    fn visit<
        M: Mechanism<N, A, P>,
        const N: usize,
        const A: usize,
        const P: usize,
        const R: usize,
    >(
        self,
    ) -> Report {
        let drives = DriveSet::<A>::of::<M, N, P>().expect("the spec's drives are valid");
        let reflected = tuning::reflected_inertia::<M, N, A, P>(&M::HOME, &M::NOMINAL_PARAMETERS);
        assert!(
            reflected.iter().all(|m| m.is_finite() && *m > 0.0),
            "{}: reflected inertia {reflected:?}",
            M::NAME
        );
        let base = ControlConfig {
            computation_delay: self.delay,
            ..ControlConfig::paper()
        };
        let sampling = Sampling {
            period: PERIOD,
            delay: self.delay,
        };
        let synthesis = base.synthesise(&drives, &M::ROLES, &reflected, PERIOD);
        let paper = base.paper_gains(&drives, &reflected);
        synthesis
            .axes
            .iter()
            .zip(&paper.axes)
            .map(|(axis, paper)| {
                let worst = axis.margins.worst();
                let recomputed =
                    tuning::loop_margins(&axis.plant, axis.role, &axis.gains, &sampling).worst();
                assert_eq!(
                    (
                        worst.phase_margin_deg.to_bits(),
                        worst.gain_margin_db.to_bits()
                    ),
                    (
                        recomputed.phase_margin_deg.to_bits(),
                        recomputed.gain_margin_db.to_bits()
                    ),
                    "{}: the synthesis reports the margins of the gains it returns",
                    M::NAME
                );
                let p = tuning::loop_margins(&axis.plant, axis.role, paper, &sampling).worst();
                (
                    axis.role,
                    worst.phase_margin_deg,
                    worst.gain_margin_db,
                    p.phase_margin_deg,
                    p.gain_margin_db,
                )
            })
            .collect()
    }
}

fn check(delay: f64) {
    for (name, report) in parakin_tests::for_every_spec(|_| Margins { delay }) {
        for (i, (role, pm, gm, paper_pm, paper_gm)) in report.iter().enumerate() {
            eprintln!(
                "{name} #{} {role:?}: {pm:.1}° {gm:.1} dB (paper's rule {paper_pm:.1}° {paper_gm:.1} dB)",
                i + 1
            );
            assert!(
                *pm >= 45.0 && *gm >= 6.0,
                "{name} #{}: phase margin {pm}°, gain margin {gm} dB",
                i + 1
            );
        }
    }
}

#[test]
fn synthesised_loops_meet_45_degrees_and_6_db_on_every_spec() {
    check(0.0);
}

#[test]
fn synthesised_loops_meet_the_margins_with_a_period_of_computation_delay() {
    check(1.0);
}

#[test]
fn the_papers_rule_lacks_the_margins_on_the_geared_machines() {
    let report = parakin_generated::visit_mechanism("planar_4rrr", Margins { delay: 0.0 })
        .expect("planar_4rrr is compiled");
    let (_, _, _, paper_pm, paper_gm) = report[0];
    assert!(
        paper_pm < 45.0 || paper_gm < 6.0,
        "the paper's rule on the 4-RRR: {paper_pm}° {paper_gm} dB"
    );
}
