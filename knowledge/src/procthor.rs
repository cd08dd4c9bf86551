//! ProcTHOR priors: turn ProcTHOR's placement statistics into relation
//! statements (`geosem knowledge import-procthor --from DIR -o FILE`).
//!
//! Reads three files from a directory the caller names (they are never
//! copied into the repository, see the NOTICE.md beside them):
//!
//! - `placement-annotations.json`: `{"inKitchens": {"Cup": 2, ...}, ...}`,
//!   room weights 0 (never), 1 (sometimes), 2 (often), `null` for structure;
//! - `receptacles.json`: `{"DiningTable": {"Cup": {"count": 12, "p": 0.4}}}`:
//!   how often an object type was placed on (or in) a receptacle type;
//! - `object-groups.json`: `{"Chair": ["Chair_204_1", ...]}`: the asset ids of
//!   each object type. Asset ids of the hand-built iTHOR rooms carry the
//!   floor-plan number (`Chair_204_1` furnished FloorPlan204), so two types
//!   whose assets come from the same floor plan were furnished together.
//!
//! The formulas (also written into the generated file's header):
//!
//! - `LocatedAt(o, zone)`: room weight 1 -> 0.35, 2 -> 0.80; 0 and `null`
//!   give no statement. Not normalised over rooms: an object often found in
//!   kitchens and often in living rooms gets 0.80 for both.
//!   inKitchens -> Kitchen, inLivingRooms -> LivingRoom, inBedrooms ->
//!   Bedroom, inBathrooms -> Bathroom.
//! - `LocatedOnTopOf(o, r)`: ProcTHOR's `p` of object `o` on receptacle `r`,
//!   as given, when `p >= 0.05`.
//! - `CoLocatedWith(a, b)` (once per unordered pair, subject < object by
//!   name): the noisy-OR `1 - (1-c_on)(1-c_rcpt)(1-c_room)(1-c_group)` of
//!   - `c_on    = max(p(a on b), p(b on a))`,
//!   - `c_rcpt  = 0.5 * sum_r min(p(a on r), p(b on r)) / sum_r max(p(a on r), p(b on r))`
//!     (weighted Jaccard of the two receptacle profiles),
//!   - `c_room  = 0.2 * |often(a) & often(b)| / |often(a) | often(b)|`,
//!     `often(x)` = the rooms where x has weight 2,
//!   - `c_group = 0.6 * |fp(a) & fp(b)| / |fp(a) | fp(b)|`, `fp(x)` = the iTHOR
//!     floor plans (numbers 200..=499 in asset ids) that hold an asset of x;
//!
//!   kept when `p >= 0.2`.
//!
//! All probabilities are rounded to 3 decimals.

use crate::error::{KnowledgeError, Location};
use crate::relation::{is_class_name, to_turtle, Relation, Statement};
use serde::de::DeserializeOwned;
use serde::Deserialize;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Probability of `LocatedAt` for room weight 1 ("sometimes").
pub const ROOM_WEIGHT_1: f64 = 0.35;
/// Probability of `LocatedAt` for room weight 2 ("often").
pub const ROOM_WEIGHT_2: f64 = 0.80;
/// `LocatedOnTopOf` statements below this are dropped.
pub const MIN_ON_TOP: f64 = 0.05;
/// `CoLocatedWith` statements below this are dropped.
pub const MIN_CO_LOCATED: f64 = 0.2;
/// Weight of sharing "often" rooms in the co-location noisy-OR.
pub const ROOM_FACTOR: f64 = 0.2;
/// Weight of sharing receptacles in the co-location noisy-OR.
pub const RECEPTACLE_FACTOR: f64 = 0.5;
/// Weight of sharing iTHOR floor plans in the co-location noisy-OR.
pub const GROUP_FACTOR: f64 = 0.6;

const PLACEMENT: &str = "placement-annotations.json";
const RECEPTACLES: &str = "receptacles.json";
const GROUPS: &str = "object-groups.json";

/// The room-weight fields of `placement-annotations.json` and their zones.
const ROOMS: [(&str, &str); 4] = [
    ("inKitchens", "Kitchen"),
    ("inLivingRooms", "LivingRoom"),
    ("inBedrooms", "Bedroom"),
    ("inBathrooms", "Bathroom"),
];

#[derive(Deserialize)]
struct Placement(BTreeMap<String, BTreeMap<String, serde_json::Value>>);

