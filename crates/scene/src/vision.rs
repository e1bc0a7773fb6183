//! The scene's cameras (`[cameras.NAME]`) and the colour words that give a cube its default
//! colour (`red1`, `green_small`).
//!
//! A camera is a description: where it is (fixed in the world, or on the wrist), what it
//! resolves and how its depth is noisy. The simulator renders it; the perception fits cubes
//! to its pixels. Nothing here knows how.

section! {
    /// `[cameras.NAME]`: an RGB-D camera. The optical frame follows the usual convention:
    /// x to the right of the image, y down, z out of the lens along the view.
    pub struct Camera {
        /// `"fixed"` (default: at `position_m`, looking at `look_at_m`) or `"wrist"` (on the
        /// arm's flange at `offset_m`, turned by `rpy_rad`: unturned, it looks along the
        /// flange's z axis).
        pub mount: String = "fixed".to_string(),
        /// A fixed camera's position in the world; default [0, 0, 1.7] m.
        pub position_m: [f64; 3] = [0.0, 0.0, 1.7],
        /// The point a fixed camera looks at; default [0, 0, 0.7] m (straight down). The
        /// image's up is world +y when it looks straight down, else world +z.
        pub look_at_m: [f64; 3] = [0.0, 0.0, 0.7],
        /// A wrist camera's position in the flange (`tool0`) frame; default [0, 0.08, 0] m.
        pub offset_m: [f64; 3] = [0.0, 0.08, 0.0],
        /// A wrist camera's rotation in the flange frame, about its origin at `offset_m`:
        /// roll, pitch and yaw about the flange's fixed x, y and z axes, in that order (URDF's
        /// `rpy`, `Rz(yaw) Ry(pitch) Rx(roll)`); default [0, 0, 0] rad: the optical axes are
        /// the flange's. Each must be finite (the reader refuses `nan` and `inf`).
        pub rpy_rad: [f64; 3] = [0.0; 3],
        /// Image width and height in pixels; default [320, 240]. Each in 1..=4096.
        pub resolution_px: [u32; 2] = [320, 240],
        /// Vertical field of view; default 60 deg. Must be in (1, 170).
        pub fov_deg: f64 = 60.0,
        /// Standard deviation of the depth noise, Gaussian, per pixel; default 0.001 m.
        /// Must be in [0, 0.1].
        pub depth_noise_m: f64 = 0.001,
        /// Nearest and farthest depth measured; default [0.1, 5] m. A pixel outside reads 0
        /// (no return). Must be 0 < near < far <= 100.
        pub depth_range_m: [f64; 2] = [0.1, 5.0],
        /// Captures per second of simulated time while a mission runs; default 0: only on
        /// demand, each time the controller looks (before each task and after each place).
        /// Must be in [0, 100].
        pub rate_hz: f64 = 0.0,
    }
    /// The defaults: a fixed camera 1 m above a 0.7 m table, looking straight down.
    impl Default;
}

/// The colour words a cube's name may start with, and their colours: a cube named `red`,
/// `red1`, `red_small` or `red-a` is red when it gives no `color_rgb` (the word, then the end
/// of the name, a digit, `_` or `-`).
pub const COLOR_WORDS: [(&str, [f64; 3]); 10] = [
    ("red", [0.85, 0.1, 0.1]),
    ("green", [0.1, 0.7, 0.1]),
    ("blue", [0.1, 0.2, 0.85]),
    ("yellow", [0.9, 0.8, 0.1]),
    ("orange", [0.95, 0.5, 0.05]),
    ("purple", [0.55, 0.15, 0.7]),
    ("cyan", [0.1, 0.75, 0.8]),
    ("white", [0.95, 0.95, 0.95]),
    ("black", [0.05, 0.05, 0.05]),
    ("grey", [0.5, 0.5, 0.5]),
];

/// The colour word `name` starts with (see [`COLOR_WORDS`]), if any.
pub fn color_word(name: &str) -> Option<&'static str> {
    COLOR_WORDS.iter().map(|(w, _)| *w).find(|w| {
        name.strip_prefix(w).is_some_and(|rest| {
            rest.chars()
                .next()
                .is_none_or(|c| c.is_ascii_digit() || c == '_' || c == '-')
        })
    })
}

/// The colour of the word `word` of [`COLOR_WORDS`].
pub fn color_of_word(word: &str) -> Option<[f64; 3]> {
    COLOR_WORDS
        .iter()
        .find(|(w, _)| *w == word)
        .map(|(_, c)| *c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_leading_colour_word_names_the_colour() {
        assert_eq!(color_word("red"), Some("red"));
        assert_eq!(color_word("red1"), Some("red"));
        assert_eq!(color_word("green_small"), Some("green"));
        assert_eq!(color_word("blue-a"), Some("blue"));
        assert_eq!(color_word("reddish"), None);
        assert_eq!(color_word("c1"), None);
        assert_eq!(color_word("bluered"), None);
    }
}
