//! MJCF text into an owned element tree: `<include>`s replaced by the children of the included
//! file's `<mujoco>` (relative to the including file, refused when missing or when they loop),
//! every element remembering its file and line, and `<default>` classes resolved so that an
//! element's attribute is looked up in itself, then in its class (the element's `class`, the
//! `childclass` of the nearest enclosing body, or the main class) and the classes it inherits.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;

use crate::error::MultibodyError;

/// One element of an MJCF file, its includes expanded.
#[derive(Clone, Debug)]
pub(super) struct El {
    pub tag: String,
    pub attrs: Vec<(String, String)>,
    pub children: Vec<El>,
    pub file: Rc<PathBuf>,
    pub line: usize,
}

impl El {
    /// The attribute `name` as written on the element.
    pub fn own(&self, name: &str) -> Option<&str> {
        self.attrs.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str())
    }

    /// The children with tag `tag`.
    pub fn all<'a>(&'a self, tag: &'a str) -> impl Iterator<Item = &'a El> + 'a {
        self.children.iter().filter(move |c| c.tag == tag)
    }

    /// An error about this element.
    pub fn err(&self, detail: impl Into<String>) -> MultibodyError {
        MultibodyError::Mjcf {
            file: self.file.as_ref().clone(),
            line: self.line,
            element: self.tag.clone(),
            detail: detail.into(),
        }
    }
}

/// Reads `path` with its includes.
pub(super) fn read_file(path: &Path) -> Result<El, MultibodyError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| MultibodyError::Io { path: path.to_path_buf(), source: e.into() })?;
    parse_text(&text, path, &mut vec![canonical(path)])
}

/// Parses `text` (read from `path`, whose folder includes are relative to).
pub(super) fn parse_text(text: &str, path: &Path, stack: &mut Vec<PathBuf>) -> Result<El, MultibodyError> {
    let doc = roxmltree::Document::parse(text).map_err(|source| MultibodyError::MjcfXml {
        file: path.to_path_buf(),
        line: source.pos().row as usize,
        source,
    })?;
    let file = Rc::new(path.to_path_buf());
    let root = doc.root_element();
    let el = convert(root, &doc, &file, stack)?;
    if el.tag != "mujoco" {
        return Err(el.err(format!("the root element is <{}>, not <mujoco>", el.tag)));
    }
    Ok(el)
}

pub(super) fn canonical(path: &Path) -> PathBuf {
    path.canonicalize().unwrap_or_else(|_| path.to_path_buf())
}

fn convert(
    node: roxmltree::Node<'_, '_>,
    doc: &roxmltree::Document<'_>,
    file: &Rc<PathBuf>,
    stack: &mut Vec<PathBuf>,
) -> Result<El, MultibodyError> {
    let line = doc.text_pos_at(node.range().start).row as usize;
    let mut el = El {
        tag: node.tag_name().name().to_string(),
        attrs: node.attributes().map(|a| (a.name().to_string(), a.value().to_string())).collect(),
        children: Vec::new(),
        file: file.clone(),
        line,
    };
    for child in node.children().filter(roxmltree::Node::is_element) {
        if child.tag_name().name() == "include" {
            let inc = convert(child, doc, file, stack)?;
            let name = inc.own("file").ok_or_else(|| inc.err("an <include> needs a `file`"))?;
            let target = file.parent().unwrap_or(Path::new(".")).join(name);
            let key = canonical(&target);
            if stack.contains(&key) {
                return Err(inc.err(format!(
                    "including `{name}` again closes a loop ({} → {name}); remove one of the <include>s",
                    describe(stack)
                )));
            }
            let text = std::fs::read_to_string(&target)
                .map_err(|e| inc.err(format!("cannot read `{}`: {e}", target.display())))?;
            stack.push(key);
            let included = parse_text(&text, &target, stack)?;
            stack.pop();
            el.children.extend(included.children);
        } else {
            el.children.push(convert(child, doc, file, stack)?);
        }
    }
    Ok(el)
}

fn describe(stack: &[PathBuf]) -> String {
    stack
        .iter()
        .map(|p| p.file_name().map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into()))
        .collect::<Vec<_>>()
        .join(" → ")
}

/// The tags whose defaults MuJoCo shares: every actuator shortcut sets the `general` ones.
fn bucket(tag: &str) -> &str {
    match tag {
        "motor" | "position" | "velocity" | "intvelocity" | "damper" | "cylinder" | "muscle" | "adhesion"
        | "general" => "actuator",
        other => other,
    }
}

/// The `<default>` classes: per class, per element tag, the attributes it sets (inherited
/// ones included).
#[derive(Clone, Debug, Default)]
pub(super) struct Defaults {
    classes: BTreeMap<String, BTreeMap<String, BTreeMap<String, String>>>,
}

/// The main class's name.
pub(super) const MAIN: &str = "main";

impl Defaults {
    /// The classes of a `<mujoco>` element's `<default>` trees.
    ///
    /// # Errors
    /// A class defined twice, or a nested `<default>` without a class.
    pub fn of(root: &El) -> Result<Defaults, MultibodyError> {
        let mut d = Defaults::default();
        d.classes.insert(MAIN.to_string(), BTreeMap::new());
        for top in root.all("default") {
            d.add(top, None)?;
        }
        Ok(d)
    }

    fn add(&mut self, el: &El, parent: Option<&str>) -> Result<(), MultibodyError> {
        let name = match (el.own("class"), parent) {
            (Some(c), _) => c.to_string(),
            (None, None) => MAIN.to_string(),
            (None, Some(_)) => return Err(el.err("a nested <default> needs a `class`")),
        };
        let mut own = match parent {
            Some(p) => self.classes.get(p).cloned().unwrap_or_default(),
            None => self.classes.get(MAIN).cloned().unwrap_or_default(),
        };
        if parent.is_some() && self.classes.contains_key(&name) {
            return Err(el.err(format!("default class `{name}` is defined twice")));
        }
        for child in &el.children {
            if child.tag == "default" {
                continue;
            }
            let entry = own.entry(bucket(&child.tag).to_string()).or_default();
            for (k, v) in &child.attrs {
                entry.insert(k.clone(), v.clone());
            }
        }
        self.classes.insert(name.clone(), own);
        for child in el.all("default") {
            self.add(child, Some(&name))?;
        }
        Ok(())
    }

    /// Whether `class` is defined.
    pub fn has(&self, class: &str) -> bool {
        self.classes.contains_key(class)
    }

    /// The attribute `name` of `el` in class `class`: written on the element, else set by the
    /// class (or a class it inherits).
    pub fn get<'a>(&'a self, el: &'a El, class: &str, name: &str) -> Option<&'a str> {
        el.own(name).or_else(|| {
            self.classes
                .get(class)
                .and_then(|c| c.get(bucket(&el.tag)))
                .and_then(|a| a.get(name))
                .map(String::as_str)
        })
    }
}
