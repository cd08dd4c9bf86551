//! The page, served from the binary: plain HTML, CSS and JavaScript, no
//! build step. One page for both modes; it asks `/api/mode` which to be.

pub(crate) const INDEX_HTML: &str = include_str!("../assets/index.html");
pub(crate) const APP_JS: &str = include_str!("../assets/app.js");
pub(crate) const STYLE_CSS: &str = include_str!("../assets/style.css");
