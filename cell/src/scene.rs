//! Scenes: a table, fixtures (pedestals, feeders, pallets) and ferromagnetic parts, from a TOML
//! file; the clearance the arm must keep from them.
//!
//! ```toml
//! name = "pick and place cell"
//! clearance_mm = 2             # optional: what armc check keeps between the arm and the cell
//! [table]                      # optional: its top is the base plane, z = 0
//! size_mm = [600, 600]         # x, y
//! center_mm = [150, 0]
//! [[fixtures]]
//! name = "feeder"
//! size_mm = [60, 140, 70]      # x, y, z
//! center_mm = [240, -105, 35]
//! [[parts]]
//! name = "cube 1"
//! size_mm = [20, 20, 20]
//! mass_g = 8
//! center_mm = [240, -60, 80]
//! ```

use serde::Deserialize;

/// The clearance when a scene sets none (mm).
pub const DEFAULT_CLEARANCE_MM: f64 = 2.0;
/// At most this many fixtures, and as many parts, in a scene: a cell, not a warehouse.
pub const MAX_OBJECTS: usize = 1000;
/// Sizes and positions within this many millimetres (100 m): anything beyond is a typo.
pub const MAX_MM: f64 = 100_000.0;

#[derive(Clone, Debug, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    #[serde(default)]
    pub name: String,
    /// What the arm and the part it carries must keep from everything else (mm).
    #[serde(default)]
    pub clearance_mm: Option<f64>,
    #[serde(default)]
    pub table: Option<Table>,
    #[serde(default)]
    pub fixtures: Vec<Fixture>,
    #[serde(default)]
    pub parts: Vec<Part>,
}

/// The table the base stands on: its top is z = 0.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Table {
    /// x, y.
    pub size_mm: [f64; 2],
    /// x, y of its centre.
    #[serde(default)]
    pub center_mm: [f64; 2],
    #[serde(default = "default_thickness")]
    pub thickness_mm: f64,
}

fn default_thickness() -> f64 {
    20.0
}

#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fixture {
    pub name: String,
    pub size_mm: [f64; 3],
    pub center_mm: [f64; 3],
}

#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Part {
    pub name: String,
    pub size_mm: [f64; 3],
    pub mass_g: f64,
    pub center_mm: [f64; 3],
}

impl Scene {
    /// Parses and checks a scene; `source` names it in messages.
    pub fn from_toml(text: &str, source: &str) -> Result<Scene, String> {
        let scene: Scene = toml::from_str(text).map_err(|e| format!("scene {source}: {}", e.to_string().trim()))?;
        scene.validate().map_err(|e| format!("scene {source}: {e}"))?;
        Ok(scene)
    }

    fn validate(&self) -> Result<(), String> {
        for (kind, n) in [("fixtures", self.fixtures.len()), ("parts", self.parts.len())] {
            if n > MAX_OBJECTS {
                return Err(format!("{n} {kind}: a scene holds at most {MAX_OBJECTS}"));
            }
        }
        let size_ok = |s: &f64| s.is_finite() && *s > 0.0 && *s <= MAX_MM;
        let place_ok = |c: &f64| c.is_finite() && c.abs() <= MAX_MM;
        for (kind, name, size, center) in self
            .fixtures
            .iter()
            .map(|f| ("fixture", &f.name, f.size_mm, f.center_mm))
            .chain(self.parts.iter().map(|p| ("part", &p.name, p.size_mm, p.center_mm)))
        {
            if !size.iter().all(size_ok) {
                return Err(format!("{kind} '{name}': size_mm must be positive and at most {MAX_MM} mm"));
            }
            if !center.iter().all(place_ok) {
                return Err(format!("{kind} '{name}': center_mm must be finite and within {MAX_MM} mm"));
            }
        }
        for p in &self.parts {
            if !(p.mass_g.is_finite() && p.mass_g > 0.0 && p.mass_g <= 1e6) {
                return Err(format!("part '{}': mass_g must be positive and at most 1000 kg", p.name));
            }
        }
        if let Some(t) = &self.table {
            if !(t.size_mm.iter().all(size_ok) && size_ok(&t.thickness_mm)) {
                return Err(format!("table: size_mm and thickness_mm must be positive and at most {MAX_MM} mm"));
            }
            if !t.center_mm.iter().all(place_ok) {
                return Err(format!("table: center_mm must be finite and within {MAX_MM} mm"));
            }
        }
        if let Some(c) = self.clearance_mm {
            if !(c.is_finite() && (0.0..=100.0).contains(&c)) {
                return Err(format!("clearance_mm must lie in [0, 100] mm, but is {c}"));
            }
        }
        Ok(())
    }

    /// The clearance the arm keeps (mm).
    pub fn clearance(&self) -> f64 {
        self.clearance_mm.unwrap_or(DEFAULT_CLEARANCE_MM)
    }

    /// The table as a fixture (named "table", its top at z = 0), if the scene has one.
    pub fn table_fixture(&self) -> Option<Fixture> {
        self.table.as_ref().map(|t| Fixture {
            name: "table".into(),
            size_mm: [t.size_mm[0], t.size_mm[1], t.thickness_mm],
            center_mm: [t.center_mm[0], t.center_mm[1], -t.thickness_mm / 2.0],
        })
    }

    /// Everything that does not move: the table (first, if any) and the fixtures.
    pub fn fixed(&self) -> Vec<Fixture> {
        self.table_fixture().into_iter().chain(self.fixtures.iter().cloned()).collect()
    }
}
