//! Scenes: the table, fixtures (pedestals, feeders, pallets), parts and goals, from a TOML file;
//! the clearance the arm must keep from them.
//!
//! ```toml
//! name = "pick and place cell"
//! clearance_mm = 2             # optional: what armc check keeps between the arm and the cell
//! [table]                      # optional: its top is the base plane, z = 0 (without one, parts
//! size_mm = [600, 600]         # that fall below z = 0 are lost all the same); x, y
//! center_mm = [150, 0]         # x, y of its centre; thickness_mm = 20 by default
//! [[fixtures]]
//! name = "feeder"
//! size_mm = [60, 140, 70]      # x, y, z
//! center_mm = [240, -105, 35]
//! [[parts]]
//! name = "cube 1"
//! size_mm = [20, 20, 20]
//! mass_g = 63                  # 20 mm of steel (7.85 g/cm³)
//! center_mm = [240, -60, 80]
//! [[goals]]
//! part = "cube 1"
//! center_mm = [200, 100, 80]   # where its centre must end
//! tolerance_mm = 5
//! ```

use serde::Deserialize;

/// The clearance when a scene sets none (mm).
pub const DEFAULT_CLEARANCE_MM: f64 = 2.0;

/// A scene larger than this is refused (a typo, or hostile input), so the twin stays fast.
pub const MAX_PARTS: usize = 1000;
pub const MAX_FIXTURES: usize = 1000;
/// No size or coordinate is larger than this (mm): 100 m.
pub const MAX_MM: f64 = 100_000.0;
/// No part weighs more than this (g): 1 t.
pub const MAX_MASS_G: f64 = 1.0e6;
/// No size is smaller than this (mm), no part lighter than this (g): a typo, not a part.
pub const MIN_MM: f64 = 0.1;
pub const MIN_MASS_G: f64 = 0.1;
/// Parts that overlap each other or a fixture by more than this where the scene puts them are
/// refused (E501): the twin would fling them apart at its first step (mm).
pub const OVERLAP_MM: f64 = 0.1;

#[derive(Clone, Debug, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    #[serde(default)]
    pub name: String,
    /// What the arm and the part it carries must keep from everything else (mm).
    #[serde(default)]
    pub clearance_mm: Option<f64>,
    /// The surface the cell stands on, if the scene states one.
    #[serde(default)]
    pub table: Option<Table>,
    #[serde(default)]
    pub fixtures: Vec<Fixture>,
    #[serde(default)]
    pub parts: Vec<Part>,
    /// Where parts must end: the twin reports how many of these a run met.
    #[serde(default)]
    pub goals: Vec<Goal>,
}

/// The table the base stands on: its top is z = 0.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Table {
    /// x, y.
    #[serde(deserialize_with = "armc_robot::strict::array")]
    pub size_mm: [f64; 2],
    /// x, y of its centre.
    #[serde(default, deserialize_with = "armc_robot::strict::array")]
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
    #[serde(deserialize_with = "armc_robot::strict::array")]
    pub size_mm: [f64; 3],
    #[serde(deserialize_with = "armc_robot::strict::array")]
    pub center_mm: [f64; 3],
}

#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Part {
    pub name: String,
    #[serde(deserialize_with = "armc_robot::strict::array")]
    pub size_mm: [f64; 3],
    pub mass_g: f64,
    #[serde(deserialize_with = "armc_robot::strict::array")]
    pub center_mm: [f64; 3],
    /// Steel (the magnet pulls it) or not (it only blocks the magnet's pull); steel by default.
    #[serde(default = "yes")]
    pub magnetic: bool,
}

fn yes() -> bool {
    true
}

/// A part's place at the end of a run: its centre within `tolerance_mm` of `center_mm`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Goal {
    pub part: String,
    #[serde(deserialize_with = "armc_robot::strict::array")]
    pub center_mm: [f64; 3],
    pub tolerance_mm: f64,
}

