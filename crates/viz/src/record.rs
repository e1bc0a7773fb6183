//! Recording a run at a fixed rate of simulated time, for replays, plots and other tools.
//!
//! [`Recorder`] is an [`Observer`]: give it to [`cellrun::run_scene_observed`], then
//! [`Recorder::finish`] it with the run's report into a [`Recording`]. It samples every
//! `1 / rate_hz` s of simulated time (read from the cell, so the same run gives the same
//! recording), and remembers every task phase change and every camera capture (its colour
//! image, kept whole). Between samples a step costs one comparison.
//!
//! # The JSON Lines format (`mission --record FILE.jsonl`)
//!
//! One JSON object per line: a `header`, the `frame`s in time order, then the `mission`,
//! `phase`, `plan`, `failure` and `capture` events in time order. Every field, with units
//! and an example, is in `docs/recording.md`; the types below are its schema.

use std::io::Write;

use nalgebra::Isometry3;
use scene::{Place, Scene};
use serde::Serialize;
use sim::Cell;
use sim::snapshot::Layout;

use cellrun::{Observer, RunReport};

use crate::data_uri::data_uri;

/// The sampling rate `mission --record/--replay/--plots` use, Hz of simulated time.
pub const DEFAULT_RATE_HZ: f64 = 30.0;
/// The format name in the header.
pub const FORMAT: &str = "ur5cell-recording";
/// The format version in the header. Version 2: the header's `fingers`, `grip_force_n` and
/// `pad_friction`, frames' `pad_friction_n`, `plan` events, and `version` renamed
/// `format_version` as in the report. The `capture` events came later without a new version:
/// a line type added, nothing changed, so a recording without a camera is what it was, byte
/// for byte, and a reader that picks its lines by `type` reads both (`docs/recording.md`).
pub const FORMAT_VERSION: u32 = 2;

/// A pose as `[x, y, z, qx, qy, qz, qw]`.
pub type PoseArray = [f64; 7];

/// The static part of a recording: what the cell is made of and what the missions are.
#[derive(Debug, Clone, Serialize)]
pub struct Header {
    /// Always [`FORMAT`].
    pub format: &'static str,
    /// Always [`FORMAT_VERSION`].
    pub format_version: u32,
    /// Samples per second of simulated time.
    pub rate_hz: f64,
    /// The physics step, s.
    pub dt_s: f64,
    /// The run's seed.
    pub seed: u64,
    /// The scene file, if the scene came from one.
    pub scene_file: Option<String>,
    /// The arm joints' names, in the order of `q_rad`.
    pub arm_joints: Vec<String>,
    /// Every body of the cell.
    pub bodies: Vec<BodyRecord>,
    /// Every collision shape.
    pub shapes: Vec<ShapeRecord>,
    /// The cubes.
    pub cubes: Vec<CubeRecord>,
    /// The scene's missions, in order.
    pub missions: Vec<MissionRecord>,
    /// The finger links, in the order of a frame's `pad_forces_n` and `pad_friction_n`.
    pub fingers: Vec<String>,
    /// The commanded grip force (`gripper.force_n`), N.
    pub grip_force_n: f64,
    /// The pad-cube friction coefficient (`gripper.pad_friction`).
    pub pad_friction: f64,
}

/// A body of the cell.
#[derive(Debug, Clone, Serialize)]
pub struct BodyRecord {
    /// Display name (`floor`, `table front`, `cube red`, `link wrist_1_link`).
    pub name: String,
    /// Never moves: its pose is `pose` throughout.
    pub fixed: bool,
    /// `world_from_body` at the start.
    pub pose: PoseArray,
}

/// A collision shape.
#[derive(Debug, Clone, Serialize)]
pub struct ShapeRecord {
    /// Index into [`Header::bodies`].
    pub body: usize,
    /// Its body's display name.
    pub name: String,
    /// RGB, each in [0, 1].
    pub color_rgb: [f64; 3],
    /// `body_from_shape`.
    pub pose: PoseArray,
    /// The geometry.
    #[serde(flatten)]
    pub geometry: Geometry,
}

/// A collision shape's geometry, tagged by `kind` (`cuboid`, `cylinder`, `ball`, `capsule`;
/// the layout of a cell never holds a `convex_hull`: meshes are drawn as their boxes).
pub use geometry::Shape as Geometry;

