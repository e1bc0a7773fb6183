//! Command lines that are wrong: `--set` keys and values, and malformed arguments.

use super::case::{Case, set_case, usage_case};

/// Bad `--set` overrides and malformed command lines.
pub fn command_line() -> Vec<Case> {
    vec![
        // --- Command line -----------------------------------------------------------------
        set_case(
            "set-unknown-key",
            &["--set", "gripper.forse_n=5"],
            &[
                "{scene}:",
                "gripper.forse_n",
                "unknown key",
                "--set gripper.forse_n=5",
            ],
        ),
        set_case(
            "set-without-value",
            &["--set", "gripper.force_n"],
            &["{scene}:", "gripper.force_n", "expected KEY=VALUE"],
        ),
        set_case(
            "set-value-not-toml",
            &["--set", "gripper.force_n=strong"],
            &["{scene}:", "gripper.force_n", "not a TOML value"],
        ),
        set_case(
            "set-index-out-of-range",
            &["--set", "missions[5].name=\"x\""],
            &["{scene}:", "missions[5].name", "no [5] to set"],
        ),
        set_case(
            "set-below-a-number",
            &["--set", "gripper.force_n.x=1"],
            &["{scene}:", "gripper.force_n.x", "not a table"],
        ),
        set_case(
            "set-not-a-key-path",
            &["--set", "gripper..force_n=1"],
            &["{scene}:", "not a key path"],
        ),
        usage_case(
            "scene-file-missing",
            &["--scene", "no/such/scene.toml"],
            &["no/such/scene.toml", "cannot read the scene file"],
        ),
        usage_case(
            "scene-is-a-folder",
            &["--scene", "scenes"],
            &["scenes", "cannot read the scene file"],
        ),
        usage_case(
            "seed-not-a-number",
            &["--seed", "abc"],
            &["error:", "'abc'", "--seed"],
        ),
        usage_case("unknown-flag", &["--sede", "3"], &["error:", "'--sede'"]),
    ]
}
