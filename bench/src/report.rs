//! Reports of a benchmark run: per-policy summaries, a Markdown table (with
//! a breakdown per world group, per target class and per end reason, for
//! each suite of the run), a CSV with one row per episode, and an SVG bar
//! chart of success rate, SPL and SoftSPL per policy.
//!
//! Every success rate comes with its 95% Wilson score interval and every
//! SPL with a 95% percentile bootstrap interval (2000 resamples of the
//! episodes, a fixed seed: the same rows give the same interval).

use crate::run::{EndReason, EpisodeRow};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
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
    /// 95% Wilson score interval of the success rate.
    pub success_ci: (f64, f64),
    pub spl: f64,
    /// 95% bootstrap interval of the mean SPL.
    pub spl_ci: (f64, f64),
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

/// The 95% Wilson score interval of `k` successes in `n` trials
/// (`(0, 0)` for no trials).
pub fn wilson(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 0.0);
    }
    let z = 1.959_963_984_540_054_f64;
    let (n, p) = (n as f64, k as f64 / n as f64);
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// Resamples of [`bootstrap_mean`].
pub const BOOTSTRAP_RESAMPLES: usize = 2000;
/// Seed of [`bootstrap_mean`]: fixed, so a report is reproducible.
pub const BOOTSTRAP_SEED: u64 = 0x5350_4c5f_4349;

