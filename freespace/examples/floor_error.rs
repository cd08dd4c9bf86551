//! Per-column floor boundary error of the appearance estimator against the
//! simulator's ground truth (the owner buffer), in metres, on textured
//! frames: `cargo run --release -p geosem-freespace --example floor_error
//! [-- --generated N] [--worst DIR]`.
//!
//! Frames: each embedded world, from its start and a few poses around it
//! (8 headings, 0 / 0.5 / 1 m out), in order, one estimator per world (it
//! remembers the floor across frames, as on a robot); then, with
//! `--generated N` (default 6), the generated houses and offices of seeds
//! 1..=N (the default suite's kind of world: every floor material), from
//! their start the same way. Columns where the truth is finite and at most
//! 6 m away are scored; columns where the truth is open floor are counted
//! apart (does the estimator also see it open?). The scored columns are
//! split by what stands at the true boundary (wall, door or opening frame,
//! object) and by the error's sign: `far` (the estimate runs past the
//! obstacle: a collision course) or `near` (free floor taken for an
//! obstacle). `--worst DIR` writes the 12 frames of the largest mean error
//! as PNGs, the true boundary green and the estimate red.

use geosem_freespace::{AppearanceFreeSpace, CameraGeometry};
use geosem_sim::{FloorMaterial, GenerateOptions, PieceKind, Sim, World};
use std::path::PathBuf;
use std::time::Instant;

/// What stands where the true floor ends.
const KINDS: [&str; 3] = ["wall", "frame", "object"];

#[derive(Default)]
struct Tally {
    errors: Vec<f32>,
    /// Per kind: columns, columns more than 0.25 m too far, too near.
    by_kind: [(usize, usize, usize); 3],
    open: (usize, usize),
}

