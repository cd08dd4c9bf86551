//! The pictures of an episode: the replay gives back the frames and
//! detections the robot had, and the top-down picture carries its legend
//! and target mark.

use geosem_engine::Knowledge;
use geosem_engine::{Engine, QuerySet};
use geosem_sim::{
    engine_config_for, run_episode, top_down_of, ColourKeyOptions, EpisodeOptions, Replay, World,
};

#[test]
fn the_replay_sees_each_frame_and_detection_the_robot_saw() {
    let world = World::embedded("paper-cup").unwrap();
    let engine = Engine::new(
        engine_config_for(&world),
        Knowledge::embedded().unwrap(),
        QuerySet::embedded().unwrap(),
        &world.target,
    )
    .unwrap();
    // A noisy detector: the replay must draw the same noise, frame by frame.
    let detector = ColourKeyOptions {
        miss_rate: 0.2,
        false_positive_rate: 0.2,
        seed: 7,
        ..ColourKeyOptions::default()
    };
    let options = EpisodeOptions {
        detector: detector.clone(),
        max_steps: Some(40),
        ..EpisodeOptions::default()
    };
    let result = run_episode(&world, engine, &options, |_| {}).unwrap();
    let mut replay = Replay::new(&world, 0, detector).unwrap();
    let mut last = None;
    for r in &result.records {
        let (image, detections) = replay.view().unwrap();
        let mut seen: Vec<&str> = detections.iter().map(|d| d.class.as_str()).collect();
        let mut told: Vec<&str> = r
            .decision
            .why
            .detections
            .iter()
            .map(|d| d.class.as_str())
            .collect();
        seen.sort_unstable();
        told.sort_unstable();
        assert_eq!(seen, told, "step {}", r.step);
        replay.execute(r.decision.action);
        let p = replay.sim().pose();
        assert!(
            (p.0 - r.pose.0).abs() < 1e-4 && (p.1 - r.pose.1).abs() < 1e-4,
            "step {}: replay at {p:?}, episode at {:?}",
            r.step,
            r.pose
        );
        last = Some(image);
    }
    assert!(last.unwrap() == result.last_frame, "the last frame differs");
}

#[test]
fn the_top_down_picture_has_a_legend_beside_the_map_and_the_target_ringed() {
    let world = World::embedded("paper-cup").unwrap();
    let engine = Engine::new(
        engine_config_for(&world),
        Knowledge::embedded().unwrap(),
        QuerySet::embedded().unwrap(),
        &world.target,
    )
    .unwrap();
    let options = EpisodeOptions::default();
    let result = run_episode(&world, engine, &options, |_| {}).unwrap();
    let img = top_down_of(&world, &result, 0).unwrap();
    let sim = geosem_sim::Sim::new(&world, 0).unwrap();
    let (map, t) = geosem_sim::top_down_map(
        sim.world(),
        sim.scene(),
        sim.palette(),
        &Default::default(),
        40.0,
    );
    assert!(
        img.width() > map.width() + 100,
        "a legend panel beside the map"
    );
    // The ring around the cup: on the circle of its radius, the ring colour.
    let cup = &world.objects[world.instances_of("Cup").next().unwrap()];
    let (cx, cy) = t.pixel(cup.at[0], cup.at[1]);
    let r = ((cup.size[0].max(cup.size[1]) * 0.5 + 0.2).max(0.3) * t.px_per_m) as i64;
    let ring = (0..360).step_by(10).any(|deg| {
        let a = (deg as f32).to_radians();
        let (x, y) = (
            cx as i64 + (r as f32 * a.cos()) as i64,
            cy as i64 + (r as f32 * a.sin()) as i64,
        );
        img.get_pixel(x as u32, y as u32).0 == geosem_sim::TARGET_RING
    });
    assert!(ring, "no target ring around the cup at ({cx}, {cy}) r {r}");
    // The landmark colour bar runs from blue to red in the legend.
    let legend_has = |c: [u8; 3]| {
        (map.width()..img.width()).any(|x| (0..img.height()).any(|y| img.get_pixel(x, y).0 == c))
    };
    assert!(legend_has(geosem_sim::score_colour(0.0)));
    assert!(legend_has(geosem_sim::score_colour(1.0)));
}
