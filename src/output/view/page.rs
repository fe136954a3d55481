//! The page: `viewer/page.html` with its placeholders filled — the title, the style, the data,
//! three.js and the viewer's script — in one pass, so that nothing inserted is read again as a
//! placeholder.

use serde_json::Value;

const TEMPLATE: &str = include_str!("../../../viewer/page.html");
const STYLE: &str = include_str!("../../../viewer/style.css");
const THREE: &str = include_str!("../../../viewer/vendor/three.bundle.js");
const VIEWER: &str = include_str!("../../../viewer/viewer.js");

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
    let mut out = String::with_capacity(TEMPLATE.len() + STYLE.len() + THREE.len() + VIEWER.len() + data.len());
    let mut rest = TEMPLATE;
    while let Some(i) = rest.find("{{") {
        out.push_str(&rest[..i]);
        let after = &rest[i..];
        let fill = [
            ("{{TITLE}}", title.as_str()),
            ("{{STYLE}}", STYLE),
            ("{{DATA}}", data.as_str()),
            ("{{THREE}}", THREE),
            ("{{VIEWER}}", VIEWER),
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
}
