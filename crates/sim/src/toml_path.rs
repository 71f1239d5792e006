//! Reading TOML into typed settings with errors a user can act on: a syntax error gives
//! its line and column, a type, unknown-key or missing-key error the dotted path of the
//! key it concerns (`obstacles[1].y`, `workspace`).
//!
//! The `toml` deserializer reports a byte span, not a path, and for internally tagged
//! enums (`shape = "cylinder"`) the span covers the whole array holding the value. So the
//! document is parsed a second time with `toml_edit`, which keeps the span of every key
//! and value, and the path is the chain of keys whose values contain the error's span;
//! when that chain ends at a table or an array, the value named in the message
//! (`invalid type: string "zero"`) is looked up inside it.

use serde::de::DeserializeOwned;
use std::ops::Range;
use toml_edit::{ImDocument, Item, Value};

/// Why a TOML document did not deserialize.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TomlError {
    /// The text is not TOML.
    #[error("TOML syntax error at line {line}, column {column}: {message}")]
    Syntax {
        /// 1-based line.
        line: usize,
        /// 1-based column (characters).
        column: usize,
        /// Parser message.
        message: String,
    },
    /// The TOML is well formed, but a key is unknown, missing or has the wrong type.
    #[error("invalid field `{field}`: {message}")]
    Field {
        /// Dotted path of the key (`obstacles[2].radius`); empty when it cannot be located.
        field: String,
        /// Deserializer message.
        message: String,
    },
}

/// Deserializes `src`; errors name the line and column or the field (see the module doc).
pub fn from_str<T: DeserializeOwned>(src: &str) -> Result<T, TomlError> {
    let doc = ImDocument::parse(src).map_err(|e| {
        let at = e.span().map_or(0, |s| s.start);
        let (line, column) = line_column(src, at);
        TomlError::Syntax { line, column, message: one_line(e.message()) }
    })?;
    toml::from_str(src).map_err(|e| {
        let message = one_line(e.message());
        let field = e.span().map(|span| locate(&doc, span, &message)).unwrap_or_default();
        TomlError::Field { field, message }
    })
}

/// 1-based line and column of byte offset `at`.
pub fn line_column(src: &str, at: usize) -> (usize, usize) {
    let at = at.min(src.len());
    let before = &src[..at];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn contains(outer: Option<Range<usize>>, inner: &Range<usize>) -> bool {
    outer.is_some_and(|o| o.start <= inner.start && inner.end <= o.end)
}

/// The first backtick- or double-quoted word of a message (`missing field `workspace``).
fn quoted(message: &str, q: char) -> Option<&str> {
    message.split(q).nth(1)
}

/// The dotted path of the key the error at `span` concerns.
fn locate(doc: &ImDocument<&str>, span: Range<usize>, message: &str) -> String {
    let mut path = Vec::new();
    let node = descend(doc.as_item(), &span, &mut path);
    if let Some(key) = message.strip_prefix("missing field").and_then(|m| quoted(m, '`')) {
        // The span of an array of tagged tables covers the array: pick the element
        // that lacks the key.
        path.extend(node.element_without(key));
        path.push(key.to_string());
    } else if let Some(key) = message.strip_prefix("unknown field").and_then(|m| quoted(m, '`')) {
        path.extend(
            find(node, |seg, _| seg == key || seg.ends_with(&format!("].{key}"))).unwrap_or_default(),
        );
    } else if let Some(v) = message.strip_prefix("unknown variant").and_then(|m| quoted(m, '`')) {
        path.extend(find(node, |_, c| c.scalar().and_then(Value::as_str) == Some(v)).unwrap_or_default());
    } else if message.starts_with("invalid type") || message.starts_with("invalid value") {
        let wanted = message.split_once(':').map_or("", |(_, r)| r.trim());
        path.extend(find(node, |_, c| c.scalar().is_some_and(|v| names(wanted, v))).unwrap_or_default());
    }
    join(&path)
}

/// Joins path segments: keys with dots, `[i]` indices directly.
fn join(segments: &[String]) -> String {
    let mut out = String::new();
    for s in segments {
        if !out.is_empty() && !s.starts_with('[') {
            out.push('.');
        }
        out.push_str(s);
    }
    out
}

/// A node of the parsed document: a table-level item or a value inside an inline table
/// or array.
enum Child<'a> {
    Item(&'a Item),
    Value(&'a Value),
}

impl<'a> Child<'a> {
    fn span(&self) -> Option<Range<usize>> {
        match self {
            Child::Item(i) => i.span(),
            Child::Value(v) => v.span(),
        }
    }

    fn children(&self) -> Vec<(String, Child<'a>)> {
        let key = |k: &str| k.to_string();
        match self {
            Child::Item(Item::Table(t)) => t.iter().map(|(k, v)| (key(k), Child::Item(v))).collect(),
            Child::Item(Item::ArrayOfTables(a)) => a
                .iter()
                .enumerate()
                .flat_map(|(i, t)| t.iter().map(move |(k, v)| (format!("[{i}].{k}"), Child::Item(v))))
                .collect(),
            Child::Item(Item::Value(v)) => Child::Value(v).children(),
            Child::Value(Value::InlineTable(t)) => t.iter().map(|(k, v)| (key(k), Child::Value(v))).collect(),
            Child::Value(Value::Array(a)) => {
                a.iter().enumerate().map(|(i, v)| (format!("[{i}]"), Child::Value(v))).collect()
            }
            _ => Vec::new(),
        }
    }

    /// `[i]` of the first element of an array (of tables) that has no `key`.
    fn element_without(&self, key: &str) -> Option<String> {
        let i = match self {
            Child::Item(Item::ArrayOfTables(a)) => a.iter().position(|t| !t.contains_key(key)),
            Child::Item(Item::Value(Value::Array(a))) | Child::Value(Value::Array(a)) => {
                a.iter().position(|v| v.as_inline_table().is_some_and(|t| !t.contains_key(key)))
            }
            _ => None,
        }?;
        Some(format!("[{i}]"))
    }

    fn scalar(&self) -> Option<&'a Value> {
        match self {
            Child::Item(Item::Value(v)) => Some(v),
            Child::Value(v) => Some(*v),
            _ => None,
        }
    }
}

/// Follows the keys whose values contain `span`; returns the deepest node.
fn descend<'a>(root: &'a Item, span: &Range<usize>, path: &mut Vec<String>) -> Child<'a> {
    let mut node = Child::Item(root);
    while let Some((seg, child)) = node.children().into_iter().find(|(_, c)| contains(c.span(), span)) {
        path.push(seg);
        node = child;
    }
    node
}

