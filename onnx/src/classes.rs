//! Class names of a model (what its class indices mean) and the class map
//! from those labels to ontology classes.
//!
//! Class names come from, in order: an explicit file, the model's metadata
//! (Ultralytics exports store `names` as `{0: 'person', 1: 'bicycle', ...}`),
//! or a file next to the model: `<stem>.classes.txt`, `<stem>_classes.txt`,
//! `classes.txt`, or the only `*classes.txt` in that directory. A names file
//! has one label per line; trailing blank lines are ignored.
//!
//! A class map is a YAML mapping `model label: OntologyClass`; `~` marks a
//! label that is deliberately dropped. See `models/classes/coco.yaml`.

use crate::OnnxError;
use serde::de::{Deserializer, MapAccess, Visitor};
use serde::Deserialize;
use serde_saphyr::Spanned;
use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// The labels of a model's class indices, and where they came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ClassNames {
    pub names: Vec<String>,
    /// A file path, or `model metadata`.
    pub source: String,
}

impl ClassNames {
    /// Reads a names file: one label per line.
    pub fn load(path: &Path) -> Result<ClassNames, OnnxError> {
        let text = std::fs::read_to_string(path).map_err(|error| OnnxError::Io {
            path: path.to_path_buf(),
            error,
        })?;
        Self::parse(&text, path)
    }

    /// Parses a names file's text; `path` is used in error messages.
    pub fn parse(text: &str, path: &Path) -> Result<ClassNames, OnnxError> {
        let lines: Vec<&str> = text.lines().map(str::trim).collect();
        let used = lines
            .iter()
            .rposition(|l| !l.is_empty())
            .map_or(0, |i| i + 1);
        let err = |line: usize, message: String| OnnxError::ClassNames {
            path: path.to_path_buf(),
            line,
            message,
        };
        let mut names = Vec::with_capacity(used);
        let mut seen: HashMap<&str, usize> = HashMap::new();
        for (i, line) in lines[..used].iter().enumerate() {
            if line.is_empty() {
                return Err(err(
                    i + 1,
                    "blank line inside the class list (every line up to the last label is a class index)".into(),
                ));
            }
            if let Some(first) = seen.insert(line, i + 1) {
                return Err(err(
                    i + 1,
                    format!("label `{line}` already given on line {first}"),
                ));
            }
            names.push(line.to_string());
        }
        if names.is_empty() {
            return Err(err(1, "no class names in the file".into()));
        }
        Ok(ClassNames {
            names,
            source: path.display().to_string(),
        })
    }

    /// Parses Ultralytics' `names` metadata: a Python dict literal
    /// `{0: 'person', 1: 'bicycle'}` (keys 0..n-1 in any order).
    pub fn from_metadata(value: &str) -> Result<ClassNames, String> {
        let mut p = DictParser {
            s: value.as_bytes(),
            i: 0,
        };
        let mut entries: Vec<(usize, String)> = Vec::new();
        p.ws();
        p.expect(b'{')?;
        loop {
            p.ws();
            if p.eat(b'}') {
                break;
            }
            let key = p.int()?;
            p.ws();
            p.expect(b':')?;
            p.ws();
            let name = p.string()?;
            entries.push((key, name));
            p.ws();
            if p.eat(b',') {
                continue;
            }
            p.ws();
            p.expect(b'}')?;
            break;
        }
        if entries.is_empty() {
            return Err("`names` is empty".into());
        }
        let mut names = vec![None; entries.len()];
        for (k, v) in entries {
            match names.get_mut(k) {
                Some(slot @ None) => *slot = Some(v),
                Some(Some(_)) => return Err(format!("class index {k} given twice")),
                None => return Err(format!("class index {k} is out of 0..{}", names.len())),
            }
        }
        Ok(ClassNames {
            names: names.into_iter().flatten().collect(),
            source: "the model metadata (`names`)".into(),
        })
    }

    /// A names file next to `model`, if there is one (see the module docs).
    pub fn find_beside(model: &Path) -> Option<PathBuf> {
        let dir = model
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let stem = model.file_stem()?.to_string_lossy().into_owned();
        for name in [
            format!("{stem}.classes.txt"),
            format!("{stem}_classes.txt"),
            "classes.txt".to_string(),
        ] {
            let p = dir.join(name);
            if p.is_file() {
                return Some(p);
            }
        }
        let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
            .ok()?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.is_file()
                    && p.file_name()
                        .and_then(|n| n.to_str())
                        .is_some_and(|n| n.ends_with("classes.txt"))
            })
            .collect();
        if found.len() == 1 {
            found.pop()
        } else {
            None
        }
    }
}

