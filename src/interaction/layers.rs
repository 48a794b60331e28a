//! The view layers ([`crate::viz::Layers`]) by name: the one list of their names and the
//! page's labels, in the order the page shows them, and access to a layer by name.

use serde::ser::{Serialize, SerializeMap, Serializer};

use crate::viz::Layers;
use crate::{Error, Result};

/// Every layer as `(name, label)`, in the page's order. `name` is the key of
/// [`get`], [`set`] and [`LayerStates`]; `label` the page's check-box text.
pub const LAYERS: [(&str, &str); 8] = [
    ("object", "object"),
    ("normals", "contact normals"),
    ("forces", "contact forces"),
    ("cones", "friction cones"),
    ("kinematic_ellipsoid", "kinematic ellipsoid"),
    ("force_ellipsoid", "force ellipsoid"),
    ("ghost", "synergy reference (ghost)"),
    ("frames", "link frames"),
];

fn slot<'a>(l: &'a mut Layers, name: &str) -> Option<&'a mut bool> {
    Some(match name {
        "object" => &mut l.object,
        "normals" => &mut l.normals,
        "forces" => &mut l.forces,
        "cones" => &mut l.cones,
        "kinematic_ellipsoid" => &mut l.kinematic_ellipsoid,
        "force_ellipsoid" => &mut l.force_ellipsoid,
        "ghost" => &mut l.ghost,
        "frames" => &mut l.frames,
        _ => return None,
    })
}

/// Whether layer `name` is on (`None` for an unknown name).
pub fn get(l: &Layers, name: &str) -> Option<bool> {
    let mut copy = *l;
    slot(&mut copy, name).map(|b| *b)
}

/// Turns layer `name` on or off. An unknown name is an error naming it (and the layers
/// are unchanged).
pub fn set(l: &mut Layers, name: &str, on: bool) -> Result<()> {
    let known = || LAYERS.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ");
    let b = slot(l, name)
        .ok_or_else(|| Error::field("", format!("unknown layer '{name}' (expected one of: {})", known())))?;
    *b = on;
    Ok(())
}

/// Which layers are on, serialised as an object `{"object": true, "normals": true, ...}`
/// with every name of [`LAYERS`] in its order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayerStates(pub Layers);

impl Serialize for LayerStates {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(LAYERS.len()))?;
        for (name, _) in LAYERS {
            m.serialize_entry(name, &get(&self.0, name).unwrap_or(false))?;
        }
        m.end()
    }
}

/// A layer as the page's check box shows it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct LayerEntry {
    pub name: &'static str,
    pub label: &'static str,
}

/// [`LAYERS`] as entries `{name, label}`, for the page's check boxes.
pub fn list() -> Vec<LayerEntry> {
    LAYERS.iter().map(|&(name, label)| LayerEntry { name, label }).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL_OFF: Layers = Layers::NONE;

    #[test]
    fn every_name_reaches_its_own_field_and_every_field_has_a_name() {
        // Turning each name on alone gives a distinct layer set, and all of them together
        // turn every field of Layers on: so no field is missing and no two names share one.
        let mut seen = Vec::new();
        for (name, _) in LAYERS {
            let mut l = ALL_OFF;
            set(&mut l, name, true).unwrap();
            assert_ne!(l, ALL_OFF, "{name} changes nothing");
            assert!(!seen.contains(&l), "{name} reaches another name's field");
            assert_eq!(get(&l, name), Some(true));
            seen.push(l);
        }
        let mut all = ALL_OFF;
        for (name, _) in LAYERS {
            set(&mut all, name, true).unwrap();
        }
        let on = Layers {
            normals: true,
            forces: true,
            cones: true,
            kinematic_ellipsoid: true,
            force_ellipsoid: true,
            frames: true,
            ghost: true,
            object: true,
        };
        assert_eq!(all, on);
    }

    #[test]
    fn unknown_layer_is_an_error_and_changes_nothing() {
        let mut l = Layers::default();
        let e = set(&mut l, "wireframe", false).unwrap_err();
        assert!(e.to_string().starts_with("unknown layer 'wireframe'"), "{e}");
        assert!(e.to_string().contains("kinematic_ellipsoid"), "{e}");
        assert_eq!(l, Layers::default());
        assert_eq!(get(&l, "wireframe"), None);
    }

    #[test]
    fn json_follows_the_layers() {
        let mut l = Layers::default();
        set(&mut l, "frames", true).unwrap();
        set(&mut l, "cones", false).unwrap();
        let v = serde_json::to_value(LayerStates(l)).unwrap();
        assert_eq!(v.as_object().map(|o| o.len()), Some(LAYERS.len()));
        assert_eq!(v["frames"], true);
        assert_eq!(v["cones"], false);
        assert_eq!(v["object"], Layers::default().object);
        let list = serde_json::to_value(list()).unwrap();
        assert_eq!(list[4]["name"], "kinematic_ellipsoid");
        assert_eq!(list[4]["label"], "kinematic ellipsoid");
    }
}
