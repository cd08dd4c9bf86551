//! The paper's Table 1 for any world: people's games beside the robot's
//! runs from the same starts (count, min, max, mean and median time to
//! find, SR, SPL), as Markdown, and a plot of each player's time with the
//! robot's as a line (SVG).

use crate::results::GameRecord;
use geosem_sim::StartPose;
use std::fmt::Write as _;

/// One start the people played from: the robot runs it once.
#[derive(Debug, Clone, PartialEq)]
pub struct StartKey {
    pub world: String,
    pub world_source: String,
    pub target: String,
    pub start: StartPose,
    pub seed: u64,
}

/// The robot's run from one start.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotResult {
    pub steps: u32,
    pub sim_time: f64,
    pub found: bool,
    pub spl: f64,
}

/// A row of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub who: String,
    pub runs: usize,
    pub found: usize,
    /// Simulated seconds of the runs that found the target.
    pub times: Vec<f64>,
    pub spl_sum: f64,
}

impl Row {
    fn new(who: &str) -> Row {
        Row {
            who: who.into(),
            runs: 0,
            found: 0,
            times: Vec::new(),
            spl_sum: 0.0,
        }
    }
    fn add(&mut self, time: f64, found: bool, spl: f64) {
        self.runs += 1;
        self.spl_sum += spl;
        if found {
            self.found += 1;
            self.times.push(time);
        }
    }
    pub fn sr(&self) -> f64 {
        self.found as f64 / self.runs.max(1) as f64
    }
    pub fn spl(&self) -> f64 {
        self.spl_sum / self.runs.max(1) as f64
    }
    /// (min, max, mean, median) of the times to find; `None` when nothing was found.
    pub fn time_stats(&self) -> Option<(f64, f64, f64, f64)> {
        if self.times.is_empty() {
            return None;
        }
        let mut t = self.times.clone();
        t.sort_by(f64::total_cmp);
        let n = t.len();
        let median = if n % 2 == 1 {
            t[n / 2]
        } else {
            (t[n / 2 - 1] + t[n / 2]) / 2.0
        };
        let mean = t.iter().sum::<f64>() / n as f64;
        Some((t[0], t[n - 1], mean, median))
    }
}

/// The table of one world and target.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub world: String,
    pub target: String,
    pub starts: usize,
    pub people: Row,
    pub robot: Row,
    /// Every game: player, simulated seconds, found, SPL.
    pub games: Vec<(String, f64, bool, f64)>,
}

/// Builds one table per (world, target), asking `robot` for the run from
/// each distinct start once.
pub fn tables<E>(
    games: &[GameRecord],
    mut robot: impl FnMut(&StartKey) -> Result<RobotResult, E>,
) -> Result<Vec<Table>, E> {
    let mut out: Vec<Table> = Vec::new();
    let mut starts: Vec<StartKey> = Vec::new();
    for g in games {
        let i = match out
            .iter()
            .position(|t| t.world == g.world && t.target == g.target)
        {
            Some(i) => i,
            None => {
                out.push(Table {
                    world: g.world.clone(),
                    target: g.target.clone(),
                    starts: 0,
                    people: Row::new("people"),
                    robot: Row::new("geosem robot, same starts"),
                    games: Vec::new(),
                });
                out.len() - 1
            }
        };
        out[i].people.add(g.sim_time, g.found, g.spl);
        out[i]
            .games
            .push((g.player.clone(), g.sim_time, g.found, g.spl));
        let key = StartKey {
            world: g.world.clone(),
            world_source: g.world_source.clone(),
            target: g.target.clone(),
            start: g.start,
            seed: g.seed,
        };
        if !starts.contains(&key) {
            let r = robot(&key)?;
            out[i].robot.add(r.sim_time, r.found, r.spl);
            out[i].starts += 1;
            starts.push(key);
        }
    }
    Ok(out)
}