struct Worst {
    mean: f32,
    name: String,
    image: geosem_engine::RgbImage,
    truth: Vec<u32>,
    got: Vec<u32>,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut generated = 6u64;
    let mut worst_dir: Option<PathBuf> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--generated" => generated = args.next().ok_or("--generated N")?.parse()?,
            "--worst" => worst_dir = Some(args.next().ok_or("--worst DIR")?.into()),
            other => return Err(format!("unknown argument {other}").into()),
        }
    }
    let mut worlds: Vec<World> = World::embedded_names()
        .iter()
        .map(|n| World::embedded(n))
        .collect::<Result<_, _>>()?;
    for seed in 1..=generated {
        for kind in [
            geosem_sim::generate::Kind::House,
            geosem_sim::generate::Kind::Office,
        ] {
            worlds.push(geosem_sim::generate::generate(&GenerateOptions::new(
                kind, seed,
            ))?);
        }
    }
    let mut all = Tally::default();
    let mut worst: Vec<Worst> = Vec::new();
    let (mut flat_s, mut tex_s, mut est_s, mut frames) = (0.0, 0.0, 0.0, 0usize);
    println!(
        "| world | floor | frames | columns | median abs error (m) | p90 (m) | within 0.25 m |"
    );
    println!("|---|---|---|---|---|---|---|");
    for world in &worlds {
        let name = world.name.as_str();
        let mut sim = Sim::new(world, 0)?;
        sim.set_textured(true);
        let c = world.camera;
        let est = AppearanceFreeSpace::new(
            CameraGeometry::new(c.height, c.pitch, c.hfov)?,
            Default::default(),
        );
        let (x, y, yaw) = sim.pose();
        let mut mine = Tally::default();
        let mut world_frames = 0;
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
                let frame = textured_at(&sim, world, pose);
                tex_s += t.elapsed().as_secs_f64();
                let truth = sim.floor_truth(&flat);
                let truth_rows = sim.renderer().floor_rows(&flat);
                let t = Instant::now();
                let got_rows = est.floor_rows(&frame.image)?;
                let got = est.try_columns(&frame.image)?;
                est_s += t.elapsed().as_secs_f64();
                frames += 1;
                world_frames += 1;
                let mut sum = 0.0;
                for (u, (a, b)) in got.iter().zip(&truth).enumerate() {
                    if b.is_finite() && *b <= 6.0 {
                        let e = if a.is_finite() { (a - b).abs() } else { 6.0 };
                        mine.errors.push(e.min(6.0));
                        sum += e.min(6.0);
                        let r = truth_rows[u];
                        let kind = match flat.owner(u as u32, r.saturating_sub(1)) {
                            Some(p) => match sim.scene().pieces.get(p).map(|p| p.kind) {
                                Some(PieceKind::Object(_)) => 2,
                                Some(PieceKind::Door(_) | PieceKind::Opening(_)) => 1,
                                _ => 0,
                            },
                            None => 0,
                        };
                        let t = &mut mine.by_kind[kind];
                        t.0 += 1;
                        if e > 0.25 && (!a.is_finite() || a > b) {
                            t.1 += 1;
                        } else if e > 0.25 {
                            t.2 += 1;
                        }
                    } else if b.is_infinite() {
                        mine.open.0 += 1;
                        if a.is_infinite() || *a > 6.0 {
                            mine.open.1 += 1;
                        }
                    }
                }
                if worst_dir.is_some() {
                    worst.push(Worst {
                        mean: sum / got.len().max(1) as f32,
                        name: format!("{name}-{k}-{d}"),
                        image: frame.image.clone(),
                        truth: truth_rows,
                        got: got_rows,
                    });
                    worst.sort_by(|a, b| b.mean.total_cmp(&a.mean));
                    worst.truncate(12);
                }
            }
        }
        let n = mine.errors.len();
        let (med, p90, within) = stats(&mut mine.errors);
        println!(
            "| {name} | {} | {world_frames} | {n} | {med:.3} | {p90:.3} | {:.1} % |",
            FloorMaterial::for_world(&world.name).name(),
            within * 100.0
        );
        all.errors.extend(mine.errors);
        for (a, b) in all.by_kind.iter_mut().zip(mine.by_kind) {
            *a = (a.0 + b.0, a.1 + b.1, a.2 + b.2);
        }
        all.open = (all.open.0 + mine.open.0, all.open.1 + mine.open.1);
    }
    let n = all.errors.len();
    let mean = all.errors.iter().sum::<f32>() / n.max(1) as f32;
    let (med, p90, within) = stats(&mut all.errors);
    println!(
        "| all | | {frames} | {n} | {med:.3} | {p90:.3} | {:.1} % |\n\nmean abs error {mean:.3} m; open-floor columns also open: {} of {}",
        within * 100.0,
        all.open.1,
        all.open.0
    );
    println!("\n| at the true boundary | columns | > 0.25 m too far | > 0.25 m too near |");
    println!("|---|---|---|---|");
    for (k, (n, far, near)) in KINDS.iter().zip(all.by_kind) {
        let pct = |x: usize| 100.0 * x as f32 / n.max(1) as f32;
        println!("| {k} | {n} | {:.1} % | {:.1} % |", pct(far), pct(near));
    }
    println!(
        "\nper frame: flat render {:.2} ms, textured render {:.2} ms, appearance estimate {:.2} ms",
        flat_s * 1e3 / frames as f64,
        tex_s * 1e3 / frames as f64,
        est_s * 1e3 / frames as f64
    );
    if let Some(dir) = worst_dir {
        std::fs::create_dir_all(&dir)?;
        for w in worst {
            let mut img = w.image;
            let h = img.height();
            for (u, (&t, &g)) in w.truth.iter().zip(&w.got).enumerate() {
                for (row, colour) in [(t, [0, 255, 0]), (g, [255, 0, 0])] {
                    let v = row.min(h - 1);
                    img.put_pixel(u as u32, v, image::Rgb(colour));
                }
            }
            let path = dir.join(format!("{:.3}-{}.png", w.mean, w.name));
            img.save(&path)?;
            println!("wrote {}", path.display());
        }
    }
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
    let colours = geosem_sim::piece_colours(sim.scene(), world, sim.palette()).unwrap_or_default();
    sim.renderer()
        .render(sim.scene(), &colours, sim.palette(), pose, Some(&surfaces))
}
