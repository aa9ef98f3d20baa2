//! Small helpers over `roxmltree` that turn every problem into an error naming the file,
//! the line:column and the element or attribute at fault.

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use roxmltree::{Document, Node};

/// An error located in an XML file.
#[derive(Debug, Clone, PartialEq)]
pub struct XmlError {
    pub file: PathBuf,
    pub line: u32,
    pub column: u32,
    pub message: String,
}

impl fmt::Display for XmlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}",
            self.file.display(),
            self.line,
            self.column,
            self.message
        )
    }
}

impl std::error::Error for XmlError {}

/// A parsed document together with the file it came from, for error messages.
pub struct XmlFile<'input> {
    pub file: PathBuf,
    pub doc: Document<'input>,
}

impl<'input> XmlFile<'input> {
    pub fn parse(file: &Path, text: &'input str) -> Result<Self, XmlError> {
        let doc = Document::parse(text).map_err(|e| {
            let pos = e.pos();
            XmlError {
                file: file.to_path_buf(),
                line: pos.row,
                column: pos.col,
                message: e.to_string(),
            }
        })?;
        Ok(Self {
            file: file.to_path_buf(),
            doc,
        })
    }

    /// An error at byte offset `pos` of the file.
    pub fn error_at(&self, pos: usize, message: impl Into<String>) -> XmlError {
        let p = self.doc.text_pos_at(pos);
        XmlError {
            file: self.file.clone(),
            line: p.row,
            column: p.col,
            message: message.into(),
        }
    }

    /// An error at the start of `node`.
    pub fn error(&self, node: Node<'_, '_>, message: impl Into<String>) -> XmlError {
        self.error_at(node.range().start, message)
    }

    /// A required attribute.
    pub fn req<'a>(&self, node: Node<'a, 'input>, name: &str) -> Result<&'a str, XmlError> {
        node.attribute(name).ok_or_else(|| {
            self.error(
                node,
                format!(
                    "element <{}> lacks the required attribute `{name}`",
                    node.tag_name().name()
                ),
            )
        })
    }

    /// An optional attribute parsed with `FromStr`; the error names the attribute and its value.
    pub fn opt_parse<T: FromStr>(&self, node: Node<'_, 'input>, name: &str) -> Result<Option<T>, XmlError>
    where
        T::Err: fmt::Display,
    {
        let Some(attr) = node.attribute_node(name) else {
            return Ok(None);
        };
        let value = attr.value();
        value.trim().parse::<T>().map(Some).map_err(|e| {
            self.error_at(
                attr.range_value().start,
                format!(
                    "attribute `{name}` of <{}> = \"{value}\": {e}",
                    node.tag_name().name()
                ),
            )
        })
    }

    /// A required attribute parsed with `FromStr`.
    pub fn req_parse<T: FromStr>(&self, node: Node<'_, 'input>, name: &str) -> Result<T, XmlError>
    where
        T::Err: fmt::Display,
    {
        self.req(node, name)?;
        Ok(self
            .opt_parse(node, name)?
            .expect("attribute checked present above"))
    }

    /// An optional xs:double attribute; the error points at its value.
    pub fn opt_double(&self, node: Node<'_, '_>, name: &str) -> Result<Option<f64>, XmlError> {
        node.attribute(name)
            .map(|s| {
                parse_double(s).map_err(|e| self.attr_error(node, name, format!("attribute `{name}`: {e}")))
            })
            .transpose()
    }

    /// An error pointing at the value of attribute `name` of `node` (or at the node if absent).
    pub fn attr_error(&self, node: Node<'_, '_>, name: &str, message: impl Into<String>) -> XmlError {
        match node.attribute_node(name) {
            Some(a) => self.error_at(a.range_value().start, message),
            None => self.error(node, message),
        }
    }
}

/// Child elements of `node` with local name `name`.
pub fn children<'a, 'input>(node: Node<'a, 'input>, name: &'a str) -> impl Iterator<Item = Node<'a, 'input>> {
    node.children()
        .filter(move |c| c.is_element() && c.tag_name().name() == name)
}

/// The first child element of `node` with local name `name`.
pub fn child<'a, 'input>(node: Node<'a, 'input>, name: &str) -> Option<Node<'a, 'input>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == name)
}

/// xs:boolean.
pub fn parse_bool(s: &str) -> Result<bool, String> {
    match s.trim() {
        "true" | "1" => Ok(true),
        "false" | "0" => Ok(false),
        other => Err(format!("`{other}` is not an xs:boolean (true/false/1/0)")),
    }
}

/// xs:double (accepts INF, -INF, NaN as XML Schema spells them).
pub fn parse_double(s: &str) -> Result<f64, String> {
    match s.trim() {
        "INF" => Ok(f64::INFINITY),
        "-INF" => Ok(f64::NEG_INFINITY),
        "NaN" => Ok(f64::NAN),
        t => t
            .parse::<f64>()
            .map_err(|e| format!("`{t}` is not an xs:double: {e}")),
    }
}
