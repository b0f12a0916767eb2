//! The controller's settings ([`ControlConfig`]). The per-actuator gains come from them
//! by the paper's rule ([`ControlConfig::paper_gains`], in [`super::gains`]) or synthesised
//! from the spec ([`ControlConfig::synthesise`], in [`crate::tuning`]); both build on this
//! module, which knows neither.

/// The controller's settings: the paper's rule's bandwidths and gains (the default,
/// [`ControlConfig::paper`]), the coordination's and the networks' settings. Per-actuator
/// gains come from [`Gains::paper`](super::Gains::paper) of these settings or from
/// [`ControlConfig::synthesise`].
///
/// The paper's rule's tuning procedure (done once, on the nominal scenario with noise on, never against the
/// paper's numbers): the cascades are placed by bandwidth on the motor inertia
/// (K_pv = m·Jm·ω_v with margin m = 2 for the load the motor also carries, K_iv = K_pv·ω_v/5,
/// K_pp = ω_p, K_ip = ω_p²/5), with ω_v = 300 rad/s — below the 1 kHz sampling's
/// ≈ 600 rad/s limit with the half-period lag of the finite-difference velocity — and
/// ω_p = 60 rad/s; the force drives' damping gives ζ = 0.5 to the motor–drivetrain mode
/// (K_d,drive = 2·ζ·ω₀·Jm, ω₀² = K_f·k·r/Jm); the force PID's K_p = 1 doubles the force
/// loop's stiffness, K_i = 20 s⁻¹ removes friction within ≈ 0.1 s; κ settles the
/// coordination in ≈ 100 periods (κ = 0.01), well below the position loops (ω_p = 60 rad/s)
/// through which the redistributed force reaches the measured e_d (κ = 0.2 diverged). The
/// network gains span (0, 2×) the fixed ones.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlConfig {
    /// ω_p, position-loop bandwidth, rad/s (typ. 60).
    pub position_bandwidth: f64,
    /// ω_v, velocity-loop bandwidth, rad/s (typ. 300).
    pub velocity_bandwidth: f64,
    /// m, the margin on the motor inertia for the velocity loop (typ. 2).
    pub inertia_margin: f64,
    /// ζ of the force drives' servo damping (typ. 0.5).
    pub drive_damping_ratio: f64,
    /// K_p of the force PID (N/N, typ. 1).
    pub force_kp: f64,
    /// K_i of the force PID (1/s, typ. 20).
    pub force_ki: f64,
    /// K_d of the force PID (s, typ. 0: the servo damping does that job).
    pub force_kd: f64,
    /// κ, the coordination's integration rate per period (typ. 0.01).
    pub coordination_rate: f64,
    /// μ, the leak of the coordination integrator per period (typ. 1e-3): the current
    /// estimates err by the drives' own friction and inertia, a bias no redistribution can
    /// remove; without a leak the integrator winds up on it.
    pub coordination_leak: f64,
    /// |Δτ_R| ≤ bound (N or N·m, typ. 20).
    pub coordination_bound: f64,
    /// The weight of the redundant drives' corrections in K_sync = (K_cᵀ·W_e·K_c +
    /// W_u)⁻¹·K_cᵀ·W_e. The paper's planner keeps W_u = 1e-3 (nearly all of the position
    /// drives' error on the redundant drives); the synthesised gains take this as w of
    /// W_u = w·diag(K_cᵀ·W_e·K_c) at home
    /// ([`Planner::relative_coordination_weights`](crate::Planner::relative_coordination_weights)):
    /// each redundant drive's correction weighed against its own image in the position
    /// drives, the share 1/(1 + w) of the least-squares correction.
    pub coordination_regularisation: f64,
    /// The computation delay the synthesis's margins include, in control periods (typ. 0:
    /// the command computed from a sample applies from that sample on).
    pub computation_delay: f64,
    /// How Δτ_R follows the position drives' errors (the paper's integration, or tracking
    /// the regularised optimum).
    pub coordination_update: CoordinationUpdate,
    /// Whether the controller's drive model includes the Coulomb friction.
    pub known_friction: bool,
    /// γ, the per-period rate of the coordination's online estimate of the position
    /// drives' Coulomb friction where the model does not know it (0: none, the paper's).
    pub friction_adaptation: f64,
    /// γ_f, the per-period rate of the force drives' friction feed-forward where the model
    /// does not know their Coulomb friction (`friction::CoulombEstimate::cancel`;
    /// 0: none, the paper's).
    pub force_friction_adaptation: f64,
    /// The per-period rate at which the force loop's output, where it follows the
    /// friction's sign, moves into that feed-forward (`force::Branch::transfer_friction`;
    /// only with `force_friction_adaptation`; 0: none, the paper's).
    pub force_friction_transfer: f64,
    /// The force PID's form (the paper's incremental one, or the positional one the
    /// synthesis takes; `force::Branch::force_loop`).
    pub force_pid_form: ForcePidForm,
    /// v_c of the friction model's tanh, rad/s (0.1).
    pub coulomb_velocity: f64,
    /// Network learning rate η (paper: 0.01).
    pub learning_rate: f64,
    /// Network momentum α (paper: 0.9).
    pub momentum: f64,
    /// Seed of the networks' initial weights.
    pub seed: u64,
    /// Upper bounds of the network PID gains (K_p, K_i, K_d).
    pub network_gain_max: [f64; 3],
    /// Scale of the network-PID force inputs (N): F_des/scale, F_meas/scale.
    pub network_force_scale: f64,
    /// Scale of the force errors in the networks' inputs and costs (N).
    pub network_error_scale: f64,
    /// λ_max of the coordination weights.
    pub network_lambda_max: f64,
}