/// The 95% percentile bootstrap interval of the mean of `xs`.
pub fn bootstrap_mean(xs: &[f64]) -> (f64, f64) {
    if xs.is_empty() {
        return (0.0, 0.0);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(BOOTSTRAP_SEED);
    let n = xs.len();
    let mut means: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
        .map(|_| (0..n).map(|_| xs[rng.random_range(0..n)]).sum::<f64>() / n as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    let at = |q: f64| means[((q * (means.len() - 1) as f64).round() as usize).min(means.len() - 1)];
    (at(0.025), at(0.975))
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
            let spls: Vec<f64> = rs.iter().map(|r| r.spl()).collect();
            PolicySummary {
                policy: p.to_string(),
                episodes: rs.len(),
                success_rate: mean(rs.iter().map(|r| r.success as u8 as f64)),
                success_ci: wilson(rs.iter().filter(|r| r.success).count(), rs.len()),
                spl: mean(spls.iter().copied()),
                spl_ci: bootstrap_mean(&spls),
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
    s.push_str("| policy | episodes | SR | SR 95% CI | SPL | SPL 95% CI | SoftSPL | dist. to goal (m) | steps | sim. s | decisions/s | decision p50 (us) | p99 (us) |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for p in summaries {
        let _ = writeln!(
            s,
            "| {} | {} | {:.3} | [{:.3}, {:.3}] | {:.3} | [{:.3}, {:.3}] | {:.3} | {:.2} | {:.1} | {:.1} | {:.0} | {} | {} |",
            p.policy,
            p.episodes,
            p.success_rate,
            p.success_ci.0,
            p.success_ci.1,
            p.spl,
            p.spl_ci.0,
            p.spl_ci.1,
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
    breakdown(
        rows,
        "world",
        "SR / SPL",
        |r| &r.group,
        |rs| {
            format!(
                " {:.2} / {:.2} |",
                mean(rs.iter().map(|r| r.success as u8 as f64)),
                mean(rs.iter().map(|r| r.spl()))
            )
        },
    )
}

/// SR (with its Wilson interval) and SPL per target class (rows) and
/// policy (columns).
pub fn class_table(rows: &[EpisodeRow]) -> String {
    breakdown(
        rows,
        "target",
        "SR [95% CI] / SPL",
        |r| &r.target,
        |rs| {
            let k = rs.iter().filter(|r| r.success).count();
            let (lo, hi) = wilson(k, rs.len());
            format!(
                " {:.2} [{lo:.2}, {hi:.2}] / {:.2} |",
                mean(rs.iter().map(|r| r.success as u8 as f64)),
                mean(rs.iter().map(|r| r.spl()))
            )
        },
    )
}

/// A table with a row per value of `key` (named `head`, in sorted order,
/// with the first policy's episode count) and a column `cells` per policy,
/// each cell `cell` of that policy's episodes with that value.
fn breakdown(
    rows: &[EpisodeRow],
    head: &str,
    cells: &str,
    key: impl Fn(&EpisodeRow) -> &str,
    cell: impl Fn(&[&EpisodeRow]) -> String,
) -> String {
    let policies: Vec<String> = summarize(rows).into_iter().map(|p| p.policy).collect();
    let mut values: BTreeMap<&str, usize> = BTreeMap::new();
    for r in rows.iter().filter(|r| Some(&r.policy) == policies.first()) {
        *values.entry(key(r)).or_insert(0) += 1;
    }
    let mut s = format!("| {head} | episodes |");
    for p in &policies {
        let _ = write!(s, " {p} {cells} |");
    }
    s.push('\n');
    s.push_str(&"|---".repeat(policies.len() + 2));
    s.push_str("|\n");
    for (v, n) in &values {
        let _ = write!(s, "| {v} | {n} |");
        for p in &policies {
            let rs: Vec<&EpisodeRow> = rows
                .iter()
                .filter(|r| &r.policy == p && key(r) == *v)
                .collect();
            s.push_str(&cell(&rs));
        }
        s.push('\n');
    }
    s
}

/// The suites of `rows`, in the order they first appear.
pub fn suites(rows: &[EpisodeRow]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for r in rows {
        if !out.contains(&r.suite) {
            out.push(r.suite.clone());
        }
    }
    out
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

/// The tables of one suite's rows; `h` is the heading level of its sections.
fn suite_sections(s: &mut String, rows: &[EpisodeRow], h: &str) {
    s.push_str(&summary_table(&summarize(rows)));
    let _ = write!(s, "\n{h} Per world\n\n");
    s.push_str(&group_table(rows));
    let _ = write!(s, "\n{h} Per target class\n\n");
    s.push_str(&class_table(rows));
    let _ = write!(s, "\n{h} How episodes ended\n\n");
    s.push_str(&end_table(rows));
}

/// The whole Markdown report: the tables of each suite in the run.
pub fn markdown(title: &str, rows: &[EpisodeRow]) -> String {
    let mut s = format!("# {title}\n\n");
    let names = suites(rows);
    if names.len() <= 1 {
        suite_sections(&mut s, rows, "##");
    } else {
        for name in &names {
            let rs: Vec<EpisodeRow> = rows.iter().filter(|r| &r.suite == name).cloned().collect();
            let _ = write!(s, "## Suite `{name}`\n\n");
            suite_sections(&mut s, &rs, "###");
            s.push('\n');
        }
    }
    s.push_str("\nSR: success rate, with its 95% Wilson score interval. SPL: success weighted by (shortest lattice path / max(path, shortest)), with a 95% percentile bootstrap interval (2000 resamples, fixed seed). SoftSPL: progress toward the nearest success pose weighted the same way. Distance to goal: geodesic lattice distance left at the end. Simulated seconds: motion plus decision time.\n");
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
        "policy,episode,world,group,target,seed,start_x,start_y,start_yaw,success,spl,soft_spl,distance_to_goal,steps,motion_seconds,sim_seconds,path_length,shortest,target_seen,decision_p50_us,decision_p99_us,failure_reason,error,actions,suite\n",
    );
    for r in rows {
        let (p50, p99) = latency_p50_p99(&r.latencies_us);
        let failure = if r.success { "" } else { r.end.name() };
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{:.2},{:.2},{:.0},{},{:.4},{:.4},{:.3},{},{:.2},{:.2},{:.3},{:.3},{},{},{},{},{},{},{}",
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
            r.actions,
            csv_field(&r.suite)
        );
    }
    s
}

/// Grouped bars (SR, SPL, SoftSPL) per policy, as a self-contained SVG;
/// SR and SPL carry their 95% intervals as error bars.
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
        let cis = [Some(p.success_ci), Some(p.spl_ci), None];
        for (j, (((_, colour), v), ci)) in series
            .iter()
            .zip([p.success_rate, p.spl, p.soft_spl])
            .zip(cis)
            .enumerate()
        {
            let bh = v.clamp(0.0, 1.0) * plot_h;
            let x = x0 + 32.0 * j as f64;
            // The label sits above the bar, or above its interval.
            let label_y = bottom - ci.map_or(v, |c| c.1.max(v)).clamp(0.0, 1.0) * plot_h - 3.0;
            let _ = writeln!(
                s,
                "<rect x=\"{x:.1}\" y=\"{:.1}\" width=\"28\" height=\"{bh:.1}\" fill=\"{colour}\"/><text x=\"{:.1}\" y=\"{label_y:.1}\" text-anchor=\"middle\" font-size=\"10\">{v:.2}</text>",
                bottom - bh,
                x + 14.0,
            );
            // The 95% interval as an error bar.
            if let Some((lo, hi)) = ci {
                let (ylo, yhi) = (
                    bottom - lo.clamp(0.0, 1.0) * plot_h,
                    bottom - hi.clamp(0.0, 1.0) * plot_h,
                );
                let xm = x + 14.0;
                let _ = writeln!(
                    s,
                    "<path d=\"M{xm:.1} {ylo:.1}V{yhi:.1}M{:.1} {ylo:.1}H{:.1}M{:.1} {yhi:.1}H{:.1}\" stroke=\"#222\" stroke-width=\"1.2\" fill=\"none\"/>",
                    xm - 5.0,
                    xm + 5.0,
                    xm - 5.0,
                    xm + 5.0
                );
            }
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
