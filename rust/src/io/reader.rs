//! Reading a parsed JSON document field by field, each error naming the field's JSON path.

use crate::error::{Error, Result};
use serde_json::{Map, Value};

/// The most entries an array of a saved file may have (weights, fields, edges): a bound so that
/// a corrupted length is an error, not an allocation abort.
pub const MAX_ENTRIES: usize = 1 << 26;

/// What a missing field or item reads as.
static MISSING: Value = Value::Null;

/// A JSON value and where it sits in the document (`"forcing.models[0].fields[3].m"`).
#[derive(Clone)]
pub(crate) struct Node<'a> {
    pub path: String,
    pub value: &'a Value,
}

fn describe(v: &Value) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => n.to_string(),
        Value::String(s) => format!("'{}'", s.chars().take(40).collect::<String>()),
        Value::Array(a) => format!("an array of {} items", a.len()),
        Value::Object(_) => "an object".into(),
    }
}

pub(crate) fn child(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

pub(crate) fn index(path: &str, i: usize) -> String {
    format!("{path}[{i}]")
}

impl<'a> Node<'a> {
    pub fn root(value: &'a Value) -> Self {
        Node {
            path: String::new(),
            value,
        }
    }

    fn name(&self) -> &str {
        if self.path.is_empty() {
            "(document)"
        } else {
            &self.path
        }
    }

    /// Field `key` of an object found by [`Node::object`]; a missing one reads as `null`, so
    /// that its conversion fails with an error naming it.
    ///
    /// Regression: this indexed the map, and a document without `"kind"` (checked by no
    /// `object` call, as the header is read field by field) panicked.
    pub fn get(&self, map: &'a Map<String, Value>, key: &str) -> Node<'a> {
        Node {
            path: child(&self.path, key),
            value: map.get(key).unwrap_or(&MISSING),
        }
    }

    /// Item `i` of an array found by [`Node::array`] (`null` past its end, as for [`Node::get`]).
    pub fn at(&self, items: &'a [Value], i: usize) -> Node<'a> {
        Node {
            path: index(&self.path, i),
            value: items.get(i).unwrap_or(&MISSING),
        }
    }

    pub fn fail(&self, expected: impl Into<String>) -> Error {
        Error::config(self.name(), expected, describe(self.value))
    }

    /// This node as an object whose keys are exactly `keys` (all required).
    pub fn object(&self, keys: &[&str]) -> Result<&'a Map<String, Value>> {
        self.object_with(keys, &[])
    }

    /// This node as an object with every key of `keys` and any of `optional`, nothing else.
    pub fn object_with(&self, keys: &[&str], optional: &[&str]) -> Result<&'a Map<String, Value>> {
        let map = self
            .value
            .as_object()
            .ok_or_else(|| self.fail("an object"))?;
        for k in keys {
            if !map.contains_key(*k) {
                return Err(Error::config(
                    child(&self.path, k),
                    "a value (missing)",
                    "nothing",
                ));
            }
        }
        let known = |k: &str| keys.contains(&k) || optional.contains(&k);
        if let Some(extra) = map.keys().find(|k| !known(k.as_str())) {
            let all: Vec<&str> = keys.iter().chain(optional).copied().collect();
            return Err(Error::config(
                child(&self.path, extra),
                format!("no such field (known: {})", all.join(", ")),
                "a field",
            ));
        }
        Ok(map)
    }

    pub fn f64(&self) -> Result<f64> {
        match self.value.as_f64() {
            Some(v) if v.is_finite() => Ok(v),
            _ => Err(self.fail("a finite number")),
        }
    }

    pub fn positive(&self) -> Result<f64> {
        let v = self.f64()?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.fail("a number > 0"))
        }
    }

    pub fn usize(&self) -> Result<usize> {
        self.value
            .as_u64()
            .and_then(|v| usize::try_from(v).ok())
            .filter(|&v| v <= MAX_ENTRIES)
            .ok_or_else(|| self.fail(format!("an integer in 0..={MAX_ENTRIES}")))
    }

    pub fn u64(&self) -> Result<u64> {
        self.value
            .as_u64()
            .ok_or_else(|| self.fail("an integer >= 0"))
    }

    pub fn bool(&self) -> Result<bool> {
        self.value
            .as_bool()
            .ok_or_else(|| self.fail("true or false"))
    }

    pub fn str(&self) -> Result<&'a str> {
        self.value.as_str().ok_or_else(|| self.fail("a string"))
    }

    /// An array, of exactly `len` items when given.
    pub fn array(&self, len: Option<usize>) -> Result<&'a [Value]> {
        let a = self.value.as_array().ok_or_else(|| match len {
            Some(n) => self.fail(format!("an array of {n} items")),
            None => self.fail("an array"),
        })?;
        if let Some(n) = len {
            if a.len() != n {
                return Err(self.fail(format!("an array of {n} items")));
            }
        }
        if a.len() > MAX_ENTRIES {
            return Err(self.fail(format!("at most {MAX_ENTRIES} items")));
        }
        Ok(a)
    }

    /// A finite number >= 0.
    pub fn non_negative(&self) -> Result<f64> {
        let v = self.f64()?;
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(self.fail("a number >= 0"))
        }
    }

    /// A finite number within the state bound [`crate::integrate::MAX_STATE`], as the setters
    /// of states, starts and goals check it.
    pub fn bounded(&self) -> Result<f64> {
        let v = self.f64()?;
        let max = crate::integrate::MAX_STATE;
        if v.abs() <= max {
            Ok(v)
        } else {
            Err(self.fail(format!("a value with |v| <= {max:e} (MAX_STATE)")))
        }
    }

    /// An array of exactly `len` items, each read by `item` (whose errors name the item).
    pub fn each(&self, len: usize, item: impl Fn(&Node<'a>) -> Result<f64>) -> Result<Vec<f64>> {
        let a = self.array(Some(len))?;
        (0..len).map(|i| item(&self.at(a, i))).collect()
    }

    /// `rows` arrays of `cols` items each, flattened row-major; errors name `[row][col]`.
    pub fn rows(
        &self,
        rows: usize,
        cols: usize,
        item: impl Fn(&Node<'a>) -> Result<f64>,
    ) -> Result<Vec<f64>> {
        let a = self.array(Some(rows))?;
        let mut out = Vec::with_capacity(rows * cols);
        for i in 0..rows {
            out.extend(self.at(a, i).each(cols, &item)?);
        }
        Ok(out)
    }

    /// An array of finite numbers, of exactly `len` when given.
    pub fn f64s(&self, len: Option<usize>) -> Result<Vec<f64>> {
        let a = self.array(len)?;
        (0..a.len()).map(|i| self.at(a, i).f64()).collect()
    }
}

/// Turns a core validation error about argument `name` into a config error about the JSON field
/// `path.name`, so a bad saved value is reported where it sits in the file.
pub(crate) fn relabel(path: &str, err: Error) -> Error {
    match err {
        Error::InvalidArgument {
            name,
            expected,
            got,
        } => Error::Config {
            field: child(path, &name),
            expected,
            got,
        },
        other => other,
    }
}

/// Where a value being parsed sits, as a chain of segments built on the stack (no string per
/// value); turned into a JSON path (`"dmps[1].goal"`) only for an error.
#[derive(Clone, Copy)]
enum Seg<'p> {
    Root,
    Key(&'p Seg<'p>, &'p str),
    Index(&'p Seg<'p>, usize),
}

impl Seg<'_> {
    fn path(&self) -> String {
        match self {
            Seg::Root => String::new(),
            Seg::Key(parent, key) => child(&parent.path(), key),
            Seg::Index(parent, i) => index(&parent.path(), *i),
        }
    }
}

