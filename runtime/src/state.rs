//! The desired motion of one control period, and seeded states of a mechanism (the
//! benchmarks' inputs).

use crate::rng::SplitMix64;

/// The state of a trajectory at one instant: coordinates, velocities and accelerations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State<const N: usize> {
    /// Generalised coordinates q.
    pub q: [f64; N],
    /// Generalised velocities q̇.
    pub qd: [f64; N],
    /// Generalised accelerations q̈.
    pub qdd: [f64; N],
}

impl<const N: usize> State<N> {
    /// At rest at `q`: q̇ = q̈ = 0.
    pub const fn at_rest(q: [f64; N]) -> Self {
        Self {
            q,
            qd: [0.0; N],
            qdd: [0.0; N],
        }
    }
}

/// Seeded states of a mechanism, without end: q uniform in the coordinate ranges, q̇ in ±0.5
/// and q̈ in ±1 per component (the benchmarks' and `parakin bench`'s inputs; the same seed
/// gives the same states on every platform). Allocates nothing.
#[derive(Debug, Clone)]
pub struct SeededStates<'a, const N: usize> {
    ranges: &'a [[f64; 2]; N],
    rng: SplitMix64,
}

impl<'a, const N: usize> SeededStates<'a, N> {
    /// The states of a mechanism whose coordinates range over `ranges` (`[lower, upper]`
    /// each), drawn from [`SplitMix64`] seeded with `seed`.
    pub fn new(ranges: &'a [[f64; 2]; N], seed: u64) -> Self {
        Self {
            ranges,
            rng: SplitMix64::new(seed),
        }
    }
}

impl<const N: usize> Iterator for SeededStates<'_, N> {
    type Item = State<N>;

    fn next(&mut self) -> Option<State<N>> {
        let rng = &mut self.rng;
        // `map` calls in index order: one draw per coordinate, q₀ first.
        let q = self.ranges.map(|[lo, hi]| lo + (hi - lo) * rng.uniform());
        let qd = core::array::from_fn(|_| rng.uniform() - 0.5);
        let qdd = core::array::from_fn(|_| 2.0 * rng.uniform() - 1.0);
        Some(State { q, qd, qdd })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeded_states_are_in_range_and_repeat_with_the_seed() {
        let ranges = [[-1.0, 2.0], [0.5, 0.75]];
        let first: [State<2>; 16] = {
            let mut states = SeededStates::new(&ranges, 7);
            core::array::from_fn(|_| states.next().unwrap())
        };
        for s in &first {
            for (q, [lo, hi]) in s.q.iter().zip(ranges) {
                assert!((lo..hi).contains(q), "{q} outside [{lo}, {hi})");
            }
            assert!(s.qd.iter().all(|v| (-0.5..0.5).contains(v)));
            assert!(s.qdd.iter().all(|v| (-1.0..1.0).contains(v)));
        }
        assert!(
            SeededStates::new(&ranges, 7)
                .zip(&first)
                .all(|(a, b)| a == *b)
        );
        assert_ne!(SeededStates::new(&ranges, 8).next(), Some(first[0]));
    }
}
