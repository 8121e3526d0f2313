//! The Inventor 2 ASCII syntax: a lexer (comments, quoted strings, brackets) and a node tree
//! (`[DEF name] Type { fields children }`, `USE name`), with the line of every node.
//!
//! In: the file's text. Out: [`Node`]s for [`super::iv`] to walk. Errors name the line.

use crate::semantics::MeshError;
use std::collections::HashMap;
use std::path::Path;

#[derive(Debug, Clone)]
pub(crate) enum Value {
    Words(Vec<(String, usize)>),
    Node(Box<Node>),
}

#[derive(Debug, Clone)]
pub(crate) struct Node {
    pub(crate) kind: String,
    pub(crate) line: usize,
    pub(crate) fields: Vec<(String, Value)>,
    pub(crate) children: Vec<Node>,
}

impl Node {
    pub(crate) fn field(&self, name: &str) -> Option<&Value> {
        self.fields.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }
}

pub(crate) struct Lexer<'a> {
    pub(crate) toks: Vec<(&'a str, usize)>,
    pub(crate) pos: usize,
}

pub(crate) fn lex(text: &str) -> Vec<(&str, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let (mut i, mut line) = (0usize, 1usize);
    while i < b.len() {
        let c = b[i];
        if c == b'\n' {
            line += 1;
            i += 1;
        } else if c.is_ascii_whitespace() || c == b',' {
            i += 1;
        } else if c == b'#' {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if matches!(c, b'{' | b'}' | b'[' | b']') {
            out.push((&text[i..i + 1], line));
            i += 1;
        } else if c == b'"' {
            let (start, l0) = (i, line);
            i += 1;
            while i < b.len() && b[i] != b'"' {
                if b[i] == b'\n' {
                    line += 1;
                }
                i += 1;
            }
            i = (i + 1).min(b.len());
            out.push((&text[start..i], l0));
        } else {
            let start = i;
            while i < b.len()
                && !b[i].is_ascii_whitespace()
                && !matches!(b[i], b',' | b'{' | b'}' | b'[' | b']' | b'#')
            {
                i += 1;
            }
            out.push((&text[start..i], line));
        }
    }
    out
}

fn is_node_name(s: &str) -> bool {
    s.chars().next().is_some_and(|c| c.is_ascii_uppercase())
}

impl<'a> Lexer<'a> {
    pub(crate) fn peek(&self, k: usize) -> Option<&'a str> {
        self.toks.get(self.pos + k).map(|t| t.0)
    }
    fn line(&self) -> usize {
        self.toks.get(self.pos).or(self.toks.last()).map_or(1, |t| t.1)
    }
    pub(crate) fn next(&mut self, file: &Path) -> Result<(&'a str, usize), MeshError> {
        let t =
            self.toks.get(self.pos).copied().ok_or_else(|| {
                MeshError::parse(file, self.line(), "file ends inside a node (missing `}`)")
            })?;
        self.pos += 1;
        Ok(t)
    }
    pub(crate) fn starts_node(&self) -> bool {
        match (self.peek(0), self.peek(1), self.peek(2)) {
            (Some("DEF"), _, _) | (Some("USE"), _, _) => true,
            (Some(n), Some("{"), _) => is_node_name(n),
            _ => false,
        }
    }
    pub(crate) fn node(
        &mut self,
        file: &Path,
        defs: &mut HashMap<String, Node>,
        depth: usize,
    ) -> Result<Node, MeshError> {
        if depth > 256 {
            return Err(MeshError::parse(file, self.line(), "nodes nested more than 256 deep"));
        }
        let (mut tok, mut line) = self.next(file)?;
        let mut def = None;
        if tok == "USE" {
            let (name, l) = self.next(file)?;
            return defs
                .get(name)
                .cloned()
                .ok_or_else(|| MeshError::parse(file, l, format!("USE of undefined name {name:?}")));
        }
        if tok == "DEF" {
            def = Some(self.next(file)?.0.to_string());
            (tok, line) = self.next(file)?;
        }
        let (open, l) = self.next(file)?;
        if open != "{" {
            return Err(MeshError::parse(file, l, format!("expected `{{` after {tok:?}, found {open:?}")));
        }
        let mut node = Node { kind: tok.to_string(), line, fields: Vec::new(), children: Vec::new() };
        loop {
            match self.peek(0) {
                None => {
                    return Err(MeshError::parse(
                        file,
                        self.line(),
                        format!("file ends inside {} (opened at line {line})", node.kind),
                    ));
                }
                Some("}") => {
                    self.pos += 1;
                    break;
                }
                Some(_) if self.starts_node() => node.children.push(self.node(file, defs, depth + 1)?),
                Some(_) => {
                    let (name, _) = self.next(file)?;
                    let value = if self.starts_node() {
                        Value::Node(Box::new(self.node(file, defs, depth + 1)?))
                    } else if self.peek(0) == Some("[") {
                        self.pos += 1;
                        let mut words = Vec::new();
                        loop {
                            let (t, l) = self.next(file)?;
                            if t == "]" {
                                break;
                            }
                            words.push((t.to_string(), l));
                        }
                        Value::Words(words)
                    } else {
                        let mut words = Vec::new();
                        while let Some(t) = self.peek(0) {
                            let numeric = t.parse::<f64>().is_ok();
                            if t == "}" || (!words.is_empty() && !numeric) || self.starts_node() {
                                break;
                            }
                            words.push((t.to_string(), self.line()));
                            self.pos += 1;
                            if !numeric {
                                break;
                            }
                        }
                        Value::Words(words)
                    };
                    node.fields.push((name.to_string(), value));
                }
            }
        }
        if let Some(name) = def {
            defs.insert(name, node.clone());
        }
        Ok(node)
    }
}

pub(crate) fn numbers(v: Option<&Value>, file: &Path, what: &str) -> Result<Vec<f64>, MeshError> {
    match v {
        None => Ok(Vec::new()),
        Some(Value::Node(n)) => Err(MeshError::parse(file, n.line, format!("{what} must be numbers"))),
        Some(Value::Words(w)) => w
            .iter()
            .map(|(t, l)| {
                let x: f64 = t
                    .parse()
                    .map_err(|_| MeshError::parse(file, *l, format!("{what}: {t:?} is not a number")))?;
                if x.is_finite() {
                    Ok(x)
                } else {
                    Err(MeshError::parse(file, *l, format!("{what}: {t:?} is not finite")))
                }
            })
            .collect(),
    }
}
