//! Per-column floor boundary error of the appearance estimator against the
//! simulator's ground truth (the owner buffer), in metres, on textured
//! frames: `cargo run --release -p geosem-freespace --example floor_error`.
//!
//! Frames: each embedded world, from its start and a few poses around it
//! (8 headings, 0 / 0.5 / 1 m out), in order, one estimator per world (it
//! remembers the floor across frames, as on a robot). Columns where the
//! truth is finite and at most 6 m away are scored; columns where the truth
//! is open floor are counted apart (does the estimator also see it open?).

use geosem_freespace::{AppearanceFreeSpace, CameraGeometry};
use geosem_sim::{FloorMaterial, Sim, World};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut errors: Vec<f32> = Vec::new();
    let mut open = (0usize, 0usize);
    let (mut flat_s, mut tex_s, mut est_s, mut frames) = (0.0, 0.0, 0.0, 0usize);
    println!(
        "| world | floor | frames | columns | median abs error (m) | p90 (m) | within 0.25 m |"
    );
    println!("|---|---|---|---|---|---|---|");
    for name in World::embedded_names() {
        let world = World::embedded(name)?;
        let mut sim = Sim::new(&world, 0)?;
        sim.set_textured(true);
        let c = world.camera;
        let est = AppearanceFreeSpace::new(
            CameraGeometry::new(c.height, c.pitch, c.hfov)?,
            Default::default(),
        );
        let (x, y, yaw) = sim.pose();
        let mut mine = Vec::new();
        for k in 0..8 {
            for d in [0.0f32, 0.5, 1.0] {
                let a = yaw + k as f32 * std::f32::consts::FRAC_PI_4;
                let pose = (x + d * a.cos(), y + d * a.sin(), a);
                if !sim.is_free(pose.0, pose.1) {
                    continue;
                }
                let t = Instant::now();
                let flat = sim.render_frame_at(pose);
                flat_s += t.elapsed().as_secs_f64();
                let t = Instant::now();
                let frame = textured_at(&sim, &world, pose);
                tex_s += t.elapsed().as_secs_f64();
                let truth = sim.floor_truth(&flat);
                let t = Instant::now();
                let got = est.try_columns(&frame.image)?;
                est_s += t.elapsed().as_secs_f64();
                frames += 1;
                for (a, b) in got.iter().zip(&truth) {
                    if b.is_finite() && *b <= 6.0 {
                        let e = if a.is_finite() { (a - b).abs() } else { 6.0 };
                        mine.push(e.min(6.0));
                    } else if b.is_infinite() {
                        open.0 += 1;
                        if a.is_infinite() || *a > 6.0 {
                            open.1 += 1;
                        }
                    }
                }
            }
        }
        let n = mine.len();
        let (med, p90, within) = stats(&mut mine);
        println!(
            "| {name} | {} | {} | {n} | {med:.3} | {p90:.3} | {:.1} % |",
            FloorMaterial::for_world(&world.name).name(),
            frames,
            within * 100.0
        );
        errors.extend(mine);
    }
    let n = errors.len();
    let mean = errors.iter().sum::<f32>() / n.max(1) as f32;
    let (med, p90, within) = stats(&mut errors);
    println!(
        "| all | | {frames} | {n} | {med:.3} | {p90:.3} | {:.1} % |\n\nmean abs error {mean:.3} m; open-floor columns also open: {} of {}",
        within * 100.0,
        open.1,
        open.0
    );
    println!(
        "per frame: flat render {:.2} ms, textured render {:.2} ms, appearance estimate {:.2} ms",
        flat_s * 1e3 / frames as f64,
        tex_s * 1e3 / frames as f64,
        est_s * 1e3 / frames as f64
    );
    Ok(())
}

fn stats(e: &mut [f32]) -> (f32, f32, f32) {
    if e.is_empty() {
        return (f32::NAN, f32::NAN, f32::NAN);
    }
    e.sort_by(f32::total_cmp);
    let q = |p: f32| e[((e.len() - 1) as f32 * p).round() as usize];
    let within = e.iter().filter(|&&x| x <= 0.25).count() as f32 / e.len() as f32;
    (q(0.5), q(0.9), within)
}

/// A textured render at any pose (the simulator renders its own pose).
fn textured_at(sim: &Sim, world: &World, pose: (f32, f32, f32)) -> geosem_sim::Frame {
    let surfaces = geosem_sim::Surfaces::for_world(&world.name, sim.palette());
    let colours =
        geosem_sim::render::piece_colours(sim.scene(), world, sim.palette()).unwrap_or_default();
    sim.renderer()
        .render(sim.scene(), &colours, sim.palette(), pose, Some(&surfaces))
}
