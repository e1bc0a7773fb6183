//! The planner on the peers' planning problems: `../shared/peers/planning_queries.json`, the
//! 50 UR5 transfer queries that OMPL's RRT-Connect solves in `../shared/peers/ompl_plan.py`.
//!
//! ```text
//! cargo run --release --example planning_queries -- [QUERIES.json] [--scene scenes/default.toml]
//! ```
//!
//! Each query's cell is the scene's tables (the seed's four 0.4 m tables: the queries' cell)
//! with the query's boxes as fixtures (floor-standing boxes, as tables), one 1 cm cube out of
//! the way (a scene needs one; the peers' cell has none), and the
//! queries' 5 mm clearance; the robot is this project's UR5 and RG2, open. Each query runs
//! twice: the planner as a task uses it (templates, then the search) and the search alone
//! (as OMPL's anchor runs it). It prints one line per query and a summary per set: success,
//! planning time (median / p90 / p99 / max) and path length against the straight line.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, bail};
use serde_json::Value;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut queries = PathBuf::from("../shared/peers/planning_queries.json");
    let mut scene_path = PathBuf::from("scenes/default.toml");
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--scene" => scene_path = it.next().context("--scene needs a file")?.into(),
            other => queries = other.into(),
        }
    }
    let text = std::fs::read_to_string(&queries)
        .with_context(|| format!("{}: cannot read", queries.display()))?;
    let json: Value =
        serde_json::from_str(&text).with_context(|| format!("{}", queries.display()))?;
    let clearance = json["meta"]["clearance_m"].as_f64().unwrap_or(0.005);
    let list = json["queries"].as_array().context("no \"queries\"")?;
    let base = std::fs::read_to_string(&scene_path)
        .with_context(|| format!("{}: cannot read", scene_path.display()))?;
    let cell = base
        .find("[cubes.")
        .map_or(base.as_str(), |i| &base[..i])
        .to_string();
    let mut rows: Vec<Row> = Vec::new();
    for q in list {
        rows.push(run_query(q, &cell, &scene_path, clearance)?);
    }
    println!("{}", summary(&rows));
    Ok(())
}

