//! Textured, lit floors and walls change neither what the colour-key
//! detector sees nor the ground-truth floor boundary.

use geosem_engine::Detector;
use geosem_sim::{FloorMaterial, Sim, World};

/// Poses around each embedded world's start: turns and a few steps.
fn poses(sim: &Sim) -> Vec<(f32, f32, f32)> {
    let (x, y, yaw) = sim.pose();
    let mut out = Vec::new();
    for k in 0..8 {
        for d in [0.0f32, 0.5, 1.0] {
            let a = yaw + k as f32 * std::f32::consts::FRAC_PI_4;
            let (px, py) = (x + d * a.cos(), y + d * a.sin());
            if sim.is_free(px, py) {
                out.push((px, py, a));
            }
        }
    }
    out
}

#[test]
fn textures_leave_the_colour_key_detections_and_the_floor_truth_unchanged() {
    let mut materials = std::collections::HashSet::new();
    for name in World::embedded_names() {
        let world = World::embedded(name).unwrap();
        materials.insert(FloorMaterial::for_world(&world.name));
        let flat = Sim::new(&world, 0).unwrap();
        let mut textured = Sim::new(&world, 0).unwrap();
        textured.set_textured(true);
        let mut det_flat = flat.detector(Default::default());
        let mut det_tex = textured.detector(Default::default());
        let mut differing_pixels = 0usize;
        for pose in poses(&flat) {
            let a = flat.render_frame_at(pose);
            let b = textured_frame_at(&world, pose);
            assert_eq!(a.owners, b.owners, "{name} {pose:?}: owners differ");
            differing_pixels += a
                .image
                .pixels()
                .zip(b.image.pixels())
                .filter(|(p, q)| p != q)
                .count();
            assert_eq!(
                det_flat.detect(&a.image).unwrap(),
                det_tex.detect(&b.image).unwrap(),
                "{name} {pose:?}: detections differ"
            );
            // The owner-buffer truth is the palette-colour estimator on a flat frame.
            assert_eq!(
                flat.floor_truth(&a),
                flat.free_space_estimator().column_distances(&a.image),
                "{name} {pose:?}"
            );
            assert_eq!(
                flat.floor_truth(&a),
                flat.floor_truth(&b),
                "{name} {pose:?}"
            );
        }
        assert!(
            differing_pixels > 10_000,
            "{name}: textures changed only {differing_pixels} pixels"
        );
    }
    assert!(
        materials.len() >= 2,
        "the embedded worlds show one floor material"
    );
}

/// A textured render at any pose (render_frame_at is flat by design).
fn textured_frame_at(world: &World, pose: (f32, f32, f32)) -> geosem_sim::Frame {
    let sim = Sim::new(world, 0).unwrap();
    let surfaces = geosem_sim::Surfaces::for_world(&world.name, sim.palette());
    let colours = geosem_sim::piece_colours(sim.scene(), world, sim.palette()).unwrap();
    sim.renderer()
        .render(sim.scene(), &colours, sim.palette(), pose, Some(&surfaces))
}
