//! `geosem learn ...`: learn relation priors from datasets.

use anyhow::{Context, Result};
use geosem_knowledge::visual_genome::{count, stderr_progress, turtle, Synonyms, VgOptions};
use std::path::PathBuf;

#[derive(clap::Subcommand)]
pub(crate) enum LearnCmd {
    /// coLocatedWith, locatedOnTopOf and occlusionBy from Visual Genome by
    /// frequency statistics (streams the files, progress on stderr)
    VisualGenome {
        /// Visual Genome objects.json
        #[arg(long, value_name = "FILE")]
        objects: PathBuf,
        /// Visual Genome relationships.json
        #[arg(long, value_name = "FILE")]
        relationships: PathBuf,
        /// YAML map of Visual Genome names to ontology classes
        #[arg(
            long,
            value_name = "FILE",
            default_value = "models/visual-genome-synonyms.yaml"
        )]
        synonyms: PathBuf,
        /// A pair must appear together in at least N images
        #[arg(long, value_name = "N", default_value_t = VgOptions::default().min_images)]
        min_images: u64,
        /// Drop statements below P
        #[arg(long, value_name = "P", default_value_t = VgOptions::default().min_probability)]
        min_probability: f64,
        /// The Turtle file to write
        #[arg(short, long, value_name = "FILE")]
        output: PathBuf,
    },
}

pub(crate) fn run(cmd: LearnCmd) -> Result<()> {
    match cmd {
        LearnCmd::VisualGenome {
            objects,
            relationships,
            synonyms,
            min_images,
            min_probability,
            output,
        } => {
            let syn = Synonyms::load(&synonyms)?;
            let bar = stderr_progress();
            let counts = count(&objects, &relationships, &syn, &bar)?;
            let opts = VgOptions {
                min_images,
                min_probability,
            };
            let command = format!(
                "geosem learn visual-genome --objects {} --relationships {} --synonyms {} --min-images {min_images} --min-probability {min_probability} -o {}",
                objects.display(),
                relationships.display(),
                synonyms.display(),
                output.display()
            );
            std::fs::write(&output, turtle(&counts, &opts, &command)?)
                .with_context(|| format!("cannot write {}", output.display()))?;
            eprintln!(
                "wrote {} ({} images, {} of {} objects mapped)",
                output.display(),
                counts.images,
                counts.mapped_objects,
                counts.objects
            );
            Ok(())
        }
    }
}
