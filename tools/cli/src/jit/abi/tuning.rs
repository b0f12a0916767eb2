//! `parakin tune`'s synthesis across the interface: [`Tuning`], computed by the same
//! function on built-in kernels (in `parakin`) and on a spec's specialised ones (in its
//! library), and its encoding.

use super::codec::{Decoder, Encoder, control, get_control, get_role, role};
use parakin_kernel::Mechanism;
use parakin_runtime::tuning::margins::Margins;
use parakin_runtime::tuning::plant::DrivePlant;
use parakin_runtime::tuning::{self, AxisTuning, Bandwidths, LoopMargins};
use parakin_runtime::{AxisGains, ControlConfig, DriveSet};

/// The gains synthesised from a mechanism's spec for control period `period` and a
/// computation delay of `delay` periods, and the paper's rule's gains beside them.
#[derive(Debug, Clone, PartialEq)]
pub struct Tuning {
    /// `Mechanism::NAME`.
    pub mechanism: String,
    /// The actuators' names, in actuator order.
    pub actuator_names: Vec<String>,
    /// The controllers' settings the synthesis chose (coordination rate and weights).
    pub config: ControlConfig,
    /// What the synthesis found per actuator.
    pub axes: Vec<AxisTuning>,
    /// The paper's rule's gains per actuator (ideal sources with the same inertias).
    pub paper: Vec<AxisGains>,
}

impl Tuning {
    /// The synthesis on `M`'s kernels: its drives, and the inertia reflected along each
    /// actuator at home with the nominal parameters, m_i = 1/(J_r·M⁻¹·J_rᵀ)_ii
    /// ([`tuning::reflected_inertia`]); the paper's defaults for every setting that is not
    /// a gain, with `delay` as the computation delay.
    pub fn of<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
        period: f64,
        delay: f64,
    ) -> Result<Self, String> {
        let drives = DriveSet::<A>::of::<M, N, P>().map_err(|e| e.to_string())?;
        let reflected = tuning::reflected_inertia::<M, N, A, P>(&M::HOME, &M::NOMINAL_PARAMETERS);
        let base = ControlConfig {
            computation_delay: delay,
            ..ControlConfig::paper()
        };
        let synthesis = base.synthesise(&drives, &M::ROLES, &reflected, period);
        let paper = base.paper_gains(&drives, &reflected);
        Ok(Self {
            mechanism: M::NAME.to_string(),
            actuator_names: M::ACTUATOR_NAMES.iter().map(|n| n.to_string()).collect(),
            config: synthesis.config,
            axes: synthesis.axes.to_vec(),
            paper: paper.axes.to_vec(),
        })
    }

    /// The encoded tuning.
    pub fn encode(&self) -> Vec<u8> {
        let Tuning {
            mechanism,
            actuator_names,
            config,
            axes,
            paper,
        } = self;
        let mut e = Encoder::default();
        e.str(mechanism).usize(actuator_names.len());
        for name in actuator_names {
            e.str(name);
        }
        control(&mut e, config);
        e.usize(axes.len());
        for axis in axes {
            axis_tuning(&mut e, axis);
        }
        e.usize(paper.len());
        for gains in paper {
            axis_gains(&mut e, gains);
        }
        e.finish()
    }

    /// The tuning of `bytes`.
    pub fn decode(bytes: &[u8]) -> Result<Self, String> {
        let mut d = Decoder::new(bytes);
        let mechanism = d.string()?;
        let actuator_names = (0..d.len()?)
            .map(|_| d.string())
            .collect::<Result<_, _>>()?;
        let config = get_control(&mut d)?;
        let axes = (0..d.len()?)
            .map(|_| get_axis_tuning(&mut d))
            .collect::<Result<_, _>>()?;
        let paper = (0..d.len()?)
            .map(|_| get_axis_gains(&mut d))
            .collect::<Result<_, _>>()?;
        d.end()?;
        Ok(Self {
            mechanism,
            actuator_names,
            config,
            axes,
            paper,
        })
    }
}