/// One query's outcome, in both modes.
struct Row {
    set: String,
    /// Templates first: found, time s, method, length rad.
    task: (bool, f64, &'static str, f64),
    /// The search alone.
    search: (bool, f64, f64, usize, usize),
    straight: f64,
}

fn joints(v: &Value) -> anyhow::Result<[f64; 6]> {
    let a = v.as_array().context("joints")?;
    if a.len() != 6 {
        bail!("a configuration needs 6 joints");
    }
    let mut q = [0.0; 6];
    for (i, x) in a.iter().enumerate() {
        q[i] = x.as_f64().context("a joint")?;
    }
    Ok(q)
}

fn length(path: &[[f64; 6]]) -> f64 {
    path.windows(2)
        .map(|w| {
            (0..6)
                .map(|i| (w[1][i] - w[0][i]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .sum()
}

fn run_query(
    q: &Value,
    cell: &str,
    scene_path: &std::path::Path,
    clearance: f64,
) -> anyhow::Result<Row> {
    let id = q["id"].as_str().unwrap_or("?");
    let mut text = cell.to_string();
    for (k, b) in q["boxes"].as_array().into_iter().flatten().enumerate() {
        let c = joints_n::<3>(&b["center"])?;
        let h = joints_n::<3>(&b["half"])?;
        if (c[2] - h[2]).abs() > 1e-9 {
            bail!("{id}: box {k} does not stand on the floor");
        }
        let _ = writeln!(
            text,
            "\n[tables.box{k}]\ncenter_m = [{}, {}]\ntop_z_m = {}\nsize_m = [{}, {}]",
            c[0],
            c[1],
            c[2] + h[2],
            2.0 * h[0],
            2.0 * h[1]
        );
    }
    // A scene needs a cube and a mission: one 1 cm cube in the right table's far corner,
    // away from every query's route (the peers' cell has no cubes).
    let _ = writeln!(
        text,
        "\n[cubes.dummy]\nposition_m = [0.68, -0.18, 0.705]\nsize_m = 0.01\n\n[[missions]]\nname = \"none\"\ntasks = [{{ cube = \"dummy\", table = \"right\", at_m = [0.18, -0.18] }}]"
    );
    let dir = scene_path.parent().unwrap_or(std::path::Path::new("."));
    let file = dir.join(format!(".planning-query-{}.toml", std::process::id()));
    std::fs::write(&file, &text)?;
    // The queries' DH base frame is the world's; this project's `base_link` is the DH base
    // turned by pi about z (ARCHITECTURE.md, kinematics), so the robot stands turned by pi.
    let overrides = [
        format!("motion.clearance_m={clearance}"),
        format!("robot.base_yaw_rad={}", std::f64::consts::PI),
    ];
    let scene = scene::Scene::load(&file, &overrides);
    let _ = std::fs::remove_file(&file);
    let scene = scene.map_err(|e| anyhow::anyhow!("{id}: {e}"))?;
    let cell = sim::Cell::new(&scene)?;
    let model = cellrun::controller_model(&scene, &cell)?;
    let (start, goal) = (joints(&q["start"])?, joints(&q["goal"])?);
    let tcp = q["tcp_start"]
        .as_array()
        .map(|v| v.iter().filter_map(Value::as_f64).collect::<Vec<_>>());
    let ours = (cell.world_from_base() * model.base_from_tcp(&start))
        .translation
        .vector;
    if let Some(t) = tcp.filter(|t| t.len() == 3) {
        // Our TCP is the RG2's, not the peers' 0.185 m: compare the horizontal position.
        let dxy = ((ours.x - t[0]).powi(2) + (ours.y - t[1]).powi(2)).sqrt();
        if dxy > 0.01 {
            bail!(
                "{id}: the start's TCP is at ({:.3}, {:.3}) here, ({:.3}, {:.3}) in the query",
                ours.x,
                ours.y,
                t[0],
                t[1]
            );
        }
    }
    let straight = length(&[start, goal]);
    let task = runner::plan::plan_joint_move(&cell, &scene, &model, &start, &goal, false);
    let search = runner::plan::plan_joint_move(&cell, &scene, &model, &start, &goal, true);
    let row = Row {
        set: q["set"].as_str().unwrap_or("?").to_string(),
        task: match &task {
            Ok(p) => (
                true,
                p.query.wall_time_s,
                p.query.method,
                length(&p.waypoints_q),
            ),
            Err(_) => (false, 0.0, "-", 0.0),
        },
        search: match &search {
            Ok(p) => (
                true,
                p.query.wall_time_s,
                length(&p.waypoints_q),
                p.query.samples,
                p.query.nodes,
            ),
            Err(_) => (false, 0.0, 0.0, 0, 0),
        },
        straight,
    };
    println!(
        "{id:<14} task: {:<11} {:>8.2} ms  length {:>5.2} rad (straight {:.2})   search only: {} {:>8.2} ms  length {:>5.2} ({} samples, {} nodes){}",
        if row.task.0 { row.task.2 } else { "FAILED" },
        row.task.1 * 1e3,
        row.task.3,
        straight,
        if row.search.0 { "ok" } else { "FAILED" },
        row.search.1 * 1e3,
        row.search.2,
        row.search.3,
        row.search.4,
        match (&task, &search) {
            (Err(e), _) | (_, Err(e)) => format!("\n    {e}"),
            _ => String::new(),
        }
    );
    Ok(row)
}

fn joints_n<const N: usize>(v: &Value) -> anyhow::Result<[f64; N]> {
    let a = v.as_array().context("a vector")?;
    let mut q = [0.0; N];
    for (i, x) in a.iter().take(N).enumerate() {
        q[i] = x.as_f64().context("a number")?;
    }
    Ok(q)
}

fn percentiles(mut v: Vec<f64>) -> String {
    if v.is_empty() {
        return "-".into();
    }
    v.sort_by(f64::total_cmp);
    let at = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize] * 1e3;
    format!(
        "{:.2} / {:.2} / {:.2} / {:.2}",
        at(0.5),
        at(0.9),
        at(0.99),
        at(1.0)
    )
}

fn summary(rows: &[Row]) -> String {
    let mut out = String::from(
        "\n| set | queries | task mode: found | templates | ms med / p90 / p99 / max | search only: found | ms med / p90 / p99 / max | search length / straight (med, max) |\n|---|---|---|---|---|---|---|---|\n",
    );
    let mut sets: Vec<String> = rows.iter().map(|r| r.set.clone()).collect();
    sets.dedup();
    sets.push("all".into());
    for set in sets {
        let r: Vec<&Row> = rows
            .iter()
            .filter(|r| set == "all" || r.set == set)
            .collect();
        let found = r.iter().filter(|r| r.task.0).count();
        let templates = r
            .iter()
            .filter(|r| r.task.0 && r.task.2 == "template")
            .count();
        let s_found = r.iter().filter(|r| r.search.0).count();
        let mut ratio: Vec<f64> = r
            .iter()
            .filter(|r| r.search.0 && r.straight > 0.0)
            .map(|r| r.search.2 / r.straight)
            .collect();
        ratio.sort_by(f64::total_cmp);
        let _ = writeln!(
            out,
            "| {set} | {} | {found} | {templates} | {} | {s_found} | {} | {:.2}, {:.2} |",
            r.len(),
            percentiles(r.iter().filter(|r| r.task.0).map(|r| r.task.1).collect()),
            percentiles(
                r.iter()
                    .filter(|r| r.search.0)
                    .map(|r| r.search.1)
                    .collect()
            ),
            ratio.get(ratio.len() / 2).copied().unwrap_or(0.0),
            ratio.last().copied().unwrap_or(0.0),
        );
    }
    out
}