/// A cube.
#[derive(Debug, Clone, Serialize)]
pub struct CubeRecord {
    /// Its scene name.
    pub name: String,
    /// Index into [`Header::bodies`].
    pub body: usize,
    /// Edge, m.
    pub size_m: f64,
    /// RGB, each in [0, 1].
    pub color_rgb: [f64; 3],
}

/// A mission of the scene.
#[derive(Debug, Clone, Serialize)]
pub struct MissionRecord {
    /// Its name.
    pub name: String,
    /// Its tasks, in order (task 1 first).
    pub tasks: Vec<TaskRecord>,
}

/// A task of a mission.
#[derive(Debug, Clone, Serialize)]
pub struct TaskRecord {
    /// The cube it moves.
    pub cube: String,
    /// Where to: `table left`, `table front at (0.050, 0.000)`, `on red`.
    pub place: String,
}

/// One sample of the run.
#[derive(Debug, Clone, Serialize)]
pub struct Frame {
    /// Time since the run started, s.
    pub t_s: f64,
    /// Index of the mission in [`Header::missions`].
    pub mission: usize,
    /// Time since the mission started, s.
    pub mission_t_s: f64,
    /// The task (1-based; 0 before the first).
    pub task: usize,
    /// The runner's phase (empty before the first).
    pub phase: String,
    /// Measured arm joint positions, rad.
    pub q_rad: [f64; 6],
    /// The joint motors' position targets (what the controller commands), rad.
    pub q_target_rad: [f64; 6],
    /// `world_from_tcp`.
    pub tcp: PoseArray,
    /// The width between the pads, m.
    pub gripper_width_m: f64,
    /// Normal contact force of each pad (finger, [`Header::fingers`] order) on the cubes, N.
    pub pad_forces_n: Vec<f64>,
    /// Magnitude of each pad's friction force on the cubes, N.
    pub pad_friction_n: Vec<f64>,
    /// `world_from_body` of every body in [`Header::bodies`] order, `None` for fixed ones.
    pub poses: Vec<Option<PoseArray>>,
    /// The bodies (indices into [`Header::bodies`]) not in the cell at this time: a feeder's
    /// pieces not sent yet. Left out when none are.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub absent: Vec<usize>,
}

/// Something that happened at an instant.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Event {
    /// A mission: when it started and ended, and its verdict.
    Mission {
        /// Start, s since the run started.
        t_s: f64,
        /// Index in [`Header::missions`].
        mission: usize,
        /// Its name.
        name: String,
        /// End, s since the run started.
        end_t_s: f64,
        /// `pass` or `fail` (`unknown` when the run stopped with an error).
        verdict: String,
    },
    /// The runner entered a phase of a task.
    Phase {
        /// s since the run started.
        t_s: f64,
        /// Index in [`Header::missions`].
        mission: usize,
        /// s since the mission started.
        mission_t_s: f64,
        /// The task, 1-based.
        task: usize,
        /// The task's cube.
        cube: String,
        /// The phase.
        phase: String,
    },
    /// A task's plan, computed before it moved (at the task's first phase).
    Plan {
        /// s since the run started.
        t_s: f64,
        /// Index in [`Header::missions`].
        mission: usize,
        /// The plan: every segment's phase, motion and joint waypoints.
        plan: runner::TaskPlan,
    },
    /// A failure the runner reported.
    Failure {
        /// s since the run started.
        t_s: f64,
        /// Index in [`Header::missions`].
        mission: usize,
        /// s since the mission started.
        mission_t_s: f64,
        /// The kind (`slip`, `drop`, `topple`, ...).
        kind: String,
        /// The cube concerned, if any.
        cube: Option<String>,
        /// The runner's sentence.
        detail: String,
    },
    /// A task's perception: the cube as the camera saw it at the look the task was planned
    /// from, against the truth (`[perception] source = "camera"` only).
    Perception {
        /// s since the run started (the look).
        t_s: f64,
        /// Index in [`Header::missions`].
        mission: usize,
        /// s since the mission started.
        mission_t_s: f64,
        /// The task, 1-based.
        task: usize,
        /// The task's cube.
        cube: String,
        /// Whether the camera found it.
        seen: bool,
        /// Distance between the perceived and the true centre, mm (`None`: not seen).
        position_error_mm: Option<f64>,
        /// The yaw error modulo a quarter turn, deg.
        yaw_error_deg: Option<f64>,
        /// The edge's error, mm.
        size_error_mm: Option<f64>,
    },
    /// A camera captured (the controller looked, or the camera's `rate_hz` came round).
    Capture {
        /// s since the run started.
        t_s: f64,
        /// Index in [`Header::missions`].
        mission: usize,
        /// s since the mission started.
        mission_t_s: f64,
        /// The camera's name in the scene (`[cameras.NAME]`).
        camera: String,
        /// Image width, pixels.
        width_px: u32,
        /// Image height, pixels.
        height_px: u32,
        /// The colour image as 8-bit RGB PNG, in a data URI (`data:image/png;base64,...`).
        rgb_png: String,
    },
}

