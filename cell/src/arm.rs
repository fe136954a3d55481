//! The arm's collision shapes: every link's solids from its SimTwo model (lumped into links as
//! the robot description's `[twin]` says, exactly as the twin builds its bodies) and the
//! electromagnet's cylinder under the tool with the bracket that holds it, posed for any joint angles. `armc check` sweeps
//! them along a plan ([`crate::sweep`]); the twin gives its links colliders of the same shapes.
//!
//! Units are the model's: metres, in `f32` as parry (and rapier) compute.

use crate::simtwo::{Model, Shape, Solid};
use armc_robot::{Joints, Robot};
use parry3d::math::{Pose, Rotation, Vector};
use parry3d::shape::SharedShape;

/// The moving links of the arm (the base is bolted to the table and collides with nothing).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Link {
    Turntable,
    UpperArm,
    Forearm,
    Tool,
    /// The electromagnet, carried by the tool.
    Magnet,
}

impl Link {
    /// In words, for messages.
    pub fn name(self) -> &'static str {
        match self {
            Link::Turntable => "turntable",
            Link::UpperArm => "upper arm",
            Link::Forearm => "forearm",
            Link::Tool => "tool",
            Link::Magnet => "magnet",
        }
    }

    /// The body it moves with: an index into [`ArmShapes::link_poses`].
    pub fn frame(self) -> usize {
        match self {
            Link::Turntable => 0,
            Link::UpperArm => 1,
            Link::Forearm => 2,
            Link::Tool | Link::Magnet => 3,
        }
    }
}

/// How a piece moves with its link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion {
    /// Rigidly.
    Rigid,
    /// With the link's pivot, keeping its orientation (a parallelogram's triangle).
    Level,
    /// Turning with the link about this hinge (in the link's frame) that keeps its orientation: a
    /// parallelogram's bar.
    Parallel { hinge: Vector },
}

/// One shape of a link.
#[derive(Clone)]
pub struct Piece {
    pub link: Link,
    /// The model's solid it comes from ("magnet" for the magnet).
    pub solid: String,
    pub shape: SharedShape,
    /// Its pose in its link's frame (the link's pivot, axes as the world's at HOME).
    pub local: Pose,
    pub motion: Motion,
}

impl Piece {
    /// The magnet's bracket (not its body: the bracket picks nothing).
    pub fn is_bracket(&self) -> bool {
        self.link == Link::Magnet && self.solid == BRACKET
    }

    /// "the forearm (solid 'elbow')", "the magnet".
    pub fn describe(&self) -> String {
        match self.link {
            Link::Magnet if self.is_bracket() => "the magnet's bracket".into(),
            Link::Magnet => "the magnet".into(),
            Link::Turntable | Link::UpperArm | Link::Forearm | Link::Tool => {
                format!("the {} (solid '{}')", self.link.name(), self.solid)
            }
        }
    }
}

/// The arm's shapes and the geometry that poses them.
#[derive(Clone)]
pub struct ArmShapes {
    pub pieces: Vec<Piece>,
    d: [f32; 3],
    /// The TCP (the magnet's face) in the tool's frame.
    tcp_local: Vector,
    /// The magnet's face radius (m).
    pub magnet_radius: f32,
}

/// The solid name of the magnet's bracket.
pub const BRACKET: &str = "bracket";

/// The magnet bracket's thickness (m).
const BRACKET_M: f32 = 0.005;

fn m(mm: f64) -> f32 {
    (mm / 1000.0) as f32
}

/// Rotation about −y by `a` radians: the axis of j2, j3 and the tool (positive lifts +x).
fn about_minus_y(a: f32) -> Rotation {
    Rotation::from_rotation_y(-a)
}

impl ArmShapes {
    /// The shapes of the description's arm, its model read through the description's reader.
    pub fn from_robot(robot: &Robot) -> Result<ArmShapes, String> {
        let text = robot.read_file(&robot.twin.model).map_err(|e| e.to_string())?;
        let model = crate::simtwo::parse(&text).map_err(|e| format!("twin model {}: {e}", robot.twin.model))?;
        ArmShapes::new(robot, &model)
    }

