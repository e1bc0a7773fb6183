//! Perception through a camera (`[perception] source = "camera"`): each look is one capture
//! of the scene's camera, segmented and fitted (`vision::detect`), and the cubes found are
//! matched to the scene's cubes by colour class.
//!
//! - The classes are `perception.classes`, or one per distinct cube colour, named by the
//!   cube's colour word (`red1` gives `red`) or else the cube's name. A cube belongs to the
//!   class nearest its `color_rgb`.
//! - A class with one cube: its one detection is that cube. A class with several: detections
//!   and cubes are paired nearest first (horizontal distance from where the controller last
//!   saw or put the cube, or, before it has, where the scene file puts it), a pair at most
//!   [`MATCH_GATE_M`] apart.
//! - A cube not seen at a look is `unseen`, with the reason: it is never picked nor stacked
//!   on. The planner keeps it where it was last seen or put, as an obstacle; one never seen
//!   is not in the planner's world at all. The camera never falls back to the truth.
//! - A cube the controller put down itself and cannot see now may still be stacked on, where
//!   it put it (a stack's lower cube is often under the retreating hand).
//! - A cube in the hand is not looked for: the controller holds it where it gripped it (the
//!   planned grasp of its perceived pose), carried by the hand's measured motion.
//!
//! It knows nothing of plans or the watch; it reads the plant only through `Plant::capture`.

use std::collections::BTreeMap;

use control::Plant;
use nalgebra::Isometry3;
use scene::Scene;
use vision::{ColorClass, Detections};

/// The farthest a detection may be from where a cube was believed to be and still be it, m.
pub const MATCH_GATE_M: f64 = 0.15;

/// One look: every cube of the scene, seen (with its pose and size) or not (with why).
#[derive(Debug, Clone, Default)]
pub(crate) struct Look {
    /// Simulated time of the capture, s.
    pub time_s: f64,
    /// The cubes found: pose and edge length.
    pub seen: BTreeMap<String, (Isometry3<f64>, f64)>,
    /// The cubes not found, and why.
    pub unseen: BTreeMap<String, String>,
}

/// The controller's camera and what it believes.
#[derive(Debug, Clone)]
pub(crate) struct Sight {
    /// The camera's name.
    pub camera: String,
    classes: Vec<ColorClass>,
    /// Each cube's class.
    class_of: BTreeMap<String, usize>,
    background: [[f64; 3]; 4],
    /// Where each cube was last seen or put.
    belief: BTreeMap<String, Isometry3<f64>>,
    /// Where the scene file puts each cube: only to tell apart cubes of one class.
    prior: BTreeMap<String, Isometry3<f64>>,
    /// The cube in the hand and its planned pose in the TCP frame.
    held: Option<(String, Isometry3<f64>)>,
    /// The cubes the controller has put down itself (it knows where it put them).
    pub placed: std::collections::BTreeSet<String>,
    /// The last look.
    pub last: Look,
}

/// The colour classes of `scene` ([`Scene::color_classes`]) as the perception takes them.
pub fn classes_of(scene: &Scene) -> Vec<ColorClass> {
    scene
        .color_classes()
        .into_iter()
        .map(|(name, rgb)| ColorClass { name, rgb })
        .collect()
}

/// The camera perception looks through: `perception.camera`, or the scene's one camera.
pub(crate) fn perception_camera(scene: &Scene) -> Option<String> {
    if scene.perception.camera.is_empty() {
        scene.cameras.keys().next().cloned()
    } else {
        Some(scene.perception.camera.clone())
    }
}

/// The class of `classes` nearest `rgb`.
fn nearest_class(classes: &[ColorClass], rgb: [f64; 3]) -> usize {
    let d = |c: &ColorClass| -> f64 { (0..3).map(|i| (c.rgb[i] - rgb[i]).powi(2)).sum() };
    (0..classes.len())
        .min_by(|a, b| d(&classes[*a]).total_cmp(&d(&classes[*b])))
        .unwrap_or(0)
}

impl Sight {
    /// The camera perception of `scene`, or `None` when it reads the truth.
    pub fn new(scene: &Scene) -> Option<Self> {
        if !scene.perception.uses_camera() {
            return None;
        }
        let camera = perception_camera(scene)?;
        let classes = classes_of(scene);
        let class_of = scene
            .cubes
            .iter()
            .map(|(name, c)| (name.clone(), nearest_class(&classes, c.color_rgb)))
            .collect();
        let prior = scene
            .cubes
            .iter()
            .map(|(name, c)| {
                let [x, y, z] = c.position_m;
                let pose = Isometry3::new(
                    nalgebra::Vector3::new(x, y, z),
                    nalgebra::Vector3::z() * c.yaw_rad,
                );
                (name.clone(), pose)
            })
            .collect();
        Some(Self {
            camera,
            classes,
            class_of,
            background: vision::Palette::new(BTreeMap::new()).background(),
            belief: BTreeMap::new(),
            prior,
            held: None,
            placed: Default::default(),
            last: Look::default(),
        })
    }

