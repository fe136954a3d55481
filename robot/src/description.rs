//! The robot description file: the arm's geometry, limits, servos, motor, controller and twin,
//! parsed from TOML and validated (`robots/eezybot-mk2.toml` is built in). Numbers about the arm
//! live there, never in code. Reading files is the caller's: it passes a [`ReadText`], used for
//! the description and for the files it names (its twin model).

use crate::coords::Joints;
use crate::kinematics::{Geometry, IkError, Point, ReachCheck};
use crate::limits::{LimitBreak, Limits, LIMIT_TOLERANCE_DEG};
pub use crate::section::{Controller, Home, Magnet, MotionLimits, Motor, Sensor};
use crate::servo::{Coordinate, Servo};
use serde::{Deserialize, Serialize};
use std::format;
use std::path::{Path, PathBuf};
use std::string::{String, ToString};
use std::sync::Arc;
use std::vec::Vec;

/// Reads a text file: the caller's way to the file system (its guards, its errors).
pub type ReadText = Arc<dyn Fn(&Path) -> Result<String, String> + Send + Sync>;

/// A reader for callers that allow only built-in descriptions: every file is refused.
pub fn no_files() -> ReadText {
    Arc::new(|_: &Path| Err("no files can be read here, only built-in descriptions".to_string()))
}

/// The built-in descriptions: name and TOML text.
pub const BUILT_IN: [(&str, &str); 1] = [("eezybot-mk2", include_str!("../../robots/eezybot-mk2.toml"))];

/// Files the built-in descriptions refer to (their twin models), by name.
pub const BUILT_IN_FILES: [(&str, &str); 1] =
    [("eezybot-mk2.simtwo.xml", include_str!("../../robots/eezybot-mk2.simtwo.xml"))];

/// The name of the description used when none is chosen.
pub const DEFAULT: &str = "eezybot-mk2";

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Robot {
    pub name: String,
    pub geometry: Geometry,
    pub limits: Limits,
    pub home: Home,
    pub motion: MotionLimits,
    /// Servos 1–3: j1, j2, φ.
    #[serde(deserialize_with = "three_servos")]
    pub servos: [Servo; 3],
    pub motor: Motor,
    pub controller: Controller,
    pub twin: Twin,
    /// The electromagnet at the tool (defaults: the built-in arm's).
    #[serde(default)]
    pub magnet: Magnet,
    /// How the twin's controllers read the joints (defaults: the built-in arm's, ideal encoders).
    #[serde(default)]
    pub sensor: Sensor,
    /// Where the description's file is and how it was read, for the files it names; `None`
    /// when built in.
    #[serde(skip)]
    pub origin: Option<Origin>,
}

/// The folder of a description's file and the reader that read it.
#[derive(Clone)]
pub struct Origin {
    pub dir: PathBuf,
    pub read: ReadText,
}

impl std::fmt::Debug for Origin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Origin").field("dir", &self.dir).finish_non_exhaustive()
    }
}

/// Two origins are the same folder (the readers are not compared).
impl PartialEq for Origin {
    fn eq(&self, other: &Origin) -> bool {
        self.dir == other.dir
    }
}

/// How the digital twin builds the arm.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Twin {
    /// A SimTwo XML model whose solids give the links their shapes and masses.
    pub model: String,
    /// The model's turn about z to face +x at j1 = 0 (degrees).
    pub model_turn_deg: f64,
    /// The model's solids in each link.
    pub fixed: Vec<String>,
    pub turntable: Vec<String>,
    pub upper_arm: Vec<String>,
    pub forearm: Vec<String>,
    pub tool: Vec<String>,
    /// Solids of the links above that keep their orientation as their link moves (the
    /// parallelogram's triangle at the elbow): for collisions, they follow their link's pivot only.
    #[serde(default)]
    pub level: Vec<String>,
    /// Bars of the parallelograms: parallel to their link, hinged at their end nearest its pivot on
    /// a solid that keeps its orientation. For collisions, they turn with their link about that end.
    #[serde(default)]
    pub parallel: Vec<String>,
    /// A whole multiple of `controller.rate_hz`: the controller runs on exactly its period.
    pub physics_hz: f64,
}

/// `[[servos]]`: three, one per actuated coordinate (a shorter or longer list is refused naming
/// the field).
fn three_servos<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[Servo; 3], D::Error> {
    let servos = Vec::<Servo>::deserialize(d)?;
    let n = servos.len();
    <[Servo; 3]>::try_from(servos)
        .map_err(|_| serde::de::Error::custom(format!("servos: there must be 3 servos, one per coordinate, not {n}")))
}

/// Why a description cannot be used.
#[derive(Clone, Debug, PartialEq)]
pub enum LoadError {
    /// The file cannot be read (E001).
    Io { path: PathBuf, message: String },
    /// The text is not a valid description (E500); the message names the field.
    Invalid { source: String, message: String },
    /// No built-in description has this name (E500).
    Unknown { name: String },
}

