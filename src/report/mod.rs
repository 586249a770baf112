//! The report page: one HTML file that shows a fly-by, its camera path in
//! 3D, the view through the camera (WebGL, from the exact poses) and its
//! checks. It opens from `file://` with no network and no server: the page
//! holds its data, the mesh and three.js (vendored in `vendor/`, MIT); the
//! frames it plays are referenced by relative path.
//!
//! This module only builds the page from a JSON document; what goes into
//! the document (poses, checks, the render's facts) is the caller's. The
//! page's script (`page.js`) says which fields it reads.

use crate::export::CompactMesh;
use crate::mesh::Mesh;
use base64::Engine;
use serde_json::{Value, json};

/// The three.js release bundled into the page.
pub const THREE_VERSION: &str = "0.187.0";

const TEMPLATE: &str = include_str!("page.html");
const CSS: &str = include_str!("page.css");
const JS: &str = include_str!("page.js");
const THREE: &str = include_str!("vendor/three.bundle.min.js");
const THREE_LICENSE: &str = include_str!("vendor/LICENSE-three.txt");

/// The mesh as the glTF and USD exports hold it ([`crate::export`]: placed,
/// its used vertices, normals and albedo groups), as the page reads it: little-endian f32 positions and
/// normals, u32 indices per albedo, in base64.
pub fn mesh_data(mesh: &Mesh) -> Value {
    let m = CompactMesh::new(mesh);
    let b64 = |bytes: &[u8]| base64::engine::general_purpose::STANDARD.encode(bytes);
    let floats = |v: &[[f32; 3]]| b64(&v.iter().flatten().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>());
    json!({
        "positions": floats(&m.positions),
        "normals": m.normals.as_deref().map(floats),
        "groups": m.groups.iter().map(|(albedo, tris)| json!({
            "albedo": albedo,
            "indices": b64(&tris.iter().flatten().flat_map(|i| i.to_le_bytes()).collect::<Vec<u8>>()),
        })).collect::<Vec<_>>(),
        "radius": m.bounding_radius(),
    })
}

/// The page of `data` under the title `title`.
pub fn page(title: &str, data: &Value) -> String {
    let json = serde_json::to_string(data).expect("a JSON value serialises");
    // Inside <script>, only "</" (a closing tag) and "<!--" can end or
    // confuse the element; both can stand only inside JSON strings, where
    // "<\/" reads as "</" and "\u003c" as "<".
    let json = json.replace("</", "<\\/").replace("<!--", "\\u003c!--");
    // Each placeholder is replaced once, in this order, so that text from
    // one (the data, three.js) is never searched for the next.
    let mut out = String::with_capacity(TEMPLATE.len() + THREE.len() + json.len() + JS.len());
    let mut rest = TEMPLATE;
    let fills: [(&str, &str); 9] = [
        ("{{VERSION}}", env!("CARGO_PKG_VERSION")),
        ("{{TITLE}}", &escape_html(title)),
        ("{{CSS}}", CSS),
        ("{{VERSION}}", env!("CARGO_PKG_VERSION")),
        ("{{THREE_VERSION}}", THREE_VERSION),
        ("{{DATA}}", &json),
        ("{{THREE_LICENSE}}", THREE_LICENSE.trim_end()),
        ("{{THREE}}", THREE),
        ("{{JS}}", JS),
    ];
    for (key, value) in fills {
        let at = rest.find(key).expect("the template holds each placeholder in order");
        out.push_str(&rest[..at]);
        out.push_str(value);
        rest = &rest[at + key.len()..];
    }
    out.push_str(rest);
    out
}

/// `text` safe in HTML text and attribute values.
fn escape_html(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_data_cannot_close_its_script_element() {
        let html = page("a <b> & \"c\"", &json!({ "scene": "</script><!-- x" }));
        assert!(html.contains("<title>a &lt;b&gt; &amp; &quot;c&quot; · flyby report</title>"));
        let start = html
            .find(r#"<script type="application/json" id="flyby-data">"#)
            .unwrap();
        let body = &html[start..];
        let end = body.find("</script>").unwrap();
        let text = &body[body.find('>').unwrap() + 1..end];
        let back: Value = serde_json::from_str(text).unwrap();
        assert_eq!(back["scene"], "</script><!-- x");
        for key in ["{{VERSION}}", "{{TITLE}}", "{{CSS}}", "{{DATA}}", "{{THREE}}", "{{JS}}"] {
            assert!(!html.contains(key), "{key} is filled");
        }
    }
}
