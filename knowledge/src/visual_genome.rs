//! Relations learned from Visual Genome by frequency statistics (the paper's
//! Knowledge Manager): `geosem learn visual-genome --objects objects.json
//! --relationships relationships.json [--synonyms FILE] -o FILE.ttl`.
//!
//! Both files are top-level JSON arrays of images, gigabytes each: they are
//! streamed one image at a time ([`JsonArray`]), never read whole. Object
//! names are mapped to ontology classes through a synonym file (YAML map
//! `vg name: Class`, names lowercased and trimmed; unmapped names are
//! ignored); objects may carry `name` (older releases) or `names`.
//!
//! Per image, with the set of classes it shows, counting each image at most
//! once per class, pair or event:
//!
//! - `N(A)`: images showing A; `N(A,B)`: images showing both.
//! - `CoLocatedWith(A, B) = N(A,B) / min(N(A), N(B))` (overlap coefficient:
//!   how often the rarer of the two comes with the other), once per pair.
//! - `LocatedOnTopOf(A, B) = ON(A,B) / N(A,B)`, `ON(A,B)`: images with a
//!   relationship `A <pred> B`, `pred` one of [`ON_PREDICATES`] (lowercased).
//! - `OcclusionBy(A, B) = OCC(A,B) / N(A,B)`, `OCC(A,B)`: images where a box of
//!   B at least [`OCCLUSION_SIZE_RATIO`] times the area of a box of A covers at
//!   least [`OCCLUSION_OVERLAP`] of it.
//!
//! (Denominators are at least the numerator: relationship images whose
//! objects are missing from objects.json do not give p > 1.) Statements need
//! `N(A,B) >= min_images` and `p >= min_probability`.

use crate::error::{KnowledgeError, Location};
use crate::relation::{check_class_name, to_turtle, Relation, Statement};
use serde::Deserialize;
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

/// Predicates that mean "subject stands on object".
pub const ON_PREDICATES: &[&str] = &[
    "on",
    "on top of",
    "sitting on",
    "standing on",
    "resting on",
    "placed on",
    "lying on",
    "laying on",
    "sitting on top of",
    "sits on",
    "is on",
    "are on",
    "set on",
    "on a",
];
/// The occluder's box must be at least this many times larger.
pub const OCCLUSION_SIZE_RATIO: f64 = 2.0;
/// ... and cover at least this share of the smaller box.
pub const OCCLUSION_OVERLAP: f64 = 0.5;

/// Visual Genome name -> ontology class.
#[derive(Debug, Clone, Default)]
pub struct Synonyms {
    map: HashMap<String, String>,
}

fn normalise(name: &str) -> String {
    name.split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .to_lowercase()
}

impl Synonyms {
    /// Parse the YAML map; every value must be a valid class name.
    pub fn parse(path: &Path, text: &str) -> Result<Synonyms, KnowledgeError> {
        let raw: BTreeMap<String, String> =
            serde_saphyr::from_str(text).map_err(|e| KnowledgeError::Yaml {
                location: Location::file(path),
                field: "synonyms".into(),
                source: Box::new(e),
            })?;
        let mut map = HashMap::new();
        for (k, v) in raw {
            check_class_name(&v).map_err(|_| KnowledgeError::Data {
                location: Location::file(path),
                field: k.clone(),
                message: format!("{v:?} is not a valid class name"),
            })?;
            map.insert(normalise(&k), v);
        }
        Ok(Synonyms { map })
    }

    pub fn load(path: &Path) -> Result<Synonyms, KnowledgeError> {
        let text = std::fs::read_to_string(path).map_err(|source| KnowledgeError::Io {
            location: Location::file(path),
            source,
        })?;
        Synonyms::parse(path, &text)
    }

    /// The class for a Visual Genome name, if mapped.
    pub fn class(&self, name: &str) -> Option<&str> {
        self.map.get(&normalise(name)).map(String::as_str)
    }

    /// Every class the file maps to.
    pub fn classes(&self) -> BTreeSet<&str> {
        self.map.values().map(String::as_str).collect()
    }

