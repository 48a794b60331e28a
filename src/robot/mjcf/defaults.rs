//! MJCF `<default>` classes, resolved before anything else as MuJoCo's compiler does.
//!
//! The top-level `<default>` is the class `main`; a nested `<default class="c">` inherits
//! every attribute of its parent and overrides some. An element (`joint`, `geom`, `mesh`,
//! ...) takes its class from its own `class` attribute, else from the `childclass` of the
//! nearest enclosing body (or frame) that has one, else `main`; an attribute the element
//! does not set comes from that class (or the class's ancestors).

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

impl Defaults {
    /// Reads every `<default>` child of `<mujoco>` (several are merged into `main`).
    pub fn read(mujoco: Node, file: &str) -> R<Defaults> {
        let mut d = Defaults::default();
        d.classes.insert(MAIN.into(), Class::default());
        for n in mujoco.children().filter(|n| n.has_tag_name("default")) {
            let name = n.attribute("class").unwrap_or(MAIN).to_string();
            d.read_class(n, name, None, 0, file)?;
        }
        Ok(d)
    }

    fn read_class(&mut self, n: Node, name: String, parent: Option<String>, depth: usize, file: &str) -> R<()> {
        if depth > limits::MAX_MJCF_NESTING {
            return Err(format!("{file}: <default> classes nested more than {} deep", limits::MAX_MJCF_NESTING));
        }
        if parent.is_some() && self.classes.contains_key(&name) {
            return Err(format!("{file}: default class '{name}' is defined twice"));
        }
        let class = self.classes.entry(name.clone()).or_default();
        if parent.is_some() {
            class.parent = parent;
        }
        for e in n.children().filter(|e| e.is_element() && !e.has_tag_name("default")) {
            let attrs = class.elements.entry(e.tag_name().name().to_string()).or_default();
            for a in e.attributes() {
                attrs.insert(a.name().to_string(), a.value().to_string());
            }
        }
        for c in n.children().filter(|e| e.has_tag_name("default")) {
            let cname = c
                .attribute("class")
                .ok_or_else(|| format!("{file}: a nested <default> without a class (inside '{name}')"))?
                .to_string();
            self.read_class(c, cname, Some(name.clone()), depth + 1, file)?;
        }
        Ok(())
    }

    /// Whether a class exists.
    pub fn has(&self, class: &str) -> bool {
        self.classes.contains_key(class)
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
}

impl<'a, 'i, 'd> Resolved<'a, 'i, 'd> {
    /// `node` in the class its `class` attribute names, else `childclass`.
    pub fn new(node: Node<'a, 'i>, childclass: &str, defaults: &'d Defaults, what: &str) -> R<Self> {
        let class = node.attribute("class").unwrap_or(childclass).to_string();
        if !defaults.has(&class) {
            return Err(format!("{what}: unknown default class '{class}'"));
        }
        Ok(Resolved { node, class, defaults })
    }

    /// The attribute: the element's own, else its class's default.
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.node.attribute(name).or_else(|| self.defaults.get(self.node.tag_name().name(), &self.class, name))
    }
}