/// The tables as Markdown.
pub fn markdown(tables: &[Table]) -> String {
    let mut s = String::from("# People and the robot (the paper's Table 1)\n\n");
    if tables.is_empty() {
        s.push_str("No games in the results file.\n");
    }
    for t in tables {
        let _ = writeln!(
            s,
            "## {}: find the {} ({} game{}, {} start{})\n",
            t.world,
            t.target,
            t.people.runs,
            if t.people.runs == 1 { "" } else { "s" },
            t.starts,
            if t.starts == 1 { "" } else { "s" }
        );
        s.push_str("| who | runs | found | min time (s) | max time (s) | mean time (s) | median time (s) | SR | SPL |\n");
        s.push_str("|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
        for row in [&t.people, &t.robot] {
            let times = match row.time_stats() {
                Some((lo, hi, mean, median)) => {
                    format!("{lo:.1} | {hi:.1} | {mean:.1} | {median:.1}")
                }
                None => "- | - | - | -".into(),
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {times} | {:.2} | {:.3} |",
                row.who,
                row.runs,
                row.found,
                row.sr(),
                row.spl()
            );
        }
        s.push_str(
            "\nTimes are simulated seconds to find the target, over the runs that found it: \
             motion plus decision time (a person's time to decide, the robot's to compute). \
             The paper: people 83 s min, 786 s max, 632 s mean; the robot about 117 s.\n\n",
        );
        s.push_str("| player | time (s) | found | SPL |\n|---|---:|---|---:|\n");
        for (p, time, found, spl) in &t.games {
            let _ = writeln!(
                s,
                "| {} | {time:.1} | {} | {spl:.3} |",
                escape_md(p),
                if *found { "yes" } else { "no" }
            );
        }
        s.push('\n');
    }
    s
}

fn escape_md(s: &str) -> String {
    s.replace('|', "\\|")
}

fn escape_xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Each player's time as a bar (green: found, grey: not), the robot's mean
/// time to find as a red line; one panel per table.
pub fn svg(tables: &[Table]) -> String {
    let (w, left, right): (f64, f64, f64) = (720.0, 150.0, 40.0);
    let bar: f64 = 18.0;
    let mut body = String::new();
    let mut y: f64 = 10.0;
    for t in tables {
        let robot = t.robot.time_stats().map(|s| s.2);
        let max = t
            .games
            .iter()
            .map(|g| g.1)
            .chain(robot)
            .fold(1.0f64, f64::max)
            * 1.1;
        let x = |v: f64| left + (w - left - right) * v / max;
        let _ = writeln!(
            body,
            r#"<text x="10" y="{:.0}" font-size="14" font-weight="bold">{}: find the {}</text>"#,
            y + 14.0,
            escape_xml(&t.world),
            escape_xml(&t.target)
        );
        // Room for the robot's label above the bars.
        y += 36.0;
        let top = y;
        let mut order: Vec<&(String, f64, bool, f64)> = t.games.iter().collect();
        order.sort_by(|a, b| a.1.total_cmp(&b.1));
        for g in &order {
            let fill = if g.2 { "#2a9d55" } else { "#aaaaaa" };
            let _ = writeln!(
                body,
                r#"<text x="{:.0}" y="{:.0}" font-size="11" text-anchor="end">{}</text><rect x="{left}" y="{y:.0}" width="{:.1}" height="{:.0}" fill="{fill}"/><text x="{:.1}" y="{:.0}" font-size="10">{:.1} s</text>"#,
                left - 6.0,
                y + 13.0,
                escape_xml(&g.0),
                (x(g.1) - left).max(1.0),
                bar - 4.0,
                x(g.1) + 4.0,
                y + 12.0,
                g.1
            );
            y += bar;
        }
        if let Some(r) = robot {
            let _ = writeln!(
                body,
                r##"<line x1="{0:.1}" y1="{1:.0}" x2="{0:.1}" y2="{2:.0}" stroke="#d00" stroke-width="2" stroke-dasharray="5,3"/><text x="{3:.1}" y="{4:.0}" font-size="11" fill="#d00">robot {5:.1} s</text>"##,
                x(r),
                top - 18.0,
                y,
                x(r) + 4.0,
                top - 8.0,
                r
            );
        }
        // Axis in seconds.
        let _ = writeln!(
            body,
            r##"<line x1="{left}" y1="{y:.0}" x2="{:.0}" y2="{y:.0}" stroke="#000"/><text x="{left}" y="{:.0}" font-size="10">0</text><text x="{:.0}" y="{:.0}" font-size="10" text-anchor="end">{:.0} s simulated (green: found, grey: not found)</text>"##,
            w - right,
            y + 12.0,
            w - right,
            y + 12.0,
            max
        );
        y += 30.0;
    }
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{:.0}\" font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n{body}</svg>\n",
        y.max(40.0)
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::{Ending, GameRecord};

    fn game(player: &str, time: f64, found: bool, x: f32) -> GameRecord {
        GameRecord {
            world: "paper-cup".into(),
            world_source: "paper-cup".into(),
            target: "Cup".into(),
            start: StartPose {
                x,
                y: 2.5,
                yaw: 0.0,
            },
            seed: 0,
            player: player.into(),
            actions: vec![],
            steps: 3,
            sim_time: time,
            motion_time: 1.0,
            think_time: time - 1.0,
            path_length: 1.0,
            shortest: Some(1.0),
            ending: if found { Ending::Found } else { Ending::GaveUp },
            found,
            spl: if found { 0.5 } else { 0.0 },
            finished_unix: 0,
        }
    }

    #[test]
    fn the_table_has_people_beside_the_robot_from_each_start_once() {
        let games = vec![
            game("ann", 10.0, true, 1.0),
            game("bob", 30.0, true, 1.0),
            game("cy", 20.0, true, 1.5),
            game("dee", 99.0, false, 1.0),
        ];
        let mut asked = Vec::new();
        let t = tables(&games, |k| {
            asked.push(k.start.x);
            Ok::<_, ()>(RobotResult {
                steps: 5,
                sim_time: 12.0,
                found: true,
                spl: 1.0,
            })
        })
        .unwrap();
        assert_eq!(asked, vec![1.0, 1.5], "one robot run per start");
        assert_eq!(t.len(), 1);
        let p = &t[0].people;
        assert_eq!((p.runs, p.found), (4, 3));
        assert_eq!(p.time_stats(), Some((10.0, 30.0, 20.0, 20.0)));
        assert!((p.sr() - 0.75).abs() < 1e-12);
        assert!((p.spl() - 0.375).abs() < 1e-12);
        assert_eq!(t[0].robot.runs, 2);
        let md = markdown(&t);
        assert!(
            md.contains("| people | 4 | 3 | 10.0 | 30.0 | 20.0 | 20.0 | 0.75 | 0.375 |"),
            "{md}"
        );
        assert!(
            md.contains(
                "| geosem robot, same starts | 2 | 2 | 12.0 | 12.0 | 12.0 | 12.0 | 1.00 | 1.000 |"
            ),
            "{md}"
        );
        let svg = svg(&t);
        assert!(
            svg.contains(">ann<") && svg.contains("robot 12.0 s"),
            "{svg}"
        );
        assert_eq!(svg.matches("<rect x=").count(), 4, "a bar per game");
    }

    #[test]
    fn names_are_escaped_in_markdown_and_svg() {
        let games = vec![game("<b>|x&", 5.0, true, 1.0)];
        let t = tables(&games, |_| {
            Ok::<_, ()>(RobotResult {
                steps: 1,
                sim_time: 1.0,
                found: false,
                spl: 0.0,
            })
        })
        .unwrap();
        assert!(markdown(&t).contains("<b>\\|x&"));
        assert!(svg(&t).contains("&lt;b&gt;|x&amp;"));
        assert!(markdown(&t)
            .contains("| geosem robot, same starts | 1 | 0 | - | - | - | - | 0.00 | 0.000 |"));
    }
}