    pub fn len(&self) -> usize {
        self.map.len()
    }

    pub fn is_empty(&self) -> bool {
        self.map.is_empty()
    }
}

/// Streams the elements of a top-level JSON array: each item is the raw
/// bytes of one element and the 1-based line it starts on.
pub struct JsonArray<R: Read> {
    reader: BufReader<R>,
    path: std::path::PathBuf,
    line: u64,
    started: bool,
    done: bool,
    /// Bytes consumed so far (for a progress bar).
    pub consumed: u64,
}

impl<R: Read> JsonArray<R> {
    pub fn new(path: &Path, reader: R) -> Self {
        JsonArray {
            reader: BufReader::with_capacity(1 << 16, reader),
            path: path.to_path_buf(),
            line: 1,
            started: false,
            done: false,
            consumed: 0,
        }
    }

    fn error(&self, message: impl Into<String>) -> KnowledgeError {
        KnowledgeError::Json {
            location: Location::at(&self.path, self.line, 1),
            message: message.into(),
        }
    }

    fn io(path: &Path) -> impl FnOnce(std::io::Error) -> KnowledgeError + '_ {
        move |source| KnowledgeError::Io {
            location: Location::file(path),
            source,
        }
    }

    /// The next byte that is not whitespace, consumed.
    fn next_significant(&mut self) -> Result<Option<u8>, KnowledgeError> {
        loop {
            let buf = self.reader.fill_buf().map_err(Self::io(&self.path))?;
            let Some(&b) = buf.first() else {
                return Ok(None);
            };
            self.reader.consume(1);
            self.consumed += 1;
            match b {
                b'\n' => self.line += 1,
                b' ' | b'\t' | b'\r' => {}
                _ => return Ok(Some(b)),
            }
        }
    }

    fn next_element(&mut self) -> Result<Option<(Vec<u8>, u64)>, KnowledgeError> {
        if self.done {
            return Ok(None);
        }
        if !self.started {
            self.started = true;
            match self.next_significant()? {
                Some(b'[') => {}
                _ => return Err(self.error("expected a JSON array `[` at the start")),
            }
        }
        // Start of an element, or `]`.
        let first = match self.next_significant()? {
            None => return Err(self.error("unexpected end of file inside the array (truncated?)")),
            Some(b']') => {
                self.done = true;
                return Ok(None);
            }
            Some(b) => b,
        };
        let start_line = self.line;
        let mut element = vec![first];
        let (mut depth, mut in_string, mut escape) = (0i64, false, false);
        match first {
            b'{' | b'[' => depth = 1,
            b'"' => in_string = true,
            _ => {}
        }
        loop {
            let buf = self.reader.fill_buf().map_err(Self::io(&self.path))?;
            if buf.is_empty() {
                return Err(self.error("unexpected end of file inside an element (truncated?)"));
            }
            let mut used = 0;
            let mut end = None;
            for &b in buf {
                used += 1;
                if b == b'\n' {
                    self.line += 1;
                }
                if in_string {
                    if escape {
                        escape = false;
                    } else if b == b'\\' {
                        escape = true;
                    } else if b == b'"' {
                        in_string = false;
                    }
                    element.push(b);
                    continue;
                }
                match b {
                    b'"' => in_string = true,
                    b'{' | b'[' => depth += 1,
                    b'}' | b']' if depth > 0 => depth -= 1,
                    b',' | b']' if depth == 0 => {
                        end = Some(b);
                        break;
                    }
                    _ => {}
                }
                element.push(b);
            }
            self.reader.consume(used);
            self.consumed += used as u64;
            if let Some(b) = end {
                if b == b']' {
                    self.done = true;
                }
                return Ok(Some((element, start_line)));
            }
        }
    }
}

impl<R: Read> Iterator for JsonArray<R> {
    type Item = Result<(Vec<u8>, u64), KnowledgeError>;
    fn next(&mut self) -> Option<Self::Item> {
        self.next_element().transpose()
    }
}

