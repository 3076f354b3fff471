//! Built-in models: complete, explicit model files to load or to edit (`pardyn model --preset`).
//! Each file says in its comments where its numbers come from.

use crate::error::{Error, Result};

/// The presets: (name, model file).
pub const PRESETS: [(&str, &str); 4] = [
    ("rcid", include_str!("presets/rcid.toml")),
    ("hexaglide", include_str!("presets/hexaglide.toml")),
    ("gough-stewart", include_str!("presets/gough-stewart.toml")),
    ("servo-hexapod", include_str!("presets/servo-hexapod.toml")),
];

/// The model file of preset `name`.
pub fn text(name: &str) -> Result<&'static str> {
    PRESETS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t).ok_or_else(|| {
        let names: Vec<&str> = PRESETS.iter().map(|(n, _)| *n).collect();
        Error::InvalidModel {
            field: "preset".into(),
            reason: format!("no preset `{name}` (presets: {})", names.join(", ")),
        }
    })
}
