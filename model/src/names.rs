//! The names a mechanism's outputs speak of: the spec's coordinates by name, its actuators
//! by number and name (`#4 leg4`), the redundant drives as what they are
//! (force-controlled), with the unit of every quantity as the joints and drives imply it —
//! so that the tools' tables, CSV headers, JSON, figures and drawings describe the user's
//! mechanism, not the reference robot.

use crate::mechanism::{Driven, JointKind, Mechanism, Role};

/// One actuator as the outputs name it.
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorName {
    /// Its number in the spec (#1 first).
    pub number: u32,
    /// Its name in the spec (by default, the name of what it drives).
    pub name: String,
    /// What it drives: the limb's, dyad's or coordinate's name.
    pub drives: String,
    /// Unit of its coordinate L: `m` or `rad`.
    pub length_unit: &'static str,
    /// Unit of its force: `N` or `N·m`.
    pub force_unit: &'static str,
    /// Force-controlled: one of the redundant drives.
    pub redundant: bool,
}

impl ActuatorName {
    /// `#4 leg4`, and `#4 screw (leg4)` where the actuator's name is not its limb's.
    pub fn label(&self) -> String {
        if self.name == self.drives {
            format!("#{} {}", self.number, self.name)
        } else {
            format!("#{} {} ({})", self.number, self.name, self.drives)
        }
    }

    /// A CSV column of a quantity of this actuator: `L4_leg4` for `prefix` `L`.
    pub fn column(&self, prefix: &str) -> String {
        format!("{prefix}{}_{}", self.number, self.name)
    }
}

/// The names of a mechanism's coordinates and actuators, with their units.
#[derive(Debug, Clone, PartialEq)]
pub struct Names {
    /// The mechanism's name.
    pub mechanism: String,
    /// The coordinates, in the order of q.
    pub coordinates: Vec<String>,
    /// Their units (`m`, `rad`).
    pub coordinate_units: Vec<&'static str>,
    /// The actuators, in numbering order.
    pub actuators: Vec<ActuatorName>,
}

impl Names {
    /// The names of `mechanism`.
    pub fn of(mechanism: &Mechanism) -> Self {
        let units = actuator_units(mechanism);
        let actuators = mechanism
            .actuators
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let drives = match a.driven {
                    Driven::Limb(l) => mechanism.limbs.get(l).map(|l| l.name.clone()),
                    Driven::Dyad(d) => mechanism.dyads.get(d).map(|d| d.name.clone()),
                    Driven::Coordinate(c) => mechanism.coordinates.get(c).map(|c| c.name.clone()),
                };
                let (length_unit, force_unit) = units.get(i).copied().unwrap_or(("m", "N"));
                ActuatorName {
                    number: a.number,
                    name: a.name.clone(),
                    drives: drives.unwrap_or_else(|| a.name.clone()),
                    length_unit,
                    force_unit,
                    redundant: a.role == Role::Force,
                }
            })
            .collect();
        Self {
            mechanism: mechanism.name.clone(),
            coordinates: mechanism
                .coordinates
                .iter()
                .map(|c| c.name.clone())
                .collect(),
            coordinate_units: coordinate_units(mechanism),
            actuators,
        }
    }

    /// Actuator `i`'s label (0-based), `#i+1` for an index the mechanism does not have.
    pub fn actuator(&self, i: usize) -> String {
        self.actuators
            .get(i)
            .map_or_else(|| format!("#{}", i + 1), ActuatorName::label)
    }

    /// Actuator `i`'s CSV column for `prefix`.
    pub fn actuator_column(&self, prefix: &str, i: usize) -> String {
        self.actuators
            .get(i)
            .map_or_else(|| format!("{prefix}{}", i + 1), |a| a.column(prefix))
    }

    /// Coordinate `i`'s name (0-based), `q{i+1}` for one the mechanism does not have.
    pub fn coordinate(&self, i: usize) -> String {
        self.coordinates
            .get(i)
            .cloned()
            .unwrap_or_else(|| format!("q{}", i + 1))
    }

    /// The redundant (force-controlled) drives: `redundant drives #6 l1, #7 l2`, or
    /// `redundant drive #4 leg4`.
    pub fn redundant_drives(&self) -> String {
        let labels: Vec<String> = self
            .actuators
            .iter()
            .filter(|a| a.redundant)
            .map(ActuatorName::label)
            .collect();
        match labels.len() {
            0 => "no redundant drive".into(),
            1 => format!("redundant drive {}", labels.join("")),
            _ => format!("redundant drives {}", labels.join(", ")),
        }
    }

    /// The unit of a quantity of the actuators `indices` (0-based), from each one's unit
    /// (`unit`): `N` when all share one, else the most common and the exceptions by name,
    /// `N; #5 theta in N·m`.
    pub fn unit_of(
        &self,
        indices: &[usize],
        unit: impl Fn(&ActuatorName) -> &'static str,
    ) -> String {
        let members: Vec<&ActuatorName> = indices
            .iter()
            .filter_map(|&i| self.actuators.get(i))
            .collect();
        let mut counts: Vec<(&'static str, usize)> = Vec::new();
        for a in &members {
            let u = unit(a);
            match counts.iter_mut().find(|(k, _)| *k == u) {
                Some((_, n)) => *n += 1,
                None => counts.push((u, 1)),
            }
        }
        let Some(&(common, _)) = counts.iter().max_by_key(|(_, n)| *n) else {
            return "N".into();
        };
        let exceptions: Vec<String> = members
            .iter()
            .filter(|a| unit(a) != common)
            .map(|a| format!("{} in {}", a.label(), unit(a)))
            .collect();
        if exceptions.is_empty() {
            common.to_string()
        } else {
            format!("{common}; {}", exceptions.join(", "))
        }
    }

    /// The force unit of the actuators `indices`.
    pub fn force_unit(&self, indices: &[usize]) -> String {
        self.unit_of(indices, |a| a.force_unit)
    }

    /// The unit of the actuator coordinates `indices`.
    pub fn length_unit(&self, indices: &[usize]) -> String {
        self.unit_of(indices, |a| a.length_unit)
    }

    /// Every actuator's index.
    pub fn all(&self) -> Vec<usize> {
        (0..self.actuators.len()).collect()
    }

    /// The indices of the redundant (force-controlled) drives.
    pub fn redundant(&self) -> Vec<usize> {
        self.actuators
            .iter()
            .enumerate()
            .filter(|(_, a)| a.redundant)
            .map(|(i, _)| i)
            .collect()
    }

    /// `(x = 0, z = 0.01, phi = 0)`: a configuration by coordinate name.
    pub fn state(&self, q: &[f64]) -> String {
        let items: Vec<String> = q
            .iter()
            .enumerate()
            .map(|(i, v)| format!("{} = {}", self.coordinate(i), short(*v)))
            .collect();
        format!("({})", items.join(", "))
    }
}

