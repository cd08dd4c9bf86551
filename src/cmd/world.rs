//! `geosem world generate`: a procedural house or office floor (geosem-sim's
//! generator, with its own placement model) written as a world file that
//! `geosem run --world FILE` reads.

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use geosem_sim::generate::{GenerateOptions, Generator, Kind};
use std::path::PathBuf;

#[derive(Subcommand)]
pub(crate) enum WorldCmd {
    /// Generate a seeded house, office floor, apartment or corridor floor and write it as YAML
    Generate(GenerateArgs),
}

#[derive(Args)]
pub(crate) struct GenerateArgs {
    /// Seed: the same seed gives the same world
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// house, office (the default suite's kinds), apartment or corridor (the wide suite's: one target instance, shelves and cabinets, no corridor / a corridor of up to 44 m)
    #[arg(long, default_value = "house")]
    pub kind: String,
    /// Rooms: house and office 3..=40 corridors included (3..=10 when drawn), apartment 3..=9, corridor 5..=12 along the corridor (default: drawn from the seed)
    #[arg(long)]
    pub rooms: Option<u32>,
    /// The class to find (default: drawn from the placement model's targets)
    #[arg(long)]
    pub target: Option<String>,
    /// Where to write the world file
    #[arg(long, short)]
    pub out: PathBuf,
}

pub(crate) fn run(cmd: WorldCmd) -> Result<()> {
    match cmd {
        WorldCmd::Generate(args) => generate(args),
    }
}

fn generate(args: GenerateArgs) -> Result<()> {
    let kind: Kind = args.kind.parse()?;
    let options = GenerateOptions {
        kind,
        seed: args.seed,
        rooms: args.rooms,
        target: args.target,
    };
    let world = Generator::embedded()?.generate(&options)?;
    let yaml = world.to_yaml()?;
    let header = format!(
        "# {}\n# regenerate: geosem world generate --seed {} --kind {kind}{}{} -o {}\n",
        world.description.as_deref().unwrap_or(""),
        args.seed,
        args.rooms
            .map(|r| format!(" --rooms {r}"))
            .unwrap_or_default(),
        options
            .target
            .as_ref()
            .map(|t| format!(" --target {t}"))
            .unwrap_or_default(),
        args.out.display()
    );
    std::fs::write(&args.out, header + &yaml)
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    say!(
        "wrote {}: {} rooms, {} doors, {} objects, find {} from ({:.2}, {:.2})",
        args.out.display(),
        world.rooms.len(),
        world.doors.len(),
        world.objects.len(),
        world.target,
        world.robot.start.x,
        world.robot.start.y
    );
    Ok(())
}
