//! Friction materials: what each collider is made of, and the contact-modification hook that
//! gives every pair the scene's coefficient.

use rapier3d::prelude::*;

/// Friction between robot links (other than the pads) and anything else; also the tables' and
/// the floor's own coefficient.
pub const ROBOT_FRICTION: f64 = 0.5;

/// What a collider is made of; [`Materials::tag`] of it is the collider's user data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Material {
    /// A robot link other than a pad.
    Robot,
    /// A pad link's collider.
    Pad,
    /// A table or the floor.
    Table,
    /// The cube of this scene index.
    Cube(usize),
}

/// Exact pairwise friction, applied by a contact-modification hook.
///
/// rapier combines two colliders' coefficients with one rule per pair; no single rule yields
/// the scene's numbers for every pair (pad-cube = `gripper.pad_friction`, cube-table =
/// `cube.friction`, cube-cube = the smaller of the two cubes' `friction`). So every cube
/// collider carries `MODIFY_SOLVER_CONTACTS` and the hook writes the coefficient of the pair.
pub(super) struct Materials {
    /// `gripper.pad_friction`.
    pub pad_friction: f64,
    /// Each cube's `friction`, in scene order.
    pub cube_friction: Vec<f64>,
}

impl Materials {
    const ROBOT: u128 = 0;
    const PAD: u128 = 1;
    const TABLE: u128 = 2;
    const CUBE0: u128 = 3;

    /// The collider user data that marks `m`.
    pub fn tag(m: Material) -> u128 {
        match m {
            Material::Robot => Self::ROBOT,
            Material::Pad => Self::PAD,
            Material::Table => Self::TABLE,
            Material::Cube(i) => Self::CUBE0 + i as u128,
        }
    }

    fn material(tag: u128) -> Material {
        match tag {
            Self::PAD => Material::Pad,
            Self::TABLE => Material::Table,
            t if t >= Self::CUBE0 => Material::Cube((t - Self::CUBE0) as usize),
            _ => Material::Robot,
        }
    }

    fn friction(&self, a: Material, b: Material) -> f64 {
        use Material::*;
        match (a, b) {
            (Cube(i), Cube(j)) => self.cube_friction[i].min(self.cube_friction[j]),
            (Cube(_), Pad) | (Pad, Cube(_)) => self.pad_friction,
            (Cube(i), _) | (_, Cube(i)) => self.cube_friction[i],
            _ => ROBOT_FRICTION,
        }
    }
}

impl PhysicsHooks for Materials {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let a = Self::material(context.colliders[context.collider1].user_data);
        let b = Self::material(context.colliders[context.collider2].user_data);
        let mu = self.friction(a, b) as f32;
        if let Some(rigid) = context.rigid_mut() {
            *rigid.friction = mu;
        }
    }
}
