//! `geosem run`: one simulated episode, a line per step, a summary, and two
//! pictures (top-down map with the trajectory and landmark scores; the last
//! ego-view frame). With no arguments, `geosem` runs `paper-office`.

use anyhow::{Context, Result};
use clap::Args;
use geosem_engine::Knowledge;
use geosem_engine::{Engine, QuerySet};
use geosem_sim::{
    annotate, engine_config_for, run_episode, top_down_of, Annotation, ColourKeyOptions,
    EpisodeOptions, Replay, World,
};
use std::path::{Path, PathBuf};

#[derive(Args, Clone)]
pub(crate) struct RunArgs {
    /// A world file, or the name of an embedded world (paper-office, paper-cup, house-1, ...)
    #[arg(long, default_value = "paper-office")]
    pub world: String,
    /// The class to find (default: the world's target)
    #[arg(long)]
    pub target: Option<String>,
    /// Start pose `X,Y,YAW` (metres, degrees) instead of the world's (a bench episode's start_x, start_y, start_yaw)
    #[arg(long, value_name = "X,Y,YAW")]
    pub start: Option<String>,
    /// Seed of the simulated detector's noise (`--noise`, or the world file's `noise:`)
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Detector noise, e.g. `miss=0.2,confusion=0.1,false_positive=0.05` (keys: miss, miss_frames, confusion, false_positive; rates in [0, 1]; `none` for none). Replaces the world file's `noise:`
    #[arg(long, value_name = "SPEC")]
    pub noise: Option<geosem_sim::Noise>,
    #[command(flatten)]
    pub actuation: ActuationArgs,
    /// Where to write the pictures
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Step limit (default: the world's max_steps)
    #[arg(long)]
    pub max_steps: Option<u32>,
    /// Ontology directory (default: the embedded ontology)
    #[arg(long)]
    pub ontology: Option<PathBuf>,
    /// Learn and last: read this learned graph before the episode, learn online, save it after (and on Ctrl-C). Without it (and without $GEOSEM_LEARNED) the run uses the prior only and writes nothing, so the same command gives the same episode
    #[arg(long, value_name = "FILE")]
    pub learned: Option<PathBuf>,
    /// Run on the prior only: neither read nor write the learned graph
    #[arg(long)]
    pub ignore_learned: bool,
    /// Use what was learned, but learn nothing in this episode (the file is left as it is)
    #[arg(long)]
    pub no_learn: bool,
    /// Keep the knowledge in a SPARQL 1.1 endpoint (http://127.0.0.1:PORT/; loopback unless --allow-remote-knowledge): the policy's queries and the learning updates go there; no learned file
    #[arg(long, value_name = "URL", conflicts_with_all = ["ontology", "learned", "ignore_learned"])]
    pub knowledge: Option<String>,
    /// Let --knowledge name an endpoint on another host (without it only 127.0.0.0/8, ::1 and localhost are used; anything else is refused before any connection or name lookup)
    #[arg(long, requires = "knowledge")]
    pub allow_remote_knowledge: bool,
    /// Give up a request to the --knowledge endpoint after SECS (a hanging endpoint stops the run's learning, it does not hang the run)
    #[arg(long, value_name = "SECS", default_value_t = 5.0)]
    pub knowledge_timeout: f64,
    /// With --knowledge: while the endpoint does not answer, ask it again every SECS in the background (no decision waits for it); once it answers, the journal is sent and the run reads from and learns into it again. 0: not within the run (the next run sends the journal)
    #[arg(
        long,
        value_name = "SECS",
        default_value_t = 10.0,
        requires = "knowledge"
    )]
    pub knowledge_retry: f64,
    /// With --knowledge: keep learning updates the endpoint does not take in FILE, and send what FILE holds for this endpoint before the episode [default: endpoint-journal.jsonl beside the default learned file: $GEOSEM_LEARNED's directory, else .geosem/]
    #[arg(long, value_name = "FILE", requires = "knowledge")]
    pub journal: Option<PathBuf>,
    /// With --knowledge: this robot's name; its learning goes into its own graph <https://geosem.dev/graph/learned/ID> on the server, and the policy reads the sum over every robot's graph [default: the host name]
    #[arg(long, value_name = "ID", requires = "knowledge")]
    pub robot_id: Option<String>,
    /// SPARQL query directory (default: the embedded rules/queries)
    #[arg(long)]
    pub queries: Option<PathBuf>,
    /// Print only the summary
    #[arg(long, short)]
    pub quiet: bool,
    /// No floor grid: the paper's Algorithm 1 alone, on per-area free space
    #[arg(long)]
    pub no_floor_grid: bool,
    /// Write every step's ego view, with detection boxes and the action, to DIR/step-NNNN.png
    #[arg(long, value_name = "DIR")]
    pub frames: Option<PathBuf>,
    /// Where the free floor comes from: `truth` (the simulator's floor boundary from its owner buffer, flat renders), `appearance` (geosem-freespace's appearance estimator on textured, lit renders) or `onnx:MODEL` (geosem-onnx's segmentation estimator with an ADE20K-style ONNX model, floor and rug labels 3 and 28, on textured, lit renders)
    #[arg(
        long,
        value_name = "truth|appearance|onnx:MODEL",
        default_value = "truth"
    )]
    pub free_space: FreeSpaceArg,
    /// Parameters file (default: rules/params.yaml of the checkout, else
    /// the one built in)
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
}