/// The unit of each coordinate, from the joint that uses it: `rad` for a rotation, `m`
/// for a translation.
pub fn coordinate_units(mechanism: &Mechanism) -> Vec<&'static str> {
    let mut units = vec!["rad"; mechanism.dof()];
    for joint in &mechanism.joints {
        match &joint.kind {
            // A validated mechanism's coordinates are all below its dof; one that is not
            // keeps its default label.
            JointKind::Prismatic { coordinate, .. } => {
                if let Some(u) = units.get_mut(*coordinate) {
                    *u = "m";
                }
            }
            JointKind::Free { coordinates } => {
                for &c in coordinates.iter().take(3) {
                    if let Some(u) = units.get_mut(c) {
                        *u = "m";
                    }
                }
            }
            JointKind::Revolute { .. } | JointKind::Universal { .. } => {}
        }
    }
    units
}

/// The unit of each actuator's coordinate L and of its force: (`m`, `N`) for a limb or a
/// translation, (`rad`, `N·m`) for a rotation or a dyad's crank.
pub fn actuator_units(mechanism: &Mechanism) -> Vec<(&'static str, &'static str)> {
    let units = coordinate_units(mechanism);
    mechanism
        .actuators
        .iter()
        .map(|a| match a.driven {
            Driven::Coordinate(c) if units.get(c) == Some(&"rad") => ("rad", "N·m"),
            Driven::Dyad(_) => ("rad", "N·m"),
            _ => ("m", "N"),
        })
        .collect()
}

/// A number for a message: 4 significant digits, −0 as 0.
pub fn short(v: f64) -> String {
    let v = v + 0.0;
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let magnitude = v.abs().log10().floor();
    if !(-4.0..6.0).contains(&magnitude) {
        return format!("{v:.3e}");
    }
    let decimals = (3.0 - magnitude).max(0.0) as usize;
    let text = format!("{v:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_robot_by_its_names() {
        let names = Names::of(&crate::reference());
        assert_eq!(names.coordinates, ["beta", "phi", "s", "psi", "theta"]);
        assert_eq!(names.actuator(0), "#1 l3");
        assert_eq!(names.actuator(4), "#5 theta");
        assert_eq!(names.actuator_column("L", 5), "L6_l1");
        assert_eq!(names.redundant_drives(), "redundant drives #6 l1, #7 l2");
        assert_eq!(names.force_unit(&names.all()), "N; #5 theta in N·m");
        assert_eq!(names.length_unit(&names.redundant()), "m");
        assert_eq!(
            names.state(&[0.0, -0.0, 0.31, 1e-7, 2.5]),
            "(beta = 0, phi = 0, s = 0.31, psi = 1.000e-7, theta = 2.5)"
        );
    }

    #[test]
    fn short_numbers() {
        assert_eq!(short(-13088.46), "-13088");
        assert_eq!(short(600.0), "600");
        assert_eq!(short(0.123456), "0.1235");
        assert_eq!(short(1.5e7), "1.500e7");
    }

    #[test]
    fn units_follow_the_joints() {
        let m = crate::reference();
        assert_eq!(coordinate_units(&m), vec!["rad", "rad", "m", "rad", "rad"]);
        let a = actuator_units(&m);
        assert_eq!(a[0], ("m", "N"));
        assert_eq!(a[4], ("rad", "N·m"));
    }
}
