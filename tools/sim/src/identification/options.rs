//! Everything an identification is set up with ([`Options`]): the excitation search, the
//! recording run, the low-pass, the rows and the prior.

use super::excitation::ExcitationOptions;
use crate::scenario::GainRule;

/// Everything an identification run is set up with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// The excitation search.
    pub excitation: ExcitationOptions,
    /// The gains of the force–position hybrid controller that runs the excitation
    /// (synthesised from the spec; `parakin paper` runs it with the paper's). A loop with
    /// too little margin rings in a limit cycle of tens of hertz, and the record then
    /// carries content that no low-pass leaves consistent with the rigid rows.
    pub gains: GainRule,
    /// Control period and sampling interval, s (1 ms).
    pub dt: f64,
    /// RK4 substeps of the plant per period.
    pub substeps: usize,
    /// Start of the run, s (−1: one second on the trajectory before the data).
    pub start: f64,
    /// Length of the recorded data from t = 0, s (16).
    pub duration: f64,
    /// Least cut-off f_c of the low-pass, Hz (see [`cutoff`](super::cutoff)).
    pub cutoff: f64,
    /// Largest cut-off, Hz.
    pub max_cutoff: f64,
    /// Fraction of the commands' variance (below `max_cutoff`) the band of the low-pass
    /// holds before its margin (see [`cutoff`](super::cutoff)).
    pub band_fraction: f64,
    /// Time left out at either end of the window, s.
    pub edge: f64,
    /// Interval between regression rows, s.
    pub row_step: f64,
    /// Sensor noise and encoder quantisation (off: exact sensors).
    pub noise: bool,
    /// Seed of the sensor noise.
    pub seed: u64,
    /// Smoothing velocity of the Coulomb friction in the model, rad/s (the plant's).
    pub coulomb_velocity: f64,
    /// Random states for the base parameters.
    pub layout_states: usize,
    /// Instants at which any drive's motor turns slower than this (rad/s) are left out
    /// (0, the default: keep every instant). The Coulomb column is the low-passed tanh of
    /// the sampled velocity ([`EstimatedMotion::coulomb`](super::EstimatedMotion::coulomb)),
    /// so a reversal needs no special care; an absolute threshold, 3 rad/s before, left out
    /// 95 % of the instants of a geared machine (its motors turn slowly through the gear,
    /// and any one of them reversing excluded the instant), and the reference robot's
    /// figures are the same without it.
    pub reversal_velocity: f64,
    /// ρ of the spec's values as the identification's prior: each base parameter's
    /// standard deviation a priori as a fraction of its spec value (1: the spec knows each
    /// to its own size; 0: no prior, the plain least squares). See `with_prior_rows`.
    pub prior_relative: f64,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            excitation: ExcitationOptions::default(),
            gains: GainRule::Synthesised,
            dt: 1e-3,
            substeps: 10,
            start: -1.0,
            duration: 16.0,
            cutoff: 4.0,
            max_cutoff: 50.0,
            band_fraction: 0.99,
            edge: 0.5,
            row_step: 0.01,
            noise: true,
            seed: 7,
            coulomb_velocity: 0.1,
            layout_states: 64,
            reversal_velocity: 0.0,
            prior_relative: 1.0,
        }
    }
}
