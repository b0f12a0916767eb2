//! Gains synthesised from the spec, and the stability margins of every drive's sampled
//! loops.
//!
//! [`synthesise`] takes each actuator's drive, its role and the mechanism's inertia seen
//! along it at home ([`reflected_inertia`]: m_i = 1/(J_r·M⁻¹·J_rᵀ)_ii), builds the
//! linearised two-mass plant of [`plant`], and places every loop by a rule, checking each
//! candidate's margins on the sampled loop of [`response`] with [`margins`](mod@margins): the hold's
//! half period and the finite-difference velocity's half period, which make the loop's one
//! period of delay, plus [`ControlConfig::computation_delay`] periods of computation
//! (0 where the command computed from a sample is applied from that sample on, as the
//! simulated plant takes it; 1 for a drive that computes during the period). No constant of any mechanism enters;
//! the constants below are the rules' own.
//!
//! **Velocity loop** (position drives). The symmetric optimum on the inertia the loop
//! accelerates, J = J₁ + J₂ (rotor plus reflected load): K_pv = J·ω_v, K_iv = K_pv·ω_v/a²,
//! a = [`SYMMETRY`] (T_i = a²/ω_v; MathWorks `mcb.calcFOCGains`, TI InstaSPIN SPRUHJ1).
//! ω_v is the largest bandwidth at most ω₀/[`RESONANCE_SEPARATION`] and
//! [`DELAY_BANDWIDTH`]/T, in steps of ×[`SEARCH_STEP`], whose loop meets the design margins
//! [`PHASE_MARGIN_DEG`] and [`GAIN_MARGIN_DB`] with the load free and locked. Drive makers
//! keep the velocity loop 2–3× below the first drivetrain resonance (Beckhoff AX5000) for
//! a load comparable to the rotor; how far below it must stay depends on how strongly
//! the load couples (a load much lighter than the rotor, J₂ ≪ J₁, moves the motor's
//! resonance and antiresonance close together and barely shows in its loop), so the
//! separation here is a bound and the margins on both loads decide. Above the
//! antiresonance √(K/J₂) the motor's velocity feedback sees the rotor alone, so a heavy
//! load (J₂ ≫ J₁) leaves the loop a gain of (J₁ + J₂)/J₁·ω_v/ω near the Nyquist
//! frequency: the search is made both with the raw velocity and with it low-passed at
//! ω_lp = [`FILTER_SEPARATION`]·ω_v (which costs ≈ atan(1/4) = 14° of phase at ω_v), and
//! the larger ω_v is kept.
//!
//! **Position loop.** P + I on the closed velocity loop: K_pp = ω_p, K_ip = ω_p²/a², with
//! ω_p at most ω_v/a² (the cascade's separation) and lowered until the loop meets the
//! margins.
//!
//! **Force drives.** The servo damping K_d = 2·ζ·ω₀,locked·J₁ − c of the motor–drivetrain
//! mode against the held mechanism (ζ = [`DAMPING_RATIO`]), lowered by ×[`DAMPING_STEP`]
//! (to 0 where the period's delay turns it into negative damping, as on a stiff gear whose
//! mode lies near the Nyquist frequency) until the damping loop meets the margins. The
//! force loop is an integral on the force error added to the force set-point:
//! u_k = u_{k−1} + K_i·T·e_k, whose plant, the force per unit set-point, has unit gain
//! below the drivetrain mode whatever the stiffness, so its crossover is K_i = ω_f
//! independently of the stiffness (Keemink et al., IJRR 2018, guideline: the force loop's
//! bandwidth a design number, not a consequence of the hardware's). The force acts on the
//! mechanism held by the position drives, whose servo stiffness holds only below their
//! bandwidth, so ω_f is at most the slowest position loop's ω_p over a² (and the drive's
//! own velocity-loop bandwidth by the rule above over a²), lowered until the loop meets
//! the margins. K_p = [`FORCE_KP`], lowered by ×[`DAMPING_STEP`] until the loop meets the
//! margins with it and with twice it (the network PID's range: K_p ∈ (0, 2·K_p),
//! K_i ∈ (0, ω_f)).
//!
//! **Coordination.** The integration rate κ = T·min(ω_p, ω_f)/a², below the slowest
//! position loop, through which a redistribution reaches the measured drive errors, and
//! the slowest force loop, which carries it out; the
//! correction's bound a quarter of each redundant drive's limit. The correction tracks the
//! regularised optimum ([`CoordinationUpdate::Tracking`]) rather than integrating e_d, whose
//! fixed point is the unregularised least squares whatever W_u and puts everything K_c
//! reaches on the redundant drives (see [`crate::control::coordination`]). Each redundant
//! drive's correction is weighed against its own image in the position drives, W_u =
//! w·diag(K_cᵀ·W_e·K_c) at home with w = [`COORDINATION_WEIGHT`]
//! ([`crate::Planner::relative_coordination_weights`]): for one redundant drive, K_sync·e₀
//! is the share 1/(1 + w) of the least-squares correction kᵀ·W_e·e₀/(kᵀ·W_e·k), a third,
//! whatever the units of its force and however strongly K_c couples it. The least-squares
//! split (w → 0) gives the smallest all-drive error, and puts the position drives' excess on
//! the redundant drives in the proportion the geometry allows; w = 2 leans towards the
//! redundant drives, which the plan sized for less.
//! The position drives' Coulomb friction, where the drive model does not know it, is
//! estimated online from the jumps it leaves in e_d at velocity reversals
//! ([`FRICTION_ADAPTATION`]), since it is in the current estimate but not in the limb
//! force, and no redistribution can remove it. The force drives' own unknown Coulomb
//! friction, a step of 2·F_c at each reversal that the force loop's integral removes only
//! at ω_f, is fed forward from an estimate that the jumps of the force error drive to
//! zero ([`FORCE_FRICTION_ADAPTATION`]), and into which the part of the force loop's output
//! that persists while the motor turns one way is moved ([`FRICTION_TRANSFER_SEPARATION`]):
//! a drive that reverses twice in a run has learnt its friction before the first reversal.
//!
//! Measured on the machines of `model/specs` in `mismatch` (docs/control.md, `parakin simulate
//! --scenario mismatch`; redundant drives' peak / all drives' peak, of the baseline's):
//! with the paper's integrating update and an absolute W_u = 10·W_e the all-drive peak
//! stayed at 83–95 % on the single-redundant machines, the redundant drive at 69–206 %;
//! tracking with W_u = W_e brings the all-drive error to the least-squares floor (63 %/70 %
//! of peak/RMS on the Delta) with the redundant drive at 131–317 %. With the force drives'
//! friction transfer, on the reference robot, the Delta and the Tricept: absolute W_u =
//! 2·W_e 178/35, 236/61, 144/94 %; 4·W_e 152/45, 176/69, 96/93 %; 8·W_e 120/56, 120/76,
//! 63/93 % (the Delta's all-drive RMS 82 %, its floor 70 %), no one absolute weight meeting
//! both targets on all three. Relative, W_u = w·diag(K_cᵀ·W_e·K_c) at the trajectory's
//! start, over the six machines other than the five-bar (whose baseline F_R is too small
//! to compare): w = 1
//! 99–214 % with the all-drive peak at 52–103 %, w = 2 76–144 % with 49–94 %, w = 3 63–114 %
//! with 53–94 % (the Delta's all-drive RMS 74, 80, 84 %). At home with w = 2 (the
//! synthesis): 73–145 % with 50–94 %, the Delta's all-drive RMS 80 % (with the positional
//! force PID since, 72–145 %).