    pub fn new(robot: &Robot, model: &Model) -> Result<ArmShapes, String> {
        if robot.home.joints_deg != [0.0, 90.0, -90.0] {
            return Err(
                "the arm's model is drawn at HOME = JOINTS(0°, 90°, −90°); this description's HOME differs".into()
            );
        }
        let g = &robot.geometry;
        let (d1, d2, d3) = (m(g.d1_mm), m(g.d2_mm), m(g.d3_mm));
        let pivots =
            [Vector::ZERO, Vector::new(0.0, 0.0, d1), Vector::new(0.0, 0.0, d1 + d2), Vector::new(d3, 0.0, d1 + d2)];
        let turn = Rotation::from_rotation_z(robot.twin.model_turn_deg.to_radians() as f32);
        let t = &robot.twin;
        let mut pieces = Vec::new();
        for (link, names, field) in [
            (Link::Turntable, &t.turntable, "twin.turntable"),
            (Link::UpperArm, &t.upper_arm, "twin.upper_arm"),
            (Link::Forearm, &t.forearm, "twin.forearm"),
            (Link::Tool, &t.tool, "twin.tool"),
        ] {
            for name in names {
                let s =
                    model.solid(name).ok_or_else(|| format!("{field}: the model {} has no solid '{name}'", t.model))?;
                for (shape, local) in solid_shapes(s, turn, pivots[link.frame()]) {
                    let motion = if t.level.contains(name) {
                        Motion::Level
                    } else if t.parallel.contains(name) {
                        Motion::Parallel { hinge: hinge_of(&shape, &local) }
                    } else {
                        Motion::Rigid
                    };
                    pieces.push(Piece { link, solid: name.clone(), shape, local, motion });
                }
            }
        }
        let tcp_local = Vector::new(m(g.tool_dx_mm), 0.0, m(g.tool_dz_mm));
        // The magnet's body: a cylinder as wide as its face, standing on the TCP.
        let (r, h) = (m(robot.magnet.face_mm) / 2.0, m(robot.magnet.height_mm));
        let magnet = Pose::from_translation(tcp_local + Vector::new(0.0, 0.0, h / 2.0));
        for (shape, local) in octagonal_prism(r, h, magnet) {
            pieces.push(Piece { link: Link::Magnet, solid: "magnet".into(), shape, local, motion: Motion::Rigid });
        }
        // Its bracket: a plate as wide as the face along the magnet's top, from the wrist pin
        // (the tool's pivot, where the model's tool solids are) to the magnet's body.
        let length = tcp_local.x - r;
        if length > 0.0 {
            let half = Vector::new(length / 2.0, r, BRACKET_M / 2.0);
            let at = Vector::new(length / 2.0, 0.0, tcp_local.z + h - BRACKET_M / 2.0);
            pieces.push(Piece {
                link: Link::Magnet,
                solid: BRACKET.into(),
                shape: SharedShape::cuboid(half.x, half.y, half.z),
                local: Pose::from_translation(at),
                motion: Motion::Rigid,
            });
        }
        Ok(ArmShapes { pieces, d: [d1, d2, d3], tcp_local, magnet_radius: r })
    }

    /// The poses of the turntable, upper arm, forearm and tool at joints `q` (degrees): each
    /// link's frame at its pivot, turned as the link is.
    pub fn link_poses(&self, q: Joints) -> [Pose; 4] {
        let [d1, d2, d3] = self.d;
        let (j1, j2) = (q[0].to_radians() as f32, q[1].to_radians() as f32);
        let phi = (q[1] + q[2]).to_radians() as f32;
        let base = Pose::from_rotation(Rotation::from_rotation_z(j1));
        let elbow = Vector::new(d2 * j2.cos(), 0.0, d1 + d2 * j2.sin());
        let wrist = elbow + Vector::new(d3 * phi.cos(), 0.0, d3 * phi.sin());
        [
            base,
            base * Pose::from_parts(Vector::new(0.0, 0.0, d1), about_minus_y(j2 - std::f32::consts::FRAC_PI_2)),
            base * Pose::from_parts(elbow, about_minus_y(phi)),
            base * Pose::from_translation(wrist),
        ]
    }

    /// Where a piece is at these link poses.
    pub fn pose_of(&self, piece: &Piece, links: &[Pose; 4]) -> Pose {
        let link = links[piece.link.frame()];
        let level = Pose::from_parts(link.translation, links[0].rotation);
        match piece.motion {
            Motion::Rigid => link * piece.local,
            Motion::Level => level * piece.local,
            Motion::Parallel { hinge } => {
                let at = level.transform_point(hinge);
                Pose::from_parts(at, link.rotation) * Pose::from_translation(-hinge) * piece.local
            }
        }
    }

    /// The link lengths d1, d2, d3 the poses are built from (m).
    pub fn link_lengths(&self) -> [f32; 3] {
        self.d
    }

    /// The TCP (the magnet's face centre) in the tool's frame (m).
    pub fn tcp_local(&self) -> Vector {
        self.tcp_local
    }

    /// The TCP (the magnet's face centre) for the tool's pose, metres.
    pub fn tcp(&self, links: &[Pose; 4]) -> Vector {
        links[3].transform_point(self.tcp_local)
    }
}

/// A bar's hinge: the centre of its end nearest its link's pivot (the origin), along its
/// longest axis.
fn hinge_of(shape: &SharedShape, local: &Pose) -> Vector {
    let half = match shape.as_cuboid() {
        Some(c) => c.half_extents,
        None => return local.translation,
    };
    let k = if half.x >= half.y && half.x >= half.z {
        0
    } else if half.y >= half.z {
        1
    } else {
        2
    };
    let mut axis = Vector::ZERO;
    axis[k] = half[k];
    let (a, b) = (local.transform_point(axis), local.transform_point(-axis));
    if a.length() <= b.length() {
        a
    } else {
        b
    }
}