impl std::fmt::Display for LoadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LoadError::Io { path, message } => write!(f, "cannot read robot description {}: {message}", path.display()),
            LoadError::Invalid { source, message } => write!(f, "robot description {source} is invalid: {message}"),
            LoadError::Unknown { name } => {
                let names: Vec<&str> = BUILT_IN.iter().map(|(n, _)| *n).collect();
                write!(f, "no built-in robot description is named `{name}` (built in: {})", names.join(", "))
            }
        }
    }
}

/// A TOML error in one line: "at line 13, column 1: unknown field `d1_cm`, expected …".
fn toml_message(text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let place = lines.first().map(|l| l.trim_start_matches("TOML parse error ").trim()).unwrap_or("");
    let what = lines
        .iter()
        .rev()
        .find(|l| !l.trim().is_empty() && !l.trim_start().starts_with('|') && !l.contains(" | "))
        .map(|l| l.trim())
        .unwrap_or("");
    if what.is_empty() || lines.len() == 1 {
        text.trim().to_string()
    } else {
        format!("{place}: {what}")
    }
}

/// Where a description comes from: a built-in one, or a file.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    BuiltIn { name: &'static str, text: &'static str },
    File(PathBuf),
}

/// Resolves a spec: a value ending in `.toml` is a file path, relative to `base` if given;
/// anything else names a built-in description.
pub fn resolve(spec: &str, base: Option<&Path>) -> Result<Source, LoadError> {
    if spec.ends_with(".toml") {
        Ok(Source::File(match base {
            Some(b) if Path::new(spec).is_relative() => b.join(spec),
            _ => PathBuf::from(spec),
        }))
    } else {
        BUILT_IN
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(spec))
            .map(|(name, text)| Source::BuiltIn { name, text })
            .ok_or_else(|| LoadError::Unknown { name: spec.to_string() })
    }
}

impl Robot {
    /// The default description.
    pub fn default_robot() -> Robot {
        Robot::from_toml(BUILT_IN[0].1, DEFAULT).unwrap_or_else(|e| panic!("the built-in description is valid: {e}"))
    }

    /// Loads a description (see [`resolve`]), reading a file with `read`.
    pub fn load(spec: &str, base: Option<&Path>, read: &ReadText) -> Result<Robot, LoadError> {
        match resolve(spec, base)? {
            Source::BuiltIn { name, text } => Robot::from_toml(text, name),
            Source::File(path) => {
                let text = read(&path).map_err(|message| LoadError::Io { path: path.clone(), message })?;
                let mut robot = Robot::from_toml(&text, &path.display().to_string())?;
                let dir = path.parent().map(|p| p.to_path_buf()).unwrap_or_default();
                robot.origin = Some(Origin { dir, read: read.clone() });
                Ok(robot)
            }
        }
    }

    /// Parses and validates a description's text; `source` names it in messages.
    pub fn from_toml(text: &str, source: &str) -> Result<Robot, LoadError> {
        let invalid = |message: String| LoadError::Invalid { source: source.to_string(), message };
        // A UTF-8 byte order mark (as some editors write) is not part of the description.
        let text = text.strip_prefix('\u{FEFF}').unwrap_or(text);
        let robot: Robot = toml::from_str(text).map_err(|e| invalid(toml_message(&e.to_string())))?;
        robot.validate().map_err(invalid)?;
        Ok(robot)
    }

    /// Where a file the description names (its twin model) is, if the description came from a
    /// file (a built-in one names built-in files).
    pub fn file_path(&self, name: &str) -> Option<PathBuf> {
        self.origin.as_ref().map(|o| o.dir.join(name))
    }

