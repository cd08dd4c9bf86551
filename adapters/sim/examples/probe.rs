use geosem_engine::{Action, Detector, FreeSpaceEstimator, SceneLayout};
fn main() {
    let name = std::env::args().nth(1).unwrap_or("paper-cup".into());
    let acts = std::env::args().nth(2).unwrap_or_default();
    let w = geosem_sim::World::resolve(&name).unwrap();
    let mut sim = geosem_sim::Sim::new(&w, 0).unwrap();
    for c in acts.chars() {
        let a = match c {
            'f' => Action::Forward,
            'l' => Action::RotateLeft,
            'r' => Action::RotateRight,
            _ => Action::Backward,
        };
        println!("{c}: {:?}", sim.execute(a));
    }
    let img = sim.render();
    img.save("/tmp/probe.png").unwrap();
    let fs = sim
        .free_space_estimator()
        .estimate(&img, &SceneLayout::default());
    println!("pose {:?} free {:?}", sim.pose(), fs.per_area);
    for d in sim.detector(Default::default()).detect(&img).unwrap() {
        println!("{d:?}");
    }
}
