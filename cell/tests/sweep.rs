//! The collision sweep on hand-made timelines: each kind of hit, the contacts of picking and
//! placing that are not hits, the clearance, and hostile scenes.

use armc_cell::arm::ArmShapes;
use armc_cell::scene::Scene;
use armc_cell::sweep::{sweep, Hit, Step, Timeline};
use armc_robot::{Joints, Robot};

/// What the sweep's timeline is made of: joint moves of 1 s each, and magnet switches.
#[derive(Clone, Copy)]
enum Go {
    To([f64; 3]),
    Magnet(bool),
}

fn run(scene: &str, program: &[Go]) -> Vec<Hit> {
    let robot = Robot::default_robot();
    let arm = ArmShapes::from_robot(&robot).unwrap();
    let scene = Scene::from_toml(scene, "test").unwrap();
    // Segments: (start time, from, to) for moves; magnets at rest.
    let mut steps = Vec::new();
    let mut moves: Vec<(f64, Joints, Joints)> = Vec::new();
    let (mut t, mut q) = (0.0, robot.home.joints_deg);
    for g in program {
        match *g {
            Go::To(to) => {
                steps.push(Step { t_start: t, moves: true, magnet: None });
                moves.push((t, q, Joints::from(to)));
                q = Joints::from(to);
                t += 1.0;
            }
            Go::Magnet(on) => steps.push(Step { t_start: t, moves: false, magnet: Some(on) }),
        }
    }
    let home = robot.home.joints_deg;
    let joints_at = move |t: f64| -> Joints {
        let Some(&(t0, a, b)) = moves.iter().rev().find(|m| m.0 <= t) else { return home };
        let s = ((t - t0).clamp(0.0, 1.0) * std::f64::consts::PI).cos() * -0.5 + 0.5;
        Joints::from([0, 1, 2].map(|k| a[k] + s * (b[k] - a[k])))
    };
    sweep(&arm, &scene, robot.magnet.touch_mm, &Timeline { steps: &steps, duration: t, joints_at: &joints_at })
}

fn tcp(q: [f64; 3]) -> [f64; 3] {
    Robot::default_robot().fk(Joints::from(q))
}

fn cube_under(name: &str, q: [f64; 3]) -> String {
    let p = tcp(q);
    format!(
        "[[parts]]\nname = \"{name}\"\nsize_mm = [20, 20, 20]\nmass_g = 63\ncenter_mm = [{}, {}, {}]\n",
        p[0],
        p[1],
        p[2] - 10.0
    )
}

fn fixture(name: &str, size: [f64; 3], center: [f64; 3]) -> String {
    format!("[[fixtures]]\nname = \"{name}\"\nsize_mm = {size:?}\ncenter_mm = {center:?}\n")
}

const LOW: [f64; 3] = [0.0, 60.0, -115.0];
const ABOVE_LOW: [f64; 3] = [0.0, 75.0, -105.0];

#[test]
fn the_tool_under_the_table() {
    // Joint angles the checker's limits would refuse; the sweep sees the arm go through the table.
    let under = [0.0, 20.0, -110.0];
    assert!(tcp(under)[2] < 0.0, "{:?}", tcp(under));
    let hits = run("[table]\nsize_mm = [600, 600]\ncenter_mm = [150, 0]\n", &[Go::To(under)]);
    assert_eq!(hits.len(), 1, "{hits:?}");
    assert_eq!(hits[0].object, "the table");
    // The deepest hit of the move: at its end, the arm a centimetre and more into the table.
    assert!(hits[0].distance_mm < -10.0 && hits[0].t > 0.5 && hits[0].t <= 1.0, "{hits:?}");
}

#[test]
fn a_link_into_a_fixture() {
    // A post where the forearm's elbow end passes at LOW (the TCP is far from it).
    let links = ArmShapes::from_robot(&Robot::default_robot()).unwrap().link_poses(Joints::from(LOW));
    let e = links[2].translation;
    let post = fixture("post", [30.0, 30.0, 40.0], [e.x as f64 * 1000.0 + 40.0, 0.0, e.z as f64 * 1000.0 - 25.0]);
    let hits = run(&post, &[Go::To(LOW)]);
    assert_eq!(hits.len(), 1, "{hits:?}");
    assert!(hits[0].subject.starts_with("the forearm"), "{hits:?}");
    assert_eq!(hits[0].object, "fixture 'post'");
    assert!(hits[0].describe().contains("mm into fixture 'post'"), "{}", hits[0].describe());
}

#[test]
fn the_arm_into_a_standing_part() {
    // A cube standing where the magnet passes on its way down: not picked, so a collision.
    let mid = [0.0, 70.0, -110.0];
    let hits = run(&cube_under("cube", mid), &[Go::To(LOW)]);
    assert_eq!(hits.len(), 1, "{hits:?}");
    assert_eq!((hits[0].subject.as_str(), hits[0].object.as_str()), ("the magnet", "part 'cube'"));
}

