//! Measured poses in the sim loop: the node's colour-key brain, driven by
//! the simulator directly, is given the odometry after every step
//! (`Brain::on_frame_measured`, as the node does with `/odom`). The base is
//! timed (open loop) with heavy slip, so the odometry, which sees where the
//! robot went, falls more than half a cell behind the commanded (dead
//! reckoned) pose; the brain's map must be where the odometry says, on its
//! lattice, not where dead reckoning would put it.

use geosem_engine::{Action, Outcome};
use geosem_ros::brain::Brain;
use geosem_ros::NodeParams;
use geosem_ros::{wrap_angle, Planar};
use geosem_ros_sim::brain::factory;
use geosem_sim::{Actuation, Sim, World};

fn planar((x, y, yaw): (f32, f32, f32)) -> Planar {
    Planar {
        x: x as f64,
        y: y as f64,
        yaw: yaw as f64,
    }
}

#[test]
fn the_map_takes_measured_poses_that_are_more_than_half_a_cell_off_dead_reckoning() {
    let mut world = World::embedded("paper-cup").unwrap();
    world.actuation = Some(Actuation {
        slip: 0.3,
        open_loop: true,
        ..Actuation::default()
    });
    let mut sim = Sim::new(&world, 0).unwrap();
    let step = world.robot.step as f64;
    let turn = (world.robot.rotation_step as f64).to_radians();
    let start = planar(world.start_pose());
    let p = NodeParams {
        sim_world: "paper-cup".into(),
        ..NodeParams::default()
    };
    let mut brain: Box<dyn Brain> = factory(&p).unwrap()("Cup").unwrap();
    let mut outcome = Outcome::Start;
    let mut worst_error = 0.0f64;
    let mut relocated = 0;
    for n in 0..40 {
        // The odometry from the start, and the commanded pose (the lattice).
        let measured = start.relative(&planar(sim.odometry_pose()));
        let commanded = start.relative(&planar(sim.lattice_to_world(sim.lattice_pose())));
        let error = (measured.x - commanded.x).hypot(measured.y - commanded.y);
        let d = brain
            .on_frame_measured(
                &sim.render(),
                n as f64,
                outcome,
                (measured.x, measured.y, measured.yaw),
            )
            .unwrap();
        let (bx, by, byaw) = brain.pose().unwrap();
        // On the lattice cell and heading nearest the measurement.
        assert!(
            (bx - measured.x).abs() <= step / 2.0 + 1e-9
                && (by - measured.y).abs() <= step / 2.0 + 1e-9,
            "step {n}: the map is at ({bx:.2}, {by:.2}), the odometry at ({:.2}, {:.2})",
            measured.x,
            measured.y
        );
        assert!(
            wrap_angle(byaw - measured.yaw).abs() <= turn / 2.0 + 1e-9,
            "step {n}: map heading {byaw:.2}, odometry {:.2}",
            measured.yaw
        );
        if error > step / 2.0 {
            let dead = (commanded.x - bx).hypot(commanded.y - by);
            if dead > 1e-9 {
                relocated += 1;
            }
        }
        worst_error = worst_error.max(error);
        match d.action {
            Action::Stop(_) => break,
            a => outcome = sim.execute(a),
        }
    }
    eprintln!(
        "worst odometry error {worst_error:.3} m (half a cell: {:.3} m); decisions on a measured pose off dead reckoning: {relocated}",
        step / 2.0
    );
    assert!(
        worst_error > step / 2.0,
        "the odometry never fell half a cell behind dead reckoning (worst {worst_error:.3} m)"
    );
    assert!(
        relocated > 0,
        "the map never left the dead-reckoned pose for the measured one"
    );
}
