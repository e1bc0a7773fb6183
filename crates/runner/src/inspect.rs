//! The inspection line (`inspect = { feeder = ..., good_table = ..., defective_table = ... }`):
//! stop-and-pick off a belt, each piece judged from the camera alone.
//!
//! The loop, while pieces are to come and the mission has time:
//!
//! 1. The belt runs; every `look_period_s` the camera looks. A piece whose fitted centre is
//!    within the pick zone (`pick_zone_m` back from the belt's end, [`scene::Inspect::ZONE_HALF_M`]
//!    either way, on the belt) stops the belt.
//! 2. After [`STOP_SETTLE_S`] the camera looks again. The piece found nearest the zone's
//!    centre is the next the feeder sent (a belt keeps its order, as a line's tracking
//!    assumes): the controller knows the feeder's count and what a good piece is, never a
//!    piece's colour or size but from the pixels.
//! 3. Its verdict from the look: good when its colour class is the feeder's `color` and its
//!    measured edge within `size_tolerance_m` of `size_m`; else defective.
//! 4. It is picked and placed as a one-task mission ([`crate::run_mission`]) of the scene the
//!    controller believes: the piece as seen (centre, yaw, measured edge, seen colour), the
//!    pieces it has put down where it put them, and its target a free spot of the verdict's
//!    table ([`crate::rules`]' grid). That mission plans,
//!    watches, settles and judges as any other, so a slip, a collision or a misplacement is
//!    named as it is elsewhere, and stops the line.
//! 5. The belt runs again.
//!
//! At the end every piece is judged from the truth, as a test rig would: sorted right (on the
//! table its true defect sends it to), sorted wrong (on the other), or missed (anywhere else:
//! still on the belt, run off its end, on the floor, or never sent).

use std::collections::BTreeMap;

use control::Plant;
use kinematics::UrModel;
use nalgebra::{Isometry3, Vector3};
use scene::{Conveyor, Cube, Feeder, Inspect, Mission, Place, Scene, Task, ValidScene};
use vision::Detection;

use crate::failure::FailureKind;
use crate::report::{Failure, InspectionReport, MissionReport, PieceResult, TaskStatus, Verdict};
use crate::{MissionError, RunOptions};

/// How long the belt stands still before the second look, s: a piece on a stopped belt stops
/// within a millimetre (friction decelerates it at mu g), and sleeps within rapier's 0.5 s.
pub const STOP_SETTLE_S: f64 = 0.6;

/// The time a pick needs beyond its task budget (settle and judge), s.
const PICK_SLACK_S: f64 = 10.0;

/// What the controller believes of a piece it put down: its cube as seen, where it was put.
struct Placed {
    name: String,
    cube: Cube,
    /// The verdict it was put down for.
    defective: bool,
}

/// The line as the controller runs it.
struct Line<'s> {
    scene: &'s ValidScene,
    inspect: &'s Inspect,
    feeder: &'s Feeder,
    conveyor: &'s Conveyor,
    camera: String,
    classes: Vec<vision::ColorClass>,
    background: [[f64; 3]; 4],
    t0_s: f64,
    steps: u64,
}

