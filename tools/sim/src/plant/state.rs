//! The plant's state ([`PlantState`]: q, q̇ and the motors' angles and velocities), the
//! RK4 arithmetic on it, and its energy ([`Energy`]).

/// The full plant state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantState<const N: usize, const A: usize> {
    /// Generalised coordinates q.
    pub q: [f64; N],
    /// Generalised velocities q̇.
    pub qd: [f64; N],
    /// Motor angles θm, rad (0 for an ideal source).
    pub motor_angle: [f64; A],
    /// Motor velocities θ̇m, rad/s (0 for an ideal source).
    pub motor_velocity: [f64; A],
}

impl<const N: usize, const A: usize> PlantState<N, A> {
    /// self + h·d, componentwise.
    #[inline]
    fn add_scaled(&self, h: f64, d: &Self) -> Self {
        Self {
            q: add_scaled(&self.q, h, &d.q),
            qd: add_scaled(&self.qd, h, &d.qd),
            motor_angle: add_scaled(&self.motor_angle, h, &d.motor_angle),
            motor_velocity: add_scaled(&self.motor_velocity, h, &d.motor_velocity),
        }
    }

    /// One classical RK4 step of length `h` from `self` with the derivative `f`:
    /// k₁ = f(s), k₂ = f(s + h/2·k₁), k₃ = f(s + h/2·k₂), k₄ = f(s + h·k₃), then
    /// s + h/6·(k₁ + 2·(k₂ + k₃) + k₄). A failure of `f` is returned as it is.
    #[inline]
    pub(super) fn rk4<E>(
        &self,
        h: f64,
        mut f: impl FnMut(&Self) -> Result<Self, E>,
    ) -> Result<Self, E> {
        let k1 = f(self)?;
        let k2 = f(&self.add_scaled(0.5 * h, &k1))?;
        let k3 = f(&self.add_scaled(0.5 * h, &k2))?;
        let k4 = f(&self.add_scaled(h, &k3))?;
        Ok(self.rk4_step(h / 6.0, [&k1, &k2, &k3, &k4]))
    }

    /// The classical RK4 step from `self` with the stage derivatives k1…k4 and
    /// `h_sixth` = h/6: self + h/6·(k1 + 2·(k2 + k3) + k4), componentwise.
    #[inline]
    fn rk4_step(&self, h_sixth: f64, k: [&Self; 4]) -> Self {
        let [k1, k2, k3, k4] = k;
        Self {
            q: rk4_step(&self.q, h_sixth, [&k1.q, &k2.q, &k3.q, &k4.q]),
            qd: rk4_step(&self.qd, h_sixth, [&k1.qd, &k2.qd, &k3.qd, &k4.qd]),
            motor_angle: rk4_step(
                &self.motor_angle,
                h_sixth,
                [
                    &k1.motor_angle,
                    &k2.motor_angle,
                    &k3.motor_angle,
                    &k4.motor_angle,
                ],
            ),
            motor_velocity: rk4_step(
                &self.motor_velocity,
                h_sixth,
                [
                    &k1.motor_velocity,
                    &k2.motor_velocity,
                    &k3.motor_velocity,
                    &k4.motor_velocity,
                ],
            ),
        }
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.q.iter().all(|v| v.is_finite())
            && self.qd.iter().all(|v| v.is_finite())
            && self.motor_angle.iter().all(|v| v.is_finite())
            && self.motor_velocity.iter().all(|v| v.is_finite())
    }
}

/// The plant's energy, J.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// Kinetic energy of the rigid mechanism, ½·q̇ᵀM q̇.
    pub rigid_kinetic: f64,
    /// Gravitational potential energy V(q).
    pub gravity_potential: f64,
    /// Kinetic energy of the rotors, Σ ½·Jm·θ̇m².
    pub motor_kinetic: f64,
    /// Elastic energy of the drivetrains, Σ ½·k·(x − L)².
    pub drivetrain_potential: f64,
}

impl Energy {
    /// The sum of the four parts.
    pub fn total(&self) -> f64 {
        self.rigid_kinetic + self.gravity_potential + self.motor_kinetic + self.drivetrain_potential
    }
}

/// x + h·d, componentwise.
#[inline]
fn add_scaled<const K: usize>(x: &[f64; K], h: f64, d: &[f64; K]) -> [f64; K] {
    let mut out = *x;
    for (o, d) in out.iter_mut().zip(d) {
        *o += h * d;
    }
    out
}

/// x + h/6·(k1 + 2·(k2 + k3) + k4), componentwise (`h_sixth` = h/6).
#[inline]
fn rk4_step<const K: usize>(x: &[f64; K], h_sixth: f64, k: [&[f64; K]; 4]) -> [f64; K] {
    let [k1, k2, k3, k4] = k;
    let mut out = *x;
    for ((o, (a, b)), (c, d)) in out.iter_mut().zip(k1.iter().zip(k2)).zip(k3.iter().zip(k4)) {
        *o += h_sixth * (a + 2.0 * (b + c) + d);
    }
    out
}
