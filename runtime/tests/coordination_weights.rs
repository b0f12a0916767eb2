//! The relative coordination weights W_u = w·diag(K_cᵀ·W_e·K_c)
//! (`Planner::relative_coordination_weights`) on compiled mechanisms with one and with two
//! redundant drives.

use parakin_generated::delta_redundant::{self, DeltaRedundant};
use parakin_generated::three_platform::{self, ThreePlatform};
use parakin_runtime::distribution::Distributor;
use parakin_runtime::{Mechanism, Planner};

/// On the Delta (one redundant drive) K_sync·K_c = 1/(1 + w) exactly: the correction takes
/// the share 1/(1 + w) of whatever position-drive error the redundant drive can remove,
/// for every w, here to 1e-12.
#[test]
fn one_redundant_drive_takes_the_share_one_over_one_plus_w() {
    use delta_redundant::{ACTUATORS, DOF, PARAMETERS, REDUNDANT};
    let mut planner = Planner::<DeltaRedundant, DOF, ACTUATORS, PARAMETERS, REDUNDANT>::new()
        .expect("the Delta's roles give a square J_nr");
    let q = DeltaRedundant::HOME;
    for w in [0.5, 1.0, 2.0, 5.0] {
        planner.wu = planner
            .relative_coordination_weights(&q, w)
            .expect("J_nr is regular at home");
        let mut jr = [[0.0; DOF]; ACTUATORS];
        DeltaRedundant::actuator_jacobian(&q, &mut jr);
        let kc = planner.distributor.coordination(&jr).unwrap();
        let ksync =
            Distributor::<DOF, ACTUATORS, REDUNDANT>::synchronous(&kc, &planner.we, &planner.wu)
                .unwrap();
        let share: f64 = ksync[0].iter().zip(&kc).map(|(k, row)| k * row[0]).sum();
        assert!(
            (share - 1.0 / (1.0 + w)).abs() < 1e-12,
            "w = {w}: K_sync·K_c = {share}"
        );
    }
}

/// On the reference robot (two redundant drives) each weight is w times the squared norm of
/// its column of K_c (W_e = I), to 1e-12 relative.
#[test]
fn each_weight_is_w_times_its_columns_image() {
    use three_platform::{ACTUATORS, DOF, PARAMETERS, REDUNDANT};
    let planner = Planner::<ThreePlatform, DOF, ACTUATORS, PARAMETERS, REDUNDANT>::new()
        .expect("the reference robot's roles give a square J_nr");
    let q = ThreePlatform::HOME;
    let wu = planner
        .relative_coordination_weights(&q, 2.0)
        .expect("J_nr is regular at home");
    let mut jr = [[0.0; DOF]; ACTUATORS];
    ThreePlatform::actuator_jacobian(&q, &mut jr);
    let kc = planner.distributor.coordination(&jr).unwrap();
    for (j, &weight) in wu.iter().enumerate() {
        let image: f64 = kc.iter().map(|row| row[j] * row[j]).sum();
        assert!(image > 0.0);
        assert!(
            (weight - 2.0 * image).abs() <= 1e-12 * weight,
            "drive {j}: {weight} against {}",
            2.0 * image
        );
    }
}
