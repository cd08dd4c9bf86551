//! The node's brains with the simulator: `detector: colour-key` (the
//! simulator's colour-key detector and floor free-space estimator) and
//! `sim_world` (assume that world's camera and lattice). `detector: onnx`
//! is geosem-ros's [`geosem_ros::brain::onnx_factory`], with the free space
//! of the `free_space` parameter ([`geosem_ros::brain::free_space_factory`]).

use geosem_ros::brain::{Brain, BrainError, BrainFactory, EngineBrain};
use geosem_ros::{DetectorKind, NodeParams};

/// The brain factory the `detector` parameter asks for: the simulator's
/// colour-key detector and floor free-space estimator (`colour-key`, with
/// the camera of `sim_world`), or the ONNX detector (`onnx`).
pub fn factory(params: &NodeParams) -> Result<BrainFactory, BrainError> {
    let config = node_config(params)?;
    match params.detector {
        DetectorKind::ColourKey => colour_key_factory(params, config),
        DetectorKind::Onnx => geosem_ros::brain::onnx_factory(
            params,
            config,
            geosem_ros::brain::free_space_factory(params)?,
        ),
    }
}

/// The colour-key brains: the default palette, the camera of `sim_world`
/// (else the default camera with `camera_hfov_deg`).
fn colour_key_factory(
    params: &NodeParams,
    config: geosem_engine::EngineConfig,
) -> Result<BrainFactory, BrainError> {
    let camera = if params.sim_world.is_empty() {
        geosem_sim::CameraSpec {
            hfov: params.camera_hfov_deg as f32,
            ..geosem_sim::CameraSpec::default()
        }
    } else {
        sim_world(params)?.camera
    };
    Ok(Box::new(move |target: &str| {
        let palette = geosem_sim::Palette::default();
        let free = geosem_sim::FloorFreeSpace::new(camera, palette.floor);
        let det =
            geosem_sim::ColourKeyDetector::new(palette, geosem_sim::ColourKeyOptions::default());
        Ok(Box::new(EngineBrain::with_config(
            config.clone(),
            target,
            Box::new(det),
            Box::new(free),
        )?) as Box<dyn Brain>)
    }))
}

fn sim_world(params: &NodeParams) -> Result<geosem_sim::World, BrainError> {
    geosem_sim::World::embedded(&params.sim_world).map_err(|e| BrainError::Part {
        what: format!("sim_world {}", params.sim_world),
        source: Box::new(e),
    })
}

/// Which engine configuration the node's brains get: the simulator's for
/// `sim_world`'s robot and camera ([`geosem_sim::engine_config_for`], the
/// one builder from a world), else the one of the node's parameters
/// ([`geosem_ros::brain::engine_config`]); the rules' parameters are the
/// node's (`params_file`) either way. A mismatch between the parameters'
/// lattice and `sim_world`'s is an error.
fn node_config(params: &NodeParams) -> Result<geosem_engine::EngineConfig, BrainError> {
    let config = geosem_ros::brain::engine_config(params)?;
    if params.sim_world.is_empty() {
        return Ok(config);
    }
    let world = sim_world(params)?;
    let sim = geosem_sim::engine_config_for(&world);
    if (sim.step_m - config.step_m).abs() > 1e-6 || sim.rotation_deg != config.rotation_deg {
        return Err(BrainError::Setup(format!(
            "step_m {} / rotation_step {} deg do not match sim_world {} ({} m / {} deg)",
            config.step_m, config.rotation_deg, params.sim_world, sim.step_m, sim.rotation_deg
        )));
    }
    Ok(geosem_engine::EngineConfig {
        params: config.params,
        ..sim
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sim_world_keeps_the_rules_parameters_of_params_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("params.yaml");
        let text = include_str!("../../../rules/params.yaml");
        let from = "value: 0.5\n  unit: confidence";
        assert!(text.contains(from));
        std::fs::write(
            &path,
            text.replacen(from, "value: 0.75\n  unit: confidence", 1),
        )
        .unwrap();
        let p = NodeParams {
            sim_world: "paper-cup".into(),
            params_file: path.display().to_string(),
            ..NodeParams::default()
        };
        let config = node_config(&p).unwrap();
        assert_eq!(config.params["found_confidence"], 0.75);
        // The rest is the world's robot and camera.
        let world = geosem_sim::World::embedded("paper-cup").unwrap();
        let sim = geosem_sim::engine_config_for(&world);
        assert_eq!((config.move_s, config.hfov_deg), (sim.move_s, sim.hfov_deg));
    }
}