/// Runs the inspection `inspect` of `mission` on `plant`.
pub(crate) fn run<P: Plant>(
    plant: &mut P,
    scene: &ValidScene,
    mission: &Mission,
    inspect: &Inspect,
    model: &UrModel,
    options: &RunOptions,
) -> Result<MissionReport, MissionError> {
    let unknown = |what: &str| MissionError::UnknownCube(format!("{what} of {}", mission.name));
    let feeder = scene
        .feeders
        .get(&inspect.feeder)
        .ok_or_else(|| unknown("feeder"))?;
    let conveyor = scene
        .conveyors
        .get(&feeder.conveyor)
        .ok_or_else(|| unknown("conveyor"))?;
    let camera = crate::sight::perception_camera(scene).unwrap_or_default();
    let mut line = Line {
        scene,
        inspect,
        feeder,
        conveyor,
        camera,
        classes: crate::sight::classes_of(scene),
        background: vision::Palette::new(BTreeMap::new()).background(),
        t0_s: plant.time_s(),
        steps: 0,
    };
    let pieces: Vec<&scene::Piece> = scene
        .pieces
        .iter()
        .filter(|p| p.feeder == inspect.feeder)
        .collect();
    let deadline_s = line.t0_s + scene.limits.mission_timeout_s;
    let mut report = MissionReport {
        name: mission.name.clone(),
        verdict: Verdict::Fail,
        cubes: Vec::new(),
        tasks: Vec::new(),
        failures: Vec::new(),
        sim_time_s: 0.0,
        steps: 0,
        order: Vec::new(),
        inspection: None,
    };
    let mut placed: Vec<Placed> = Vec::new();
    let mut seen: BTreeMap<String, (Detection, bool, String)> = BTreeMap::new();
    plant.run_conveyor(&line.feeder.conveyor, true);
    for (k, piece) in pieces.iter().enumerate() {
        let Some(found) = line.wait_for_piece(plant, deadline_s)? else {
            let detail = format!(
                "the line ran out of time ({} s) waiting for piece {} of {}",
                scene.limits.mission_timeout_s,
                k + 1,
                pieces.len()
            );
            report
                .failures
                .push(line.failure(plant, FailureKind::Timeout, None, detail));
            break;
        };
        let defective = line.judge(&found);
        let table = if defective {
            &inspect.defective_table
        } else {
            &inspect.good_table
        };
        let sub = line.pick_scene(plant, piece, &found, defective, &placed, deadline_s);
        let sub = match sub.validated() {
            Ok(sub) => sub,
            Err(e) => {
                let detail = format!("piece {} as seen cannot be picked: {e}", piece.name);
                report.failures.push(line.failure(
                    plant,
                    FailureKind::NotSeen,
                    Some(&piece.name),
                    detail,
                ));
                break;
            }
        };
        let pick_t0 = plant.time_s() - line.t0_s;
        let options = RunOptions {
            placed: placed.iter().map(|p| p.name.clone()).collect(),
            ..options.clone()
        };
        let picked = crate::run_mission(plant, &sub, &sub.missions[0], model, &options)?;
        let as_seen = Placed {
            name: piece.name.clone(),
            cube: sub.cubes[&piece.name].clone(),
            defective,
        };
        seen.insert(piece.name.clone(), (found, defective, table.clone()));
        let stop = line.merge(&mut report, picked, k + 1, pick_t0, as_seen, &mut placed);
        if stop {
            break;
        }
        plant.run_conveyor(&line.feeder.conveyor, true);
    }
    plant.run_conveyor(&line.feeder.conveyor, false);
    line.finish(plant, &mut report, &pieces, &seen);
    Ok(report)
}

/// A sorting failure's detail: what the piece was, what the camera made of it, where it is.
fn describe(r: &PieceResult) -> String {
    let truth = match &r.defect {
        Some(why) => format!("defective ({why})"),
        None => "good".to_string(),
    };
    let seen = match (&r.seen_as, &r.seen_class, r.seen_size_m) {
        (Some(as_), Some(class), Some(size)) => {
            format!("seen as {as_} ({class}, {:.1} mm)", size * 1e3)
        }
        _ => "never judged".to_string(),
    };
    let at = match (&r.ended_on, r.final_m) {
        (Some(t), _) => format!("ended on table {t}"),
        (None, Some(p)) => format!("ended at [{:.3}, {:.3}, {:.3}] m", p[0], p[1], p[2]),
        (None, None) => "was never sent".to_string(),
    };
    format!("piece {} is {truth}, {seen}, and {at}", r.name)
}

