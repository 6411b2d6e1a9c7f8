//! Turns a byte offset into a TOML document into a line, a column and the dotted field path a
//! user recognises (`tasks[1].gain`), so that serde's messages can name the field they are about.

/// Where in a TOML document something is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// 1-based line.
    pub line: usize,
    /// 1-based column (in bytes).
    pub column: usize,
    /// Dotted path of the field at that place, `tasks[1].gain`; empty at the top level.
    pub field: String,
}

/// Locates byte `offset` of `text`: its line and column, and the field path built from the
/// nearest table header above it (`[robot]`, `[[tasks]]` counted per array) and the nearest
/// `key =` at or above it inside that table.
pub fn locate(text: &str, offset: usize) -> Location {
    let offset = offset.min(text.len());
    let mut header = String::new();
    let mut key: Option<String> = None;
    let mut array_counts: Vec<(String, usize)> = Vec::new();
    let mut line_no = 0;
    let mut line_start = 0;
    for (i, line) in text.split_inclusive('\n').enumerate() {
        if line_start > offset {
            break;
        }
        line_no = i + 1;
        let trimmed = line.trim();
        if let Some(name) = trimmed
            .strip_prefix("[[")
            .and_then(|r| r.split("]]").next())
            .filter(|n| is_key(n))
        {
            let name = name.trim().to_owned();
            let count = match array_counts.iter_mut().find(|(n, _)| *n == name) {
                Some((_, c)) => {
                    *c += 1;
                    *c - 1
                }
                None => {
                    array_counts.push((name.clone(), 1));
                    0
                }
            };
            header = format!("{name}[{count}]");
            key = None;
        } else if let Some(name) = trimmed
            .strip_prefix('[')
            .and_then(|r| r.split(']').next())
            .filter(|n| is_key(n))
        {
            header = name.trim().to_owned();
            key = None;
        } else if let Some(k) = key_of(trimmed) {
            key = Some(k.to_owned());
        }
        if line_start + line.len() > offset {
            return Location {
                line: line_no,
                column: offset - line_start + 1,
                field: join(&header, key.as_deref()),
            };
        }
        line_start += line.len();
    }
    Location {
        line: line_no.max(1),
        column: 1,
        field: join(&header, key.as_deref()),
    }
}

/// The key of a `key = value` line, if the line starts with one.
fn key_of(line: &str) -> Option<&str> {
    let (k, _) = line.split_once('=')?;
    let k = k.trim();
    is_key(k).then_some(k)
}

/// A bare (possibly dotted) TOML key starting with a letter or `_`: what a header or a `key =`
/// line starts with (an array of numbers on a continuation line is not one).
fn is_key(k: &str) -> bool {
    let k = k.trim();
    k.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
        && k.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
}

fn join(header: &str, key: Option<&str>) -> String {
    match (header.is_empty(), key) {
        (true, Some(k)) => k.to_owned(),
        (false, Some(k)) => format!("{header}.{k}"),
        (_, None) => header.to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "dt = 0.001\n[robot]\nq0 = [\n 1.0,\n 2.0]\nm = [\n [3.0],\n [4.0]]\n[[tasks]]\nname = \"a\"\n[[tasks]]\nname = \"b\"\ngain = -1\n";

    fn at(needle: &str) -> Location {
        locate(DOC, DOC.find(needle).expect("needle in DOC"))
    }

    #[test]
    fn top_level_key() {
        assert_eq!(
            at("0.001"),
            Location {
                line: 1,
                column: 6,
                field: "dt".into()
            }
        );
    }

    #[test]
    fn multi_line_value_keeps_its_key() {
        assert_eq!(at("2.0").field, "robot.q0");
        assert_eq!(at("2.0").line, 5);
        assert_eq!(at("4.0").field, "robot.m");
    }

    #[test]
    fn array_tables_are_counted() {
        assert_eq!(at("\"a\"").field, "tasks[0].name");
        assert_eq!(at("-1").field, "tasks[1].gain");
    }

    #[test]
    fn header_itself_names_the_table() {
        assert_eq!(at("[robot]").field, "robot");
    }
}
