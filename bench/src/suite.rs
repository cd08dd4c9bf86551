//! Suites: which episodes a benchmark runs. A suite is a YAML file of
//! entries, each a world (embedded name, a file, or generated on the fly by
//! kind and seed range), targets and a number of start poses; [`Suite::plan`]
//! expands it into concrete [`Episode`]s, the same for every policy.
//!
//! ```yaml
//! name: small
//! seed: 1            # start poses and the random policy; `geosem bench --seed` overrides
//! max_steps: 500
//! entries:
//!   - { world: paper-cup, world_start: true, starts: 2 }
//!   - { generate: { kind: house, seeds: [1, 4], rooms: [3, 10] }, starts: 1 }
//! ```
//!
//! A suite may set the detector noise of all its episodes
//! (`noise: { confusion: 0.2 }`, the keys of [`geosem_sim::Noise`]); it
//! replaces a world file's own `noise:`, and `geosem bench --noise` replaces
//! both.
//!
//! A generated world is `geosem world generate --seed S --kind K --rooms R`
//! exactly, so any episode can be re-run by hand. Start poses are drawn
//! with [`geosem_sim::generate::sample_start`] (grid point, reachable success
//! pose at least `min_shortest` metres away), seeded by the suite seed, the
//! entry and the world.

use geosem_sim::generate::{sample_start, GenerateOptions, Generator, Kind};
use geosem_sim::{Sim, StartPose, World};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;
use serde_saphyr::Spanned;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The default suite (`bench/suites/default.yaml`), embedded.
pub const DEFAULT_SUITE_YAML: &str = include_str!("../suites/default.yaml");
/// The wide suite (`bench/suites/wide.yaml`), embedded: one target
/// instance, targets on shelves and cabinets, apartments and long
/// corridor floors, sixteen target classes.
pub(crate) const WIDE_SUITE_YAML: &str = include_str!("../suites/wide.yaml");
/// The embedded suites by name.
pub(crate) const EMBEDDED_SUITES: [(&str, &str); 2] =
    [("default", DEFAULT_SUITE_YAML), ("wide", WIDE_SUITE_YAML)];

/// At most this many start poses per world and target (`starts`).
pub const MAX_STARTS: u32 = 1_000;
/// At most this many targets per entry (`targets`).
pub(crate) const MAX_TARGETS: usize = 100;
/// The largest step limit (`max_steps`).
pub(crate) const MAX_STEPS: u32 = 100_000;
/// The largest `min_shortest`, metres.
pub(crate) const MAX_MIN_SHORTEST: f32 = 1_000.0;
/// At most this many episodes in a suite (worlds x targets x starts, summed
/// over the entries), so a typo cannot plan for days.
pub(crate) const MAX_EPISODES: u64 = 100_000;

/// A suite could not be read, parsed or expanded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SuiteError {
    #[error("{path}: cannot read suite: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}:{line}:{column}: {message}")]
    Parse {
        file: String,
        line: u32,
        column: u32,
        message: String,
    },
    #[error("{file}:{line}: {field}: {problem}")]
    Invalid {
        file: String,
        line: u32,
        field: String,
        problem: String,
    },
    /// What `field` names could not be built (the knowledge, the world
    /// generator, a world, a generator kind); the cause is kept.
    #[error("{file}:{line}: {field}: {source}")]
    Failed {
        file: String,
        line: u32,
        field: String,
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct SuiteFile {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    seed: u64,
    #[serde(default)]
    max_steps: Option<u32>,
    #[serde(default = "default_min_shortest")]
    min_shortest: f32,
    #[serde(default)]
    noise: Option<Spanned<geosem_sim::Noise>>,
    entries: Vec<Spanned<Entry>>,
}

fn default_min_shortest() -> f32 {
    1.5
}

/// One line of a suite.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Entry {
    /// An embedded world name or a file (relative to the suite file).
    #[serde(default)]
    world: Option<String>,
    #[serde(default)]
    generate: Option<GenerateSpec>,
    /// Classes to find; the world's own target when empty.
    #[serde(default)]
    targets: Vec<String>,
    /// Start poses drawn per world and target.
    #[serde(default = "one")]
    starts: u32,
    /// Also run from the world file's own start pose.
    #[serde(default)]
    world_start: bool,
}