fn axis_tuning(e: &mut Encoder, a: &AxisTuning) {
    let AxisTuning {
        role: r,
        plant,
        reflected_inertia,
        gains,
        bandwidths,
        margins,
    } = *a;
    role(e, r);
    drive_plant(e, &plant);
    e.f64(reflected_inertia);
    axis_gains(e, &gains);
    let Bandwidths {
        velocity,
        position,
        force,
    } = bandwidths;
    e.f64(velocity).f64(position).f64(force);
    loop_margins(e, &margins);
}

fn get_axis_tuning(d: &mut Decoder<'_>) -> Result<AxisTuning, String> {
    Ok(AxisTuning {
        role: get_role(d)?,
        plant: get_drive_plant(d)?,
        reflected_inertia: d.f64()?,
        gains: get_axis_gains(d)?,
        bandwidths: Bandwidths {
            velocity: d.f64()?,
            position: d.f64()?,
            force: d.f64()?,
        },
        margins: get_loop_margins(d)?,
    })
}

fn drive_plant(e: &mut Encoder, p: &DrivePlant) {
    let DrivePlant {
        rotor_inertia,
        viscous,
        load_inertia,
        stiffness,
        damping,
    } = *p;
    e.f64(rotor_inertia)
        .f64(viscous)
        .f64(load_inertia)
        .f64(stiffness)
        .f64(damping);
}

fn get_drive_plant(d: &mut Decoder<'_>) -> Result<DrivePlant, String> {
    Ok(DrivePlant {
        rotor_inertia: d.f64()?,
        viscous: d.f64()?,
        load_inertia: d.f64()?,
        stiffness: d.f64()?,
        damping: d.f64()?,
    })
}

fn axis_gains(e: &mut Encoder, g: &AxisGains) {
    let AxisGains {
        position_kp,
        position_ki,
        velocity_kp,
        velocity_ki,
        velocity_filter,
        servo_damping,
        force_pid,
        force_gain_scale,
        network_gain_max,
        network_force_scale,
        network_error_scale,
        coordination_bound,
    } = *g;
    e.f64(position_kp)
        .f64(position_ki)
        .f64(velocity_kp)
        .f64(velocity_ki)
        .f64(velocity_filter)
        .f64(servo_damping)
        .f64s(&force_pid)
        .f64(force_gain_scale)
        .f64s(&network_gain_max)
        .f64(network_force_scale)
        .f64(network_error_scale)
        .f64(coordination_bound);
}

fn get_axis_gains(d: &mut Decoder<'_>) -> Result<AxisGains, String> {
    Ok(AxisGains {
        position_kp: d.f64()?,
        position_ki: d.f64()?,
        velocity_kp: d.f64()?,
        velocity_ki: d.f64()?,
        velocity_filter: d.f64()?,
        servo_damping: d.f64()?,
        force_pid: d.array()?,
        force_gain_scale: d.f64()?,
        network_gain_max: d.array()?,
        network_force_scale: d.f64()?,
        network_error_scale: d.f64()?,
        coordination_bound: d.f64()?,
    })
}

fn loop_margins(e: &mut Encoder, l: &LoopMargins) {
    let LoopMargins {
        velocity_free,
        velocity_locked,
        position,
        damping,
        force,
    } = *l;
    for m in [velocity_free, velocity_locked, position, damping, force] {
        e.bool(m.is_some());
        if let Some(Margins {
            phase_margin_deg,
            gain_margin_db,
            crossover,
        }) = m
        {
            e.f64(phase_margin_deg).f64(gain_margin_db).f64(crossover);
        }
    }
}

fn get_margins(d: &mut Decoder<'_>) -> Result<Option<Margins>, String> {
    if !d.bool()? {
        return Ok(None);
    }
    Ok(Some(Margins {
        phase_margin_deg: d.f64()?,
        gain_margin_db: d.f64()?,
        crossover: d.f64()?,
    }))
}

fn get_loop_margins(d: &mut Decoder<'_>) -> Result<LoopMargins, String> {
    Ok(LoopMargins {
        velocity_free: get_margins(d)?,
        velocity_locked: get_margins(d)?,
        position: get_margins(d)?,
        damping: get_margins(d)?,
        force: get_margins(d)?,
    })
}
