//! The contacts of a scene: their type, their place on the hand, parsing and writing.

use super::non_null;
use crate::error::{Error, Result};
use crate::json::{self, join};
use crate::math::{Real, Vec3};
use serde_json::{json, Value};

/// SynGrasp contact types.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactType {
    /// Type 1: three force components.
    HardFinger,
    /// Type 2: three forces and the torque about the normal.
    SoftFinger,
    /// Type 3: full wrench.
    Complete,
}

impl ContactType {
    /// Number of constrained components `l_i`.
    pub fn components(self) -> usize {
        match self {
            ContactType::HardFinger => 3,
            ContactType::SoftFinger => 4,
            ContactType::Complete => 6,
        }
    }

    /// The format's name.
    pub fn name(self) -> &'static str {
        match self {
            ContactType::HardFinger => "hard_finger",
            ContactType::SoftFinger => "soft_finger",
            ContactType::Complete => "complete",
        }
    }

    fn parse(v: &Value, path: &str) -> Result<Self> {
        match json::string(v, path)? {
            "hard_finger" => Ok(ContactType::HardFinger),
            "soft_finger" => Ok(ContactType::SoftFinger),
            "complete" => Ok(ContactType::Complete),
            other => Err(Error::field(
                path,
                format!("unknown contact type '{other}' (expected hard_finger, soft_finger or complete)"),
            )),
        }
    }
}

/// Where a contact is on the hand.
#[derive(Debug, Clone, PartialEq)]
pub enum ContactPlace {
    /// The fingertip of the finger (`SGaddFtipContact`).
    Tip,
    /// Fraction `alpha` in [0, 1] along link `link` (0-based) (`SGaddContact`).
    Link { link: usize, alpha: Real },
    /// A point fixed to a named link of a robot description, in the link's frame (mm);
    /// the contact's `finger` is not used.
    Named { link: String, point: Vec3 },
}

/// One contact of the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSpec {
    pub finger: usize,
    pub place: ContactPlace,
    pub kind: ContactType,
}

pub(super) fn parse_contact(v: &Value, path: &str) -> Result<ContactSpec> {
    let obj = json::object(v, path)?;
    if let Some(Value::String(name)) = obj.get("link") {
        json::no_unknown_keys(obj, &["link", "point", "type"], path)?;
        let kind = match non_null(obj.get("type")) {
            Some(t) => ContactType::parse(t, &join(path, "type"))?,
            None => ContactType::HardFinger,
        };
        let point = match non_null(obj.get("point")) {
            Some(p) => json::vec3(p, &join(path, "point"))?,
            None => Vec3::zeros(),
        };
        return Ok(ContactSpec { finger: 0, place: ContactPlace::Named { link: name.clone(), point }, kind });
    }
    json::no_unknown_keys(obj, &["finger", "link", "alpha", "tip", "type"], path)?;
    let finger = json::uint(
        obj.get("finger").ok_or_else(|| Error::field(join(path, "finger"), "is required"))?,
        &join(path, "finger"),
    )?;
    let kind = match non_null(obj.get("type")) {
        Some(t) => ContactType::parse(t, &join(path, "type"))?,
        None => ContactType::HardFinger,
    };
    let tip = match non_null(obj.get("tip")) {
        Some(t) => json::boolean(t, &join(path, "tip"))?,
        None => false,
    };
    let place = if tip {
        if obj.contains_key("link") || obj.contains_key("alpha") {
            return Err(Error::field(join(path, "tip"), "a fingertip contact takes no link or alpha"));
        }
        ContactPlace::Tip
    } else {
        let lp = join(path, "link");
        let link =
            json::uint(obj.get("link").ok_or_else(|| Error::field(&lp, "is required (or \"tip\": true)"))?, &lp)?;
        let ap = join(path, "alpha");
        let alpha = match non_null(obj.get("alpha")) {
            Some(a) => json::number(a, &ap)?,
            None => 1.0,
        };
        if !(0.0..=1.0).contains(&alpha) {
            return Err(Error::field(ap, format!("must be in [0, 1], got {alpha}")));
        }
        ContactPlace::Link { link, alpha }
    };
    Ok(ContactSpec { finger, place, kind })
}

pub(super) fn contact_to_json(c: &ContactSpec) -> Value {
    match &c.place {
        ContactPlace::Named { link, point } => {
            json!({ "link": link, "point": json::vec3_to_json(point), "type": c.kind.name() })
        }
        ContactPlace::Tip => json!({ "finger": c.finger, "tip": true, "type": c.kind.name() }),
        ContactPlace::Link { link, alpha } => {
            json!({ "finger": c.finger, "link": link, "alpha": alpha, "type": c.kind.name() })
        }
    }
}
