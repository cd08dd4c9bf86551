//! Class colours: the one table the renderer paints with and the colour-key
//! detector reads back. The default is `models/classes/sim.yaml`, embedded
//! in the binary; another file can be loaded with [`Palette::load`].

use serde::Deserialize;
use std::collections::HashMap;
use std::path::Path;

/// The default palette's source (`models/classes/sim.yaml`).
pub const DEFAULT_PALETTE_YAML: &str = include_str!("../../../models/classes/sim.yaml");

/// An RGB colour.
pub type Rgb = [u8; 3];

/// A palette could not be read or is inconsistent.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PaletteError {
    #[error("{path}: cannot read palette: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}:{line}: {message}")]
    Parse {
        file: String,
        line: u32,
        message: String,
    },
    #[error("{file}: classes {a} and {b} have the same colour {colour:?}")]
    DuplicateColour {
        file: String,
        a: String,
        b: String,
        colour: Rgb,
    },
    #[error("{file}: class {class} uses the colour of the {of}")]
    ReservedColour {
        file: String,
        class: String,
        of: &'static str,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PaletteFile {
    wall: Rgb,
    floor: Rgb,
    ceiling: Rgb,
    classes: ordered::OrderedMap,
}

/// Class colours plus the colours of wall, floor and ceiling.
#[derive(Debug, Clone, PartialEq)]
pub struct Palette {
    pub wall: Rgb,
    pub floor: Rgb,
    pub ceiling: Rgb,
    /// `(class, colour)` in file order.
    classes: Vec<(String, Rgb)>,
    by_class: HashMap<String, usize>,
    by_colour: HashMap<Rgb, usize>,
}

impl Default for Palette {
    /// The embedded `models/classes/sim.yaml` (checked by a test).
    fn default() -> Self {
        Palette::from_yaml_str(DEFAULT_PALETTE_YAML, "models/classes/sim.yaml")
            .unwrap_or_else(|_| Palette::fallback())
    }
}

impl Palette {
    /// Parses a palette file's text; `file` labels messages.
    pub fn from_yaml_str(src: &str, file: &str) -> Result<Palette, PaletteError> {
        let raw: PaletteFile = serde_saphyr::from_str(src).map_err(|e| {
            let (line, _, message) = crate::world::yaml_error_parts(&e);
            PaletteError::Parse {
                file: file.to_string(),
                line,
                message,
            }
        })?;
        let mut p = Palette {
            wall: raw.wall,
            floor: raw.floor,
            ceiling: raw.ceiling,
            classes: Vec::new(),
            by_class: HashMap::new(),
            by_colour: HashMap::new(),
        };
        for (class, colour) in raw.classes.0 {
            for (of, c) in [("wall", p.wall), ("floor", p.floor), ("ceiling", p.ceiling)] {
                if c == colour || shade(p.wall, WALL_SIDE_SHADE) == colour {
                    return Err(PaletteError::ReservedColour {
                        file: file.to_string(),
                        class,
                        of,
                    });
                }
            }
            if let Some(&j) = p.by_colour.get(&colour) {
                return Err(PaletteError::DuplicateColour {
                    file: file.to_string(),
                    a: p.classes[j].0.clone(),
                    b: class,
                    colour,
                });
            }
            let i = p.classes.len();
            p.by_class.insert(class.clone(), i);
            p.by_colour.insert(colour, i);
            p.classes.push((class, colour));
        }
        Ok(p)
    }

    /// Reads a palette file.
    pub fn load(path: impl AsRef<Path>) -> Result<Palette, PaletteError> {
        let path = path.as_ref();
        let label = path.display().to_string();
        let src = std::fs::read_to_string(path).map_err(|source| PaletteError::Io {
            path: label.clone(),
            source,
        })?;
        Palette::from_yaml_str(&src, &label)
    }

    /// Only structure colours; used if the embedded file were broken.
    fn fallback() -> Palette {
        Palette {
            wall: [204, 188, 160],
            floor: [112, 96, 84],
            ceiling: [232, 232, 226],
            classes: Vec::new(),
            by_class: HashMap::new(),
            by_colour: HashMap::new(),
        }
    }

