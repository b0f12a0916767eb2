//! The `[[coordinate]]`s: a name, a home and an optional range.

use crate::raw;
use crate::resolve::draft::DCoordinate;
use crate::resolve::names::{Namespace, named};
use crate::resolve::resolver::Resolver;

impl Resolver<'_, '_> {
    /// The coordinates that resolved, and the namespace of all their names.
    pub(in crate::resolve) fn coordinates(
        &mut self,
        spec: &raw::Spec,
    ) -> (Namespace, Vec<DCoordinate>) {
        let mut coordinate_ns = Namespace::new("coordinate", "coordinates");
        let mut coordinates = Vec::new();
        for (i, c) in spec.coordinate.iter().enumerate() {
            let c = c.get_ref();
            self.declare(&mut coordinate_ns, &c.name, i);
            let home = self.num(&c.home);
            let range = self.interval("range", c.range.as_ref());
            if let (Some(home), Some(range)) = (home, range) {
                coordinates.push(DCoordinate {
                    name: named(&c.name),
                    home,
                    range,
                });
            }
        }
        (coordinate_ns, coordinates)
    }
}
