//! URDFs that are wrong (given with `--set robot.urdf=...`), and scene keys that do not fit
//! the robot.

use super::case::{Case, edit, set_case, urdf_case};

/// URDFs that are not valid: XML, elements, numbers, meshes.
pub fn files_and_elements() -> Vec<Case> {
    vec![
        // --- URDFs ---------------------------------------------------------------------------
        urdf_case(
            "urdf-not-xml",
            |_| "<robot name=".to_string(),
            &["{urdf}:", "robot", "not a valid URDF"],
        ),
        urdf_case(
            "urdf-empty",
            |_| String::new(),
            &["{urdf}:", "not a valid URDF"],
        ),
        urdf_case(
            "urdf-missing-parent-link",
            |t| {
                edit(
                    &t,
                    "<parent link=\"shoulder_link\"/>",
                    "<parent link=\"shoulder_lnk\"/>",
                )
            },
            &[
                "{urdf}:",
                "joint 'shoulder_lift_joint'",
                "'shoulder_lnk' does not exist",
            ],
        ),
        urdf_case(
            "urdf-loop",
            |t| {
                edit(
                    &t,
                    "</robot>",
                    "<joint name=\"back\" type=\"fixed\"><parent link=\"tool0\"/>\
                     <child link=\"shoulder_link\"/></joint></robot>",
                )
            },
            &["{urdf}:", "joint 'back'", "loop"],
        ),
        urdf_case(
            "urdf-no-root",
            |t| {
                edit(
                    &t,
                    "</robot>",
                    "<joint name=\"around\" type=\"fixed\"><parent link=\"tool0\"/>\
                     <child link=\"base_link\"/></joint></robot>",
                )
            },
            &["{urdf}:", "loop"],
        ),
        urdf_case(
            "urdf-missing-mesh",
            |t| {
                edit(
                    &t,
                    "<collision name=\"base_ring\">",
                    "<collision><geometry><mesh filename=\"meshes/none.stl\"/></geometry>\
                     </collision><collision name=\"base_ring\">",
                )
            },
            &[
                "{urdf}:",
                "link '",
                "<collision>",
                "mesh 'meshes/none.stl' not found",
            ],
        ),
    ]
}

/// URDFs whose links or joints do not make the robot, and keys outside its limits.
pub fn links_and_limits() -> Vec<Case> {
    vec![
        urdf_case(
            "urdf-no-tool0",
            |t| t.replace("\"tool0\"", "\"tool_zero\""),
            &["{urdf}:", "link 'tool0'", "missing"],
        ),
        urdf_case(
            "urdf-duplicate-link",
            |t| {
                edit(
                    &t,
                    "<link name=\"flange\"/>",
                    "<link name=\"flange\"/><link name=\"flange\"/>",
                )
            },
            &["{urdf}:", "link 'flange'", "duplicate link name"],
        ),
        urdf_case(
            "urdf-nan-origin",
            |t| {
                let joint = t.find("<joint name=\"elbow_joint\"").expect("elbow joint");
                let at = joint + t[joint..].find("xyz=\"").expect("origin") + 5;
                let first = at + t[at..].find(' ').expect("three numbers");
                format!("{}nan{}", &t[..at], &t[first..])
            },
            &["{urdf}:", "joint 'elbow_joint'", "non-finite"],
        ),
        set_case(
            "urdf-file-missing",
            &["--set", "robot.urdf=\"/no/such/robot.urdf\""],
            &[
                "{scene}:",
                "robot.urdf",
                "file not found: /no/such/robot.urdf",
            ],
        ),
        set_case(
            "urdf-is-a-folder",
            &["--set", "gripper.urdf=\"/\""],
            &["{scene}:", "gripper.urdf", "not a file"],
        ),
        set_case(
            "gripper-tcp-link-missing",
            &["--set", "gripper.tcp_link=\"nope\""],
            &["rg2.urdf:", "link 'nope'", "gripper.tcp_link"],
        ),
        set_case(
            "flange-link-missing",
            &["--set", "robot.flange_link=\"nope\""],
            &["ur5.urdf:", "link 'nope'", "does not exist"],
        ),
        set_case(
            "start-outside-joint-limits",
            &[
                "--set",
                "robot.home_q_rad=[1.57, -1.57, 3.5, -1.57, -1.57, 0.0]",
            ],
            &[
                "start pose",
                "robot.home_q_rad[2]",
                "elbow_joint",
                "3.5",
                "outside its limits",
            ],
        ),
        set_case(
            "open-width-beyond-the-stroke",
            &["--set", "gripper.open_width_m=0.2"],
            &["start pose", "gripper.open_width_m", "outside its limits"],
        ),
    ]
}