#[derive(Deserialize)]
struct VgObject {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    names: Option<Vec<String>>,
    #[serde(default)]
    x: f64,
    #[serde(default)]
    y: f64,
    #[serde(default)]
    w: f64,
    #[serde(default)]
    h: f64,
}

impl VgObject {
    fn names(&self) -> impl Iterator<Item = &str> {
        self.name
            .as_deref()
            .into_iter()
            .chain(self.names.iter().flatten().map(String::as_str))
    }
    fn class<'s>(&self, syn: &'s Synonyms) -> Option<&'s str> {
        self.names().find_map(|n| syn.class(n))
    }
    fn area(&self) -> f64 {
        self.w.max(0.0) * self.h.max(0.0)
    }
    fn intersection(&self, o: &VgObject) -> f64 {
        let w = (self.x + self.w).min(o.x + o.w) - self.x.max(o.x);
        let h = (self.y + self.h).min(o.y + o.h) - self.y.max(o.y);
        w.max(0.0) * h.max(0.0)
    }
}

#[derive(Deserialize)]
struct ObjectsImage {
    #[serde(default)]
    objects: Vec<VgObject>,
}

#[derive(Deserialize)]
struct VgRelationship {
    predicate: String,
    subject: VgObject,
    object: VgObject,
}

#[derive(Deserialize)]
struct RelationshipsImage {
    #[serde(default)]
    relationships: Vec<VgRelationship>,
}

/// Thresholds for the statements written.
#[derive(Debug, Clone, Copy)]
pub struct VgOptions {
    /// A pair must be seen together in at least this many images.
    pub min_images: u64,
    /// Statements below this probability are dropped.
    pub min_probability: f64,
}

impl Default for VgOptions {
    fn default() -> Self {
        VgOptions {
            min_images: 5,
            min_probability: 0.1,
        }
    }
}

/// What the learner counted.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VgCounts {
    pub images: u64,
    pub objects: u64,
    pub mapped_objects: u64,
    pub relationships: u64,
    /// N(A)
    pub seen: BTreeMap<String, u64>,
    /// N(A,B), A < B
    pub together: BTreeMap<(String, String), u64>,
    /// ON(A,B), ordered
    pub on: BTreeMap<(String, String), u64>,
    /// OCC(A,B), ordered: A hidden by B
    pub occluded: BTreeMap<(String, String), u64>,
}

fn pair(a: &str, b: &str) -> (String, String) {
    if a <= b {
        (a.to_string(), b.to_string())
    } else {
        (b.to_string(), a.to_string())
    }
}

fn parse_element<T: serde::de::DeserializeOwned>(
    path: &Path,
    bytes: &[u8],
    line: u64,
) -> Result<T, KnowledgeError> {
    serde_json::from_slice(bytes).map_err(|e| KnowledgeError::JsonSyntax {
        location: Location::at(path, line + e.line() as u64 - 1, e.column() as u64),
        source: e,
        hint: "",
    })
}

impl VgCounts {
    /// Count one `objects.json` image.
    fn add_objects(&mut self, syn: &Synonyms, img: &ObjectsImage) {
        self.images += 1;
        self.objects += img.objects.len() as u64;
        let mapped: Vec<(&str, &VgObject)> = img
            .objects
            .iter()
            .filter_map(|o| o.class(syn).map(|c| (c, o)))
            .collect();
        self.mapped_objects += mapped.len() as u64;
        let classes: BTreeSet<&str> = mapped.iter().map(|(c, _)| *c).collect();
        for c in &classes {
            *self.seen.entry((*c).to_string()).or_default() += 1;
        }
        let list: Vec<&str> = classes.into_iter().collect();
        for (i, a) in list.iter().enumerate() {
            for b in &list[i + 1..] {
                *self.together.entry(pair(a, b)).or_default() += 1;
            }
        }
        let mut events: BTreeSet<(&str, &str)> = BTreeSet::new();
        for (ca, a) in &mapped {
            for (cb, b) in &mapped {
                if ca == cb || a.area() <= 0.0 {
                    continue;
                }
                if b.area() >= OCCLUSION_SIZE_RATIO * a.area()
                    && a.intersection(b) >= OCCLUSION_OVERLAP * a.area()
                {
                    events.insert((ca, cb));
                }
            }
        }
        for (a, b) in events {
            *self
                .occluded
                .entry((a.to_string(), b.to_string()))
                .or_default() += 1;
        }
    }