#[derive(Deserialize)]
struct Placed {
    #[allow(dead_code)]
    count: Option<u64>,
    p: f64,
}

/// What the three files say, parsed and checked.
#[derive(Debug, Clone, Default)]
pub struct ProcthorData {
    /// object type -> zone -> weight (1 or 2).
    pub rooms: BTreeMap<String, BTreeMap<&'static str, u8>>,
    /// receptacle -> object -> p.
    pub receptacles: BTreeMap<String, BTreeMap<String, f64>>,
    /// object type -> iTHOR floor plans that hold one of its assets.
    pub floor_plans: BTreeMap<String, BTreeSet<u32>>,
    /// The allenai/procthor commit named in NOTICE.md, if any.
    pub commit: Option<String>,
}

fn read_json<T: DeserializeOwned>(path: &Path) -> Result<T, KnowledgeError> {
    let text = std::fs::read_to_string(path).map_err(|source| KnowledgeError::Io {
        location: Location::file(path),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| KnowledgeError::JsonSyntax {
        location: Location::at(path, e.line() as u64, e.column() as u64),
        source: e,
        hint: "",
    })
}

fn data_error(path: &Path, field: String, message: impl Into<String>) -> KnowledgeError {
    KnowledgeError::Data {
        location: Location::file(path),
        field,
        message: message.into(),
    }
}

/// |a & b| / |a | b|, 0 for two empty sets.
fn jaccard<T: Ord>(a: &BTreeSet<T>, b: &BTreeSet<T>) -> f64 {
    let union = a.union(b).count();
    if union == 0 {
        0.0
    } else {
        a.intersection(b).count() as f64 / union as f64
    }
}

/// The iTHOR floor-plan number in an asset id (`Chair_204_1` -> 204), if any.
fn floor_plan(asset: &str) -> Option<u32> {
    asset
        .split('_')
        .filter_map(|part| part.parse::<u32>().ok())
        .find(|n| (200..=499).contains(n))
}

impl ProcthorData {
    /// Read and check the three files of `dir`.
    pub fn read(dir: &Path) -> Result<ProcthorData, KnowledgeError> {
        let mut data = ProcthorData::default();

        let path = dir.join(PLACEMENT);
        let Placement(fields) = read_json(&path)?;
        for (field, zone) in ROOMS {
            let weights = fields
                .get(field)
                .ok_or_else(|| data_error(&path, field.to_string(), "field missing"))?;
            for (object, w) in weights {
                let w = match w {
                    serde_json::Value::Null => continue,
                    serde_json::Value::Number(n) => n.as_u64(),
                    _ => None,
                };
                let w = match w {
                    Some(w @ 0..=2) => w as u8,
                    _ => {
                        return Err(data_error(
                            &path,
                            format!("{field}.{object}"),
                            "room weight must be 0, 1, 2 or null",
                        ))
                    }
                };
                if !is_class_name(object) {
                    return Err(data_error(
                        &path,
                        format!("{field}.{object}"),
                        "object type is not a valid class name",
                    ));
                }
                if w > 0 {
                    data.rooms
                        .entry(object.clone())
                        .or_default()
                        .insert(zone, w);
                }
            }
        }

        let path = dir.join(RECEPTACLES);
        let receptacles: BTreeMap<String, BTreeMap<String, Placed>> = read_json(&path)?;
        for (r, objects) in receptacles {
            for (o, placed) in objects {
                if !(0.0..=1.0).contains(&placed.p) {
                    return Err(data_error(&path, format!("{r}.{o}.p"), "p must be in 0..1"));
                }
                for name in [&r, &o] {
                    if !is_class_name(name) {
                        return Err(data_error(
                            &path,
                            format!("{r}.{o}"),
                            format!("{name:?} is not a valid class name"),
                        ));
                    }
                }
                data.receptacles
                    .entry(r.clone())
                    .or_default()
                    .insert(o, placed.p);
            }
        }

        let path = dir.join(GROUPS);
        let groups: BTreeMap<String, Vec<String>> = read_json(&path)?;
        for (object, assets) in groups {
            if !is_class_name(&object) {
                return Err(data_error(
                    &path,
                    object,
                    "object type is not a valid class name",
                ));
            }
            let plans: BTreeSet<u32> = assets
                .iter()
                .filter(|a| !a.starts_with("RoboTHOR"))
                .filter_map(|a| floor_plan(a))
                .collect();
            if !plans.is_empty() {
                data.floor_plans.insert(object, plans);
            }
        }

        data.commit = std::fs::read_to_string(dir.join("NOTICE.md"))
            .ok()
            .and_then(|notice| {
                let rest = notice.split("commit ").nth(1)?;
                let commit: String = rest.chars().take_while(|c| c.is_ascii_hexdigit()).collect();
                (!commit.is_empty()).then_some(commit)
            });
        Ok(data)
    }

    /// The relation statements, sorted, rounded to 3 decimals.
    pub fn statements(&self) -> Vec<Statement> {
        let mut out = Vec::new();
        let round = |p: f64| (p * 1000.0).round() / 1000.0;

        for (object, zones) in &self.rooms {
            for (zone, w) in zones {
                out.push(Statement {
                    relation: Relation::LocatedAt,
                    subject: object.clone(),
                    object: (*zone).to_string(),
                    probability: if *w == 2 {
                        ROOM_WEIGHT_2
                    } else {
                        ROOM_WEIGHT_1
                    },
                    source: format!("procthor placement-annotations room weight {w}"),
                });
            }
        }

        // object -> receptacle -> p
        let mut on: BTreeMap<&str, BTreeMap<&str, f64>> = BTreeMap::new();
        for (r, objects) in &self.receptacles {
            for (o, p) in objects {
                on.entry(o.as_str()).or_default().insert(r.as_str(), *p);
                if *p >= MIN_ON_TOP && o != r {
                    out.push(Statement {
                        relation: Relation::LocatedOnTopOf,
                        subject: o.clone(),
                        object: r.clone(),
                        probability: round(*p),
                        source: "procthor receptacles (on or in)".into(),
                    });
                }
            }
        }

        let often = |o: &str| -> BTreeSet<&'static str> {
            self.rooms
                .get(o)
                .map(|z| {
                    z.iter()
                        .filter(|(_, w)| **w == 2)
                        .map(|(z, _)| *z)
                        .collect()
                })
                .unwrap_or_default()
        };

        let mut names: BTreeSet<&str> = self.rooms.keys().map(String::as_str).collect();
        names.extend(self.receptacles.keys().map(String::as_str));
        names.extend(on.keys().copied());
        names.extend(self.floor_plans.keys().map(String::as_str));
        let names: Vec<&str> = names.into_iter().collect();
        let empty = BTreeMap::new();
        let no_plans = BTreeSet::new();
        for (i, a) in names.iter().enumerate() {
            for b in &names[i + 1..] {
                let on_a = on.get(a).unwrap_or(&empty);
                let on_b = on.get(b).unwrap_or(&empty);
                let c_on = on_a
                    .get(b)
                    .copied()
                    .unwrap_or(0.0)
                    .max(on_b.get(a).copied().unwrap_or(0.0));
                let (mut min_sum, mut max_sum) = (0.0, 0.0);
                for r in on_a.keys().chain(on_b.keys()).collect::<BTreeSet<_>>() {
                    let pa = on_a.get(r).copied().unwrap_or(0.0);
                    let pb = on_b.get(r).copied().unwrap_or(0.0);
                    min_sum += pa.min(pb);
                    max_sum += pa.max(pb);
                }
                let c_rcpt = if max_sum > 0.0 {
                    RECEPTACLE_FACTOR * min_sum / max_sum
                } else {
                    0.0
                };
                let c_room = ROOM_FACTOR * jaccard(&often(a), &often(b));
                let c_group = GROUP_FACTOR
                    * jaccard(
                        self.floor_plans.get(*a).unwrap_or(&no_plans),
                        self.floor_plans.get(*b).unwrap_or(&no_plans),
                    );
                let parts = [
                    (c_on, "receptacle"),
                    (c_rcpt, "shared receptacles"),
                    (c_room, "rooms"),
                    (c_group, "object groups"),
                ];
                let p = 1.0 - parts.iter().map(|(c, _)| 1.0 - c).product::<f64>();
                if round(p) >= MIN_CO_LOCATED {
                    let why: Vec<&str> = parts
                        .iter()
                        .filter(|(c, _)| *c > 0.0)
                        .map(|(_, w)| *w)
                        .collect();
                    out.push(Statement {
                        relation: Relation::CoLocatedWith,
                        subject: (*a).to_string(),
                        object: (*b).to_string(),
                        probability: round(p),
                        source: format!("procthor co-location ({})", why.join(", ")),
                    });
                }
            }
        }
        out.sort_by(|x, y| {
            (x.relation, &x.subject, &x.object).cmp(&(y.relation, &y.subject, &y.object))
        });
        out
    }

    /// Every class name the statements use.
    pub fn classes(&self) -> BTreeSet<String> {
        self.statements()
            .into_iter()
            .flat_map(|s| [s.subject, s.object])
            .collect()
    }
}

