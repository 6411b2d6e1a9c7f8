//! A `[[tasks]]` entry as read from the file: the keys every task has, typed, and those of its
//! kind as written, with their place in the file, until the kind's module reads them into its
//! own serde struct ([`RawKeys::read`]) with serde's messages and the places they point at.

use super::{all_keys, TaskKind};
use serde::de::{self, DeserializeOwned, DeserializeSeed, MapAccess, Visitor};
use serde::Deserialize;
use std::fmt;
use toml::Spanned;

/// The keys every task has, in the order of the "expected one of" list of an unknown key.
pub const COMMON_KEYS: [&str; 5] = ["name", "kind", "gain", "alpha", "safety"];

/// One `[[tasks]]` entry. Keys that do not belong to its `kind` are rejected by validation.
#[derive(Debug, Clone)]
pub struct TaskSpec {
    /// Unique name; the trace's `h_NAME` / `delta_NAME` columns use it.
    pub name: String,
    /// The task kind.
    pub kind: TaskKind,
    /// `gamma_T > 0`, the scale of `h` (paper Example 2); required, except for the kinds without
    /// one (`velocity_limits`), which refuse it.
    pub gain: Option<f64>,
    /// Class-K function `gamma(h) = alpha h`, 1/s (docs/method.md#the-constraint-of-a-task);
    /// required as `gain` is.
    pub alpha: Option<f64>,
    /// `true` makes the task safety-critical (no slack, always active). Default: the kind's
    /// (joint limits and keep-set tasks are safety-critical, the others soft).
    pub safety: Option<bool>,
    /// The other keys, as written (each one a key of some kind: others are refused as unknown
    /// fields when the file is read).
    pub keys: RawKeys,
}

/// Keys of a task's kind as written, each with the span of its value in the file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RawKeys(Vec<(String, Spanned<toml::Value>)>);

impl RawKeys {
    /// The keys given, in file order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.0.iter().map(|(k, _)| k.as_str())
    }

    /// Reads the keys named in `fields` into `T` (the others are skipped). `text` is the file
    /// the spans point into.
    pub(crate) fn read<T: DeserializeOwned>(
        &self,
        fields: &'static [&'static str],
        text: &str,
    ) -> Result<T, KeyError> {
        T::deserialize(RawDeserializer {
            entries: &self.0,
            fields,
            text,
        })
    }
}

/// A key's value that does not read as its kind's struct wants: serde's message and the byte
/// offset in the file it is about.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KeyError {
    /// Byte offset into the file (`None`: unknown).
    pub offset: Option<usize>,
    /// The deserializer's message.
    pub message: String,
}

impl fmt::Display for KeyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for KeyError {}

impl de::Error for KeyError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        Self {
            offset: None,
            message: msg.to_string(),
        }
    }
}

impl<'de> Deserialize<'de> for TaskSpec {
    fn deserialize<D: de::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_struct("TaskSpec", all_keys(), TaskVisitor)
    }
}

struct TaskVisitor;

impl<'de> Visitor<'de> for TaskVisitor {
    type Value = TaskSpec;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("struct TaskSpec")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<TaskSpec, A::Error> {
        let (mut name, mut kind, mut gain, mut alpha, mut safety) = (None, None, None, None, None);
        let mut keys = Vec::new();
        while let Some(key) = map.next_key_seed(KeyName)? {
            match key.as_str() {
                "name" => name = Some(map.next_value()?),
                "kind" => kind = Some(map.next_value()?),
                "gain" => gain = Some(map.next_value()?),
                "alpha" => alpha = Some(map.next_value()?),
                "safety" => safety = Some(map.next_value()?),
                _ => keys.push((key, map.next_value()?)),
            }
        }
        let name = name.ok_or_else(|| de::Error::missing_field("name"))?;
        let kind: TaskKind = kind.ok_or_else(|| de::Error::missing_field("kind"))?;
        if kind.takes_gains() && gain.is_none() {
            return Err(de::Error::missing_field("gain"));
        }
        if kind.takes_gains() && alpha.is_none() {
            return Err(de::Error::missing_field("alpha"));
        }
        Ok(TaskSpec {
            name,
            kind,
            gain,
            alpha,
            safety,
            keys: RawKeys(keys),
        })
    }
}

