//! The twin against the identified arm: the dissertation's experiments through the whole twin
//! (rapier, the motor models, the firmware's controllers holding the other joints), on j1 — the
//! joint gravity leaves alone — and the parallelograms' rigidity.

use armc_robot::Robot;
use armc_runtime::experiment::{analyse, on_twin, Drive, Metrics, Test};
use armc_runtime::servo_loop::velocity_response;
use armc_runtime::twin::arm::Arm;

fn on_j1(drive: Drive) -> Metrics {
    let r = on_twin(&Robot::default_robot(), &Test { joint: 0, drive, duration_s: 1.5 }).unwrap();
    let m = analyse(&r);
    eprintln!("{drive:?}: {m:?} ({:?})", r.cut_short);
    m
}

/// Table 3.2 of the dissertation: speeds (rad/s) at 3 V and 5 V.
const TABLE_3_2: [(f64, f64); 2] = [(3.0, 2.20709), (5.0, 3.70856)];

#[test]
fn open_loop_steps_on_j1_reach_table_3_2_with_the_identified_time_constant() {
    let m = Robot::default_robot().motor;
    // The identified model's own time constant J / (B + K²/R) = 83.5 ms; H(s) = 9.374/(s + 12.7)
    // gives 78.7 ms.
    let tau = m.inertia_kg_m2 / (m.viscous_friction + m.back_emf_v_s_rad.powi(2) / m.resistance_ohm);
    assert!((tau - 0.0835).abs() < 5e-4, "{tau}");
    for (volts, speed) in TABLE_3_2 {
        let r = on_j1(Drive::Volts(volts));
        let e = (r.steady_speed_rad_s - speed).abs() / speed;
        assert!(e < 0.03, "{volts} V: {} rad/s vs Table 3.2's {speed} ({:.1} %)", r.steady_speed_rad_s, e * 100.0);
        let t = r.time_constant_s.unwrap();
        assert!((t - tau).abs() / tau < 0.07, "{volts} V: time constant {t} s vs {tau} s (H(s): {} s)", 1.0 / 12.7);
        let gain = r.gain_rad_s_per_v.unwrap();
        assert!((gain - r.steady_speed_rad_s / volts).abs() < 1e-12);
    }
}

#[test]
fn the_pi_step_to_2_rad_s_on_j1_is_the_dissertations_controller_on_its_motor() {
    // The reference: the dissertation's PI+FF at 30 Hz on the eq. 3.11 motor alone, simulated
    // directly (no rapier, no arm).
    let robot = Robot::default_robot();
    let direct = velocity_response(&robot, |_| 2.0, 1.5, 10_000.0);
    let settle_ref = direct.iter().rposition(|p| (p.1 - 2.0).abs() > 0.04).map(|i| direct[i + 1].0).unwrap();
    let peak_ref = direct.iter().map(|p| p.1).fold(0.0, f64::max);
    let overshoot_ref = (peak_ref - 2.0) / 2.0 * 100.0;
    eprintln!("reference: settles (2 %) in {settle_ref:.3} s, overshoot {overshoot_ref:.2} %");
    assert!((0.2..0.35).contains(&settle_ref) && overshoot_ref < 5.0);
    let m = on_j1(Drive::Speed(2.0));
    let settle = m.settling_s.unwrap();
    assert!((settle - settle_ref).abs() / settle_ref < 0.15, "settles in {settle} s vs {settle_ref} s");
    assert!(m.overshoot_pct < 5.0, "overshoot {} %", m.overshoot_pct);
    assert!((m.overshoot_pct - overshoot_ref).abs() < 1.5, "overshoot {} % vs {overshoot_ref} %", m.overshoot_pct);
    assert!((m.steady_speed_rad_s - 2.0).abs() < 0.02);
}

#[test]
fn the_tool_stays_level_however_fast_phi_turns() {
    // Before the parallelogram was a constraint, a stiff spring let the tool tilt by about
    // 30 ms × φ̇ (up to 3.9°).
    let robot = Robot::default_robot();
    let mut arm = Arm::build(&robot).unwrap();
    let (mut tilt, mut fastest): (f64, f64) = (0.0, 0.0);
    for n in 0..600 {
        arm.drive([0.0, 0.0, if n < 300 { -5.0 } else { 5.0 }]);
        arm.step();
        tilt = tilt.max(arm.tool_tilt_deg().abs());
        fastest = fastest.max(arm.coordinates().speed[2].abs());
    }
    assert!(fastest > 2.0, "φ turned at up to {fastest} rad/s");
    assert!(tilt < 0.05, "the tool tilted by {tilt}°");
}

#[test]
fn motor_3_is_not_dragged_by_j2() {
    // Before, rapier's default joint damping coupled j2 into φ: 5.4° of drag with motor 3
    // unpowered. Now φ moves only under gravity against motor 3's friction.
    let robot = Robot::default_robot();
    let mut arm = Arm::build(&robot).unwrap();
    let mut still = Arm::build(&robot).unwrap();
    for _ in 0..300 {
        arm.drive([0.0, 3.0, 0.0]);
        arm.step();
        still.drive([0.0, 0.0, 0.0]);
        still.step();
    }
    let (moved, rest) = (arm.coordinates(), still.coordinates());
    assert!(moved.position[1] - rest.position[1] > 0.3, "j2 moved: {:?}", moved.position);
    let drag = (moved.position[2] - rest.position[2]).to_degrees().abs();
    assert!(drag < 1.0, "φ dragged by {drag}°");
}