/// The header of the generated file: source, command, formulas.
fn header(data: &ProcthorData, command: &str, counts: [usize; 3]) -> String {
    format!(
        "geosem priors for houses, generated from ProcTHOR's placement statistics.
DO NOT EDIT: regenerate with
  {command}
Source: allenai/procthor (Apache-2.0), folder procthor/databases, commit {commit}:
  placement-annotations.json, receptacles.json, object-groups.json.
Statements: {} LocatedAt, {} LocatedOnTopOf, {} CoLocatedWith.

Formulas (probabilities rounded to 3 decimals):
- LocatedAt(o, zone): room weight 1 -> {ROOM_WEIGHT_1}, 2 -> {ROOM_WEIGHT_2}, 0 or null -> no statement;
  not normalised over rooms. inKitchens -> Kitchen, inLivingRooms -> LivingRoom,
  inBedrooms -> Bedroom, inBathrooms -> Bathroom.
- LocatedOnTopOf(o, r): ProcTHOR's p of object o placed on (or in) receptacle r, kept if p >= {MIN_ON_TOP}.
- CoLocatedWith(a, b), stated once per pair (symmetric; subject < object by name):
  p = 1 - (1 - c_on)(1 - c_rcpt)(1 - c_room)(1 - c_group), kept if p >= {MIN_CO_LOCATED}, where
  c_on    = max(p(a on b), p(b on a))
  c_rcpt  = {RECEPTACLE_FACTOR} * sum_r min(p(a on r), p(b on r)) / sum_r max(p(a on r), p(b on r))  (shared receptacles)
  c_room  = {ROOM_FACTOR} * |often(a) & often(b)| / |often(a) | often(b)|, often(x) = rooms with weight 2
  c_group = {GROUP_FACTOR} * |fp(a) & fp(b)| / |fp(a) | fp(b)|, fp(x) = iTHOR floor plans (200..499 in the
            asset ids of object-groups.json, e.g. Chair_204_1 -> FloorPlan204) holding an asset of x.",
        counts[0],
        counts[1],
        counts[2],
        commit = data.commit.as_deref().unwrap_or("(unknown: no NOTICE.md)"),
    )
}