    /// The text of a file the description names (its twin model): next to the description's
    /// file, read by the reader that read it, or built in.
    pub fn read_file(&self, name: &str) -> Result<String, LoadError> {
        match &self.origin {
            Some(origin) => {
                let path = origin.dir.join(name);
                (origin.read)(&path).map_err(|message| LoadError::Io { path, message })
            }
            None => BUILT_IN_FILES
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(_, t)| t.to_string())
                .ok_or_else(|| LoadError::Io { path: PathBuf::from(name), message: "not a built-in file".into() }),
        }
    }

    /// Forward kinematics: the TCP position of joint angles (any angles, limits or not).
    #[inline]
    pub fn fk(&self, q: impl Into<Joints>) -> Point {
        self.geometry.fk(q.into())
    }

    /// Inverse kinematics: the joint angles that put the TCP at `p`, within every limit.
    #[inline]
    pub fn ik(&self, p: Point) -> Result<Joints, IkError> {
        self.geometry.ik(&self.limits, p)
    }

    /// Inverse kinematics with the description's elbow branch, ignoring limits.
    #[inline]
    pub fn ik_unlimited(&self, p: Point) -> Result<Joints, IkError> {
        self.geometry.ik_unlimited(p)
    }

    /// [`Limits::check`] with the host's tolerance ([`LIMIT_TOLERANCE_DEG`]).
    #[inline]
    pub fn check_limits(&self, q: impl Into<Joints>) -> Result<(), LimitBreak> {
        self.limits.check(q.into(), LIMIT_TOLERANCE_DEG)
    }

    /// The fast reachability test for points along a path.
    #[inline]
    pub fn reach_check(&self) -> ReachCheck<'_> {
        ReachCheck::new(&self.geometry, &self.limits)
    }

    /// FK of HOME.
    #[inline]
    pub fn home_point(&self) -> Point {
        self.fk(self.home.joints_deg)
    }

    /// Checks that every number makes sense, naming the first field that does not.
    pub fn validate(&self) -> Result<(), String> {
        let g = &self.geometry;
        let finite =
            |field: &str, v: f64| if v.is_finite() { Ok(()) } else { Err(format!("{field} is not a finite number")) };
        let positive = |field: &str, v: f64| {
            finite(field, v)?;
            if v > 0.0 {
                Ok(())
            } else {
                Err(format!("{field} must be positive, but is {v}"))
            }
        };
        if self.name.trim().is_empty() {
            return Err("name must not be empty".into());
        }
        positive("geometry.d2_mm", g.d2_mm)?;
        positive("geometry.d3_mm", g.d3_mm)?;
        for (f, v) in
            [("geometry.d1_mm", g.d1_mm), ("geometry.tool_dx_mm", g.tool_dx_mm), ("geometry.tool_dz_mm", g.tool_dz_mm)]
        {
            finite(f, v)?;
            if v < 0.0 && f != "geometry.tool_dz_mm" {
                return Err(format!("{f} must not be negative, but is {v}"));
            }
        }
        let names = ["limits.j1_deg", "limits.j2_deg", "limits.j3_deg", "limits.phi_deg"];
        for (k, name) in names.iter().enumerate() {
            let [lo, hi] = self.limits.limit(k);
            finite(name, lo)?;
            finite(name, hi)?;
            if lo > hi {
                return Err(format!("{name}: the minimum {lo} is above the maximum {hi}"));
            }
            if lo < -360.0 || hi > 360.0 {
                return Err(format!("{name}: limits must lie within -360..360 degrees"));
            }
        }
        for (k, v) in self.home.joints_deg.to_array().into_iter().enumerate() {
            finite(&format!("home.joints_deg[{k}]"), v)?;
        }
        if let Err(b) = self.limits.check(self.home.joints_deg, LIMIT_TOLERANCE_DEG) {
            let name = ["j1", "j2", "j3", "phi = j2 + j3"][b.coordinate];
            let [lo, hi] = b.limit;
            return Err(format!("home.joints_deg: {name} = {} is outside its limits {lo}..{hi}", b.value));
        }
        let m = &self.motion;
        for k in 0..3 {
            positive(&format!("motion.max_speed_deg_s[{k}]"), m.max_speed_deg_s[k])?;
            positive(&format!("motion.max_accel_deg_s2[{k}]"), m.max_accel_deg_s2[k])?;
            positive(&format!("motion.max_jerk_deg_s3[{k}]"), m.max_jerk_deg_s3[k])?;
        }
        positive("motion.max_tcp_speed_mm_s", m.max_tcp_speed_mm_s)?;
        positive("motion.max_tcp_accel_mm_s2", m.max_tcp_accel_mm_s2)?;
        positive("motion.max_tcp_jerk_mm_s3", m.max_tcp_jerk_mm_s3)?;
        positive("motion.following_error_deg", m.following_error_deg)?;
        for (i, (s, want)) in self.servos.iter().zip([Coordinate::J1, Coordinate::J2, Coordinate::Phi]).enumerate() {
            let field = format!("servos[{i}]");
            if s.coordinate != want {
                return Err(format!(
                    "{field}.coordinate: servo {} drives {:?}, expected {:?}",
                    i + 1,
                    s.coordinate,
                    want
                )
                .to_lowercase());
            }
            finite(&format!("{field}.offset_deg"), s.offset_deg)?;
            finite(&format!("{field}.gain"), s.gain)?;
            if s.gain == 0.0 {
                return Err(format!("{field}.gain must not be zero"));
            }
            positive(&format!("{field}.pulse_min_us"), s.pulse_min_us)?;
            if s.pulse_max_us <= s.pulse_min_us || !s.pulse_max_us.is_finite() {
                return Err(format!("{field}.pulse_max_us must be above pulse_min_us"));
            }
            // Every coordinate inside its limits must map to a servo angle within 0..180.
            let [lo, hi] = self.limits.limit(if i == 2 { 3 } else { i });
            for q in [lo, hi] {
                let a = s.offset_deg + s.gain * q;
                if !(-1e-9..=180.0 + 1e-9).contains(&a) {
                    return Err(format!(
                        "{field}: at {} = {q} degrees the servo angle would be {a} degrees, outside 0..180",
                        ["j1", "j2", "phi"][i]
                    ));
                }
            }
        }
        let mo = &self.motor;
        for (f, v) in [
            ("motor.resistance_ohm", mo.resistance_ohm),
            ("motor.back_emf_v_s_rad", mo.back_emf_v_s_rad),
            ("motor.inertia_kg_m2", mo.inertia_kg_m2),
            ("motor.supply_v", mo.supply_v),
            ("motor.current_limit_a", mo.current_limit_a),
        ] {
            positive(f, v)?;
        }
        for (f, v) in
            [("motor.viscous_friction", mo.viscous_friction), ("motor.coulomb_friction_nm", mo.coulomb_friction_nm)]
        {
            finite(f, v)?;
            if v < 0.0 {
                return Err(format!("{f} must not be negative, but is {v}"));
            }
        }
        for (k, r) in mo.gear_ratio.iter().enumerate() {
            positive(&format!("motor.gear_ratio[{k}]"), *r)?;
        }
        let c = &self.controller;
        positive("controller.rate_hz", c.rate_hz)?;
        positive("controller.pi_a1", c.pi_a1)?;
        finite("controller.pi_b1", c.pi_b1)?;
        finite("controller.pi_b0", c.pi_b0)?;
        finite("controller.feedforward", c.feedforward)?;
        positive("controller.position_gain_per_s", c.position_gain_per_s)?;
        let t = &self.twin;
        positive("twin.physics_hz", t.physics_hz)?;
        if t.physics_hz > 20_000.0 {
            return Err(format!("twin.physics_hz must be at most 20000 Hz, but is {}", t.physics_hz));
        }
        finite("twin.model_turn_deg", t.model_turn_deg)?;
        for (f, v) in [
            ("twin.turntable", &t.turntable),
            ("twin.upper_arm", &t.upper_arm),
            ("twin.forearm", &t.forearm),
            ("twin.tool", &t.tool),
        ] {
            if v.is_empty() {
                return Err(format!("{f} must name at least one solid of the model"));
            }
        }
        let mg = &self.magnet;
        for (f, v) in [
            ("magnet.holding_force_n", mg.holding_force_n),
            ("magnet.face_mm", mg.face_mm),
            ("magnet.falloff_mm", mg.falloff_mm),
            ("magnet.reach_mm", mg.reach_mm),
            ("magnet.height_mm", mg.height_mm),
            ("magnet.touch_mm", mg.touch_mm),
        ] {
            positive(f, v)?;
            if v > 1000.0 {
                return Err(format!("{f} must be at most 1000, but is {v}"));
            }
        }
        finite("magnet.friction", mg.friction)?;
        if mg.friction < 0.0 {
            return Err(format!("magnet.friction must not be negative, but is {}", mg.friction));
        }
        let per_period = t.physics_hz / self.controller.rate_hz;
        if per_period < 1.0 || (per_period - per_period.round()).abs() > 1e-9 || per_period > 1e6 {
            return Err(format!(
                "twin.physics_hz must be a whole multiple of controller.rate_hz ({} Hz), so that the controller runs on exactly its period: {} Hz is {per_period} steps a period",
                self.controller.rate_hz, t.physics_hz
            ));
        }
        let s = &self.sensor;
        finite("sensor.noise_deg", s.noise_deg)?;
        if !(0.0..=90.0).contains(&s.noise_deg) {
            return Err(format!("sensor.noise_deg must lie within 0..90 degrees, but is {}", s.noise_deg));
        }
        if !(s.filter_alpha > 0.0 && s.filter_alpha <= 1.0) {
            return Err(format!("sensor.filter_alpha must lie in (0, 1] (1: no filtering), but is {}", s.filter_alpha));
        }
        finite("magnet.mass_g", self.magnet.mass_g)?;
        if self.magnet.mass_g < 0.0 || self.magnet.mass_g > 1e5 {
            return Err(format!("magnet.mass_g must lie within 0..100000 g, but is {}", self.magnet.mass_g));
        }
        for (f, v) in [("twin.level", &t.level), ("twin.parallel", &t.parallel)] {
            let links = [&t.turntable, &t.upper_arm, &t.forearm, &t.tool];
            if let Some(s) = v.iter().find(|s| !links.iter().any(|l| l.contains(s))) {
                return Err(format!("{f}: '{s}' is in no link (twin.turntable, upper_arm, forearm or tool)"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