impl Line<'_> {
    fn failure<P: Plant>(
        &self,
        plant: &P,
        kind: FailureKind,
        cube: Option<&str>,
        detail: String,
    ) -> Failure {
        Failure {
            kind,
            cube: cube.map(str::to_string),
            task: None,
            time_s: plant.time_s() - self.t0_s,
            detail,
        }
    }

    /// Steps the plant `seconds` with every command as it stands (the arm held, the gripper
    /// open): the line's own waiting, outside any task.
    fn wait<P: Plant>(&mut self, plant: &mut P, seconds: f64) -> Result<(), MissionError> {
        let n = (seconds / plant.dt_s()).ceil().max(1.0) as u64;
        for _ in 0..n {
            plant.step()?;
            self.steps += 1;
        }
        Ok(())
    }

    /// The pieces the camera finds now whose centre is in the pick zone, nearest its centre
    /// first.
    fn in_zone<P: Plant>(&self, plant: &mut P) -> Vec<Detection> {
        let Some(capture) = plant.capture(&self.camera) else {
            return Vec::new();
        };
        let found = vision::detect(&capture, &self.classes, &self.background);
        let centre = self.conveyor.length_m() - self.inspect.pick_zone_m;
        let half_width = self.conveyor.size_m[0].min(self.conveyor.size_m[1]) / 2.0;
        let mut zone: Vec<(f64, Detection)> = found
            .found
            .into_iter()
            .filter_map(|d| {
                let p = d.world_from_cube.translation.vector;
                let (s, side) = self.conveyor.along([p.x, p.y]);
                let on_belt = side < half_width && (p.z - self.conveyor.top_z_m).abs() < 0.1;
                let off = (s - centre).abs();
                (on_belt && off <= Inspect::ZONE_HALF_M).then_some((off, d))
            })
            .collect();
        zone.sort_by(|a, b| a.0.total_cmp(&b.0));
        zone.into_iter().map(|(_, d)| d).collect()
    }

    /// Runs the belt until a piece is in the pick zone, stops it, and looks again: the piece
    /// nearest the zone's centre; `None` when the mission's time ran out first.
    fn wait_for_piece<P: Plant>(
        &mut self,
        plant: &mut P,
        deadline_s: f64,
    ) -> Result<Option<Detection>, MissionError> {
        loop {
            if plant.time_s() + self.inspect.look_period_s > deadline_s {
                return Ok(None);
            }
            self.wait(plant, self.inspect.look_period_s)?;
            if self.in_zone(plant).is_empty() {
                continue;
            }
            plant.run_conveyor(&self.feeder.conveyor, false);
            self.wait(plant, STOP_SETTLE_S)?;
            if let Some(found) = self.in_zone(plant).into_iter().next() {
                return Ok(Some(found));
            }
            // It slid out of the zone as the belt stopped: run on.
            plant.run_conveyor(&self.feeder.conveyor, true);
        }
    }

    /// The camera's verdict: defective unless the class is the good colour and the edge is
    /// within the tolerance.
    fn judge(&self, found: &Detection) -> bool {
        found.class != self.feeder.color
            || (found.size_m - self.feeder.size_m).abs() > self.feeder.size_tolerance_m
    }

    /// The one-task scene the controller believes for picking `piece`, seen as `found`.
    fn pick_scene<P: Plant>(
        &self,
        plant: &P,
        piece: &scene::Piece,
        found: &Detection,
        defective: bool,
        placed: &[Placed],
        deadline_s: f64,
    ) -> Scene {
        let mut sub: Scene = Scene::clone(self.scene);
        sub.perception.classes = self.scene.color_classes().into_iter().collect();
        sub.feeders.clear();
        sub.pieces.clear();
        let p = found.world_from_cube.translation.vector;
        let x = found.world_from_cube.rotation * Vector3::x();
        let rgb = self
            .classes
            .iter()
            .find(|c| c.name == found.class)
            .map_or([0.5; 3], |c| c.rgb);
        let cube = Cube {
            position_m: [p.x, p.y, self.conveyor.top_z_m + found.size_m / 2.0],
            yaw_rad: x.y.atan2(x.x),
            size_m: found.size_m,
            mass_kg: self.feeder.mass_kg,
            friction: self.feeder.friction,
            color_rgb: rgb,
        };
        for p in placed {
            sub.cubes.insert(p.name.clone(), p.cube.clone());
        }
        sub.cubes.insert(piece.name.clone(), cube);
        let place = self.target(&sub, defective, placed);
        sub.missions = vec![Mission {
            name: piece.name.clone(),
            tasks: vec![Task {
                cube: piece.name.clone(),
                place,
                release_height_m: 0.0,
                offset_m: [0.0, 0.0],
            }],
            rules: Vec::new(),
            inspect: None,
        }];
        let left = deadline_s - plant.time_s();
        let budget = self.scene.limits.task_timeout_s + self.scene.verdict.settle_s + PICK_SLACK_S;
        sub.limits.mission_timeout_s = budget.min(left).max(plant.dt_s());
        sub
    }

    /// Where a piece of this verdict goes: a free spot of its table; a good one on the last
    /// good one placed, with `good_stack`.
    fn target(&self, sub: &Scene, defective: bool, placed: &[Placed]) -> Place {
        let table_name = if defective {
            &self.inspect.defective_table
        } else {
            &self.inspect.good_table
        };
        if self.inspect.good_stack && !defective {
            if let Some(top) = placed.iter().rev().find(|p| !p.defective) {
                return Place::OnCube {
                    on: top.name.clone(),
                };
            }
        }
        let table = &sub.tables[table_name];
        let taken: Vec<[f64; 2]> = sub
            .cubes
            .values()
            .map(|c| [c.position_m[0], c.position_m[1]])
            .collect();
        let at_m = crate::rules::free_spot(table, &taken).unwrap_or([0.0, 0.0]);
        Place::Table {
            table: table_name.clone(),
            at_m,
        }
    }

    /// Adds pick `n`'s report to the line's; whether the line stops (a failure).
    fn merge(
        &self,
        report: &mut MissionReport,
        picked: MissionReport,
        n: usize,
        pick_t0: f64,
        mut piece: Placed,
        placed: &mut Vec<Placed>,
    ) -> bool {
        report.steps += picked.steps;
        let true_size = self.scene.cube(&piece.name).map(|c| c.size_m);
        for mut task in picked.tasks {
            task.task = n;
            // The pick's scene holds the size as seen; the report compares with the truth.
            if let (Some(p), Some(size)) = (task.perception.as_mut(), true_size) {
                p.size_error_mm = p.perceived_size_m.map(|s| (s - size).abs() * 1e3);
            }
            if task.status == TaskStatus::Done {
                report.order.push(n);
            }
            report.tasks.push(task);
        }
        for mut f in picked.failures {
            f.time_s += pick_t0;
            f.task = Some(n);
            report.failures.push(f);
        }
        let mut stop = false;
        for cube in picked.cubes {
            if cube.name == piece.name {
                stop |= !cube.ok;
                // Believed where the controller meant to put it.
                piece.cube.position_m = cube.target_m;
                report.cubes.push(cube);
            }
        }
        placed.push(piece);
        stop || !report.failures.is_empty()
    }
}

