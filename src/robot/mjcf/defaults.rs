//! MJCF `<default>` classes, resolved before anything else as MuJoCo's compiler does.
//!
//! The top-level `<default>` is the class `main`; a nested `<default class="c">` inherits
//! every attribute of its parent and overrides some. An element (`joint`, `geom`, `mesh`,
//! ...) takes its class from its own `class` attribute, else from the `childclass` of the
//! nearest enclosing body (or frame) that has one, else `main`; an attribute the element
//! does not set comes from that class (or the class's ancestors). An orientation is one
//! attribute among [`ORIENTATIONS`], taken whole from the nearest source that gives one
//! (see [`Defaults::orientation`]).

use crate::limits;
use roxmltree::Node;
use std::collections::HashMap;

type R<T> = std::result::Result<T, String>;

#[derive(Debug, Default)]
struct Class {
    parent: Option<String>,
    /// Element tag -> attribute -> value.
    elements: HashMap<String, HashMap<String, String>>,
}

/// The classes of a document.
#[derive(Debug, Default)]
pub struct Defaults {
    classes: HashMap<String, Class>,
}

/// The class of the top-level `<default>`.
pub const MAIN: &str = "main";

/// The attributes that give an element's orientation; at most one of them on one element
/// (MuJoCo: "multiple orientation specifiers are not allowed").
pub const ORIENTATIONS: [&str; 5] = ["quat", "axisangle", "euler", "xyaxes", "zaxis"];

/// The orientation attribute an element gives itself, if any; two are an error (MuJoCo's
/// parser refuses them whatever else the element says).
pub fn own_orientation<'n>(n: Node<'n, '_>, what: &str) -> Result<Option<(&'static str, &'n str)>, String> {
    let own: Vec<(&str, &str)> = ORIENTATIONS.into_iter().filter_map(|k| n.attribute(k).map(|v| (k, v))).collect();
    if own.len() > 1 {
        let names: Vec<&str> = own.iter().map(|(k, _)| *k).collect();
        return Err(format!("{what}: orientation given twice ({}); MuJoCo allows one", names.join(", ")));
    }
    Ok(own.first().copied())
}

/// The elements whose defaults can hold an orientation.
const ORIENTED: [&str; 3] = ["geom", "site", "camera"];

/// `file:line:column` of a node, for messages.
pub type Position<'p> = &'p dyn Fn(Node) -> String;

impl Defaults {
    /// Reads every `<default>` child of `<mujoco>` (several are merged into `main`).
    pub fn read(mujoco: Node, at: Position) -> R<Defaults> {
        let mut d = Defaults::default();
        d.classes.insert(MAIN.into(), Class::default());
        for n in mujoco.children().filter(|n| n.has_tag_name("default")) {
            let name = n.attribute("class").unwrap_or(MAIN).to_string();
            d.read_class(n, name, None, 0, at)?;
        }
        Ok(d)
    }

    fn read_class(&mut self, n: Node, name: String, parent: Option<String>, depth: usize, at: Position) -> R<()> {
        if depth > limits::MAX_MJCF_NESTING {
            return Err(format!("{}: <default> classes nested more than {} deep", at(n), limits::MAX_MJCF_NESTING));
        }
        if parent.is_some() && self.classes.contains_key(&name) {
            return Err(format!("{}: default class '{name}' is defined twice", at(n)));
        }
        let class = self.classes.entry(name.clone()).or_default();
        if parent.is_some() {
            class.parent = parent;
        }
        for e in n.children().filter(|e| e.is_element() && !e.has_tag_name("default")) {
            let tag = e.tag_name().name();
            if ORIENTED.contains(&tag) {
                own_orientation(e, &format!("{}: <{tag}> of default class '{name}'", at(e)))?;
            }
            if tag == "equality" {
                // MuJoCo's defaults of an equality are its activity and solver settings only.
                if let Some(a) = e.attributes().find(|a| !["active", "solref", "solimp"].contains(&a.name())) {
                    return Err(format!(
                        "{}: <equality {}> in default class '{name}': a default equality holds only active, solref and solimp",
                        at(e),
                        a.name()
                    ));
                }
            }
            let attrs = class.elements.entry(tag.to_string()).or_default();
            for a in e.attributes() {
                attrs.insert(a.name().to_string(), a.value().to_string());
            }
        }
        for c in n.children().filter(|e| e.has_tag_name("default")) {
            let cname = c
                .attribute("class")
                .ok_or_else(|| format!("{}: a nested <default> without a class (inside '{name}')", at(c)))?
                .to_string();
            self.read_class(c, cname, Some(name.clone()), depth + 1, at)?;
        }
        Ok(())
    }