impl Scene {
    /// Parses and checks a scene; `source` names it in messages.
    pub fn from_toml(text: &str, source: &str) -> Result<Scene, String> {
        // A UTF-8 byte order mark (as some editors on Windows write) is not part of the scene.
        let text = text.strip_prefix('\u{FEFF}').unwrap_or(text);
        let scene: Scene = toml::from_str(text).map_err(|e| format!("scene {source}: {}", e.to_string().trim()))?;
        scene.validate().map_err(|e| format!("scene {source}: {e}"))?;
        // An empty file is a mistake (a save that failed, the wrong file); an empty cell says so by
        // its name at least (`name = "the arm alone"`).
        if scene == Scene::default() {
            return Err(format!(
                "scene {source}: it states nothing — no table, fixture, part or name (an empty file is no cell)"
            ));
        }
        Ok(scene)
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

    /// Every fixed box of the cell: the table (first, named "table") and the fixtures.
    pub fn solids(&self) -> impl Iterator<Item = Fixture> + '_ {
        self.table_fixture().into_iter().chain(self.fixtures.iter().cloned())
    }

    /// Everything that does not move, as a list: the table (first, if any) and the fixtures.
    pub fn fixed(&self) -> Vec<Fixture> {
        self.solids().collect()
    }

    /// How the cell's objects are named to people, by `check` and the twin alike: the `i`-th of
    /// [`Scene::solids`] ("the table", "fixture 'feeder'").
    pub fn solid_name(&self, i: usize, solid: &Fixture) -> String {
        if self.table.is_some() && i == 0 {
            "the table".into()
        } else {
            format!("fixture '{}'", solid.name)
        }
    }

    /// A part's name for people: "part 'cube 2'".
    pub fn part_name(name: &str) -> String {
        format!("part '{name}'")
    }

    /// The floor: a part whose centre falls below it has left the cell (the table's top, z = 0,
    /// with or without a table).
    pub fn floor_mm(&self) -> f64 {
        0.0
    }

    /// Parts that overlap another part, a fixture or the table by more than [`OVERLAP_MM`] where
    /// the scene puts them: the first such pair, "part 'a' and part 'b' overlap by 3.0 mm".
    /// Touching is no overlap: parts rest on the table, on fixtures and on each other.
    pub fn overlap(&self) -> Option<String> {
        let depth = |a: ([f64; 3], [f64; 3]), b: ([f64; 3], [f64; 3])| {
            (0..3).map(|k| (a.1[k] + b.1[k]) / 2.0 - (a.0[k] - b.0[k]).abs()).fold(f64::INFINITY, f64::min)
        };
        let solids: Vec<(String, Fixture)> =
            self.solids().enumerate().map(|(i, f)| (self.solid_name(i, &f), f)).collect();
        for (i, p) in self.parts.iter().enumerate() {
            let a = (p.center_mm, p.size_mm);
            let others = self.parts[i + 1..]
                .iter()
                .map(|q| (Scene::part_name(&q.name), (q.center_mm, q.size_mm)))
                .chain(solids.iter().map(|(n, f)| (n.clone(), (f.center_mm, f.size_mm))));
            for (name, b) in others {
                let d = depth(a, b);
                if d > OVERLAP_MM {
                    return Some(format!(
                        "{} and {name} overlap by {d:.1} mm where the scene puts them",
                        Scene::part_name(&p.name)
                    ));
                }
            }
        }
        None
    }

