//! Dotted paths into a scenario file's TOML tree: `world.object.position_mm[0]`,
//! `events[1].action.impulse_ns[2]`. Table keys are separated by dots; array elements are
//! addressed by `[index]` after a key.

use std::fmt;

/// One step of a path: a table key or an array index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Segment {
    /// A key of a table.
    Key(String),
    /// An element of an array (0-based).
    Index(usize),
}

/// A parsed dotted path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldPath {
    text: String,
    segments: Vec<Segment>,
}

impl fmt::Display for FieldPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

/// Why a path cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PathError {
    /// The text is not a dotted path.
    #[error("`{path}` is not a field path ({why}); write it like world.object.position_mm[0]")]
    Syntax {
        /// The text.
        path: String,
        /// What is wrong with it.
        why: &'static str,
    },
    /// The path names nothing in the scenario.
    #[error("`{path}` does not exist in the scenario: {why}")]
    Missing {
        /// The path.
        path: String,
        /// Where the walk stopped.
        why: String,
    },
}

fn is_key_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_' || c == '-'
}

impl FieldPath {
    /// Parse `text`.
    pub fn parse(text: &str) -> Result<FieldPath, PathError> {
        let bad = |why| PathError::Syntax {
            path: text.to_owned(),
            why,
        };
        if text.is_empty() {
            return Err(bad("it is empty"));
        }
        let mut segments = Vec::new();
        for part in text.split('.') {
            let (key, mut rest) = match part.find('[') {
                Some(i) => (&part[..i], &part[i..]),
                None => (part, ""),
            };
            if key.is_empty() || !key.chars().all(is_key_char) {
                return Err(bad(
                    "a key is empty or has characters other than a-z, 0-9, _ and -",
                ));
            }
            segments.push(Segment::Key(key.to_owned()));
            while !rest.is_empty() {
                let close = rest.find(']').ok_or_else(|| bad("a `[` is not closed"))?;
                let index: usize = rest[1..close]
                    .parse()
                    .map_err(|_| bad("an index is not a non-negative integer"))?;
                segments.push(Segment::Index(index));
                rest = &rest[close + 1..];
                if !rest.is_empty() && !rest.starts_with('[') {
                    return Err(bad("text follows a `]`"));
                }
            }
        }
        Ok(FieldPath {
            text: text.to_owned(),
            segments,
        })
    }

    /// The path as written.
    pub fn as_str(&self) -> &str {
        &self.text
    }