/// `--free-space` of `geosem run`: what `geosem bench` takes, or an ONNX
/// segmentation model, which only the binary (with ONNX Runtime) builds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum FreeSpaceArg {
    Source(geosem_bench::FreeSpaceSource),
    /// `onnx:MODEL`: the model file.
    Onnx(PathBuf),
}

impl std::str::FromStr for FreeSpaceArg {
    type Err = geosem_bench::FreeSpaceSourceError;
    fn from_str(s: &str) -> Result<FreeSpaceArg, Self::Err> {
        match s.trim().strip_prefix("onnx:") {
            Some(model) if !model.is_empty() => Ok(FreeSpaceArg::Onnx(model.into())),
            _ => s.parse().map(FreeSpaceArg::Source),
        }
    }
}

impl Default for RunArgs {
    fn default() -> Self {
        RunArgs {
            world: "paper-office".into(),
            target: None,
            start: None,
            seed: 0,
            noise: None,
            actuation: ActuationArgs::default(),
            out: PathBuf::from("out"),
            max_steps: None,
            ontology: None,
            learned: None,
            ignore_learned: false,
            no_learn: false,
            knowledge: None,
            allow_remote_knowledge: false,
            knowledge_timeout: 5.0,
            knowledge_retry: 10.0,
            journal: None,
            robot_id: None,
            queries: None,
            quiet: false,
            no_floor_grid: false,
            frames: None,
            free_space: FreeSpaceArg::Source(geosem_bench::FreeSpaceSource::Truth),
            params: None,
        }
    }
}

/// The base's actuation noise on the command line (`geosem run`, `geosem
/// bench`): replaces the world file's `actuation:`.
#[derive(Args, Clone, Debug, Default)]
pub(crate) struct ActuationArgs {
    /// Wheel slip: mean fraction of each step lost (each step draws U[0, 2 SLIP]); shorthand for `--actuation slip=SLIP`
    #[arg(long, value_name = "FRACTION")]
    pub slip: Option<f32>,
    /// Actuation noise, e.g. `slip=0.05,angle=2,stall=0.01` (keys: slip, distance, angle (degrees), stall, odometry; `none` for none). Replaces the world file's `actuation:`
    #[arg(long, value_name = "SPEC")]
    pub actuation: Option<geosem_sim::Actuation>,
    /// Drive each step by time, not closed on odometry (slip and stalls then go unnoticed)
    #[arg(long)]
    pub open_loop: bool,
}

impl ActuationArgs {
    /// The actuation for a world whose file says `world`; `None` when
    /// neither says anything.
    pub(crate) fn resolve(
        &self,
        world: Option<geosem_sim::Actuation>,
    ) -> Result<Option<geosem_sim::Actuation>> {
        let mut a = self.actuation.or(world);
        if let Some(slip) = self.slip {
            let mut b = a.unwrap_or_default();
            b.slip = slip;
            b.validate().context("--slip")?;
            a = Some(b);
        }
        if self.open_loop {
            a = Some(geosem_sim::Actuation {
                open_loop: true,
                ..a.unwrap_or_default()
            });
        }
        Ok(a)
    }
}

/// A world by file path or embedded name.
pub(crate) fn load_world(spec: &str) -> Result<World> {
    let path = Path::new(spec);
    if path.exists() {
        return Ok(World::load(path)?);
    }
    World::embedded(spec).with_context(|| {
        format!(
            "no world file `{spec}` and no embedded world of that name (embedded: {})",
            World::embedded_names().join(", ")
        )
    })
}

