//! The `geosem` command line: run an episode in the simulator (the default),
//! test rules, query knowledge, detect objects, run the ROS 2 node.

use anyhow::Result;
use clap::{Parser, Subcommand};

mod cmd;

/// The exit codes, for `--help` (README.md lists the same).
const EXIT_CODES: &str = "Exit codes:\n  0  success (`run`: the target was found)\n  1  error (bad input, a failed save; `bench`: an episode failed with an error)\n  2  usage error (unknown option, missing argument)\n  3  `run`: the episode ended without finding the target\n  4  `run`: ran degraded: the --knowledge server did not answer; decisions used the rows last read from it, learning kept in the journal\n  130  `run` interrupted (Ctrl-C), learning saved";

#[derive(Parser)]
#[command(
    name = "geosem",
    version,
    about = "Find an object with an RGB camera, semantic knowledge and Datalog rules",
    after_help = EXIT_CODES
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    // Subcommands: one variant per `src/cmd/<name>.rs` module.
    /// Run one simulated episode: a line per step, a summary, and pictures
    #[command(after_help = EXIT_CODES)]
    Run(cmd::run::RunArgs),
    /// Test the policy rules on YAML fact fixtures
    Rules {
        #[command(subcommand)]
        cmd: cmd::rules::RulesCmd,
    },
    /// Detect objects in images with an ONNX model (YOLOX, YOLOv8/YOLO11); prints them and writes annotated PNGs
    #[cfg(feature = "onnx")]
    Detect(cmd::detect::DetectArgs),
    /// Query and explain what the robot knows, import priors, drop what was learned
    Knowledge {
        #[command(subcommand)]
        cmd: cmd::knowledge::KnowledgeCmd,
    },
    /// Learn relation priors from datasets (Visual Genome)
    Learn {
        #[command(subcommand)]
        cmd: cmd::learn::LearnCmd,
    },
    /// Run geosem as a ROS 2 node (`geosem ros`), the simulator as a ROS robot (`sim-bridge`), or send a find_object goal (`find`)
    #[cfg(feature = "ros")]
    Ros(cmd::ros::Args),
    /// Play the robot in the browser (its ego view, its five actions), games saved; `--report RESULTS`: people beside the robot (the paper's Table 1)
    Play(cmd::play::PlayArgs),
    /// Watch a simulated episode in the browser: live, then a replay with a step slider (ego view with boxes, GeoSem map, the rule behind each action)
    Watch(cmd::watch::WatchArgs),
    /// Benchmark policies on a suite of episodes: success rate, SPL, time; writes a table, a CSV and a plot
    #[command(after_help = EXIT_CODES)]
    Bench(cmd::bench::BenchArgs),
    /// Generate worlds: seeded houses and office floors (`world generate --seed N --kind house|office -o FILE`)
    World {
        #[command(subcommand)]
        cmd: cmd::world::WorldCmd,
    },
}

fn main() -> std::process::ExitCode {
    match run(Cli::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        // The summary said so already; the code tells a script.
        Err(e) if e.downcast_ref::<cmd::run::NotFound>().is_some() => {
            std::process::ExitCode::from(cmd::run::NOT_FOUND_EXIT)
        }
        Err(e) if e.downcast_ref::<cmd::run::Degraded>().is_some() => {
            eprintln!("geosem: degraded: {e}");
            std::process::ExitCode::from(cmd::run::DEGRADED_EXIT)
        }
        Err(e) => {
            // The chain of causes, no backtrace: every error names its place.
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        // `cargo run --release` with no arguments: the paper-office episode.
        None => cmd::run::run(cmd::run::RunArgs::default()),
        Some(Command::Run(args)) => cmd::run::run(args),
        Some(Command::Rules { cmd }) => cmd::rules::run(cmd),
        #[cfg(feature = "onnx")]
        Some(Command::Detect(args)) => cmd::detect::run(args),
        Some(Command::Knowledge { cmd }) => cmd::knowledge::run(cmd),
        Some(Command::Learn { cmd }) => cmd::learn::run(cmd),
        #[cfg(feature = "ros")]
        Some(Command::Ros(args)) => cmd::ros::run(args),
        Some(Command::Bench(args)) => cmd::bench::run(args),
        Some(Command::Play(args)) => cmd::play::run(args),
        Some(Command::Watch(args)) => cmd::watch::run(args),
        Some(Command::World { cmd }) => cmd::world::run(cmd),
    }
}
