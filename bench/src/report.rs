//! Reports of a benchmark run: per-policy summaries, a Markdown table (with
//! a breakdown per world group and per end reason), a CSV with one row per
//! episode, and an SVG bar chart of success rate, SPL and SoftSPL per policy.

use crate::run::{EndReason, EpisodeRow};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// The CSV columns that depend on measured time; everything else is the
/// same for the same suite and seed.
pub const LATENCY_COLUMNS: [&str; 3] = ["sim_seconds", "decision_p50_us", "decision_p99_us"];

/// The figures of one policy over its episodes.
#[derive(Debug, Clone, PartialEq)]
pub struct PolicySummary {
    pub policy: String,
    pub episodes: usize,
    pub success_rate: f64,
    pub spl: f64,
    pub soft_spl: f64,
    pub distance_to_goal: f64,
    pub steps: f64,
    pub sim_seconds: f64,
    pub decisions_per_second: f64,
    pub p50_us: u32,
    pub p99_us: u32,
    pub errors: usize,
}

fn mean(xs: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = xs.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 {
        0.0
    } else {
        s / n as f64
    }
}

/// The `q` quantile (0..1) of sorted values, nearest rank.
fn quantile(sorted: &[u32], q: f64) -> u32 {
    if sorted.is_empty() {
        return 0;
    }
    let k = ((sorted.len() as f64 * q).ceil() as usize).clamp(1, sorted.len()) - 1;
    sorted[k]
}

/// Decision latency p50 and p99 of one episode, microseconds.
pub fn latency_p50_p99(latencies: &[u32]) -> (u32, u32) {
    let mut v = latencies.to_vec();
    v.sort_unstable();
    (quantile(&v, 0.5), quantile(&v, 0.99))
}

/// Summaries in the order policies first appear in `rows`.
pub fn summarize(rows: &[EpisodeRow]) -> Vec<PolicySummary> {
    let mut order: Vec<&str> = Vec::new();
    for r in rows {
        if !order.contains(&r.policy.as_str()) {
            order.push(&r.policy);
        }
    }
    order
        .into_iter()
        .map(|p| {
            let rs: Vec<&EpisodeRow> = rows.iter().filter(|r| r.policy == p).collect();
            let mut lat: Vec<u32> = rs
                .iter()
                .flat_map(|r| r.latencies_us.iter().copied())
                .collect();
            lat.sort_unstable();
            let total_s: f64 = lat.iter().map(|&u| u as f64 * 1e-6).sum();
            PolicySummary {
                policy: p.to_string(),
                episodes: rs.len(),
                success_rate: mean(rs.iter().map(|r| r.success as u8 as f64)),
                spl: mean(rs.iter().map(|r| r.spl())),
                soft_spl: mean(rs.iter().map(|r| r.soft_spl())),
                distance_to_goal: mean(rs.iter().map(|r| r.distance_to_goal)),
                steps: mean(rs.iter().map(|r| r.steps as f64)),
                sim_seconds: mean(rs.iter().map(|r| r.sim_seconds)),
                decisions_per_second: if total_s > 0.0 {
                    lat.len() as f64 / total_s
                } else {
                    0.0
                },
                p50_us: quantile(&lat, 0.5),
                p99_us: quantile(&lat, 0.99),
                errors: rs.iter().filter(|r| r.end == EndReason::Error).count(),
            }
        })
        .collect()
}

/// The summary table in Markdown.
pub fn summary_table(summaries: &[PolicySummary]) -> String {
    let mut s = String::new();
    s.push_str("| policy | episodes | SR | SPL | SoftSPL | dist. to goal (m) | steps | sim. s | decisions/s | decision p50 (us) | p99 (us) |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|\n");
    for p in summaries {
        let _ = writeln!(
            s,
            "| {} | {} | {:.3} | {:.3} | {:.3} | {:.2} | {:.1} | {:.1} | {:.0} | {} | {} |",
            p.policy,
            p.episodes,
            p.success_rate,
            p.spl,
            p.soft_spl,
            p.distance_to_goal,
            p.steps,
            p.sim_seconds,
            p.decisions_per_second,
            p.p50_us,
            p.p99_us
        );
    }
    s
}

/// SR / SPL per world group (rows) and policy (columns).
pub fn group_table(rows: &[EpisodeRow]) -> String {
    let policies: Vec<String> = summarize(rows).into_iter().map(|p| p.policy).collect();
    let mut groups: BTreeMap<&str, usize> = BTreeMap::new();
    for r in rows.iter().filter(|r| Some(&r.policy) == policies.first()) {
        *groups.entry(&r.group).or_insert(0) += 1;
    }
    let mut s = String::from("| world | episodes |");
    for p in &policies {
        let _ = write!(s, " {p} SR / SPL |");
    }
    s.push('\n');
    s.push_str(&"|---".repeat(policies.len() + 2));
    s.push_str("|\n");
    for (g, n) in &groups {
        let _ = write!(s, "| {g} | {n} |");
        for p in &policies {
            let rs: Vec<&EpisodeRow> = rows
                .iter()
                .filter(|r| &r.policy == p && r.group == *g)
                .collect();
            let _ = write!(
                s,
                " {:.2} / {:.2} |",
                mean(rs.iter().map(|r| r.success as u8 as f64)),
                mean(rs.iter().map(|r| r.spl()))
            );
        }
        s.push('\n');
    }
    s
}

