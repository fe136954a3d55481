//! Round trips and refusals of the protocol's messages.

use super::*;
use crate::protocol::{TestEnd, CAP_MOTOR_TEST, NOT_MEASURED_MA, PROTOCOL_VERSION, TEST_MAX_MS};

#[test]
fn commands_round_trip() {
    let mut points = [Setpoint::default(); MAX_SETPOINTS_PER_FRAME];
    points[0] = Setpoint { joints_mdeg: [1, -90_000, 123_456], magnet: true };
    points[1] = Setpoint { joints_mdeg: [i32::MIN, i32::MAX, 0], magnet: false };
    let cmds = [
        Command::Hello { protocol: PROTOCOL_VERSION, session: 0xBEEF },
        Command::Setpoints { session: 7, first: 70_000, count: 2, points },
        Command::Dwell { session: 7, first: 12, ticks: 360_000 },
        Command::Test { session: 7, motor: 2, drive: TestDrive::Millivolts(-3000), duration_ms: 1500 },
        Command::Test { session: 7, motor: 0, drive: TestDrive::SpeedMradS(2000), duration_ms: TEST_MAX_MS },
        Command::Stop,
        Command::Hold,
        Command::Resume,
        Command::ClearFault,
        Command::Heartbeat,
    ];
    for (i, c) in cmds.iter().enumerate() {
        let mut buf = [0u8; 256];
        let n = c.encode(i as u8, &mut buf).unwrap();
        let (seq, back) = Command::decode(&buf[..n]).unwrap();
        assert_eq!(seq, i as u8);
        // Only the counted setpoints travel.
        match (c, back) {
            (
                Command::Setpoints { session, first, count, points },
                Command::Setpoints { session: s2, first: f2, count: c2, points: p2 },
            ) => {
                assert_eq!((*session, *first, *count), (s2, f2, c2));
                assert_eq!(&points[..*count as usize], &p2[..c2 as usize]);
            }
            (a, b) => assert_eq!(*a, b),
        }
    }
}

#[test]
fn replies_round_trip() {
    let mut name = [0u8; MAX_NAME];
    name[..11].copy_from_slice(b"eezybot-mk2");
    let replies = [
        Reply::HelloAck {
            protocol: 1,
            firmware: [0, 1, 0],
            name,
            name_len: 11,
            limits_digest: 0xDEADBEEF,
            session: 0xBEEF,
            state: 3,
            fault: 2,
            previous: 1,
            commanded_mdeg: [-1, 90_000, -90_000],
            capabilities: CAP_MOTOR_TEST,
            magnet: 1,
        },
        Reply::Ack { seq: 7, free: 200 },
        Reply::Nak { seq: 8, reason: Reason::Limit, detail: 0 },
        Reply::Nak { seq: 8, reason: Reason::Version, detail: PROTOCOL_VERSION },
        Reply::Telemetry(Telemetry {
            state: 1,
            fault: 0,
            ended: 7,
            session: 3,
            queued: 12,
            index: 99,
            commanded_mdeg: [1, 2, 3],
            measured_mdeg: [4, 5, 6],
            millivolts: [-5000, 0, 5000],
            magnet: true,
        }),
        Reply::TestSample(TestSample {
            session: 3,
            t_ms: 1234,
            motor: 1,
            speed_mrad_s: -3709,
            position_mdeg: 90_000,
            millivolts: 5000,
            milliamps: NOT_MEASURED_MA,
            end: TestEnd::Travel as u8,
        }),
    ];
    for r in replies {
        let mut buf = [0u8; 256];
        let n = r.encode(&mut buf).unwrap();
        assert_eq!(Reply::decode(&buf[..n]), Some(r));
    }
}

#[test]
fn versions_are_read_from_the_stable_prefix() {
    let mut buf = [0u8; 64];
    let n = Command::Hello { protocol: PROTOCOL_VERSION, session: 1 }.encode(0, &mut buf).unwrap();
    assert_eq!(hello_version(&buf[..n]), Some(PROTOCOL_VERSION));
    // A version-2 Hello had no session: still readable.
    assert_eq!(hello_version(&[HELLO, 0, 2]), Some(2));
    // A version-99 HelloAck of unknown layout names its versions.
    assert_eq!(hello_ack_versions(&[HELLO_ACK, 99, 1, 2, 3, 0xAA]), Some((99, [1, 2, 3])));
    assert_eq!(Reply::decode(&[HELLO_ACK, 99, 1, 2, 3, 0xAA]), None);
}

#[test]
fn malformed_payloads_are_refused() {
    assert_eq!(Command::decode(&[]), None);
    assert_eq!(Command::decode(&[0x42, 0]), None);
    assert_eq!(Command::decode(&[SETPOINTS, 0, 0, 0, 0, 0, 0, 0, 200]), None); // count over the maximum
    assert_eq!(Command::decode(&[STOP, 0, 1]), None); // trailing bytes
                                                      // magnet 2
    assert_eq!(Command::decode(&[SETPOINTS, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 2]), None);
    assert_eq!(Command::decode(&[HELLO, 0, PROTOCOL_VERSION]), None); // no session
                                                                      // A test of mode 2.
    assert_eq!(Command::decode(&[TEST, 0, 1, 0, 0, 2, 0, 0, 10, 0]), None);
}
