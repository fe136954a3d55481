//! Reads a SimTwo robot model (the `<robot>` XML of the dissertation's Annex A): its solids —
//! cuboids and cylinders with mass, size, position and rotation. Joints come from the robot
//! description instead (see the model file's header for why).

/// The shape of a solid, in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    Cuboid {
        size: [f64; 3],
    },
    /// Along the solid's z axis.
    Cylinder {
        radius: f64,
        height: f64,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Solid {
    pub id: String,
    pub shape: Shape,
    /// kg.
    pub mass: f64,
    /// Its centre in the model's frame, metres.
    pub pos: [f64; 3],
    /// Rotation about x, y and z in degrees (applied in that order).
    pub rot_deg: [f64; 3],
}

#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub solids: Vec<Solid>,
}

impl Model {
    pub fn solid(&self, id: &str) -> Option<&Solid> {
        self.solids.iter().find(|s| s.id == id)
    }
}

/// Parses a model; the error names what is wrong and where (line numbers of the XML).
pub fn parse(text: &str) -> Result<Model, String> {
    let doc = roxmltree::Document::parse(text).map_err(|e| format!("not a SimTwo model: {e}"))?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(format!("not a SimTwo model: the root element is <{}>, not <robot>", root.tag_name().name()));
    }
    let line = |n: roxmltree::Node| doc.text_pos_at(n.range().start).row;
    let mut solids = Vec::new();
    for group in root.children().filter(|n| n.has_tag_name("solids")) {
        for node in group.children().filter(|n| n.is_element()) {
            let kind = node.tag_name().name();
            if !matches!(kind, "cuboid" | "cylinder") {
                continue;
            }
            let child = |name: &str| node.children().find(|c| c.has_tag_name(name));
            let num = |name: &str, attr: &str, default: Option<f64>| -> Result<f64, String> {
                match child(name).and_then(|c| c.attribute(attr)) {
                    Some(v) => v
                        .trim()
                        .parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| format!("line {}: <{name} {attr}='{v}'> is not a number", line(node))),
                    None => default.ok_or_else(|| format!("line {}: <{kind}> has no <{name} {attr}=…>", line(node))),
                }
            };
            let id = child("ID").and_then(|c| c.attribute("value")).map(str::to_string).unwrap_or_default();
            if id.is_empty() {
                return Err(format!("line {}: <{kind}> has no <ID value=…>", line(node)));
            }
            let mass = num("mass", "value", None)?;
            if mass <= 0.0 {
                return Err(format!("line {}: solid '{id}' has a mass of {mass} kg", line(node)));
            }
            let shape = if kind == "cuboid" {
                Shape::Cuboid { size: [num("size", "x", None)?, num("size", "y", None)?, num("size", "z", None)?] }
            } else {
                Shape::Cylinder { radius: num("size", "radius", None)?, height: num("size", "z", None)? }
            };
            let pos = [num("pos", "x", Some(0.0))?, num("pos", "y", Some(0.0))?, num("pos", "z", Some(0.0))?];
            let rot_deg =
                [num("rot_deg", "x", Some(0.0))?, num("rot_deg", "y", Some(0.0))?, num("rot_deg", "z", Some(0.0))?];
            solids.push(Solid { id, shape, mass, pos, rot_deg });
        }
    }
    if solids.is_empty() {
        return Err("the model has no solids".into());
    }
    Ok(Model { solids })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_annex_model_has_the_dissertations_masses() {
        let text = armc_robot::description::BUILT_IN_FILES[0].1;
        let m = parse(text).unwrap();
        let grams = |id: &str| (m.solid(id).unwrap().mass * 1000.0 * 100.0).round() / 100.0;
        // robot.md: base 87.4, hip 41.42, varm 5.67, link147 4.36, shoulder 27.45, elbow 24,
        // link135_angled 4.53, trialink 7.74, link135 4.14, trialink_front 6.51.
        for (id, g) in [
            ("base", 87.4),
            ("hip", 41.42),
            ("varm", 5.67),
            ("link147", 4.36),
            ("shoulder", 27.45),
            ("elbow", 24.0),
            ("link135_angled", 4.53),
            ("trialink", 7.74),
            ("link135", 4.14),
            ("trialink_front", 6.51),
        ] {
            assert_eq!(grams(id), g, "{id}");
        }
        assert!(matches!(m.solid("hip").unwrap().shape, Shape::Cylinder { .. }));
    }

    #[test]
    fn bad_models_say_what_is_wrong() {
        assert!(parse("<robot/>").unwrap_err().contains("no solids"));
        assert!(parse("<rob/>").unwrap_err().contains("<robot>"));
        assert!(parse("not xml").is_err());
        let e = parse("<robot><solids><cuboid><ID value='a'/><mass value='x'/></cuboid></solids></robot>").unwrap_err();
        assert!(e.contains("mass") && e.contains("line 1"), "{e}");
    }
}