/// A cylinder of radius `r` and height `h` along the z axis of `pose`, as four boxes turned by
/// 45° each, as long as its diameter and as wide as an edge of the octagon around it: they cover
/// it, reaching at most 8 % of `r` beyond. Boxes because parry's distance and contact between a
/// cylinder (or a convex hull) and a box can be wrong by millimetres near contact, where box
/// against box is exact.
fn octagonal_prism(r: f32, h: f32, pose: Pose) -> [(SharedShape, Pose); 4] {
    let eighth = std::f32::consts::FRAC_PI_8;
    let strip = SharedShape::cuboid(r, r * eighth.tan(), h / 2.0);
    [0.0f32, 1.0, 2.0, 3.0]
        .map(|k| (strip.clone(), pose * Pose::from_rotation(Rotation::from_rotation_z(k * 2.0 * eighth))))
}

/// A solid's shapes and their poses in the frame of the link whose pivot (at HOME) is `pivot`:
/// one box for a cuboid, four for a cylinder (see [`octagonal_prism`]).
pub fn solid_shapes(s: &Solid, turn: Rotation, pivot: Vector) -> Vec<(SharedShape, Pose)> {
    let r = |d: f64| d.to_radians() as f32;
    let solid_rot = Rotation::from_rotation_z(r(s.rot_deg[2]))
        * Rotation::from_rotation_y(r(s.rot_deg[1]))
        * Rotation::from_rotation_x(r(s.rot_deg[0]));
    let at = turn * Vector::new(s.pos[0] as f32, s.pos[1] as f32, s.pos[2] as f32);
    let pose = Pose::from_parts(at - pivot, turn * solid_rot);
    match s.shape {
        Shape::Cuboid { size } => {
            let half = size.map(|x| (x / 2.0) as f32);
            vec![(SharedShape::cuboid(half[0], half[1], half[2]), pose)]
        }
        // SimTwo's cylinders stand along their z axis.
        Shape::Cylinder { radius, height } => octagonal_prism(radius as f32, height as f32, pose).to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_magnet_face_is_the_tcp_of_forward_kinematics() {
        let robot = Robot::default_robot();
        let arm = ArmShapes::from_robot(&robot).unwrap();
        for q in [[0.0, 90.0, -90.0], [30.0, 60.0, -100.0], [-40.0, 120.0, -140.0], [10.0, 45.0, -62.0]] {
            let q = Joints::from(q);
            let links = arm.link_poses(q);
            let tcp = arm.tcp(&links);
            let fk = robot.fk(q);
            for k in 0..3 {
                assert!((tcp[k] as f64 * 1000.0 - fk[k]).abs() < 0.01, "{q:?}: {tcp:?} vs {fk:?}");
            }
            let magnet = arm.pieces.iter().find(|p| p.link == Link::Magnet).unwrap();
            let face = arm.pose_of(magnet, &links).transform_point(Vector::new(0.0, 0.0, -0.0075));
            assert!((face - tcp).length() < 1e-5, "{face:?} vs {tcp:?}");
        }
    }

    #[test]
    fn parallelogram_bars_stay_parallel_and_triangles_level() {
        let robot = Robot::default_robot();
        let arm = ArmShapes::from_robot(&robot).unwrap();
        let piece = |id: &str| arm.pieces.iter().find(|p| p.solid == id).unwrap();
        let (bar, triangle) = (piece("link135"), piece("trialink"));
        assert!(matches!(bar.motion, Motion::Parallel { .. }) && triangle.motion == Motion::Level);
        let home = arm.link_poses(Joints::from([0.0, 90.0, -90.0]));
        let q = arm.link_poses(Joints::from([0.0, 70.0, -120.0]));
        // The triangle translates with the elbow, unturned; the bar turns by φ, as the forearm.
        let (t0, t1) = (arm.pose_of(triangle, &home), arm.pose_of(triangle, &q));
        assert!(t0.rotation.angle_between(t1.rotation) < 1e-5);
        assert!(((t1.translation - t0.translation) - (q[2].translation - home[2].translation)).length() < 1e-5);
        let (b0, b1) = (arm.pose_of(bar, &home), arm.pose_of(bar, &q));
        assert!((b0.rotation.angle_between(b1.rotation) - 50f32.to_radians()).abs() < 1e-4);
        // Its hinge moves as the elbow does.
        let Motion::Parallel { hinge } = bar.motion else { unreachable!() };
        let h = |links: &[Pose; 4], pose: Pose| {
            pose.transform_point(bar.local.inverse_transform_point(hinge) * 1.0) - links[2].translation
        };
        assert!((h(&home, b0) - h(&q, b1)).length() < 1e-5);
    }

    #[test]
    fn every_link_has_shapes() {
        let arm = ArmShapes::from_robot(&Robot::default_robot()).unwrap();
        for l in [Link::Turntable, Link::UpperArm, Link::Forearm, Link::Tool, Link::Magnet] {
            assert!(arm.pieces.iter().any(|p| p.link == l), "{l:?}");
        }
    }
}