pub mod complex;
pub mod margins;
pub mod plant;
pub mod response;

use crate::control::{AxisGains, ControlConfig, CoordinationUpdate, ForcePidForm, Gains};
use crate::drive::DriveSet;
use margins::{Margins, margins};
use parakin_distribution::linalg::Cholesky;
use parakin_kernel::{Mechanism, Role};
use plant::{DrivePlant, Load};
use response::{CascadeGains, Sampling};

/// a of the symmetric optimum (T_i = a²/ω).
pub const SYMMETRY: f64 = 2.0;
/// The velocity loop stays at least this factor below the drivetrain mode (the margins
/// then decide how much further).
pub const RESONANCE_SEPARATION: f64 = 1.25;
/// The velocity loop's upper bound from sampling: this over T (rad/s).
pub const DELAY_BANDWIDTH: f64 = 0.5;
/// w of the synthesised coordination, W_u = w·diag(K_cᵀ·W_e·K_c) at home: each redundant
/// drive's correction takes a third of the least-squares correction it could give.
pub const COORDINATION_WEIGHT: f64 = 2.0;
/// γ of the position drives' online Coulomb friction estimate (per period; see
/// [`crate::control::coordination`]): converges within a few reversals.
pub const FRICTION_ADAPTATION: f64 = 0.1;
/// γ_f of the force drives' friction feed-forward (per period): a reversal moves ĉ by
/// γ_f·g·Σ(Δs)²·(c − ĉ) with Σ(Δs)² ≈ 2²/(1 − 0.95²) ≈ 40 over the high-pass window and the
/// force loop's immediate gain g ≤ 1 on the jump, so 0.02 closes at most 80 % of the gap
/// per reversal: converging in a few, never overshooting.
pub const FORCE_FRICTION_ADAPTATION: f64 = 0.02;
/// The force drives' friction transfer ([`crate::control::ControlConfig::force_friction_transfer`])
/// runs this factor slower than the slowest force loop settles (a²/ω_f): rate
/// T·ω_f/(a²·4), a time constant of 4·a²/ω_f (1.25 s at the reference robot's ω_f =
/// 12.8 rad/s), so it takes the part of the loop's output that persists between reversals,
/// not its transients.
pub const FRICTION_TRANSFER_SEPARATION: f64 = 4.0;
/// The velocity feedback's low-pass corner, where it is used, over ω_v.
pub const FILTER_SEPARATION: f64 = 4.0;
/// The phase margin every synthesised loop is placed for (degrees); the requirement is 45°.
pub const PHASE_MARGIN_DEG: f64 = 50.0;
/// The gain margin every synthesised loop is placed for (dB); the requirement is 6 dB.
pub const GAIN_MARGIN_DB: f64 = 8.0;
/// The ratio between successive bandwidths tried.
pub const SEARCH_STEP: f64 = 0.95;
/// Candidates tried before a loop is left at its lowest one (0.95⁹⁰ ≈ 1 %).
pub const SEARCH_STEPS: usize = 90;
/// K_p of the force PID, lowered where the margins need it: a proportional force gain of 1
/// halves the peak a step disturbance (the Coulomb friction at a reversal) leaves, which
/// the integral then removes at ω_f.
pub const FORCE_KP: f64 = 1.0;
/// ζ the force drives' servo damping is placed for.
pub const DAMPING_RATIO: f64 = 0.5;
/// The ratio between successive servo dampings tried (then 0).
pub const DAMPING_STEP: f64 = 0.8;

