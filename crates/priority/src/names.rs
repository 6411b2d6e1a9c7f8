//! The lower-case words that name methods, profiles and insertion forms in files and on the
//! command line (`--switch rotate`), parsed with [`std::str::FromStr`].

use std::str::FromStr;

use thiserror::Error;

use crate::{InsertionForm, Profile, TransitionMethod};

/// A word that names none of the choices.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("unknown {what} '{got}' (expected one of: {})", expected.join(", "))]
pub struct UnknownName {
    /// What was being named (`transition method`, `profile`, `insertion form`).
    pub what: &'static str,
    /// The word given.
    pub got: String,
    /// The words accepted.
    pub expected: &'static [&'static str],
}

/// Parses `s` as one of `choices` (pairs of word and value).
fn parse<T: Copy>(
    s: &str,
    what: &'static str,
    words: &'static [&'static str],
    values: &[T],
) -> Result<T, UnknownName> {
    words
        .iter()
        .position(|w| *w == s)
        .map(|i| values[i])
        .ok_or_else(|| UnknownName {
            what,
            got: s.to_owned(),
            expected: words,
        })
}

impl TransitionMethod {
    /// Every method, in the order of [`TransitionMethod::WORDS`].
    pub const ALL: [TransitionMethod; 3] = [
        TransitionMethod::Jump,
        TransitionMethod::Linear,
        TransitionMethod::Rotate,
    ];
    /// The words of the CLI's `--switch`.
    pub const WORDS: &'static [&'static str] = &["jump", "linear", "rotate"];

    /// The lower-case word (`jump`, `linear`, `rotate`).
    pub fn as_str(self) -> &'static str {
        match self {
            TransitionMethod::Jump => "jump",
            TransitionMethod::Linear => "linear",
            TransitionMethod::Rotate => "rotate",
        }
    }
}

impl FromStr for TransitionMethod {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        parse(s, "transition method", Self::WORDS, &Self::ALL)
    }
}

impl Profile {
    /// Every profile, in the order of [`Profile::WORDS`].
    pub const ALL: [Profile; 3] = [Profile::Linear, Profile::Smoothstep, Profile::Quintic];
    /// The words accepted by [`FromStr`].
    pub const WORDS: &'static [&'static str] = &["linear", "smoothstep", "quintic"];
}

impl FromStr for Profile {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        parse(s, "profile", Self::WORDS, &Self::ALL)
    }
}

impl InsertionForm {
    /// Both forms, in the order of [`InsertionForm::WORDS`].
    pub const ALL: [InsertionForm; 2] = [InsertionForm::Paper, InsertionForm::Inert];
    /// The words accepted by [`FromStr`].
    pub const WORDS: &'static [&'static str] = &["paper", "inert"];

    /// The lower-case word (`paper`, `inert`).
    pub fn as_str(self) -> &'static str {
        match self {
            InsertionForm::Paper => "paper",
            InsertionForm::Inert => "inert",
        }
    }
}

impl FromStr for InsertionForm {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        parse(s, "insertion form", Self::WORDS, &Self::ALL)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_round_trip_and_unknown_words_are_typed() {
        for m in TransitionMethod::ALL {
            assert_eq!(m.as_str().parse::<TransitionMethod>(), Ok(m));
        }
        for p in Profile::ALL {
            assert_eq!(p.as_str().parse::<Profile>(), Ok(p));
        }
        for f in InsertionForm::ALL {
            assert_eq!(f.as_str().parse::<InsertionForm>(), Ok(f));
        }
        let e = "smooth".parse::<TransitionMethod>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown transition method 'smooth' (expected one of: jump, linear, rotate)"
        );
    }
}
