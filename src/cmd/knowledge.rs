//! `geosem knowledge ...`: import priors, query the store, explain a belief,
//! drop what was learned. [`KnowledgeArgs`] is the common way to open the
//! knowledge (embedded ontology or a directory, a SPARQL endpoint on
//! loopback unless --allow-remote-knowledge, the learned graph); other
//! subcommands may flatten it.

use anyhow::{Context, Result};
use geosem_knowledge::default_learned_path;
use geosem_knowledge::{Knowledge, SparqlEndpoint};
use std::path::PathBuf;

/// Where the knowledge comes from.
#[derive(clap::Args, Debug, Clone, Default)]
pub(crate) struct KnowledgeArgs {
    /// Load every *.ttl of DIR instead of the ontology built into the binary
    #[arg(long, value_name = "DIR")]
    pub ontology: Option<PathBuf>,
    /// Use a SPARQL 1.1 Protocol endpoint (http://127.0.0.1:PORT/, loopback unless --allow-remote-knowledge; queries to BASE/query, updates to BASE/update) instead of the embedded store
    #[arg(long, value_name = "URL", conflicts_with = "ontology")]
    pub knowledge: Option<String>,
    /// Let --knowledge name an endpoint on another host (without it only 127.0.0.0/8, ::1 and localhost are used; anything else is refused before any connection or name lookup)
    #[arg(long, requires = "knowledge")]
    pub allow_remote_knowledge: bool,
    /// The learned graph file [default: $GEOSEM_LEARNED, else .geosem/learned.nt]
    #[arg(long, value_name = "FILE")]
    pub learned: Option<PathBuf>,
    /// Run on the prior only: do not load the learned graph
    #[arg(long)]
    pub ignore_learned: bool,
    /// Give up a request to the --knowledge endpoint after SECS [default: 5]
    #[arg(long, value_name = "SECS")]
    pub knowledge_timeout: Option<f64>,
    /// With --knowledge: the robot whose learned graph is written (and dropped by `reset`) [default: the host name]
    #[arg(long, value_name = "ID", requires = "knowledge")]
    pub robot_id: Option<String>,
}

impl KnowledgeArgs {
    /// The --knowledge endpoint with its timeout (nothing sent yet).
    pub(crate) fn endpoint(&self) -> Result<SparqlEndpoint> {
        let url = self.knowledge.as_deref().context("no --knowledge URL")?;
        let reach = super::run::reach(self.allow_remote_knowledge);
        let mut endpoint = SparqlEndpoint::with_reach(url, reach)?;
        if let Some(secs) = self.knowledge_timeout {
            let t = std::time::Duration::try_from_secs_f64(secs)
                .ok()
                .filter(|t| !t.is_zero())
                .with_context(|| {
                    format!("--knowledge-timeout {secs}: expected a number of seconds > 0")
                })?;
            endpoint = endpoint.with_timeout(t);
        }
        let robot = self
            .robot_id
            .clone()
            .unwrap_or_else(super::run::default_robot_id);
        endpoint
            .with_robot(&robot)
            .with_context(|| format!("--robot-id {robot}"))
    }

    pub(crate) fn learned_path(&self) -> PathBuf {
        self.learned.clone().unwrap_or_else(default_learned_path)
    }

    /// Open the knowledge: the endpoint, or the ontology plus the learned
    /// graph (unless --ignore-learned; a damaged learned file is an error).
    pub(crate) fn open(&self) -> Result<Knowledge> {
        if self.knowledge.is_some() {
            let endpoint = self.endpoint()?;
            endpoint.check_ontology()?;
            return Ok(Knowledge::remote(endpoint)?);
        }
        let mut k = match &self.ontology {
            Some(dir) => Knowledge::load_dir(dir)?,
            None => {
                super::warn_embedded_changed(true, false, true);
                Knowledge::embedded()?
            }
        };
        if !self.ignore_learned {
            k.load_learned(&self.learned_path())?;
        }
        Ok(k)
    }
}