    /// Checks sizes, masses, positions, names and goals, naming what is wrong.
    pub fn validate(&self) -> Result<(), String> {
        if self.parts.len() > MAX_PARTS {
            return Err(format!("{} parts, more than the {MAX_PARTS} a scene may have", self.parts.len()));
        }
        if self.fixtures.len() > MAX_FIXTURES {
            return Err(format!("{} fixtures, more than the {MAX_FIXTURES} a scene may have", self.fixtures.len()));
        }
        if self.goals.len() > MAX_PARTS {
            return Err(format!("{} goals, more than the {MAX_PARTS} a scene may have", self.goals.len()));
        }
        let boxes = self
            .solids()
            .map(|f| ("fixture", f.name, f.size_mm, f.center_mm))
            .chain(self.parts.iter().map(|p| ("part", p.name.clone(), p.size_mm, p.center_mm)));
        for (kind, name, size, center) in boxes {
            if size.iter().any(|s| !(s.is_finite() && *s >= MIN_MM && *s <= MAX_MM)) {
                return Err(format!("{kind} '{name}': size_mm must lie within {MIN_MM}..{MAX_MM} mm"));
            }
            if center.iter().any(|c| !(c.is_finite() && c.abs() <= MAX_MM)) {
                return Err(format!("{kind} '{name}': center_mm must be finite and within {MAX_MM} mm"));
            }
        }
        for (i, p) in self.parts.iter().enumerate() {
            if !(p.mass_g.is_finite() && p.mass_g >= MIN_MASS_G && p.mass_g <= MAX_MASS_G) {
                return Err(format!("part '{}': mass_g must lie within {MIN_MASS_G}..{MAX_MASS_G} g", p.name));
            }
            if p.name.trim().is_empty() {
                return Err(format!("part {}: name must not be empty", i + 1));
            }
        }
        let mut names: Vec<&str> = self.parts.iter().map(|p| p.name.as_str()).collect();
        names.sort_unstable();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            return Err(format!("two parts are named '{}': goals name parts, so names must differ", w[0]));
        }
        for g in &self.goals {
            if names.binary_search(&g.part.as_str()).is_err() {
                return Err(format!("goal for '{}': the scene has no part of that name", g.part));
            }
            if g.center_mm.iter().any(|c| !(c.is_finite() && c.abs() <= MAX_MM)) {
                return Err(format!("goal for '{}': center_mm must be finite and within {MAX_MM} mm", g.part));
            }
            if !(g.tolerance_mm.is_finite() && g.tolerance_mm > 0.0) {
                return Err(format!("goal for '{}': tolerance_mm must be positive", g.part));
            }
        }
        if let Some(t) = &self.table {
            if !(t.thickness_mm.is_finite() && t.thickness_mm > 0.0 && t.thickness_mm <= MAX_MM) {
                return Err(format!("table: thickness_mm must be positive and at most {MAX_MM} mm"));
            }
        }
        if let Some(c) = self.clearance_mm {
            if !(c.is_finite() && (0.0..=100.0).contains(&c)) {
                return Err(format!("clearance_mm must lie in [0, 100] mm, but is {c}"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PART: &str = "[[parts]]\nname='a'\nsize_mm=[20,20,20]\nmass_g=63\ncenter_mm=[0,0,10]\n";

    #[test]
    fn a_scene_with_a_table_and_goals_parses() {
        let text = format!(
            "[table]\nsize_mm=[600,600]\ncenter_mm=[150,0]\n{PART}[[goals]]\npart='a'\ncenter_mm=[1,2,10]\ntolerance_mm=3\n"
        );
        let s = Scene::from_toml(&text, "s").unwrap();
        assert_eq!(s.floor_mm(), 0.0);
        assert_eq!(s.solids().next().unwrap().name, "table");
        assert!(s.parts[0].magnetic);
        assert_eq!(s.goals[0].tolerance_mm, 3.0);
        assert_eq!(Scene::default().floor_mm(), 0.0);
    }

    #[test]
    fn a_byte_order_mark_is_skipped() {
        let with_bom = Scene::from_toml(&format!("\u{FEFF}{PART}"), "s").unwrap();
        assert_eq!(with_bom.parts[0].name, "a");
        // Only at the start: elsewhere it is a character like any other, and TOML refuses it.
        assert!(Scene::from_toml(&format!("{PART}\u{FEFF}"), "s").is_err());
    }

    #[test]
    fn nonsense_is_refused_with_its_name() {
        let bad = |text: &str, word: &str| {
            let e = Scene::from_toml(text, "cell.toml").unwrap_err();
            assert!(e.contains(word) && e.contains("cell.toml"), "{e}");
        };
        bad(&PART.replace("[20,20,20]", "[0,20,20]"), "size_mm");
        bad(&PART.replace("[20,20,20]", "[1e300,20,20]"), "size_mm");
        bad(&PART.replace("mass_g=63", "mass_g=nan"), "mass_g");
        bad(&PART.replace("[0,0,10]", "[0,inf,10]"), "center_mm");
        bad(&format!("{PART}{PART}"), "two parts");
        bad(&format!("{PART}[[goals]]\npart='b'\ncenter_mm=[0,0,0]\ntolerance_mm=1\n"), "'b'");
        bad(&format!("{PART}[[goals]]\npart='a'\ncenter_mm=[0,0,0]\ntolerance_mm=0\n"), "tolerance_mm");
        bad("[table]\nsize_mm=[1,-1]\ncenter_mm=[0,0]\n", "table");
        bad("[table]\nsize_mm=[1,1]\nthickness_mm=0\n", "table");
        bad("clearance_mm = -1\n", "clearance_mm");
        let many: String = (0..=MAX_PARTS)
            .map(|i| format!("[[parts]]\nname='{i}'\nsize_mm=[1,1,1]\nmass_g=1\ncenter_mm=[0,0,0]\n"))
            .collect();
        bad(&many, "parts");
    }
}