    /// Count one `relationships.json` image.
    fn add_relationships(&mut self, syn: &Synonyms, img: &RelationshipsImage) {
        self.relationships += img.relationships.len() as u64;
        let mut events: BTreeSet<(&str, &str)> = BTreeSet::new();
        for r in &img.relationships {
            if !ON_PREDICATES.contains(&normalise(&r.predicate).as_str()) {
                continue;
            }
            if let (Some(a), Some(b)) = (r.subject.class(syn), r.object.class(syn)) {
                if a != b {
                    events.insert((a, b));
                }
            }
        }
        for (a, b) in events {
            *self.on.entry((a.to_string(), b.to_string())).or_default() += 1;
        }
    }

    /// The statements, per the formulas of the module docs.
    pub fn statements(&self, opts: &VgOptions) -> Vec<Statement> {
        let mut out = Vec::new();
        let together = |a: &str, b: &str| self.together.get(&pair(a, b)).copied().unwrap_or(0);
        let round = |p: f64| (p * 1000.0).round() / 1000.0;
        let mut push = |relation, a: &str, b: &str, k: u64, n: u64| {
            let n = n.max(k);
            if n == 0 || together(a, b).max(k) < opts.min_images {
                return;
            }
            let p = round(k as f64 / n as f64);
            if p >= opts.min_probability {
                out.push(Statement {
                    relation,
                    subject: a.to_string(),
                    object: b.to_string(),
                    probability: p,
                    source: format!("visual genome frequency statistics ({k} of {n} images)"),
                });
            }
        };
        for ((a, b), n_ab) in &self.together {
            let n_a = self.seen.get(a).copied().unwrap_or(0);
            let n_b = self.seen.get(b).copied().unwrap_or(0);
            push(Relation::CoLocatedWith, a, b, *n_ab, n_a.min(n_b));
        }
        for ((a, b), k) in &self.on {
            push(Relation::LocatedOnTopOf, a, b, *k, together(a, b));
        }
        for ((a, b), k) in &self.occluded {
            push(Relation::OcclusionBy, a, b, *k, together(a, b));
        }
        out.sort_by(|x, y| {
            (x.relation, &x.subject, &x.object).cmp(&(y.relation, &y.subject, &y.object))
        });
        out
    }
}

/// A byte progress bar on stderr for [`count`] (hidden when stderr is not a terminal).
pub fn stderr_progress() -> indicatif::ProgressBar {
    let bar =
        indicatif::ProgressBar::with_draw_target(None, indicatif::ProgressDrawTarget::stderr());
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{bar:40} {bytes}/{total_bytes} {bytes_per_sec} eta {eta}",
    ) {
        bar.set_style(style);
    }
    bar
}

fn open(path: &Path) -> Result<(std::fs::File, u64), KnowledgeError> {
    let f = std::fs::File::open(path).map_err(|source| KnowledgeError::Io {
        location: Location::file(path),
        source,
    })?;
    let len = f.metadata().map(|m| m.len()).unwrap_or(0);
    Ok((f, len))
}

