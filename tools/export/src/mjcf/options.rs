//! The settings of the exported model ([`MjcfOptions`], with the [`Integrator`] it names),
//! which the plan and the document read.

/// Settings of the exported model. The defaults make the loop closures as stiff and exact
/// as MuJoCo's soft-constraint model allows.
#[derive(Debug, Clone, PartialEq)]
pub struct MjcfOptions {
    /// Integration time step, s.
    pub timestep: f64,
    /// MuJoCo integrator (`implicitfast`, `RK4`, `Euler`, `implicit`).
    pub integrator: Integrator,
    /// `solref` of the connect equalities: (time constant, damping ratio). MuJoCo raises
    /// a time constant below twice the time step to that value.
    pub solref: [f64; 2],
    /// `solimp` of the connect equalities: (dmin, dmax, width, midpoint, power). MuJoCo
    /// caps the impedance at 0.9999: its constraints always keep a relative softness of
    /// about (1 − d)/d ≈ 1e-4.
    pub solimp: [f64; 5],
    /// Floor of every principal inertia, kg·m² (MuJoCo refuses zero inertia).
    pub min_inertia: f64,
    /// Radius of the visual capsules of the limbs, m (no effect on the dynamics).
    pub limb_radius: f64,
}

/// A MuJoCo integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integrator {
    /// Semi-implicit Euler.
    Euler,
    /// Fourth-order Runge–Kutta.
    Rk4,
    /// Implicit in velocity.
    Implicit,
    /// Implicit in velocity, without the Coriolis derivatives.
    ImplicitFast,
}

impl Integrator {
    /// The MJCF attribute value.
    pub fn mjcf_name(self) -> &'static str {
        match self {
            Integrator::Euler => "Euler",
            Integrator::Rk4 => "RK4",
            Integrator::Implicit => "implicit",
            Integrator::ImplicitFast => "implicitfast",
        }
    }
}

impl Default for MjcfOptions {
    fn default() -> Self {
        Self {
            timestep: 1e-4,
            integrator: Integrator::ImplicitFast,
            solref: [2e-4, 1.0],
            solimp: [0.9999, 0.9999, 0.001, 0.5, 2.0],
            min_inertia: 1e-8,
            limb_radius: 0.012,
        }
    }
}