/// How episodes ended, per policy.
pub fn end_table(rows: &[EpisodeRow]) -> String {
    let policies: Vec<String> = summarize(rows).into_iter().map(|p| p.policy).collect();
    let ends = [
        EndReason::Success,
        EndReason::FalseFound,
        EndReason::GaveUp,
        EndReason::StepLimitSeen,
        EndReason::StepLimitNeverSeen,
        EndReason::Error,
    ];
    let mut s = String::from("| policy |");
    for e in ends {
        let _ = write!(s, " {} |", e.name());
    }
    s.push('\n');
    s.push_str(&"|---".repeat(ends.len() + 1));
    s.push_str("|\n");
    for p in &policies {
        let _ = write!(s, "| {p} |");
        for e in ends {
            let n = rows.iter().filter(|r| &r.policy == p && r.end == e).count();
            let _ = write!(s, " {n} |");
        }
        s.push('\n');
    }
    s
}

/// The whole Markdown report.
pub fn markdown(title: &str, rows: &[EpisodeRow]) -> String {
    let summaries = summarize(rows);
    let mut s = format!("# {title}\n\n");
    s.push_str(&summary_table(&summaries));
    s.push_str("\nSR: success rate. SPL: success weighted by (shortest lattice path / max(path, shortest)). SoftSPL: progress toward the nearest success pose weighted the same way. Distance to goal: geodesic lattice distance left at the end. Simulated seconds: motion plus decision time.\n\n## Per world\n\n");
    s.push_str(&group_table(rows));
    s.push_str("\n## How episodes ended\n\n");
    s.push_str(&end_table(rows));
    let errors: Vec<&EpisodeRow> = rows.iter().filter(|r| r.error.is_some()).collect();
    if !errors.is_empty() {
        s.push_str("\n## Errors\n\n");
        for r in errors {
            let _ = writeln!(
                s,
                "- {} on {} (episode {}): {}",
                r.policy,
                r.world,
                r.episode,
                r.error.as_deref().unwrap_or("")
            );
        }
    }
    s
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// One row per episode; the columns named in [`LATENCY_COLUMNS`] are the
/// only ones that change between identical runs.
pub fn csv(rows: &[EpisodeRow]) -> String {
    let mut s = String::from(
        "policy,episode,world,group,target,seed,start_x,start_y,start_yaw,success,spl,soft_spl,distance_to_goal,steps,motion_seconds,sim_seconds,path_length,shortest,target_seen,decision_p50_us,decision_p99_us,failure_reason,error,actions\n",
    );
    for r in rows {
        let (p50, p99) = latency_p50_p99(&r.latencies_us);
        let failure = if r.success { "" } else { r.end.name() };
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{:.2},{:.2},{:.0},{},{:.4},{:.4},{:.3},{},{:.2},{:.2},{:.3},{:.3},{},{},{},{},{},{}",
            csv_field(&r.policy),
            r.episode,
            csv_field(&r.world),
            csv_field(&r.group),
            csv_field(&r.target),
            r.seed,
            r.start.x,
            r.start.y,
            r.start.yaw,
            r.success,
            r.spl(),
            r.soft_spl(),
            r.distance_to_goal,
            r.steps,
            r.motion_seconds,
            r.sim_seconds,
            r.path_length,
            r.shortest,
            r.target_seen,
            p50,
            p99,
            failure,
            csv_field(r.error.as_deref().unwrap_or("")),
            r.actions
        );
    }
    s
}

/// Grouped bars (SR, SPL, SoftSPL) per policy, as a self-contained SVG.
pub fn svg(title: &str, summaries: &[PolicySummary]) -> String {
    let (w, h) = (140.0 + 130.0 * summaries.len() as f64, 360.0);
    let (left, top, bottom) = (60.0, 50.0, 300.0);
    let plot_h = bottom - top;
    let esc = |s: &str| {
        s.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
    };
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{}\" y=\"24\" text-anchor=\"middle\" font-size=\"15\">{}</text>\n",
        w / 2.0,
        esc(title)
    );
    for k in 0..=5 {
        let v = k as f64 / 5.0;
        let y = bottom - v * plot_h;
        let _ = writeln!(
            s,
            "<line x1=\"{left}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"#ddd\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{v:.1}</text>",
            w - 20.0,
            left - 6.0,
            y + 4.0
        );
    }
    let series = [
        ("SR", "#3b6fb6"),
        ("SPL", "#e08a2c"),
        ("SoftSPL", "#59a14f"),
    ];
    for (i, p) in summaries.iter().enumerate() {
        let x0 = left + 20.0 + 130.0 * i as f64;
        for (j, ((_, colour), v)) in series
            .iter()
            .zip([p.success_rate, p.spl, p.soft_spl])
            .enumerate()
        {
            let bh = v.clamp(0.0, 1.0) * plot_h;
            let x = x0 + 32.0 * j as f64;
            let _ = writeln!(
                s,
                "<rect x=\"{x:.1}\" y=\"{:.1}\" width=\"28\" height=\"{bh:.1}\" fill=\"{colour}\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" font-size=\"10\">{v:.2}</text>",
                bottom - bh,
                x + 14.0,
                bottom - bh - 3.0
            );
        }
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            x0 + 46.0,
            bottom + 18.0,
            esc(&p.policy)
        );
    }
    for (j, (name, colour)) in series.iter().enumerate() {
        let x = left + 90.0 * j as f64;
        let _ = writeln!(
            s,
            "<rect x=\"{x:.1}\" y=\"{:.1}\" width=\"12\" height=\"12\" fill=\"{colour}\"/><text x=\"{:.1}\" y=\"{:.1}\">{name}</text>",
            h - 30.0,
            x + 16.0,
            h - 20.0
        );
    }
    s.push_str("</svg>\n");
    s
}
