//! The twin against the identified arm: the dissertation's experiments through the whole twin
//! (rapier, the motor models, the firmware's controllers), on j1 — the joint gravity leaves alone.

use armc_robot::Robot;
use armc_runtime::experiment::{analyse, on_twin, Drive, Test};

fn step(volts: f64) -> armc_runtime::experiment::Metrics {
    let r = on_twin(&Robot::default_robot(), &Test { joint: 0, drive: Drive::Volts(volts), duration_s: 1.5 }).unwrap();
    eprintln!("{volts} V: {:?} cut {:?}", analyse(&r), r.cut_short);
    analyse(&r)
}

#[test]
fn open_loop_figures() {
    step(3.0);
    step(5.0);
    let r = on_twin(&Robot::default_robot(), &Test { joint: 0, drive: Drive::Speed(2.0), duration_s: 1.0 }).unwrap();
    eprintln!("PI: {:?}", analyse(&r));
}