#[test]
fn picking_and_placing_are_contacts_and_a_carried_part_into_a_fixture_is_not() {
    let pick = LOW;
    let lift = ABOVE_LOW;
    let place = [30.0, 60.0, -115.0];
    let above_place = [30.0, 75.0, -105.0];
    let p = tcp(place);
    // A pad the part is set on: its top is the part's bottom at the place.
    let pad = fixture("pad", [40.0, 40.0, 20.0], [p[0], p[1], p[2] - 30.0]);
    let feeder_top = tcp(pick)[2] - 20.0;
    let feeder = fixture("feeder", [40.0, 40.0, 20.0], [tcp(pick)[0], 0.0, feeder_top - 10.0]);
    let scene = format!("{}{pad}{feeder}", cube_under("cube", pick));
    let clean = [Go::To(lift), Go::To(pick), Go::Magnet(true), Go::To(lift), Go::To(above_place), Go::To(place)];
    let leave = [Go::Magnet(false), Go::To(above_place), Go::To([0.0, 90.0, -90.0])];
    let program: Vec<Go> = clean.iter().chain(&leave).copied().collect();
    assert_eq!(run(&scene, &program), vec![], "picking from the feeder and setting on the pad");
    // Without the magnet the same moves drive the magnet into the cube and later past it.
    let no_magnet: Vec<Go> = program.iter().filter(|g| !matches!(g, Go::Magnet(_))).copied().collect();
    let hits = run(&scene, &no_magnet);
    assert!(hits.iter().any(|h| h.subject == "the magnet" && h.object == "part 'cube'"), "{hits:?}");
    // A wall across the way from the feeder to the pad, at the carried part's height only.
    let mid = tcp([15.0, 75.0, -105.0]);
    let wall = fixture("wall", [10.0, 10.0, 10.0], [mid[0], mid[1], mid[2] - 15.0]);
    let hits = run(&format!("{scene}{wall}"), &program);
    assert_eq!(hits.len(), 1, "{hits:?}");
    assert_eq!((hits[0].subject.as_str(), hits[0].object.as_str()), ("the carried part 'cube'", "fixture 'wall'"));
}

#[test]
fn the_clearance_is_the_scenes() {
    // A block 1 mm beside the magnet's path down: inside the default 2 mm, outside 0.5 mm.
    let p = tcp(LOW);
    // Long in x, so that the magnet passes its side, not a corner (where the boxes that stand for
    // the cylinder reach 8 % beyond it).
    let block = fixture("block", [100.0, 20.0, 20.0], [p[0] + 35.0, p[1] + 10.0 + 1.0 + 10.0, p[2] + 10.0]);
    let hits = run(&block, &[Go::To(LOW)]);
    assert_eq!(hits.len(), 1, "{hits:?}");
    assert!(hits[0].distance_mm > 0.5 && hits[0].distance_mm < 1.5, "{hits:?}");
    assert!(hits[0].describe().contains("clearance is 2 mm"), "{}", hits[0].describe());
    assert_eq!(run(&format!("clearance_mm = 0.5\n{block}"), &[Go::To(LOW)]), vec![]);
}

#[test]
fn hostile_scenes_are_errors() {
    let cube = |size: &str, center: &str| {
        format!("[[parts]]\nname = \"c\"\nsize_mm = {size}\nmass_g = 8\ncenter_mm = {center}\n")
    };
    for (text, says) in [
        (cube("[20, 20, nan]", "[0, 0, 0]"), "size_mm"),
        (cube("[20, 20, 20]", "[0, inf, 0]"), "center_mm"),
        (cube("[1e300, 20, 20]", "[0, 0, 0]"), "size_mm"),
        (cube("[20, 20, 20]", "[1e12, 0, 0]"), "center_mm"),
        (cube("[-1, 20, 20]", "[0, 0, 0]"), "size_mm"),
        ("clearance_mm = nan\n".to_string(), "clearance_mm"),
        ("clearance_mm = 1e9\n".to_string(), "clearance_mm"),
        ("[table]\nsize_mm = [0, 600]\n".to_string(), "table"),
        ("[table]\nsize_mm = [600, 600]\nthickness_mm = inf\n".to_string(), "table"),
        (fixture("f", [10.0, 10.0, 10.0], [f64::MAX, 0.0, 0.0]), "center_mm"),
    ] {
        let e = Scene::from_toml(&text, "cell.toml").unwrap_err();
        assert!(e.starts_with("scene cell.toml: ") && e.contains(says), "{text}: {e}");
    }
    let many: String = (0..100_000).map(|i| cube("[20, 20, 20]", &format!("[{}, 0, 10]", i % 500))).collect();
    let started = std::time::Instant::now();
    let e = Scene::from_toml(&many, "many.toml").unwrap_err();
    assert!(e.contains("100000 parts") && e.contains("1000 a scene may have"), "{e}");
    assert!(started.elapsed().as_secs() < 20, "{:?}", started.elapsed());
}
