//! The page: `viewer/page.html` with its placeholders filled — the title, the style, the data,
//! three.js and the viewer's scripts — in one pass, so that nothing inserted is read again as a
//! placeholder.

use serde_json::Value;

const TEMPLATE: &str = include_str!("../../../viewer/page.html");
const STYLE: &str = include_str!("../../../viewer/style.css");
const THREE: &str = include_str!("../../../viewer/vendor/three.bundle.js");
/// The viewer's scripts (viewer/README.md), in the order the page runs them: each uses only the
/// ones before it, and `main.js` starts the page.
const VIEWER: [(&str, &str); 8] = [
    ("pose.js", include_str!("../../../viewer/pose.js")),
    ("tracks.js", include_str!("../../../viewer/tracks.js")),
    ("scene.js", include_str!("../../../viewer/scene.js")),
    ("source.js", include_str!("../../../viewer/source.js")),
    ("readout.js", include_str!("../../../viewer/readout.js")),
    ("timeline.js", include_str!("../../../viewer/timeline.js")),
    ("hook.js", include_str!("../../../viewer/hook.js")),
    ("main.js", include_str!("../../../viewer/main.js")),
];

/// The viewer's scripts inlined, one `<script>` element each, in their order.
fn viewer_scripts() -> String {
    let mut s = String::with_capacity(VIEWER.iter().map(|(_, text)| text.len() + 20).sum());
    for (_, text) in VIEWER {
        s.push_str("<script>\n");
        s.push_str(text);
        s.push_str("</script>\n");
    }
    s
}

/// JSON text made safe inside `<script type="application/json">`: every `<` as `\u003c` (so no
/// `</script>` or `<!--` can end or change the element), and the line separators JavaScript
/// once refused in strings escaped too. Still the same JSON.
pub fn escape_json_for_script(json: &str) -> String {
    let mut s = String::with_capacity(json.len());
    for c in json.chars() {
        match c {
            '<' => s.push_str("\\u003c"),
            '\u{2028}' => s.push_str("\\u2028"),
            '\u{2029}' => s.push_str("\\u2029"),
            c => s.push(c),
        }
    }
    s
}

fn escape_html(text: &str) -> String {
    let mut s = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '&' => s.push_str("&amp;"),
            '"' => s.push_str("&quot;"),
            '\'' => s.push_str("&#39;"),
            c => s.push(c),
        }
    }
    s
}

/// The whole page for `data`, titled `title`.
pub fn page(title: &str, data: &Value) -> String {
    let data = escape_json_for_script(&data.to_string());
    let title = escape_html(title);
    let viewer = viewer_scripts();
    let mut out = String::with_capacity(TEMPLATE.len() + STYLE.len() + THREE.len() + viewer.len() + data.len());
    let mut rest = TEMPLATE;
    while let Some(i) = rest.find("{{") {
        out.push_str(&rest[..i]);
        let after = &rest[i..];
        let fill = [
            ("{{TITLE}}", title.as_str()),
            ("{{STYLE}}", STYLE),
            ("{{DATA}}", data.as_str()),
            ("{{THREE}}", THREE),
            ("{{VIEWER}}", viewer.as_str()),
        ]
        .into_iter()
        .find(|(k, _)| after.starts_with(k));
        match fill {
            Some((k, v)) => {
                out.push_str(v);
                rest = &after[k.len()..];
            }
            None => {
                out.push_str("{{");
                rest = &after[2..];
            }
        }
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_data_cannot_close_its_script_and_still_parses() {
        let v = serde_json::json!({"source": "PRINT \"</script><!-- \u{2028}\"", "n": 1});
        let s = escape_json_for_script(&v.to_string());
        assert!(!s.contains('<'), "{s}");
        assert_eq!(serde_json::from_str::<Value>(&s).unwrap(), v);
    }

    #[test]
    fn every_placeholder_is_filled_once() {
        let v = serde_json::json!({"title": "{{DATA}}"});
        let p = page("a<b>.arm", &v);
        for k in ["{{TITLE}}", "{{STYLE}}", "{{THREE}}", "{{VIEWER}}"] {
            assert!(!p.contains(k), "{k} left in the page");
        }
        assert!(p.contains("a&lt;b&gt;.arm"));
        // The data's own text is not taken for a placeholder.
        assert!(p.contains(r#"{"title":"{{DATA}}"}"#));
    }

    #[test]
    fn the_viewer_scripts_are_inlined_once_each_in_their_order() {
        let p = page("x.arm", &serde_json::json!({}));
        let mut from = 0;
        for (name, text) in VIEWER {
            assert!(text.starts_with(&format!("// armc view, {name}:")), "{name} names itself first");
            assert!(!text.to_ascii_lowercase().contains("</script"), "{name} would end its element");
            let at = p[from..].find(text).unwrap_or_else(|| panic!("{name} missing or out of order"));
            assert_eq!(p.matches(text).count(), 1, "{name} once");
            from += at + text.len();
        }
        let rest = p[from..].strip_prefix("</script>").unwrap_or_default();
        assert!(rest.trim_start().starts_with("</body>"), "main.js runs last");
    }
}