impl Event {
    /// When it happened, s since the run started.
    pub fn t_s(&self) -> f64 {
        match self {
            Self::Mission { t_s, .. }
            | Self::Phase { t_s, .. }
            | Self::Plan { t_s, .. }
            | Self::Failure { t_s, .. }
            | Self::Perception { t_s, .. }
            | Self::Capture { t_s, .. } => *t_s,
        }
    }
}

/// A whole recording: what [`Recorder::finish`] returns.
#[derive(Debug, Clone, Serialize)]
pub struct Recording {
    /// The static part (`None` if no mission started).
    pub header: Option<Header>,
    /// The samples, in time order.
    pub frames: Vec<Frame>,
    /// Missions, phases, plans, failures and captures, in time order.
    pub events: Vec<Event>,
}

#[derive(Serialize)]
struct Tagged<'a, T: Serialize> {
    #[serde(rename = "type")]
    kind: &'a str,
    #[serde(flatten)]
    value: &'a T,
}

impl Recording {
    /// Writes the JSON Lines format (see the module docs).
    pub fn write_jsonl(&self, out: &mut dyn Write) -> std::io::Result<()> {
        let line = |out: &mut dyn Write, json: serde_json::Result<String>| -> std::io::Result<()> {
            let json = json.map_err(std::io::Error::other)?;
            out.write_all(json.as_bytes())?;
            out.write_all(b"\n")
        };
        if let Some(header) = &self.header {
            line(
                out,
                serde_json::to_string(&Tagged {
                    kind: "header",
                    value: header,
                }),
            )?;
        }
        for frame in &self.frames {
            line(
                out,
                serde_json::to_string(&Tagged {
                    kind: "frame",
                    value: frame,
                }),
            )?;
        }
        for event in &self.events {
            line(out, serde_json::to_string(event))?;
        }
        Ok(())
    }

    /// The span of the frames, s.
    pub fn duration_s(&self) -> f64 {
        self.frames.last().map(|f| f.t_s).unwrap_or(0.0)
    }
}

/// Records a run: an [`Observer`] sampling at a fixed rate of simulated time.
pub struct Recorder {
    rate_hz: f64,
    scene: Scene,
    seed: u64,
    layout: Option<Layout>,
    header: Option<Header>,
    frames: Vec<Frame>,
    events: Vec<Event>,
    /// Index of the current mission (`None` before the first starts).
    mission: Option<usize>,
    /// Every mission started so far: name, start and end (s since the run started).
    spans: Vec<(String, f64, f64)>,
    /// Run time at which the current mission started, s.
    offset_s: f64,
    /// The current mission's time at its last step, s.
    last_t_s: f64,
    /// The next sample's index within the mission (sample n is at n / rate_hz).
    next_sample: u64,
    task: usize,
    phase: String,
}

impl Recorder {
    /// A recorder for a run of `scene` with `seed`, sampling at `rate_hz` of simulated time
    /// (a rate that is not positive and finite gives [`DEFAULT_RATE_HZ`]).
    pub fn new(scene: &Scene, seed: u64, rate_hz: f64) -> Self {
        Self {
            rate_hz: if rate_hz.is_finite() && rate_hz > 0.0 {
                rate_hz
            } else {
                DEFAULT_RATE_HZ
            },
            scene: scene.clone(),
            seed,
            layout: None,
            header: None,
            frames: Vec::new(),
            events: Vec::new(),
            mission: None,
            spans: Vec::new(),
            offset_s: 0.0,
            last_t_s: 0.0,
            next_sample: 0,
            task: 0,
            phase: String::new(),
        }
    }