#[derive(clap::Subcommand)]
pub(crate) enum KnowledgeCmd {
    /// Generate the house priors (ontology/procthor.ttl) from ProcTHOR's
    /// placement statistics (placement-annotations.json, receptacles.json,
    /// object-groups.json in DIR).
    ImportProcthor {
        /// The directory with ProcTHOR's JSON files [default: $GEOSEM_SHARED/data/procthor, else ../shared/data/procthor]
        #[arg(long, value_name = "DIR")]
        from: Option<PathBuf>,
        /// The Turtle file to write
        #[arg(short, long, value_name = "FILE")]
        output: PathBuf,
    },
    /// Run a SPARQL SELECT (or ASK) query and print a table
    Query {
        /// The query text
        sparql: String,
        #[command(flatten)]
        knowledge: KnowledgeArgs,
    },
    /// What the robot believes about OBJECT and TARGET, and why: prior
    /// statements with sources, learned evidence, final probability
    Explain {
        /// An ontology class, e.g. Bottle
        object: String,
        /// An ontology class, e.g. Cup
        target: String,
        #[command(flatten)]
        knowledge: KnowledgeArgs,
    },
    /// Record one scene by hand, as the engine does after each processed
    /// scene (updateRelations), and save the learned graph
    Observe {
        /// The objects seen together: CLASS or CLASS=CONFIDENCE (default 1.0)
        #[arg(required = true)]
        objects: Vec<String>,
        /// The zone the robot believes it is in
        #[arg(long, value_name = "ZONE")]
        zone: Option<String>,
        #[command(flatten)]
        knowledge: KnowledgeArgs,
    },
    /// Load the ontology (the embedded one, or --ontology DIR) into a SPARQL
    /// server as its prior: the named graph <https://geosem.dev/graph/prior>,
    /// replaced whole. The server must read the union of its graphs as the
    /// default graph (Virtuoso does; `oxigraph serve --union-default-graph`)
    Push {
        /// The server (http://127.0.0.1:PORT/sparql for Virtuoso, http://127.0.0.1:PORT/ for oxigraph serve)
        #[arg(long, value_name = "URL")]
        knowledge: String,
        /// Push every *.ttl of DIR instead of the ontology built into the binary
        #[arg(long, value_name = "DIR")]
        ontology: Option<PathBuf>,
        /// Let --knowledge name a server on another host
        #[arg(long)]
        allow_remote_knowledge: bool,
        /// Give up a request after SECS [default: 5]
        #[arg(long, value_name = "SECS")]
        knowledge_timeout: Option<f64>,
        /// Push this learned file instead of the ontology: its evidence replaces the graph of --robot-id on the server (<https://geosem.dev/graph/learned/ID>; pushing twice counts once), to move a fleet from files to a server
        #[arg(long, value_name = "FILE", conflicts_with = "ontology")]
        learned: Option<PathBuf>,
        /// With --learned: the robot whose graph the file becomes [default: the host name]
        #[arg(long, value_name = "ID", requires = "learned")]
        robot_id: Option<String>,
    },
    /// Write what a server learned (the sum over every robot's graph, as the
    /// policy reads it) into a learned file, to move a fleet from a server
    /// back to files (`geosem run --learned FILE`)
    Pull {
        /// The server
        #[arg(long, value_name = "URL")]
        knowledge: String,
        /// The learned file to write
        #[arg(long, value_name = "FILE")]
        learned: PathBuf,
        /// Replace FILE if it exists (without it an existing file is refused: its evidence may not be on the server)
        #[arg(long)]
        force: bool,
        /// Let --knowledge name a server on another host
        #[arg(long)]
        allow_remote_knowledge: bool,
        /// Give up a request after SECS [default: 5]
        #[arg(long, value_name = "SECS")]
        knowledge_timeout: Option<f64>,
    },
    /// Drop everything learned online (the prior stays)
    Reset {
        #[command(flatten)]
        knowledge: KnowledgeArgs,
    },
}

