//! The flat little-endian form values cross the interface in ([`super`]), every `f64` by
//! its bits: written by an [`Encoder`] and read back in the same order by a [`Decoder`];
//! and the encodings of the values that the interface and its submodules both send, an
//! actuator's role, the controllers' settings, the strategy and the scenario.

use parakin_kernel::Role;
use parakin_runtime::{ControlConfig, CoordinationUpdate, ForcePidForm, Strategy};
use parakin_sim::dense::Matrix;
use parakin_sim::experiment::Scenario;

/// Writes values in the flat form.
#[derive(Debug, Default)]
pub struct Encoder {
    bytes: Vec<u8>,
}

impl Encoder {
    /// The bytes written.
    pub fn finish(self) -> Vec<u8> {
        self.bytes
    }
    /// A `u64`.
    pub fn u64(&mut self, v: u64) -> &mut Self {
        self.bytes.extend_from_slice(&v.to_le_bytes());
        self
    }
    /// A `usize` (as a `u64`).
    pub fn usize(&mut self, v: usize) -> &mut Self {
        self.u64(v as u64)
    }
    /// A `u32`.
    pub fn u32(&mut self, v: u32) -> &mut Self {
        self.u64(u64::from(v))
    }
    /// An `f64`, by its bits.
    pub fn f64(&mut self, v: f64) -> &mut Self {
        self.u64(v.to_bits())
    }
    /// A `bool`.
    pub fn bool(&mut self, v: bool) -> &mut Self {
        self.u64(u64::from(v))
    }
    /// A string.
    pub fn str(&mut self, v: &str) -> &mut Self {
        self.usize(v.len());
        self.bytes.extend_from_slice(v.as_bytes());
        self
    }
    /// A list of `f64`.
    pub fn f64s(&mut self, v: &[f64]) -> &mut Self {
        self.usize(v.len());
        for x in v {
            self.f64(*x);
        }
        self
    }
    /// A list of lists of `f64`.
    pub fn f64s2(&mut self, v: &[Vec<f64>]) -> &mut Self {
        self.usize(v.len());
        for x in v {
            self.f64s(x);
        }
        self
    }
    /// A list of `usize`.
    pub fn usizes(&mut self, v: &[usize]) -> &mut Self {
        self.usize(v.len());
        for x in v {
            self.usize(*x);
        }
        self
    }
    /// A matrix.
    pub fn matrix(&mut self, m: &Matrix) -> &mut Self {
        self.usize(m.nrows()).usize(m.ncols());
        self.f64s(m.as_row_major())
    }
}

/// Reads values of the flat form, in the order they were written.
#[derive(Debug)]
pub struct Decoder<'a> {
    bytes: &'a [u8],
}

impl<'a> Decoder<'a> {
    /// Reads `bytes`.
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes }
    }
    /// An error unless everything was read.
    pub fn end(&self) -> Result<(), String> {
        if self.bytes.is_empty() {
            Ok(())
        } else {
            Err(format!("{} bytes left over", self.bytes.len()))
        }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.bytes.len() < n {
            return Err("the message ends early".into());
        }
        let (head, tail) = self.bytes.split_at(n);
        self.bytes = tail;
        Ok(head)
    }
    /// A `u64`.
    pub fn u64(&mut self) -> Result<u64, String> {
        let b: [u8; 8] = self
            .take(8)?
            .try_into()
            .map_err(|_| "a u64 of 8 bytes".to_string())?;
        Ok(u64::from_le_bytes(b))
    }
    /// A `usize`.
    pub fn usize(&mut self) -> Result<usize, String> {
        usize::try_from(self.u64()?).map_err(|e| e.to_string())
    }
    /// A `u32`.
    pub fn u32(&mut self) -> Result<u32, String> {
        u32::try_from(self.u64()?).map_err(|e| e.to_string())
    }
    /// An `f64`.
    pub fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
    /// A `bool`.
    pub fn bool(&mut self) -> Result<bool, String> {
        match self.u64()? {
            0 => Ok(false),
            1 => Ok(true),
            v => Err(format!("{v} is not a bool")),
        }
    }
    /// A length, checked against what is left (each item at least 8 bytes).
    pub(super) fn len(&mut self) -> Result<usize, String> {
        let n = self.usize()?;
        if n.saturating_mul(8) > self.bytes.len() {
            return Err(format!("a list of {n} items in {} bytes", self.bytes.len()));
        }
        Ok(n)
    }
    /// A string.
    pub fn string(&mut self) -> Result<String, String> {
        let n = self.usize()?;
        let bytes = self.take(n)?;
        String::from_utf8(bytes.to_vec()).map_err(|e| e.to_string())
    }
    /// A list of `f64`.
    pub fn f64s(&mut self) -> Result<Vec<f64>, String> {
        (0..self.len()?).map(|_| self.f64()).collect()
    }
    /// A list of lists of `f64`.
    pub fn f64s2(&mut self) -> Result<Vec<Vec<f64>>, String> {
        (0..self.len()?).map(|_| self.f64s()).collect()
    }
    /// A list of `usize`.
    pub fn usizes(&mut self) -> Result<Vec<usize>, String> {
        (0..self.len()?).map(|_| self.usize()).collect()
    }
    /// A matrix.
    pub fn matrix(&mut self) -> Result<Matrix, String> {
        let (rows, columns) = (self.usize()?, self.usize()?);
        Matrix::from_row_major(rows, columns, self.f64s()?)
            .ok_or_else(|| format!("a {rows} × {columns} matrix of another size"))
    }
    /// An array of `N` `f64`.
    pub(super) fn array<const N: usize>(&mut self) -> Result<[f64; N], String> {
        let v = self.f64s()?;
        v.as_slice()
            .try_into()
            .map_err(|_| format!("{} values where {N} are needed", v.len()))
    }
}