/// An image-based free-space estimator for a camera.
type BuildEstimator = dyn Fn(geosem_freespace::CameraGeometry) -> Box<dyn geosem_engine::FreeSpaceEstimator>
    + Send
    + Sync;

/// The estimator `--free-space` names; `None` for the ground truth. An
/// ONNX model is loaded here, once (a bad file fails before the episode);
/// each world gets an estimator for its camera on that model.
pub(crate) fn free_space_factory(
    source: &FreeSpaceArg,
) -> Result<Option<geosem_sim::FreeSpaceFactory>> {
    use geosem_freespace::{AppearanceFreeSpace, CameraGeometry};
    let build: std::sync::Arc<BuildEstimator> = match source {
        FreeSpaceArg::Source(geosem_bench::FreeSpaceSource::Appearance) => {
            std::sync::Arc::new(|g| Box::new(AppearanceFreeSpace::new(g, Default::default())))
        }
        FreeSpaceArg::Source(_) => return Ok(None),
        FreeSpaceArg::Onnx(model) => onnx_free_space(model)?,
    };
    Ok(Some(geosem_sim::FreeSpaceFactory(std::sync::Arc::new(
        move |world: &World| {
            let c = world.camera;
            match CameraGeometry::new(c.height, c.pitch, c.hfov) {
                Ok(g) => build(g),
                // World::validate checks the camera; nothing is known otherwise.
                Err(_) => Box::new(geosem_sim::FloorFreeSpace::new(c, [0, 0, 0])),
            }
        },
    ))))
}

/// geosem-onnx's segmentation estimator on `model` (default settings:
/// ADE20K labels, ImageNet normalisation), per camera.
#[cfg(feature = "onnx")]
fn onnx_free_space(model: &Path) -> Result<std::sync::Arc<BuildEstimator>> {
    let model = std::sync::Arc::new(
        geosem_onnx::SegmentationModel::load(model, Default::default())
            .with_context(|| format!("--free-space onnx:{}", model.display()))?,
    );
    Ok(std::sync::Arc::new(move |g| {
        Box::new(geosem_onnx::OnnxFreeSpace::new(
            std::sync::Arc::clone(&model),
            g,
        ))
    }))
}

#[cfg(not(feature = "onnx"))]
fn onnx_free_space(model: &Path) -> Result<std::sync::Arc<BuildEstimator>> {
    anyhow::bail!(
        "--free-space onnx:{}: this geosem is built without its `onnx` feature (ONNX Runtime)",
        model.display()
    )
}

/// Something that follows an episode of `geosem run` as it happens (the
/// browser viewer of `geosem watch`).
pub(crate) trait Watcher {
    fn begin(&mut self, world: &World, target: &str, options: &EpisodeOptions) -> Result<()>;
    fn step(&mut self, record: &geosem_sim::StepRecord);
    fn end(&mut self, result: &geosem_sim::EpisodeResult);
}

/// The exit code of `geosem run` when the episode ran but the target was
/// not found (the robot gave up, declared found out of view or range, or
/// ran out of steps). 1 is an error, 2 a usage error (clap's).
pub(crate) const NOT_FOUND_EXIT: u8 = 3;

/// The episode ran to its end without finding the target: not an error
/// (the summary is printed, the learning saved), but `geosem run` exits with
/// [`NOT_FOUND_EXIT`] so a script can tell.
#[derive(Debug)]
pub(crate) struct NotFound;

impl std::fmt::Display for NotFound {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the target was not found")
    }
}

impl std::error::Error for NotFound {}

/// The exit code of `geosem run` when the run went on without its
/// knowledge server (unreachable, or no answer within
/// `--knowledge-timeout`): the decisions used the rows last read from it,
/// the learning went to the journal. Whether the target was found, the
/// summary says.
pub(crate) const DEGRADED_EXIT: u8 = 4;

/// The run ran degraded ([`DEGRADED_EXIT`]): nothing learned is lost, it
/// waits in the journal.
#[derive(Debug)]
pub(crate) struct Degraded(pub String);