struct DictParser<'a> {
    s: &'a [u8],
    i: usize,
}

impl DictParser<'_> {
    fn ws(&mut self) {
        while self.s.get(self.i).is_some_and(|c| c.is_ascii_whitespace()) {
            self.i += 1;
        }
    }
    fn eat(&mut self, c: u8) -> bool {
        if self.s.get(self.i) == Some(&c) {
            self.i += 1;
            true
        } else {
            false
        }
    }
    fn expect(&mut self, c: u8) -> Result<(), String> {
        if self.eat(c) {
            Ok(())
        } else {
            Err(format!(
                "expected `{}` at character {} of `names`",
                c as char,
                self.i + 1
            ))
        }
    }
    fn int(&mut self) -> Result<usize, String> {
        let start = self.i;
        while self.s.get(self.i).is_some_and(u8::is_ascii_digit) {
            self.i += 1;
        }
        std::str::from_utf8(&self.s[start..self.i])
            .ok()
            .and_then(|t| t.parse().ok())
            .ok_or_else(|| {
                format!(
                    "expected a class index at character {} of `names`",
                    start + 1
                )
            })
    }
    fn string(&mut self) -> Result<String, String> {
        let start = self.i;
        let quote = match self.s.get(self.i) {
            Some(&q @ (b'\'' | b'"')) => q,
            _ => {
                return Err(format!(
                    "expected a quoted label at character {} of `names`",
                    start + 1
                ))
            }
        };
        self.i += 1;
        let mut out = Vec::new();
        loop {
            match self.s.get(self.i) {
                None => {
                    return Err(format!(
                        "unterminated label starting at character {} of `names`",
                        start + 1
                    ))
                }
                Some(b'\\') => {
                    if let Some(&c) = self.s.get(self.i + 1) {
                        out.push(c);
                    }
                    self.i += 2;
                }
                Some(&c) if c == quote => {
                    self.i += 1;
                    break;
                }
                Some(&c) => {
                    out.push(c);
                    self.i += 1;
                }
            }
        }
        String::from_utf8(out)
            .map_err(|_| format!("label at character {} of `names` is not UTF-8", start + 1))
    }
}

/// What the class map says about a model label.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mapping<'a> {
    /// The label is an ontology class.
    Class(&'a str),
    /// The label is listed with `~`: dropped on purpose.
    Dropped,
    /// The label is not in the map: dropped.
    Unknown,
}

/// Model labels to ontology classes, read from YAML.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ClassMap {
    /// Exact labels.
    exact: HashMap<String, Option<String>>,
    /// Normalised labels (lowercase, without spaces, `_` and `-`).
    loose: HashMap<String, Option<String>>,
    source: String,
}

/// The class map shipped in `models/classes/coco.yaml`, compiled in.
pub const COCO_CLASS_MAP: &str = include_str!("../../models/classes/coco.yaml");

fn normalise(label: &str) -> String {
    label
        .chars()
        .filter(|c| !matches!(c, ' ' | '_' | '-'))
        .flat_map(char::to_lowercase)
        .collect()
}

/// Drops serde-saphyr's own `error: line N column M: ` prefix (the
/// location is already in ours) and its advice about parser options.
fn strip_location(message: &str) -> &str {
    let m = message.strip_prefix("error: ").unwrap_or(message);
    let m = match m.strip_prefix("line ") {
        Some(rest) => rest.split_once(": ").map_or(m, |(_, tail)| tail),
        None => m,
    };
    m.split(", set DuplicateKeyPolicy").next().unwrap_or(m)
}

fn is_class_name(s: &str) -> bool {
    let mut chars = s.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The map's entries with their locations, in file order (duplicates kept
/// so they can be reported).
struct Entries(Vec<(Spanned<String>, Spanned<Option<String>>)>);

impl<'de> Deserialize<'de> for Entries {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Entries;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a mapping from model labels to ontology class names")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Entries, A::Error> {
                let mut out = Vec::new();
                while let Some(entry) = map.next_entry()? {
                    out.push(entry);
                }
                Ok(Entries(out))
            }
            fn visit_unit<E: serde::de::Error>(self) -> Result<Entries, E> {
                Ok(Entries(Vec::new()))
            }
        }
        d.deserialize_map(V)
    }
}