fn one() -> u32 {
    1
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct GenerateSpec {
    kind: String,
    /// Inclusive range of generator seeds.
    seeds: [u64; 2],
    /// Inclusive range of room counts, cycled over the seeds; drawn by the
    /// generator when absent.
    #[serde(default)]
    rooms: Option<[u32; 2]>,
    /// Target classes cycled over the seeds (`--target` of `geosem world
    /// generate`); drawn by the generator when absent.
    #[serde(default)]
    targets: Vec<String>,
}

/// A planned suite: its episodes, and what was left out and why (a target
/// that a world has no instance of, one no start pose reaches): each a
/// [`SuiteError::Invalid`] naming the entry, not a reason to drop the
/// whole suite.
#[derive(Debug)]
pub struct Plan {
    pub episodes: Vec<Episode>,
    pub warnings: Vec<SuiteError>,
}

/// A parsed suite.
#[derive(Debug, Clone)]
pub struct Suite {
    pub name: String,
    pub seed: u64,
    pub max_steps: Option<u32>,
    pub min_shortest: f32,
    /// Detector noise for every episode (replaces the worlds' own).
    pub noise: Option<geosem_sim::Noise>,
    noise_line: u32,
    file: String,
    base: Option<PathBuf>,
    entries: Vec<(u32, Entry)>,
    /// Lines of the top-level `max_steps` and `min_shortest` (0: not given).
    max_steps_line: u32,
    min_shortest_line: u32,
}

/// The 1-based line of a top-level `key:` of a YAML text, 0 when absent.
fn top_level_line(src: &str, key: &str) -> u32 {
    src.lines()
        .position(|l| {
            l.strip_prefix(key)
                .is_some_and(|rest| rest.trim_start().starts_with(':'))
        })
        .map_or(0, |i| (i + 1).min(u32::MAX as usize) as u32)
}

/// One episode: a world with its start pose set, a target, a seed, and the
/// shortest lattice path to a success pose (SPL's denominator, computed
/// once here for every policy).
#[derive(Debug, Clone)]
pub struct Episode {
    /// Position in the suite, from 0.
    pub index: usize,
    /// The suite's name (several suites can run in one bench).
    pub suite: String,
    pub world: Arc<World>,
    /// For tables: the embedded world's name, or `generated-house` etc.
    pub group: String,
    pub target: String,
    pub seed: u64,
    pub start: StartPose,
    pub shortest: f64,
}

impl Suite {
    /// The embedded default suite.
    pub fn default_suite() -> Result<Suite, SuiteError> {
        Suite::from_yaml_str(DEFAULT_SUITE_YAML, "bench/suites/default.yaml", None)
    }

    /// An embedded suite by name (`default`, `wide`).
    pub fn embedded(name: &str) -> Option<Result<Suite, SuiteError>> {
        EMBEDDED_SUITES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(n, src)| Suite::from_yaml_str(src, &format!("bench/suites/{n}.yaml"), None))
    }

    /// An embedded suite's name or a suite file.
    pub fn resolve(name_or_path: &str) -> Result<Suite, SuiteError> {
        match Suite::embedded(name_or_path) {
            Some(s) if !Path::new(name_or_path).exists() => s,
            _ => Suite::load(name_or_path),
        }
    }

    /// Reads a suite file; world files in it are relative to its directory.
    pub fn load(path: impl AsRef<Path>) -> Result<Suite, SuiteError> {
        let path = path.as_ref();
        let label = path.display().to_string();
        let src = std::fs::read_to_string(path).map_err(|source| SuiteError::Io {
            path: label.clone(),
            source,
        })?;
        Suite::from_yaml_str(&src, &label, path.parent().map(Path::to_path_buf))
    }

    /// Parses a suite's text; `file` labels messages.
    pub fn from_yaml_str(
        src: &str,
        file: &str,
        base: Option<PathBuf>,
    ) -> Result<Suite, SuiteError> {
        let raw: SuiteFile = serde_saphyr::from_str(src).map_err(|e| {
            let (line, column, message) = geosem_sim::yaml_error_parts(&e);
            SuiteError::Parse {
                file: file.to_string(),
                line,
                column,
                message,
            }
        })?;
        let name = raw.name.unwrap_or_else(|| {
            Path::new(file)
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("suite")
                .to_string()
        });
        let noise_line = raw
            .noise
            .as_ref()
            .map_or(0, |n| n.referenced.line().min(u32::MAX as u64) as u32);
        let suite = Suite {
            name,
            seed: raw.seed,
            max_steps: raw.max_steps,
            min_shortest: raw.min_shortest,
            noise: raw.noise.map(|n| n.value),
            noise_line,
            file: file.to_string(),
            base,
            entries: raw
                .entries
                .into_iter()
                .map(|e| (e.referenced.line().min(u32::MAX as u64) as u32, e.value))
                .collect(),
            max_steps_line: top_level_line(src, "max_steps"),
            min_shortest_line: top_level_line(src, "min_shortest"),
        };
        suite.check()?;
        Ok(suite)
    }

    /// Where the suite came from.
    pub fn source_file(&self) -> &str {
        &self.file
    }

    fn invalid(&self, line: u32, field: String, problem: impl Into<String>) -> SuiteError {
        SuiteError::Invalid {
            file: self.file.clone(),
            line,
            field,
            problem: problem.into(),
        }
    }

    fn failed(
        &self,
        line: u32,
        field: String,
        source: impl Into<Box<dyn std::error::Error + Send + Sync>>,
    ) -> SuiteError {
        SuiteError::Failed {
            file: self.file.clone(),
            line,
            field,
            source: source.into(),
        }
    }

    fn check(&self) -> Result<(), SuiteError> {
        if self.max_steps == Some(0) {
            return Err(self.invalid(self.max_steps_line, "max_steps".into(), "must be positive"));
        }
        if let Some(m) = self.max_steps.filter(|m| *m > MAX_STEPS) {
            return Err(self.invalid(
                self.max_steps_line,
                "max_steps".into(),
                format!("{m} is more than the limit of {MAX_STEPS} steps (MAX_STEPS)"),
            ));
        }
        let m = self.min_shortest;
        if !m.is_finite() || m < 0.0 {
            return Err(self.invalid(
                self.min_shortest_line,
                "min_shortest".into(),
                format!("{m} is not a distance (a finite number of metres >= 0)"),
            ));
        }
        if m > MAX_MIN_SHORTEST {
            return Err(self.invalid(
                self.min_shortest_line,
                "min_shortest".into(),
                format!("{m} m is more than the limit of {MAX_MIN_SHORTEST} m (MAX_MIN_SHORTEST)"),
            ));
        }
        if self.entries.is_empty() {
            return Err(self.invalid(0, "entries".into(), "a suite needs at least one entry"));
        }
        if let Some(n) = &self.noise {
            if let Err(e) = n.validate() {
                return Err(self.invalid(self.noise_line, "noise".into(), e.to_string()));
            }
        }
        let knowledge = geosem_engine::Knowledge::embedded()
            .map_err(|e| self.failed(0, "targets".into(), e))?;
        let mut episodes: u64 = 0;
        for (i, (line, e)) in self.entries.iter().enumerate() {
            let f = |s: &str| format!("entries[{i}]{s}");
            if e.starts > MAX_STARTS {
                return Err(self.invalid(
                    *line,
                    f(".starts"),
                    format!(
                        "{} is more than the limit of {MAX_STARTS} start poses per world and target (MAX_STARTS)",
                        e.starts
                    ),
                ));
            }
            if e.targets.len() > MAX_TARGETS {
                return Err(self.invalid(
                    *line,
                    f(".targets"),
                    format!(
                        "{} targets is more than the limit of {MAX_TARGETS} (MAX_TARGETS)",
                        e.targets.len()
                    ),
                ));
            }
            // The policies reason with the embedded knowledge: a class it
            // does not know would be an episode spent looking for nothing.
            for (j, t) in e.targets.iter().enumerate() {
                knowledge.check_class(t).map_err(|err| {
                    self.invalid(*line, f(&format!(".targets[{j}]")), err.to_string())
                })?;
            }
            let worlds = e.generate.as_ref().map_or(1, |g| {
                g.seeds[1].saturating_sub(g.seeds[0]).saturating_add(1)
            });
            let per_world =
                e.targets.len().max(1) as u64 * (e.starts as u64 + e.world_start as u64);
            episodes = episodes.saturating_add(worlds.saturating_mul(per_world));
            if episodes > MAX_EPISODES {
                return Err(self.invalid(
                    *line,
                    f(""),
                    format!(
                        "the suite reaches {episodes} episodes here, more than the limit of {MAX_EPISODES} (MAX_EPISODES)"
                    ),
                ));
            }
            match (&e.world, &e.generate) {
                (Some(_), None) => {}
                (None, Some(g)) => {
                    g.kind
                        .parse::<Kind>()
                        .map_err(|err| self.failed(*line, f(".generate.kind"), err))?;
                    if g.seeds[0] > g.seeds[1] {
                        return Err(self.invalid(
                            *line,
                            f(".generate.seeds"),
                            "needs [first, last] with first <= last",
                        ));
                    }
                    if g.seeds[1] - g.seeds[0] > 10_000 {
                        return Err(self.invalid(
                            *line,
                            f(".generate.seeds"),
                            "more than 10000 worlds",
                        ));
                    }
                    if let (Some([a, b]), Ok(kind)) = (g.rooms, g.kind.parse::<Kind>()) {
                        let range = kind.rooms_range();
                        if a > b || a < *range.start() || b > *range.end() {
                            return Err(self.invalid(
                                *line,
                                f(".generate.rooms"),
                                format!(
                                    "needs [min, max] within {}..={} for {kind}",
                                    range.start(),
                                    range.end()
                                ),
                            ));
                        }
                    }
                }
                _ => {
                    return Err(self.invalid(
                        *line,
                        f(""),
                        "give exactly one of `world` or `generate`",
                    ));
                }
            }
            if e.starts == 0 && !e.world_start {
                return Err(self.invalid(
                    *line,
                    f(".starts"),
                    "no start poses (starts: 0 and no world_start)",
                ));
            }
        }
        Ok(())
    }

    /// [`Suite::plan_with_warnings`]'s episodes; what it left out is not
    /// reported (use that one to tell the user).
    pub fn plan(&self, seed: u64) -> Result<Vec<Episode>, SuiteError> {
        Ok(self.plan_with_warnings(seed)?.episodes)
    }

    /// Expands the suite into episodes: loads or generates every world,
    /// draws start poses and computes each episode's shortest path, over
    /// all cores. Deterministic per suite and seed. A world's own target
    /// that the knowledge does not know is an error; a target a world has
    /// no instance of, or no start pose reaches, is a warning and leaves
    /// out that world and target only.
    pub fn plan_with_warnings(&self, seed: u64) -> Result<Plan, SuiteError> {
        self.plan_first(seed, None)
    }

    /// [`Suite::plan_with_warnings`] cut to its first `limit` episodes
    /// (all of them for `None`): the same episodes, but worlds are loaded
    /// or generated a few at a time and only until `limit` episodes are
    /// planned, so a limit of one does not build every world of the suite.
    /// What the worlds not built would have left out is not reported.
    pub fn plan_first(&self, seed: u64, limit: Option<usize>) -> Result<Plan, SuiteError> {
        let jobs = std::thread::available_parallelism().map_or(1, |n| n.get());
        let generator = Generator::embedded().map_err(|e| self.failed(0, "generator".into(), e))?;
        // 1. Where each world comes from.
        enum Source {
            Named(String),
            Generated(GenerateOptions),
        }
        let mut sources: Vec<(usize, Source)> = Vec::new();
        for (k, (line, e)) in self.entries.iter().enumerate() {
            if let Some(spec) = &e.world {
                sources.push((k, Source::Named(spec.clone())));
            }
            if let Some(g) = &e.generate {
                let kind: Kind = g.kind.parse().map_err(|err: geosem_sim::GenerateError| {
                    self.invalid(
                        *line,
                        format!("entries[{k}].generate.kind"),
                        err.to_string(),
                    )
                })?;
                for s in g.seeds[0]..=g.seeds[1] {
                    let rooms = g
                        .rooms
                        .map(|[a, b]| a + ((s - g.seeds[0]) % (b - a + 1) as u64) as u32);
                    let target = (!g.targets.is_empty()).then(|| {
                        g.targets[((s - g.seeds[0]) % g.targets.len() as u64) as usize].clone()
                    });
                    sources.push((
                        k,
                        Source::Generated(GenerateOptions {
                            kind,
                            seed: s,
                            rooms,
                            target,
                        }),
                    ));
                }
            }
        }
        let knowledge = geosem_engine::Knowledge::embedded()
            .map_err(|e| self.failed(0, "targets".into(), e))?;
        let mut warnings = Vec::new();
        let mut episodes = Vec::new();
        // Worlds are built `chunk` at a time (all at once without a limit);
        // each keeps its number `w` in the whole suite, and each episode
        // its index, so the episodes are the same either way.
        let chunk = match limit {
            Some(_) => jobs.max(1),
            None => sources.len().max(1),
        };
        for (c, part) in sources.chunks(chunk).enumerate() {
            if limit.is_some_and(|n| episodes.len() >= n) {
                break;
            }
            let base = c * chunk;
            // 2. The worlds, in parallel.
            let worlds = crate::run::par_map(part, jobs, |(k, src)| {
                let line = self.entries[*k].0;
                match src {
                    Source::Named(spec) => {
                        let world = if World::embedded_names().contains(&spec.as_str()) {
                            World::embedded(spec)
                        } else {
                            let p = match &self.base {
                                Some(b) => b.join(spec),
                                None => PathBuf::from(spec),
                            };
                            World::load(&p)
                        }
                        .map_err(|err| {
                            self.invalid(line, format!("entries[{k}].world"), err.to_string())
                        })?;
                        let group = world.name.clone();
                        Ok((world, group))
                    }
                    Source::Generated(o) => generator
                        .generate(o)
                        .map(|w| (w, format!("generated-{}", o.kind)))
                        .map_err(|err| {
                            self.invalid(
                                line,
                                format!("entries[{k}].generate"),
                                format!("seed {}: {err}", o.seed),
                            )
                        }),
                }
            });
            // 3. Start poses per (world, target), in parallel.
            let mut tasks: Vec<(usize, usize, Arc<World>, String, String)> = Vec::new();
            for (w, ((k, _), world)) in part.iter().zip(worlds).enumerate() {
                let w = base + w;
                let (world, group) = world?;
                let (line, e) = &self.entries[*k];
                let targets = if e.targets.is_empty() {
                    knowledge.check_class(&world.target).map_err(|err| {
                        self.invalid(
                            *line,
                            format!("entries[{k}].world"),
                            format!("{}: target: {err}", world.source_file()),
                        )
                    })?;
                    vec![world.target.clone()]
                } else {
                    e.targets.clone()
                };
                let mut world = world;
                for t in &targets {
                    world
                        .kinds
                        .insert(t.clone(), geosem_engine::classes_counting_as(t));
                }
                let world = Arc::new(world);
                for t in targets {
                    if world.instances_of(&t).next().is_none() {
                        warnings.push(self.invalid(
                            *line,
                            format!("entries[{k}].targets"),
                            format!(
                            "{}: no {t} in this world (nor anything that counts as one); left out",
                            world.name
                        ),
                        ));
                        continue;
                    }
                    tasks.push((*k, w, world.clone(), group.clone(), t));
                }
            }
            let starts = crate::run::par_map(&tasks, jobs, |(k, w, world, _, target)| {
                let (line, e) = &self.entries[*k];
                let f = |s: &str| format!("entries[{k}]{s}");
                let mut rng =
                    ChaCha8Rng::seed_from_u64(mix(&[seed, *k as u64, *w as u64, hash_str(target)]));
                let mut starts: Vec<(StartPose, f64)> = Vec::new();
                let mut left_out = Vec::new();
                if e.world_start {
                    let sim =
                        Sim::new(world, 0).map_err(|err| self.failed(*line, f(".world"), err))?;
                    match sim.shortest_success_path(target) {
                    Some(d) => starts.push((world.robot.start, d)),
                    None => left_out.push(self.invalid(
                        *line,
                        f(".world_start"),
                        format!(
                            "{}: no success pose for {target} is reachable from the world's start; left out",
                            world.name
                        ),
                    )),
                }
                }
                let wanted = starts.len() + e.starts as usize;
                let mut tries = 0;
                while starts.len() < wanted && tries < 2 * e.starts + 2 {
                    tries += 1;
                    if let Some((p, d)) =
                        sample_start(world, target, &mut rng, self.min_shortest, 25)
                    {
                        if !starts.iter().any(|(q, _)| q == &p) {
                            starts.push((p, d));
                        }
                    }
                }
                if starts.is_empty() {
                    left_out.push(self.invalid(
                        *line,
                        f(""),
                        format!(
                            "{}: no start pose with a reachable {target} found; left out",
                            world.name
                        ),
                    ));
                }
                Ok((starts, left_out))
            });
            // 4. Episodes, in suite order.
            for ((_, _, world, group, target), starts) in tasks.iter().zip(starts) {
                let (starts, left_out) = starts?;
                warnings.extend(left_out);
                for (start, shortest) in starts {
                    let mut wd = (**world).clone();
                    wd.robot.start = start;
                    if let Some(m) = self.max_steps {
                        wd.max_steps = m;
                    }
                    if self.noise.is_some() {
                        wd.noise = self.noise;
                    }
                    let index = episodes.len();
                    episodes.push(Episode {
                        index,
                        suite: self.name.clone(),
                        world: Arc::new(wd),
                        group: group.clone(),
                        target: target.clone(),
                        seed: mix(&[seed, index as u64]),
                        start,
                        shortest,
                    });
                }
            }
        }
        if let Some(n) = limit {
            episodes.truncate(n);
        }
        Ok(Plan { episodes, warnings })
    }
}

/// A stable mix of numbers into a seed (splitmix64 steps).
pub(crate) fn mix(parts: &[u64]) -> u64 {
    let mut h: u64 = 0x9e37_79b9_7f4a_7c15;
    for &p in parts {
        h ^= p
            .wrapping_add(0x9e37_79b9_7f4a_7c15)
            .wrapping_add(h << 6)
            .wrapping_add(h >> 2);
        h = h.wrapping_mul(0xbf58_476d_1ce4_e5b9);
        h ^= h >> 31;
    }
    h
}

fn hash_str(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x1000_0000_01b3)
    })
}
