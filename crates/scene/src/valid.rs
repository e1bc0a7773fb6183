//! [`ValidScene`]: a [`Scene`] that has passed validation, said in its type.

use std::ops::Deref;

use serde::Serialize;

use crate::{Scene, SceneError};

/// A [`Scene`] that has passed validation. The only ways to get one are the loaders
/// ([`Scene::load`], [`Scene::from_toml_str`]), [`crate::random::generate`] and
/// [`Scene::validated`] (or `TryFrom<Scene>`), so validation happens once, by construction,
/// and whatever takes a `&ValidScene` (the simulator, the runner) need not check it again.
///
/// It reads as a [`Scene`] through [`Deref`], but cannot be changed in place: to edit one,
/// take the [`Scene`] out with [`ValidScene::into_scene`] (or clone it with
/// `Scene::clone(&valid)`), change it and call [`Scene::validated`] again.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(transparent)]
pub struct ValidScene(Scene);

impl ValidScene {
    /// Wraps a scene the caller has just validated. Private to the crate: every constructor
    /// outside it goes through validation.
    pub(crate) fn checked(scene: Scene) -> Self {
        ValidScene(scene)
    }

    /// The scene, to edit; it must be validated again ([`Scene::validated`]) to be used.
    pub fn into_scene(self) -> Scene {
        self.0
    }
}

impl Deref for ValidScene {
    type Target = Scene;

    fn deref(&self) -> &Scene {
        &self.0
    }
}

impl AsRef<Scene> for ValidScene {
    fn as_ref(&self) -> &Scene {
        &self.0
    }
}

impl From<ValidScene> for Scene {
    fn from(valid: ValidScene) -> Scene {
        valid.0
    }
}

impl TryFrom<Scene> for ValidScene {
    type Error = SceneError;

    /// [`Scene::validated`].
    fn try_from(scene: Scene) -> Result<Self, SceneError> {
        scene.validated()
    }
}

impl Scene {
    /// Validates the scene as [`Scene::validate`] does and, if it passes, says so in its type.
    /// The error is [`Scene::validate`]'s.
    pub fn validated(mut self) -> Result<ValidScene, SceneError> {
        // The feeders' pieces follow an edited feeder.
        self.pieces = crate::line::pieces(&self);
        self.validate()?;
        Ok(ValidScene::checked(self))
    }
}