    /// The value the path names in `root`.
    pub fn get<'a>(&self, root: &'a toml::Table) -> Result<&'a toml::Value, PathError> {
        let mut here: Option<&toml::Value> = None;
        for (i, seg) in self.segments.iter().enumerate() {
            let next = match (here, seg) {
                (None, Segment::Key(k)) => root.get(k),
                (Some(toml::Value::Table(t)), Segment::Key(k)) => t.get(k),
                (Some(toml::Value::Array(a)), Segment::Index(j)) => a.get(*j),
                (Some(v), _) => return Err(self.missing(i, Some(v))),
                (None, Segment::Index(_)) => None,
            };
            here = Some(next.ok_or_else(|| self.missing(i, None))?);
        }
        here.ok_or_else(|| self.missing(0, None))
    }

    /// Replace the value the path names in `root` (which must exist).
    pub fn set(&self, root: &mut toml::Table, value: toml::Value) -> Result<(), PathError> {
        let missing = self.get(root).err();
        if let Some(e) = missing {
            return Err(e);
        }
        let mut slot: Option<&mut toml::Value> = None;
        for seg in &self.segments {
            slot = match (slot, seg) {
                (None, Segment::Key(k)) => root.get_mut(k),
                (Some(toml::Value::Table(t)), Segment::Key(k)) => t.get_mut(k),
                (Some(toml::Value::Array(a)), Segment::Index(j)) => a.get_mut(*j),
                _ => None,
            };
        }
        match slot {
            Some(v) => {
                *v = value;
                Ok(())
            }
            None => Err(self.missing(0, None)),
        }
    }

    /// Add the key the path names to its parent table, which must exist, when the key is
    /// absent (a scenario key left at its default); `None` when the path is not such a key.
    pub fn insert(&self, root: &mut toml::Table, value: toml::Value) -> Option<()> {
        let (Segment::Key(last), parents) = self.segments.split_last()? else {
            return None;
        };
        let mut table = root;
        for seg in parents {
            table = match seg {
                Segment::Key(k) => table.get_mut(k)?.as_table_mut()?,
                Segment::Index(_) => return None,
            };
        }
        if table.contains_key(last) {
            return None;
        }
        table.insert(last.clone(), value);
        Some(())
    }

    fn missing(&self, at: usize, found: Option<&toml::Value>) -> PathError {
        let prefix = self.prefix(at + 1);
        let why = match (found, &self.segments[at]) {
            (Some(v), Segment::Key(k)) => format!(
                "`{}` is {}, it has no key `{k}`",
                self.prefix(at),
                describe(v)
            ),
            (Some(v), Segment::Index(_)) => {
                format!("`{}` is {}, not an array", self.prefix(at), describe(v))
            }
            (None, Segment::Index(j)) => format!("`{prefix}`: no element {j}"),
            (None, Segment::Key(_)) => format!("no field `{prefix}`"),
        };
        PathError::Missing {
            path: self.text.clone(),
            why,
        }
    }

    /// The path's text up to (not including) segment `n`.
    fn prefix(&self, n: usize) -> String {
        let mut s = String::new();
        for seg in &self.segments[..n.min(self.segments.len())] {
            match seg {
                Segment::Key(k) if s.is_empty() => s.push_str(k),
                Segment::Key(k) => {
                    s.push('.');
                    s.push_str(k);
                }
                Segment::Index(j) => s.push_str(&format!("[{j}]")),
            }
        }
        s
    }
}

/// "a number", "a table"... for messages.
pub fn describe(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tree() -> toml::Table {
        toml::from_str(
            "[world.object]\nposition_mm = [1.0, 2.0, 3.0]\nmass_kg = 0.05\n\
             [[events]]\nat = { step = 3 }\n",
        )
        .unwrap()
    }

    #[test]
    fn reads_keys_and_indices() {
        let t = tree();
        let p = FieldPath::parse("world.object.position_mm[2]").unwrap();
        assert_eq!(p.get(&t).unwrap().as_float(), Some(3.0));
        let e = FieldPath::parse("events[0].at.step").unwrap();
        assert_eq!(e.get(&t).unwrap().as_integer(), Some(3));
    }

    #[test]
    fn writes_in_place() {
        let mut t = tree();
        let p = FieldPath::parse("world.object.mass_kg").unwrap();
        p.set(&mut t, toml::Value::Float(0.1)).unwrap();
        assert_eq!(p.get(&t).unwrap().as_float(), Some(0.1));
    }

    #[test]
    fn missing_paths_say_where_the_walk_stopped() {
        let t = tree();
        let cases = [
            ("world.object.colour", "no field `world.object.colour`"),
            ("world.object.position_mm[3]", "no element 3"),
            (
                "world.object.mass_kg.x",
                "`world.object.mass_kg` is a number",
            ),
            ("world[0]", "`world` is a table, not an array"),
        ];
        for (path, want) in cases {
            let err = FieldPath::parse(path).unwrap().get(&t).unwrap_err();
            assert!(err.to_string().contains(want), "{path}: {err}");
        }
    }

    #[test]
    fn bad_syntax_is_refused() {
        for bad in ["", "a..b", "a[", "a[x]", "a[1]b", "a b", "[0]"] {
            assert!(FieldPath::parse(bad).is_err(), "{bad:?} accepted");
        }
        assert!(FieldPath::parse("a[0][1].b-c").is_ok());
    }
}