/// The form of the force PID ([`crate::control`]'s force branch): the same PID for
/// constant gains, different sums when the network moves the gains with the error.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForcePidForm {
    /// The paper's: u(k) = u(k−1) + K_p·(e − e₁) + K_i·dt·e + K_d·(e − 2e₁ + e₂)/dt.
    Incremental,
    /// u(k) = K_p·e + K_d·(e − e₁)/dt + I(k), I(k) = I(k−1) + K_i·dt·e: no sum of
    /// K_p(k)·(e_k − e_{k−1}) to drift when K_p follows e.
    Positional,
}

/// How the coordination moves Δτ_R each period ([`crate::control::coordination`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoordinationUpdate {
    /// The paper's: Δτ_R ← (1 − μ)·Δτ_R + κ·λ·K_sync·e_d. Integrating e_d until
    /// K_cᵀ·W_e·e_d = 0 (the leak aside) settles at the unregularised least squares
    /// whatever W_u: all of the position drives' error that K_c can reach goes to the
    /// redundant drives.
    Integrating,
    /// Δτ_R ← Δτ_R + κ·λ·(K_sync·(e_d + K_c·Δτ_R) − Δτ_R): tracks the minimiser of
    /// ‖e₀ − K_c·Δτ_R‖²_{W_e} + ‖Δτ_R‖²_{W_u} for the position drives' uncorrected
    /// error e₀ = e_d + K_c·Δτ_R, so that W_u weighs the redundant drives' share.
    Tracking,
}

impl Default for ControlConfig {
    fn default() -> Self {
        Self {
            position_bandwidth: 60.0,
            velocity_bandwidth: 300.0,
            inertia_margin: 2.0,
            drive_damping_ratio: 0.5,
            force_kp: 1.0,
            force_ki: 20.0,
            force_kd: 0.0,
            coordination_rate: 0.01,
            coordination_leak: 1e-3,
            coordination_bound: 20.0,
            coordination_regularisation: 1e-3,
            computation_delay: 0.0,
            coordination_update: CoordinationUpdate::Integrating,
            known_friction: true,
            friction_adaptation: 0.0,
            force_friction_adaptation: 0.0,
            force_friction_transfer: 0.0,
            force_pid_form: ForcePidForm::Incremental,
            coulomb_velocity: 0.1,
            learning_rate: 0.01,
            momentum: 0.9,
            seed: 2026,
            network_gain_max: [2.0, 40.0, 2e-3],
            network_force_scale: 100.0,
            network_error_scale: 1.0,
            network_lambda_max: 2.0,
        }
    }
}

impl ControlConfig {
    /// The paper's rule's settings (the default), with which `parakin paper` reproduces
    /// the paper's tables.
    pub fn paper() -> Self {
        Self::default()
    }
}