    /// The cubes `names` are where the scene puts them, put there by the controller.
    pub fn put(&mut self, names: &[String]) {
        for name in names {
            if let Some(pose) = self.prior.get(name) {
                self.belief.insert(name.clone(), *pose);
                self.placed.insert(name.clone());
            }
        }
    }

    /// Captures and finds the cubes; the held cube is left out. Returns the look, also kept
    /// as [`Sight::last`]. A plant that cannot capture sees nothing.
    pub fn look<P: Plant + ?Sized>(&mut self, plant: &mut P) -> &Look {
        let mut look = Look {
            time_s: plant.time_s(),
            ..Look::default()
        };
        let held = self.held.as_ref().map(|(n, _)| n.clone());
        let cubes: Vec<String> = self
            .class_of
            .keys()
            .filter(|n| Some(*n) != held.as_ref())
            .cloned()
            .collect();
        match plant.capture(&self.camera) {
            None => {
                for name in cubes {
                    look.unseen
                        .insert(name, format!("camera {} gave no image", self.camera));
                }
            }
            Some(capture) => {
                let found = vision::detect(&capture, &self.classes, &self.background);
                self.assign(&found, &cubes, &mut look);
            }
        }
        for (name, (pose, _)) in &look.seen {
            self.belief.insert(name.clone(), *pose);
        }
        self.last = look;
        &self.last
    }

    /// Pairs the detections with the cubes, nearest (in 3D) first within each class.
    fn assign(&self, found: &Detections, cubes: &[String], look: &mut Look) {
        let mut pairs: Vec<(f64, usize, &String)> = Vec::new();
        for (d, detection) in found.found.iter().enumerate() {
            for name in cubes {
                let class = &self.classes[self.class_of[name]].name;
                if *class != detection.class {
                    continue;
                }
                let class_size = self
                    .class_of
                    .values()
                    .filter(|c| **c == self.class_of[name])
                    .count();
                let believed = self.belief.get(name).unwrap_or(&self.prior[name]);
                let at = detection.world_from_cube.translation.vector;
                // In 3D: the cubes of a stack of one colour stand at one x, y.
                let dist = (at - believed.translation.vector).norm();
                if class_size == 1 || dist <= MATCH_GATE_M {
                    pairs.push((dist, d, name));
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(b.2)));
        let mut used = vec![false; found.found.len()];
        for (_, d, name) in pairs {
            if used[d] || look.seen.contains_key(name) {
                continue;
            }
            used[d] = true;
            let detection = &found.found[d];
            look.seen
                .insert(name.clone(), (detection.world_from_cube, detection.size_m));
        }
        for name in cubes {
            if look.seen.contains_key(name) {
                continue;
            }
            let class = &self.classes[self.class_of[name]].name;
            let rejected: Vec<String> = found
                .rejected
                .iter()
                .filter(|r| r.class == *class)
                .map(|r| format!("a {class} region of {} px: {}", r.pixels, r.why))
                .collect();
            let why = if rejected.is_empty() {
                format!(
                    "camera {} found no {class} cube that could be it",
                    self.camera
                )
            } else {
                format!(
                    "camera {} did not make it out ({})",
                    self.camera,
                    rejected.join("; ")
                )
            };
            look.unseen.insert(name.clone(), why);
        }
    }

    /// The controller's view of the cubes after the last look: where each was last seen or
    /// put (a cube never seen is absent).
    pub fn poses(&self) -> BTreeMap<String, Isometry3<f64>> {
        let mut poses = self.belief.clone();
        for (name, (pose, _)) in &self.last.seen {
            poses.insert(name.clone(), *pose);
        }
        poses
    }

    /// The cube `name` is gripped, held at `tcp_from_cube` (as planned).
    pub fn hold(&mut self, name: &str, tcp_from_cube: Isometry3<f64>) {
        self.held = Some((name.to_string(), tcp_from_cube));
    }

    /// The held cube `name` was let go at `world_from_cube` (as the controller believes).
    pub fn release(&mut self, name: &str, world_from_cube: Isometry3<f64>) {
        self.held = None;
        self.placed.insert(name.to_string());
        self.belief.insert(name.to_string(), world_from_cube);
        self.last.seen.remove(name);
    }

    /// Where the held cube is believed to be with the TCP at `world_from_tcp`, if `name` is
    /// the one held.
    pub fn held_pose(&self, name: &str, world_from_tcp: &Isometry3<f64>) -> Option<Isometry3<f64>> {
        self.held
            .as_ref()
            .filter(|(n, _)| n == name)
            .map(|(_, tcp_from_cube)| world_from_tcp * tcp_from_cube)
    }
}
