//! The `[drives]`: a transmission (a ball screw's lead or a gear's ratio), its efficiency,
//! and the motor's and drivetrain's constants.

use crate::raw::{self, SStr};
use crate::resolve::draft::{DDrive, DTransmission};
use crate::resolve::names::{Namespace, named};
use crate::resolve::resolver::Resolver;

impl Resolver<'_, '_> {
    /// The drives, one per `[drives]` entry (`None` where it is in error), and the
    /// namespace of their names.
    pub(in crate::resolve) fn drives(
        &mut self,
        spec: &raw::Spec,
    ) -> (Namespace, Vec<Option<DDrive>>) {
        let mut drive_ns = Namespace::new("drive", "drives");
        let mut drives: Vec<Option<DDrive>> = Vec::new();
        for (i, (key, d)) in spec.drives.0.iter().enumerate() {
            self.declare(&mut drive_ns, key, i);
            drives.push(self.drive(key, d.get_ref()));
        }
        (drive_ns, drives)
    }

    fn drive(&mut self, key: &SStr, d: &raw::Drive) -> Option<DDrive> {
        #[derive(Clone, Copy, PartialEq)]
        enum T {
            BallScrew,
            Gear,
        }
        let t = self.choice(
            "transmission",
            &d.transmission,
            &[("ball_screw", T::BallScrew), ("gear", T::Gear)],
        );
        let transmission = t.and_then(|t| {
            let (needed, name, other, other_name) = match t {
                T::BallScrew => (&d.lead, "lead", &d.ratio, "ratio"),
                T::Gear => (&d.ratio, "ratio", &d.lead, "lead"),
            };
            let kind = d.transmission.get_ref();
            if let Some(other) = other {
                self.diags.error_hint(
                    other.span(),
                    format!("a {kind} transmission has no `{other_name}`"),
                    format!("a {kind} transmission takes `{name}`"),
                );
                return None;
            }
            let Some(needed) = needed else {
                self.diags.error(
                    d.transmission.span(),
                    format!("a {kind} transmission needs `{name}`"),
                );
                return None;
            };
            let v = self.num(needed)?;
            Some(match t {
                T::BallScrew => DTransmission::BallScrew { lead: v },
                T::Gear => DTransmission::Gear { ratio: v },
            })
        });
        let efficiency = self.num(&d.efficiency);
        let rotor_inertia = self.num(&d.rotor_inertia);
        let viscous_damping = self.num(&d.viscous_damping);
        let coulomb_friction = self.num(&d.coulomb_friction);
        let stiffness = self.num(&d.stiffness);
        let damping = self.num(&d.damping);
        Some(DDrive {
            name: named(key),
            transmission: transmission?,
            efficiency: efficiency?,
            rotor_inertia: rotor_inertia?,
            viscous_damping: viscous_damping?,
            coulomb_friction: coulomb_friction?,
            stiffness: stiffness?,
            damping: damping?,
        })
    }
}