impl Line<'_> {
    /// The line's end: every piece judged from the truth, a failure for each sorted wrong or
    /// missed, and the verdict.
    fn finish<P: Plant>(
        &self,
        plant: &P,
        report: &mut MissionReport,
        pieces: &[&scene::Piece],
        seen: &BTreeMap<String, (Detection, bool, String)>,
    ) {
        let inspection = self.judge_pieces(plant, pieces, seen);
        for result in &inspection.results {
            let kind = match result.outcome.as_str() {
                "wrong" => FailureKind::Misplaced,
                "missed" => FailureKind::NotAttempted,
                _ => continue,
            };
            let detail = describe(result);
            report
                .failures
                .push(self.failure(plant, kind, Some(&result.name), detail));
        }
        let all_right = inspection.sorted_right == pieces.len();
        report.verdict = if report.failures.is_empty() && all_right {
            Verdict::Pass
        } else {
            Verdict::Fail
        };
        report.sim_time_s = plant.time_s() - self.t0_s;
        report.steps += self.steps;
        report.inspection = Some(inspection);
    }

    /// Every piece judged from the truth at the end: the table it rests on (its centre over
    /// the top, its bottom within [`TABLE_GAP_M`] of it or on another piece), against the one
    /// its truth sends it to.
    fn judge_pieces<P: Plant>(
        &self,
        plant: &P,
        pieces: &[&scene::Piece],
        seen: &BTreeMap<String, (Detection, bool, String)>,
    ) -> InspectionReport {
        let mut results = Vec::new();
        for piece in pieces {
            let pose = plant.cube_pose(&piece.name);
            let ended_on = pose
                .as_ref()
                .and_then(|p| self.table_under(p, piece.cube.size_m));
            let right_table = if piece.defect.is_some() {
                &self.inspect.defective_table
            } else {
                &self.inspect.good_table
            };
            let outcome = match &ended_on {
                Some(t) if t == right_table => "right",
                Some(t) if *t == self.inspect.good_table || *t == self.inspect.defective_table => {
                    "wrong"
                }
                _ => "missed",
            };
            let look = seen.get(&piece.name);
            results.push(PieceResult {
                name: piece.name.clone(),
                defect: piece.defect.clone(),
                seen_as: look.map(|(_, d, _)| if *d { "defective" } else { "good" }.to_string()),
                seen_class: look.map(|(f, _, _)| f.class.clone()),
                seen_size_m: look.map(|(f, _, _)| f.size_m),
                sent_to: look.map(|(_, _, t)| t.clone()),
                ended_on,
                final_m: pose.map(|p| p.translation.vector.into()),
                outcome: outcome.to_string(),
            });
        }
        let count = |o: &str| results.iter().filter(|r| r.outcome == o).count();
        InspectionReport {
            feeder: self.inspect.feeder.clone(),
            pieces: pieces.len(),
            fed: pieces
                .iter()
                .filter(|p| plant.cube_pose(&p.name).is_some())
                .count(),
            sorted_right: count("right"),
            sorted_wrong: count("wrong"),
            missed: count("missed"),
            results,
        }
    }

    /// The table (not a conveyor) a piece of edge `size` at `pose` rests on or above (on a
    /// stack), if any.
    fn table_under(&self, pose: &Isometry3<f64>, size: f64) -> Option<String> {
        self.scene
            .tables
            .iter()
            .filter(|(name, _)| !self.scene.conveyors.contains_key(*name))
            .find(|(_, t)| {
                let bottom = pose.translation.z - size / 2.0 - t.top_z_m;
                crate::support::over_table(t, pose) && bottom > -TABLE_GAP_M && bottom < MAX_STACK_M
            })
            .map(|(name, _)| name.clone())
    }
}

/// How far below a table's top a piece's bottom may be and still rest on it (contact
/// softness), m.
const TABLE_GAP_M: f64 = 0.005;
/// How high above a table's top a piece may rest and count as on it (on a stack), m.
const MAX_STACK_M: f64 = 0.5;