/// The margins of each of one actuator's loops (`None`: the actuator has no such loop).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopMargins {
    /// The velocity loop with the load free.
    pub velocity_free: Option<Margins>,
    /// The velocity loop with the load locked.
    pub velocity_locked: Option<Margins>,
    /// The position loop.
    pub position: Option<Margins>,
    /// A force drive's servo damping.
    pub damping: Option<Margins>,
    /// A force drive's force loop.
    pub force: Option<Margins>,
}

impl LoopMargins {
    /// The loops by name.
    pub fn entries(&self) -> [(&'static str, Option<Margins>); 5] {
        [
            ("velocity_free", self.velocity_free),
            ("velocity_locked", self.velocity_locked),
            ("position", self.position),
            ("damping", self.damping),
            ("force", self.force),
        ]
    }

    /// The smallest margins over the loops ([`Margins::NONE`] without a loop).
    pub fn worst(&self) -> Margins {
        self.entries()
            .iter()
            .filter_map(|(_, m)| *m)
            .fold(Margins::NONE, Margins::worst)
    }
}

/// What the synthesis found for one actuator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisTuning {
    /// The actuator's role.
    pub role: Role,
    /// The linearised plant of its loops.
    pub plant: DrivePlant,
    /// The mechanism's inertia along the actuator at home, m_i (kg or kg·m²).
    pub reflected_inertia: f64,
    /// The gains.
    pub gains: AxisGains,
    /// ω_v, ω_p and ω_f (rad/s; 0 where the actuator has no such loop).
    pub bandwidths: Bandwidths,
    /// The margins of its loops with these gains.
    pub margins: LoopMargins,
}