/// A task's key: one of [`all_keys`], else serde's unknown-field error (raised while the key is
/// read, so that the error points at it).
struct KeyName;

impl<'de> DeserializeSeed<'de> for KeyName {
    type Value = String;

    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<String, D::Error> {
        d.deserialize_identifier(self)
    }
}

impl Visitor<'_> for KeyName {
    type Value = String;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("field identifier")
    }

    fn visit_str<E: de::Error>(self, key: &str) -> Result<String, E> {
        if all_keys().contains(&key) {
            Ok(key.to_owned())
        } else {
            Err(E::unknown_field(key, all_keys()))
        }
    }
}

/// Reads [`RawKeys`] as a map of the keys in `fields`.
struct RawDeserializer<'a> {
    entries: &'a [(String, Spanned<toml::Value>)],
    fields: &'static [&'static str],
    text: &'a str,
}

impl<'de> de::Deserializer<'de> for RawDeserializer<'de> {
    type Error = KeyError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, KeyError> {
        visitor.visit_map(Entries {
            entries: self.entries.iter(),
            fields: self.fields,
            text: self.text,
            value: None,
        })
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map struct enum
        identifier ignored_any
    }
}

struct Entries<'a> {
    entries: std::slice::Iter<'a, (String, Spanned<toml::Value>)>,
    fields: &'static [&'static str],
    text: &'a str,
    value: Option<&'a Spanned<toml::Value>>,
}

impl<'de> MapAccess<'de> for Entries<'de> {
    type Error = KeyError;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, KeyError> {
        for (key, value) in self.entries.by_ref() {
            if self.fields.contains(&key.as_str()) {
                self.value = Some(value);
                return seed
                    .deserialize(de::value::StrDeserializer::<KeyError>::new(key))
                    .map(Some);
            }
        }
        Ok(None)
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, KeyError> {
        let value = self
            .value
            .take()
            .ok_or_else(|| <KeyError as de::Error>::custom("a value without its key"))?;
        read_value(seed, value, self.text)
    }
}

/// Reads one value. When the text at its span parses back to the same value (an inline value:
/// the usual case), from that text, so that serde's error points into the value
/// (`point = [0.2, "x", 0.0]`: at `"x"`) exactly as a direct read of the file would; else from
/// the value, and the error points at its start.
fn read_value<'de, V: DeserializeSeed<'de>>(
    seed: V,
    value: &'de Spanned<toml::Value>,
    text: &'de str,
) -> Result<V::Value, KeyError> {
    let span = value.span();
    let inline = text.get(span.clone()).filter(|slice| {
        toml::de::ValueDeserializer::parse(slice)
            .and_then(toml::Value::deserialize)
            .is_ok_and(|again| again == *value.get_ref())
    });
    let at = |e: toml::de::Error, relative: bool| KeyError {
        offset: Some(
            span.start
                + if relative {
                    e.span().map_or(0, |s| s.start)
                } else {
                    0
                },
        ),
        message: e.message().to_owned(),
    };
    match inline.map(toml::de::ValueDeserializer::parse) {
        Some(Ok(de)) => seed.deserialize(de).map_err(|e| at(e, true)),
        _ => seed
            .deserialize(value.get_ref().clone())
            .map_err(|e| at(e, false)),
    }
}

/// The field names of a serde struct: what its `Deserialize` passes to `deserialize_struct`.
pub(crate) fn fields_of<T: DeserializeOwned>() -> &'static [&'static str] {
    match T::deserialize(FieldsProbe) {
        Err(Fields(fields)) => fields,
        Ok(_) => &[],
    }
}

struct FieldsProbe;

#[derive(Debug)]
struct Fields(&'static [&'static str]);

impl fmt::Display for Fields {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "fields {:?}", self.0)
    }
}

impl std::error::Error for Fields {}

impl de::Error for Fields {
    fn custom<T: fmt::Display>(_: T) -> Self {
        Fields(&[])
    }
}

impl<'de> de::Deserializer<'de> for FieldsProbe {
    type Error = Fields;

    fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Fields> {
        Err(Fields(&[]))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        fields: &'static [&'static str],
        _: V,
    ) -> Result<V::Value, Fields> {
        Err(Fields(fields))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map enum
        identifier ignored_any
    }
}