/// Whether `v` is the value a message shows (`string "zero"`, `integer `3``).
fn names(shown: &str, v: &Value) -> bool {
    match v {
        Value::String(s) => shown.starts_with("string") && quoted(shown, '"') == Some(s.value().as_str()),
        v => quoted(shown, '`') == Some(v.to_string().trim()),
    }
}

/// Inside `node`, breadth first, the path of the first child that `hit` accepts.
fn find(node: Child<'_>, hit: impl Fn(&str, &Child<'_>) -> bool) -> Option<Vec<String>> {
    let mut queue = vec![(Vec::new(), node)];
    while !queue.is_empty() {
        let mut next = Vec::new();
        for (path, n) in queue {
            for (seg, c) in n.children() {
                let mut p: Vec<String> = path.clone();
                p.push(seg.clone());
                if hit(&seg, &c) {
                    return Some(p);
                }
                next.push((p, c));
            }
        }
        queue = next;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    #[serde(tag = "shape", rename_all = "lowercase", deny_unknown_fields)]
    #[allow(dead_code)]
    enum Shape {
        Disc { x: f64, y: f64 },
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Doc {
        name: String,
        size: (f64, f64),
        #[serde(default)]
        shapes: Vec<Shape>,
    }

    fn field(src: &str) -> String {
        match from_str::<Doc>(src) {
            Err(TomlError::Field { field, .. }) => field,
            other => panic!("expected a field error, got {other:?}"),
        }
    }

    #[test]
    fn a_bad_value_inside_a_tagged_array_names_its_key() {
        let src = "name = \"a\"\nsize = [1, 2]\n[[shapes]]\nshape = \"disc\"\nx = 1\ny = 2\n\
                   [[shapes]]\nshape = \"disc\"\nx = 1\ny = \"zero\"\n";
        assert_eq!(field(src), "shapes[1].y");
        let inline = "name = \"a\"\nsize = [1, 2]\nshapes = [{ shape = \"disc\", x = true, y = 1 }]\n";
        assert_eq!(field(inline), "shapes[0].x");
    }

    #[test]
    fn a_missing_key_is_named_not_its_neighbour() {
        assert_eq!(field("name = \"a\"\n"), "size");
        assert_eq!(
            field("name = \"a\"\nsize = [1, 2]\nshapes = [{ shape = \"disc\", x = 1 }]"),
            "shapes[0].y"
        );
    }

    #[test]
    fn syntax_errors_carry_line_and_column() {
        match from_str::<Doc>("name = \"a\"\nsize = [1, 2\nx = 3\n") {
            Err(TomlError::Syntax { line, column, .. }) => assert_eq!((line, column), (3, 1)),
            other => panic!("expected a syntax error, got {other:?}"),
        }
        assert_eq!(line_column("ab\ncd", 4), (2, 2));
    }
}