/// The bandwidths a synthesis placed (rad/s; 0 where the loop is absent).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bandwidths {
    /// ω_v.
    pub velocity: f64,
    /// ω_p.
    pub position: f64,
    /// ω_f.
    pub force: f64,
}

/// A synthesis: the controller settings, the gains and what each actuator got.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Synthesis<const A: usize> {
    /// The settings that are not per actuator (coordination rate and weights, networks).
    pub config: ControlConfig,
    /// The gains.
    pub gains: Gains<A>,
    /// Per actuator.
    pub axes: [AxisTuning; A],
}

/// The mechanism's inertia seen along each actuator at `q` with parameters `parameters`,
/// m_i = 1/(J_r·M⁻¹·J_rᵀ)_ii (kg, or kg·m² for a rotary actuator): the load a loop on
/// actuator i alone moves. 0 where M is not positive definite or the row of J_r is zero.
pub fn reflected_inertia<M, const N: usize, const A: usize, const P: usize>(
    q: &[f64; N],
    parameters: &[f64; P],
) -> [f64; A]
where
    M: Mechanism<N, A, P>,
{
    let mut mass = [[0.0; N]; N];
    M::mass_matrix(q, parameters, &mut mass);
    let mut jacobian = [[0.0; N]; A];
    M::actuator_jacobian(q, &mut jacobian);
    let Ok(mass) = Cholesky::factor(mass) else {
        return [0.0; A];
    };
    jacobian.map(|row| {
        let mut x = row;
        mass.solve_in_place(&mut x);
        let mobility: f64 = row.iter().zip(&x).map(|(a, b)| a * b).sum();
        if mobility > 0.0 && mobility.is_finite() {
            1.0 / mobility
        } else {
            0.0
        }
    })
}

/// The linearised plant of actuator `i` of `drives` with the mechanism's inertia `m`
/// along it.
pub fn drive_plant<const A: usize>(drives: &DriveSet<A>, i: usize, m: f64) -> DrivePlant {
    match drives.model(i) {
        Some(d) => {
            let (r, kf) = (d.output_per_motor_radian, d.torque_per_force);
            DrivePlant {
                rotor_inertia: d.drive.rotor_inertia,
                viscous: d.drive.viscous_damping,
                load_inertia: r * kf * m,
                stiffness: kf * d.drive.stiffness * r,
                damping: kf * d.drive.damping * r,
            }
        }
        None => DrivePlant {
            rotor_inertia: m,
            viscous: 0.0,
            load_inertia: 0.0,
            stiffness: f64::INFINITY,
            damping: 0.0,
        },
    }
}

/// The largest of `upper`·SEARCH_STEPᵏ (k < SEARCH_STEPS) for which `ok` holds, or the
/// smallest tried.
fn largest_meeting(upper: f64, ok: impl Fn(f64) -> bool) -> f64 {
    let mut omega = upper;
    for _ in 0..SEARCH_STEPS {
        if ok(omega) {
            return omega;
        }
        omega *= SEARCH_STEP;
    }
    omega / SEARCH_STEP
}

fn velocity_gains(plant: &DrivePlant, omega_v: f64, filtered: bool) -> CascadeGains {
    let kpv = plant.total_inertia() * omega_v;
    CascadeGains {
        position_kp: 0.0,
        position_ki: 0.0,
        velocity_kp: kpv,
        velocity_ki: kpv * omega_v / (SYMMETRY * SYMMETRY),
        velocity_filter: if filtered {
            FILTER_SEPARATION * omega_v
        } else {
            f64::INFINITY
        },
    }
}

