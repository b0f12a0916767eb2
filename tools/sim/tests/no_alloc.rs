//! The control cycle and the plant step allocate nothing, proved with a counting global
//! allocator (per thread, so that the test threads do not see each other's allocations):
//! the kernel cycle, `Planner::plan`, every strategy's controller update (networks
//! included), the whole control cycle, the plant step, a closed loop of all three, forward
//! kinematics, and the interpreted kernel cycle after its construction.

use parakin_generated::Mechanism as _;
use parakin_generated::three_platform::{ACTUATORS, DOF, PARAMETERS, ThreePlatform};
use parakin_runtime::{
    ControlConfig, Controller, FkOptions, ForwardKinematics, HybridController, Planner, Strategy,
};
use parakin_sim::cycle::{InterpretedCycle, KernelCycle, kernel_cycle};
use parakin_sim::plant::{Integrator, Plant};
use parakin_sim::trajectory::{SwingTrajectory, Trajectory};

const R: usize = ACTUATORS - DOF;
const DT: f64 = 1e-3;

mod counting {
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;

    pub struct Counting;

    thread_local! {
        static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    }

    // SAFETY: delegates to the system allocator; the counter is a const-initialised
    // thread-local without destructor, whose access does not allocate.
    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            ALLOCATIONS.with(|c| c.set(c.get() + 1));
            unsafe { System.alloc(layout) }
        }
        unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
            ALLOCATIONS.with(|c| c.set(c.get() + 1));
            unsafe { System.alloc_zeroed(layout) }
        }
        unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
            unsafe { System.dealloc(ptr, layout) }
        }
        unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
            ALLOCATIONS.with(|c| c.set(c.get() + 1));
            unsafe { System.realloc(ptr, layout, new_size) }
        }
    }

    #[global_allocator]
    static GLOBAL: Counting = Counting;

    /// The allocations `f` makes on this thread.
    pub fn count<T>(f: impl FnOnce() -> T) -> (usize, T) {
        let before = ALLOCATIONS.with(|c| c.get());
        let value = f();
        (ALLOCATIONS.with(|c| c.get()) - before, value)
    }
}

use counting::count;

type TestPlanner = Planner<ThreePlatform, DOF, ACTUATORS, PARAMETERS, R>;
type TestPlant = Plant<ThreePlatform, DOF, ACTUATORS, PARAMETERS>;

fn controller(strategy: Strategy, plant: &TestPlant) -> HybridController<DOF, ACTUATORS, R> {
    HybridController::new(
        strategy,
        ControlConfig::default(),
        plant.drives(),
        &ThreePlatform::ROLES,
    )
    .expect("the reference robot's roles fit")
}

#[test]
fn the_counter_counts() {
    let (n, v) = count(|| vec![1.0f64; 16]);
    assert_eq!((n, v.len()), (1, 16));
}

#[test]
fn the_kernel_cycle_and_the_plan_allocate_nothing() {
    let planner = TestPlanner::new().unwrap();
    let trajectory = SwingTrajectory::default();
    let mut out = KernelCycle::<DOF, ACTUATORS, R>::zeros();
    let (n, ()) = count(|| {
        for k in 0..100 {
            let s = trajectory.sample(0.16 * k as f64);
            kernel_cycle(&planner, &s, &mut out).unwrap();
            std::hint::black_box(&out);
        }
    });
    assert_eq!(n, 0, "kernel_cycle allocated");
    let (n, ()) = count(|| {
        for k in 0..100 {
            std::hint::black_box(planner.plan(&trajectory.sample(0.16 * k as f64)).unwrap());
        }
    });
    assert_eq!(n, 0, "Planner::plan allocated");
}

#[test]
fn every_controller_update_and_control_cycle_allocates_nothing() {
    let planner = TestPlanner::new().unwrap();
    let trajectory = SwingTrajectory::default();
    let plan = planner.plan(&trajectory.sample(0.0)).unwrap();
    let plant = TestPlant::new_at(&plan.state.q, &plan.state.qd, &plan.forces).unwrap();
    let measurement = *plant.measurement();
    for strategy in Strategy::ALL {
        let mut c = controller(strategy, &plant);
        // Two updates first: the networks learn from the previous period from the second on.
        c.update(&plan, &measurement, DT);
        let (n, ()) = count(|| {
            for k in 0..200 {
                let plan = planner
                    .plan(&trajectory.sample(DT * k as f64))
                    .expect("regular swing");
                std::hint::black_box(c.update(&plan, &measurement, DT));
            }
        });
        assert_eq!(n, 0, "{}: the control cycle allocated", strategy.key());
    }
}

#[test]
fn the_plant_step_and_a_closed_loop_allocate_nothing() {
    let planner = TestPlanner::new().unwrap();
    let trajectory = SwingTrajectory::default();
    let mut plan = planner.plan(&trajectory.sample(0.0)).unwrap();
    for integrator in Integrator::ALL {
        let mut config = TestPlant::default_config();
        config.integrator = integrator;
        let mut plant =
            TestPlant::with_config(config, &plan.state.q, &plan.state.qd, &plan.forces).unwrap();
        let hold = *plant.applied_torques();
        let (n, ()) = count(|| {
            for _ in 0..5 {
                std::hint::black_box(plant.step(&hold, DT).unwrap());
            }
        });
        assert_eq!(n, 0, "the {} plant step allocated", integrator.key());
    }

    for strategy in Strategy::ALL {
        let mut plant = TestPlant::new_at(&plan.state.q, &plan.state.qd, &plan.forces).unwrap();
        let mut c = controller(strategy, &plant);
        let mut measurement = *plant.measurement();
        let mut cycle = KernelCycle::<DOF, ACTUATORS, R>::zeros();
        let (n, ()) = count(|| {
            for k in 0..50 {
                let torques = c.update(&plan, &measurement, DT);
                measurement = plant.step(&torques, DT).unwrap();
                let s = trajectory.sample(DT * (k + 1) as f64);
                kernel_cycle(&planner, &s, &mut cycle).unwrap();
                plan = planner.plan(&s).unwrap();
            }
        });
        assert_eq!(n, 0, "{}: the closed loop allocated", strategy.key());
    }
}

#[test]
fn forward_kinematics_allocates_nothing() {
    // Along the swing from the previous period's q, and from home; every solve converges
    // (a failing one would not prove much).
    let fk =
        ForwardKinematics::<ThreePlatform, DOF, ACTUATORS, PARAMETERS>::new(FkOptions::default())
            .unwrap();
    let trajectory = SwingTrajectory::default();
    let (n, ()) = count(|| {
        for k in 1..100 {
            let t = 0.16 * k as f64;
            let mut measured = [0.0; ACTUATORS];
            ThreePlatform::actuator_coordinates(&trajectory.sample(t).q, &mut measured);
            let previous = trajectory.sample(t - DT).q;
            std::hint::black_box(fk.solve(&measured, &previous).unwrap());
            std::hint::black_box(fk.solve(&measured, &ThreePlatform::HOME).unwrap());
        }
    });
    assert_eq!(n, 0, "forward kinematics allocated");
}

#[test]
fn the_interpreted_cycle_allocates_nothing_after_construction() {
    let mechanism = parakin_model::reference();
    let set = parakin_codegen::derive::kernel_set(&mechanism);
    let mut cycle = InterpretedCycle::new(&mechanism, &set);
    let s = SwingTrajectory::default().sample(1.0);
    let (n, ()) = count(|| {
        for _ in 0..10 {
            cycle.run(&s.q, &s.qd, &s.qdd).unwrap();
        }
    });
    assert_eq!(n, 0, "InterpretedCycle::run allocated");
}