impl std::fmt::Display for Degraded {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Degraded {}

/// Say once, on stderr, that the run goes on without its knowledge server.
fn say_degraded(store: &Knowledge, said: &mut bool) {
    if *said {
        return;
    }
    let Some(d) = store.degraded() else { return };
    *said = true;
    let url = store.endpoint().map_or("", |e| e.url());
    eprintln!(
        "geosem: running degraded: {}. Decisions use the rows last read from the server (kept in {}); learning goes to the journal {}, sent when the server answers again (asked in the background, --knowledge-retry) or by the next run with --knowledge {url}",
        d.cause,
        d.rows.display(),
        d.journal.display()
    );
}

pub(crate) fn run(args: RunArgs) -> Result<()> {
    if run_watched(args, None)? {
        Ok(())
    } else {
        Err(NotFound.into())
    }
}

/// [`run`], with a watcher told of every step; `Ok(true)` when the target
/// was found.
pub(crate) fn run_watched(args: RunArgs, mut watcher: Option<&mut dyn Watcher>) -> Result<bool> {
    super::refuse_stale_rules()?;
    super::warn_embedded_changed(args.ontology.is_none(), args.queries.is_none(), true);
    let mut world = load_world(&args.world)?;
    world.actuation = args.actuation.resolve(world.actuation)?;
    if let Some(s) = args.start.as_deref() {
        world.robot.start = super::play::parse_start(s)?;
    }
    let target = args.target.clone().unwrap_or_else(|| world.target.clone());
    let (knowledge, learned) = open_knowledge(&args)?;
    // A handle on the store (and the endpoint's journal) the engine takes.
    let store = knowledge.clone();
    // Nothing moves for a class the knowledge does not know, or one this
    // world has no instance of.
    let target_field = match &args.target {
        Some(_) => "--target".to_string(),
        None => format!("{}: target", world.source_file()),
    };
    knowledge
        .check_class(&target)
        .with_context(|| target_field.clone())?;
    let queries = match &args.queries {
        Some(d) => QuerySet::load_dir(d)?,
        None => QuerySet::embedded()?,
    };
    let params = super::load_params(args.params.as_deref())?;
    let mut config = engine_config_for(&world).with_params(&params);
    config.learn_online = learned.is_some() || (args.knowledge.is_some() && !args.no_learn);
    let engine = Engine::new(config, knowledge, queries, &target)?;
    let mut said_degraded = false;
    say_degraded(&store, &mut said_degraded);
    check_target_in_world(&world, &engine, &target).with_context(|| target_field.clone())?;
    let noise = args.noise.or(world.noise).unwrap_or_default();
    let actuation = world.actuation.unwrap_or_default();
    say!(
        "geosem: world `{}`, find `{target}` (seed {}, noise {noise}, actuation {actuation})",
        world.name,
        args.seed
    );
    let options = EpisodeOptions {
        target: Some(target.clone()),
        seed: args.seed,
        max_steps: args.max_steps,
        no_floor_grid: args.no_floor_grid,
        detector: ColourKeyOptions::default().with_noise(&noise, args.seed),
        free_space: free_space_factory(&args.free_space)?,
    };
    let quiet = args.quiet;
    if let Some(w) = watcher.as_deref_mut() {
        w.begin(&world, &target, &options)?;
    }
    let result = run_episode(&world, engine, &options, |r| {
        say_degraded(&store, &mut said_degraded);
        if !quiet {
            let outcome = match r.outcome {
                Some(geosem_engine::Outcome::Blocked) => " (blocked)",
                _ => "",
            };
            say!("{:>4}  {}{outcome}", r.step, r.decision);
        }
        if let Some(w) = watcher.as_deref_mut() {
            w.step(r);
        }
    })?;
    if let Some(w) = watcher {
        w.end(&result);
    }
    if let Some(l) = &learned {
        let saved = l.save()?;
        let merged = if saved.merged_scenes > 0.0 {
            format!(
                " (merged with {} scenes another run saved meanwhile)",
                saved.merged_scenes
            )
        } else {
            String::new()
        };
        say!("learned:       saved {}{merged}", l.path.display());
    }
    let verdict = if result.success {
        "FOUND"
    } else if result.declared_found {
        "declared found, but the target is not in view within the success distance"
    } else if result.declared_not_found {
        "target not found (the robot gave up)"
    } else {
        "step limit reached"
    };
    say!();
    say!("result:        {verdict}");
    say!("steps:         {}", result.steps);
    say!(
        "path length:   {:.2} m (shortest {})",
        result.path_length,
        result.shortest.map_or("-".into(), |s| format!("{s:.2} m"))
    );
    say!("SPL:           {:.3}", result.spl());
    say!(
        "simulated:     {:.1} s (paper: robot 117 s, humans 632 s on average)",
        result.sim_time
    );
    say!("wall time:     {:.2} s", result.wall_time.as_secs_f64());
    if let Some(d) = result.distance_to_target {
        say!("to the target: {d:.2} m");
    }
    say_degraded(&store, &mut said_degraded);
    if let Some(d) = store.degraded() {
        say!(
            "knowledge:     DEGRADED: {} queries answered from the kept rows, {} scene update(s) journaled, {} of them sent when the server answered again{} ({})",
            d.cached_reads,
            d.journaled,
            d.replayed,
            if d.recovered {
                "; the run ended on the server"
            } else {
                ""
            },
            d.cause
        );
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let map_path = args.out.join(format!("{}-map.png", world.name));
    let frame_path = args.out.join(format!("{}-last-frame.png", world.name));
    top_down_of(&world, &result, args.seed)?
        .save(&map_path)
        .with_context(|| format!("cannot write {}", map_path.display()))?;
    let last = annotated_frames(&world, &result, &options, args.frames.as_deref())?;
    last.save(&frame_path)
        .with_context(|| format!("cannot write {}", frame_path.display()))?;
    say!(
        "pictures:      {} (top-down: trajectory, landmark scores, legend)",
        map_path.display()
    );
    say!(
        "               {} (last ego view, detections boxed)",
        frame_path.display()
    );
    if let Some(dir) = &args.frames {
        say!(
            "               {}/step-0001.png .. step-{:04}.png (every step)",
            dir.display(),
            result.steps
        );
    }
    learning_outcome(&store, &result)?;
    Ok(result.success)
}

/// The run fails when some of its learning is not where it belongs: kept in
/// the endpoint's journal, or not recorded at all.
///
/// A run that went on without its server (degraded, nothing lost) fails
/// with [`Degraded`] ([`DEGRADED_EXIT`]), whether or not it found the target.
fn learning_outcome(store: &Knowledge, result: &geosem_sim::EpisodeResult) -> Result<()> {
    let url = store.endpoint().map_or("", |e| e.url());
    if let Some(d) = store.degraded().filter(|d| d.lost == 0) {
        if let Some(j) = store.journaled() {
            return Err(Degraded(format!(
                "learning: {} scene update(s) could not be sent to {url} ({}); kept in the journal {}: the next run with --knowledge {url} sends them",
                j.scenes,
                d.cause,
                d.journal.display()
            ))
            .into());
        }
        if d.recovered {
            return Err(Degraded(format!(
                "the knowledge server {url} did not answer for a while ({}); the run used the rows kept in {} meanwhile, and the {} scene update(s) kept then were sent when it answered again",
                d.cause,
                d.rows.display(),
                d.replayed
            ))
            .into());
        }
        return Err(Degraded(format!(
            "the knowledge server {url} did not answer ({}); the run used the rows kept in {} and learned nothing new",
            d.cause,
            d.rows.display()
        ))
        .into());
    }
    if let Some(j) = store.journaled() {
        anyhow::bail!(
            "learning: {} scene update(s) could not be sent to {url} ({}); kept in the journal {}: the next run with --knowledge {url} sends them",
            j.scenes,
            j.cause,
            j.path.display()
        );
    }
    if let Some(e) = &result.learning_error {
        anyhow::bail!("learning: this episode's evidence was not all recorded: {e}");
    }
    Ok(())
}

/// A target the world has no instance of (nor of a subclass, by the
/// knowledge's `target_class` rows) could never be found: an error, named
/// with the classes the world does hold.
fn check_target_in_world(world: &World, engine: &Engine, target: &str) -> Result<()> {
    let counting = engine.target_classes();
    if world
        .objects
        .iter()
        .any(|o| o.class == target || counting.contains(&o.class))
    {
        return Ok(());
    }
    let mut classes: Vec<&str> = world.objects.iter().map(|o| o.class.as_str()).collect();
    classes.sort_unstable();
    classes.dedup();
    anyhow::bail!(
        "world `{}` ({}) has no {target} (nor anything that counts as one); its objects: {}",
        world.name,
        world.source_file(),
        classes.join(", ")
    )
}

/// Replays the episode's frames (geosem-sim's [`Replay`]: the same frames
/// and detections the robot had) and writes each step's annotated ego view
/// into `frames` when given; returns the last one.
fn annotated_frames(
    world: &World,
    result: &geosem_sim::EpisodeResult,
    options: &EpisodeOptions,
    frames: Option<&Path>,
) -> Result<geosem_engine::RgbImage> {
    if let Some(dir) = frames {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let mut replay = Replay::new(world, options.seed, options.detector.clone())?;
    let mut last = None;
    for r in &result.records {
        let (image, detections) = replay
            .view()
            .with_context(|| format!("replaying step {}", r.step))?;
        let caption = format!(
            "step {}  {}  [{}]",
            r.step,
            r.decision.action.name(),
            r.decision.rule
        );
        let a = Annotation {
            detections: &detections,
            target: Some(&result.target),
            caption: Some(caption),
        };
        let img = annotate(&image, &a, 2);
        if let Some(dir) = frames {
            let path = dir.join(format!("step-{:04}.png", r.step));
            img.save(&path)
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
        last = Some(img);
        replay.execute(r.decision.action);
    }
    Ok(last.unwrap_or_else(|| annotate(&result.last_frame, &Annotation::default(), 2)))
}

/// Where learning is saved after the episode: a handle on the engine's store
/// (a cloned [`Knowledge`] shares the store) and the file.
struct LearnedFile {
    knowledge: Knowledge,
    path: PathBuf,
    /// Held while saving, so the Ctrl-C handler and the end of the episode
    /// never write the temporary file at the same time.
    lock: std::sync::Arc<std::sync::Mutex<()>>,
}

impl LearnedFile {
    fn save(&self) -> Result<geosem_knowledge::Saved> {
        let _guard = self.lock.lock().unwrap_or_else(|e| e.into_inner());
        Ok(self.knowledge.save_learned(&self.path)?)
    }
}

/// The default `--robot-id`: the host name (characters a robot id cannot
/// hold become `-`), else `robot`.
pub(crate) fn default_robot_id() -> String {
    let name = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| std::fs::read_to_string("/etc/hostname"))
        .unwrap_or_default();
    let id: String = name
        .trim()
        .chars()
        .take(64)
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-') {
                c
            } else {
                '-'
            }
        })
        .collect();
    if id.is_empty() {
        "robot".into()
    } else {
        id
    }
}

