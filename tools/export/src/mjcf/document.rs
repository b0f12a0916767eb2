//! The document around the body tree: the compiler settings and options, the defaults,
//! the custom metadata (names and ranges in parakin's order), the world body, the connect
//! equalities closing the loops, and a motor per actuator.

use super::plan::Plan;
use crate::{ExportError, XmlWriter, number, numbers};
use parakin_model::Driven;

impl Plan<'_> {
    /// The whole document.
    pub(super) fn write(&self) -> Result<String, ExportError> {
        let m = self.m;
        let o = self.options;
        let mut w = XmlWriter::new();
        w.comment(&format!(
            "{}: {} (exported by parakin; body frames are the model's, tree joint qpos = q, \
             limb slide qpos = limb length)",
            m.name, m.description
        ));
        w.start("mujoco", &[("model", m.name.clone())]);
        w.empty(
            "compiler",
            &[
                ("angle", "radian".to_string()),
                ("inertiafromgeom", "false".to_string()),
                ("autolimits", "true".to_string()),
            ],
        );
        w.start(
            "option",
            &[
                ("timestep", number(o.timestep)),
                ("gravity", numbers(&m.gravity)),
                ("integrator", o.integrator.mjcf_name().to_string()),
                ("solver", "Newton".to_string()),
                ("iterations", "100".to_string()),
                ("tolerance", "1e-12".to_string()),
                ("jacobian", "dense".to_string()),
            ],
        );
        w.empty("flag", &[("contact", "disable".to_string())]);
        w.end();
        w.start("default", &[]);
        w.empty(
            "geom",
            &[
                ("contype", "0".to_string()),
                ("conaffinity", "0".to_string()),
                ("rgba", "0.6 0.65 0.75 1".to_string()),
            ],
        );
        w.empty("site", &[("size", number(0.8 * o.limb_radius))]);
        w.end();
        w.start("custom", &[]);
        w.empty(
            "text",
            &[
                ("name", "parakin:mechanism".to_string()),
                ("data", m.name.clone()),
            ],
        );
        for (i, c) in m.coordinates.iter().enumerate() {
            w.empty(
                "text",
                &[
                    ("name", format!("parakin:coordinate:{i}")),
                    ("data", c.name.clone()),
                ],
            );
        }
        for (i, c) in m.coordinates.iter().enumerate() {
            w.empty(
                "numeric",
                &[
                    ("name", format!("parakin:range:{i}")),
                    ("size", "2".to_string()),
                    ("data", numbers(&c.range)),
                ],
            );
        }
        for (i, l) in m.limbs.iter().enumerate() {
            w.empty(
                "text",
                &[
                    ("name", format!("parakin:limb:{i}")),
                    ("data", l.name.clone()),
                ],
            );
        }
        for (i, d) in m.dyads.iter().enumerate() {
            w.empty(
                "text",
                &[
                    ("name", format!("parakin:dyad:{i}")),
                    ("data", d.name.clone()),
                ],
            );
            let z = d.zero;
            w.empty(
                "numeric",
                &[
                    ("name", format!("parakin:dyad_geometry:{i}")),
                    ("size", "6".to_string()),
                    (
                        "data",
                        numbers(&[d.proximal, d.distal, d.branch.sign(), z[0], z[1], z[2]]),
                    ),
                ],
            );
        }
        for (i, a) in m.actuators.iter().enumerate() {
            w.empty(
                "text",
                &[
                    ("name", format!("parakin:actuator:{i}")),
                    ("data", a.name.clone()),
                ],
            );
        }
        w.end();
        w.start("worldbody", &[]);
        self.sites(&mut w, 0);
        self.children(&mut w, 0)?;
        w.end();
        w.start("equality", &[]);
        for l in &m.limbs {
            w.empty(
                "connect",
                &[
                    ("name", l.name.clone()),
                    ("site1", format!("{}.end", l.name)),
                    ("site2", format!("{}.to", l.name)),
                    ("solref", numbers(&o.solref)),
                    ("solimp", numbers(&o.solimp)),
                ],
            );
        }
        for d in &m.dyads {
            w.empty(
                "connect",
                &[
                    ("name", d.name.clone()),
                    ("site1", format!("{}.end", d.name)),
                    ("site2", format!("{}.to", d.name)),
                    ("solref", numbers(&o.solref)),
                    ("solimp", numbers(&o.solimp)),
                ],
            );
        }
        w.end();
        w.start("actuator", &[]);
        for a in &m.actuators {
            // Plan::new checked what each actuator drives.
            let joint = match a.driven {
                Driven::Limb(l) => m.limbs.get(l).map(|l| format!("{}.slide", l.name)),
                Driven::Dyad(d) => m.dyads.get(d).map(|d| format!("{}.crank", d.name)),
                Driven::Coordinate(c) => m.coordinates.get(c).map(|c| c.name.clone()),
            }
            .ok_or_else(|| {
                ExportError::Invalid(format!(
                    "actuator #{} (`{}`) drives nothing that exists",
                    a.number, a.name
                ))
            })?;
            w.empty(
                "motor",
                &[
                    ("name", a.name.clone()),
                    ("joint", joint),
                    ("gear", "1".to_string()),
                ],
            );
        }
        w.end();
        w.end();
        w.finish()
    }
}