pub(super) fn role(e: &mut Encoder, r: Role) {
    e.u64(match r {
        Role::Position => 0,
        Role::Force => 1,
    });
}

pub(super) fn get_role(d: &mut Decoder<'_>) -> Result<Role, String> {
    match d.u64()? {
        0 => Ok(Role::Position),
        1 => Ok(Role::Force),
        v => Err(format!("unknown role {v}")),
    }
}

pub(super) fn control(e: &mut Encoder, c: &ControlConfig) {
    let ControlConfig {
        position_bandwidth,
        velocity_bandwidth,
        inertia_margin,
        drive_damping_ratio,
        force_kp,
        force_ki,
        force_kd,
        coordination_rate,
        coordination_leak,
        coordination_bound,
        known_friction,
        coulomb_velocity,
        learning_rate,
        momentum,
        seed,
        network_gain_max,
        network_force_scale,
        network_error_scale,
        network_lambda_max,
        coordination_regularisation,
        computation_delay,
        friction_adaptation,
        force_friction_adaptation,
        force_friction_transfer,
        force_pid_form,
        coordination_update,
    } = *c;
    e.f64(position_bandwidth)
        .f64(velocity_bandwidth)
        .f64(inertia_margin)
        .f64(drive_damping_ratio)
        .f64(force_kp)
        .f64(force_ki)
        .f64(force_kd)
        .f64(coordination_rate)
        .f64(coordination_leak)
        .f64(coordination_bound)
        .bool(known_friction)
        .f64(coulomb_velocity)
        .f64(learning_rate)
        .f64(momentum)
        .u64(seed)
        .f64s(&network_gain_max)
        .f64(network_force_scale)
        .f64(network_error_scale)
        .f64(network_lambda_max)
        .f64(coordination_regularisation)
        .f64(computation_delay)
        .f64(friction_adaptation)
        .f64(force_friction_adaptation)
        .f64(force_friction_transfer)
        .bool(force_pid_form == ForcePidForm::Positional)
        .bool(coordination_update == CoordinationUpdate::Tracking);
}

pub(super) fn get_control(d: &mut Decoder<'_>) -> Result<ControlConfig, String> {
    Ok(ControlConfig {
        position_bandwidth: d.f64()?,
        velocity_bandwidth: d.f64()?,
        inertia_margin: d.f64()?,
        drive_damping_ratio: d.f64()?,
        force_kp: d.f64()?,
        force_ki: d.f64()?,
        force_kd: d.f64()?,
        coordination_rate: d.f64()?,
        coordination_leak: d.f64()?,
        coordination_bound: d.f64()?,
        known_friction: d.bool()?,
        coulomb_velocity: d.f64()?,
        learning_rate: d.f64()?,
        momentum: d.f64()?,
        seed: d.u64()?,
        network_gain_max: d.array()?,
        network_force_scale: d.f64()?,
        network_error_scale: d.f64()?,
        network_lambda_max: d.f64()?,
        coordination_regularisation: d.f64()?,
        computation_delay: d.f64()?,
        friction_adaptation: d.f64()?,
        force_friction_adaptation: d.f64()?,
        force_friction_transfer: d.f64()?,
        force_pid_form: if d.bool()? {
            ForcePidForm::Positional
        } else {
            ForcePidForm::Incremental
        },
        coordination_update: if d.bool()? {
            CoordinationUpdate::Tracking
        } else {
            CoordinationUpdate::Integrating
        },
    })
}

/// A `&'static str` of `name`: the known one where there is one (a scenario's), else
/// leaked once per distinct name.
pub(super) fn static_name(name: String) -> &'static str {
    use std::sync::Mutex;
    static NAMES: Mutex<Vec<&'static str>> = Mutex::new(Vec::new());
    for known in [Scenario::NOMINAL, Scenario::MISMATCH, Scenario::FAULTS] {
        if known.name == name {
            return known.name;
        }
    }
    let Ok(mut names) = NAMES.lock() else {
        return Box::leak(name.into_boxed_str());
    };
    if let Some(found) = names.iter().find(|n| **n == name) {
        return found;
    }
    let leaked: &'static str = Box::leak(name.into_boxed_str());
    names.push(leaked);
    leaked
}

pub(super) fn strategy(e: &mut Encoder, s: Strategy) {
    e.str(s.key());
}

pub(super) fn get_strategy(d: &mut Decoder<'_>) -> Result<Strategy, String> {
    let key = d.string()?;
    Strategy::ALL
        .into_iter()
        .find(|s| s.key() == key)
        .ok_or_else(|| format!("unknown strategy `{key}`"))
}

pub(super) fn scenario(e: &mut Encoder, s: &Scenario) {
    let Scenario {
        name,
        mass_scale,
        payload,
        known_friction,
        faults,
    } = *s;
    e.str(name)
        .f64(mass_scale)
        .f64(payload)
        .bool(known_friction)
        .bool(faults);
}

pub(super) fn get_scenario(d: &mut Decoder<'_>) -> Result<Scenario, String> {
    Ok(Scenario {
        name: static_name(d.string()?),
        mass_scale: d.f64()?,
        payload: d.f64()?,
        known_friction: d.bool()?,
        faults: d.bool()?,
    })
}