/// Which hosts `--knowledge` may name.
pub(crate) fn reach(allow_remote: bool) -> geosem_knowledge::Reach {
    if allow_remote {
        geosem_knowledge::Reach::Remote
    } else {
        geosem_knowledge::Reach::Loopback
    }
}

/// The knowledge for `geosem run`: the endpoint, or the ontology plus the
/// learned graph (a damaged file is an error naming file and line). Returns
/// the file to save after the episode unless nothing is to be written
/// (`--ignore-learned`, `--no-learn`, an endpoint), and saves it on Ctrl-C.
fn open_knowledge(args: &RunArgs) -> Result<(Knowledge, Option<LearnedFile>)> {
    if let Some(url) = &args.knowledge {
        let timeout = std::time::Duration::try_from_secs_f64(args.knowledge_timeout)
            .ok()
            .filter(|t| !t.is_zero())
            .with_context(|| {
                format!(
                    "--knowledge-timeout {}: expected a number of seconds > 0",
                    args.knowledge_timeout
                )
            })?;
        let robot = args.robot_id.clone().unwrap_or_else(default_robot_id);
        let endpoint =
            geosem_knowledge::SparqlEndpoint::with_reach(url, reach(args.allow_remote_knowledge))?
                .with_timeout(timeout)
                .with_robot(&robot)
                .with_context(|| format!("--robot-id {robot}"))?;
        let retry = std::time::Duration::try_from_secs_f64(args.knowledge_retry)
            .ok()
            .with_context(|| {
                format!(
                    "--knowledge-retry {}: expected a number of seconds >= 0",
                    args.knowledge_retry
                )
            })?;
        let journal = geosem_knowledge::Journal::new(
            args.journal
                .clone()
                .unwrap_or_else(geosem_knowledge::Journal::default_path),
        )
        .retrying_every(Some(retry));
        let knowledge = Knowledge::remote(endpoint.clone())?.with_journal(journal.clone());
        // A server that does not answer: the run goes on degraded, on the
        // rows an earlier run kept (geosem_knowledge::journal).
        match endpoint.check_ontology() {
            Err(e) if !knowledge.note_unreachable(&e) => return Err(e.into()),
            _ => {}
        }
        if knowledge.degraded().is_none() {
            match journal.replay(&endpoint) {
                Ok(0) => {}
                Ok(sent) => say!(
                    "journal:       sent {sent} scene update(s) kept in {} to {url}",
                    journal.path().display()
                ),
                Err(e) if knowledge.note_unreachable(&e) => {}
                Err(e) => {
                    return Err(e).with_context(|| {
                        format!("sending the journal {}", journal.path().display())
                    })
                }
            }
        }
        if knowledge.degraded().is_some() {
            let waiting = journal.pending(url).unwrap_or(0);
            if waiting > 0 {
                say!(
                    "journal:       {waiting} scene update(s) in {} wait for {url}",
                    journal.path().display()
                );
            }
        }
        return Ok((knowledge, None));
    }
    let mut knowledge = match &args.ontology {
        Some(d) => Knowledge::load_dir(d)?,
        None => Knowledge::embedded()?,
    };
    let chosen = args
        .learned
        .clone()
        .or_else(|| std::env::var_os("GEOSEM_LEARNED").map(PathBuf::from));
    let Some(path) = chosen.filter(|_| !args.ignore_learned) else {
        return Ok((knowledge, None));
    };
    knowledge.load_learned(&path)?;
    if args.no_learn {
        return Ok((knowledge, None));
    }
    // A save that cannot succeed fails now, not after the episode.
    knowledge.check_learned_writable(&path)?;
    let learned = LearnedFile {
        knowledge: knowledge.clone(),
        path,
        lock: Default::default(),
    };
    let on_interrupt = LearnedFile {
        knowledge: learned.knowledge.clone(),
        path: learned.path.clone(),
        lock: learned.lock.clone(),
    };
    // Best effort: another handler may be installed already.
    let _ = ctrlc::set_handler(move || {
        let code = match on_interrupt.save() {
            Ok(_) => {
                eprintln!("\ninterrupted: saved {}", on_interrupt.path.display());
                130
            }
            Err(e) => {
                eprintln!("\ninterrupted: error: {e:#}");
                1
            }
        };
        std::process::exit(code);
    });
    Ok((knowledge, Some(learned)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn free_space_takes_truth_appearance_and_an_onnx_model() {
        use geosem_bench::FreeSpaceSource;
        let parse = |s: &str| s.parse::<FreeSpaceArg>();
        assert_eq!(
            parse("appearance").unwrap(),
            FreeSpaceArg::Source(FreeSpaceSource::Appearance)
        );
        assert_eq!(
            parse("onnx:models/seg.onnx").unwrap(),
            FreeSpaceArg::Onnx("models/seg.onnx".into())
        );
        assert!(parse("onnx:").is_err(), "no model named");
        assert!(parse("sonar")
            .unwrap_err()
            .to_string()
            .contains("onnx:MODEL"));
        assert!(free_space_factory(&parse("truth").unwrap())
            .unwrap()
            .is_none());
    }

    #[test]
    fn a_missing_onnx_model_fails_before_the_episode_naming_the_file() {
        let e = free_space_factory(&FreeSpaceArg::Onnx("/nonexistent/seg.onnx".into()))
            .expect_err("refused");
        assert!(format!("{e:#}").contains("/nonexistent/seg.onnx"), "{e:#}");
    }

    #[cfg(feature = "onnx")]
    #[test]
    fn an_onnx_model_gives_each_world_an_estimator_for_its_camera() {
        let model = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/onnx/tests/fixtures/seg_labels_tiny.onnx"
        );
        let factory = free_space_factory(&FreeSpaceArg::Onnx(model.into()))
            .unwrap()
            .expect("an estimator");
        let world = World::embedded("paper-cup").unwrap();
        let est = (factory.0)(&world);
        // Warm floor below row 150, a cool wall above: a wall a few metres off.
        let img = geosem_engine::RgbImage::from_fn(320, 240, |_, v| {
            geosem_onnx::image::Rgb(if v >= 150 {
                [150, 100, 60]
            } else {
                [120, 125, 140]
            })
        });
        let cols = est.columns(&img);
        assert_eq!(cols.len(), 320);
        assert!(
            cols.iter().all(|d| d.is_finite() && *d > 0.5 && *d < 10.0),
            "{cols:?}"
        );
    }
}