    /// Ends the recording: adds each mission's span and verdict and the failures of `report`
    /// (`None` when the run stopped with an error), and sorts the events by time.
    pub fn finish(mut self, report: Option<&RunReport>) -> Recording {
        for (i, (name, start, end)) in self.spans.iter().enumerate() {
            let verdict = report
                .and_then(|r| r.missions.get(i))
                .map(|m| format!("{:?}", m.verdict).to_lowercase())
                .unwrap_or_else(|| "unknown".into());
            self.events.push(Event::Mission {
                t_s: round_6(*start),
                mission: i,
                name: name.clone(),
                end_t_s: round_6(*end),
                verdict,
            });
        }
        if let Some(report) = report {
            for (i, mission) in report.missions.iter().enumerate() {
                let start = self.spans.get(i).map_or(0.0, |s| s.1);
                for task in &mission.tasks {
                    if let Some(p) = &task.perception {
                        self.events.push(Event::Perception {
                            t_s: round_6(start + p.time_s),
                            mission: i,
                            mission_t_s: round_6(p.time_s),
                            task: task.task,
                            cube: task.cube.clone(),
                            seen: p.seen,
                            position_error_mm: p.position_error_mm,
                            yaw_error_deg: p.yaw_error_deg,
                            size_error_mm: p.size_error_mm,
                        });
                    }
                    let Some(plan) = &task.plan else { continue };
                    // At the task's approach: where its plan starts to be executed.
                    let at = self.events.iter().find_map(|e| match e {
                        Event::Phase {
                            t_s,
                            mission: m,
                            task: k,
                            phase,
                            ..
                        } if *m == i && *k == task.task && phase == "approach" => Some(*t_s),
                        _ => None,
                    });
                    if let Some(t_s) = at {
                        self.events.push(Event::Plan {
                            t_s,
                            mission: i,
                            plan: plan.clone(),
                        });
                    }
                }
                for failure in &mission.failures {
                    self.events.push(Event::Failure {
                        t_s: round_6(start + failure.time_s),
                        mission: i,
                        mission_t_s: round_6(failure.time_s),
                        kind: failure.kind.to_string(),
                        cube: failure.cube.clone(),
                        detail: failure.detail.clone(),
                    });
                }
            }
        }
        self.events.sort_by(|a, b| a.t_s().total_cmp(&b.t_s()));
        Recording {
            header: self.header,
            frames: self.frames,
            events: self.events,
        }
    }

    fn sample(&mut self, cell: &Cell) {
        let (Some(layout), Some(mission)) = (&self.layout, self.mission) else {
            return;
        };
        let t = cell.time_s();
        let pads = cell.pad_contacts();
        self.frames.push(Frame {
            t_s: round_6(self.offset_s + t),
            mission,
            mission_t_s: round_6(t),
            task: self.task,
            phase: self.phase.clone(),
            q_rad: cell.arm_q().map(round_6),
            q_target_rad: cell.arm_targets().map(round_6),
            tcp: pose_array(&cell.world_from_tcp()),
            gripper_width_m: round_6(cell.gripper_width_m()),
            pad_forces_n: pads.iter().map(|p| round_3(p.normal_n)).collect(),
            pad_friction_n: pads.iter().map(|p| round_3(p.friction_n)).collect(),
            poses: layout
                .moving_poses(cell)
                .iter()
                .map(|p| p.as_ref().map(pose_array))
                .collect(),
            absent: layout.absent_bodies(cell),
        });
    }
}

impl Observer for Recorder {
    fn mission_start(&mut self, mission: &str, cell: &Cell) {
        if self.mission.is_some() {
            self.offset_s += self.last_t_s;
        }
        self.mission = Some(self.mission.map_or(0, |m| m + 1));
        self.last_t_s = cell.time_s();
        self.spans.push((
            mission.to_string(),
            self.offset_s,
            self.offset_s + self.last_t_s,
        ));
        self.next_sample = 0;
        self.task = 0;
        self.phase.clear();
        if self.layout.is_none() {
            let layout = cell.layout(&self.scene);
            self.header = Some(header(&self.scene, self.seed, self.rate_hz, cell, &layout));
            self.layout = Some(layout);
        }
        self.stepped(cell);
    }

