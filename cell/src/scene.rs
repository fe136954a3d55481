//! Scenes: fixtures (tables, pedestals, pallets) and ferromagnetic parts, from a TOML file.
//!
//! ```toml
//! name = "pick and place cell"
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

#[derive(Clone, Debug, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    #[serde(default)]
    pub name: String,
    #[serde(default)]
    pub fixtures: Vec<Fixture>,
    #[serde(default)]
    pub parts: Vec<Part>,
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
        for (kind, name, size) in scene
            .fixtures
            .iter()
            .map(|f| ("fixture", &f.name, f.size_mm))
            .chain(scene.parts.iter().map(|p| ("part", &p.name, p.size_mm)))
        {
            if size.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
                return Err(format!("scene {source}: {kind} '{name}': size_mm must be positive"));
            }
        }
        for p in &scene.parts {
            if !(p.mass_g.is_finite() && p.mass_g > 0.0) {
                return Err(format!("scene {source}: part '{}': mass_g must be positive", p.name));
            }
            if p.center_mm.iter().any(|c| !c.is_finite()) {
                return Err(format!("scene {source}: part '{}': center_mm must be finite", p.name));
            }
        }
        Ok(scene)
    }
}