    /// The colour of a class.
    pub fn colour(&self, class: &str) -> Option<Rgb> {
        self.by_class.get(class).map(|&i| self.classes[i].1)
    }

    /// The class painted in exactly this colour.
    pub fn class_of(&self, colour: Rgb) -> Option<&str> {
        self.by_colour
            .get(&colour)
            .map(|&i| self.classes[i].0.as_str())
    }

    /// Index of a class in [`Palette::classes`].
    pub fn class_index(&self, class: &str) -> Option<usize> {
        self.by_class.get(class).copied()
    }

    /// `(class, colour)` in file order.
    pub fn classes(&self) -> &[(String, Rgb)] {
        &self.classes
    }
}

/// Brightness factor of wall faces seen end-on (a ray caster's two tones).
pub(crate) const WALL_SIDE_SHADE: f32 = 0.8;

/// Scales a colour's brightness.
pub(crate) fn shade(c: Rgb, k: f32) -> Rgb {
    [
        (c[0] as f32 * k).round().clamp(0.0, 255.0) as u8,
        (c[1] as f32 * k).round().clamp(0.0, 255.0) as u8,
        (c[2] as f32 * k).round().clamp(0.0, 255.0) as u8,
    ]
}

/// A YAML mapping read in file order (serde maps into `HashMap` lose it).
mod ordered {
    use super::Rgb;
    use serde::de::{Deserialize, Deserializer, MapAccess, Visitor};
    use std::fmt;

    pub(super) struct OrderedMap(pub Vec<(String, Rgb)>);

    impl<'de> Deserialize<'de> for OrderedMap {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct V;
            impl<'de> Visitor<'de> for V {
                type Value = OrderedMap;
                fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                    f.write_str("a mapping of class name to [r, g, b]")
                }
                fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<OrderedMap, A::Error> {
                    let mut out = Vec::new();
                    while let Some((k, v)) = m.next_entry::<String, Rgb>()? {
                        out.push((k, v));
                    }
                    Ok(OrderedMap(out))
                }
            }
            d.deserialize_map(V)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_palette_loads_with_distinct_colours_for_required_classes() {
        let p = Palette::from_yaml_str(DEFAULT_PALETTE_YAML, "sim.yaml").unwrap();
        for c in [
            "Door",
            "Opening",
            "Table",
            "DiningTable",
            "CoffeeTable",
            "SideTable",
            "Desk",
            "Chair",
            "ArmChair",
            "Sofa",
            "Bed",
            "ShelvingUnit",
            "Dresser",
            "CounterTop",
            "Fridge",
            "Sink",
            "Toilet",
            "Television",
            "Laptop",
            "Cup",
            "Mug",
            "Bottle",
            "Bowl",
            "Plate",
            "Apple",
            "Orange",
            "Banana",
            "Book",
            "HousePlant",
            "FloorLamp",
            "Microwave",
            "Toaster",
            "CoffeeMachine",
            "Pillow",
            "Vase",
            "GarbageCan",
            "Whiteboard",
            "Printer",
            "Monitor",
            "SecuritySign",
            "Painting",
        ] {
            assert!(p.colour(c).is_some(), "{c} has no colour");
        }
        // Distinct enough to tell apart by eye and with a small keying tolerance.
        let all: Vec<Rgb> = p
            .classes()
            .iter()
            .map(|c| c.1)
            .chain([p.wall, p.floor, p.ceiling, shade(p.wall, WALL_SIDE_SHADE)])
            .collect();
        for (i, a) in all.iter().enumerate() {
            for b in &all[i + 1..] {
                let d = (0..3)
                    .map(|k| (a[k] as i32 - b[k] as i32).abs())
                    .max()
                    .unwrap_or(0);
                assert!(d >= 20, "{a:?} and {b:?} are too close");
            }
        }
    }

    #[test]
    fn palette_with_duplicate_colour_is_rejected() {
        let src = "wall: [1,1,1]\nfloor: [2,2,2]\nceiling: [3,3,3]\nclasses:\n  A: [9,9,9]\n  B: [9,9,9]\n";
        assert!(matches!(
            Palette::from_yaml_str(src, "p.yaml"),
            Err(PaletteError::DuplicateColour { .. })
        ));
    }
}
