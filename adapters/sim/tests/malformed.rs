//! Mutants of the shipped worlds, palette and placement model: each gives a
//! value or an error that names the file, never a panic; a world that
//! parses can be simulated (rendered and driven) without a panic either.

#[path = "../../../tests/support/mutate.rs"]
mod mutate;

use geosem_engine::Action;
use geosem_sim::{Generator, Palette, Sim, World};
use mutate::Mutator;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

const MUTANTS: usize = 150;

fn source(rel: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(rel);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Feed `MUTANTS` mutants of `src` to `parse`; a parse error must name
/// `label`. Returns the mutants that parsed.
fn mutants<T>(
    src: &str,
    seed: u64,
    label: &str,
    parse: impl Fn(&str) -> Result<T, String>,
) -> Vec<(String, T)> {
    let mut m = Mutator::new(seed);
    let mut parsed = Vec::new();
    for i in 0..MUTANTS {
        let text = m.mutate(src);
        match catch_unwind(AssertUnwindSafe(|| parse(&text))) {
            Ok(Ok(v)) => parsed.push((text, v)),
            Ok(Err(msg)) => assert!(
                msg.contains(label),
                "mutant {i} of {label}: the error does not name the file: {msg}\n{text}"
            ),
            Err(_) => panic!("mutant {i} of {label} panicked the parser:\n{text}"),
        }
    }
    parsed
}

#[test]
fn a_malformed_world_is_an_error_or_a_world_never_a_panic() {
    for (k, name) in World::embedded_names().into_iter().enumerate() {
        let label = format!("worlds/{name}.yaml");
        let src = source(&label);
        let parsed = mutants(&src, k as u64, &label, |t| {
            World::from_yaml_str(t, &label).map_err(|e| e.to_string())
        });
        for (text, world) in parsed.iter().take(10) {
            let drive = catch_unwind(AssertUnwindSafe(|| {
                if let Ok(mut sim) = Sim::new(world, 0) {
                    for a in [Action::Forward, Action::RotateLeft, Action::Backward] {
                        let _ = sim.render();
                        let _ = sim.execute(a);
                    }
                    let _ = sim.is_success_pose(&world.target);
                }
            }));
            assert!(
                drive.is_ok(),
                "a mutant of {label} that parsed panicked the simulator:\n{text}"
            );
        }
    }
}

#[test]
fn a_malformed_palette_or_placement_model_is_an_error_never_a_panic() {
    let label = "models/classes/sim.yaml";
    mutants(geosem_sim::DEFAULT_PALETTE_YAML, 7, label, |t| {
        Palette::from_yaml_str(t, label).map_err(|e| e.to_string())
    });
    let label = "generate/placement.yaml";
    mutants(geosem_sim::generate::PLACEMENT_YAML, 8, label, |t| {
        Generator::from_yaml_str(t, label).map_err(|e| e.to_string())
    });
}