/// Read `dir` and return the Turtle of the priors; `command` is written into
/// the header as the command that regenerates the file.
pub fn import_turtle(dir: &Path, command: &str) -> Result<String, KnowledgeError> {
    let data = ProcthorData::read(dir)?;
    let statements = data.statements();
    let count = |r| statements.iter().filter(|s| s.relation == r).count();
    let counts = [
        count(Relation::LocatedAt),
        count(Relation::LocatedOnTopOf),
        count(Relation::CoLocatedWith),
    ];
    to_turtle(&header(&data, command, counts), &statements)
}

/// The ProcTHOR data directory: `$GEOSEM_SHARED/data/procthor`, else
/// `../shared/data/procthor` relative to the repository root.
pub fn default_dir() -> PathBuf {
    crate::shared_dir().join("data").join("procthor")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_plan_numbers_come_from_ithor_asset_ids() {
        assert_eq!(floor_plan("Chair_204_1"), Some(204));
        assert_eq!(floor_plan("Dining_Table_16_1"), None);
        assert_eq!(floor_plan("Armchair_205_1_2"), Some(205));
        assert_eq!(floor_plan("Fridge_3"), None);
    }

    fn write(dir: &Path, name: &str, text: &str) {
        std::fs::write(dir.join(name), text).unwrap();
    }

    fn fixture() -> tempfile::TempDir {
        let d = tempfile::tempdir().unwrap();
        write(
            d.path(),
            PLACEMENT,
            r#"{"inKitchens": {"Cup": 2, "Bowl": 2, "Bed": 0, "Doorway": null},
                "inLivingRooms": {"Cup": 1, "Bowl": 0, "Bed": 0, "Doorway": null},
                "inBedrooms": {"Cup": 0, "Bowl": 0, "Bed": 2, "Doorway": null},
                "inBathrooms": {"Cup": 0, "Bowl": 0, "Bed": 0, "Doorway": null}}"#,
        );
        write(
            d.path(),
            RECEPTACLES,
            r#"{"DiningTable": {"Cup": {"count": 4, "p": 0.4}, "Bowl": {"count": 2, "p": 0.2}, "Pen": {"count": 1, "p": 0.01}}}"#,
        );
        write(
            d.path(),
            GROUPS,
            r#"{"Chair": ["Chair_204_1", "Chair_205_1"], "DiningTable": ["Dining_Table_204_1"]}"#,
        );
        d
    }

    fn find<'a>(st: &'a [Statement], r: Relation, s: &str, o: &str) -> Option<&'a Statement> {
        st.iter()
            .find(|x| x.relation == r && x.subject == s && x.object == o)
    }

    #[test]
    fn room_weights_map_to_documented_probabilities() {
        let d = fixture();
        let st = ProcthorData::read(d.path()).unwrap().statements();
        assert_eq!(
            find(&st, Relation::LocatedAt, "Cup", "Kitchen")
                .unwrap()
                .probability,
            0.8
        );
        assert_eq!(
            find(&st, Relation::LocatedAt, "Cup", "LivingRoom")
                .unwrap()
                .probability,
            0.35
        );
        assert!(find(&st, Relation::LocatedAt, "Cup", "Bedroom").is_none());
        assert!(st.iter().all(|s| s.subject != "Doorway"));
    }

    #[test]
    fn receptacles_give_on_top_of_and_small_p_is_dropped() {
        let d = fixture();
        let st = ProcthorData::read(d.path()).unwrap().statements();
        let on = find(&st, Relation::LocatedOnTopOf, "Cup", "DiningTable").unwrap();
        assert_eq!(on.probability, 0.4);
        assert!(find(&st, Relation::LocatedOnTopOf, "Pen", "DiningTable").is_none());
    }

    #[test]
    fn co_location_is_the_documented_noisy_or() {
        let d = fixture();
        let st = ProcthorData::read(d.path()).unwrap().statements();
        // Bowl and Cup: c_on = 0, c_rcpt = 0.5 * min(0.4,0.2)/max(0.4,0.2) = 0.25,
        // c_room = 0.2 * |{Kitchen}| / |{Kitchen}| = 0.2, c_group = 0.
        // p = 1 - 0.75 * 0.8 = 0.4
        let c = find(&st, Relation::CoLocatedWith, "Bowl", "Cup").unwrap();
        assert!((c.probability - 0.4).abs() < 1e-9, "{c:?}");
        // Chair and DiningTable: c_group = 0.6 * |{204}| / |{204, 205}| = 0.3.
        let c = find(&st, Relation::CoLocatedWith, "Chair", "DiningTable").unwrap();
        assert!((c.probability - 0.3).abs() < 1e-9, "{c:?}");
        // Cup and DiningTable: c_on = 0.4.
        let c = find(&st, Relation::CoLocatedWith, "Cup", "DiningTable").unwrap();
        assert!((c.probability - 0.4).abs() < 1e-9, "{c:?}");
    }

    #[test]
    fn a_bad_room_weight_names_file_and_field() {
        let d = fixture();
        write(
            d.path(),
            PLACEMENT,
            r#"{"inKitchens": {"Cup": 7}, "inLivingRooms": {}, "inBedrooms": {}, "inBathrooms": {}}"#,
        );
        let e = ProcthorData::read(d.path()).unwrap_err().to_string();
        assert!(e.contains(PLACEMENT) && e.contains("inKitchens.Cup"), "{e}");
    }

    #[test]
    fn malformed_json_gives_file_and_line() {
        let d = fixture();
        write(d.path(), RECEPTACLES, "{\n\"DiningTable\": {\"Cup\": \n}");
        let e = ProcthorData::read(d.path()).unwrap_err();
        match e {
            KnowledgeError::JsonSyntax {
                location, source, ..
            } => {
                assert!(location.file.ends_with(RECEPTACLES));
                assert_eq!(location.line, Some(3));
                // The parser's error is kept, not only its text.
                assert_eq!(source.line(), 3);
            }
            other => panic!("{other}"),
        }
    }

    #[test]
    fn generated_turtle_loads_into_the_store() {
        let d = fixture();
        let ttl = import_turtle(d.path(), "geosem knowledge import-procthor").unwrap();
        assert!(ttl.starts_with("# geosem priors"));
        let mut k = crate::Knowledge::empty().unwrap();
        k.load_turtle(Path::new("procthor.ttl"), &ttl).unwrap();
    }
}