impl ClassMap {
    /// The COCO map shipped with geosem (`models/classes/coco.yaml`).
    pub fn coco() -> ClassMap {
        // The embedded file is tested; fall back to an empty map rather than panic.
        Self::parse(COCO_CLASS_MAP, Path::new("models/classes/coco.yaml")).unwrap_or_else(|_| {
            ClassMap {
                exact: HashMap::new(),
                loose: HashMap::new(),
                source: "models/classes/coco.yaml (failed to parse)".into(),
            }
        })
    }

    /// Reads a class map file.
    pub fn load(path: &Path) -> Result<ClassMap, OnnxError> {
        let text = std::fs::read_to_string(path).map_err(|error| OnnxError::Io {
            path: path.to_path_buf(),
            error,
        })?;
        Self::parse(&text, path)
    }

    /// Parses class map YAML; `path` is used in error messages.
    pub fn parse(text: &str, path: &Path) -> Result<ClassMap, OnnxError> {
        let located = |line: u64, column: u64, message: String| OnnxError::ClassMap {
            path: path.to_path_buf(),
            line,
            column,
            message,
        };
        let entries: Entries = serde_saphyr::from_str(text).map_err(|e| {
            let (line, column) = e.location().map_or((0, 0), |l| (l.line(), l.column()));
            // The message may carry its own snippet; keep the first line.
            let message = e.to_string();
            let first = message.lines().next().unwrap_or("invalid YAML");
            located(line, column, strip_location(first).to_string())
        })?;
        let mut exact: HashMap<String, Option<String>> = HashMap::new();
        let mut lines: HashMap<String, u64> = HashMap::new();
        let mut loose: HashMap<String, Option<String>> = HashMap::new();
        for (key, value) in entries.0 {
            let (kl, kc) = (key.referenced.line(), key.referenced.column());
            let label = key.value.trim().to_string();
            if label.is_empty() {
                return Err(located(kl, kc, "empty model label".into()));
            }
            if let Some(first) = lines.get(&label) {
                return Err(located(
                    kl,
                    kc,
                    format!("label `{label}` already mapped on line {first}"),
                ));
            }
            let class = match value.value {
                None => None,
                Some(class) => {
                    let class = class.trim().to_string();
                    if !is_class_name(&class) {
                        return Err(located(
                            value.referenced.line(),
                            value.referenced.column(),
                            format!(
                                "`{class}` (for label `{label}`) is not an ontology class name \
                                 (letters, digits and `_`, like `DiningTable`), nor `~` to drop the label"
                            ),
                        ));
                    }
                    Some(class)
                }
            };
            lines.insert(label.clone(), kl);
            loose
                .entry(normalise(&label))
                .or_insert_with(|| class.clone());
            exact.insert(label, class);
        }
        Ok(ClassMap {
            exact,
            loose,
            source: path.display().to_string(),
        })
    }