pub(crate) fn run(cmd: KnowledgeCmd) -> Result<()> {
    match cmd {
        KnowledgeCmd::ImportProcthor { from, output } => import_procthor(from, output),
        KnowledgeCmd::Query { sparql, knowledge } => {
            // Any query, also on a server that holds no ontology yet.
            let k = match knowledge.knowledge {
                Some(_) => Knowledge::remote(knowledge.endpoint()?)?,
                None => knowledge.open()?,
            };
            let table = k.select(std::path::Path::new("<query>"), &sparql)?;
            put!("{}", table.to_text());
            Ok(())
        }
        KnowledgeCmd::Explain {
            object,
            target,
            knowledge,
        } => {
            let k = knowledge.open()?;
            // `(none)` for a misspelt class would read as "no relation".
            k.check_object_or_zone(&object).context("OBJECT")?;
            k.check_object_or_zone(&target).context("TARGET")?;
            let e = k.explain(&object, &target)?;
            put!("{}", e.to_text(&object, &target));
            Ok(())
        }
        KnowledgeCmd::Observe {
            objects,
            zone,
            knowledge,
        } => observe(&objects, zone.as_deref(), &knowledge),
        KnowledgeCmd::Reset { knowledge } => reset(&knowledge),
        KnowledgeCmd::Pull {
            knowledge,
            learned,
            force,
            allow_remote_knowledge,
            knowledge_timeout,
        } => {
            let args = KnowledgeArgs {
                knowledge: Some(knowledge.clone()),
                allow_remote_knowledge,
                knowledge_timeout,
                ..KnowledgeArgs::default()
            };
            anyhow::ensure!(
                force || !learned.exists(),
                "{} exists: its evidence may not be on the server; push it first (`geosem knowledge push --knowledge {knowledge} --learned {}`) or give --force to replace it",
                learned.display(),
                learned.display()
            );
            let moved = args.endpoint()?.pull_learned(&learned)?;
            eprintln!(
                "pulled {} triples ({} scenes, summed over the robots) from {knowledge} into {}",
                moved.triples,
                moved.scenes,
                learned.display()
            );
            Ok(())
        }
        KnowledgeCmd::Push {
            knowledge,
            ontology,
            allow_remote_knowledge,
            knowledge_timeout,
            learned,
            robot_id,
        } => {
            let args = KnowledgeArgs {
                knowledge: Some(knowledge.clone()),
                allow_remote_knowledge,
                knowledge_timeout,
                robot_id,
                ..KnowledgeArgs::default()
            };
            let endpoint = args.endpoint()?;
            if let Some(file) = learned {
                let moved = endpoint.push_learned(&file)?;
                eprintln!(
                    "pushed {} ({} triples, {} scenes) to {knowledge} (graph <{}>)",
                    file.display(),
                    moved.triples,
                    moved.scenes,
                    endpoint.learned_graph()
                );
                return Ok(());
            }
            let prior = match &ontology {
                Some(dir) => Knowledge::load_dir(dir)?,
                None => Knowledge::embedded()?,
            };
            let n = endpoint.push_prior(&prior)?;
            eprintln!(
                "pushed {n} triples of the ontology to {knowledge} (graph <{}>)",
                geosem_knowledge::PRIOR_GRAPH
            );
            Ok(())
        }
    }
}

fn observe(objects: &[String], zone: Option<&str>, args: &KnowledgeArgs) -> Result<()> {
    let mut seen = Vec::new();
    for o in objects {
        let (class, conf) = match o.split_once('=') {
            Some((c, p)) => (
                c,
                p.parse::<f32>()
                    .with_context(|| format!("{o:?}: the confidence after `=` is not a number"))?,
            ),
            None => (o.as_str(), 1.0),
        };
        seen.push((class.to_string(), conf));
    }
    anyhow::ensure!(
        !args.ignore_learned,
        "--ignore-learned would overwrite what was learned"
    );
    let mut k = args.open()?;
    k.update_relations(&seen, zone)?;
    // An endpoint keeps what it learns; the embedded store saves it.
    if k.endpoint().is_none() {
        let path = args.learned_path();
        k.save_learned(&path)?;
        eprintln!("saved {}", path.display());
    }
    Ok(())
}

fn reset(args: &KnowledgeArgs) -> Result<()> {
    if args.knowledge.is_some() {
        args.open()?.reset_learned()?;
        eprintln!(
            "dropped the learned graph at {}",
            args.knowledge.as_deref().unwrap_or("")
        );
        return Ok(());
    }
    let path = args.learned_path();
    match std::fs::remove_file(&path) {
        Ok(()) => eprintln!("removed {}", path.display()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            eprintln!("nothing learned yet ({} does not exist)", path.display())
        }
        Err(e) => return Err(e).with_context(|| format!("cannot remove {}", path.display())),
    }
    Ok(())
}

fn import_procthor(from: Option<PathBuf>, output: PathBuf) -> Result<()> {
    let dir = from.unwrap_or_else(geosem_knowledge::procthor::default_dir);
    let command = format!(
        "geosem knowledge import-procthor --from {} -o {}",
        dir.display(),
        output.display()
    );
    let ttl = geosem_knowledge::procthor::import_turtle(&dir, &command)?;
    std::fs::write(&output, ttl).with_context(|| format!("cannot write {}", output.display()))?;
    eprintln!("wrote {}", output.display());
    Ok(())
}