/// Stream both files and count. `progress` advances by bytes read (its
/// length is set to the two files' total size).
pub fn count(
    objects: &Path,
    relationships: &Path,
    synonyms: &Synonyms,
    progress: &indicatif::ProgressBar,
) -> Result<VgCounts, KnowledgeError> {
    let (fo, lo) = open(objects)?;
    let (fr, lr) = open(relationships)?;
    progress.set_length(lo + lr);
    let mut counts = VgCounts::default();
    let mut reported = 0;
    let mut stream = JsonArray::new(objects, fo);
    while let Some(item) = stream.next() {
        let (bytes, line) = item?;
        let img: ObjectsImage = parse_element(objects, &bytes, line)?;
        counts.add_objects(synonyms, &img);
        progress.inc(stream.consumed - reported);
        reported = stream.consumed;
    }
    let mut stream = JsonArray::new(relationships, fr);
    let mut reported = 0;
    while let Some(item) = stream.next() {
        let (bytes, line) = item?;
        let img: RelationshipsImage = parse_element(relationships, &bytes, line)?;
        counts.add_relationships(synonyms, &img);
        progress.inc(stream.consumed - reported);
        reported = stream.consumed;
    }
    progress.finish_and_clear();
    Ok(counts)
}

/// The Turtle file: header (source, command, formulas, counts) and statements.
pub fn turtle(
    counts: &VgCounts,
    opts: &VgOptions,
    command: &str,
) -> Result<String, KnowledgeError> {
    let statements = counts.statements(opts);
    let n = |r| statements.iter().filter(|s| s.relation == r).count();
    let header = format!(
        "geosem relations learned from Visual Genome by frequency statistics.
DO NOT EDIT: regenerate with
  {command}
Source: Visual Genome (Krishna et al. 2017, CC BY 4.0), objects.json and relationships.json.
Counted: {} images, {} objects ({} mapped to ontology classes), {} relationships.
Statements: {} CoLocatedWith, {} LocatedOnTopOf, {} OcclusionBy (min {} images together, p >= {}).

Per image, each class, pair or event counted once; N(A) images showing A, N(A,B) showing both:
- CoLocatedWith(A, B) = N(A,B) / min(N(A), N(B)), once per pair (subject < object).
- LocatedOnTopOf(A, B) = ON(A,B) / N(A,B), ON: images with `A <pred> B`, pred in {:?}.
- OcclusionBy(A, B) = OCC(A,B) / N(A,B), OCC: images where a box of B, >= {OCCLUSION_SIZE_RATIO} x the area
  of a box of A, covers >= {OCCLUSION_OVERLAP} of it.",
        counts.images,
        counts.objects,
        counts.mapped_objects,
        counts.relationships,
        n(Relation::CoLocatedWith),
        n(Relation::LocatedOnTopOf),
        n(Relation::OcclusionBy),
        opts.min_images,
        opts.min_probability,
        ON_PREDICATES,
    );
    to_turtle(&header, &statements)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn elements(text: &str) -> Vec<String> {
        JsonArray::new(Path::new("t.json"), text.as_bytes())
            .map(|e| String::from_utf8(e.unwrap().0).unwrap())
            .collect()
    }

    #[test]
    fn the_array_splitter_respects_strings_and_nesting() {
        let e = elements(" [ {\"a\": \"x]\\\",{\", \"b\": [1, {\"c\": 2}]} ,\n {} , 3 ] ");
        assert_eq!(
            e,
            [
                "{\"a\": \"x]\\\",{\", \"b\": [1, {\"c\": 2}]} ",
                "{} ",
                "3 "
            ]
        );
        assert!(elements("[]").is_empty());
    }

    #[test]
    fn a_truncated_array_is_an_error_with_a_line() {
        let mut it = JsonArray::new(Path::new("t.json"), "[\n{\"a\": 1},\n{\"b\":".as_bytes());
        assert!(it.next().unwrap().is_ok());
        match it.next().unwrap() {
            Err(KnowledgeError::Json { location, .. }) => assert_eq!(location.line, Some(3)),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn synonyms_normalise_case_and_spaces() {
        let s = Synonyms::parse(Path::new("s.yaml"), "coffee cup: Cup\nTable: Table\n").unwrap();
        assert_eq!(s.class("  Coffee   CUP "), Some("Cup"));
        assert_eq!(s.class("table"), Some("Table"));
        assert!(Synonyms::parse(Path::new("s.yaml"), "cup: coffee cup\n").is_err());
    }
}
