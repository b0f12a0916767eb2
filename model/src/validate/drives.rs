//! The drives: a transmission with a positive lead or ratio, an efficiency in (0, 1], a
//! positive rotor inertia and stiffness, and friction and damping that are not negative.

use super::validator::Validator;
use crate::mechanism::{Drive, Transmission};
use crate::resolve::{DTransmission, Draft};

/// The drives, in spec order.
pub(super) fn drives(v: &mut Validator, d: &Draft) -> Vec<Drive> {
    let mut drives = Vec::with_capacity(d.drives.len());
    for dr in &d.drives {
        let n = &dr.name.name;
        let transmission = match &dr.transmission {
            DTransmission::BallScrew { lead } => {
                v.positive(&format!("lead of drive `{n}`"), lead);
                Transmission::BallScrew { lead: lead.v }
            }
            DTransmission::Gear { ratio } => {
                v.positive(&format!("ratio of drive `{n}`"), ratio);
                Transmission::Gear { ratio: ratio.v }
            }
        };
        let e = &dr.efficiency;
        v.require(
            e.v > 0.0 && e.v <= 1.0,
            e,
            format!("efficiency of drive `{n}` must be in (0, 1], found {}", e.v),
            "an efficiency is a fraction: 0.9 for 90 %",
        );
        // The motor's equation of motion divides by it (the runtime's drive model refuses 0).
        v.positive(&format!("rotor_inertia of drive `{n}`"), &dr.rotor_inertia);
        v.non_negative(
            &format!("viscous_damping of drive `{n}`"),
            &dr.viscous_damping,
        );
        v.non_negative(
            &format!("coulomb_friction of drive `{n}`"),
            &dr.coulomb_friction,
        );
        v.positive(&format!("stiffness of drive `{n}`"), &dr.stiffness);
        v.non_negative(&format!("damping of drive `{n}`"), &dr.damping);
        drives.push(Drive {
            transmission,
            efficiency: e.v,
            rotor_inertia: dr.rotor_inertia.v,
            viscous_damping: dr.viscous_damping.v,
            coulomb_friction: dr.coulomb_friction.v,
            stiffness: dr.stiffness.v,
            damping: dr.damping.v,
        });
    }
    drives
}
