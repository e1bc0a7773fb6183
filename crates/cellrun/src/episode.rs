//! A mission of a scene on a freshly built cell, stepped by a controller outside the runner
//! ([`runner::Episode`]): the same perturbed start and controller model as [`crate::run_scene`].

use runner::{Episode, MissionError, RunOptions};
use scene::ValidScene;
use sim::Cell;

use crate::{RunError, controller_model};

/// Starts mission `mission` (its index in the scene's list) of `scene`, perturbed by `seed`
/// per its `[perturb]` as [`crate::run_scene`] perturbs it, on a freshly built cell. An index
/// past the scene's missions is [`RunError::Mission`] naming the missions there are.
pub fn start_episode(
    scene: &ValidScene,
    seed: u64,
    mission: usize,
) -> Result<Episode<Cell>, RunError> {
    let name = |i: usize| {
        scene
            .missions
            .get(i)
            .map_or_else(String::new, |m| m.name.clone())
    };
    let perturbed = runner::perturbed(scene, seed).map_err(|source| RunError::Mission {
        mission: name(mission),
        source,
    })?;
    let Some(chosen) = perturbed.missions.get(mission) else {
        let known: Vec<&str> = scene.missions.iter().map(|m| m.name.as_str()).collect();
        return Err(RunError::Mission {
            mission: format!("#{mission}"),
            source: MissionError::InvalidScene {
                why: format!(
                    "no such mission: the scene has {} ({})",
                    known.len(),
                    known.join(", ")
                ),
                problems: Vec::new(),
            },
        });
    };
    // The episode perceives the truth (with the scene's noise) and steps a mission's tasks as
    // written: a camera's perception or sorting rules would be silently replaced, so refuse.
    let unsupported = if perturbed.perception.source != "truth" {
        Some(format!(
            "perception.source = \"{}\": the step-wise episode perceives only the truth (run it with `run` or `mission`)",
            perturbed.perception.source
        ))
    } else if !chosen.rules.is_empty() {
        Some(format!(
            "missions.{}.rules: the step-wise episode needs a mission of tasks (run rules with `run` or `mission`)",
            chosen.name
        ))
    } else {
        None
    };
    if let Some(why) = unsupported {
        return Err(RunError::Mission {
            mission: chosen.name.clone(),
            source: MissionError::InvalidScene {
                why,
                problems: Vec::new(),
            },
        });
    }
    let cell = Cell::new(&perturbed)?;
    let model = controller_model(&perturbed, &cell)?;
    Episode::new(
        cell,
        &perturbed,
        chosen,
        model,
        &RunOptions {
            seed,
            ..RunOptions::default()
        },
    )
    .map_err(|source| RunError::Mission {
        mission: chosen.name.clone(),
        source,
    })
}