/// The velocity loop's margins, the worse of the free and the locked load (`None` for
/// the locked one of an ideal source, which has no drivetrain).
fn velocity_margins(
    plant: &DrivePlant,
    gains: &CascadeGains,
    sampling: &Sampling,
) -> (Margins, Option<Margins>) {
    let free = margins(sampling.period, |w| {
        response::velocity_loop(plant, gains, Load::Free, sampling, w)
    });
    let locked = plant.driven().then(|| {
        margins(sampling.period, |w| {
            response::velocity_loop(plant, gains, Load::Locked, sampling, w)
        })
    });
    (free, locked)
}

fn meets(m: Margins) -> bool {
    m.meet(PHASE_MARGIN_DEG, GAIN_MARGIN_DB)
}

/// ω_v by the velocity rule for `plant`, and whether its feedback is low-passed: the
/// larger bandwidth of the two.
fn velocity_bandwidth(plant: &DrivePlant, sampling: &Sampling) -> (f64, bool) {
    let upper =
        (plant.drivetrain_mode() / RESONANCE_SEPARATION).min(DELAY_BANDWIDTH / sampling.period);
    let search = |filtered: bool| {
        largest_meeting(upper, |w| {
            let gains = velocity_gains(plant, w, filtered);
            let (free, locked) = velocity_margins(plant, &gains, sampling);
            meets(free) && locked.is_none_or(meets)
        })
    };
    let (plain, filtered) = (search(false), search(true));
    if filtered > plain {
        (filtered, true)
    } else {
        (plain, false)
    }
}

/// A position drive's cascade by the rules of the module.
fn position_axis(
    plant: &DrivePlant,
    sampling: &Sampling,
) -> (CascadeGains, Bandwidths, LoopMargins) {
    let (omega_v, filtered) = velocity_bandwidth(plant, sampling);
    let inner = velocity_gains(plant, omega_v, filtered);
    let with_position = |w: f64| CascadeGains {
        position_kp: w,
        position_ki: w * w / (SYMMETRY * SYMMETRY),
        ..inner
    };
    let position_margins = |g: &CascadeGains| {
        margins(sampling.period, |w| {
            response::position_loop(plant, g, sampling, w)
        })
    };
    let omega_p = largest_meeting(omega_v / (SYMMETRY * SYMMETRY), |w| {
        meets(position_margins(&with_position(w)))
    });
    let gains = with_position(omega_p);
    let (free, locked) = velocity_margins(plant, &gains, sampling);
    let loops = LoopMargins {
        velocity_free: Some(free),
        velocity_locked: locked,
        position: Some(position_margins(&gains)),
        damping: None,
        force: None,
    };
    let bandwidths = Bandwidths {
        velocity: omega_v,
        position: omega_p,
        force: 0.0,
    };
    (gains, bandwidths, loops)
}

/// A force drive's servo damping and force loop by the rules of the module.
fn force_axis(
    plant: &DrivePlant,
    sampling: &Sampling,
    slowest_position: f64,
) -> (f64, (f64, f64), Bandwidths, LoopMargins) {
    let damping_margins = |kd: f64| {
        margins(sampling.period, |w| {
            response::damping_loop(plant, kd, sampling, w)
        })
    };
    let target = 2.0 * DAMPING_RATIO * plant.locked_mode() * plant.rotor_inertia - plant.damping;
    let mut damping = 0.0;
    let mut candidate = target;
    for _ in 0..=20 {
        if candidate > 0.0 && meets(damping_margins(candidate)) {
            damping = candidate;
            break;
        }
        candidate *= DAMPING_STEP;
    }
    let force_margins = |kp: f64, ki: f64| {
        margins(sampling.period, |w| {
            response::force_loop(plant, [kp, ki, 0.0], 1.0, damping, sampling, w)
        })
    };
    // Below the drive's own servo bandwidth, and below the position loops whose servo
    // stiffness holds the mechanism the force acts on.
    let upper = velocity_bandwidth(plant, sampling).0.min(slowest_position) / (SYMMETRY * SYMMETRY);
    let omega_f = largest_meeting(upper, |w| meets(force_margins(0.0, w)));
    // The proportional gain, with room for the network's gains up to twice it.
    let mut kp = 0.0;
    let mut candidate = FORCE_KP;
    for _ in 0..=20 {
        if meets(force_margins(2.0 * candidate, omega_f))
            && meets(force_margins(candidate, omega_f))
        {
            kp = candidate;
            break;
        }
        candidate *= DAMPING_STEP;
    }
    let loops = LoopMargins {
        velocity_free: None,
        velocity_locked: None,
        position: None,
        damping: (damping > 0.0).then(|| damping_margins(damping)),
        force: Some(force_margins(kp, omega_f)),
    };
    let bandwidths = Bandwidths {
        velocity: 0.0,
        position: 0.0,
        force: omega_f,
    };
    (damping, (kp, omega_f), bandwidths, loops)
}

