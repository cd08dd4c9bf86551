//! Writes the ego view and a top-down picture of a world's start pose:
//! `cargo run -p geosem-sim --example snapshot -- paper-cup /tmp/out [actions...]`
//! (actions: f b l r; `t` anywhere: textured floors and walls). For
//! eyeballing worlds while authoring them.

use geosem_engine::{Action, Detector};
use geosem_sim::{Sim, World};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map(String::as_str).unwrap_or("paper-cup");
    let out = std::path::PathBuf::from(args.get(2).map(String::as_str).unwrap_or("/tmp"));
    let world = World::resolve(name)?;
    let mut sim = Sim::new(&world, 0)?;
    for a in args.iter().skip(3).flat_map(|s| s.chars()) {
        let action = match a {
            'f' => Action::Forward,
            'b' => Action::Backward,
            'l' => Action::RotateLeft,
            'r' => Action::RotateRight,
            't' => {
                sim.set_textured(true);
                continue;
            }
            _ => continue,
        };
        println!("{a}: {:?} -> {:?}", sim.execute(action), sim.pose());
    }
    let t = std::time::Instant::now();
    let img = sim.render();
    println!("render {:?}", t.elapsed());
    let mut det = sim.detector(Default::default());
    for d in det.detect(&img)? {
        println!("{} {:.2} {:?}", d.class, d.confidence, d.bbox);
    }
    println!(
        "success {} dist {:?}",
        sim.is_success_pose(&world.target),
        sim.distance_to_target(&world.target)
    );
    img.save(out.join(format!("{name}-ego.png")))?;
    sim.top_down(&[], 40.0)
        .save(out.join(format!("{name}-top.png")))?;
    Ok(())
}