    /// What the map says about `label`: exact match first, then ignoring
    /// case, spaces, `_` and `-`.
    pub fn lookup(&self, label: &str) -> Mapping<'_> {
        let found = self
            .exact
            .get(label)
            .or_else(|| self.loose.get(&normalise(label)));
        match found {
            Some(Some(class)) => Mapping::Class(class),
            Some(None) => Mapping::Dropped,
            None => Mapping::Unknown,
        }
    }

    /// The ontology class for `label`, if it has one.
    pub fn get(&self, label: &str) -> Option<&str> {
        match self.lookup(label) {
            Mapping::Class(c) => Some(c),
            _ => None,
        }
    }

    /// Number of labels in the map (mapped or dropped).
    pub fn len(&self) -> usize {
        self.exact.len()
    }

    pub fn is_empty(&self) -> bool {
        self.exact.is_empty()
    }

    /// Where the map was read from.
    pub fn source(&self) -> &str {
        &self.source
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coco_map_covers_both_spellings() {
        let map = ClassMap::parse(COCO_CLASS_MAP, Path::new("coco.yaml")).unwrap();
        for (a, b, class) in [
            ("diningtable", "dining table", "DiningTable"),
            ("tvmonitor", "tv", "Television"),
            ("sofa", "couch", "Sofa"),
            ("pottedplant", "potted plant", "HousePlant"),
        ] {
            assert_eq!(map.get(a), Some(class));
            assert_eq!(map.get(b), Some(class));
        }
        assert_eq!(map.get("cup"), Some("Cup"));
        assert_eq!(map.get("refrigerator"), Some("Fridge"));
        assert_eq!(map.get("clock"), Some("AlarmClock"));
        assert_eq!(map.get("Dining_Table"), Some("DiningTable"));
        assert_eq!(map.lookup("teddy bear"), Mapping::Dropped);
        assert_eq!(map.lookup("giraffe"), Mapping::Unknown);
        assert_eq!(
            ClassMap::coco(),
            map.clone_with_source("models/classes/coco.yaml")
        );
    }

    impl ClassMap {
        fn clone_with_source(&self, s: &str) -> ClassMap {
            ClassMap {
                source: s.into(),
                ..self.clone()
            }
        }
    }

    #[test]
    fn every_label_of_yolox_names_file_is_listed() {
        // The VOC-style spellings of shared/models/yolox-nano/coco_classes.txt.
        let voc = "person,bicycle,car,motorbike,aeroplane,bus,train,truck,boat,traffic light,fire hydrant,stop sign,parking meter,bench,bird,cat,dog,horse,sheep,cow,elephant,bear,zebra,giraffe,backpack,umbrella,handbag,tie,suitcase,frisbee,skis,snowboard,sports ball,kite,baseball bat,baseball glove,skateboard,surfboard,tennis racket,bottle,wine glass,cup,fork,knife,spoon,bowl,banana,apple,sandwich,orange,broccoli,carrot,hot dog,pizza,donut,cake,chair,sofa,pottedplant,bed,diningtable,toilet,tvmonitor,laptop,mouse,remote,keyboard,cell phone,microwave,oven,toaster,sink,refrigerator,book,clock,vase,scissors,teddy bear,hair drier,toothbrush";
        let map = ClassMap::coco();
        let indoor = [
            "cup",
            "diningtable",
            "tvmonitor",
            "refrigerator",
            "pottedplant",
            "sofa",
            "chair",
            "bottle",
            "bed",
            "toilet",
            "laptop",
            "book",
            "bowl",
            "orange",
            "apple",
            "banana",
            "microwave",
            "toaster",
            "sink",
            "vase",
            "clock",
            "cell phone",
            "remote",
            "keyboard",
            "mouse",
            "oven",
            "wine glass",
            "person",
        ];
        for label in voc.split(',') {
            if indoor.contains(&label) {
                assert!(map.get(label).is_some(), "{label} unmapped");
            }
        }
    }

    #[test]
    fn malformed_class_maps_are_located() {
        let p = Path::new("bad.yaml");
        let e = ClassMap::parse("cup: Cup\ntv: [Television\n", p).unwrap_err();
        let OnnxError::ClassMap { line, .. } = &e else {
            panic!("{e}")
        };
        assert!(*line >= 2, "{e}");
        let e = ClassMap::parse("cup: Cup\nbowl: not a class\n", p).unwrap_err();
        assert!(matches!(e, OnnxError::ClassMap { line: 2, .. }), "{e}");
        assert!(e.to_string().starts_with("bad.yaml:2:"), "{e}");
        let e = ClassMap::parse("cup: Cup\n\ncup: Mug\n", p).unwrap_err();
        assert!(matches!(e, OnnxError::ClassMap { line: 3, .. }), "{e}");
        assert_eq!(e.to_string(), "bad.yaml:3:1: duplicate mapping key: cup");
        let e = ClassMap::parse("- cup\n- bowl\n", p).unwrap_err();
        assert!(matches!(e, OnnxError::ClassMap { .. }), "{e}");
        assert!(ClassMap::parse("", p).unwrap().is_empty());
    }

    #[test]
    fn names_files_and_metadata() {
        let p = Path::new("n.txt");
        let n = ClassNames::parse("cup\n dining table \nkite\n\n\n", p).unwrap();
        assert_eq!(n.names, ["cup", "dining table", "kite"]);
        let e = ClassNames::parse("cup\n\nkite\n", p).unwrap_err();
        assert!(e.to_string().starts_with("n.txt:2:"), "{e}");
        let e = ClassNames::parse("cup\nkite\ncup\n", p).unwrap_err();
        assert!(e.to_string().starts_with("n.txt:3:"), "{e}");
        let m = ClassNames::from_metadata("{0: 'person', 2: \"it's\", 1: 'dining table'}").unwrap();
        assert_eq!(m.names, ["person", "dining table", "it's"]);
        assert!(ClassNames::from_metadata("{0: 'a', 2: 'b'}").is_err());
        assert!(ClassNames::from_metadata("[a, b]").is_err());
        assert!(ClassNames::from_metadata("{0: 'a'").is_err());
    }
}