    /// Whether a class exists.
    pub fn has(&self, class: &str) -> bool {
        self.classes.contains_key(class)
    }

    /// The orientation that `class` (or its nearest ancestor that gives one) sets on
    /// element `tag`: `(class, attribute, value)`. A class that gives one replaces its
    /// ancestors' orientation whole, whichever attribute each uses (a class `quat` under a
    /// parent's `euler` is the `quat`), as MuJoCo compiles it.
    pub fn orientation(&self, tag: &str, class: &str) -> Option<(&str, &'static str, &str)> {
        let mut cur = Some(class);
        let mut steps = 0;
        while let Some(c) = cur {
            let (name, cl) = self.classes.get_key_value(c)?;
            if let Some(m) = cl.elements.get(tag) {
                if let Some((k, v)) = ORIENTATIONS.into_iter().find_map(|k| m.get(k).map(|v| (k, v))) {
                    return Some((name, k, v));
                }
            }
            cur = cl.parent.as_deref();
            steps += 1;
            if steps > limits::MAX_MJCF_NESTING + 1 {
                return None;
            }
        }
        None
    }

    /// The default of attribute `attr` of element `tag` in `class` (or its ancestors).
    pub fn get(&self, tag: &str, class: &str, attr: &str) -> Option<&str> {
        let mut cur = Some(class);
        let mut steps = 0;
        while let Some(c) = cur {
            let cl = self.classes.get(c)?;
            if let Some(v) = cl.elements.get(tag).and_then(|m| m.get(attr)) {
                return Some(v);
            }
            cur = cl.parent.as_deref();
            steps += 1;
            if steps > limits::MAX_MJCF_NESTING + 1 {
                return None;
            }
        }
        None
    }
}

/// An element with its class resolved: its own attributes first, then the class's.
pub struct Resolved<'a, 'i, 'd> {
    pub node: Node<'a, 'i>,
    pub class: String,
    defaults: &'d Defaults,
    /// The default element whose attributes apply (the node's own tag unless set).
    tag: Option<&'static str>,
}

impl<'a, 'i, 'd> Resolved<'a, 'i, 'd> {
    /// `node` in the class its `class` attribute names, else `childclass`.
    pub fn new(node: Node<'a, 'i>, childclass: &str, defaults: &'d Defaults, what: &str) -> R<Self> {
        let class = node.attribute("class").unwrap_or(childclass).to_string();
        if !defaults.has(&class) {
            return Err(format!("{what}: unknown default class '{class}'"));
        }
        Ok(Resolved { node, class, defaults, tag: None })
    }

    /// The same element with the defaults of `<default><tag>` (an `<equality><joint>`
    /// takes those of `<equality>`, not of `<joint>`).
    pub fn with_defaults_of(self, tag: &'static str) -> Self {
        Resolved { tag: Some(tag), ..self }
    }

    /// The attribute: the element's own, else its class's default.
    pub fn attr(&self, name: &str) -> Option<&str> {
        let tag = self.tag.unwrap_or(self.node.tag_name().name());
        self.node.attribute(name).or_else(|| self.defaults.get(tag, &self.class, name))
    }
}