/// The first refusal of a parse, kept with its field so that it reaches the caller as a
/// [`Error::Config`] naming the path rather than as serde's text.
#[derive(Default)]
struct Refusal(std::cell::RefCell<Option<Error>>);

impl Refusal {
    fn refuse<E: serde::de::Error>(&self, err: Error) -> E {
        let msg = err.to_string();
        self.0.borrow_mut().get_or_insert(err);
        E::custom(msg)
    }
}

/// A JSON value read as [`serde_json::Value`] would be, except that a key given twice in one
/// object is refused (serde_json keeps the last silently) and an array is refused as soon as it
/// holds more than [`MAX_ENTRIES`] items, before it grows further.
struct Checked<'p> {
    at: Seg<'p>,
    refusal: &'p Refusal,
}

impl<'de> serde::de::DeserializeSeed<'de> for Checked<'_> {
    type Value = Value;
    fn deserialize<D: serde::Deserializer<'de>>(
        self,
        d: D,
    ) -> std::result::Result<Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> serde::de::Visitor<'de> for Checked<'_> {
    type Value = Value;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> std::result::Result<Value, E> {
        Ok(Value::Bool(v))
    }
    fn visit_i64<E>(self, v: i64) -> std::result::Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_u64<E>(self, v: u64) -> std::result::Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_f64<E>(self, v: f64) -> std::result::Result<Value, E> {
        // JSON cannot spell a non-finite number: serde_json refuses 1e400 before this.
        Ok(serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number))
    }
    fn visit_str<E>(self, v: &str) -> std::result::Result<Value, E> {
        Ok(Value::String(v.to_owned()))
    }
    fn visit_string<E>(self, v: String) -> std::result::Result<Value, E> {
        Ok(Value::String(v))
    }
    fn visit_unit<E>(self) -> std::result::Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_none<E>(self) -> std::result::Result<Value, E> {
        Ok(Value::Null)
    }

    fn visit_seq<A: serde::de::SeqAccess<'de>>(
        self,
        mut seq: A,
    ) -> std::result::Result<Value, A::Error> {
        let mut items = Vec::new();
        loop {
            let at = Seg::Index(&self.at, items.len());
            let seed = Checked {
                at,
                refusal: self.refusal,
            };
            match seq.next_element_seed(seed)? {
                None => break,
                Some(v) => {
                    if items.len() == MAX_ENTRIES {
                        let path = self.at.path();
                        return Err(self.refusal.refuse(Error::config(
                            if path.is_empty() {
                                "(document)".into()
                            } else {
                                path
                            },
                            format!("an array of at most {MAX_ENTRIES} items (MAX_ENTRIES)"),
                            "a longer one",
                        )));
                    }
                    items.push(v);
                }
            }
        }
        Ok(Value::Array(items))
    }

    fn visit_map<A: serde::de::MapAccess<'de>>(
        self,
        mut access: A,
    ) -> std::result::Result<Value, A::Error> {
        let mut map = Map::new();
        while let Some(key) = access.next_key::<String>()? {
            if map.contains_key(&key) {
                return Err(self.refusal.refuse(Error::config(
                    child(&self.at.path(), &key),
                    "each key once in an object",
                    "a duplicate key",
                )));
            }
            let value = access.next_value_seed(Checked {
                at: Seg::Key(&self.at, &key),
                refusal: self.refusal,
            })?;
            map.insert(key, value);
        }
        Ok(Value::Object(map))
    }
}

/// Parses JSON text into a [`Value`], refusing duplicate keys and overlong arrays while it
/// reads (see [`Checked`]); a syntax error names its line and column.
pub(crate) fn parse_checked(text: &str) -> Result<Value> {
    use serde::de::DeserializeSeed;
    let refusal = Refusal::default();
    let mut de = serde_json::Deserializer::from_str(text);
    let parsed = Checked {
        at: Seg::Root,
        refusal: &refusal,
    }
    .deserialize(&mut de)
    .and_then(|v| de.end().map(|()| v));
    parsed.map_err(|e| {
        refusal.0.into_inner().unwrap_or_else(|| {
            Error::config(
                "(document)",
                "a JSON document",
                format!(
                    "invalid JSON at line {}, column {}: {e}",
                    e.line(),
                    e.column()
                ),
            )
        })
    })
}