/// The margins of `gains` on `plant` (an actuator of role `role`): what
/// [`synthesise`] reports, for any gains (the paper's, say).
pub fn loop_margins(
    plant: &DrivePlant,
    role: Role,
    gains: &AxisGains,
    sampling: &Sampling,
) -> LoopMargins {
    let period = sampling.period;
    match role {
        Role::Position => {
            let cascade = CascadeGains {
                position_kp: gains.position_kp,
                position_ki: gains.position_ki,
                velocity_kp: gains.velocity_kp,
                velocity_ki: gains.velocity_ki,
                velocity_filter: gains.velocity_filter,
            };
            let (free, locked) = velocity_margins(plant, &cascade, sampling);
            LoopMargins {
                velocity_free: Some(free),
                velocity_locked: locked,
                position: Some(margins(period, |w| {
                    response::position_loop(plant, &cascade, sampling, w)
                })),
                damping: None,
                force: None,
            }
        }
        Role::Force => {
            let force_on = plant.driven() && gains.force_gain_scale > 0.0;
            LoopMargins {
                velocity_free: None,
                velocity_locked: None,
                position: None,
                damping: (gains.servo_damping > 0.0).then(|| {
                    margins(period, |w| {
                        response::damping_loop(plant, gains.servo_damping, sampling, w)
                    })
                }),
                force: force_on.then(|| {
                    margins(period, |w| {
                        response::force_loop(
                            plant,
                            gains.force_pid,
                            gains.force_gain_scale,
                            gains.servo_damping,
                            sampling,
                            w,
                        )
                    })
                }),
            }
        }
    }
}

impl ControlConfig {
    /// Gains synthesised from the spec for `drives` with roles `roles`, the mechanism's
    /// inertia `reflected_inertia` along each actuator at home
    /// ([`reflected_inertia`]) and the control period `period` (s): the rules of
    /// this module ([`synthesise`]), with `self`'s network and friction settings.
    pub fn synthesise<const A: usize>(
        &self,
        drives: &DriveSet<A>,
        roles: &[Role; A],
        reflected_inertia: &[f64; A],
        period: f64,
    ) -> Synthesis<A> {
        synthesise(self, drives, roles, reflected_inertia, period)
    }
}