    fn stepped(&mut self, cell: &Cell) {
        let t = cell.time_s();
        self.last_t_s = t;
        if let Some(span) = self.spans.last_mut() {
            span.2 = self.offset_s + t;
        }
        // Sample n is due at n / rate; half a step early counts, so that rounding neither
        // drifts nor samples twice. A step longer than the period skips samples.
        let t_late = t + 0.5 * cell.dt_s();
        if t_late < self.next_sample as f64 / self.rate_hz {
            return;
        }
        self.sample(cell);
        self.next_sample = (t_late * self.rate_hz).floor() as u64 + 1;
    }

    fn phase(&mut self, task: usize, phase: &str) {
        self.task = task;
        self.phase = phase.to_string();
        let Some(mission) = self.mission else {
            return;
        };
        let cube = self
            .scene
            .missions
            .get(mission)
            .and_then(|m| m.tasks.get(task.checked_sub(1)?))
            .map(|t| t.cube.clone())
            .unwrap_or_default();
        self.events.push(Event::Phase {
            t_s: round_6(self.offset_s + self.last_t_s),
            mission,
            mission_t_s: round_6(self.last_t_s),
            task,
            cube,
            phase: phase.to_string(),
        });
    }

    fn captured(&mut self, capture: &vision::Capture, _wall_s: f64) {
        // The wall time is left out: the same run gives the same recording.
        let Some(mission) = self.mission else {
            return;
        };
        // Only a frame with no pixels fails to encode, and validation refuses those.
        let Ok(png) = capture.frame.rgb_png() else {
            return;
        };
        self.events.push(Event::Capture {
            t_s: round_6(self.offset_s + capture.time_s),
            mission,
            mission_t_s: round_6(capture.time_s),
            camera: capture.camera.clone(),
            width_px: capture.frame.width_px,
            height_px: capture.frame.height_px,
            rgb_png: data_uri("image/png", &png),
        });
    }
}

fn header(scene: &Scene, seed: u64, rate_hz: f64, cell: &Cell, layout: &Layout) -> Header {
    let bodies = layout
        .bodies
        .iter()
        .map(|b| BodyRecord {
            name: b.name.clone(),
            fixed: b.fixed,
            pose: pose_array(&b.world_from_body),
        })
        .collect();
    let shapes = layout
        .shapes
        .iter()
        .map(|s| ShapeRecord {
            body: s.body,
            name: s.name.clone(),
            color_rgb: s.color_rgb,
            pose: pose_array(&s.body_from_shape),
            geometry: s.shape.rounded(),
        })
        .collect();
    let cubes = scene
        .cubes
        .iter()
        .filter_map(|(name, cube)| {
            Some(CubeRecord {
                name: name.clone(),
                body: layout.body_index(&format!("cube {name}"))?,
                size_m: cube.size_m,
                color_rgb: cube.color_rgb,
            })
        })
        .collect();
    let missions = scene
        .missions
        .iter()
        .map(|m| MissionRecord {
            name: m.name.clone(),
            tasks: m
                .tasks
                .iter()
                .map(|t| TaskRecord {
                    cube: t.cube.clone(),
                    place: match &t.place {
                        Place::Table { table, at_m } if *at_m == [0.0, 0.0] => {
                            format!("table {table}")
                        }
                        Place::Table { table, at_m } => {
                            format!("table {table} at ({:.3}, {:.3})", at_m[0], at_m[1])
                        }
                        Place::OnCube { on } => format!("on {on}"),
                    },
                })
                .collect(),
        })
        .collect();
    Header {
        format: FORMAT,
        format_version: FORMAT_VERSION,
        rate_hz,
        dt_s: cell.dt_s(),
        seed,
        scene_file: scene.source.as_ref().map(|p| p.display().to_string()),
        arm_joints: cell.arm_joint_names().to_vec(),
        bodies,
        shapes,
        cubes,
        missions,
        fingers: cell.pad_contacts().into_iter().map(|p| p.finger).collect(),
        grip_force_n: scene.gripper.force_n,
        pad_friction: scene.gripper.pad_friction,
    }
}

fn round_6(x: f64) -> f64 {
    // `+ 0.0` turns -0.0 into 0.0.
    (x * 1e6).round() / 1e6 + 0.0
}

fn round_3(x: f64) -> f64 {
    (x * 1e3).round() / 1e3 + 0.0
}

fn pose_array(iso: &Isometry3<f64>) -> PoseArray {
    let t = iso.translation.vector;
    let q = iso.rotation.quaternion();
    [t.x, t.y, t.z, q.i, q.j, q.k, q.w].map(round_6)
}
