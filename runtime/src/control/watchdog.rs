//! The watchdog: what a drive controller does when its loops have lost the plant.
//!
//! Each period it looks at every drive: a position drive whose position error exceeds
//! [`GuardConfig::watchdog_tracking`] times its saturating error (the error whose
//! proportional path alone asks for the whole torque, r·τ_max/(K_pv·K_pp)), and any drive
//! whose command is saturated. When either persists for
//! [`GuardConfig::watchdog_periods`] periods in a row, the watchdog trips (once; counted
//! as [`GuardCounts::watchdog`]) and the controller runs the safe law from then on
//! ([`super::strategy::Law::SAFE`]: the position cascades and the planned force
//! feed-forward, with the force loops' outputs and the coordination's correction decaying
//! to zero over [`SAFE_DECAY_PERIODS`] periods) — what the baseline does, which needs no
//! force sensor and no model of the split.

use crate::guard::{GuardConfig, GuardCounts, bump};

/// The time constant of the decay of the corrections under the safe law, in periods.
pub const SAFE_DECAY_PERIODS: f64 = 50.0;

/// The watchdog's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Watchdog<const A: usize> {
    /// Periods in a row each drive has been beyond its bounds.
    strikes: [u32; A],
    /// Whether the watchdog has tripped.
    pub tripped: bool,
}

impl<const A: usize> Watchdog<A> {
    /// Not tripped, no strikes.
    pub fn new() -> Self {
        Self {
            strikes: [0; A],
            tripped: false,
        }
    }

    /// Counts drive `i`'s period: `tracking_error` and `saturating_error` (motor radians;
    /// ∞ for a drive without a position loop) and whether its command saturated.
    pub fn observe(
        &mut self,
        i: usize,
        tracking_error: f64,
        saturating_error: f64,
        saturated: bool,
        guards: &GuardConfig<A>,
    ) {
        let lost = !(tracking_error.abs() <= guards.watchdog_tracking * saturating_error);
        if let Some(s) = self.strikes.get_mut(i) {
            *s = if lost || saturated {
                s.saturating_add(1)
            } else {
                0
            };
        }
    }

    /// Trips when a drive's strikes reached the bound; true in the period it trips.
    pub fn check(&mut self, guards: &GuardConfig<A>, counts: &mut GuardCounts) -> bool {
        if self.tripped {
            return false;
        }
        if self.strikes.iter().any(|&s| s >= guards.watchdog_periods) {
            self.tripped = true;
            bump(&mut counts.watchdog);
            return true;
        }
        false
    }
}