/// Gains for `drives` with roles `roles`, the mechanism's inertia `reflected_inertia`
/// along each actuator at home ([`reflected_inertia`]) and control period `period` (s),
/// with `base`'s computation delay ([`ControlConfig::computation_delay`]), by the rules of
/// the module; the non-gain settings are `base`'s (the networks' learning rate, momentum,
/// seed, the friction knowledge), with the coordination's rate and weights replaced by the
/// rules'.
pub fn synthesise<const A: usize>(
    base: &ControlConfig,
    drives: &DriveSet<A>,
    roles: &[Role; A],
    reflected_inertia: &[f64; A],
    period: f64,
) -> Synthesis<A> {
    let sampling = Sampling {
        period,
        delay: base.computation_delay,
    };
    let mut axes = [AxisTuning {
        role: Role::Position,
        plant: drive_plant(drives, 0, 0.0),
        reflected_inertia: 0.0,
        gains: AxisGains::ZERO,
        bandwidths: Bandwidths {
            velocity: 0.0,
            position: 0.0,
            force: 0.0,
        },
        margins: LoopMargins {
            velocity_free: None,
            velocity_locked: None,
            position: None,
            damping: None,
            force: None,
        },
    }; A];
    let limits = drives.limits();
    // The position drives first: the slowest of their position loops bounds the force
    // loops and the coordination.
    let position_axes: [Option<(CascadeGains, Bandwidths, LoopMargins)>; A] =
        core::array::from_fn(|i| {
            let role = roles.get(i).copied().unwrap_or(Role::Position);
            let m = reflected_inertia.get(i).copied().unwrap_or(0.0);
            (role == Role::Position).then(|| position_axis(&drive_plant(drives, i, m), &sampling))
        });
    let slowest_position = position_axes
        .iter()
        .flatten()
        .fold(f64::INFINITY, |w, (_, b, _)| w.min(b.position));
    let mut slowest_force = f64::INFINITY;
    for (i, (axis, ((&role, (&m, &limit)), position))) in axes
        .iter_mut()
        .zip(
            roles
                .iter()
                .zip(reflected_inertia.iter().zip(limits))
                .zip(&position_axes),
        )
        .enumerate()
    {
        let plant = drive_plant(drives, i, m);
        let coordination = AxisGains {
            network_force_scale: limit / 10.0,
            network_error_scale: limit / 1000.0,
            coordination_bound: limit / 4.0,
            ..AxisGains::ZERO
        };
        let (gains, bandwidths, margins) = match (role, position) {
            (Role::Position, Some((g, b, l))) => {
                let gains = AxisGains {
                    position_kp: g.position_kp,
                    position_ki: g.position_ki,
                    velocity_kp: g.velocity_kp,
                    velocity_ki: g.velocity_ki,
                    velocity_filter: g.velocity_filter,
                    ..AxisGains::ZERO
                };
                (gains, *b, *l)
            }
            (Role::Force, _) if plant.driven() => {
                let (damping, (force_kp, omega_f), b, l) =
                    force_axis(&plant, &sampling, slowest_position);
                slowest_force = slowest_force.min(omega_f);
                let gains = AxisGains {
                    servo_damping: damping,
                    force_pid: [force_kp, omega_f, 0.0],
                    force_gain_scale: 1.0,
                    network_gain_max: [2.0 * force_kp, omega_f, 0.0],
                    ..coordination
                };
                (gains, b, l)
            }
            // An ideal source applies its command exactly: no loop to place.
            _ => (
                coordination,
                Bandwidths {
                    velocity: 0.0,
                    position: 0.0,
                    force: 0.0,
                },
                LoopMargins {
                    velocity_free: None,
                    velocity_locked: None,
                    position: None,
                    damping: None,
                    force: None,
                },
            ),
        };
        *axis = AxisTuning {
            role,
            plant,
            reflected_inertia: m,
            gains,
            bandwidths,
            margins,
        };
    }
    // The coordination below the force loops (whose forces it moves) and the position
    // loops (through which a redistribution reaches the measured e_d).
    let slowest = slowest_position.min(slowest_force);
    let rate = if slowest.is_finite() {
        period * slowest / (SYMMETRY * SYMMETRY)
    } else {
        base.coordination_rate
    };
    let config = ControlConfig {
        coordination_rate: rate,
        coordination_regularisation: COORDINATION_WEIGHT,
        coordination_update: CoordinationUpdate::Tracking,
        friction_adaptation: FRICTION_ADAPTATION,
        force_friction_adaptation: FORCE_FRICTION_ADAPTATION,
        force_pid_form: ForcePidForm::Positional,
        force_friction_transfer: if slowest_force.is_finite() {
            period * slowest_force / (SYMMETRY * SYMMETRY * FRICTION_TRANSFER_SEPARATION)
        } else {
            0.0
        },
        ..*base
    };
    Synthesis {
        config,
        gains: Gains {
            axes: axes.map(|a| a.gains),
        },
        axes,
    }
}
