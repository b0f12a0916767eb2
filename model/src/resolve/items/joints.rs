//! The `[[joint]]`s: a type, the bodies it joins, its points, and the axes and coordinates
//! its type takes (and no others).

use crate::diagnostic::Span;
use crate::raw::{self, SStr, SVec};
use crate::resolve::draft::{DJoint, DJointKind, Ref, Vec3};
use crate::resolve::names::{Namespace, named};
use crate::resolve::resolver::Resolver;

impl Resolver<'_, '_> {
    /// The joints that resolved; `bodies` and `coordinates` are the namespaces they refer to.
    pub(in crate::resolve) fn joints(
        &mut self,
        spec: &raw::Spec,
        body_ns: &Namespace,
        coordinate_ns: &Namespace,
    ) -> Vec<DJoint> {
        let mut joint_ns = Namespace::new("joint", "joints");
        let mut joints = Vec::new();
        for (i, j) in spec.joint.iter().enumerate() {
            let span = j.span();
            let j = j.get_ref();
            self.declare(&mut joint_ns, &j.name, i);
            if let Some(joint) = self.joint(j, span, body_ns, coordinate_ns) {
                joints.push(joint);
            }
        }
        joints
    }

    fn joint(
        &mut self,
        j: &raw::Joint,
        span: Span,
        bodies: &Namespace,
        coordinates: &Namespace,
    ) -> Option<DJoint> {
        #[derive(Clone, Copy, PartialEq)]
        enum Type {
            Revolute,
            Prismatic,
            Universal,
            Free,
        }
        let ty = self.choice(
            "joint type",
            &j.kind,
            &[
                ("revolute", Type::Revolute),
                ("prismatic", Type::Prismatic),
                ("universal", Type::Universal),
                ("free", Type::Free),
            ],
        );
        let parent = self.lookup(bodies, &j.parent);
        let child = self.lookup(bodies, &j.child);
        let parent_point = self.point("parent_point", &j.parent_point);
        let child_point = self.point("child_point", &j.child_point);
        let ty = ty?;
        let type_name = j.kind.get_ref();

        // Fields the type does not use.
        let (wants_axis, wants_axes, wants_coordinate, wants_coordinates) = match ty {
            Type::Revolute | Type::Prismatic => (true, false, true, false),
            Type::Universal => (false, true, false, true),
            Type::Free => (false, false, false, true),
        };
        let present = [
            ("axis", j.axis.as_ref().map(|v| v.span()), wants_axis),
            ("axes", j.axes.as_ref().map(|v| v.span()), wants_axes),
            (
                "coordinate",
                j.coordinate.as_ref().map(|v| v.span()),
                wants_coordinate,
            ),
            (
                "coordinates",
                j.coordinates.as_ref().map(|v| v.span()),
                wants_coordinates,
            ),
        ];
        let mut ok = true;
        for (field, at, wanted) in &present {
            if let (Some(at), false) = (at, wanted) {
                let needs: Vec<&str> = present
                    .iter()
                    .filter(|(_, _, w)| *w)
                    .map(|(f, _, _)| *f)
                    .collect();
                self.diags.error_hint(
                    at.clone(),
                    format!("a {type_name} joint has no `{field}`"),
                    format!("a {type_name} joint takes `{}`", needs.join("` and `")),
                );
                ok = false;
            }
        }
        let missing: Vec<&str> = present
            .iter()
            .filter(|(_, at, wanted)| *wanted && at.is_none())
            .map(|(f, _, _)| *f)
            .collect();
        if !missing.is_empty() {
            self.diags.error(
                span,
                format!(
                    "{type_name} joint `{}` is missing `{}`",
                    j.name.get_ref(),
                    missing.join("` and `")
                ),
            );
            return None;
        }
        if !ok {
            return None;
        }

        let kind = match ty {
            Type::Revolute | Type::Prismatic => {
                let axis = j.axis.as_ref().and_then(|a| self.vec3("axis", a));
                let coordinate = j
                    .coordinate
                    .as_ref()
                    .and_then(|c| self.lookup(coordinates, c));
                let (axis, coordinate) = (axis?, coordinate?);
                if ty == Type::Revolute {
                    DJointKind::Revolute { axis, coordinate }
                } else {
                    DJointKind::Prismatic { axis, coordinate }
                }
            }
            Type::Universal => {
                let axes = j.axes.as_ref().and_then(|a| self.axes(a));
                let coords = j
                    .coordinates
                    .as_ref()
                    .and_then(|c| self.coordinate_list::<2>(c, coordinates));
                DJointKind::Universal {
                    axes: axes?,
                    coordinates: coords?,
                }
            }
            Type::Free => {
                let coords = j
                    .coordinates
                    .as_ref()
                    .and_then(|c| self.coordinate_list::<6>(c, coordinates));
                DJointKind::Free {
                    coordinates: coords?,
                }
            }
        };
        Some(DJoint {
            name: named(&j.name),
            parent: parent?,
            child: child?,
            parent_point: parent_point?,
            child_point: child_point?,
            kind,
        })
    }

    fn axes(&mut self, axes: &toml::Spanned<Vec<SVec>>) -> Option<[Vec3; 2]> {
        match axes.get_ref().as_slice() {
            [a, b] => {
                let a = self.vec3("axes", a);
                let b = self.vec3("axes", b);
                Some([a?, b?])
            }
            other => {
                self.diags.error_hint(
                    axes.span(),
                    format!("`axes` needs 2 axes, found {}", other.len()),
                    "write `axes = [[0, 1, 0], [1, 0, 0]]`",
                );
                None
            }
        }
    }

    fn coordinate_list<const N: usize>(
        &mut self,
        list: &toml::Spanned<Vec<SStr>>,
        coordinates: &Namespace,
    ) -> Option<[Ref; N]> {
        let items = list.get_ref();
        if items.len() != N {
            self.diags.error(
                list.span(),
                format!("`coordinates` needs {N} names, found {}", items.len()),
            );
            return None;
        }
        let refs: Vec<Option<Ref>> = items.iter().map(|c| self.lookup(coordinates, c)).collect();
        let refs: Option<Vec<Ref>> = refs.into_iter().collect();
        refs?.try_into().ok()
    }
}
