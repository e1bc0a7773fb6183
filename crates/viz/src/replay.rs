//! `mission --replay FILE.html`: one self-contained HTML page that replays a [`Recording`]
//! in 3D in any browser, with no network and no external script.
//!
//! The page is this crate's `assets/replay/replay.html` with the recording embedded as JSON and the
//! hand-written renderer `assets/replay/replay.js` inlined (a 2D canvas, a perspective
//! projection and the painter's algorithm over the collision shapes' faces). It has
//! play/pause, a time slider, a speed choice, the current mission, task and phase, and the
//! failures marked on the timeline. Beside the 3D view it shows the latest camera capture at
//! or before the current time, with the camera's name and the capture's time (the
//! recording's `capture` events: PNGs in data URIs, so the page still loads nothing; the
//! panel is hidden when there are none). `#t=SECONDS` in the URL opens it paused at that time,
//! `#selftest` runs its self-test (see `tests/suite/replay_browser.rs`).

use crate::record::Recording;

/// The page, with `@TITLE@`, `@RECORDING@` and `@REPLAY_JS@` to fill in.
pub const TEMPLATE_HTML: &str = include_str!("../assets/replay/replay.html");
/// The renderer.
pub const REPLAY_JS: &str = include_str!("../assets/replay/replay.js");

/// The replay page of `recording`, titled `title` (the scene file, say).
pub fn replay_html(recording: &Recording, title: &str) -> serde_json::Result<String> {
    // In a <script> element only `</script` and `<!--` could end or change the JSON; `<`
    // appears in JSON only inside strings, where `\u003c` means the same.
    let json = serde_json::to_string(recording)?.replace('<', "\\u003c");
    Ok(fill(
        TEMPLATE_HTML,
        &[
            ("@TITLE@", &escape_html(title)),
            ("@RECORDING@", &json),
            ("@REPLAY_JS@", REPLAY_JS),
        ],
    ))
}

/// Replaces each placeholder of `template` once, never looking into what was inserted.
fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut out =
        String::with_capacity(template.len() + values.iter().map(|v| v.1.len()).sum::<usize>());
    let mut rest = template;
    loop {
        let next = values
            .iter()
            .filter_map(|(key, value)| rest.find(key).map(|at| (at, *key, *value)))
            .min_by_key(|(at, _, _)| *at);
        let Some((at, key, value)) = next else {
            out.push_str(rest);
            return out;
        };
        out.push_str(&rest[..at]);
        out.push_str(value);
        rest = &rest[at + key.len()..];
    }
}

fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_renderer_cannot_end_its_script_element() {
        assert!(!REPLAY_JS.to_ascii_lowercase().contains("</script"));
        assert!(!REPLAY_JS.contains("<!--"));
        for key in ["@TITLE@", "@RECORDING@", "@REPLAY_JS@"] {
            assert_eq!(TEMPLATE_HTML.matches(key).count(), 1, "{key}");
        }
    }

    #[test]
    fn the_page_embeds_the_recording_safely_and_loads_nothing() {
        let recording = Recording {
            header: None,
            frames: Vec::new(),
            events: vec![crate::record::Event::Failure {
                t_s: 1.0,
                mission: 0,
                mission_t_s: 1.0,
                kind: "slip".into(),
                cube: Some("red".into()),
                detail: "</script><script>alert(1)</script> @REPLAY_JS@".into(),
            }],
        };
        let html = replay_html(&recording, "a <b> & c").expect("serialises");
        assert_eq!(
            html.matches("</script>").count(),
            3,
            "only the page's own scripts"
        );
        assert!(html.contains("a &lt;b&gt; &amp; c"));
        assert!(html.contains(r"\u003c/script>\u003cscript>alert(1)"));
        assert!(
            html.contains("@REPLAY_JS@"),
            "inserted text is not filled again"
        );
        for external in ["src=", "href=", "http:", "https:", "@import", "url("] {
            assert!(!html.contains(external), "{external}");
        }
    }

    #[test]
    fn the_page_has_the_capture_image_and_embeds_captures_as_data_uris() {
        let uri = crate::data_uri::data_uri("image/png", b"\x89PNG not really");
        let recording = Recording {
            header: None,
            frames: Vec::new(),
            events: vec![crate::record::Event::Capture {
                t_s: 0.5,
                mission: 0,
                mission_t_s: 0.5,
                camera: "top".into(),
                width_px: 4,
                height_px: 3,
                rgb_png: uri.clone(),
            }],
        };
        let html = replay_html(&recording, "camera").expect("serialises");
        assert_eq!(html.matches(r#"<img id="capture""#).count(), 1);
        assert!(html.contains(r#"<aside id="capture-panel" hidden"#));
        assert!(html.contains(&format!(r#""rgb_png":"{uri}""#)));
        // Nothing but the data URI could load anything (base64 may spell `src=` by chance).
        let outside = html.replace(&uri, "");
        for external in ["src=", "href=", "http:", "https:", "@import", "url("] {
            assert!(!outside.contains(external), "{external}");
        }
    }
}
