//! Cameras and the camera perception that are wrong (issue 25): each is one line naming the
//! file and key, exit 2; and a camera that sees no cube, which runs and fails `not_seen`.

use super::case::{Case, failing_case, set_case};

/// Camera and perception keys out of their rules.
pub fn cameras() -> Vec<Case> {
    vec![
        set_case(
            "camera-resolution-zero",
            &["--set", "cameras.top.resolution_px=[0, 240]"],
            &[
                "{scene}:",
                "cameras.top.resolution_px[0]",
                "between 1 and 4096, got 0",
            ],
        ),
        set_case(
            "camera-resolution-huge",
            &["--set", "cameras.top.resolution_px=[320, 5000]"],
            &[
                "{scene}:",
                "cameras.top.resolution_px[1]",
                "between 1 and 4096, got 5000",
            ],
        ),
        set_case(
            "camera-resolution-negative",
            &["--set", "cameras.top.resolution_px=[-320, 240]"],
            &[
                "{scene}:",
                "cameras.top.resolution_px[0]",
                "must not be negative",
            ],
        ),
        set_case(
            "camera-fov-too-wide",
            &["--set", "cameras.top.fov_deg=170"],
            &[
                "{scene}:",
                "cameras.top.fov_deg",
                "between 1.0 and 170.0 (exclusive)",
            ],
        ),
        set_case(
            "camera-fov-nan",
            &["--set", "cameras.top.fov_deg=nan"],
            &[
                "{scene}:",
                "cameras.top.fov_deg",
                "must be a finite number, got nan",
            ],
        ),
        set_case(
            "camera-inside-a-table",
            &["--set", "cameras.top.position_m=[0.0, 0.5, 0.5]"],
            &["{scene}:", "cameras.top.position_m", "inside table front"],
        ),
        set_case(
            "camera-unknown-key",
            &["--set", "cameras.top.fov=60"],
            &["{scene}:", "cameras.top.fov", "unknown key", "fov_deg"],
        ),
        set_case(
            "camera-bad-mount",
            &["--set", "cameras.top.mount=\"ceiling\""],
            &["{scene}:", "cameras.top.mount", "\"fixed\" or \"wrist\""],
        ),
        set_case(
            "camera-depth-range-reversed",
            &["--set", "cameras.top.depth_range_m=[2.0, 1.0]"],
            &[
                "{scene}:",
                "cameras.top.depth_range_m",
                "near limit must be below",
            ],
        ),
        set_case(
            "camera-looks-at-itself",
            &[
                "--set",
                "cameras.top.position_m=[0.0, 0.0, 1.7]",
                "--set",
                "cameras.top.look_at_m=[0.0, 0.0, 1.7]",
            ],
            &["{scene}:", "cameras.top.look_at_m", "1 mm from position_m"],
        ),
        set_case(
            "perception-camera-without-camera",
            &["--set", "perception.source=\"camera\""],
            &["{scene}:", "perception.source", "no [cameras.NAME]"],
        ),
        set_case(
            "perception-unknown-source",
            &["--set", "perception.source=\"sonar\""],
            &["{scene}:", "perception.source", "\"truth\" or \"camera\""],
        ),
        set_case(
            "perception-unknown-camera",
            &[
                "--set",
                "cameras.top.fov_deg=60",
                "--set",
                "perception.camera=\"side\"",
            ],
            &[
                "{scene}:",
                "perception.camera",
                "unknown camera \"side\"",
                "top",
            ],
        ),
        set_case(
            "perception-class-colour-out-of-range",
            &["--set", "perception.classes={ red = [1.5, 0.0, 0.0] }"],
            &[
                "{scene}:",
                "perception.classes.red[0]",
                "between 0.0 and 1.0",
            ],
        ),
    ]
}

/// Missions by rule that name what the scene does not have.
pub fn rules() -> Vec<Case> {
    vec![
        set_case(
            "rule-unknown-colour",
            &[
                "--set",
                "missions=[{ name = \"sort\", rules = [{ color = \"purple\", table = \"left\" }] }]",
            ],
            &[
                "{scene}:",
                "missions[0].rules[0].color",
                "unknown colour class \"purple\"",
                "red",
            ],
        ),
        set_case(
            "rule-unknown-table",
            &[
                "--set",
                "missions=[{ name = \"sort\", rules = [{ color = \"red\", table = \"shelf\" }] }]",
            ],
            &[
                "{scene}:",
                "missions[0].rules[0].table",
                "unknown table \"shelf\"",
            ],
        ),
        set_case(
            "rule-and-tasks",
            &[
                "--set",
                "missions=[{ name = \"sort\", tasks = [{ cube = \"red\", table = \"left\" }], rules = [{ color = \"red\", table = \"left\" }] }]",
            ],
            &["{scene}:", "missions[0]", "both `tasks` and `rules`"],
        ),
    ]
}

/// A camera that looks away from every cube: the first task's cube is not seen (exit 1).
pub fn unseen() -> Vec<Case> {
    vec![failing_case(
        "camera-sees-no-cube",
        &[
            "--set",
            "cameras.top.position_m=[0.0, -0.9, 1.7]",
            "--set",
            "cameras.top.look_at_m=[0.0, -1.5, 0.0]",
            "--set",
            "perception.source=\"camera\"",
        ],
        "not_seen",
    )]
}
